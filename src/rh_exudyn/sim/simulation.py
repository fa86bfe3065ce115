"""One ride run: a vehicle at a ballast over a scenario's road, and its summary.

Joins the pieces: scenario -> road profile -> enveloped corner inputs (rear wheels
``L / V`` behind the front) -> Exudyn model -> time histories -> summary figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rh_exudyn.sim import model
from rh_exudyn.sim import road
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import MIN_STEPS
from rh_exudyn.files.resolve import ResolvedVehicle, resolve
from rh_exudyn.files.spec import CORNERS, Scenario, Vehicle

#: settling time simulated after the rear axle leaves a measured (CSV) profile, s
CSV_SETTLE_TIME = 1.0
#: longest run accepted (steps); beyond it a run is almost certainly a unit mistake
MAX_STEPS = 20_000_000
#: slowest speed accepted, m/s (0.1 km/h)
MIN_SPEED = 0.1 / 3.6


def check_duration(duration: float, key: str = "--duration", time_step: float | None = None) -> float:
    """A simulated duration must be a finite number > 0 s (and, given the step, last at
    least MIN_STEPS steps)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise SpecError(f"expected a duration > 0 s (finite), got {duration!r}", key=key)
    if time_step is not None and duration / time_step < MIN_STEPS:
        raise SpecError(f"expected a duration of at least {MIN_STEPS} time steps ({MIN_STEPS * time_step:g} s), "
                        f"got {duration:g} s", key=key)
    return float(duration)


@dataclass(frozen=True)
class RideRun:
    """A finished ride run: inputs and time histories."""

    vehicle: ResolvedVehicle
    scenario: Scenario
    history: model.TimeHistory
    profile: road.RoadProfile


def csv_scenario(path: str, speed: float, *, duration: float | None = None, time_step: float = 5e-4,
                 enveloping: str = "tandem", wheelbase: float | None = None) -> Scenario:
    """A scenario over a measured road CSV (columns x, z_left, z_right in m).

    Without ``duration`` the run lasts until the rear axle has left the profile plus
    :data:`CSV_SETTLE_TIME`.
    """
    if not math.isfinite(speed) or not speed >= MIN_SPEED:
        raise SpecError(f"expected a speed >= {MIN_SPEED * 3.6:g} km/h, got {speed * 3.6:g} km/h", key="--speed")
    if duration is not None:
        check_duration(duration, time_step=time_step)
    profile = road.from_csv(path)
    if duration is None:
        extra = wheelbase or 0.0
        duration = (profile.x[-1] - profile.x[0] + extra) / speed + CSV_SETTLE_TIME
    return Scenario(name=f"csv:{path}", speed=speed, duration=duration, time_step=time_step, seed=0,
                    road_kind="csv", road_params={"path": str(path)}, enveloping=enveloping, source=str(path))


def build_profile(scenario: Scenario) -> road.RoadProfile:
    """The scenario's road profile."""
    try:
        return road.generate(scenario.road_kind, **scenario.road_params)
    except SpecError as exc:
        if exc.file is None and scenario.source and scenario.road_kind != "csv":
            raise SpecError(exc.detail, scenario.source, f"road.{exc.key}" if exc.key else "road") from None
        raise


def corner_inputs(vehicle: ResolvedVehicle, scenario: Scenario, profile: road.RoadProfile,
                  enveloping: str | None = None):
    """Times and road inputs ``(t, z, zdot)`` for the run; ``z``/``zdot`` are (n + 1, 4)."""
    ratio = scenario.duration / scenario.time_step
    if not math.isfinite(ratio) or ratio > MAX_STEPS:
        raise SpecError(f"{scenario.duration:g} s at a {scenario.time_step:g} s step is more than {MAX_STEPS} steps",
                        scenario.source or None, "duration")
    steps = max(1, int(round(ratio)))
    if steps < MIN_STEPS:
        raise SpecError(f"the run must last at least {MIN_STEPS} time steps ({MIN_STEPS * scenario.time_step:g} s), "
                        f"got {scenario.duration:g} s", scenario.source or None, "duration")
    t = np.arange(steps + 1) * scenario.time_step
    method = scenario.enveloping if enveloping is None else enveloping
    lengths = (vehicle.corners[0].contact_length, vehicle.corners[2].contact_length)
    z, zd = road.corner_inputs(profile, speed=scenario.speed, wheelbase=vehicle.wheelbase, t=t,
                               contact_length=lengths, enveloping=method)
    return t, z, zd


def run(vehicle: Vehicle | ResolvedVehicle, scenario: Scenario, ballast: str = "kerb_2front", *,
        duration: float | None = None, enveloping: str | None = None,
        solver: model.SolverSettings = model.SolverSettings()) -> RideRun:
    """Simulate ``vehicle`` at ``ballast`` over ``scenario``.

    ``duration`` (s) shortens or lengthens the scenario; ``enveloping`` overrides its
    enveloping method (``"none"`` feeds the raw profile, point contact).
    """
    rv = vehicle if isinstance(vehicle, ResolvedVehicle) else resolve(vehicle, ballast)
    if duration is not None:
        scenario = replace(scenario, duration=check_duration(duration, time_step=scenario.time_step))
    if enveloping is not None:
        scenario = replace(scenario, enveloping=enveloping)
    profile = build_profile(scenario)
    _, z, zd = corner_inputs(rv, scenario, profile)
    history = model.simulate(rv, z, zd, scenario.time_step, scenario.name, solver)
    return RideRun(vehicle=rv, scenario=scenario, history=history, profile=profile)


def summary(ride: RideRun) -> dict:
    """Headline figures of a run (SI): seat acceleration, peak forces, lift-off, travel."""
    h, rv, sc = ride.history, ride.vehicle, ride.scenario
    dt = sc.time_step
    seat = h["seat_az"]
    out = {
        "vehicle": rv.name,
        "ballast": rv.ballast,
        "scenario": sc.name,
        "ride_metric": sc.ride_metric,
        "speed": sc.speed,
        "duration": float(h.t[-1]),
        "time_step": dt,
        "enveloping": sc.enveloping,
        "seat_az_peak": float(np.max(np.abs(seat))),
        "seat_az_rms": float(np.sqrt(np.mean(seat**2))),
        "body_pitch_acc_peak": float(np.max(np.abs(h["body_pitch_acc"]))),
        "body_roll_acc_peak": float(np.max(np.abs(h["body_roll_acc"]))),
        "corners": {},
    }
    static_spring = rv.static_spring_force
    for i, c in enumerate(CORNERS):
        travel = h[f"travel_{c}"]
        lift = h[f"liftoff_{c}"].astype(bool)
        out["corners"][c] = {
            "spring_force_peak": float(np.max(np.abs(h[f"spring_force_{c}"]))),
            "spring_force_dynamic_peak": float(np.max(np.abs(h[f"spring_force_{c}"] - static_spring[i]))),
            "damper_force_peak": float(np.max(np.abs(h[f"damper_force_{c}"]))),
            "bumper_force_peak": float(np.max(h[f"bumper_force_{c}"])),
            "rebound_force_peak": float(np.max(-h[f"rebound_force_{c}"])),
            "tyre_force_peak": float(np.max(h[f"tyre_force_{c}"])),
            "tyre_force_min": float(np.min(h[f"tyre_force_{c}"])),
            "travel_max_compression": float(np.max(travel)),
            "travel_max_extension": float(-np.min(travel)),
            "bump_clearance_static": float(rv.bump_clearance[i]),
            "liftoff_time": float(np.count_nonzero(lift) * dt),
        }
        cor = rv.corners[i]
        beyond_bump = float(np.max(travel)) - rv.bump_clearance[i] - cor.bumper_curve.x[-1]
        beyond_rebound = float(-np.min(travel)) - rv.rebound_clearance[i] - cor.rebound_curve.x[-1]
        out["corners"][c]["beyond_curves"] = bool(beyond_bump > 0 or beyond_rebound > 0)
    out["liftoff"] = any(v["liftoff_time"] > 0 for v in out["corners"].values())
    out["beyond_curves"] = [c for c, v in out["corners"].items() if v["beyond_curves"]]
    return out
