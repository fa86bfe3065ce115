"""What every stage of a study shares: the study file read with the study layer's checks,
its files loaded (:class:`StudyContext`), its designs and the batch tasks and context.

:mod:`rh_exudyn.study.pipeline` (the whole study) and :mod:`rh_exudyn.study.analyses`
(the stages after the batch) both build on this module, so neither imports the other's
internals.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files import study as files_study
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.files.spec import Study
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import ride
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.sim import simulation
from rh_exudyn.study import doe, results
from rh_exudyn.study.batch import Context, Task
from rh_exudyn.study.evaluate import response_names
from rh_exudyn.study.factors import check_parameter

STUDY_SCHEMA = files_study.SCHEMA_ID
#: most simulations (design rows x noise levels) a study may ask for
MAX_RUNS = 4096


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate a study file (``schema: rh-exudyn/study``); a bare name is a bundled one.

    The keys and the checks against the files it names are those of
    :mod:`rh_exudyn.files.study`; here, what needs the study layer: the response must be
    a results column, factor and noise names must not collide with results columns,
    and the design must stay within :data:`MAX_RUNS` simulations.
    """
    study = files_study.load_study(path)
    vehicle = load_vehicle(study.vehicle_path)
    for level in study.noise_levels:  # the relational checks: static equilibrium at every noise level
        resolve(vehicle, level)
    responses = response_names(load_targets(study.targets_path))
    if study.response not in responses:
        shown = ", ".join(responses[:12])
        raise SpecError(f"expected a response among the results columns ({shown}, ... {len(responses)} in all: "
                        f"the header of results.csv), got {study.response!r}", study.path, "response")
    if not maximisable(study.response):
        raise SpecError(f"expected a response the study can maximise (f_optimisation, f_ride, f_handling, a "
                        f"grade_* or a score_*: higher is better), got {study.response!r}, a physical metric "
                        "whose better direction the study cannot know (to optimise it, score it in a targets "
                        "file and use its score_* column)", study.path, "response")
    factor_names = [f.name for f in study.factors]
    header = results.header(study.factors, study.noise_name, responses)
    for i, name in enumerate(factor_names):
        if name in header:  # its own columns are coded_<name> and <name>_<unit>
            raise SpecError(f"a factor name must not be a results column name, got {name!r}", study.path,
                            f"factors[{i}].name")
    if header.count(study.noise_name) > 1:
        raise SpecError(f"the noise name must not be a results column name, got {study.noise_name!r}",
                        study.path, "noise.name")
    k, levels = len(study.factors), len(study.noise_levels)
    runs = 2 ** k + (2 * k if study.design_type == "face_centred_composite" else 0) + study.centre_points
    if study.design_type == "fractional_factorial" and runs * levels > MAX_RUNS:
        runs = inner_design(study).n_runs  # at most 2^15 rows (files.study.MAX_FACTORS): cheap to build
    total = runs * levels
    if total > MAX_RUNS:
        raise SpecError(f"expected a design of at most {MAX_RUNS} simulations, got {runs} rows x "
                        f"{len(study.noise_levels)} noise levels = {total}", study.path, "design")
    for event in study.event_paths:  # every road builds (the generators' relational checks), before any run
        simulation.build_profile(load_scenario(event))
    return study


def maximisable(response: str) -> bool:
    """A response the study maximises: the objectives, the 0-10 grades and scores (higher is better)."""
    return response in ("f_optimisation", "f_ride", "f_handling") or response.startswith(("grade_", "score_"))


#: library argument of rh_exudyn.study.doe -> the study-file key it comes from
_DESIGN_KEYS = {"n_centre": "design.centre_points", "names": "factors", "generators": "design.generators",
                "resolution": "design.resolution", "levels": "noise.levels"}


def inner_design(study: Study) -> doe.Design:
    """The control-factor design of the study (coded, checked); errors name the study file's key."""
    names = [f.name for f in study.factors]
    try:
        if study.design_type == "full_factorial":
            return doe.full_factorial(names, n_centre=study.centre_points)
        if study.design_type == "face_centred_composite":
            return doe.face_centred_composite(names, n_centre=max(1, study.centre_points))
        return doe.fractional_factorial(names, generators=study.generators, resolution=study.resolution,
                                        n_centre=study.centre_points)
    except SpecError as exc:
        if exc.file:
            raise
        raise SpecError(exc.detail, study.path, _DESIGN_KEYS.get(exc.key, "design")) from None


def crossed_design(study: Study) -> doe.Design:
    """Inner design crossed with the noise factor, run order randomised by the seed."""
    try:
        crossed = doe.cross(inner_design(study), study.noise_name)
    except SpecError as exc:
        if exc.file:
            raise
        raise SpecError(exc.detail, study.path, _DESIGN_KEYS.get(exc.key, "design")) from None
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
        coded_noise = float(row[k])
        level = study.noise_levels[0] if coded_noise < 0 else study.noise_levels[1]
        out.append(Task(run_id=int(so), std_order=int(so), coded=tuple(float(v) for v in row[:k]),
                        noise_level=level, coded_noise=coded_noise))
    return out


def axial_rows(study: Study) -> np.ndarray:
    """The 2k axial points (one factor at -1 or +1, the others at 0) crossed with the noise:
    added to a two-level design they make it a face-centred composite."""
    k = len(study.factors)
    axial = doe.axial_points(k)
    return np.vstack([np.column_stack([axial, np.full(2 * k, lvl)]) for lvl in (-1.0, 1.0)])


def batch_context(sctx: StudyContext) -> Context:
    """The batch's context of a loaded study: the car, the factors, events, grading, targets."""
    return Context(vehicle=sctx.vehicle, factors=sctx.study.factors, events=tuple(sctx.events),
                   grading=sctx.grading, targets=sctx.targets, handling=sctx.study.handling)
