"""One vehicle, every ride event and the handling metrics, at each ballast: one evaluation.

This is the objective function of the study: ride grades (weight matrix over each
event's features), handling metrics and their scores, ``f(ride)``, ``f(handling)`` and
``f(optimisation)`` (eqs. 12-13 with the balance factor), per ballast and their mean.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rh_exudyn.metrics import handling
from rh_exudyn.metrics import ride
from rh_exudyn.sim import simulation
from rh_exudyn.errors import SpecError
from rh_exudyn.files.grading import check_events
from rh_exudyn.files.io import load_scenario
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics.scoring import Targets, handling_scores
from rh_exudyn.files.spec import Scenario, Vehicle

RIDE_EVENTS = ("belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch")


def load_events(folder: str | Path | None = None, grading: ride.Grading | None = None) -> list[Scenario]:
    """The ride events a grading needs (default: the bundled grading's :data:`RIDE_EVENTS`)
    from ``folder`` (``<event>.yaml`` each; default: the bundled ones)."""
    names = grading.events if grading is not None else RIDE_EVENTS
    if folder is None:
        return [load_scenario(name) for name in names]
    out = []
    for name in names:
        path = Path(folder) / f"{name}.yaml"
        if not path.exists():  # say why the file is needed, not only that it is missing
            need = [m.name for m in grading.metrics.values() if name in m.events] if grading is not None else []
            why = (f"the grading {grading.source} grades the event {name!r} in {need}" if need
                   else f"the ride events are {list(names)}")
            raise SpecError(f"file not found; {why}: expected {name}.yaml in the --scenarios folder {folder}",
                            str(path))
        out.append(load_scenario(path))
    return out


@dataclass
class BallastEvaluation:
    """Everything behind f(optimisation) at one ballast."""

    ballast: str
    grades: dict[str, float]
    features: dict[str, dict[str, float]]
    metrics: dict[str, float]
    scores: dict[str, float]
    f_ride: float
    f_handling: float
    f_optimisation: float
    handling: dict = field(default_factory=dict)
    wall_time: float = 0.0

    def responses(self) -> dict[str, float]:
        """Flat response record (for DOE tables): objective, grades, scores, metrics."""
        out = {"f_optimisation": self.f_optimisation, "f_ride": self.f_ride, "f_handling": self.f_handling}
        out.update({f"grade_{k}": v for k, v in self.grades.items()})
        out.update({f"score_{k}": v for k, v in self.scores.items()})
        out.update(self.metrics)
        for key in EXTRA_HANDLING:
            out.setdefault(key, self.handling.get(key, np.nan))
        for metric, feats in self.features.items():
            for key in FEATURE_RESPONSES:
                out[f"{metric}_{key}"] = feats[key]
        for metric, feats in self.features.items():
            for key in COMFORT_RESPONSES:
                out[f"{metric}_{key}"] = feats[key]
        return out

    def to_dict(self) -> dict:
        return {"f_ride": self.f_ride, "f_handling": self.f_handling, "f_optimisation": self.f_optimisation,
                "grades": self.grades, "scores": self.scores, "metrics": self.metrics,
                "handling": self.handling, "features": self.features}


FEATURE_RESPONSES = ("seat_aw", "seat_peak", "bumper_force_peak_front", "bumper_force_peak_rear",
                     "liftoff_time_front", "liftoff_time_rear", "pitch_rate_peak_after", "pitch_settling_time")
#: ISO 2631-1 seat comfort on every axis of the 7-DOF body, per ride metric's event: the
#: point vibration total value and the weighted r.m.s. of the axes beyond the vertical
#: (fore-aft, lateral: Wd; roll, pitch: We)
COMFORT_RESPONSES = ("seat_av", "seat_ax_aw", "seat_ay_aw", "roll_acc_we_rms", "pitch_acc_we_rms", "head_ay_aw")
EXTRA_HANDLING = ("roll_gradient_gravity_deg_per_g", "steering_sensitivity_g_per_100deg",
                  "steering_sensitivity_constant_speed_g_per_100deg", "null_gain_frequency_hz")


def also_events(grading: ride.Grading | None) -> list[str]:
    """The events graded only inside other metrics (``also``), in the grading's order."""
    if grading is None:
        return []
    own = {m.event for m in grading.metrics.values()}
    return [e for e in grading.events if e not in own]


def response_names(targets: Targets, grading: ride.Grading | None = None) -> list[str]:
    """Every response a batch row carries, in column order (see BallastEvaluation.responses);
    with ``grading``, the feature columns of its ``also`` events (``<event>_<feature>``) last."""
    out = ["f_optimisation", "f_ride", "f_handling"]
    out += [f"grade_{m}" for m in ride.RIDE_METRICS]
    out += [f"score_{k}" for k in targets.handling]
    out += list(targets.handling)
    out += [k for k in EXTRA_HANDLING if k not in targets.handling]
    out += [f"{m}_{k}" for m in ride.RIDE_METRICS for k in FEATURE_RESPONSES]
    out += [f"{m}_{k}" for m in ride.RIDE_METRICS for k in COMFORT_RESPONSES]
    out += [f"{e}_{k}" for e in also_events(grading) for k in FEATURE_RESPONSES + COMFORT_RESPONSES]
    return out


def evaluate_ballast(vehicle: Vehicle, ballast: str, events: list[Scenario], grading: ride.Grading,
                     targets: Targets, handling_mode: str = "analytic") -> BallastEvaluation:
    """Ride events + handling + scoring of ``vehicle`` at ``ballast``.

    ``handling_mode`` ``"analytic"`` scores the analytic metrics (forms from the targets
    file); ``"simulated"`` runs the virtual tests (``rh_exudyn.study.correlate``) and
    scores their metrics; the analytic record is kept beside them and the tests' wall
    time is recorded as ``handling["simulation_wall_time"]`` (s)."""
    start = time.perf_counter()
    check_events(grading, events)  # before any simulation: each event's role in the grading
    rv = resolve(vehicle, ballast)
    features, by_event = {}, {}
    for scenario in events:
        run = simulation.run(rv, scenario)
        metric, _, feats = ride.event_grade(run, grading)
        if metric is None and not grading.metrics_also_grading(scenario.name):
            raise SpecError(f"no ride metric of the grading file uses the event {scenario.name!r}",
                            grading.source or None, "metrics")
        if metric is not None:
            features[metric] = feats
        else:
            features[scenario.name] = feats
        by_event[scenario.name] = feats
        if metric is not None and grading.metrics[metric].event != scenario.name:
            by_event[grading.metrics[metric].event] = feats  # graded by the scenario's ride_metric
    missing = [m for m in ride.RIDE_METRICS if m not in features]
    if missing:
        raise SpecError(f"the events give no grade for {missing}", key="events")
    grades = ride.grade_events(grading, by_event)
    hm = handling.handling_metrics(vehicle, ballast, rv=rv, roll_gradient_model=targets.roll_gradient_model,
                                   frequency_response_model=targets.frequency_response_model)
    metrics = {k: v for k, v in hm.metrics().items() if k in targets.handling}  # the scored ones
    record = hm.to_dict()
    if handling_mode == "simulated":
        from rh_exudyn.study.virtual_handling import simulate_handling_metrics

        sim = simulate_handling_metrics(vehicle, ballast, rv=rv, analytic=hm)
        metrics = {k: sim.metrics[k] for k in metrics}
        record.update({f"simulated_{k}": v for k, v in sim.metrics.items()},
                      simulation_wall_time=sum(sim.wall_time.values()))
    elif handling_mode != "analytic":
        raise SpecError(f"expected handling 'analytic' or 'simulated', found {handling_mode!r}", key="handling")
    scores = handling_scores(metrics, targets)
    f_r = targets.f_ride(grades)
    f_h = targets.f_handling(metrics)
    return BallastEvaluation(ballast=ballast, grades=grades, features=features, metrics=metrics, scores=scores,
                             f_ride=f_r, f_handling=f_h, f_optimisation=targets.f_optimisation(f_r, f_h),
                             handling=record, wall_time=time.perf_counter() - start)


def evaluate(vehicle: Vehicle, events: list[Scenario], grading: ride.Grading, targets: Targets,
             ballasts: list[str] | None = None) -> dict:
    """Evaluate at every ballast: ``{"by_ballast": {name: BallastEvaluation}, "f_optimisation_mean": ...}``."""
    ballasts = ballasts or list(vehicle.ballasts)
    by = {b: evaluate_ballast(vehicle, b, events, grading, targets) for b in ballasts}
    return {"by_ballast": by, "f_optimisation_mean": float(np.mean([e.f_optimisation for e in by.values()]))}
