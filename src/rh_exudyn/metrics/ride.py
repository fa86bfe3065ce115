"""Ride features of a proving-ground event and the weight-matrix ride grades.

Features are computed from named time histories (never from Exudyn objects), SI units,
and documented in :data:`FEATURES`.  A grading file maps, for each ride metric, the
features of its own event to a 0-10 grade::

    grade_m = clip(w0_m + sum_j W[m, j] * feature_mj, 0, 10)     (higher is better)

and ``f(ride)`` aggregates the four grades with the ride weights of the programme's
targets file (:mod:`rh_exudyn.metrics.scoring`, where the balance factor and the combination
with handling live).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import signal

from rh_exudyn.metrics import comfort
from rh_exudyn.errors import SpecError
from rh_exudyn.files.grading import SCHEMA_ID as GRADING_SCHEMA
from rh_exudyn.files.grading import read_grading
from rh_exudyn.files.spec import RIDE_FEATURES, RIDE_METRICS
from rh_exudyn.files.yamlfile import dump_yaml

#: feature name -> (unit, description), declared with the grading file's keys
FEATURES: dict[str, tuple[str, str]] = RIDE_FEATURES

JERK_CUTOFF_HZ = 30.0
#: height of the occupant's head above the seat surface, m: the head centre of a seated
#: 50th-percentile adult (sitting height about 0.91 m, ISO 7250-1; the head's centre of
#: mass about 0.25 m below its top).  The head is taken as a point fixed to the body (the
#: torso's own lateral compliance is not modelled), so ``head_ay`` is the lateral specific
#: force of the body at that point: the seat's minus the roll acceleration times this height.
HEAD_ABOVE_SEAT = 0.65
SETTLING_FRACTION = 0.10


# --------------------------------------------------------------------------------------
# features
# --------------------------------------------------------------------------------------
def features(history, static_spring_force) -> dict:
    """All ride features of one run (SI), keys and units in :data:`FEATURES`.

    Parameters
    ----------
    history : rh_exudyn.sim.ride_model.TimeHistory
        Time histories of the run.
    static_spring_force : array_like, shape (4,)
        Static spring force per corner (N), removed from the spring force.
    """
    t = np.asarray(history["t"])
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    seat = np.asarray(history["seat_az"])
    aw = comfort.apply_weighting(seat, fs, "Wk")
    out = {
        "seat_aw": comfort.weighted_rms(aw),
        "seat_vdv": comfort.vdv(aw, fs),
        "seat_mtvv": _mtvv(aw, fs),
        "seat_peak": float(np.max(np.abs(seat))),
        "seat_rms": float(np.sqrt(np.mean(seat**2))),
        "seat_jerk_peak": _jerk_peak(seat, fs),
    }
    for name, col in (("pitch", "body_pitch_acc"), ("roll", "body_roll_acc")):
        acc = np.asarray(history[col])
        weighted = comfort.apply_weighting(acc, fs, "We")
        out[f"{name}_acc_we_rms"] = comfort.weighted_rms(weighted)
        out[f"{name}_acc_peak"] = float(np.max(np.abs(acc)))
        out[f"{name}_acc_vdv"] = comfort.vdv(weighted, fs)
    out.update(seat_axes(history, fs))
    head = np.asarray(history["seat_ay"]) - HEAD_ABOVE_SEAT * np.asarray(history["body_roll_acc"])
    out["head_ay_aw"] = comfort.weighted_rms(comfort.apply_weighting(head, fs, comfort.SEAT_AXIS_WEIGHTINGS["y"]))
    out["seat_av"] = comfort.vibration_total_value(
        {"x": out["seat_ax_aw"], "y": out["seat_ay_aw"], "z": out["seat_aw"],
         "rx": out["roll_acc_we_rms"], "ry": out["pitch_acc_we_rms"]})
    static = np.asarray(static_spring_force, dtype=float)
    corners = {"front": ("FL", "FR"), "rear": ("RL", "RR")}
    for axle, names in corners.items():
        idx = [0, 1] if axle == "front" else [2, 3]
        spring = np.column_stack([history[f"spring_force_{c}"] - static[i] for c, i in zip(names, idx)])
        damper = np.column_stack([history[f"damper_force_{c}"] for c in names])
        bumper = np.column_stack([history[f"bumper_force_{c}"] for c in names])
        travel = np.column_stack([history[f"travel_{c}"] for c in names])
        tyre = np.column_stack([history[f"tyre_force_{c}"] for c in names])
        lift = np.column_stack([history[f"liftoff_{c}"] for c in names]).astype(bool)
        out[f"spring_force_peak_{axle}"] = float(np.max(np.abs(spring)))
        out[f"spring_force_rms_{axle}"] = float(np.max(np.sqrt(np.mean(spring**2, axis=0))))
        out[f"damper_force_peak_{axle}"] = float(np.max(np.abs(damper)))
        out[f"damper_force_rms_{axle}"] = float(np.max(np.sqrt(np.mean(damper**2, axis=0))))
        out[f"bumper_force_peak_{axle}"] = float(np.max(bumper))
        out[f"bumper_force_rms_{axle}"] = float(np.max(np.sqrt(np.mean(bumper**2, axis=0))))
        work = np.maximum(0.0, bumper[1:] * np.diff(travel, axis=0)).sum(axis=0)
        out[f"bumper_energy_{axle}"] = float(np.max(work))
        mean = tyre.mean(axis=0)
        out[f"tyre_load_cov_{axle}"] = float(np.max(tyre.std(axis=0) / np.where(mean > 0, mean, np.inf)))
        out[f"liftoff_time_{axle}"] = float(np.max(lift.sum(axis=0)) * dt)
    out.update(pitch_after_obstacle(history))
    return out


#: shortest run whose MTVV (maximum of the 1 s running r.m.s., ISO 2631-1 6.3.1) is defined, s
MTVV_WINDOW_S = 1.0


def _mtvv(aw: np.ndarray, fs: float) -> float:
    """MTVV of a weighted signal; NaN for a run shorter than one 1 s window (its running
    r.m.s. never covers a full window, and a_w over the whole run is not the MTVV)."""
    if aw.size < int(round(MTVV_WINDOW_S * fs)):
        return float("nan")
    return float(np.max(comfort.running_rms(aw, fs, MTVV_WINDOW_S)))


def seat_axes(history, fs: float) -> dict:
    """Fore-aft (x, Wd) and lateral (y, Wd) seat-surface comfort figures: a_w and VDV of
    the ``seat_ax`` / ``seat_ay`` columns (ISO 2631-1 Table 1, seat surface)."""
    out = {}
    for axis in ("x", "y"):
        weighted = comfort.apply_weighting(np.asarray(history[f"seat_a{axis}"]), fs, comfort.SEAT_AXIS_WEIGHTINGS[axis])
        out[f"seat_a{axis}_aw"] = comfort.weighted_rms(weighted)
        out[f"seat_a{axis}_vdv"] = comfort.vdv(weighted, fs)
    return out


def _jerk_peak(seat: np.ndarray, fs: float) -> float:
    """Peak |jerk| of the seat acceleration low-passed (zero phase) at JERK_CUTOFF_HZ."""
    if seat.size < 16:
        return float("nan")
    b, a = signal.butter(2, JERK_CUTOFF_HZ / (fs / 2.0))
    smooth = signal.filtfilt(b, a, seat, padlen=min(3 * max(len(a), len(b)), seat.size - 1))
    return float(np.max(np.abs(np.gradient(smooth, 1.0 / fs))))


def pitch_after_obstacle(history) -> dict:
    """Pitch motion once the rear wheels have left the last road feature.

    The obstacle's end is the last instant the rear road input differs from its final
    value (by more than 0.1 mm).  Returns NaN-free figures; on a road that never
    settles (no flat run-out) the window is empty and the figures are 0.
    """
    t = np.asarray(history["t"])
    dt = float(t[1] - t[0])
    rear = 0.5 * (np.asarray(history["road_z_RL"]) + np.asarray(history["road_z_RR"]))
    moving = np.nonzero(np.abs(rear - rear[-1]) > 1e-4)[0]
    start = int(moving[-1]) + 1 if moving.size else 0
    pitch = np.asarray(history["body_pitch"])[start:]
    zero = {"pitch_rate_peak_after": 0.0, "pitch_overshoots_after": 0.0, "pitch_settling_time": 0.0,
            "front_rear_phase_deg": 0.0}
    if pitch.size < 32:
        return zero
    final = float(np.mean(pitch[-max(1, pitch.size // 10):]))
    dev = pitch - final
    rate = np.gradient(np.asarray(history["body_pitch"]), dt)[start:]
    peak = float(np.max(np.abs(dev)))
    threshold = SETTLING_FRACTION * peak
    # overshoots: sign changes of the deviation between excursions beyond the threshold
    big = dev[np.abs(dev) > threshold]
    overshoots = int(np.count_nonzero(np.diff(np.sign(big)) != 0)) if big.size else 0
    outside = np.nonzero(np.abs(dev) > threshold)[0]
    settling = float((outside[-1] + 1) * dt) if outside.size else 0.0
    front = 0.5 * (np.asarray(history["travel_FL"]) + np.asarray(history["travel_FR"]))[start:]
    back = 0.5 * (np.asarray(history["travel_RL"]) + np.asarray(history["travel_RR"]))[start:]
    return {"pitch_rate_peak_after": float(np.max(np.abs(rate))), "pitch_overshoots_after": float(overshoots),
            "pitch_settling_time": settling, "front_rear_phase_deg": _phase_deg(front, back, dt)}


def _phase_deg(front: np.ndarray, back: np.ndarray, dt: float) -> float:
    """Lag (deg, in (-180, 180]) of ``back`` behind ``front`` at front's dominant frequency:
    positive when the rear travel lags the front (its peaks come later), negative when it
    leads, 0 in phase."""
    f = front - front.mean()
    b = back - back.mean()
    if not np.any(f) or not np.any(b):
        return 0.0
    window = np.hanning(f.size)
    F = np.fft.rfft(f * window)
    B = np.fft.rfft(b * window)
    k = int(np.argmax(np.abs(F[1:]))) + 1
    lag = -float(np.angle(B[k] / F[k], deg=True))
    return 180.0 if lag == -180.0 else lag


# --------------------------------------------------------------------------------------
# grading
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MetricGrading:
    """One ride metric: its event, offset ``w0`` and feature weights (per SI unit), and
    ``also``: weights of the features of further events graded into the same metric
    (event name -> {feature: weight}), e.g. the head-toss road in absorption::

        grade = clip(w0 + sum_j W_j f_j + sum_e sum_j W_ej f_ej, 0, 10)
    """

    name: str
    event: str
    offset: float
    weights: dict[str, float]
    note: str = ""
    also: dict[str, dict[str, float]] = field(default_factory=dict)

    @property
    def events(self) -> tuple[str, ...]:
        """Every event this metric needs: its own first, then those of ``also``."""
        return (self.event, *self.also)

    def own_raw(self, feats: dict) -> float:
        """``w0 + sum_j W_j f_j`` of the own event's terms only, before clipping."""
        missing = [k for k in self.weights if k not in feats]
        if missing:
            raise SpecError(f"ride metric {self.name!r} needs feature(s) {missing} that the event "
                            f"{self.event!r} did not produce", key=f"metrics.{self.name}.weights")
        return float(self.offset + sum(w * feats[k] for k, w in self.weights.items()))

    def also_terms(self, others: dict | None) -> dict[str, float]:
        """Grade points of each ``also`` event, ``sum_j W_ej f_ej`` (event -> points)."""
        others = others or {}
        out = {}
        for event, weights in self.also.items():
            if event not in others:
                raise SpecError(f"ride metric {self.name!r} also grades the event {event!r}, which was not run",
                                key=f"metrics.{self.name}.also.{event}")
            feats = others[event]
            missing = [k for k in weights if k not in feats]
            if missing:
                raise SpecError(f"ride metric {self.name!r} needs feature(s) {missing} that the event "
                                f"{event!r} did not produce", key=f"metrics.{self.name}.also.{event}")
            out[event] = float(sum(w * feats[k] for k, w in weights.items()))
        return out

    def raw(self, feats: dict, others: dict | None = None) -> float:
        """``w0 + sum W f`` over the own event and every ``also`` event (``others``:
        event name -> features), before clipping."""
        return self.own_raw(feats) + sum(self.also_terms(others).values())

    def grade(self, feats: dict, others: dict | None = None) -> float:
        """The 0-10 grade (clipped)."""
        return float(np.clip(self.raw(feats, others), 0.0, 10.0))


@dataclass(frozen=True)
class Grading:
    """A grading file: one :class:`MetricGrading` per ride metric."""

    metrics: dict[str, MetricGrading]
    source: str = ""

    def metric_for_event(self, event: str) -> MetricGrading | None:
        """The metric graded on ``event`` as its own event (None if there is none)."""
        for m in self.metrics.values():
            if m.event == event:
                return m
        return None

    def metrics_also_grading(self, event: str) -> list[str]:
        """The metrics that grade ``event`` among their ``also`` events."""
        return [m.name for m in self.metrics.values() if event in m.also]

    @property
    def events(self) -> tuple[str, ...]:
        """Every event the grading needs, own events first."""
        own = [m.event for m in self.metrics.values()]
        return tuple(dict.fromkeys(own + [e for m in self.metrics.values() for e in m.also]))



def load_grading(path: str | os.PathLike | None = None) -> Grading:
    """Read a grading file (``schema: rh-exudyn/ride-grading``), strictly (keys declared in
    :mod:`rh_exudyn.files.grading`); a bare name is a bundled file (default: the bundled one)."""
    v = read_grading(path)
    metrics = {name: MetricGrading(name=m.name, event=m.event, offset=m.offset, weights=dict(m.weights), note=m.note,
                                   also={e: dict(w) for e, w in (m.also or {}).items()})
               for name, m in v.metrics.items()}
    return Grading(metrics=metrics, source=v.source)


def write_grading(grading: Grading, path: str | os.PathLike, header: str = "") -> None:
    """Write a grading file that :func:`load_grading` reads back."""
    data = {"schema": GRADING_SCHEMA, "version": 1, "metrics": {}}
    for name, m in grading.metrics.items():
        data["metrics"][name] = {"event": m.event, "offset": float(m.offset),
                                 "weights": {k: float(v) for k, v in m.weights.items()}}
        if m.also:
            data["metrics"][name]["also"] = {e: {k: float(x) for k, x in w.items()} for e, w in m.also.items()}
        if m.note:
            data["metrics"][name]["note"] = m.note
    dump_yaml(data, path, header=header)


# --------------------------------------------------------------------------------------
# one event, end to end
# --------------------------------------------------------------------------------------
def event_features(ride) -> dict:
    """Features of a finished :class:`rh_exudyn.sim.simulation.RideRun`."""
    return features(ride.history, ride.vehicle.static_spring_force)


def event_grade(ride, grading: Grading | None = None) -> tuple[str | None, float | None, dict]:
    """``(metric, grade, features)`` of a run; metric/grade None if no metric uses its event
    as its own.  For a metric that also grades further events (``also``) the grade is
    that of this event's terms only (:func:`event_report` says so); a study grades all."""
    grading = grading or load_grading()
    feats = event_features(ride)
    metric = grading.metrics.get(ride.scenario.ride_metric) or grading.metric_for_event(ride.scenario.name)
    if metric is None:
        return None, None, feats
    return metric.name, float(np.clip(metric.own_raw(feats), 0.0, 10.0)), feats


def grade_events(grading: Grading, features_by_event: dict[str, dict]) -> dict[str, float]:
    """Every ride grade from the features of all the grading's events (event -> features)."""
    out = {}
    for name, m in grading.metrics.items():
        if m.event not in features_by_event:
            raise SpecError(f"ride metric {name!r} is graded on the event {m.event!r}, which was not run",
                            key=f"metrics.{name}.event")
        out[name] = m.grade(features_by_event[m.event], features_by_event)
    return out


def nan_reasons(feats: dict, history) -> dict[str, str]:
    """Why each NaN feature of a run is NaN (feature -> one-line reason)."""
    t = np.asarray(history["t"])
    duration = float(t[-1] - t[0])
    out = {}
    for name, value in feats.items():
        if isinstance(value, float) and math.isnan(value):
            if name == "seat_mtvv":
                out[name] = (f"the run lasts {duration:.3g} s, shorter than the {MTVV_WINDOW_S:g} s running "
                             "r.m.s. window of the MTVV (ISO 2631-1 6.3.1)")
            elif name == "seat_jerk_peak":
                out[name] = f"the run has {t.size} samples, too few for the 30 Hz low-pass (16 needed)"
            else:
                out[name] = "not defined for this run"
    return out


def event_report(ride, grading: Grading | None = None) -> dict:
    """``{"features": ..., "grade": ..., "ride_metric": ...}`` for the ``ride`` command;
    ``"nan_features"`` names each NaN feature with its reason (the grade is NaN, shown
    as null, when its metric weighs one of them).  A metric that also grades further
    events gets ``"grade_excludes"`` (those events: the grade is this event's terms
    only); an event graded only inside another metric gets ``"graded_in"`` (metric ->
    grade points of this event's terms)."""
    grading = grading or load_grading()
    metric, grade, feats = event_grade(ride, grading)
    out = {"features": feats, "grade": grade}
    if metric is not None:
        out["ride_metric"] = metric
        if grading.metrics[metric].also:
            out["grade_excludes"] = list(grading.metrics[metric].also)
    inside = grading.metrics_also_grading(ride.scenario.name)
    if inside:
        out["graded_in"] = {m: grading.metrics[m].also_terms({ride.scenario.name: feats})[ride.scenario.name]
                            for m in inside}
    reasons = nan_reasons(feats, ride.history)
    if reasons:
        out["nan_features"] = reasons
    return out


def isfinite_features(feats: dict) -> bool:
    return all(math.isfinite(v) for v in feats.values())
