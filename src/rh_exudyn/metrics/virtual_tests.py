"""Virtual handling tests: steering inputs and metric extraction, pure functions on arrays.

This module owns the test procedures applied to a simulated car (any model that turns a
steering-wheel history into time histories; ``rh_exudyn.sim.handling_model`` is ours):

* ISO 4138 steady-state circular driving, constant-speed method: a slow steering-wheel
  ramp at the test speed (:func:`ramp_input`); :func:`steady_state_metrics` fits the
  roll gradient, the understeer gradient ``d(delta_sw / r_dir)/d(a_y) - L / V^2`` and
  the steering sensitivities over a stated lateral-acceleration range;
* ISO 4138 steady-state circular driving, constant-radius method: a slow speed ramp
  on a circle held by a path-following driver (:class:`ConstantRadiusTest`);
  :func:`constant_radius_metrics` fits the roll gradient, the understeer gradient
  ``d(delta_sw / r_dir)/d(a_y)`` (the Ackermann angle ``L / R`` is constant) and the
  steering sensitivity ``d(a_y)/d(delta_sw)`` over the same lateral-acceleration range;
* ISO 7401 frequency response with a logarithmic sine sweep (:func:`sweep_input`);
  :func:`frequency_response` computes ``a_y / delta_sw`` and ``roll / a_y`` with the
  coherence, :func:`frequency_metrics` the -3 dB bandwidth, the frequency and depth of
  the gain minimum (null gain) and the roll peak ratio; the curves are
  :class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse` objects, the analytic
  models' type, and bandwidth, null gain and the 1 Hz gains and phases are its searches;
* ISO 7401 step steer (:func:`step_input`, :func:`step_metrics`): yaw-rate response
  time, peak response time and overshoot.

Everything is SI inside (rad, m/s^2, s, Hz for frequencies); the conversions to deg/g
and g/100 deg happen in the ``*_metrics`` records whose keys carry the unit.

Roll peak ratio with an inclined roll axis.  When the roll axis is inclined the body's
roll is driven by the yaw acceleration as well as by ``a_y`` (the inertia about the
inclined axis couples them), so ``|roll / a_y|`` over a steering sweep peaks where the
``a_y`` gain has its minimum, not at the roll resonance.  The metric of eq. (10) is the
amplification of the roll mode itself, so we identify it: a least-squares fit of
``roll'' = -2 zeta w roll' - w^2 roll + b_a a_y + b_r yaw''`` to the sweep's time histories
(all measured quantities) separates the two inputs, and the ratio is the peak of the
identified oscillator's ``roll / a_y`` over its 0 Hz value,
``1 / (2 zeta sqrt(1 - zeta^2))`` (1 for ``zeta >= 1/sqrt(2)``).  The raw peak of
``|roll/a_y|`` below the null-gain frequency is reported beside it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.metrics.frequency_response import GAIN_MINIMUM_PROMINENCE, FrequencyResponse
from rh_exudyn.units import DEG, G


# --------------------------------------------------------------------------------------
# test definitions and steering inputs
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RampTest:
    """ISO 4138 constant-speed slow ramp.

    ``rate``: steering-wheel rate, rad/s; ``settle``: straight running before the ramp,
    s; ``fit_range``: lateral accelerations (m/s^2) between which the gradients are
    fitted (the linear region); ``max_lateral_acceleration``: where the ramp should end
    (m/s^2); ``duration``: ramp length, s (from the expected steady-state gain).
    """

    rate: float = 4.0 * DEG
    settle: float = 1.0
    fit_range: tuple[float, float] = (0.05 * G, 0.4 * G)
    duration: float = 20.0


@dataclass(frozen=True)
class SweepTest:
    """ISO 7401 logarithmic sine sweep of the steering wheel.

    ``amplitude``: steering-wheel amplitude, rad; ``f_start``, ``f_end``: Hz;
    ``duration``: sweep length, s; ``settle``: straight running before, s; ``tail``:
    zero steer after (the response decays), s; ``taper``: cosine taper at both ends, s.
    """

    amplitude: float = 10.0 * DEG
    f_start: float = 0.1
    f_end: float = 4.0
    duration: float = 30.0
    settle: float = 1.0
    tail: float = 3.0
    taper: float = 1.0


@dataclass(frozen=True)
class StepTest:
    """ISO 7401 step steer: steering-wheel angle ``amplitude`` (rad) reached in ``rise``
    s after ``settle`` s, held ``hold`` s."""

    amplitude: float = 20.0 * DEG
    settle: float = 1.0
    rise: float = 0.15
    hold: float = 4.0


#: most samples one virtual test's input may hold (2000 s at 1 ms): a typo such as a
#: sweep of 1e300 s is an input error, not an overflow or gigabytes of steering input
MAX_TEST_SAMPLES = 2_000_000


def _samples(key: str, dt: float, **times: float) -> int:
    """The number of steps of a test made of the phases ``times`` (s), checked: each finite
    and >= 0, their sum at most :data:`MAX_TEST_SAMPLES` steps of ``dt``."""
    for name, value in times.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
            raise SpecError(f"expected a {name} >= 0 s, found {value!r}", key=f"{key}.{name}")
    total = float(sum(times.values()))
    n = total / dt
    if not n <= MAX_TEST_SAMPLES:
        raise SpecError(f"expected a test of at most {MAX_TEST_SAMPLES} steps, found {total:g} s at a {dt:g} s step "
                        f"({n:.3g} steps)", key=key)
    return int(round(n))


def _check_step(time_step: float) -> float:
    if not (isinstance(time_step, (int, float)) and math.isfinite(time_step) and time_step > 0):
        raise SpecError(f"expected a time step > 0 s, found {time_step!r}", key="time_step")
    return float(time_step)


def ramp_input(test: RampTest, time_step: float) -> np.ndarray:
    """Steering-wheel angle (rad) at ``k * time_step``: zero, then a ramp at ``test.rate``."""
    dt = _check_step(time_step)
    if not test.rate > 0 or not test.duration > 0:
        raise SpecError(f"expected a ramp rate and duration > 0, found {test.rate!r}, {test.duration!r}",
                        key="ramp")
    n = _samples("ramp", dt, settle=test.settle, duration=test.duration)
    t = np.arange(n + 1) * dt
    return test.rate * np.maximum(0.0, t - test.settle)


def ramp_duration(rate: float, target_lateral_acceleration: float, expected_gain: float,
                  margin: float = 1.3) -> float:
    """Ramp length (s) that reaches ``target_lateral_acceleration`` (m/s^2) with the
    ``expected_gain`` ((m/s^2) per rad of steering wheel) times ``margin``."""
    if not expected_gain > 0:
        raise SimulationError(f"the car has no positive steady-state steering gain ({expected_gain:.3g} "
                              f"(m/s^2)/rad): it is unstable at the test speed (above its critical speed)")
    return margin * target_lateral_acceleration / expected_gain / rate


#: the transient of the ramp's lag that may remain when the fit range starts
RAMP_LAG_ERROR = 0.01


def quasi_steady_ramp_rate(time_constant: float, expected_gain: float, fit_start: float,
                           lag_error: float = RAMP_LAG_ERROR) -> float:
    """Steering-wheel rate (rad/s) of a quasi-steady ramp.

    A car whose slowest mode has the time constant ``time_constant`` (s) follows a ramp
    with a lag whose transient decays as ``exp(-t / tau)``; it biases the fitted gradient.
    The rate is chosen so that the transient has fallen below ``lag_error`` of the
    lateral acceleration's ramp rate by the time the quasi-steady ``a_y`` reaches
    ``fit_start`` (m/s^2, the fit range's lower end) with the ``expected_gain``
    ((m/s^2)/rad): ``fit_start / (gain rate) >= tau ln(1 / lag_error)``.
    """
    if not (time_constant > 0 and expected_gain > 0 and fit_start > 0 and 0 < lag_error < 1):
        raise SpecError(f"expected a time constant, gain and fit start > 0, found {time_constant!r}, "
                        f"{expected_gain!r}, {fit_start!r}", key="ramp")
    return fit_start / (expected_gain * time_constant * math.log(1.0 / lag_error))


def _taper(t: np.ndarray, t0: float, t1: float, width: float) -> np.ndarray:
    w = np.ones_like(t)
    w[(t < t0) | (t > t1)] = 0.0
    if width > 0:
        a = (t >= t0) & (t < t0 + width)
        w[a] = 0.5 - 0.5 * np.cos(math.pi * (t[a] - t0) / width)
        b = (t > t1 - width) & (t <= t1)
        w[b] = 0.5 - 0.5 * np.cos(math.pi * (t1 - t[b]) / width)
    return w


def sweep_input(test: SweepTest, time_step: float) -> np.ndarray:
    """Steering-wheel angle (rad): zero for ``settle`` s, a tapered logarithmic sine sweep
    from ``f_start`` to ``f_end`` Hz over ``duration`` s, then zero for ``tail`` s."""
    dt = _check_step(time_step)
    if not (0 < test.f_start < test.f_end and test.duration > 0 and test.amplitude > 0):
        raise SpecError("expected 0 < f_start < f_end, a duration > 0 and an amplitude > 0", key="sweep")
    if test.f_end > 0.25 / dt:
        raise SpecError(f"the sweep's end frequency {test.f_end:g} Hz needs a time step <= {0.25 / test.f_end:g} s",
                        key="sweep.f_end")
    n = _samples("sweep", dt, settle=test.settle, duration=test.duration, tail=test.tail)
    t = np.arange(n + 1) * dt
    tau = np.clip(t - test.settle, 0.0, test.duration)
    k = math.log(test.f_end / test.f_start) / test.duration
    phase = 2.0 * math.pi * test.f_start * (np.exp(k * tau) - 1.0) / k
    w = _taper(t, test.settle, test.settle + test.duration, test.taper)
    return test.amplitude * w * np.sin(phase)


def step_input(test: StepTest, time_step: float) -> np.ndarray:
    """Steering-wheel angle (rad): zero, a linear rise to ``amplitude`` in ``rise`` s, held."""
    dt = _check_step(time_step)
    if not (isinstance(test.rise, (int, float)) and math.isfinite(test.rise) and test.rise > 0):
        raise SpecError(f"expected a rise time > 0 s, found {test.rise!r}", key="step.rise")
    n = _samples("step", dt, settle=test.settle, rise=test.rise, hold=test.hold)
    t = np.arange(n + 1) * dt
    return test.amplitude * np.clip((t - test.settle) / test.rise, 0.0, 1.0)


# --------------------------------------------------------------------------------------
# steady state (ISO 4138)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SteadyState:
    """Gradients fitted over ``fit_range`` (m/s^2) of a constant-speed ramp.

    ``steer_gradient``: d(delta_sw)/d(a_y), rad per m/s^2; ``roll_gradient``:
    d(roll)/d(a_y), rad per m/s^2; ``understeer_gradient``: ``steer_gradient / r_dir -
    L / V^2``, rad per m/s^2; ``speed``: mean forward speed in the fit range, m/s;
    ``max_lateral_acceleration``: m/s^2 reached; ``r_squared``: of the steer fit.
    """

    steer_gradient: float
    roll_gradient: float
    understeer_gradient: float
    speed: float
    max_lateral_acceleration: float
    fit_range: tuple[float, float]
    r_squared: float
    steering_ratio: float
    wheelbase: float

    def metrics(self) -> dict[str, float]:
        """Reporting units: deg/g and g per 100 deg of steering wheel."""
        k = self.understeer_gradient
        cr = math.inf if k == 0 else 1.0 / (k * self.steering_ratio)
        return {
            "roll_gradient_deg_per_g": self.roll_gradient * G / DEG,
            "understeer_gradient_deg_per_g": k * G / DEG,
            "steering_sensitivity_g_per_100deg": cr * 100.0 * DEG / G,
            "steering_sensitivity_constant_speed_g_per_100deg": (1.0 / self.steer_gradient) * 100.0 * DEG / G,
        }


def _fit(x, y):
    A = np.column_stack([x, np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    ss = float(np.sum((y - y.mean()) ** 2))
    return float(coef[0]), (1.0 - float(np.sum(resid**2)) / ss) if ss > 0 else 0.0


def _fit_samples(ay, mask, lo: float, hi: float, ramp: str) -> np.ndarray:
    """Indices of the samples fitted for the gradients: those in ``mask`` with
    ``ay >= lo`` (m/s^2), up to the first that reaches ``hi`` (the caller checked that one
    does).  Fewer than 10 raise :class:`SimulationError` naming ``ramp`` to slow."""
    idx = np.nonzero(mask)[0]
    top = idx[np.argmax(ay[idx] >= hi)]
    sel = idx[(idx <= top) & (ay[idx] >= lo)]
    if sel.size < 10:
        raise SimulationError(f"only {sel.size} samples in the fit range {lo / G:.2f}-{hi / G:.2f} g; "
                              f"slow the {ramp} or shorten the time step")
    return sel


def _instability_cause(speed: float, critical_speed: float | None) -> str:
    if critical_speed is not None and math.isfinite(critical_speed):
        rel = "above" if speed >= critical_speed else "close to"
        return (f"the car is unstable or not quasi-steady at {speed * 3.6:.0f} km/h, {rel} its critical speed "
                f"{critical_speed * 3.6:.0f} km/h")
    return (f"the car's response at {speed * 3.6:.0f} km/h is not a steady turn (no critical speed is known for "
            f"it: the steering input may exceed its grip or the model fails at this speed)")


def excess_sideslip(h: dict, rear_distance: float) -> np.ndarray:
    """Sideslip (rad) beyond the path's kinematic sideslip ``atan(b r / u)``: what the
    measuring point (``rear_distance`` b, m, ahead of the rear axle) has on a slow turn
    with no tyre slip.  A tight slow turn has a large kinematic sideslip and none of it
    is a spin.  ``h`` holds ``sideslip``, ``yaw_rate`` and ``speed`` (SI)."""
    beta = np.asarray(h["sideslip"], dtype=float)
    kin = np.arctan2(rear_distance * np.asarray(h["yaw_rate"], dtype=float), np.asarray(h["speed"], dtype=float))
    return beta - kin


def steady_state_metrics(h: dict, steering_ratio: float, wheelbase: float,
                         fit_range: tuple[float, float] = (0.05 * G, 0.4 * G), *,
                         critical_speed: float | None = None, max_sideslip: float | None = None,
                         rear_distance: float | None = None) -> SteadyState:
    """Fit the ramp's gradients over ``fit_range`` of ``a_y`` (m/s^2).

    ``h`` holds ``steering_wheel_angle``, ``a_y``, ``roll``, ``speed`` (SI).  Samples are
    taken while the steering wheel turns (after it leaves zero) and ``a_y`` is inside the
    range, up to the first time ``a_y`` leaves the range at its top.  ``critical_speed``
    (m/s) of an oversteering car, if known, goes into the error messages; an
    understeering car has none and no message claims one.  With ``max_sideslip`` (rad)
    and ``rear_distance`` (m, the CG ahead of the rear axle) a run whose sideslip leaves
    the path's kinematic sideslip by more (:func:`excess_sideslip`) is a spin; the
    simulating model screens spins with the same threshold
    (``rh_exudyn.sim.handling_model.MAX_SIDESLIP``, passed by ``rh_exudyn.study.correlate``).

    Raises
    ------
    SimulationError
        If the car does not reach the top of the range, or its response is not a
        stable, nearly linear rise (the car is unstable at this speed).
    """
    delta, ay, roll, speed = (np.asarray(h[k], dtype=float) for k in ("steering_wheel_angle", "a_y", "roll",
                                                                       "speed"))
    lo, hi = fit_range
    moving = delta > 0.0
    v_mean = float(np.mean(speed))
    cause = _instability_cause(v_mean, critical_speed)
    excess = 0.0
    if max_sideslip is not None and rear_distance is not None and "sideslip" in h:
        excess = float(np.max(np.abs(excess_sideslip(h, rear_distance))))
    if (max_sideslip is not None and excess > max_sideslip) or np.max(np.abs(ay)) > 3.0 * G:
        raise SimulationError(f"the car spins in the steady-state ramp (sideslip {excess:.2f} rad beyond the path's "
                              f"kinematic sideslip, a_y {np.max(np.abs(ay)) / G:.2f} g): {cause}")
    ay_max = float(np.max(ay[moving])) if np.any(moving) else 0.0
    if ay_max < hi:
        raise SimulationError(f"the car reaches {ay_max / G:.3f} g in the steady-state ramp, short of the "
                              f"{hi / G:.2f} g the gradients are fitted to (steering-wheel angle "
                              f"{float(delta.max()) / DEG:.0f} deg); it cannot reach the ramp's lateral acceleration"
                              + (f": the response is not quasi-steady near its critical speed "
                                 f"{critical_speed * 3.6:.0f} km/h" if critical_speed is not None
                                 and math.isfinite(critical_speed) else ""))
    sel = _fit_samples(ay, moving, lo, hi, "ramp")
    k_delta, r2 = _fit(ay[sel], delta[sel])
    k_roll, _ = _fit(ay[sel], roll[sel])
    v = float(np.mean(speed[sel]))
    if not k_delta > 0 or r2 < 0.98:
        raise SimulationError(f"the steady-state ramp's a_y does not rise steadily with the steering wheel "
                              f"(slope {k_delta:.3g} rad/(m/s^2), R^2 {r2:.3f}): {cause}")
    K = k_delta / steering_ratio - wheelbase / v**2
    return SteadyState(steer_gradient=k_delta, roll_gradient=k_roll, understeer_gradient=K, speed=v,
                       max_lateral_acceleration=ay_max, fit_range=(float(lo), float(hi)), r_squared=r2,
                       steering_ratio=float(steering_ratio), wheelbase=float(wheelbase))


# --------------------------------------------------------------------------------------
# steady state, constant radius (ISO 4138)
# --------------------------------------------------------------------------------------
#: ISO 4138's smallest path radius for the constant-radius method, m (100 m preferred)
MIN_PATH_RADIUS = 30.0
#: the handling tests refuse a speed above this (m/s), the test speed of the constant-speed
#: ramp and the top speed of the constant-radius run alike: the model and its tyres are
#: linear-range passenger-car models
MAX_TEST_SPEED = 300.0 / 3.6


@dataclass(frozen=True)
class ConstantRadiusTest:
    """ISO 4138 constant-radius run: a slow speed ramp on a circle of ``radius`` (m).

    The car starts at the speed of ``start_lateral_acceleration`` (``V_0 = sqrt(a R)``),
    holds it for ``settle`` s, then accelerates at ``acceleration`` (m/s^2) up to the speed
    of ``end_lateral_acceleration``; the gradients are fitted over ``fit_range`` (m/s^2)
    while the radial path error stays within ``radius_tolerance`` (fraction of R).
    """

    radius: float
    acceleration: float = 0.25
    start_lateral_acceleration: float = 0.02 * G
    end_lateral_acceleration: float = 0.5 * G
    settle: float = 2.0
    fit_range: tuple[float, float] = (0.05 * G, 0.4 * G)
    radius_tolerance: float = 0.005

    @property
    def start_speed(self) -> float:
        return math.sqrt(self.start_lateral_acceleration * self.radius)

    @property
    def end_speed(self) -> float:
        return math.sqrt(self.end_lateral_acceleration * self.radius)

    @property
    def ramp_duration(self) -> float:
        """Length of the speed ramp, s."""
        return (self.end_speed - self.start_speed) / self.acceleration

    @property
    def duration(self) -> float:
        """Length of the run, s."""
        return self.settle + self.ramp_duration

    def to_dict(self) -> dict:
        return {"radius": self.radius, "acceleration": self.acceleration, "start_speed": self.start_speed,
                "end_speed": self.end_speed, "settle": self.settle, "duration": self.duration,
                "fit_range_g": [self.fit_range[0] / G, self.fit_range[1] / G],
                "radius_tolerance": self.radius_tolerance}


def check_path_radius(radius, wheelbase: float, steering_ratio: float, max_steering_wheel_angle: float,
                      key: str = "constant_radius", end_lateral_acceleration: float = 0.5 * G) -> float:
    """The path radius (m) if a constant-radius run can use it, else :class:`SpecError`.

    It must be a finite number of at least :data:`MIN_PATH_RADIUS` (ISO 4138), the
    Ackermann steering-wheel angle ``r_dir L / R`` of the path must use at most half of
    ``max_steering_wheel_angle`` (rad), leaving the rest for the understeer part, and the
    speed of ``end_lateral_acceleration`` (m/s^2) on it, ``sqrt(a R)``, where the run's
    speed ramp ends, must not exceed :data:`MAX_TEST_SPEED`.
    """
    if not (isinstance(radius, (int, float)) and not isinstance(radius, bool) and math.isfinite(radius)
            and radius > 0.0):
        raise SpecError(f"expected a path radius > 0 m, found {radius!r}", key=key)
    if radius < MIN_PATH_RADIUS:
        raise SpecError(f"expected a path radius >= {MIN_PATH_RADIUS:g} m (ISO 4138's smallest; 100 m preferred), "
                        f"found {radius:g} m", key=key)
    r_max = MAX_TEST_SPEED**2 / end_lateral_acceleration
    if radius > r_max:
        raise SpecError(f"expected a path radius <= {r_max:.0f} m: the run drives to "
                        f"{math.sqrt(end_lateral_acceleration * radius) * 3.6:.0f} km/h to reach "
                        f"{end_lateral_acceleration / G:.2f} g on it, above the {MAX_TEST_SPEED * 3.6:.0f} km/h the "
                        f"handling tests accept; found {radius:g} m", key=key)
    need = steering_ratio * wheelbase / radius
    if need > 0.5 * max_steering_wheel_angle:
        rmin = 2.0 * steering_ratio * wheelbase / max_steering_wheel_angle
        raise SpecError(f"expected a path radius >= {rmin:.1f} m for this car (its Ackermann steering-wheel angle "
                        f"would be {need / DEG:.0f} deg of the driver's {max_steering_wheel_angle / DEG:.0f} deg), "
                        f"found {radius:g} m", key=key)
    return float(radius)


@dataclass(frozen=True)
class ConstantRadius:
    """Gradients fitted over ``fit_range`` (m/s^2) of a constant-radius run.

    ``steer_gradient``: d(delta_sw)/d(a_y), rad per m/s^2; ``understeer_gradient``:
    ``steer_gradient / r_dir`` (``L / R`` is constant), rad per m/s^2;
    ``roll_gradient``: rad per m/s^2; ``speed_range``: forward speeds over the fit, m/s;
    ``max_radius_error``: largest |radial path error| over the fit, m;
    ``radius_error_drift``: its change over the fit range (last minus first sample, m).
    """

    radius: float
    steer_gradient: float
    roll_gradient: float
    understeer_gradient: float
    speed_range: tuple[float, float]
    max_radius_error: float
    radius_error_drift: float
    max_lateral_acceleration: float
    fit_range: tuple[float, float]
    r_squared: float
    steering_ratio: float
    wheelbase: float
    test_speed: float

    def metrics(self) -> dict[str, float]:
        """The keys of the constant-speed record; the frequency metrics are NaN (no sweep),
        and the constant-speed sensitivity is ``1 / ((L / V^2 + K) r_dir)`` at the test
        speed with this run's K."""
        k = self.understeer_gradient
        cr = math.inf if k == 0 else 1.0 / (k * self.steering_ratio)
        den = (self.wheelbase / self.test_speed**2 + k) * self.steering_ratio
        cs = 1.0 / den if den > 0 else math.nan  # above the critical speed: no steady state
        return {
            "roll_gradient_deg_per_g": self.roll_gradient * G / DEG,
            "understeer_gradient_deg_per_g": k * G / DEG,
            "steering_sensitivity_g_per_100deg": cr * 100.0 * DEG / G,
            "steering_sensitivity_constant_speed_g_per_100deg": cs * 100.0 * DEG / G,
            "lateral_accel_bandwidth_hz": math.nan,
            "null_gain_frequency_hz": math.nan,
            "roll_peak_ratio": math.nan,
            **{k: math.nan for k in STEP_METRICS + SWEEP_TRANSIENT_METRICS},  # no step, no sweep
        }

    def extra(self) -> dict:
        return {"radius": self.radius, "speed_range": list(self.speed_range),
                "max_radius_error": self.max_radius_error, "radius_error_drift": self.radius_error_drift,
                "max_lateral_acceleration_g": self.max_lateral_acceleration / G, "r_squared": self.r_squared}


def constant_radius_metrics(h: dict, test: ConstantRadiusTest, steering_ratio: float, wheelbase: float,
                            test_speed: float) -> ConstantRadius:
    """Fit the constant-radius run's gradients over ``test.fit_range`` of ``a_y``.

    ``h`` holds ``t``, ``steering_wheel_angle``, ``a_y``, ``roll``, ``speed`` and
    ``path_radius_error`` (SI).  Samples are taken after ``test.settle`` while ``a_y`` is
    in the range, up to the first time it leaves the range at its top.

    Raises
    ------
    SimulationError
        If the car does not reach the top of the range, the driver does not hold the
        radius within ``test.radius_tolerance`` over the fit, or the steering does not
        rise steadily with ``a_y``.
    """
    t, delta, ay, roll, speed, err = (np.asarray(h[k], dtype=float) for k in (
        "t", "steering_wheel_angle", "a_y", "roll", "speed", "path_radius_error"))
    lo, hi = test.fit_range
    R = test.radius
    run = t >= test.settle
    ay_max = float(np.max(ay[run])) if np.any(run) else 0.0
    if ay_max < hi:
        raise SimulationError(f"the car reaches {ay_max / G:.3f} g on the {R:g} m circle, short of the {hi / G:.2f} g "
                              f"the gradients are fitted to (top speed {float(np.max(speed)) * 3.6:.0f} km/h); it "
                              f"cannot reach the lateral acceleration range")
    sel = _fit_samples(ay, run, lo, hi, "speed ramp")
    e_max = float(np.max(np.abs(err[sel])))
    if e_max > test.radius_tolerance * R:
        raise SimulationError(f"the driver holds the {R:g} m circle only within {e_max:.3f} m over the fit range "
                              f"(tolerance {test.radius_tolerance * R:.3f} m): the car cannot follow the path "
                              f"through the lateral acceleration range")
    k_delta, r2 = _fit(ay[sel], delta[sel])
    k_roll, _ = _fit(ay[sel], roll[sel])
    # an oversteering car's steering falls with a_y (K < 0) and a neutral one's stays put,
    # so the check is the scatter about the line: R^2, or a residual below 0.01 deg of road wheel
    resid = delta[sel] - (k_delta * ay[sel] + float(np.mean(delta[sel]) - k_delta * np.mean(ay[sel])))
    if r2 < 0.98 and float(np.sqrt(np.mean(resid**2))) / steering_ratio > 0.01 * DEG:
        raise SimulationError(f"the steering-wheel angle is not a steady function of a_y on the {R:g} m circle "
                              f"(slope {k_delta:.3g} rad/(m/s^2), R^2 {r2:.3f}): the car is not in a steady "
                              f"state, unstable above its critical speed")
    return ConstantRadius(radius=float(R), steer_gradient=k_delta, roll_gradient=k_roll,
                          understeer_gradient=k_delta / steering_ratio,
                          speed_range=(float(speed[sel].min()), float(speed[sel].max())), max_radius_error=e_max,
                          radius_error_drift=float(err[sel[-1]] - err[sel[0]]), max_lateral_acceleration=ay_max,
                          fit_range=(float(lo), float(hi)), r_squared=r2, steering_ratio=float(steering_ratio),
                          wheelbase=float(wheelbase), test_speed=float(test_speed))


# --------------------------------------------------------------------------------------
# frequency response (ISO 7401)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepResponse:
    """Frequency response of a sweep at the FFT bins inside the excited band.

    ``f`` (Hz); ``a_y`` = a_y/delta_sw (complex, (m/s^2)/rad); ``roll`` = roll/a_y
    (complex, rad per m/s^2); ``coherence`` of a_y with delta_sw (Welch, 0-1);
    ``yaw_rate`` = r/delta_sw (complex, (rad/s)/rad), None if the run has no yaw rate.

    The curves as the type the analytic models produce
    (:class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse`, measured: no
    ``system``) are :attr:`lateral_accel` and :attr:`yaw_rate_response`, each
    normalised by its own low-frequency gain (:meth:`low_frequency_gain`); the metrics
    come from that type's searches.
    """

    f: np.ndarray
    a_y: np.ndarray
    roll: np.ndarray
    coherence: np.ndarray
    yaw_rate: np.ndarray | None = None

    def low_frequency_gain(self, values: np.ndarray | None = None) -> float:
        """The sweep's own steady-state gain of ``values`` (default ``a_y``): the mean of
        ``|values|`` over the ``LOW_FREQUENCY_BINS`` lowest bins whose coherence exceeds
        ``LOW_FREQUENCY_COHERENCE`` (0.15-0.21 Hz for the default sweep); NaN if none does."""
        ok = np.nonzero(self.coherence > LOW_FREQUENCY_COHERENCE)[0][:LOW_FREQUENCY_BINS]
        values = self.a_y if values is None else values
        return float(np.mean(np.abs(values[ok]))) if ok.size else math.nan

    @property
    def lateral_accel(self) -> FrequencyResponse:
        """``a_y/delta_sw`` ((m/s^2)/rad), steady state the sweep's low-frequency gain."""
        return FrequencyResponse(self.f, self.a_y, self.low_frequency_gain(), label="sweep a_y")

    @property
    def yaw_rate_response(self) -> FrequencyResponse | None:
        """``r/delta_sw`` ((rad/s)/rad), steady state its gain over the same low bins as
        :attr:`lateral_accel`'s; None without a yaw rate."""
        if self.yaw_rate is None:
            return None
        return FrequencyResponse(self.f, self.yaw_rate, self.low_frequency_gain(self.yaw_rate), label="sweep yaw rate")

    @property
    def gain(self) -> np.ndarray:
        return np.abs(self.a_y)

    @property
    def phase_deg(self) -> np.ndarray:
        return self.lateral_accel.phase_deg

    @property
    def roll_gain(self) -> np.ndarray:
        return np.abs(self.roll)

    @property
    def yaw_rate_phase_deg(self) -> np.ndarray:
        return self.yaw_rate_response.phase_deg


def frequency_response(h: dict, test: SweepTest, time_step: float, *, band=(1.25, 0.9)) -> SweepResponse:
    """``a_y/delta_sw`` and ``roll/a_y`` of a sweep run as the ratio of full-record
    spectra (exact for a linear system once the response has decayed), at the bins
    between ``band[0] f_start`` and ``band[1] f_end``; coherence by Welch averaging."""
    dt = _check_step(time_step)
    t = np.asarray(h["t"], dtype=float)
    start = int(round(test.settle / dt))
    delta = np.asarray(h["steering_wheel_angle"], dtype=float)[start:]
    ay = np.asarray(h["a_y"], dtype=float)[start:]
    roll = np.asarray(h["roll"], dtype=float)[start:]
    ay = ay - ay[0]
    roll = roll - roll[0]
    n = delta.size
    if n < 16 or t.size != np.asarray(h["a_y"]).size:
        raise SimulationError("the sweep run is too short for a frequency response")
    f = np.fft.rfftfreq(n, dt)
    X, Y, R = np.fft.rfft(delta), np.fft.rfft(ay), np.fft.rfft(roll)
    keep = (f >= band[0] * test.f_start) & (f <= band[1] * test.f_end)
    nper = min(n, int(round(8.0 / dt)))
    fc, coh = signal.coherence(delta, ay, fs=1.0 / dt, nperseg=nper, noverlap=nper * 3 // 4)
    yaw = None
    if "yaw_rate" in h:
        r = np.asarray(h["yaw_rate"], dtype=float)[start:]
        yaw = (np.fft.rfft(r - r[0]) / X)[keep]
    return SweepResponse(f=f[keep], a_y=Y[keep] / X[keep], roll=R[keep] / Y[keep],
                         coherence=np.interp(f[keep], fc, coh), yaw_rate=yaw)


def identify_roll_mode(h: dict, test: SweepTest, time_step: float) -> tuple[float, float, float]:
    """Fit ``roll'' = -2 zeta w roll' - w^2 roll + b_a a_y + b_r yaw''`` (least squares over
    the sweep) and return ``(w / 2 pi in Hz, zeta, b_a / w^2 in rad per m/s^2)``."""
    start = int(round(test.settle / _check_step(time_step)))
    cols = [np.asarray(h[k], dtype=float)[start:] for k in ("roll_rate", "roll", "a_y", "yaw_acc")]
    cols[1] = cols[1] - cols[1][0]
    cols[2] = cols[2] - cols[2][0]
    y = np.asarray(h["roll_acc"], dtype=float)[start:]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    w2 = -coef[1]
    if not w2 > 0:
        raise SimulationError("the identified roll mode has no positive stiffness")
    w = math.sqrt(w2)
    return w / (2 * math.pi), float(-coef[0] / (2 * w)), float(coef[2] / w2)


def oscillator_peak_ratio(zeta: float) -> float:
    """Peak of a second-order system's gain over its 0 Hz value, ``1/(2 zeta sqrt(1-zeta^2))``
    for ``0 < zeta < 1/sqrt(2)``, else 1; NaN for ``zeta <= 0`` (an undamped or unstable
    oscillator has no finite peak: not a physical roll mode)."""
    if not zeta > 0.0:
        return math.nan
    if zeta >= 1.0 / math.sqrt(2.0):
        return 1.0
    return 1.0 / (2.0 * zeta * math.sqrt(1.0 - zeta * zeta))


#: coherence (a_y with delta_sw) a low-frequency bin needs to enter the sweep's own
#: steady-state gain, and how many of the lowest such bins are averaged
LOW_FREQUENCY_COHERENCE = 0.95
LOW_FREQUENCY_BINS = 3
#: depth criterion of the null gain, the shared gain-minimum search's
#: (:data:`rh_exudyn.metrics.frequency_response.GAIN_MINIMUM_PROMINENCE`): a local minimum
#: of the gain counts only if the gain rises by at least this factor on both sides, and
#: only inside the band (a minimum at the band's edge is not a minimum)
NULL_GAIN_PROMINENCE = GAIN_MINIMUM_PROMINENCE


def low_frequency_gain(resp: SweepResponse) -> float:
    """The sweep's own steady-state gain ((m/s^2)/rad): the mean of ``|a_y/delta_sw|``
    over the ``LOW_FREQUENCY_BINS`` lowest bins whose coherence exceeds
    ``LOW_FREQUENCY_COHERENCE`` (0.15-0.21 Hz for the default sweep); NaN if none does."""
    return resp.low_frequency_gain()


def null_gain(f: np.ndarray, gain: np.ndarray, f_low: float) -> tuple[float, int, str]:
    """The null-gain frequency: the first local minimum of ``gain`` above ``f_low`` (Hz)
    whose prominence (the gain rises by ``NULL_GAIN_PROMINENCE`` on both sides) marks
    it as a true minimum, refined by the vertex of a least-squares parabola of log gain
    over log frequency within +-20 % of its bin
    (:meth:`~rh_exudyn.metrics.frequency_response.FrequencyResponse.gain_minimum` of the
    measured curve).

    Returns ``(frequency_hz, bin index, reason)``: NaN, -1 and why when there is no such
    minimum (a gain that falls or rises to the band's edge has none), else reason ``""``.
    """
    curve = FrequencyResponse(np.asarray(f, dtype=float), np.asarray(gain, dtype=float), 1.0)
    return curve.gain_minimum(f_low)


#: frequency (Hz) at which the sweep's gains and phases are read (ISO 7401 reports 1 Hz)
PHASE_FREQUENCY_HZ = 1.0
#: keys of the sweep's yaw-rate and phase figures in :func:`frequency_metrics`
SWEEP_TRANSIENT_METRICS = ("yaw_rate_gain_1hz", "yaw_rate_phase_1hz_deg", "lateral_accel_phase_1hz_deg",
                           "yaw_rate_bandwidth_hz")


def checked_peak_ratio(value: float, what: str, zeta: float | None = None) -> tuple[float, str]:
    """A peak / steady-state ratio if it is physical (finite and >= 1: a peak is never below
    the steady state), else ``(NaN, reason)``."""
    if math.isfinite(value) and value >= 1.0:
        return float(value), ""
    damping = f" (identified roll damping ratio {zeta:.3g}, not > 0)" if zeta is not None and not zeta > 0 else ""
    return math.nan, (f"the {what} is {value:.4g}{damping}: a peak / steady-state ratio is >= 1, so the sweep "
                      f"does not identify a physical roll mode")


def frequency_metrics(resp: SweepResponse, steady_gain: float | None = None,
                      roll_gradient: float | None = None, roll_mode: tuple | None = None,
                      notes: dict | None = None) -> dict[str, float]:
    """Bandwidth, null gain and roll peak of a sweep response.

    Parameters
    ----------
    resp : SweepResponse
    steady_gain : float, optional
        Steady-state ``a_y/delta_sw`` ((m/s^2)/rad) the gain is normalised by; default
        the sweep's own low-frequency gain (:func:`low_frequency_gain`, ISO 7401
        practice: the same run, the same amplitude).
    roll_gradient : float, optional
        Steady-state roll/a_y (rad per m/s^2) for the raw roll peak; default the
        lowest bin's.
    roll_mode : tuple, optional
        :func:`identify_roll_mode`'s result; gives ``roll_peak_ratio``.

    Returns
    -------
    dict
        ``lateral_accel_bandwidth_hz`` (first -3 dB crossing, NaN if none),
        ``null_gain_frequency_hz`` (:func:`null_gain` above the bandwidth, NaN if there
        is no true minimum), ``null_gain_depth`` (minimum / steady-state gain),
        ``steady_gain`` (the normalising gain), ``roll_peak_ratio``,
        ``roll_peak_ratio_raw`` (peak of |roll/a_y| below the null gain over its steady
        state), ``roll_frequency_hz``, ``roll_damping_ratio``, ``min_coherence`` (below
        the null gain, or over the band when there is none); with a yaw rate in
        ``resp``, :data:`SWEEP_TRANSIENT_METRICS`: the yaw-rate gain at
        :data:`PHASE_FREQUENCY_HZ` over its own low-frequency gain (same bins as the
        ``a_y`` one), the phases of ``r/delta_sw`` and ``a_y/delta_sw`` there (deg, negative
        = lagging the steering) and the yaw rate's -3 dB bandwidth.
    notes : dict, optional
        Filled with metric key -> why, for every figure refused as NaN (a roll peak
        ratio outside its physical range, >= 1).
    """
    notes = {} if notes is None else notes
    ay = resp.lateral_accel
    if steady_gain:
        ay = dataclasses.replace(ay, steady_state=float(steady_gain))
    f, g, g0 = ay.frequency_hz, ay.gain, ay.steady_state
    bw = ay.bandwidth_hz()
    f_null, j, _ = ay.gain_minimum(bw if bw == bw else None)
    rg = resp.roll_gain
    r0 = abs(roll_gradient) if roll_gradient else float(rg[0])
    under = f < 0.8 * f_null if f_null == f_null else np.ones(f.shape, dtype=bool)
    raw = float(np.max(rg[under]) / r0) if np.any(under) else math.nan
    out = {
        "lateral_accel_bandwidth_hz": bw,
        "null_gain_frequency_hz": f_null,
        "null_gain_depth": float(g[j] / g0) if j >= 0 else math.nan,
        "steady_gain": g0,
        "roll_peak_ratio_raw": raw,
        "min_coherence": float(np.min(resp.coherence[under])) if np.any(under) else math.nan,
    }
    raw, why_raw = checked_peak_ratio(raw, "raw roll peak ratio")
    out["roll_peak_ratio_raw"] = raw
    if why_raw:
        notes["roll_peak_ratio_raw"] = why_raw
    if roll_mode is not None:
        fr, zeta, _ = roll_mode
        ratio, why = checked_peak_ratio(oscillator_peak_ratio(zeta), "identified roll peak ratio", zeta)
        out.update(roll_peak_ratio=ratio, roll_frequency_hz=fr, roll_damping_ratio=zeta)
    else:
        ratio, why = raw, why_raw
        out["roll_peak_ratio"] = raw
    if why:
        notes["roll_peak_ratio"] = why
    yaw = resp.yaw_rate_response
    if yaw is not None:
        f1 = PHASE_FREQUENCY_HZ
        out.update(yaw_rate_gain_1hz=yaw.normalised_gain_at(f1), yaw_rate_phase_1hz_deg=yaw.phase_deg_at(f1),
                   lateral_accel_phase_1hz_deg=ay.phase_deg_at(f1), yaw_rate_bandwidth_hz=yaw.bandwidth_hz())
        if not f[0] <= f1 <= f[-1]:
            for k in SWEEP_TRANSIENT_METRICS[:3]:
                notes[k] = f"{PHASE_FREQUENCY_HZ:g} Hz is outside the swept band {f[0]:.3g}-{f[-1]:.3g} Hz"
        if not math.isfinite(out["yaw_rate_bandwidth_hz"]):
            notes["yaw_rate_bandwidth_hz"] = "the normalised yaw-rate gain does not fall to -3 dB inside the swept band"
    return out


# --------------------------------------------------------------------------------------
# step steer (ISO 7401)
# --------------------------------------------------------------------------------------
#: a step response counts as settled when its last second stays within this fraction
#: of its mean (a yaw rate still drifting there has no steady state to refer to)
STEP_SETTLED_TOLERANCE = 0.02
#: smallest overshoot (fraction) that counts as a yaw-rate peak: below it a peak is not
#: told apart from the steady state's own ripple
MIN_OVERSHOOT = 0.005
#: keys of :func:`step_metrics`'s record (the transient metrics of the step steer)
STEP_METRICS = ("yaw_rate_response_time_s", "yaw_rate_peak_response_time_s", "yaw_rate_overshoot_percent",
                "lateral_accel_response_time_s")


def _crossing_time(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time ``y`` reaches ``level`` (linear interpolation between samples); NaN if never."""
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


def _peak(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Time and value of the largest sample of ``y``, refined by the vertex of the
    parabola through it and its neighbours (a sampled peak is quantised to the step)."""
    i = int(np.argmax(y))
    if 0 < i < y.size - 1:
        y0, y1, y2 = y[i - 1], y[i], y[i + 1]
        den = y0 - 2.0 * y1 + y2
        if den < 0:
            d = 0.5 * (y0 - y2) / den
            dt = 0.5 * (t[i + 1] - t[i - 1])
            return float(t[i] + d * dt), float(y1 - 0.25 * (y0 - y2) * d)
    return float(t[i]), float(y[i])


def step_metrics(h: dict, test: StepTest, notes: dict | None = None) -> dict[str, float]:
    """Transient metrics of an ISO 7401 step steer, times from 50 % of the steering input
    (``test.settle + test.rise / 2``):

    * ``yaw_rate_response_time_s``: to 90 % of the steady yaw rate;
    * ``yaw_rate_peak_response_time_s``: to the yaw-rate peak;
    * ``yaw_rate_overshoot_percent``: ``100 (peak / steady - 1)`` (0 without a peak
      :data:`MIN_OVERSHOOT` above the steady state; the peak time is then NaN);
    * ``lateral_accel_response_time_s``: to 90 % of the steady lateral acceleration;
    * ``steady_yaw_rate`` (rad/s) and ``steady_lateral_acceleration`` (m/s^2): means over
      the last second.

    ``response_time_s``, ``peak_response_time_s`` and ``overshoot`` (a fraction) repeat
    the yaw-rate figures under their short names.

    ``h`` holds ``t``, ``yaw_rate`` and, optionally, ``a_y`` (SI).  A response that never reaches 90 %
    of its steady value, or has no settled steady state (the last second varies by more
    than :data:`STEP_SETTLED_TOLERANCE`, or its mean is not of the steering's sign), gives
    NaN for its figures, never 0 s; the reason goes into ``notes`` (metric key -> why)
    when a dict is given.
    """
    notes = {} if notes is None else notes
    t = np.asarray(h["t"], dtype=float)
    t50 = test.settle + 0.5 * test.rise
    last = t >= t[-1] - 1.0
    after = t >= t50
    out: dict[str, float] = {}
    sign = 1.0 if test.amplitude >= 0 else -1.0
    for label, key, keys in (("yaw rate", "yaw_rate", STEP_METRICS[:3]), ("lateral acceleration", "a_y",
                                                                         STEP_METRICS[3:])):
        if key not in h:
            continue
        y = np.asarray(h[key], dtype=float) * sign
        ss = float(np.mean(y[last]))
        spread = float(np.max(np.abs(y[last] - ss))) if np.any(last) else math.inf
        steady_key = "steady_yaw_rate" if key == "yaw_rate" else "steady_lateral_acceleration"
        out[steady_key] = ss * sign
        why = ""
        if not (math.isfinite(ss) and ss > 0.0):
            why = f"the step steer gives no steady {label} of the steering's sign (mean of the last second {ss:.3g})"
        elif spread > STEP_SETTLED_TOLERANCE * ss:
            why = (f"the {label} has not settled in the last second of the step steer (it varies by "
                   f"{100 * spread / ss:.1f} % of its mean, more than {100 * STEP_SETTLED_TOLERANCE:.0f} %)")
        if why:
            for k in keys:
                out[k] = math.nan
                notes[k] = why
            continue
        yy, tt = y[after] / ss, t[after]
        t90 = _crossing_time(tt, yy, 0.9)
        if math.isnan(t90):
            why = f"the {label} never reaches 90 % of its steady value after the step"
            out[keys[0]] = math.nan
            notes[keys[0]] = why
        else:
            out[keys[0]] = t90 - t50
        if key == "yaw_rate":
            tp, yp = _peak(tt, yy)
            if yp > 1.0 + MIN_OVERSHOOT:
                out["yaw_rate_peak_response_time_s"] = tp - t50
                out["yaw_rate_overshoot_percent"] = 100.0 * (yp - 1.0)
            else:
                out["yaw_rate_peak_response_time_s"] = math.nan
                notes["yaw_rate_peak_response_time_s"] = (f"the yaw rate has no peak {100 * MIN_OVERSHOOT:.1f} % above "
                                                          f"its steady value (no overshoot)")
                out["yaw_rate_overshoot_percent"] = 0.0
    out.update(response_time_s=out["yaw_rate_response_time_s"],
               peak_response_time_s=out["yaw_rate_peak_response_time_s"],
               overshoot=out["yaw_rate_overshoot_percent"] / 100.0)
    return out
