"""Linear handling responses (METHOD 4.4-4.5, paper eqs. (9)-(10)) and their metrics.

This module owns the analytic models over frequency and time of the handling metrics,
as plain functions of plain numbers (SI: kg, m, s, N, rad) so that they can be
re-evaluated from the printed inputs:

* the lateral-acceleration response to steering, ``a_y / delta``: eq. (9) as printed and
  re-derived (:func:`eq9_printed_polynomials`, :func:`eq9_polynomials`), the full linear
  bicycle model (:func:`bicycle_polynomials`) and the linear yaw-roll model
  (:func:`yaw_roll_response`, :func:`yaw_roll_state_space`);
* the -3 dB bandwidth (:func:`bandwidth_hz`) and the null-gain frequency of eq. (9)
  (:func:`null_gain_frequency_hz`);
* the roll response of eq. (10) (:func:`roll_polynomials`, :func:`roll_response`) and its
  peak / steady-state ratio (:func:`peak_ratio`);
* the ISO 7401 transient metrics of a linear model: its exact step-steer history
  (:func:`linear_step_history`) through the simulated test's extraction, the yaw rate's
  gain, phase and bandwidth, the a_y phase (:func:`linear_transient_metrics`).

Curves are :class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse` objects that
carry the function they were sampled from; bandwidth, gain minimum, peak and phase come
from that type's searches (one edge rule for the analytic and the simulated side) on
:data:`~rh_exudyn.metrics.frequency_response.SEARCH_GRID_HZ`, never on a plotting grid.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.metrics.frequency_response import (
    SEARCH_GRID_HZ,
    FrequencyResponse,
    search_grid,
)
from rh_exudyn.units import G

__all__ = [
    "ANALYTIC_STEP",
    "ANALYTIC_STEP_TIME_STEP",
    "FREQUENCY_GRID_HZ",
    "TRANSIENT_METRICS",
    "bandwidth_hz",
    "bicycle_polynomials",
    "eq9_polynomials",
    "eq9_printed_polynomials",
    "lateral_accel_response",
    "linear_step_history",
    "linear_transient_metrics",
    "null_gain_frequency_hz",
    "peak_ratio",
    "roll_polynomials",
    "roll_response",
    "state_space_frequency_response",
    "state_space_response",
    "yaw_roll_response",
    "yaw_roll_state_space",
]

#: Frequencies (Hz) at which the responses are tabulated: 0.01 Hz to 10 Hz, log-spaced.
FREQUENCY_GRID_HZ = np.logspace(-2, 1, 601)
FREQUENCY_GRID_HZ.setflags(write=False)


# --------------------------------------------------------------------------------------
# lateral acceleration response, eq. (9), the linear bicycle and yaw-roll models
# --------------------------------------------------------------------------------------
def _bicycle_groups(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed):
    cf, cr = 2.0 * c_front, 2.0 * c_rear  # axle stiffnesses
    b = wheelbase - a
    y = cf + cr
    n = a * cf - b * cr
    q = a * a * cf + b * b * cr
    den = np.array([total_mass * yaw_inertia,
                    (total_mass * q + yaw_inertia * y) / speed,
                    cf * cr * wheelbase**2 / speed**2 - total_mass * n])
    return cf, cr, b, y, den


def bicycle_polynomials(total_mass: float, yaw_inertia: float, a: float, wheelbase: float,
                        c_front: float, c_rear: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (highest power of s first) of the linear bicycle
    model's ``a_y / delta`` (m/s^2 per rad of road-wheel angle).

    ``a_y/delta = C_F (J_z s^2 + L b C_R s / V + L C_R) / (M J_z s^2 + (M Q + J_z Y) s / V
    + C_F C_R L^2 / V^2 - M N)`` with axle stiffnesses ``C_F = 2 c_front``,
    ``C_R = 2 c_rear``, ``Y = C_F + C_R``, ``N = a C_F - b C_R``, ``Q = a^2 C_F + b^2 C_R``.

    Parameters
    ----------
    total_mass : float
        M (kg).
    yaw_inertia : float
        J_z about the vertical axis through the CG (kg m^2).
    a : float
        CG to front axle (m).
    wheelbase : float
        L (m).
    c_front, c_rear : float
        Cornering stiffness per tyre (N/rad).
    speed : float
        V (m/s).
    """
    cf, cr, b, _, den = _bicycle_groups(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    num = cf * np.array([yaw_inertia, wheelbase * b * cr / speed, wheelbase * cr])
    return num, den


def eq9_polynomials(total_mass: float, yaw_inertia: float, a: float, wheelbase: float,
                    c_front: float, c_rear: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator (powers of s, highest first) of eq. (9)'s ``a_y/delta``.

    Both sides of the bicycle model divided by ``Y = 2(c_front + c_rear)``; the
    right-hand side is the paper's ``2 C_f (a - (2(a C_f - b C_r) + J_z w^2) / (2(C_f +
    C_r)))`` = ``C_F (L C_R - J_z w^2) / Y``, i.e. the bicycle numerator without its
    ``s`` term.  Parameters as :func:`bicycle_polynomials`.
    """
    cf, cr, _, y, den = _bicycle_groups(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    num = cf * np.array([yaw_inertia, 0.0, wheelbase * cr]) / y
    return num, den / y


def eq9_printed_polynomials(total_mass: float, yaw_inertia: float, a: float, wheelbase: float,
                            c_front: float, c_rear: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (9) exactly as printed in the paper (our symbols; per-tyre stiffnesses C_f, C_r):

    ``[(M + N/V^2) J_z / Y] a'' + [J_z / V] a' + [Q/V^2 - (M + N/V^2) N / Y] a =
    C_F (L C_R - J_z w^2) / Y delta`` with ``Y = 2(C_f + C_r)``, ``N = 2(a C_f - b C_r)``,
    ``Q = 2(a^2 C_f + b^2 C_r)``.  The constant coefficient equals the bicycle model's
    (divided by Y); the other two do not (docs/handling.md).  Parameters as
    :func:`bicycle_polynomials`.
    """
    cf, cr, b, y, _ = _bicycle_groups(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    n = a * cf - b * cr
    q = a * a * cf + b * b * cr
    m_eff = total_mass + n / speed**2
    den = np.array([m_eff * yaw_inertia / y, yaw_inertia / speed, q / speed**2 - m_eff * n / y])
    num = cf * np.array([yaw_inertia, 0.0, wheelbase * cr]) / y
    return num, den


def yaw_roll_response(total_mass: float, yaw_inertia: float, a: float, wheelbase: float, c_front: float,
                      c_rear: float, speed: float, sprung_mass: float, roll_arm: float, roll_inertia: float,
                      roll_damping: float, roll_stiffness: float, roll_steer_front: float, roll_steer_rear: float,
                      frequency_hz, gravity: float = G) -> np.ndarray:
    """``a_y / delta`` (m/s^2 per rad of road-wheel angle, complex) of the linear yaw-roll
    model, ``a_y`` at the sprung CG.

    States v, r (of the reference point on the roll axis below the sprung CG) and roll phi:

    * ``M (v' + V r) - M_s h phi'' = F_f + F_r``, ``J_z r' = a F_f - b F_r``;
    * ``J_x phi'' + C_T phi' + (K_T - M_s g h) phi = M_s h (v' + V r)`` (eq. 10 with
      gravity's overturning moment);
    * ``F_f = C_F (delta - eps_f phi - (v + a r)/V)``, ``F_r = C_R (-eps_r phi - (v - b r)/V)``
      (roll steer ``eps`` positive out of the turn, explicit and dynamic);
    * ``a_y = v' + V r - h phi''``: the sprung CG's lateral acceleration, what a test
      measures and the roll motion adds to.

    ``c_front``/``c_rear`` are per-tyre stiffnesses *without* the roll steer (the other
    compliances stay quasi-static in them).
    """
    f = np.asarray(frequency_hz, dtype=float)
    s = 2j * np.pi * np.atleast_1d(f).ravel()
    cf, cr = 2.0 * c_front, 2.0 * c_rear
    b = wheelbase - a
    V, h = speed, roll_arm
    # unknowns [v, r, phi] for delta = 1, one 3x3 system per frequency
    A = np.empty((s.size, 3, 3), dtype=complex)
    A[:, 0, 0] = total_mass * s + (cf + cr) / V
    A[:, 0, 1] = total_mass * V + (a * cf - b * cr) / V
    A[:, 0, 2] = -sprung_mass * h * s * s + cf * roll_steer_front + cr * roll_steer_rear
    A[:, 1, 0] = (a * cf - b * cr) / V
    A[:, 1, 1] = yaw_inertia * s + (a * a * cf + b * b * cr) / V
    A[:, 1, 2] = a * cf * roll_steer_front - b * cr * roll_steer_rear
    A[:, 2, 0] = -sprung_mass * h * s
    A[:, 2, 1] = -sprung_mass * h * V
    A[:, 2, 2] = roll_inertia * s * s + roll_damping * s + roll_stiffness - sprung_mass * gravity * h
    rhs = np.broadcast_to(np.array([[cf], [a * cf], [0.0]], dtype=complex), (s.size, 3, 1))
    v, r, phi = np.moveaxis(np.linalg.solve(A, rhs)[:, :, 0], 1, 0)
    return (s * v + V * r - h * s * s * phi).reshape(f.shape)


def yaw_roll_state_space(total_mass: float, yaw_inertia: float, a: float, wheelbase: float, c_front: float,
                         c_rear: float, speed: float, sprung_mass: float = 0.0, roll_arm: float = 0.0,
                         roll_inertia: float = 1.0, roll_damping: float = 1.0, roll_stiffness: float = 1.0,
                         roll_steer_front: float = 0.0, roll_steer_rear: float = 0.0, gravity: float = G):
    """State space ``(A, B, C, D)`` of the linear yaw-roll model of :func:`yaw_roll_response`.

    States ``[v, r, phi, phi']`` (m/s, rad/s, rad, rad/s), input the road-wheel angle
    (rad), outputs ``[r, a_y]`` (rad/s, m/s^2 at the sprung CG).  With the defaults
    (no sprung mass on a roll arm, no roll steer) the roll states decouple and the
    outputs are the linear bicycle model's.  Parameters as :func:`yaw_roll_response`.
    """
    cf, cr = 2.0 * c_front, 2.0 * c_rear
    b = wheelbase - a
    V, mh = speed, sprung_mass * roll_arm
    E = np.array([[total_mass, 0.0, 0.0, -mh],
                  [0.0, yaw_inertia, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0],
                  [-mh, 0.0, 0.0, roll_inertia]])
    F = np.array([
        [-(cf + cr) / V, -total_mass * V - (a * cf - b * cr) / V, -(cf * roll_steer_front + cr * roll_steer_rear), 0.0],
        [-(a * cf - b * cr) / V, -(a * a * cf + b * b * cr) / V, -(a * cf * roll_steer_front - b * cr * roll_steer_rear),
         0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, mh * V, -(roll_stiffness - sprung_mass * gravity * roll_arm), -roll_damping]])
    A = np.linalg.solve(E, F)
    B = np.linalg.solve(E, np.array([[cf], [a * cf], [0.0], [0.0]]))
    acc = np.array([[1.0, 0.0, 0.0, -roll_arm]])  # a_y = v' + V r - h phi''
    C = np.vstack([[0.0, 1.0, 0.0, 0.0], acc @ A + np.array([[0.0, V, 0.0, 0.0]])])
    D = np.vstack([[0.0], acc @ B])
    return A, B, C, D


def state_space_response(ss, frequency_hz, output: int) -> np.ndarray:
    """Complex response of output ``output`` (0: yaw rate, 1: a_y) of
    :func:`yaw_roll_state_space`'s ``ss`` per rad of road-wheel angle at ``frequency_hz``:
    ``C (j w I - A)^-1 B + D``."""
    A, B, C, D = ss
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    n = A.shape[0]
    M = 2j * np.pi * f[:, None, None] * np.eye(n) - A
    x = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (f.size, n, 1)))[:, :, 0]
    return x @ C[output] + D[output, 0]


#: the step steer the analytic transient metrics are extracted from (the simulated one's
#: timing: ISO 7401, 0.15 s rise, held 4 s); linear, so its amplitude does not matter
ANALYTIC_STEP = vt.StepTest(amplitude=1.0, settle=1.0, rise=0.15, hold=4.0)
#: time step (s) of the linear models' step response
ANALYTIC_STEP_TIME_STEP = 1e-3
#: every transient metric (ISO 7401), analytic and simulated alike
TRANSIENT_METRICS = vt.STEP_METRICS + vt.SWEEP_TRANSIENT_METRICS


def _ramp_states(A: np.ndarray, B: np.ndarray, t: np.ndarray) -> np.ndarray:
    """States (rows per time) of ``x' = A x + B u`` from rest for the unit ramp ``u = t``
    (``t >= 0``; zero before): ``A^-2 (e^{A t} - I) B - A^-1 B t``, with ``e^{A t}`` from the
    eigen-decomposition of ``A`` (a stable, diagonalisable A)."""
    lam, V = np.linalg.eig(A)
    w = np.linalg.solve(V, B[:, 0].astype(complex))
    tt = np.maximum(t, 0.0)
    eat_b = ((np.exp(np.outer(tt, lam)) * w) @ V.T).real  # e^{A t} B, one row per t
    Ainv = np.linalg.inv(A)
    A2 = Ainv @ Ainv
    x = (eat_b - B[:, 0]) @ A2.T - np.outer(tt, Ainv @ B[:, 0])
    x[t <= 0.0] = 0.0
    return x


def linear_step_history(ss, steering_ratio: float, test: vt.StepTest = ANALYTIC_STEP,
                        time_step: float = ANALYTIC_STEP_TIME_STEP) -> dict[str, np.ndarray]:
    """Time histories ``t``, ``steering_wheel_angle``, ``yaw_rate``, ``a_y`` (SI) of the
    stable linear model ``ss`` (:func:`yaw_roll_state_space`) driven by the step steer
    ``test`` (steering-wheel angle over ``steering_ratio``), sampled at ``time_step``.

    Exact: the input is two ramps, ``amplitude / rise`` times the ramp from ``settle``
    less the ramp from ``settle + rise``, and the response to a unit ramp has the closed
    form of :func:`_ramp_states`."""
    A, B, C, D = ss
    sw = vt.step_input(test, time_step)
    t = np.arange(sw.size) * time_step
    k = test.amplitude / (test.rise * steering_ratio)
    x = k * (_ramp_states(A, B, t - test.settle) - _ramp_states(A, B, t - test.settle - test.rise))
    u = sw / steering_ratio
    y = x @ C.T + np.outer(u, D[:, 0])
    return {"t": t, "steering_wheel_angle": sw, "yaw_rate": y[:, 0], "a_y": y[:, 1]}


def linear_transient_metrics(ss, steering_ratio: float, notes: dict | None = None,
                             test: vt.StepTest = ANALYTIC_STEP) -> tuple[dict[str, float], dict]:
    """:data:`TRANSIENT_METRICS` of the linear model ``ss``: the step-steer figures by
    :func:`rh_exudyn.metrics.virtual_tests.step_metrics` on :func:`linear_step_history`
    (the extraction the simulated step steer gets), the yaw-rate gain at 1 Hz over its
    0 Hz value, the phases of ``r/delta`` and ``a_y/delta`` at 1 Hz (deg, negative =
    lagging, unwrapped from 0 at low frequency) and the yaw rate's -3 dB bandwidth, read
    off the responses on the search grid like the simulated sweep's
    (:class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse`).
    Returns ``(metrics, step history)``; reasons for NaN go into ``notes``."""
    notes = {} if notes is None else notes
    h = linear_step_history(ss, steering_ratio, test)
    m = vt.step_metrics(h, test, notes)
    out = {k: m[k] for k in vt.STEP_METRICS}
    f1 = vt.PHASE_FREQUENCY_HZ
    yaw = state_space_frequency_response(ss, 0, label="yaw rate")
    bw, why = yaw.bandwidth()
    out.update(yaw_rate_gain_1hz=yaw.normalised_gain_at(f1), yaw_rate_phase_1hz_deg=yaw.phase_deg_at(f1),
               lateral_accel_phase_1hz_deg=state_space_frequency_response(ss, 1).phase_deg_at(f1),
               yaw_rate_bandwidth_hz=bw)
    if why:
        notes["yaw_rate_bandwidth_hz"] = why
    return out, h


def state_space_frequency_response(ss, output: int, frequency_hz=SEARCH_GRID_HZ,
                                   label: str = "") -> FrequencyResponse:
    """Output ``output`` (0: yaw rate, 1: a_y) of :func:`yaw_roll_state_space`'s ``ss``
    per rad of road-wheel angle as a
    :class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse` (steady state:
    its 0 Hz value)."""
    return FrequencyResponse.from_system(functools.partial(state_space_response, ss, output=output), frequency_hz,
                                         label)


def _polynomials(model: str, *bike) -> tuple[np.ndarray, np.ndarray]:
    if model in ("eq9", "derived"):
        return eq9_polynomials(*bike)
    if model == "printed":
        return eq9_printed_polynomials(*bike)
    if model == "bicycle":
        return bicycle_polynomials(*bike)
    raise SpecError(f"expected model 'derived' (or 'eq9'), 'printed' or 'bicycle', got {model!r}", key="model")


def lateral_accel_response(total_mass: float, yaw_inertia: float, a: float, wheelbase: float,
                           c_front: float, c_rear: float, speed: float, *, model: str = "eq9",
                           frequency_hz=FREQUENCY_GRID_HZ) -> FrequencyResponse:
    """``a_y / delta`` (m/s^2 per rad of road-wheel angle) of eq. (9) (``model="eq9"`` or
    ``"derived"``, ``"printed"``) or of the linear bicycle model (``model="bicycle"``);
    parameters as :func:`bicycle_polynomials`."""
    num, den = _polynomials(model, total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    return FrequencyResponse.from_polynomials(num, den, frequency_hz, label=model)


def bandwidth_hz(num, den, *, f_max: float = 20.0) -> float:
    """Lowest frequency (Hz) where ``|H(j w)| / |H(0)|`` is 3 dB below 1 (Kunkel and
    Leffert): ``10^(-3/20) = 0.708``.

    ``num``, ``den``: polynomial coefficients in s (highest first).  NaN when the system
    is unstable in steady state (``den[-1] <= 0``, or a coefficient of the quadratic
    denominator is not positive) and by the edge rule of
    :meth:`~rh_exudyn.metrics.frequency_response.FrequencyResponse.bandwidth` on the
    search grid up to ``f_max`` (Hz): the gain never falls that low, or is already
    below it at the grid's lowest frequency.
    """
    if not (den[-1] > 0 and np.all(np.asarray(den) > 0)):
        return math.nan
    return FrequencyResponse.from_polynomials(num, den, search_grid(f_max)).bandwidth_hz()


def null_gain_frequency_hz(c_rear: float, wheelbase: float, yaw_inertia: float) -> float:
    """Null-gain frequency of eq. (9), ``sqrt(2 C_r L / J_z) / (2 pi)`` in Hz
    (``c_rear`` per tyre, N/rad; L in m; J_z in kg m^2)."""
    return math.sqrt(2.0 * c_rear * wheelbase / yaw_inertia) / (2.0 * math.pi)


# --------------------------------------------------------------------------------------
# roll response, eq. (10)
# --------------------------------------------------------------------------------------
def roll_polynomials(roll_inertia: float, roll_damping: float, roll_stiffness: float,
                     sprung_mass: float, roll_arm: float) -> tuple[np.ndarray, np.ndarray]:
    """``phi / a_y`` of eq. (10), ``J_x phi'' + C_T phi' + K_T phi = M H_r a_y``: numerator
    ``[M H_r]`` and denominator ``[J_x, C_T, K_T]`` (rad per m/s^2).

    ``roll_inertia`` J_x about the roll axis (kg m^2), ``roll_damping`` C_T (N m s/rad),
    ``roll_stiffness`` K_T (N m/rad), ``sprung_mass`` M (kg), ``roll_arm`` H_r (m).
    """
    return np.array([sprung_mass * roll_arm]), np.array([roll_inertia, roll_damping, roll_stiffness])


def roll_response(roll_inertia: float, roll_damping: float, roll_stiffness: float, sprung_mass: float,
                  roll_arm: float, *, frequency_hz=FREQUENCY_GRID_HZ) -> FrequencyResponse:
    """Roll angle per lateral acceleration (rad per m/s^2) of eq. (10) over frequency."""
    num, den = roll_polynomials(roll_inertia, roll_damping, roll_stiffness, sprung_mass, roll_arm)
    return FrequencyResponse.from_polynomials(num, den, frequency_hz, label="eq10")


def peak_ratio(num, den, *, f_max: float = 50.0) -> tuple[float, float]:
    """Peak of ``|H(j w)|`` divided by ``|H(0)|`` and the frequency of the peak (Hz).

    Found numerically (log grid of 4001 points from 1 mHz to ``f_max``, then a bounded
    scalar search about the best grid point,
    :meth:`~rh_exudyn.metrics.frequency_response.FrequencyResponse.peak`).  ``(1.0, 0.0)``
    when the gain never exceeds its steady-state value.
    """
    return FrequencyResponse.from_polynomials(num, den, search_grid(f_max, points=4001)).peak()
