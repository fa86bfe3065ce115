"""Simulate the handling metrics of a car: the virtual handling tests (the Exudyn handling
model of ``rh_exudyn.sim.handling_model`` driven by the procedures of
``rh_exudyn.metrics.virtual_tests``: ISO 4138 ramp and constant radius, ISO 7401 sweep and
step steer), their metrics beside the analytic ones (:func:`simulate_handling_metrics`,
:func:`handling_record`).  The correlation study over a design space that uses them is
:mod:`rh_exudyn.study.correlate`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.mechanics.resolve import ResolvedVehicle, resolve
from rh_exudyn.files.spec import Vehicle
from rh_exudyn.metrics import handling, linear_response, plausibility, virtual_tests as vt
from rh_exudyn.metrics.scoring import correlation_level
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.units import DEG, G

#: the seven compared metrics, in the order of the paper's Table 1 (+ constant speed)
METRICS = (
    "roll_gradient_deg_per_g",
    "understeer_gradient_deg_per_g",
    "steering_sensitivity_g_per_100deg",
    "steering_sensitivity_constant_speed_g_per_100deg",
    "lateral_accel_bandwidth_hz",
    "null_gain_frequency_hz",
    "roll_peak_ratio",
) + linear_response.TRANSIENT_METRICS  # ISO 7401: step steer, the sweep's yaw rate and phases

#: analytic alternatives recorded beside the defaults (``variants`` of HandlingMetrics)
ALTERNATIVES = {
    "roll_gradient_deg_per_g": ("roll_gradient_paper_deg_per_g", "roll_gradient_compliant_deg_per_g"),
    "lateral_accel_bandwidth_hz": ("lateral_accel_bandwidth_printed_hz", "lateral_accel_bandwidth_derived_hz",
                                   "lateral_accel_bandwidth_bicycle_hz", "lateral_accel_bandwidth_yaw_roll_hz"),
    "null_gain_frequency_hz": ("null_gain_frequency_eq9_hz", "null_gain_frequency_bicycle_hz",
                               "null_gain_frequency_yaw_roll_hz"),
    "roll_peak_ratio": ("roll_peak_ratio_eq10", "roll_peak_ratio_gravity"),
}


@dataclass(frozen=True)
class VirtualTestSettings:
    """How the virtual tests are run (SI).

    ``ramp_rate``: the fastest steering-wheel rate of the ISO 4138 ramp (rad/s); a car
    with a slow yaw mode gets a slower, quasi-steady one
    (:func:`rh_exudyn.metrics.virtual_tests.quasi_steady_ramp_rate`); ``ramp_end``: the
    lateral acceleration the ramp is sized to reach (m/s^2); ``fit_range``: where the
    gradients are fitted (m/s^2); ``max_steering_wheel_angle``: the ramp never turns the
    wheel further (rad, a steering lock of 1.5 turns); ``max_ramp_duration``: a ramp that
    would need longer is refused (s); ``sweep_lateral_acceleration``: steady-state a_y amplitude of
    the ISO 7401 sweep (m/s^2, linear range); ``sweep``: its frequencies and lengths
    (the amplitude is set from the ramp's gain); ``constant_radius_acceleration``: the
    speed ramp of the constant-radius run (m/s^2), fitted over the same ``fit_range``;
    ``driver``: its path-following driver (steering limited like the ramp);
    ``step_lateral_acceleration``: steady-state a_y of the ISO 7401 step steer (m/s^2,
    the standard's 4 m/s^2; the amplitude is set from the ramp's gain), ``step``: its
    timing (0.15 s rise, held 4 s).
    """

    solver: hm.HandlingSolver = hm.HandlingSolver()
    options: hm.HandlingModelOptions = hm.HandlingModelOptions()
    ramp_rate: float = 4.0 * DEG
    ramp_end: float = 0.5 * G
    fit_range: tuple[float, float] = (0.05 * G, 0.4 * G)
    max_steering_wheel_angle: float = 540.0 * DEG
    max_ramp_duration: float = 400.0
    sweep_lateral_acceleration: float = 0.15 * G
    sweep: vt.SweepTest = vt.SweepTest()
    constant_radius_acceleration: float = 0.25
    driver: hm.PathDriver = hm.PathDriver(max_steering_wheel_angle=360.0 * DEG)
    step_lateral_acceleration: float = 4.0
    step: vt.StepTest = vt.StepTest(settle=1.0, rise=0.15, hold=4.0)


#: columns of constant_radius.csv (SI: s, rad, m/s^2, rad, rad/s, m/s, m)
CONSTANT_RADIUS_COLUMNS = ("t", "steering_wheel_angle", "a_y", "roll", "yaw_rate", "speed", "path_radius_error")


@dataclass
class ConstantRadiusRun:
    """The ISO 4138 constant-radius run of one vehicle at one ballast."""

    test: vt.ConstantRadiusTest
    fit: vt.ConstantRadius
    metrics: dict[str, float]
    history: dict = field(repr=False)
    driver: hm.PathDriver = field(default_factory=hm.PathDriver)
    wall_time: float = 0.0

    def table(self) -> dict[str, np.ndarray]:
        """Columns of ``constant_radius.csv`` (SI; roll positive left side up; path radius
        error = CG distance from the circle's centre minus R, positive outside)."""
        return {k: np.asarray(self.history[k]) for k in CONSTANT_RADIUS_COLUMNS}


@dataclass
class SimulatedHandling:
    """The virtual tests of one vehicle at one ballast (``constant_radius``: the optional
    constant-radius run)."""

    ballast: str
    metrics: dict[str, float]
    steady: vt.SteadyState
    response: vt.SweepResponse
    ramp: dict = field(repr=False)
    sweep: dict = field(repr=False)
    settings: VirtualTestSettings = field(repr=False, default_factory=VirtualTestSettings)
    wall_time: dict = field(default_factory=dict)
    constant_radius: ConstantRadiusRun | None = None
    notes: dict = field(default_factory=dict)  # metric key -> why it is NaN
    step: dict | None = field(repr=False, default=None)  # the step steer's time histories
    step_test: vt.StepTest | None = None

    def steady_state_table(self) -> dict[str, np.ndarray]:
        """Columns of ``steady_state.csv`` (SI; roll positive left side up)."""
        h = self.ramp
        return {k: np.asarray(h[k]) for k in ("t", "steering_wheel_angle", "a_y", "roll", "yaw_rate", "speed")}

    def frequency_response_table(self) -> dict[str, np.ndarray]:
        """Columns of ``frequency_response.csv``: f (Hz), gain |a_y/delta_sw| ((m/s^2)/rad),
        phase (rad), roll_gain |roll/a_y| (rad per m/s^2), coherence."""
        r = self.response
        return {"f": r.f, "gain": r.gain, "phase": np.radians(r.phase_deg), "roll_gain": r.roll_gain,
                "coherence": r.coherence}

    def step_table(self) -> dict[str, np.ndarray]:
        """Columns of ``step_steer.csv`` (SI): t, steering_wheel_angle, yaw_rate, a_y, roll."""
        h = self.step or {}
        return {k: np.asarray(h[k]) for k in ("t", "steering_wheel_angle", "yaw_rate", "a_y", "roll") if k in h}


def _check_speed(vehicle: Vehicle) -> float:
    v = vehicle.test_conditions.speed
    if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise SpecError(f"expected a test speed > 0 km/h, found {v * 3.6 if isinstance(v, (int, float)) else v!r}",
                        file=vehicle.source or None, key="test_conditions.speed")
    if v > MAX_TEST_SPEED:
        raise SpecError(f"expected a test speed of at most {MAX_TEST_SPEED * 3.6:.0f} km/h for the handling "
                        f"tests, found {v * 3.6:.0f} km/h", file=vehicle.source or None, key="test_conditions.speed")
    return float(v)


#: the sweep's low-frequency gain must be within this fraction of the ramp's steady-state
#: gain for the frequency metrics to be defined (the bundled car: 4 %, from the gain's
#: fall with a_y between the sweep's 0.15 g and the ramp's 0.05-0.4 g)
SWEEP_GAIN_TOLERANCE = 0.15
#: the handling tests refuse a test speed above this (m/s; the constant-radius run's top
#: speed likewise, :func:`rh_exudyn.metrics.virtual_tests.check_path_radius`)
MAX_TEST_SPEED = vt.MAX_TEST_SPEED


def critical_speed(an: handling.HandlingMetrics) -> float:
    """Critical speed ``sqrt(L / -K)`` (m/s) of an oversteering car (K < 0), else NaN
    (an understeering or neutral car has none)."""
    K = an.understeer_gradient_deg_per_g * DEG / G
    return math.sqrt(an.inputs.wheelbase / -K) if K < 0 else math.nan


def yaw_time_constant(an: handling.HandlingMetrics) -> float:
    """Time constant (s) of the slowest mode of the linear bicycle model with the
    effective cornering stiffnesses at the test speed: ``1 / min |Re(pole)|``."""
    i, b = an.inputs, an.budget
    _, den = linear_response.bicycle_polynomials(i.total_mass, i.yaw_inertia, i.cg_to_front_axle, i.wheelbase,
                                                 b.effective_cornering_front, b.effective_cornering_rear, i.test_speed)
    slowest = float(np.min(np.abs(np.roots(den).real)))
    return 1.0 / slowest if slowest > 0 else math.inf


def _critical_speed_check(an: handling.HandlingMetrics, speed: float) -> None:
    K = an.understeer_gradient_deg_per_g * DEG / G
    L = an.inputs.wheelbase
    if K < 0 and speed >= math.sqrt(L / -K):
        raise SimulationError(f"the car oversteers (K = {an.understeer_gradient_deg_per_g:.2f} deg/g) and the test "
                              f"speed {speed * 3.6:.0f} km/h is above its critical speed "
                              f"{math.sqrt(L / -K) * 3.6:.0f} km/h: it is unstable, no steady state exists")


def simulate_handling_metrics(vehicle: Vehicle, ballast: str, *, rv: ResolvedVehicle | None = None,
                              settings: VirtualTestSettings = VirtualTestSettings(),
                              analytic: handling.HandlingMetrics | None = None) -> SimulatedHandling:
    """Run the ISO 4138 ramp, the ISO 7401 sweep and the ISO 7401 step steer on the
    handling model.

    The ramp is sized from the analytic constant-speed steering sensitivity (to reach
    ``settings.ramp_end`` with a 30 % margin, never beyond
    ``max_steering_wheel_angle``); the sweep's and the step's amplitudes from the ramp's
    measured gain.  A failed step steer leaves its figures NaN with the reason in
    ``notes``; so does a figure outside its physical range (a roll peak ratio below 1).

    Raises
    ------
    SpecError
        For a test speed that is not > 0.
    SimulationError
        If the car is unstable at the test speed, cannot reach the ramp's lateral
        acceleration, or the solver fails.
    """
    speed = _check_speed(vehicle)
    if rv is None:
        rv = resolve(vehicle, ballast)
    if analytic is None:
        analytic = handling.handling_metrics(vehicle, ballast, rv=rv)
    _critical_speed_check(analytic, speed)
    v_crit = critical_speed(analytic)
    dt = settings.solver.time_step
    gain = analytic.steering_sensitivity_constant_speed_g_per_100deg * G / (100.0 * DEG)
    rate = settings.ramp_rate
    if gain > 0:
        rate = min(rate, vt.quasi_steady_ramp_rate(yaw_time_constant(analytic), gain, settings.fit_range[0]))
    duration = vt.ramp_duration(rate, settings.ramp_end, gain)
    duration = min(duration, settings.max_steering_wheel_angle / rate)
    if duration > settings.max_ramp_duration:
        near = (f"near its critical speed {v_crit * 3.6:.0f} km/h" if v_crit == v_crit
                else f"at {speed * 3.6:.0f} km/h")
        raise SimulationError(f"the car's yaw response is too slow for a quasi-steady ramp {near}: it would need "
                              f"{duration:.0f} s at {rate / DEG:.3g} deg/s (at most {settings.max_ramp_duration:.0f} s)",
                              "ISO 4138 ramp")
    ramp_test = vt.RampTest(rate=rate, fit_range=settings.fit_range, duration=duration)
    t0 = time.perf_counter()
    ramp = hm.simulate_handling(vehicle, rv, vt.ramp_input(ramp_test, dt), speed, solver=settings.solver,
                                options=settings.options, test="ISO 4138 ramp", critical_speed=v_crit)
    t1 = time.perf_counter()
    steady = vt.steady_state_metrics(ramp, vehicle.steering.ratio, vehicle.wheelbase, settings.fit_range,
                                     critical_speed=v_crit, max_sideslip=hm.MAX_SIDESLIP,
                                     rear_distance=vehicle.wheelbase + float(rv.cg[0]))
    sweep_test = vt.SweepTest(**{**settings.sweep.__dict__,
                                 "amplitude": settings.sweep_lateral_acceleration * steady.steer_gradient})
    sweep = hm.simulate_handling(vehicle, rv, vt.sweep_input(sweep_test, dt), speed, solver=settings.solver,
                                 options=settings.options, test="ISO 7401 sweep", critical_speed=v_crit)
    t2 = time.perf_counter()
    resp = vt.frequency_response(sweep, sweep_test, dt)
    notes = {}
    # normalised by the sweep's own low-frequency gain (ISO 7401), not the ramp's
    # 0.05-0.4 g fit: the car's gain falls with a_y, the sweep runs at 0.15 g
    fm = vt.frequency_metrics(resp, None, steady.roll_gradient, vt.identify_roll_mode(sweep, sweep_test, dt),
                              notes=notes)
    metrics = steady.metrics()
    metrics.update(fm)
    step_test = vt.StepTest(**{**settings.step.__dict__,
                               "amplitude": settings.step_lateral_acceleration * steady.steer_gradient})
    step = None
    try:
        step = hm.simulate_handling(vehicle, rv, vt.step_input(step_test, dt), speed, solver=settings.solver,
                                    options=settings.options, test="ISO 7401 step steer", critical_speed=v_crit)
        sm = vt.step_metrics(step, step_test, notes)
    except SimulationError as exc:  # the steady-state and sweep figures stand without it
        sm = {k: math.nan for k in vt.STEP_METRICS}
        notes.update({k: f"the step steer failed: {exc}" for k in vt.STEP_METRICS})
    t3 = time.perf_counter()
    metrics.update({k: sm[k] for k in vt.STEP_METRICS})
    metrics.update(steady_yaw_rate=sm.get("steady_yaw_rate", math.nan),
                   steady_lateral_acceleration=sm.get("steady_lateral_acceleration", math.nan))
    g_ramp, g_sweep = 1.0 / steady.steer_gradient, fm["steady_gain"]
    if not (math.isfinite(g_sweep) and abs(g_sweep / g_ramp - 1.0) <= SWEEP_GAIN_TOLERANCE):
        # the sweep's lowest bins are not the car's steady state (a yaw mode slower than
        # the sweep's start, near the critical speed): no frequency metric is defined
        why = (f"the sweep's low-frequency gain {g_sweep:.3g} (m/s^2)/rad is not within "
               f"{100 * SWEEP_GAIN_TOLERANCE:.0f} % of the ramp's steady-state gain {g_ramp:.3g}: the sweep does not "
               f"start in the car's steady state (yaw time constant {yaw_time_constant(analytic):.2g} s"
               + (f", critical speed {v_crit * 3.6:.0f} km/h)" if v_crit == v_crit else ")"))
        for k in ("lateral_accel_bandwidth_hz", "null_gain_frequency_hz", "roll_peak_ratio",
                  *vt.SWEEP_TRANSIENT_METRICS):
            metrics[k] = math.nan
            notes[k] = why
    bw = metrics["lateral_accel_bandwidth_hz"]
    if not math.isfinite(bw) and "lateral_accel_bandwidth_hz" not in notes:
        notes["lateral_accel_bandwidth_hz"] = "the normalised gain does not fall to -3 dB inside the swept band"
    if not math.isfinite(metrics["null_gain_frequency_hz"]) and not notes.get("null_gain_frequency_hz"):
        notes["null_gain_frequency_hz"] = resp.lateral_accel.gain_minimum(bw if math.isfinite(bw) else None)[2]
    return SimulatedHandling(ballast=ballast, metrics=metrics, steady=steady, response=resp, ramp=ramp, sweep=sweep,
                             settings=settings, wall_time={"ramp": t1 - t0, "sweep": t2 - t1, "step": t3 - t2},
                             notes=notes, step=step, step_test=step_test)


def constant_radius_test(vehicle: Vehicle, radius, settings: VirtualTestSettings = VirtualTestSettings()
                         ) -> vt.ConstantRadiusTest:
    """The constant-radius test on ``radius`` (m; checked: :func:`vt.check_path_radius`)."""
    R = vt.check_path_radius(radius, vehicle.wheelbase, vehicle.steering.ratio,
                             settings.driver.max_steering_wheel_angle, end_lateral_acceleration=settings.ramp_end)
    return vt.ConstantRadiusTest(radius=R, acceleration=settings.constant_radius_acceleration,
                                 end_lateral_acceleration=settings.ramp_end, fit_range=settings.fit_range)


def constant_radius_precheck(vehicle: Vehicle, test: vt.ConstantRadiusTest, analytic: handling.HandlingMetrics
                             ) -> None:
    """:class:`SimulationError` if the run's top speed is above an oversteering car's
    critical speed (analytic K): it cannot reach the range on this radius.  The run's
    own checks (lost path, unsteady steering) catch the rest independently."""
    K = analytic.understeer_gradient_deg_per_g * DEG / G
    if K < 0 and test.end_speed >= math.sqrt(vehicle.wheelbase / -K):
        raise SimulationError(f"the car oversteers (K = {analytic.understeer_gradient_deg_per_g:.2f} deg/g): the "
                              f"{test.end_lateral_acceleration / G:.2f} g the {test.radius:g} m circle is driven to "
                              f"needs {test.end_speed * 3.6:.0f} km/h, above its critical speed "
                              f"{math.sqrt(vehicle.wheelbase / -K) * 3.6:.0f} km/h: it cannot reach the lateral "
                              f"acceleration range on this radius", "ISO 4138 constant radius")


def simulate_constant_radius_metrics(vehicle: Vehicle, ballast: str, radius: float, *,
                                     rv: ResolvedVehicle | None = None,
                                     settings: VirtualTestSettings = VirtualTestSettings(),
                                     analytic: handling.HandlingMetrics | None = None) -> ConstantRadiusRun:
    """Run the ISO 4138 constant-radius test on the handling model: the path-following
    driver holds a left-hand circle of ``radius`` (m) while the speed rises slowly from
    the speed of 0.02 g to that of ``settings.ramp_end``; the gradients are fitted over
    ``settings.fit_range``.

    Raises
    ------
    SpecError
        For a radius that is not > 0 or too small for the car (:func:`vt.check_path_radius`),
        or a test speed that is not > 0.
    SimulationError
        If the ramp's top speed is above an oversteering car's critical speed, the car
        cannot reach the fit range's lateral acceleration on the circle (the driver loses
        the path), or the solver fails.
    """
    test = constant_radius_test(vehicle, radius, settings)
    speed = _check_speed(vehicle)
    if rv is None:
        rv = resolve(vehicle, ballast)
    if analytic is None:
        analytic = handling.handling_metrics(vehicle, ballast, rv=rv)
    constant_radius_precheck(vehicle, test, analytic)
    ramp = hm.SpeedRamp(acceleration=test.acceleration, start=test.settle, duration=test.ramp_duration)
    t0 = time.perf_counter()
    h = hm.simulate_constant_radius(vehicle, rv, test.radius, test.start_speed, ramp, test.duration,
                                    driver=settings.driver, solver=settings.solver, options=settings.options,
                                    test="ISO 4138 constant radius")
    wall = time.perf_counter() - t0
    fit = vt.constant_radius_metrics(h, test, vehicle.steering.ratio, vehicle.wheelbase, speed)
    return ConstantRadiusRun(test=test, fit=fit, metrics=fit.metrics(), history=h, driver=settings.driver,
                             wall_time=wall)


def correlation_levels(analytic: dict, simulated: dict, keys=METRICS) -> dict[str, float]:
    """Eq. (11) per metric, simulated as the reference (NaN where either value is missing)."""
    out = {}
    for k in keys:
        a, s = analytic.get(k, math.nan), simulated.get(k, math.nan)
        out[k] = correlation_level(s, a) if (a == a and s == s and math.isfinite(a) and math.isfinite(s)) \
            else math.nan
    return out


#: metrics the constant-radius run measures (the others are NaN in its block)
CONSTANT_RADIUS_METRICS = METRICS[:4]


def handling_record(vehicle: Vehicle, ballast: str, *, settings: VirtualTestSettings = VirtualTestSettings(),
                    roll_gradient_model: str = handling.DEFAULT_ROLL_GRADIENT_MODEL,
                    frequency_response_model: str = handling.DEFAULT_FREQUENCY_RESPONSE_MODEL,
                    constant_radius: float | None = None):
    """Analytic and simulated metrics of one ballast: ``(record, analytic, simulated)``;
    ``record`` is the JSON of ``rh-exudyn handling --simulate``.  With
    ``constant_radius`` (m) the constant-radius run is added (``simulated.constant_radius``,
    record blocks ``constant_radius``, ``constant_radius_agreement`` and
    ``constant_radius_test``); the radius is checked before anything runs."""
    cr_test = None if constant_radius is None else constant_radius_test(vehicle, constant_radius, settings)
    rv = resolve(vehicle, ballast)
    an = handling.handling_metrics(vehicle, ballast, rv=rv, roll_gradient_model=roll_gradient_model,
                                   frequency_response_model=frequency_response_model)
    if cr_test is not None:  # fail before any run
        _check_speed(vehicle)
        constant_radius_precheck(vehicle, cr_test, an)
    sim = simulate_handling_metrics(vehicle, ballast, rv=rv, settings=settings, analytic=an)
    ad = an.to_dict()
    analytic = {k: ad[k] for k in METRICS}
    simulated = {k: sim.metrics[k] for k in METRICS}
    record = {
        "ballast": ballast,
        "wheelbase": vehicle.wheelbase,
        "steering_ratio": vehicle.steering.ratio,
        "test_speed": vehicle.test_conditions.speed,
        "solver": {**settings.solver.to_dict(), "exudyn": hm.exudyn_version()},
        "simulated": simulated,
        "analytic": analytic,
        "correlation_level": correlation_levels(analytic, simulated),
        "analytic_models": {"roll_gradient_model": an.roll_gradient_model,
                            "frequency_response_model": an.frequency_response_model},
        "simulated_extra": {k: v for k, v in sim.metrics.items() if k not in METRICS},
        "simulated_notes": dict(sim.notes),
        "analytic_notes": dict(an.notes),
        "transient_model": an.transient_model,
        "warnings": plausibility.check(analytic, simulated=simulated, total_mass=an.inputs.total_mass,
                                       wheelbase=an.inputs.wheelbase, steering_ratio=an.inputs.steering_ratio),
        "fit_range_g": [settings.fit_range[0] / G, settings.fit_range[1] / G],
        "wall_time": sim.wall_time,
    }
    if constant_radius is not None:
        cr = simulate_constant_radius_metrics(vehicle, ballast, constant_radius, rv=rv, settings=settings,
                                              analytic=an)
        sim.constant_radius = cr
        sim.wall_time["constant_radius"] = cr.wall_time
        record["constant_radius"] = {k: cr.metrics[k] for k in METRICS}
        # eq. 11 between the two ISO 4138 methods, the constant-speed ramp as reference
        record["constant_radius_agreement"] = correlation_levels(record["constant_radius"], simulated,
                                                                 CONSTANT_RADIUS_METRICS)
        record["constant_radius_test"] = {**cr.test.to_dict(), **cr.fit.extra(), "driver": cr.driver.to_dict(),
                                          "steering_sensitivity_constant_speed": "at the test speed, from this "
                                          "run's understeer gradient"}
    return record, an, sim


# --------------------------------------------------------------------------------------
# the correlation study
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Point:
    """One design point of the correlation study."""

    point: int
    kind: str  # baseline | axial | lhs
    coded: tuple[float, ...]
    ballast: str
