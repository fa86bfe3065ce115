"""A study file: factors, noise, design, response; and the whole study end to end.

``rh-exudyn study STUDY --out DIR`` = design -> batch (results.csv, manifest.json) ->
response surface with backward elimination -> robust optimum -> the car as given
(``DIR/baseline``) and the optimum (``DIR/confirmation``) simulated at every noise level
-> refinement and analyses -> one recommendation with its flags
(:mod:`rh_exudyn.study.recommend`) -> ``report.md`` with tables and plots.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import time

from rh_exudyn.study import analyses as an
from rh_exudyn.study import baseline as baseline_mod
from rh_exudyn.study import beyond_box as bb
from rh_exudyn.study import recommend as rec_mod
from rh_exudyn.study.threads import single_threaded_blas
from rh_exudyn.metrics import ride
from rh_exudyn.study import results
from rh_exudyn.study.batch import capped_workers, check_executor, run_batch
from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import Study
from rh_exudyn.study.evaluate import (COMFORT_RESPONSES, FEATURE_RESPONSES, also_events, evaluate_ballast,
                                      response_names)
from rh_exudyn.study.factors import Factor, apply  # noqa: F401 - Factor re-exported
from rh_exudyn.study.optimise import predict as surface_at
from rh_exudyn.study.optimise import direct_search, gain_percent, maximise, noise_table
from rh_exudyn.study.rsm import fit

from rh_exudyn.study.context import (  # noqa: F401 - the study's shared pieces, re-exported
    MAX_RUNS, STUDY_SCHEMA, StudyContext, axial_rows, batch_context, crossed_design, design_record, inner_design,
    load_context, load_study, maximisable, tasks_for)

_batch_context = batch_context


def recorded_augmentation(out, study: Study) -> np.ndarray | None:
    """The augmented runs (coded, crossed) a folder's manifest records, if any.

    A resume reruns exactly what the interrupted batch had started, so a study stopped
    during its axial augmentation finishes the augmentation.
    """
    path = Path(out) / results.MANIFEST_FILE
    if not path.is_file():
        return None
    old = results.read_manifest(path, "resuming")
    rows = (old.get("design") or {}).get("augmented_runs")
    if rows is None:
        return None
    width = len(study.factors) + 1
    try:
        arr = np.asarray(rows, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim != 2 or arr.shape[1] != width or not np.all(np.isfinite(arr)):
        raise SpecError(f"expected a list of runs of {width} coded levels", str(path), "design.augmented_runs")
    return arr


def execute(study: Study, out, *, workers=None, executor="process", scheduler=None, resume=False, quiet=False,
            extra_rows=None, sctx: StudyContext | None = None, locked: bool = False):
    """Run the study's batch (plus ``extra_rows``, coded, crossed); returns (context, design, summary).

    The folder is locked for the batch unless the caller holds its lock (``locked``).
    On ``resume`` the augmented runs the manifest records are run too.
    """
    capped_workers(workers, 1)  # refuse a bad --workers before loading anything
    sctx = sctx or load_context(study)
    design = crossed_design(study)  # a bad design is refused before the folder is touched
    if not locked:
        check_executor(executor, scheduler)  # before the folder and its lock exist
        with results.FolderLock(out):
            return execute(study, out, workers=workers, executor=executor, scheduler=scheduler, resume=resume,
                           quiet=quiet, extra_rows=extra_rows, sctx=sctx, locked=True)
    tasks = tasks_for(study, design.coded, design.std_order)
    record = design_record(design)
    record["noise_levels"] = {"-1": study.noise_levels[0], "+1": study.noise_levels[1]}
    if extra_rows is None and resume:
        extra_rows = recorded_augmentation(out, study)
    if extra_rows is not None and len(extra_rows):
        first = int(np.max(design.std_order)) + 1
        tasks += tasks_for(study, extra_rows, range(first, first + len(extra_rows)))
        record["augmented_runs"] = np.asarray(extra_rows).tolist()
    layout = results.Layout(factors=study.factors, noise_name=study.noise_name,
                            response_names=tuple(response_names(sctx.targets, sctx.grading)))
    summary = run_batch(_batch_context(sctx), tasks, out, layout=layout, executor=executor, workers=workers,
                        scheduler=scheduler, resume=resume, quiet=quiet, inputs=study.inputs(),
                        design_record=record, seeds={"design": study.seed})
    summary["base_run_ids"] = [int(v) for v in design.std_order]
    summary["augmented"] = extra_rows is not None and len(extra_rows) > 0
    return sctx, design, summary


def confirm(sctx: StudyContext, coded: dict[str, float]) -> dict[str, float]:
    """Simulated response at every noise level for a coded point (controls; missing = 0)."""
    study = sctx.study
    levels = np.array([coded.get(f.name, 0.0) for f in study.factors])
    vehicle = apply(sctx.vehicle, study.factors, levels)
    return {level: evaluate_ballast(vehicle, level, sctx.events, sctx.grading, sctx.targets,
                                    handling_mode=study.handling).responses()[
        study.response] for level in study.noise_levels}


def warn_outside_box(sctx: StudyContext, stream=None) -> list:
    """One warning on stderr per factor whose value on the vehicle file lies outside its range
    (the study still runs; the report flags it).  Returns the ``baseline.OutsideBox`` list."""
    outside = baseline_mod.outside_box(sctx.vehicle, sctx.study.factors)
    for o in outside:
        print(f"warning: {sctx.study.path}: factors.{o.factor}: {o.sentence()}", file=stream or sys.stderr)
    return outside


def baseline_point(sctx: StudyContext) -> dict[str, float]:
    """The car's coded point (``study.baseline.car_coded``): where the surfaces are read for the
    baseline.  Its runs do not go through it: the baseline stage simulates the vehicle file
    unchanged (``analyses.simulate(..., as_given=True)``), since ``mid + coded * half_range``
    need not give back the file's value to the last bit."""
    return baseline_mod.car_coded(sctx.vehicle, sctx.study.factors)


def confirm_all(sctx: StudyContext, coded: dict[str, float]) -> dict[str, dict[str, float]]:
    """Every simulated response at every noise level for a coded point (controls; missing = 0)."""
    study = sctx.study
    levels = np.array([coded.get(f.name, 0.0) for f in study.factors])
    vehicle = apply(sctx.vehicle, study.factors, levels)
    return {level: evaluate_ballast(vehicle, level, sctx.events, sctx.grading, sctx.targets,
                                    handling_mode=study.handling).responses() for level in study.noise_levels}


def _same(a: dict, b: dict, tol: float = 1e-12) -> bool:
    return all(abs(a.get(n, 0.0) - b.get(n, 0.0)) <= tol for n in set(a) | set(b))


def _natural(study: Study, coded: dict[str, float]) -> dict[str, float]:
    return {f.name: f.display(f.natural(coded.get(f.name, 0.0))) for f in study.factors}


def _design_columns(results_csv, names) -> tuple[dict[str, list[float]], int]:
    """Column -> values of the successful design runs, and the number of design runs."""
    rows = list(results.rows_by_id(results_csv).values())
    ok = [r for r in rows if r.get(results.STATUS) == results.STATUS_OK]
    return {n: [results.number(r.get(n)) for r in ok] for n in names}, len(rows)


def _recommended_responses(rec: dict, cands, base_responses) -> dict:
    """The recommended candidate's simulated responses per level (the car's when it is kept)."""
    if rec["stage"] == "baseline":
        return base_responses
    return next((c.responses for c in cands if c.stage == rec["stage"]), base_responses)


def _plausibility_flags(sctx, designs: dict) -> list[dict]:
    """``plausibility`` flags: the handling checks of :mod:`rh_exudyn.metrics.plausibility` on the
    simulated metrics of the car and of the recommendation, at every noise level (one flag per
    warning kind and metric, naming where it holds)."""
    from rh_exudyn.mechanics.resolve import resolve
    from rh_exudyn.metrics import plausibility

    study, seen = sctx.study, {}
    for level in study.noise_levels:
        rv = resolve(sctx.vehicle, level)
        for label, responses in designs.items():
            metrics = responses.get(level) or {}
            for w in plausibility.check(metrics, targets=sctx.targets, total_mass=rv.total_mass,
                                        wheelbase=rv.wheelbase):
                key = (w["kind"], w.get("metric"))
                entry = seen.setdefault(key, {"warning": w, "where": []})
                entry["where"].append(f"{label} at {level}")
    out = []
    for (kind, metric), e in seen.items():
        w = e["warning"]
        out.append({"kind": "plausibility", "factors": [], "metrics": [metric] if metric else [],
                    "sentence": f"{w['sentence']} ({', '.join(e['where'])})",
                    "figures": dict(w.get("figures") or {}, check=kind, where=e["where"])})
    return out


def _decide(sctx, surface, table, car, base_responses, opt, opt_responses, refinement, robustness, direct,
            direct_responses, path, batch, ledger, outside, pareto=None, beyond=None) -> dict:
    """The recommendation, the flags and the baseline record (orchestration of study.recommend)."""
    study = sctx.study
    noise, levels, resp = study.noise_name, study.noise_levels, study.response
    names = [f.name for f in study.factors]

    def predicted(coded):
        return surface_at(surface, coded, noise, criterion=study.criterion, k=study.k).objective

    def cand(stage, coded, responses):
        coded = {n: float(coded.get(n, 0.0)) for n in names}
        p = predicted(coded)
        return rec_mod.Candidate(stage=stage, coded=coded, responses=responses, predicted=p,
                                 natural=_natural(study, coded))

    baseline = cand("baseline", car, base_responses)
    cands = [cand("surface optimum", opt.coded, opt_responses)]
    if refinement is not None and refinement.best_responses is not None:
        cands.append(cand("refined", dict(zip(names, refinement.refinement.best_point)), refinement.best_responses))
    if robustness is not None and robustness.robust_responses is not None:
        cands.append(cand("robust", robustness.record["robust_optimum"]["coded"], robustness.robust_responses))
    if direct is not None and direct_responses is not None:
        cands.append(cand("direct", dict(zip(names, direct.x.tolist())), direct_responses))
    if beyond is not None and beyond.best_responses is not None:
        cands.append(cand("beyond the box", beyond.record["best"]["coded"], beyond.best_responses))
    columns = response_names(sctx.targets, sctx.grading)
    specs = rec_mod.metric_specs(sctx.targets, sctx.grading, ride.RIDE_METRICS + tuple(also_events(sctx.grading)),
                                 FEATURE_RESPONSES + COMFORT_RESPONSES, columns)
    rec = rec_mod.build(factors=study.factors, levels=levels, response=resp, criterion=study.criterion, k=study.k,
                        baseline=baseline, candidates=cands, specs=specs, surface=surface, X=table.X, noise=noise)
    flags = []
    if rec["stage"] != "baseline":
        slopes = rec_mod.bound_slopes(surface, rec["coded"], noise, (-1.0, 1.0), study.criterion, study.k)
        f = rec_mod.flag_on_bound(slopes, study.factors, resp, rec["stage"])
        if f:
            flags.append(f)
    flags += rec_mod.flag_nominal_outside(outside)
    saturable = [c for c in columns if c.startswith(("grade_", "score_"))]
    cols, n_design = _design_columns(path, saturable)
    flags += rec_mod.flag_score_saturated(cols, n_design)
    used = {}
    if robustness is not None:
        chk = robustness.record.get("simulated_check") or {}
        lost = {lb: v for lb, v in chk.items() if v.get("failed")}
        if lost:
            used["robustness"] = "the simulated check used " + ", ".join(
                f"{v['n']} of {v['n'] + v['failed']} samples at the {lb}" for lb, v in lost.items())
    if pareto is not None:
        simulated = [p for p in pareto.record["front"] if "confirmed" in p]
        if len(simulated) > pareto.record["confirmed_points"]:
            used["front"] = (f"the front has {pareto.record['confirmed_points']} of its {len(simulated)} chosen "
                             "points simulated at every noise level")
    for stage, v in ledger.items():
        if v["failed"] and stage.startswith("refinement") and stage.endswith("design"):
            used[stage] = f"its local surface was fitted on {v['runs'] - v['failed']} of {v['runs']} runs"
    f = rec_mod.flag_failed_runs(ledger, used)
    if f:
        flags.append(f)
    if robustness is not None:
        rr = robustness.record
        tol_factors = [t["factor"] for t in rr["tolerances"]]
        flags += rec_mod.flag_tolerance_outside({
            label: {"share": d["outside_box"], "samples": rr["samples"],
                    "simulated_outside": robustness.simulated_outside.get(label, 0),
                    "simulated": rr.get("simulated_samples", 0), "factors": tol_factors}
            for label, d in rr["designs"].items()})
    f = rec_mod.flag_refinement_unconfirmed(None if refinement is None else refinement.record)
    if f:
        flags.append(f)
    if beyond is not None:
        flags.append(bb.flag(beyond.record, rec, study.factors))
    flags += _plausibility_flags(sctx, {"car": base_responses, "recommendation": _recommended_responses(rec, cands,
                                                                                                    base_responses)})
    sim_base = {lv: base_responses[lv][resp] for lv in levels}
    base_pred = surface_at(surface, car, noise, criterion=study.criterion, k=study.k)
    baseline_record = {"source": "vehicle file", "coded": dict(car), "natural": _natural(study, car),
                       "simulated": sim_base, "simulated_value": baseline.value(resp, levels, study.criterion, study.k),
                       "predicted": base_pred.objective,
                       "predicted_per_noise": dict(zip(levels, base_pred.per_noise.values())),
                       "outside_box": [o.to_dict() for o in outside]}
    return {"car": dict(car), "baseline_record": baseline_record, "recommendation": rec, "flags": flags,
            "runs_per_stage": {k: dict(v) for k, v in ledger.items()}}


@dataclass
class StudyResult:
    """Everything the study command reports."""

    study: Study
    design: object
    batch: dict
    table: object
    surface: object
    optimum: object
    baseline: object
    table6: list
    confirmation: dict
    augmented: bool
    first_curvature: object
    times: dict
    direct: object = None  # optimise.DirectResult of the search on the simulation, if run
    refinement: object = None  # analyses.RefinementStage
    surfaces: dict | None = None  # response -> Surface (f_optimisation, f_ride, f_handling)
    pareto: object = None  # analyses.ParetoStage
    sensitivity: dict | None = None
    robustness: object = None  # analyses.RobustnessStage, None without tolerances
    car: dict | None = None  # the car's coded point (the baseline)
    baseline_record: dict | None = None  # study.json "baseline"
    recommendation: dict | None = None  # study.json "recommendation" (study.recommend.build)
    flags: list | None = None  # study.json "flags"
    runs_per_stage: dict | None = None  # stage -> {"runs", "failed"}
    beyond_box: object = None  # beyond_box.BeyondBoxStage, None without factor limits


@single_threaded_blas()
def run_study(study: Study, out, *, workers=None, executor="process", scheduler=None, resume=False,
              quiet=False, direct_evaluations: int = 0, refine_rounds: int = 2, analyses: bool = True
              ) -> StudyResult:
    """Design -> batch -> surface -> (axial augmentation if curved) -> optimum -> confirmation.

    When the design is a two-level fraction with centre points whose curvature test is
    significant and ``design.augment`` is on (the default), the 2k axial points are run
    at every noise level, which makes the design a face-centred composite, and the
    surface is refitted with its pure quadratic terms (sequential experimentation,
    Myers and Montgomery): a bilinear surface cannot place an optimum when the response
    curves.  The curvature test always uses the base design's runs only, so a resumed
    study decides as the uninterrupted one did, and a resume finishes an augmentation
    the manifest records.  The folder is locked for the whole study.

    With ``direct_evaluations > 0`` a bounded direct search on the simulation itself
    (mean of the response over the noise levels) starts from the surface's optimum and
    uses at most that many evaluations, each one run at every noise level.

    The baseline of every comparison is the car as given: the vehicle file simulated
    unchanged at every noise level, its coded point (possibly off the box centre or
    outside the box, warned about on stderr before any run) where the surfaces are read.

    Then the analyses of :mod:`rh_exudyn.study.analyses`: up to ``refine_rounds`` rounds
    of trust-region refinement of the optimum (when the confirmation falls short of the
    prediction by more than the surface's error), and with ``analyses`` the trade-off
    front of f_ride and f_handling (some of its points simulated), the Sobol indices on
    the surfaces and, when the study has tolerances, the robustness analysis at the
    baseline and the refined optimum.  Last, the recommendation: the best simulated
    candidate by the study's criterion, or the car (:func:`_decide`).
    """
    crossed_design(study)  # a bad design is refused before the folder is touched
    check_executor(executor, scheduler)  # a bad executor or unreachable scheduler, too
    with results.FolderLock(out):
        return _run_study(study, out, workers=workers, executor=executor, scheduler=scheduler, resume=resume,
                          quiet=quiet, direct_evaluations=direct_evaluations, refine_rounds=refine_rounds,
                          analyses=analyses)


def _run_study(study: Study, out, *, workers, executor, scheduler, resume, quiet, direct_evaluations,
               refine_rounds, analyses) -> StudyResult:
    t0 = time.perf_counter()
    sctx = load_context(study)
    outside = warn_outside_box(sctx)  # before any run
    car = baseline_point(sctx)
    sctx, design, batch = execute(study, out, workers=workers, executor=executor, scheduler=scheduler,
                                  resume=resume, quiet=quiet, sctx=sctx, locked=True)
    path = Path(out) / results.RESULTS_FILE
    table = results.read_table(path, study.response, run_ids=batch["base_run_ids"])
    surface = fit(table, study.alpha)
    first_curvature = surface.curvature
    augmented = batch["augmented"]  # a resumed study whose manifest records the augmentation
    if (not augmented and study.augment and study.design_type != "face_centred_composite"
            and first_curvature is not None and first_curvature.significant):
        _, design, batch = execute(study, out, workers=workers, executor=executor, scheduler=scheduler,
                                   resume=True, quiet=quiet, extra_rows=axial_rows(study), sctx=sctx, locked=True)
        augmented = True
    if augmented:
        table = results.read_table(path, study.response)
        surface = fit(table, study.alpha)
    ledger: dict[str, dict[str, int]] = {"base design": an.stage_counts(path, batch["base_run_ids"])}
    if augmented:
        everything = an.stage_counts(path)
        ledger["augmentation"] = {k: everything[k] - ledger["base design"][k] for k in everything}
    t_batch = time.perf_counter() - t0
    noise = study.noise_name
    names = [f.name for f in study.factors]
    levels = study.noise_levels
    opt = maximise(surface, noise, criterion=study.criterion, k=study.k, seed=study.seed)
    base = surface_at(surface, car, noise, criterion=study.criterion, k=study.k)
    t6 = noise_table(surface, {"box centre": {}, "baseline (the car)": car, "surface optimum": opt}, noise,
                     criterion=study.criterion, k=study.k)
    opts = an.RunOptions(workers=workers, executor=executor, scheduler=scheduler, resume=resume, quiet=quiet)
    t1 = time.perf_counter()
    base_res = an.simulate(sctx, None, Path(out) / "baseline", opts, as_given=True,
                           purpose="the car as given (the vehicle file, unchanged) at every noise level",
                           stage="baseline", ledger=ledger)
    an.check_simulated(base_res[study.response], "baseline")
    opt_res = an.simulate(sctx, [[opt.coded.get(n, 0.0) for n in names]], Path(out) / "confirmation", opts,
                          purpose="confirmation of the surface optimum", stage="confirmation", ledger=ledger)
    base_responses, opt_responses = an.per_level(base_res, 0, levels), an.per_level(opt_res, 0, levels)
    sim_base = {lv: base_responses[lv][study.response] for lv in levels}
    sim_opt = {lv: opt_responses[lv][study.response] for lv in levels}
    t_conf = time.perf_counter() - t1
    mean_base = float(np.mean(list(sim_base.values())))
    mean_opt = float(np.mean(list(sim_opt.values())))
    conf = {"baseline": sim_base, "optimum": sim_opt, "baseline_mean": mean_base, "optimum_mean": mean_opt,
            "gain": mean_opt - mean_base,
            "gain_percent": gain_percent(mean_opt - mean_base, mean_base)}
    direct = direct_responses = None
    if direct_evaluations > 0:
        t2 = time.perf_counter()
        seen: dict[tuple, dict] = {}

        def objective(x):
            key = tuple(float(v) for v in x)
            seen[key] = confirm_all(sctx, dict(zip(names, x)))
            return float(np.mean([seen[key][lv][study.response] for lv in levels]))

        direct = direct_search(objective, [opt.coded.get(n, 0.0) for n in names], max_evaluations=direct_evaluations)
        direct_responses = seen.get(tuple(float(v) for v in direct.x))
        ledger["direct search"] = {"runs": direct.evaluations * len(levels), "failed": 0}
        conf["direct"] = {"coded": dict(zip(names, direct.x.tolist())), "simulated_mean": direct.value,
                          "evaluations": direct.evaluations, "gain_over_baseline": direct.value - mean_base,
                          "wall_time": time.perf_counter() - t2}
    t3 = time.perf_counter()
    refinement = an.refinement(sctx, surface, opt, sim_opt, sim_base, out, opts, baseline_predicted=base.objective,
                               max_rounds=refine_rounds, ledger=ledger)
    best = dict(zip(names, refinement.refinement.best_point))
    t_bb = time.perf_counter()
    beyond = bb.beyond_box(sctx, surface, best, list(refinement.refinement.best_confirmed_per_noise), out, opts,
                           ledger=ledger)
    t4 = time.perf_counter()
    surfaces = pareto = sensitivity = robustness = None
    sensitivity_notes: list[str] = []
    times_extra = {"refinement": t_bb - t3, **({"beyond the box": t4 - t_bb} if beyond is not None else {})}
    best_known = refinement.best_responses
    if analyses:
        surfaces = an.surfaces(study, path)
        mean_of = {r: float(np.mean([base_responses[lv][r] for lv in levels])) for r in ("f_ride", "f_handling")}
        known_opt = None if best_known is None else tuple(
            float(np.mean([best_known[lv][r] for lv in levels])) for r in ("f_ride", "f_handling"))
        if best_known is None and _same(best, opt.coded):
            known_opt = tuple(float(np.mean([opt_responses[lv][r] for lv in levels])) for r in ("f_ride", "f_handling"))
        pareto = an.pareto(sctx, surfaces, out, opts, results_csv=path, anchors={"baseline": car, "optimum": best},
                           known={"baseline": (mean_of["f_ride"], mean_of["f_handling"]), "optimum": known_opt},
                           ledger=ledger)
        t5 = time.perf_counter()
        sensitivity = an.sensitivity(study, surfaces, results_csv=path, notes=sensitivity_notes)
        t6_ = time.perf_counter()
        robustness = an.robustness(sctx, surface, {"baseline": car, "optimum": best},
                                   [sim_base[lv] for lv in levels], out, opts,
                                   nominal_optimum=dict(opt.coded), ledger=ledger)
        times_extra.update(pareto=t5 - t4, sensitivity=t6_ - t5, robustness=time.perf_counter() - t6_)
    t7 = time.perf_counter()
    decision = _decide(sctx, surface, table, car, base_responses, opt, opt_responses, refinement, robustness,
                       direct, direct_responses, path, batch, ledger, outside, pareto, beyond=beyond)
    decision["flags"] += [{"kind": "sensitivity", "factors": [], "metrics": [an.F_RIDE_FROM_GRADES], "sentence": note,
                           "figures": {}} for note in sensitivity_notes]
    times = {"batch": t_batch, "confirmation": t_conf, **times_extra, "recommendation": time.perf_counter() - t7,
             "total": time.perf_counter() - t0}
    return StudyResult(study=study, design=design, batch=batch, table=table, surface=surface, optimum=opt,
                       baseline=base, table6=t6, confirmation=conf, augmented=augmented,
                       first_curvature=first_curvature, times=times, direct=direct, refinement=refinement,
                       surfaces=surfaces, pareto=pareto, sensitivity=sensitivity, robustness=robustness,
                       beyond_box=beyond, **decision)
