"""A study file: factors, noise, design, response; and the whole study end to end.

``rh-exudyn study STUDY --out DIR`` = design -> batch (results.csv, manifest.json) ->
response surface with backward elimination -> robust optimum -> confirmation runs at
every noise level -> ``report.md`` with tables and plots.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import time

from rh_exudyn.study import doe
from rh_exudyn.metrics import ride
from rh_exudyn import units
from rh_exudyn.study.batch import Context, Task, run_batch
from rh_exudyn.errors import SpecError
from rh_exudyn.files.bundled import is_bare_name, locate
from rh_exudyn.study.evaluate import evaluate_ballast, response_names
from rh_exudyn.study.factors import Factor, apply, check_parameter
from rh_exudyn.files.io import Node, load_scenario, load_vehicle, load_yaml
from rh_exudyn.study.optimize import predict as surface_at
from rh_exudyn.study.optimize import direct_search, maximise, noise_table
from rh_exudyn.study.rsm import fit, read_results
from rh_exudyn.metrics.scoring import load_targets

STUDY_SCHEMA = "rh-exudyn/study"

#: leaf parameter name -> unit dimension of its natural value (``mode: set``)
PARAMETER_DIMENSIONS = {
    "rate": "stiffness", "added_wheel_rate": "stiffness", "torsional_stiffness": "torsional_stiffness",
    "diameter": "length", "active_length": "length", "lever_arm": "length", "clearance": "length",
    "contact_length": "length", "track": "length", "roll_centre_height": "length",
    "pressure": "pressure", "shear_modulus": "pressure", "unsprung_mass": "mass", "sprung_mass": "mass",
    "installation_ratio": "dimensionless", "ratio": "dimensionless", "scale": "dimensionless",
    "damping": "damping", "column_compliance": "steer_torque_compliance",
}


@dataclass(frozen=True)
class Study:
    """A parsed study file (paths resolved, values SI)."""

    name: str
    path: str
    vehicle_path: str
    targets_path: str
    grading_path: str
    event_paths: tuple[str, ...]
    factors: tuple[Factor, ...]
    noise_name: str
    noise_levels: tuple[str, ...]
    design_type: str
    resolution: int | None
    generators: object
    center_points: int
    seed: int
    augment: bool
    response: str
    alpha: float
    robust: str
    k: float

    def inputs(self) -> dict[str, str]:
        """Every input file by role (for the manifest's hashes)."""
        out = {"study": self.path, "vehicle": self.vehicle_path, "targets": self.targets_path,
               "grading": self.grading_path}
        out.update({f"event:{Path(p).stem}": p for p in self.event_paths})
        return out


def _display(value, dim: str) -> tuple[str, float]:
    """Display unit and its SI factor from how the file wrote a value."""
    if isinstance(value, str):
        unit = value.strip().split(None, 1)[1] if len(value.strip().split(None, 1)) == 2 else ""
        if unit in units.UNITS[dim]:
            return unit, units.UNITS[dim][unit]
    return "", 1.0


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate a study file (``schema: rh-exudyn/study``); a bare name is a bundled one."""
    path = str(locate(path, "study"))
    top = Node(load_yaml(path), path)
    schema = top.raw("schema")
    if schema != STUDY_SCHEMA:
        raise top.error("schema", f"expected {STUDY_SCHEMA!r}, got {schema!r}")
    if top.raw("version") != 1:
        raise top.error("version", f"expected 1, got {top.data.get('version')!r}")
    base = os.path.dirname(os.path.abspath(path))

    def rel(p, kind):
        if is_bare_name(p):  # a bundled file by name
            return str(locate(p, kind, key=kind))
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))

    name = top.string("name")
    top.raw("description", "")
    vehicle_path = rel(top.string("vehicle"), "vehicle")
    targets_path = rel(top.string("targets"), "targets")
    grading_path = rel(top.string("grading"), "grading")
    events_raw = top.raw("events")
    if not isinstance(events_raw, list) or not events_raw or not all(isinstance(e, str) for e in events_raw):
        raise top.error("events", f"expected a list of scenario files, got {events_raw!r}")
    event_paths = tuple(rel(e, "scenario") for e in events_raw)

    raw_factors = top.raw("factors")
    if not isinstance(raw_factors, list) or not raw_factors:
        raise top.error("factors", "expected a non-empty list of factors")
    factors = []
    for i, item in enumerate(raw_factors):
        fn = Node(item, path, f"factors[{i}]")
        fname = fn.string("name")
        parameter = fn.string("parameter")
        mode = fn.string("mode", default="set", choices=("set", "relative"))
        leaf = parameter.rsplit(".", 1)[-1]
        dim = "dimensionless" if mode == "relative" else PARAMETER_DIMENSIONS.get(leaf)
        if dim is None:
            raise fn.error("parameter", f"no known unit for the vehicle parameter {leaf!r}; expected one of "
                                        f"{sorted(PARAMETER_DIMENSIONS)}")
        low = fn.quantity("low", dim)
        high = fn.quantity("high", dim)
        if not high > low:
            raise fn.error("high", f"expected high > low, got low {fn.data['low']!r}, high {fn.data['high']!r}")
        unit, scale = _display(fn.data["low"], dim)
        label = fn.string("label", default=fname)
        fn.done()
        factors.append(Factor(name=fname, parameter=parameter, low=low, high=high, label=label, unit=unit,
                              display_scale=scale, mode=mode))
    names = [f.name for f in factors]
    if len(set(names)) != len(names):
        raise top.error("factors", f"factor names must be unique, got {names}")

    noise = top.node("noise")
    noise_name = noise.string("name")
    levels = noise.raw("levels")
    if not isinstance(levels, list) or len(levels) != 2 or not all(isinstance(v, str) for v in levels):
        raise noise.error("levels", f"expected two ballast names (coded -1, +1), got {levels!r}")
    noise.done()

    d = top.node("design")
    design_type = d.string("type", choices=("fractional_factorial", "full_factorial", "face_centred_composite"))
    resolution = d.integer("resolution", default=None, lo=3) if d.has("resolution") else None
    generators = d.raw("generators", None)
    center = d.integer("center_points", default=0, lo=0)
    seed = d.integer("seed", default=0, lo=0)
    augment = d.boolean("augment", default=True)
    d.done()
    response = top.string("response", default="f_optimisation")
    r = top.optional_node("rsm")
    alpha = 0.05
    if r is not None:
        alpha = r.quantity("alpha", "dimensionless", default=0.05, lo=0, hi=1, lo_open=True, hi_open=True)
        r.done()
    o = top.optional_node("optimisation")
    robust, k = "mean", 1.0
    if o is not None:
        robust = o.string("robust", default="mean", choices=("mean", "worst", "mean-kstd"))
        k = o.quantity("k", "dimensionless", default=1.0, lo=0)
        o.done()
    top.done()
    return Study(name=name, path=path, vehicle_path=vehicle_path, targets_path=targets_path,
                 grading_path=grading_path, event_paths=event_paths, factors=tuple(factors),
                 noise_name=noise_name, noise_levels=tuple(levels), design_type=design_type,
                 resolution=resolution, generators=generators, center_points=center, seed=seed,
                 augment=augment, response=response, alpha=alpha, robust=robust, k=k)


def inner_design(study: Study) -> doe.Design:
    """The control-factor design of the study (coded, checked)."""
    names = [f.name for f in study.factors]
    if study.design_type == "full_factorial":
        return doe.full_factorial(names, n_center=study.center_points)
    if study.design_type == "face_centred_composite":
        return doe.face_centred_composite(names, n_center=max(1, study.center_points))
    return doe.fractional_factorial(names, generators=study.generators, resolution=study.resolution,
                                    n_center=study.center_points)


def crossed_design(study: Study) -> doe.Design:
    """Inner design crossed with the noise factor, run order randomised by the seed."""
    crossed = doe.cross(inner_design(study), study.noise_name)
    return doe.randomise(crossed, study.seed) if study.seed else crossed


def design_record(design: doe.Design) -> dict:
    """JSON-able description of a design (for ``rh-exudyn design`` and the manifest)."""
    aliases = {k: v for k, v in design.aliases.items() if v}
    return {"factors": list(design.names), "runs": design.coded.tolist(), "std_order": design.std_order.tolist(),
            "resolution": design.resolution, "generators": design.generators_named,
            "generators_letters": design.generators, "defining_relation": design.defining_relation,
            "aliases": aliases, "kind": design.kind, "n_runs": design.n_runs, "noise": list(design.noise),
            "seed": design.seed}


@dataclass
class StudyContext:
    """Everything loaded for running a study."""

    study: Study
    vehicle: object
    targets: object
    grading: object
    events: list

    def check(self) -> None:
        """Fail early on a factor that names no numeric vehicle parameter or an unknown ballast."""
        for i, f in enumerate(self.study.factors):
            try:
                check_parameter(self.vehicle, f)
            except SpecError as exc:
                raise SpecError(exc.detail, self.study.path, f"factors[{i}].parameter") from None
        for lvl in self.study.noise_levels:
            if lvl not in self.vehicle.ballasts:
                raise SpecError(f"unknown ballast {lvl!r}; the vehicle has {sorted(self.vehicle.ballasts)}",
                                self.study.path, "noise.levels")


def load_context(study: Study) -> StudyContext:
    ctx = StudyContext(study=study, vehicle=load_vehicle(study.vehicle_path),
                       targets=load_targets(study.targets_path), grading=ride.load_grading(study.grading_path),
                       events=[load_scenario(p) for p in study.event_paths])
    ctx.check()
    return ctx


# --------------------------------------------------------------------------------------
# running a study
# --------------------------------------------------------------------------------------
def tasks_for(study: Study, coded_rows, std_orders) -> list[Task]:
    """One task per crossed design row; the last column is the coded noise level."""
    k = len(study.factors)
    out = []
    for so, row in zip(std_orders, coded_rows):
        noise_coded = float(row[k])
        level = study.noise_levels[0] if noise_coded < 0 else study.noise_levels[1]
        out.append(Task(run_id=int(so), std_order=int(so), coded=tuple(float(v) for v in row[:k]),
                        noise_level=level, noise_coded=noise_coded))
    return out


def axial_rows(study: Study) -> np.ndarray:
    """The 2k axial points (one factor at -1 or +1, the others at 0) crossed with the noise:
    added to a two-level design they make it a face-centred composite."""
    k = len(study.factors)
    axial = np.zeros((2 * k, k))
    for i in range(k):
        axial[2 * i, i], axial[2 * i + 1, i] = -1.0, 1.0
    return np.vstack([np.column_stack([axial, np.full(2 * k, lvl)]) for lvl in (-1.0, 1.0)])


def _batch_context(sctx: StudyContext) -> Context:
    return Context(vehicle=sctx.vehicle, factors=sctx.study.factors, events=tuple(sctx.events),
                   grading=sctx.grading, targets=sctx.targets)


def execute(study: Study, out, *, workers=None, executor="process", scheduler=None, resume=False, quiet=False,
            extra_rows=None, sctx: StudyContext | None = None):
    """Run the study's batch (plus ``extra_rows``, coded, crossed); returns (context, design, summary)."""
    if workers is not None and workers < 1:
        raise SpecError(f"expected --workers >= 1, got {workers}", key="--workers")
    sctx = sctx or load_context(study)
    design = crossed_design(study)
    tasks = tasks_for(study, design.coded, design.std_order)
    record = design_record(design)
    if extra_rows is not None and len(extra_rows):
        first = int(np.max(design.std_order)) + 1
        tasks += tasks_for(study, extra_rows, range(first, first + len(extra_rows)))
        record["augmented_runs"] = np.asarray(extra_rows).tolist()
    info = {"factor_names": [f.name for f in study.factors], "noise_name": study.noise_name,
            "response_names": response_names(sctx.targets)}
    summary = run_batch(_batch_context(sctx), tasks, out, header_info=info, executor=executor, workers=workers,
                        scheduler=scheduler, resume=resume, quiet=quiet, inputs=study.inputs(),
                        design_record=record, seeds={"design": study.seed})
    return sctx, design, summary


def confirm(sctx: StudyContext, coded: dict[str, float]) -> dict[str, float]:
    """Simulated response at every noise level for a coded point (controls; missing = 0)."""
    study = sctx.study
    levels = np.array([coded.get(f.name, 0.0) for f in study.factors])
    vehicle = apply(sctx.vehicle, study.factors, levels)
    return {level: evaluate_ballast(vehicle, level, sctx.events, sctx.grading, sctx.targets).responses()[
        study.response] for level in study.noise_levels}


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
    direct: object = None  # optimize.DirectResult of the search on the simulation, if run


def run_study(study: Study, out, *, workers=None, executor="process", scheduler=None, resume=False,
              quiet=False, direct_evaluations: int = 0) -> StudyResult:
    """Design -> batch -> surface -> (axial augmentation if curved) -> optimum -> confirmation.

    When the design is a two-level fraction with centre points whose curvature test is
    significant and ``design.augment`` is on (the default), the 2k axial points are run
    at every noise level, which makes the design a face-centred composite, and the
    surface is refitted with its pure quadratic terms (sequential experimentation,
    Myers and Montgomery): a bilinear surface cannot place an optimum when the response
    curves.

    With ``direct_evaluations > 0`` a bounded direct search on the simulation itself
    (mean of the response over the noise levels) starts from the surface's optimum and
    uses at most that many evaluations, each one run at every noise level.
    """
    t0 = time.perf_counter()
    sctx, design, batch = execute(study, out, workers=workers, executor=executor, scheduler=scheduler,
                                  resume=resume, quiet=quiet)
    table = read_results(Path(out) / "results.csv", study.response)
    surface = fit(table, study.alpha)
    first_curvature = surface.curvature
    augmented = False
    if (study.augment and study.design_type != "face_centred_composite" and first_curvature is not None
            and first_curvature.significant):
        _, design, batch = execute(study, out, workers=workers, executor=executor, scheduler=scheduler,
                                   resume=True, quiet=quiet, extra_rows=axial_rows(study), sctx=sctx)
        table = read_results(Path(out) / "results.csv", study.response)
        surface = fit(table, study.alpha)
        augmented = True
    t_batch = time.perf_counter() - t0
    noise = study.noise_name
    opt = maximise(surface, noise, robust=study.robust, k=study.k, seed=study.seed)
    base = surface_at(surface, {}, noise, robust=study.robust, k=study.k)
    t6 = noise_table(surface, {"baseline (coded 0)": {}, "optimum": opt}, noise, robust=study.robust, k=study.k)
    t1 = time.perf_counter()
    sim_base, sim_opt = confirm(sctx, {}), confirm(sctx, opt.coded)
    t_conf = time.perf_counter() - t1
    mean_base = float(np.mean(list(sim_base.values())))
    mean_opt = float(np.mean(list(sim_opt.values())))
    conf = {"baseline": sim_base, "optimum": sim_opt, "baseline_mean": mean_base, "optimum_mean": mean_opt,
            "gain": mean_opt - mean_base,
            "gain_percent": 100.0 * (mean_opt - mean_base) / mean_base if mean_base else None}
    direct = None
    if direct_evaluations > 0:
        names = [f.name for f in study.factors]
        t2 = time.perf_counter()
        direct = direct_search(lambda x: float(np.mean(list(confirm(sctx, dict(zip(names, x))).values()))),
                               [opt.coded.get(n, 0.0) for n in names], max_evaluations=direct_evaluations)
        conf["direct"] = {"coded": dict(zip(names, direct.x.tolist())), "simulated_mean": direct.value,
                          "evaluations": direct.evaluations, "gain_over_baseline": direct.value - mean_base,
                          "wall_time": time.perf_counter() - t2}
    times = {"batch": t_batch, "confirmation": t_conf, "total": time.perf_counter() - t0}
    return StudyResult(study=study, design=design, batch=batch, table=table, surface=surface, optimum=opt,
                       baseline=base, table6=t6, confirmation=conf, augmented=augmented,
                       first_curvature=first_curvature, times=times, direct=direct)
