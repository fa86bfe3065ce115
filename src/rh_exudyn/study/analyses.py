"""The analyses beyond the paper, run on a study's results folder.

This module owns the glue between the pure analyses (:mod:`~rh_exudyn.study.refine`,
:mod:`~rh_exudyn.study.pareto`, :mod:`~rh_exudyn.study.sensitivity`,
:mod:`~rh_exudyn.study.robustness`) and the simulation: which surfaces they read, which
designs are simulated to confirm them and where those runs are recorded.  Every
simulated stage goes through :func:`rh_exudyn.study.batch.run_batch` (a progress bar,
the process pool, one ``results.csv`` and ``manifest.json`` per stage folder):

- ``refinement/round_<n>/`` and ``refinement/round_<n>_confirmation/``: the design of
  refinement round n and the simulation of its optimum;
- ``pareto/``: the confirmation of the front points;
- ``robustness/``: the simulated tolerance samples at the baseline and the optimum.

Each stage returns a JSON-able record (the ``study.json`` keys ``refinement``,
``pareto``, ``sensitivity``, ``robustness``) and keeps the arrays the report plots.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.study import pareto as pareto_mod
from rh_exudyn.study import refine as refine_mod
from rh_exudyn.study import results
from rh_exudyn.study import robustness as robust_mod
from rh_exudyn.study import sensitivity as sens_mod
from rh_exudyn.study.batch import Task, input_hashes, run_batch
from rh_exudyn.study.context import batch_context as _batch_context
from rh_exudyn.study.context import load_context, load_study
from rh_exudyn.study.results import number as _number
from rh_exudyn.study.results import rows_by_id as _rows
from rh_exudyn.study.evaluate import response_names
from rh_exudyn.study.optimise import combine as optimize_combine
from rh_exudyn.study.optimise import gain_percent
from rh_exudyn.study.optimise import predict as surface_at
from rh_exudyn.study.rsm import fit

#: the three responses of the trade-off and the sensitivity analyses
RESPONSES = ("f_optimisation", "f_ride", "f_handling")


@dataclass(frozen=True)
class RunOptions:
    """How simulated stages run (the batch options of ``rh-exudyn study``)."""

    workers: int | None = None
    executor: str = "process"
    scheduler: str | None = None
    resume: bool = False
    quiet: bool = False


# ------------------------------------------------------------------------ simulation

#: a process-pool batch of at most this many runs runs in this process instead (a pool's start costs more)
SERIAL_UP_TO = 1


def simulate(sctx, points, folder: Path, opts: RunOptions = RunOptions(), *, first_id: int = 1,
             purpose: str = "", stage: str | None = None, ledger: dict | None = None,
             as_given: bool = False, all_failed_ok: bool = False) -> dict[str, np.ndarray]:
    """Simulate coded control ``points`` (m, k) at every noise level into ``folder``.

    Runs are numbered ``first_id + i L + j`` (point i, level j of L); ``folder`` gets a
    ``results.csv`` and ``manifest.json`` (one batch per folder; a resumed study resumes it).
    Returns response -> (m, L) array (NaN where a run failed) for every response column
    of the runs (:func:`rh_exudyn.study.evaluate.response_names`).  With a ``ledger``
    (stage name -> {"runs", "failed"}) the stage's run count and failures are added to
    ``ledger[stage]``.  With ``as_given`` the vehicle file itself is simulated, unchanged
    (one point; no factor is applied, so the runs are the car exactly as ``rh-exudyn
    evaluate`` sees it, and the stage's results.csv has no factor columns).  With
    ``all_failed_ok`` a batch whose every run failed gives NaN instead of raising.
    """
    study = sctx.study
    pts = np.zeros((1, 0)) if as_given else np.atleast_2d(np.asarray(points, dtype=float))
    factors = () if as_given else study.factors
    L = len(study.noise_levels)
    tasks = []
    for i, row in enumerate(pts):
        for j, level in enumerate(study.noise_levels):
            rid = first_id + i * L + j
            tasks.append(Task(run_id=rid, std_order=rid, coded=tuple(float(v) for v in row), noise_level=level,
                              coded_noise=-1.0 if j == 0 else 1.0))
    layout = results.Layout(factors=factors, noise_name=study.noise_name,
                            response_names=tuple(response_names(sctx.targets, sctx.grading)))
    executor = "serial" if len(tasks) <= SERIAL_UP_TO and opts.executor == "process" else opts.executor
    # a stage folder is resumed only when it holds runs (a resumed study reaches new stages too)
    resume = opts.resume and (Path(folder) / results.RESULTS_FILE).is_file()
    with results.FolderLock(folder):
        ctx = _batch_context(sctx)
        run_batch(dataclasses.replace(ctx, factors=()) if as_given else ctx, tasks, Path(folder), layout=layout,
                  executor=executor,
                  workers=opts.workers, scheduler=opts.scheduler, resume=resume,
                  quiet=opts.quiet, inputs=study.inputs(), design_record={"purpose": purpose, "runs": pts.tolist()},
                  seeds={"design": study.seed}, all_failed_ok=all_failed_ok)
    rows = _rows(Path(folder) / results.RESULTS_FILE)
    wanted = list(dict.fromkeys([study.response, *RESPONSES, *layout.response_names]))
    out = {r: np.full((len(pts), L), np.nan) for r in wanted}
    failed = 0
    for i in range(len(pts)):
        for j in range(L):
            row = rows.get(first_id + i * L + j)
            if row is None or row.get(results.STATUS) != results.STATUS_OK:
                failed += 1
                continue
            for r in wanted:
                out[r][i, j] = _number(row.get(r))
    if ledger is not None and stage:
        entry = ledger.setdefault(stage, {"runs": 0, "failed": 0})
        entry["runs"] += len(tasks)
        entry["failed"] += failed
    return out


def per_level(res: dict[str, np.ndarray], i: int, levels) -> dict[str, dict[str, float]]:
    """Noise level -> response column -> value of point ``i`` of a :func:`simulate` result."""
    return {lv: {r: float(v[i, j]) for r, v in res.items()} for j, lv in enumerate(levels)}


def stage_counts(results_csv, run_ids=None) -> dict[str, int]:
    """{"runs", "failed"} of a results file (only ``run_ids`` when given)."""
    rows = _rows(Path(results_csv))
    ids = set(int(r) for r in run_ids) if run_ids is not None else None
    sel = [r for rid, r in rows.items() if ids is None or rid in ids]
    return {"runs": len(sel), "failed": sum(1 for r in sel if r.get(results.STATUS) != results.STATUS_OK)}


# ---------------------------------------------------------------------- results folder


def load_folder(results_dir):
    """(study, context) of a study's results folder, through the study file its manifest names."""
    folder = Path(results_dir)
    man = folder / "manifest.json"
    if not (folder / "results.csv").is_file():
        raise SpecError("expected a results folder with results.csv (from 'rh-exudyn study' or 'doe')",
                        str(folder / "results.csv"))
    results.check_readable(folder / "results.csv")
    old = results.read_manifest(man, "reading the results folder")
    entry = (old.get("inputs") or {}).get("study") if isinstance(old.get("inputs"), dict) else None
    study_path = entry.get("path") if isinstance(entry, dict) else None
    if not isinstance(study_path, str):
        raise SpecError("expected inputs.study.path (the study file), found none", str(man), "inputs.study.path")
    study = load_study(study_path)
    now = {role: v["sha256"] for role, v in input_hashes(study.inputs()).items()}
    changed = results.changed_inputs(old, now, str(man))
    if changed:  # the surfaces would be read in another study's units and ranges
        raise SpecError(f"input file(s) {changed} changed since the batch ran; the results belong to another "
                        "study (run the batch again)", file=str(man), key=f"inputs.{changed[0]}.sha256")
    return study, load_context(study)


def surfaces(study, results_csv, responses=RESPONSES) -> dict:
    """Response -> fitted surface of a results file (the study's alpha)."""
    return {r: fit(results.read_table(Path(results_csv), r), study.alpha) for r in dict.fromkeys([study.response,
                                                                                          *responses])}


def _levels(study):
    return (-1.0, 1.0)


def _per_noise(study, values) -> dict[str, float]:
    return dict(zip(study.noise_levels, (float(v) for v in values)))


def baseline_values(sctx, results_dir, out, opts: RunOptions = RunOptions()) -> list[float]:
    """The baseline's (the car as given) simulated response at every noise level: from the
    study.json of ``results_dir`` when ``rh-exudyn study`` wrote one, else the vehicle file
    simulated unchanged into ``out/baseline``."""
    study = sctx.study
    path = Path(results_dir) / "study.json"
    if path.is_file():
        try:
            base = json.loads(path.read_text())["confirmation"]["baseline"]
            return [float(base[lv]) for lv in study.noise_levels]
        except (ValueError, KeyError, TypeError):
            pass
    values = simulate(sctx, None, Path(out) / "baseline", opts, as_given=True,
                      purpose="the car as given (the vehicle file, unchanged)")[study.response][0]
    check_simulated(values, "baseline")
    return values.tolist()


# ------------------------------------------------------------------------ refinement


@dataclass
class RefinementStage:
    refinement: refine_mod.Refinement
    baseline_confirmed: dict[str, float]
    record: dict = field(default_factory=dict)
    #: noise level -> every response at the best point, when a round simulated it (else None:
    #: the best point is the surface optimum the study confirmed)
    best_responses: dict | None = None


def refinement(sctx, surface, optimum, confirmed: dict[str, float], baseline_confirmed: dict[str, float], out,
               opts: RunOptions = RunOptions(), *, baseline_predicted: float | None = None, max_rounds: int = 2,
               radius: float = 0.5, ledger: dict | None = None) -> RefinementStage:
    """Sequential trust-region refinement of the study's optimum, simulated into ``out/refinement``;
    each round's design and confirmation are counted in ``ledger`` as their own stages."""
    study = sctx.study
    names = [f.name for f in study.factors]
    folder = Path(out) / "refinement"

    confirmed_responses = {}

    def sim(points, index, purpose):
        sub = folder / (f"round_{index}" if purpose == "design" else f"round_{index}_confirmation")
        what = "design" if purpose == "design" else "confirmation"
        res = simulate(sctx, points, sub, opts, purpose=f"refinement round {index} {purpose}",
                       stage=f"refinement round {index} {what}", ledger=ledger)
        if purpose == "confirm":
            confirmed_responses[index] = per_level(res, 0, study.noise_levels)
        return res[study.response]

    start = [optimum.coded.get(n, 0.0) for n in names]
    ref = refine_mod.refine(sim, names, start, optimum.objective, [confirmed[lv] for lv in study.noise_levels],
                            surface.sigma, start_predicted_per_noise=list(optimum.per_noise.values()),
                            noise=study.noise_name, levels=_levels(study), criterion=study.criterion,
                            k=study.k, alpha=study.alpha, max_rounds=max_rounds, radius=radius, seed=study.seed)
    rec = ref.to_dict(study.noise_levels)
    base = np.array([baseline_confirmed[lv] for lv in study.noise_levels])
    best = np.array(ref.best_confirmed_per_noise)
    base_val = float(optimize_combine(base, study.criterion, study.k))
    rec["baseline_confirmed"] = _per_noise(study, base)
    rec["baseline_confirmed_value"] = base_val
    rec["gain"] = ref.best_confirmed - base_val
    rec["gain_percent"] = gain_percent(rec["gain"], base_val)
    rec["gain_per_noise"] = _per_noise(study, best - base)
    base_pred = surface_at(surface, {}, study.noise_name, criterion=study.criterion, k=study.k).objective \
        if baseline_predicted is None else baseline_predicted
    rec["baseline_predicted"] = base_pred
    rec["predicted_gain"] = ref.best_predicted - base_pred
    rec["worse_than_baseline"] = [lv for lv, g in rec["gain_per_noise"].items() if g < 0]
    rec["natural"] = {f.name: f.display(f.natural(c)) for f, c in zip(study.factors, ref.best_point)}
    accepted = [r.index for r in ref.rounds if r.accepted]
    best = confirmed_responses.get(accepted[-1]) if accepted else None
    return RefinementStage(refinement=ref, baseline_confirmed=baseline_confirmed, record=rec, best_responses=best)


# ----------------------------------------------------------------------------- pareto


@dataclass
class ParetoStage:
    front: pareto_mod.Front
    record: dict
    designs: np.ndarray | None = None  # (n, 2) mean f_ride, f_handling of every design point run
    anchors: dict = field(default_factory=dict)  # label -> (f_ride, f_handling) simulated means


def centre_means(results_csv) -> tuple[float, float] | None:
    """(f_ride, f_handling) of the design's centre runs (every control at coded 0), mean over them,
    or None without centre runs at every noise level."""
    r = results.read_table(Path(results_csv), "f_ride")
    h = results.read_table(Path(results_csv), "f_handling")
    centre = np.all(np.abs(r.X[:, :-1]) < 1e-12, axis=1)
    if not centre.any() or np.unique(r.X[centre, -1]).size < 2:
        return None
    return float(r.y[centre].mean()), float(h.y[centre].mean())


def design_means(results_csv) -> np.ndarray:
    """(n, 2) f_ride and f_handling of each design point of a results file, mean over its noise levels."""
    r = results.read_table(Path(results_csv), "f_ride")
    h = results.read_table(Path(results_csv), "f_handling")
    keys = [tuple(np.round(row[:-1], 9)) for row in r.X]
    groups: dict[tuple, list[int]] = {}
    for i, key in enumerate(keys):
        groups.setdefault(key, []).append(i)
    return np.array([[r.y[ix].mean(), h.y[ix].mean()] for ix in groups.values()])


def pareto(sctx, surfs: dict, out, opts: RunOptions = RunOptions(), *, n_confirm: int = 5,
           folder_name: str = "pareto", results_csv=None, anchors: dict | None = None,
           known: dict | None = None, ledger: dict | None = None) -> ParetoStage:
    """Trade-off front of f_ride and f_handling on the surfaces; ``n_confirm`` of its points are
    simulated, with the ``anchors`` (label -> coded design, e.g. baseline and optimum) for the plot;
    an anchor in ``known`` (label -> (f_ride, f_handling), already simulated) is not run again."""
    study = sctx.study
    names = [f.name for f in study.factors]
    fr = pareto_mod.front(surfs["f_ride"], surfs["f_handling"], study.noise_name, _levels(study), seed=study.seed)
    if not fr.points:
        raise SpecError("expected at least one non-dominated design, found an empty trade-off front", key="pareto")
    chosen = pareto_mod.select(fr.points, n_confirm) if n_confirm > 0 else []
    idx = [fr.points.index(p) for p in chosen]
    known = {k: v for k, v in (known or {}).items() if v is not None}
    anchors = dict(anchors or {}) if chosen else {}  # the anchors are simulated with the front points only
    to_run = [label for label in anchors if label not in known]
    pts = [[p.coded.get(n, 0.0) for n in names] for p in chosen]
    pts += [[anchors[label].get(n, 0.0) for n in names] for label in to_run]
    sim = simulate(sctx, np.array(pts), Path(out) / folder_name, opts,
                   purpose="confirmation of trade-off front points and anchors", stage="front",
                   ledger=ledger) if pts else None
    by_name = {f.name: f for f in study.factors}
    front_json = []
    for i, p in enumerate(fr.points):
        entry = {"weight_ride": p.weight, "coded": p.coded,
                 "natural": {n: by_name[n].display(by_name[n].natural(v)) for n, v in p.coded.items()},
                 "f_ride": p.f_ride, "f_handling": p.f_handling,
                 "f_ride_per_noise": _per_noise(study, p.f_ride_per_noise.values()),
                 "f_handling_per_noise": _per_noise(study, p.f_handling_per_noise.values())}
        if i in idx:
            j = idx.index(i)
            r, h = sim["f_ride"][j], sim["f_handling"][j]
            entry["confirmed"] = {"f_ride": float(np.mean(r)), "f_handling": float(np.mean(h)),
                                  "f_ride_per_noise": _per_noise(study, r),
                                  "f_handling_per_noise": _per_noise(study, h)}
        front_json.append(entry)
    n_conf = sum(1 for e in front_json if "confirmed" in e and all(
        math.isfinite(v) for v in (e["confirmed"]["f_ride"], e["confirmed"]["f_handling"])))
    anchor_sim = {}
    for label in anchors:
        if label in known:
            anchor_sim[label] = tuple(float(v) for v in known[label])
            continue
        j = len(idx) + to_run.index(label)
        anchor_sim[label] = (float(np.mean(sim["f_ride"][j])), float(np.mean(sim["f_handling"][j])))
    record = {"front": front_json, "method": "weight sweep of eq. 13 on the surfaces (mean over the noise levels)",
              "weights": list(fr.weights), "gap": fr.gap, "gap_samples": fr.samples, "confirmed_points": n_conf,
              "anchors": {label: {"coded": anchors[label], "f_ride": v[0], "f_handling": v[1]}
                          for label, v in anchor_sim.items()}}
    designs = design_means(results_csv) if results_csv is not None else None
    return ParetoStage(front=fr, record=record, designs=designs, anchors=anchor_sim)


# ------------------------------------------------------------------------ sensitivity


def sensitivity(study, surfs: dict, *, n: int = sens_mod.DEFAULT_N, seed: int | None = None,
                results_csv=None, notes: list | None = None) -> dict:
    """``sensitivity.<response>.<factor>``: S1, ST and intervals (mean over the noise levels), per noise level.

    Always f_optimisation, f_ride and f_handling (on ``surfs``).  With ``results_csv`` also
    every ride grade, handling score and handling metric and the physical ride metrics
    (seat a_w, peak bumper forces: :func:`~rh_exudyn.study.sensitivity.extra_responses`),
    each on its own surface fitted here, and each factor's ``effect``: the simulated runs'
    mean change from its low to its high level (the other factors averaged), in the
    response's SI unit, in the mean over the noise levels and in ``per_noise.<level>``.
    A response whose surface cannot be fitted gets NaN indices beside its effects.  ``notes``
    (a list) gets why ``f_ride_from_grades`` is not given, when it is not.
    """
    seed = study.seed % (2 ** 31) if seed is None else seed

    def indices(surface) -> dict:
        res = sens_mod.surface_sobol(surface, study.noise_name, _levels(study), study.noise_levels, n=n, seed=seed)
        return {f: dict(v, per_noise={lv: res["per_noise"][lv][f] for lv in res["per_noise"]})
                for f, v in res["mean"].items()}

    out = {r: indices(surfs[r]) for r in RESPONSES}
    if results_csv is None:
        return out
    path = Path(results_csv)
    with path.open(newline="") as fh:
        header = next(csv.reader(fh), [])
    handling = [c[len("score_"):] for c in header if c.startswith("score_")]
    nan = float("nan")
    blank = {"S1": nan, "S1_conf": nan, "ST": nan, "ST_conf": nan, "S1_interval": [nan, nan],
             "ST_interval": [nan, nan]}
    grade_surfaces: dict = {}
    for r in sens_mod.extra_responses(header, handling):
        try:
            table = results.read_table(path, r)
        except SpecError:  # a non-finite value in an ok row, say: nothing here to stand behind
            out[r] = {f.name: dict(blank, effect=nan, per_noise={lv: dict(blank, effect=nan)
                                                                 for lv in study.noise_levels})
                      for f in study.factors}
            continue
        eff = sens_mod.low_high_effects(table.X, table.y, table.factors, study.noise_name, _levels(study),
                                        study.noise_levels)
        zero = {"S1": 0.0, "S1_conf": 0.0, "ST": 0.0, "ST_conf": 0.0, "S1_interval": [0.0, 0.0],
                "ST_interval": [0.0, 0.0]}
        surface = None  # kept for the grades: f_ride composed from their surfaces
        try:
            if np.ptp(table.y) <= 1e-12 * max(1.0, float(np.max(np.abs(table.y)))):  # no variance to share
                entry = {f: dict(zero, per_noise={lv: dict(zero) for lv in study.noise_levels}) for f in eff}
                surface = _Constant(table.factors, float(np.mean(table.y)))
            else:
                surface = fit(table, study.alpha)
                entry = indices(surface)
                noise_col = table.X[:, list(table.factors).index(study.noise_name)]
                for lv in sens_mod.constant_levels(table.y, noise_col, _levels(study), study.noise_levels):
                    for f in entry:  # e.g. a bumper that never touches at kerb: no shares to give
                        entry[f]["per_noise"][lv] = dict(zero)
        except (SpecError, ValueError, np.linalg.LinAlgError):  # a degenerate column: the runs' effects stand alone
            entry = {f: dict(blank, per_noise={lv: dict(blank) for lv in study.noise_levels}) for f in eff}
            surface = None
        for f, e in eff.items():
            entry[f]["effect"] = e["mean"]
            for lv, d in e["per_noise"].items():
                entry[f]["per_noise"][lv]["effect"] = d
        out[r] = entry
        if r.startswith("grade_"):
            grade_surfaces[r[len("grade_"):]] = surface
    composed, why = _f_ride_from_grades(study, grade_surfaces)
    if composed is not None:
        out[F_RIDE_FROM_GRADES] = indices(composed)
    elif notes is not None and results_csv is not None:
        notes.append(f"{F_RIDE_FROM_GRADES} (f_ride composed from the grades' surfaces) is not given: {why}")
    return out


#: ``sensitivity`` key of f_ride composed from the grade surfaces (:func:`_f_ride_from_grades`)
F_RIDE_FROM_GRADES = "f_ride_from_grades"


@dataclass(frozen=True)
class _Constant:
    """A response that does not vary over the runs (a grade clipped at 10 everywhere, say)."""

    factors: tuple
    value: float

    def predict(self, X):
        return np.full(np.atleast_2d(X).shape[0], self.value)


@dataclass(frozen=True)
class _ComposedFRide:
    """f_ride as the targets file computes it (weights, balance factor, aggregation) from the
    grade surfaces, each clipped to 0..10 as a grade is: a factor that moves one grade keeps
    its share of f_ride although backward elimination drops it from the direct fit of f_ride,
    whose lack of fit (the bumper contacts' nonlinearity) can be larger than its effect."""

    factors: tuple
    grades: dict
    targets: object

    def predict(self, X):
        X = np.atleast_2d(np.asarray(X, dtype=float))
        pred = {m: np.clip(np.asarray(s.predict(X), dtype=float), 0.0, 10.0) for m, s in self.grades.items()}
        return np.array([self.targets.f_ride({m: float(v[i]) for m, v in pred.items()}) for i in range(X.shape[0])])


def _f_ride_from_grades(study, grade_surfaces: dict):
    """(the composed f_ride surface, None), or (None, why not): every ride grade the targets
    weigh needs a surface, all over the same factors."""
    from rh_exudyn.metrics.scoring import load_targets

    try:
        targets = load_targets(study.targets_path)
    except (SpecError, OSError, AttributeError) as exc:  # no targets file to compose with
        return None, f"the targets file cannot be read to compose f_ride ({exc})"
    names = list(targets.ride_weights)
    if not names:
        return None, "the targets file weighs no ride grade"
    missing = [m for m in names if grade_surfaces.get(m) is None]
    if missing:
        return None, (f"the grade(s) {', '.join(missing)} have no surface (constant over the runs, or a column "
                      f"the results do not hold)")
    factors = {tuple(grade_surfaces[m].factors) for m in names}
    if len(factors) != 1:
        return None, "the grades' surfaces are over different factors"
    return _ComposedFRide(factors=factors.pop(), grades={m: grade_surfaces[m] for m in names}, targets=targets), None


# ------------------------------------------------------------------------- robustness


@dataclass
class RobustnessStage:
    record: dict
    distributions: dict  # design label -> robustness.Distribution
    simulated: dict  # design label -> (n, L) simulated samples
    #: noise level -> every response of the robust optimum's simulated nominal design (None: not run)
    robust_responses: dict | None = None
    #: design label -> how many of its simulated tolerance samples lie outside the factor box
    simulated_outside: dict = field(default_factory=dict)


def robustness(sctx, surface, designs: dict[str, dict[str, float]], reference, out,
               opts: RunOptions = RunOptions(), *, nominal_optimum: dict[str, float] | None = None, n: int = 4000,
               n_simulated: int = 4, folder_name: str = "robustness", ledger: dict | None = None
               ) -> RobustnessStage | None:
    """Tolerance scatter at each design (label -> coded point) on the surface, ``n_simulated``
    simulated samples of each as a check, and the robust optimum (mean - k std over the noise
    levels and the scatter), whose nominal design is simulated too.  ``nominal_optimum`` is the
    surface's own (nominal) optimum, against which the robust one's loss of nominal performance
    is stated.  ``reference``: the baseline's simulated nominal value at each noise level (a
    sequence; their mean is the reference of the mean over the levels).  None when the study
    has no tolerances."""
    study = sctx.study
    tols = study.tolerances
    if not tols:
        return None
    seed = study.seed % (2 ** 31)
    levels = _levels(study)
    refs = np.broadcast_to(np.asarray(reference, dtype=float), (len(study.noise_levels),))
    reference = float(refs.mean())
    dists = {label: robust_mod.distribution(surface, x, study.factors, tols, noise=study.noise_name,
                                            levels=levels, level_names=study.noise_levels,
                                            reference=refs, n=n, seed=seed)
             for label, x in designs.items()}
    starts = list(designs.values()) + ([nominal_optimum] if nominal_optimum else [])
    ropt = robust_mod.robust_optimum(surface, study.factors, tols, noise=study.noise_name, levels=levels,
                                     k=study.k, seed=seed, starts=starts)
    controls = [f.name for f in study.factors]
    labels = list(designs)
    z = robust_mod.standard_sample(tols, n_simulated, seed + 1)
    blocks = [robust_mod.scattered(np.array([designs[label].get(c, 0.0) for c in controls]), controls,
                                   study.factors, tols, z) for label in labels] if n_simulated > 0 else []
    if blocks:  # the robust optimum's nominal design is simulated with the samples
        blocks.append(np.array([[ropt.coded[c] for c in controls]]))
        res_all = simulate(sctx, np.vstack(blocks), Path(out) / folder_name, opts,
                           purpose="simulated tolerance samples, then the robust optimum's nominal design",
                           stage="robustness", ledger=ledger)
        res = res_all[study.response]
        robust_responses = per_level(res_all, len(res) - 1, study.noise_levels)
    else:
        res = np.full((1, len(study.noise_levels)), np.nan)
        robust_responses = None
    outside = {label: int(np.sum(np.any(np.abs(blocks[b]) > 1.0 + 1e-12, axis=1)))
               for b, label in enumerate(labels)} if blocks else {}
    simulated, sim_rec = {}, {}
    for b, label in enumerate(labels if n_simulated > 0 else []):
        vals = res[b * n_simulated:(b + 1) * n_simulated]
        simulated[label] = vals
        ok = vals[np.all(np.isfinite(vals), axis=1)]
        sim_rec[label] = {"n": int(len(ok)), "failed": int(n_simulated - len(ok)),
                          "outside_box": outside.get(label, 0),
                          "mean_over_noise": robust_mod.stats(ok.mean(axis=1), reference) if len(ok) else None,
                          "per_noise": {lv: robust_mod.stats(ok[:, j], float(refs[j])) for j, lv in
                                        enumerate(study.noise_levels)} if len(ok) else None}
    robust_sim = res[-1]
    by_name = {f.name: f for f in study.factors}
    ro = {"criterion": f"mean - {study.k:g} std over the noise levels and the tolerances",
          "coded": ropt.coded, "natural": {c: by_name[c].display(by_name[c].natural(v)) for c, v in ropt.coded.items()},
          "value": ropt.value, "mean": ropt.mean, "std": ropt.std, "nominal": ropt.nominal,
          "nominal_simulated": float(np.mean(robust_sim)) if np.all(np.isfinite(robust_sim)) else None,
          "nominal_simulated_per_noise": _per_noise(study, robust_sim)}
    if nominal_optimum is not None:
        x = np.array([nominal_optimum.get(c, 0.0) for c in controls])
        value, _, _ = robust_mod.robust_value(surface, x, controls, study.factors, tols,
                                              robust_mod.standard_sample(tols, 256, seed), study.noise_name, levels,
                                              study.k)
        nominal_value = surface_at(surface, nominal_optimum, study.noise_name).objective
        ro.update(nominal_optimum={"coded": dict(nominal_optimum), "nominal": nominal_value, "robust_value": value},
                  gives_up=nominal_value - ropt.nominal, robust_gain=ropt.value - value)
    record = {"tolerances": [robust_mod.tolerance_record(t, by_name[t.factor]) for t in tols], "samples": n, "seed": seed, "reference": reference,
              "reference_per_noise": _per_noise(study, refs),
              "reference_meaning": "baseline's simulated nominal value (mean over the noise levels; per noise "
                                   "level for the per-level figures)",
              "designs": {label: d.to_dict() for label, d in dists.items()},
              "simulated_check": sim_rec, "simulated_samples": n_simulated, "robust_optimum": ro}
    return RobustnessStage(record=record, distributions=dists, simulated=simulated,
                           robust_responses=robust_responses, simulated_outside=outside)


def check_simulated(values: np.ndarray, what: str) -> None:
    """Raise SimulationError when every simulated run of a stage failed (no result to report)."""
    if not np.any(np.isfinite(values)):
        raise SimulationError(f"every simulated run of the {what} failed")
