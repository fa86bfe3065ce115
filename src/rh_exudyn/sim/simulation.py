"""One ride run: a vehicle at a ballast over a scenario's road, and its summary.

Joins the pieces: scenario -> road profile (or, for an OpenCRG surface, one profile per
axle on the vehicle's own wheel lines) -> enveloped corner inputs (rear wheels ``L / V``
behind the front) -> Exudyn model -> time histories -> summary figures.

It also owns the guards that keep a run from passing garbage off as a result: speed
inside physical bounds, a time step fine enough for the model's highest natural
frequency (:func:`check_time_step`), and results inside bounds derived from the vehicle
(:func:`check_physical`: travel far past the bumper or rebound-stop curve, link forces
far past the curves' range).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np

from rh_exudyn.sim import linear
from rh_exudyn.sim import ride_model
from rh_exudyn.sim import road
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files import scenario as scenario_file
from rh_exudyn.files.io import MIN_STEPS
from rh_exudyn.mechanics.resolve import ROAD_START_KEY, ResolvedVehicle, resolve
from rh_exudyn.files.spec import CORNERS, Scenario, Vehicle

#: settling time simulated after the rear axle leaves a measured (CSV) profile, s
CSV_SETTLE_TIME = 1.0
#: longest run accepted (steps); beyond it a run is almost certainly a unit mistake
MAX_STEPS = 20_000_000
#: slowest and fastest speed accepted, m/s (0.1 .. 400 km/h), declared with the scenario file's ``speed``
MIN_SPEED, MAX_SPEED = scenario_file.MIN_SPEED, scenario_file.MAX_SPEED
#: largest omega_max * h accepted, omega_max the model's highest undamped natural
#: frequency (rad/s) and h the time step (s).  Generalized-alpha (spectral radius 0.9) is
#: second-order accurate: the dynamic tyre-force peak of the wheel-hop response to a road
#: step is 0.4 % off a converged run at omega h = 0.1, 2.4 % at 0.3, 5.7 % at 0.5, 17 % at
#: 1.0 and 40 % at 2.0 (bundled car, docs/model.md "Time step";
#: tests/test_guards.py::test_time_step_bound_measurement)
OMEGA_H_MAX = 0.3
#: travel accepted past the end of the bumper / rebound-stop curve (beyond the curve's
#: own length past its end), m: "far past the curve", a run that went there diverged or
#: was fed an absurd input (a road in mm)
TRAVEL_ALLOWANCE = 0.05
#: a link force (spring, damper, bumper, rebound stop, anti-roll, tyre) beyond this many
#: times the largest force the vehicle's curves define (or the corner's static load) is
#: not a result
FORCE_FACTOR = 10.0


def check_duration(duration: float, key: str = "duration", time_step: float | None = None) -> float:
    """A simulated duration must be a finite number > 0 s (and, given the step, last at
    least MIN_STEPS steps)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise SpecError(f"expected a duration > 0 s (finite), got {duration!r}", key=key)
    if time_step is not None and duration / time_step < MIN_STEPS:
        raise SpecError(f"expected a duration of at least {MIN_STEPS} time steps ({MIN_STEPS * time_step:g} s), "
                        f"got {duration:g} s", key=key)
    return float(duration)


def check_speed(speed: float, *, file: str | None = None, key: str = "speed") -> float:
    """A forward speed must lie in [MIN_SPEED, MAX_SPEED] m/s (0.1 .. 400 km/h)."""
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and MIN_SPEED <= speed <= MAX_SPEED):
        shown = f"{speed * 3.6:g} km/h" if isinstance(speed, (int, float)) else repr(speed)
        raise SpecError(f"expected a speed >= {MIN_SPEED * 3.6:g} km/h and <= {MAX_SPEED * 3.6:g} km/h, found {shown}",
                        file, key)
    return float(speed)


_COORDS = ("body heave", "body roll", "body pitch", "wheel hop FL", "wheel hop FR", "wheel hop RL",
           "wheel hop RR")


def highest_mode(rv: ResolvedVehicle) -> tuple[float, str]:
    """The highest undamped natural frequency of the linearised model (Hz) and the
    coordinate that dominates it (largest share of the mode's kinetic energy), e.g.
    ``(14.2, "wheel hop FL")``; from :mod:`rh_exudyn.sim.linear`.  A model with an unstable
    mode (NaN frequency) is refused: no step can be sized for it and it must not be run."""
    f_hz, shapes = linear.modes(rv)
    if not np.all(np.isfinite(f_hz)):
        raise SpecError(f"expected a vehicle stable about its static position, found {int(np.sum(~np.isfinite(f_hz)))} "
                        f"divergent mode(s) of the linearised model (negative stiffness eigenvalue) at ballast "
                        f"{rv.ballast}", key=f"ballasts.{rv.ballast}")
    v = shapes[:, -1]
    energy = v * (linear.mass_matrix(rv) @ v)
    return float(f_hz[-1]), _COORDS[int(np.argmax(np.abs(energy)))]


def check_time_step(rv: ResolvedVehicle, time_step: float, *, file: str | None = None,
                    key: str = "time_step") -> float:
    """Refuse a time step too coarse for the model's highest natural frequency.

    Generalized-alpha loses accuracy on a mode as omega h grows (period elongation and
    numerical damping): a step with ``2 pi f_max h > OMEGA_H_MAX`` is refused with the
    mode named.  Returns omega_max h.
    """
    f_max, label = highest_mode(rv)
    wh = 2.0 * math.pi * f_max * time_step
    if not wh <= OMEGA_H_MAX:
        h_max = OMEGA_H_MAX / (2.0 * math.pi * f_max)
        raise SpecError(f"expected a time step <= {h_max:.3g} s for this vehicle: its highest natural frequency "
                        f"is {f_max:.4g} Hz ({label}, at ballast {rv.ballast}) and generalized-alpha needs "
                        f"omega h <= {OMEGA_H_MAX:g} there; found {time_step:g} s (omega h = {wh:.3g})", file, key)
    return wh


def physical_bounds(rv: ResolvedVehicle) -> dict[str, np.ndarray]:
    """Bounds a run's results must stay inside, per corner (FL, FR, RL, RR), SI.

    ``compression`` / ``extension``: travel from this ballast's static position, m -
    the clearance, plus the curve's length, plus as much again (at least
    :data:`TRAVEL_ALLOWANCE`) past its end.  ``force``: :data:`FORCE_FACTOR` times the
    largest of the bumper, rebound-stop and damper curves' forces and the static corner
    load, N.
    """
    comp, ext, force = [], [], []
    for i, c in enumerate(rv.corners):
        lb, lr = float(c.bumper_curve.x[-1]), float(c.rebound_curve.x[-1])
        comp.append(rv.bump_clearance[i] + lb + max(lb, TRAVEL_ALLOWANCE))
        ext.append(rv.rebound_clearance[i] + lr + max(lr, TRAVEL_ALLOWANCE))
        curves = max(np.max(np.abs(c.bumper_curve.y)), np.max(np.abs(c.rebound_curve.y)),
                     np.max(np.abs(c.damper_curve.y)), abs(c.preload), c.unsprung_mass * rv.gravity)
        force.append(FORCE_FACTOR * curves)
    return {"compression": np.array(comp), "extension": np.array(ext), "force": np.array(force)}


_FORCES = ("spring_force", "damper_force", "bumper_force", "rebound_force", "antiroll_force", "tyre_force")


def check_physical(rv: ResolvedVehicle, history: ride_model.TimeHistory, scenario: str = "") -> None:
    """Raise SimulationError when a run left the bounds of :func:`physical_bounds`.

    The message names the corner, the quantity, its value, the bound and the time.
    """
    bounds = physical_bounds(rv)
    t = history.t
    for i, c in enumerate(CORNERS):
        travel = history[f"travel_{c}"]
        checks = [("travel in compression", travel, bounds["compression"][i], "m", 1e3, "mm"),
                  ("travel in extension", -travel, bounds["extension"][i], "m", 1e3, "mm")]
        checks += [(name.replace("_", " "), np.abs(history[f"{name}_{c}"]), bounds["force"][i], "N", 1e-3, "kN")
                   for name in _FORCES]
        for what, values, limit, _, scale, unit in checks:
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise SimulationError(f"{c} {what} is not finite at t = {t[bad[0]]:.4g} s", scenario)
            k = int(np.argmax(values))
            if values[k] > limit:
                raise SimulationError(
                    f"{c} {what} reached {values[k] * scale:.4g} {unit} at t = {t[k]:.4g} s, beyond the physical "
                    f"bound {limit * scale:.4g} {unit} derived from the vehicle (a diverged run or an absurd input: "
                    f"check the road's units, the vehicle's curves and the time step)", scenario)


#: omega h of a bump- or rebound-stop contact beyond which the run is refused as not
#: resolved (the contact force then depends on the step several times over: 40 % error
#: at omega h = 2 on a linear mode, and a "wall" curve of 1e14 N/m at 0.5 ms is omega h = 800)
CONTACT_OMEGA_H_FAIL = 2.0


def stop_contacts(rv: ResolvedVehicle, history: ride_model.TimeHistory, time_step: float) -> list[dict]:
    """Bump- and rebound-stop contacts stiffer than the time step resolves.

    For each corner and stop that the run entered, the stiffest curve segment reached
    gives a contact frequency ``omega = sqrt((k_tyre + k_wheel + k_segment) / m_unsprung)``
    (the wheel between tyre, spring and stop; the body is far heavier).  Returned for
    every contact with ``omega h > OMEGA_H_MAX`` as ``{"corner", "stop", "stiffness"
    (N/m), "frequency_hz", "omega_h"}``.
    """
    out = []
    for i, (c, cor) in enumerate(zip(CORNERS, rv.corners)):
        travel = history[f"travel_{c}"]
        for stop, pen, curve in (("bumper", np.max(travel) - rv.bump_clearance[i], cor.bumper_curve),
                                 ("rebound stop", -np.min(travel) - rv.rebound_clearance[i], cor.rebound_curve)):
            if not pen > 0:
                continue
            slopes = np.diff(curve.y) / np.diff(curve.x)
            reached = curve.x[:-1] < pen  # segments entered (the last one extends beyond the curve)
            k = float(np.max(np.abs(slopes[reached]))) if np.any(reached) else 0.0
            omega = math.sqrt((cor.tyre_rate + cor.wheel_rate + k) / cor.unsprung_mass)
            if omega * time_step > OMEGA_H_MAX:
                out.append({"corner": c, "stop": stop, "stiffness": k, "frequency_hz": omega / (2 * math.pi),
                            "omega_h": omega * time_step})
    return out


def check_stop_contacts(rv: ResolvedVehicle, history: ride_model.TimeHistory, time_step: float,
                        scenario: str = "") -> list[dict]:
    """Raise SimulationError for a stop contact with omega h > CONTACT_OMEGA_H_FAIL;
    return the milder ones (OMEGA_H_MAX < omega h <= CONTACT_OMEGA_H_FAIL) as warnings."""
    contacts = stop_contacts(rv, history, time_step)
    for ct in contacts:
        if ct["omega_h"] > CONTACT_OMEGA_H_FAIL:
            h_max = OMEGA_H_MAX / (2 * math.pi * ct["frequency_hz"])
            raise SimulationError(
                f"the {ct['corner']} {ct['stop']} contact is not resolved: its curve reached {ct['stiffness']:.3g} N/m, "
                f"a {ct['frequency_hz']:.4g} Hz contact, omega h = {ct['omega_h']:.3g} at the {time_step:g} s step "
                f"(resolved below {OMEGA_H_MAX:g}: a step <= {h_max:.3g} s, or a softer curve)", scenario)
    return contacts


@dataclass(frozen=True)
class RideRun:
    """A finished ride run: inputs and time histories.

    ``profile`` is the road under the front wheels (and the rear ones unless
    ``rear_profile`` is given: an OpenCRG surface read on the rear track).
    """

    vehicle: ResolvedVehicle
    scenario: Scenario
    history: ride_model.TimeHistory
    profile: road.RoadProfile
    rear_profile: road.RoadProfile | None = None


def csv_scenario(path: str, speed: float, *, duration: float | None = None, time_step: float = 5e-4,
                 enveloping: str = "tandem", wheelbase: float | None = None) -> Scenario:
    """A scenario over a measured road CSV (columns x, z_left, z_right in m).

    Without ``duration`` the run lasts until the rear axle has left the profile plus
    :data:`CSV_SETTLE_TIME`.
    """
    check_speed(speed)
    if duration is not None:
        check_duration(duration, time_step=time_step)
    profile = road.from_csv(path)
    if duration is None:
        extra = wheelbase or 0.0
        duration = (profile.x[-1] - profile.x[0] + extra) / speed + CSV_SETTLE_TIME
    return Scenario(name=f"csv:{path}", speed=speed, duration=duration, time_step=time_step, seed=0,
                    road_kind="csv", road_params={"path": str(path)}, enveloping=enveloping, source=str(path))


def crg_scenario(path: str, speed: float, *, duration: float | None = None, time_step: float = 5e-4,
                 enveloping: str = "tandem", wheelbase: float | None = None, v_offset: float = 0.0,
                 u_start: float | None = None, u_end: float | None = None, repeat: int = 1) -> Scenario:
    """A scenario over an OpenCRG surface (``.crg``, any OpenCRG data format).

    Without ``duration`` the run lasts until the rear axle has left the section driven
    (``repeat`` laps of ``u_start`` .. ``u_end``) plus :data:`CSV_SETTLE_TIME`.
    """
    check_speed(speed)
    if duration is not None:
        check_duration(duration, time_step=time_step)
    path = os.path.abspath(os.fspath(path))
    params = {"file": path, "v_offset": v_offset, "u_start": u_start, "u_end": u_end, "repeat": repeat}
    try:
        surface = road.generate("opencrg", **{k: v for k, v in params.items() if v is not None})
    except SpecError as exc:  # a parameter given on the command line
        raise SpecError(exc.detail, exc.file, f"--{exc.key.replace('_', '-')}" if exc.key else None) from None
    length = surface.length()
    if duration is None:
        duration = (length + (wheelbase or 0.0)) / speed + CSV_SETTLE_TIME
    return Scenario(name=f"opencrg:{os.path.basename(path)}", speed=speed, duration=duration,
                    time_step=time_step, seed=0, road_kind="opencrg", road_params=params, enveloping=enveloping,
                    source=path)


def build_profile(scenario: Scenario) -> road.RoadSource:
    """The scenario's road profile (for an OpenCRG road: the surface, read per axle by
    :func:`axle_profiles` once the vehicle is known)."""
    params = scenario.road_params
    if scenario.road_kind == "opencrg":  # None: the file's own first / last u (the loader resolved `file`)
        params = {k: v for k, v in params.items() if v is not None}
    try:
        return road.generate(scenario.road_kind, **params)
    except SpecError as exc:
        if exc.file is None and scenario.source and scenario.road_kind != "csv":
            raise SpecError(exc.detail, scenario.source, f"road.{exc.key}" if exc.key else "road") from None
        raise


def axle_profiles(vehicle: ResolvedVehicle, scenario: Scenario) -> tuple[road.RoadProfile, road.RoadProfile | None]:
    """The road under the front wheels and, for an OpenCRG surface, under the rear ones
    (each wheel on its own line: +- track/2 of ``v_offset``); ``None`` for the rear
    means the same road as the front."""
    pos = vehicle.positions
    front_track, rear_track = float(pos[0, 1] - pos[1, 1]), float(pos[2, 1] - pos[3, 1])
    return build_profile(scenario).wheel_profiles(front_track, rear_track)


def corner_inputs(vehicle: ResolvedVehicle, scenario: Scenario, profile: road.RoadProfile,
                  enveloping: str | None = None, rear_profile: road.RoadProfile | None = None):
    """Times and road inputs ``(t, z, zdot)`` for the run; ``z``/``zdot`` are (n + 1, 4).

    Each axle's road is enveloped with its own tyre: its contact length and, for the
    tandem cams, its free radius as the cams' half axes (``tyre_radius`` of
    :func:`~rh_exudyn.sim.wheel_inputs.corner_inputs`)."""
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
    radii = (vehicle.corners[0].tyre_free_radius, vehicle.corners[2].tyre_free_radius)
    z, zd = road.corner_inputs(profile, speed=scenario.speed, wheelbase=vehicle.wheelbase, t=t,
                               contact_length=lengths, enveloping=method, rear_profile=rear_profile,
                               tyre_radius=radii)
    return t, z, step_rates(z, zd, scenario.time_step)


def step_rates(z: np.ndarray, zdot: np.ndarray, time_step: float) -> np.ndarray:
    """Road rate fed for each step: the secant ``(z[k] - z[k-1]) / h`` (m/s).

    The model holds each step's road input at the step's end, so the rate it needs is
    the mean rate over the step, not the slope under the patch at the end instant:
    ``V dz/dx`` sampled at an instant sees a sharp edge (a point-contact step) only if
    the instant falls on the edge's few-mm ramp, so the tyre damping force, and the peak
    tyre force, changed several-fold with a millimetre shift of the edge.  The secant is
    the mean of ``V dz/dx`` over the distance travelled in the step: it carries the
    whole height change of the step whatever the edge's position, and equals
    ``V dz/dx`` on a constant slope.  Row 0 (the initial state, no step behind it) keeps
    the slope under the patch, ``zdot[0]``.
    """
    rates = np.empty_like(z)
    rates[0] = zdot[0]
    rates[1:] = np.diff(z, axis=0) / time_step
    return rates


def _road_file(scenario: Scenario) -> str | None:
    """The file that holds the road of ``scenario`` (CSV, CRG or the scenario YAML)."""
    path = (scenario.road_params or {}).get("path") or (scenario.road_params or {}).get("file")
    return str(path) if path else (scenario.source or None)


def run(vehicle: Vehicle | ResolvedVehicle, scenario: Scenario, ballast: str = "kerb_2front", *,
        duration: float | None = None, enveloping: str | None = None,
        solver: ride_model.SolverSettings = ride_model.SolverSettings()) -> RideRun:
    """Simulate ``vehicle`` at ``ballast`` over ``scenario``.

    ``duration`` (s) shortens or lengthens the scenario; ``enveloping`` overrides its
    enveloping method (``"none"`` feeds the raw profile, point contact).

    Raises
    ------
    SpecError
        Speed outside [0.1, 400] km/h, a time step too coarse for the vehicle's highest
        natural frequency (:func:`check_time_step`), a bad road.
    SimulationError
        The solver failed, or the results left the vehicle's physical bounds
        (:func:`check_physical`).
    """
    rv = vehicle if isinstance(vehicle, ResolvedVehicle) else resolve(vehicle, ballast)
    if duration is not None:
        scenario = replace(scenario, duration=check_duration(duration, time_step=scenario.time_step))
    if enveloping is not None:
        scenario = replace(scenario, enveloping=enveloping)
    from_file = scenario.source if scenario.source.endswith((".yaml", ".yml")) else None
    check_speed(scenario.speed, file=from_file, key="speed")
    check_time_step(rv, scenario.time_step, file=from_file, key="time_step")
    profile, rear = axle_profiles(rv, scenario)
    _, z, zd = corner_inputs(rv, scenario, profile, rear_profile=rear)
    try:
        history = ride_model.simulate(rv, z, zd, scenario.time_step, scenario.name, solver)
    except SpecError as exc:
        if exc.key != ROAD_START_KEY:
            raise
        raise SpecError(exc.detail, file=_road_file(scenario), key=ROAD_START_KEY) from None
    except SimulationError as exc:  # the root cause, when the steps before the failure show one
        partial = getattr(exc, "partial_history", None)
        if partial is not None:
            with np.errstate(all="ignore"):
                check_stop_contacts(rv, partial, scenario.time_step, scenario.name)
        raise
    check_physical(rv, history, scenario.name)
    check_stop_contacts(rv, history, scenario.time_step, scenario.name)
    return RideRun(vehicle=rv, scenario=scenario, history=history, profile=profile, rear_profile=rear)


def summary(ride: RideRun) -> dict:
    """Headline figures of a run (SI): seat acceleration (vertical, and fore-aft / lateral
    peaks), peak forces, lift-off, travel."""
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
        "seat_ax_peak": float(np.max(np.abs(h["seat_ax"]))),
        "seat_ay_peak": float(np.max(np.abs(h["seat_ay"]))),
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
    out["warnings"] = [
        f"the {ct['corner']} {ct['stop']} contact ({ct['frequency_hz']:.4g} Hz) is coarsely resolved: omega h = "
        f"{ct['omega_h']:.2g} > {OMEGA_H_MAX:g}; its peak forces carry step errors of several %"
        for ct in stop_contacts(rv, h, dt)]
    return out
