"""Analytic handling metrics (METHOD section 4, paper section 2.2), per ballast.

This module owns the handling side of the study: from a :class:`~rh_exudyn.files.spec.Vehicle`
(tyre tables, compliances, steering, test conditions) and the
:class:`~rh_exudyn.mechanics.resolve.ResolvedVehicle` of one ballast (masses, CG, inertia, wheel
rates, wheel-referred damper curves, static tyre loads) it computes

* the roll gradient, eq. (4), and its variant with gravity's overturning moment;
* the understeer gradient, eqs. (5)-(7), as a budget of seven terms whose sum is the
  gradient, and the per-axle *effective* cornering stiffnesses that reproduce it;
* the steering sensitivity, eq. (8), constant-radius and constant-speed forms;
* the lateral-acceleration response to sinusoidal steering, eq. (9) (paper's model,
  left-hand side re-derived from the linear bicycle model), beside the full linear
  bicycle model: gain, phase, -3 dB bandwidth, null-gain frequency;
* the roll response to sinusoidal steering, eq. (10): gain and peak/steady-state ratio;
* the ISO 7401 transient metrics of the linear yaw-roll (or bicycle) model: step-steer
  response times and overshoot, the yaw rate's gain, phase and bandwidth, the a_y phase
  (:func:`yaw_roll_state_space`, :func:`linear_transient_metrics`).

Figures that cannot be computed are NaN with the reason in ``HandlingMetrics.notes``.

Every quantity is SI inside (kg, m, s, N, rad); the conversions to deg/g, g/100 deg and
Hz are made once, in :class:`HandlingMetrics`, whose field names carry the unit.
Every function is pure; the closed forms take plain numbers so that they can be
re-evaluated from the printed inputs.  Formulas, sign conventions and decisions are
written down in ``docs/handling.md``.

Sign conventions: ISO 8855 (x forward, y left, z up); a left turn has ``a_y > 0``; the
body rolls out of the turn; a steer angle of the compliance model is positive *out of
the turn* (:class:`~rh_exudyn.files.spec.AxleCompliance`); ``a`` is the CG-to-front-axle and
``b`` the CG-to-rear-axle distance (the paper writes ``b`` and ``c``).  Cornering
stiffnesses are per tyre unless a name says ``axle``.
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
from scipy import optimize

from rh_exudyn.errors import SpecError, quote
from rh_exudyn.mechanics.resolve import ResolvedVehicle, resolve
from rh_exudyn.files.spec import Axle, Curve, Vehicle
from rh_exudyn.files.targets import SCORABLE_METRICS
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.units import DEG, G

__all__ = [
    "ANALYTIC_STEP",
    "AxleTyreState",
    "BUDGET_TERMS",
    "TRANSIENT_METRICS",
    "DAMPER_REFERENCE_VELOCITY",
    "FREQUENCY_GRID_HZ",
    "FrequencyResponse",
    "HandlingInputs",
    "HandlingMetrics",
    "UndersteerBudget",
    "bandwidth_hz",
    "bicycle_polynomials",
    "eq9_polynomials",
    "equivalent_damping",
    "handling_inputs",
    "handling_metrics",
    "lateral_accel_response",
    "linear_step_history",
    "linear_transient_metrics",
    "null_gain_frequency_hz",
    "peak_ratio",
    "per_g_deg",
    "roll_gradient",
    "roll_gradient_with_gravity",
    "roll_polynomials",
    "roll_response",
    "steering_sensitivity_constant_radius",
    "steering_sensitivity_constant_speed",
    "state_space_response",
    "understeer_budget",
    "unsprung_cg_heights",
    "yaw_roll_state_space",
]

#: The former fixed unsprung CG height (m).  The height is now each axle's loaded tyre
#: radius (:func:`unsprung_cg_heights`, from the vehicle file's ``tyre.free_radius``);
#: the name stays importable, with a DeprecationWarning, for one release.
_DEPRECATED = {"UNSPRUNG_CG_HEIGHT": (0.28, "the unsprung CG height is each axle's loaded tyre radius, "
                                            "unsprung_cg_heights(vehicle, inputs)")}


def __getattr__(name: str):
    if name in _DEPRECATED:
        value, instead = _DEPRECATED[name]
        warnings.warn(f"rh_exudyn.metrics.handling.{name} is deprecated and goes in the next release: {instead}",
                      DeprecationWarning, stacklevel=2)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

#: Wheel-velocity amplitude (m/s) at which the damper curves are linearised for the roll
#: response (energy-equivalent viscous coefficient over one sinusoidal cycle, rebound
#: and compression halves).  0.1 m/s is the wheel velocity of a 1.2 deg roll oscillation
#: at 1.1 Hz on a 1.4 m track, the roll of a ~0.25 g test near the roll peak.
DAMPER_REFERENCE_VELOCITY = 0.1

#: Frequencies (Hz) at which the responses are tabulated: 0.01 Hz to 10 Hz, log-spaced.
FREQUENCY_GRID_HZ = np.logspace(-2, 1, 601)
FREQUENCY_GRID_HZ.setflags(write=False)

#: Names of the understeer budget terms, in the order they are built (docs/handling.md).
BUDGET_TERMS = (
    "tyre_cornering",
    "lateral_load_transfer",
    "aligning_moment",
    "roll_camber",
    "roll_steer",
    "lateral_force_steer",
    "steering_compliance",
)

_MINUS_3DB = 10.0 ** (-3.0 / 20.0)


def per_g_deg(value: float, gravity: float = G) -> float:
    """Convert rad per (m/s^2) into deg per g."""
    return float(value) * gravity / DEG


# --------------------------------------------------------------------------------------
# roll gradient, eq. (4)
# --------------------------------------------------------------------------------------
def roll_gradient(sprung_mass: float, roll_arm: float, roll_stiffness: float) -> float:
    """Roll gradient of eq. (4), ``M H_r / K_T`` in rad per (m/s^2).

    Parameters
    ----------
    sprung_mass : float
        Sprung mass M (kg).
    roll_arm : float
        CG height above the roll axis H_r (m).
    roll_stiffness : float
        Total roll stiffness K_T (N m/rad).

    Returns
    -------
    float
        Body roll (rad, out of the turn) per m/s^2 of lateral acceleration; times
        ``g`` it is the paper's ``M g H_r / K_T`` in rad/g.
    """
    return sprung_mass * roll_arm / roll_stiffness


def roll_gradient_with_gravity(sprung_mass: float, roll_arm: float, roll_stiffness: float,
                               gravity: float = G) -> float:
    """Roll gradient with gravity's overturning moment, ``M H_r / (K_T - M g H_r)``.

    Same units as :func:`roll_gradient`, signed (negative when the roll axis is above
    the CG: the body leans into the turn); NaN when the roll stiffness does not exceed
    ``M g H_r`` (no static roll equilibrium exists).
    """
    net = roll_stiffness - sprung_mass * gravity * roll_arm
    return math.nan if net <= 0.0 else sprung_mass * roll_arm / net


ROLL_GRADIENT_MODELS = ("paper", "compliant")
FREQUENCY_RESPONSE_MODELS = ("printed", "derived", "bicycle", "yaw_roll")
#: defaults chosen by the measured correlation with the multibody simulation
#: (``rh-exudyn correlate paper_study``; docs/handling.md)
DEFAULT_ROLL_GRADIENT_MODEL = "compliant"
DEFAULT_FREQUENCY_RESPONSE_MODEL = "yaw_roll"


def roll_gradient_compliant(sprung_mass: float, roll_arm: float, roll_stiffness_axles, tyre_roll_stiffness_axles,
                            axle_moments, axle_weight_moments=(0.0, 0.0), gravity: float = G, full: bool = False):
    """Body-to-ground roll gradient with tyre vertical compliance and gravity (rad per m/s^2).

    The body rolls ``phi`` against the ground; each axle's tyres roll ``phi_t,i`` and its
    suspension ``phi - phi_t,i``.  Per unit ``a_y``:

    * body about the roll axis: ``sum K_i (phi - phi_t,i) = M_s H_r (1 + g phi)``;
    * tyres of axle i: ``K_t,i phi_t,i = K_i (phi - phi_t,i) + G_i + g W_i phi_t,i``,

    with ``K_i`` the suspension roll stiffness, ``K_t,i = k_t t^2 / 2`` the tyres' roll
    stiffness, ``G_i`` the axle's geometric and unsprung overturning moment per unit
    ``a_y`` (``M_s,i h_i + 2 m_u,i h_u,i``, ``h_u,i`` the axle's loaded tyre radius) and
    ``W_i`` (kg m) the sprung axle mass times its roll-centre height (gravity's moment as
    the axle rolls on its tyres).  The result is signed: a roll axis above the CG
    (``H_r < 0``) gives a negative gradient, the body leaning into the turn.  NaN (every
    entry with ``full``) when the system has no stable solution (its matrix is not
    positive definite: gravity's overturning moment exceeds the roll stiffness).  With
    ``full``, ``(phi, phi_t,f, phi_t,r)``.
    """
    kf, kr = roll_stiffness_axles
    tf, tr = tyre_roll_stiffness_axles
    gf, gr = axle_moments
    wf, wr = axle_weight_moments
    mh = sprung_mass * roll_arm
    A = np.array([[kf + kr - mh * gravity, -kf, -kr],
                  [-kf, tf + kf - gravity * wf, 0.0],
                  [-kr, 0.0, tr + kr - gravity * wr]])
    rhs = np.array([mh, gf, gr])
    unstable = (math.nan,) * 3 if full else math.nan
    try:
        sol = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return unstable
    # A is symmetric: a stable roll equilibrium needs it positive definite
    if not np.all(np.isfinite(sol)) or np.any(np.linalg.eigvalsh(A) <= 0.0):
        return unstable
    if full:
        return tuple(float(x) for x in sol)
    return float(sol[0])


# --------------------------------------------------------------------------------------
# steering sensitivity, eq. (8)
# --------------------------------------------------------------------------------------
def steering_sensitivity_constant_radius(understeer: float, steering_ratio: float) -> float:
    """Eq. (8), constant-radius test: ``1 / (K r_dir)`` in (m/s^2) per rad of SWA.

    ``understeer`` is K in rad per (m/s^2).  ``inf`` for a neutral car; negative for an
    oversteering one (the constant-radius form then has no physical meaning).
    """
    return math.inf if understeer == 0.0 else 1.0 / (understeer * steering_ratio)


def steering_sensitivity_constant_speed(understeer: float, steering_ratio: float, wheelbase: float,
                                        speed: float) -> float:
    """Constant-speed steering sensitivity ``1 / ((L / V^2 + K) r_dir)`` in (m/s^2)/rad.

    ``understeer`` K in rad per (m/s^2), ``wheelbase`` L (m), ``speed`` V (m/s).  Finite
    for every car below its critical speed, neutral included (no pole at K = 0); NaN at
    or above an oversteering car's critical speed ``sqrt(L / -K)`` (no steady state).
    """
    den = (wheelbase / speed**2 + understeer) * steering_ratio
    return math.nan if den <= 0.0 else 1.0 / den


# --------------------------------------------------------------------------------------
# lateral acceleration response, eq. (9), and the linear bicycle model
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
    w = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    s = 1j * w
    cf, cr = 2.0 * c_front, 2.0 * c_rear
    b = wheelbase - a
    V, h = speed, roll_arm
    out = np.empty(w.shape, dtype=complex)
    for k, sk in enumerate(np.atleast_1d(s)):
        # unknowns [v, r, phi] for delta = 1
        A = np.array([
            [total_mass * sk + (cf + cr) / V, total_mass * V + (a * cf - b * cr) / V,
             -sprung_mass * h * sk * sk + cf * roll_steer_front + cr * roll_steer_rear],
            [(a * cf - b * cr) / V, yaw_inertia * sk + (a * a * cf + b * b * cr) / V,
             a * cf * roll_steer_front - b * cr * roll_steer_rear],
            [-sprung_mass * h * sk, -sprung_mass * h * V,
             roll_inertia * sk * sk + roll_damping * sk + roll_stiffness - sprung_mass * gravity * h]])
        rhs = np.array([cf, a * cf, 0.0], dtype=complex)
        v, r, phi = np.linalg.solve(A, rhs)
        out[k] = sk * v + V * r - h * sk * sk * phi
    return out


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
    lagging, unwrapped from 0 at low frequency) and the yaw rate's -3 dB bandwidth.
    Returns ``(metrics, step history)``; reasons for NaN go into ``notes``."""
    notes = {} if notes is None else notes
    h = linear_step_history(ss, steering_ratio, test)
    m = vt.step_metrics(h, test, notes)
    out = {k: m[k] for k in vt.STEP_METRICS}
    f1 = vt.PHASE_FREQUENCY_HZ
    grid = np.logspace(-3, math.log10(f1), 200)

    def yaw(f):
        return state_space_response(ss, f, 0)

    r0 = yaw(np.array([1e-6]))[0].real
    ph_r = np.degrees(np.unwrap(np.angle(yaw(grid))))[-1]
    ph_a = np.degrees(np.unwrap(np.angle(state_space_response(ss, grid, 1))))[-1]
    out.update(yaw_rate_gain_1hz=float(abs(yaw(np.array([f1]))[0]) / abs(r0)), yaw_rate_phase_1hz_deg=float(ph_r),
               lateral_accel_phase_1hz_deg=float(ph_a), yaw_rate_bandwidth_hz=_curve_bandwidth(yaw))
    if not math.isfinite(out["yaw_rate_bandwidth_hz"]):
        notes["yaw_rate_bandwidth_hz"] = "the normalised yaw-rate gain does not fall to -3 dB below 20 Hz"
    return out, h


def _curve_bandwidth(fn, f_max: float = 20.0) -> float:
    """Lowest frequency (Hz) where ``|fn(f)| / |fn(0)|`` falls to -3 dB (NaN if never)."""
    h0 = abs(fn(np.array([1e-4]))[0])
    grid = np.logspace(-2, math.log10(f_max), 400)
    g = np.abs(fn(grid)) / h0
    below = np.nonzero(g < _MINUS_3DB)[0]
    if below.size == 0 or below[0] == 0:
        return math.nan
    i = int(below[0])
    return float(optimize.brentq(lambda f: abs(fn(np.array([f]))[0]) / h0 - _MINUS_3DB, grid[i - 1], grid[i],
                                 xtol=1e-10))


def _curve_minimum(fn, f_lo: float, f_hi: float) -> float:
    grid = np.linspace(f_lo, f_hi, 201)
    g = np.abs(fn(grid))
    i = int(np.argmin(g))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = optimize.minimize_scalar(lambda f: abs(fn(np.array([f]))[0]), bounds=(lo, hi), method="bounded",
                                   options={"xatol": 1e-8})
    return float(res.x)


@dataclass(frozen=True)
class FrequencyResponse:
    """A complex frequency response sampled at ``frequency_hz``.

    ``response[k]`` is the output/input ratio (SI units of the quantity, e.g. m/s^2 per
    rad) at ``frequency_hz[k]``; ``steady_state`` is its value at 0 Hz.
    """

    frequency_hz: np.ndarray
    response: np.ndarray
    steady_state: float
    label: str = ""

    @property
    def gain(self) -> np.ndarray:
        """``|response|`` in the quantity's SI units."""
        return np.abs(self.response)

    @property
    def normalised_gain(self) -> np.ndarray:
        """``|response| / |steady_state|`` (dimensionless)."""
        return np.abs(self.response) / abs(self.steady_state)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of the response, deg, unwrapped from 0 at low frequency."""
        return np.degrees(np.unwrap(np.angle(self.response)))


def _freq_eval(num, den, frequency_hz):
    s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


def lateral_accel_response(total_mass: float, yaw_inertia: float, a: float, wheelbase: float,
                           c_front: float, c_rear: float, speed: float, *, model: str = "eq9",
                           frequency_hz=FREQUENCY_GRID_HZ) -> FrequencyResponse:
    """``a_y / delta`` (m/s^2 per rad of road-wheel angle) of eq. (9) (``model="eq9"``)
    or of the linear bicycle model (``model="bicycle"``); parameters as
    :func:`bicycle_polynomials`."""
    if model in ("eq9", "derived"):
        num, den = eq9_polynomials(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    elif model == "printed":
        num, den = eq9_printed_polynomials(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    elif model == "bicycle":
        num, den = bicycle_polynomials(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed)
    else:
        raise SpecError(f"expected model 'derived' (or 'eq9'), 'printed' or 'bicycle', got {model!r}", key="model")
    f = np.asarray(frequency_hz, dtype=float)
    return FrequencyResponse(f, _freq_eval(num, den, f), float(num[-1] / den[-1]), label=model)


def bandwidth_hz(num, den, *, f_max: float = 20.0) -> float:
    """Lowest frequency (Hz) where ``|H(j w)| / |H(0)|`` is 3 dB below 1 (Kunkel and
    Leffert): ``10^(-3/20) = 0.708``.

    ``num``, ``den``: polynomial coefficients in s (highest first).  NaN when the system
    is unstable in steady state (``den[-1] <= 0``) or the gain never falls that low below
    ``f_max``.
    """
    if not (den[-1] > 0 and np.all(np.asarray(den) > 0)):
        return math.nan
    h0 = abs(num[-1] / den[-1])

    def excess(f):
        return abs(_freq_eval(num, den, f)) / h0 - _MINUS_3DB

    grid = np.logspace(-3, math.log10(f_max), 3001)
    vals = excess(grid)
    below = np.nonzero(vals < 0.0)[0]
    if below.size == 0:
        return math.nan
    i = int(below[0])
    if i == 0:
        return float(grid[0])
    return float(optimize.brentq(excess, grid[i - 1], grid[i], xtol=1e-12, rtol=1e-13))


def null_gain_frequency_hz(c_rear: float, wheelbase: float, yaw_inertia: float) -> float:
    """Null-gain frequency of eq. (9), ``sqrt(2 C_r L / J_z) / (2 pi)`` in Hz
    (``c_rear`` per tyre, N/rad; L in m; J_z in kg m^2)."""
    return math.sqrt(2.0 * c_rear * wheelbase / yaw_inertia) / (2.0 * math.pi)


def _gain_minimum_hz(num, den, f_lo, f_hi):
    """Frequency (Hz) of the smallest gain between ``f_lo`` and ``f_hi``."""
    grid = np.linspace(f_lo, f_hi, 2001)
    g = np.abs(_freq_eval(num, den, grid))
    i = int(np.argmin(g))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = optimize.minimize_scalar(lambda f: abs(_freq_eval(num, den, f)), bounds=(lo, hi),
                                   method="bounded", options={"xatol": 1e-10})
    return float(res.x)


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
    f = np.asarray(frequency_hz, dtype=float)
    return FrequencyResponse(f, _freq_eval(num, den, f), float(num[-1] / den[-1]), label="eq10")


def peak_ratio(num, den, *, f_max: float = 50.0) -> tuple[float, float]:
    """Peak of ``|H(j w)|`` divided by ``|H(0)|`` and the frequency of the peak (Hz).

    Found numerically (log grid, then a bounded scalar search about the best grid
    point).  ``(1.0, 0.0)`` when the gain never exceeds its steady-state value.
    """
    h0 = abs(num[-1] / den[-1])
    grid = np.logspace(-3, math.log10(f_max), 4001)
    g = np.abs(_freq_eval(num, den, grid)) / h0
    i = int(np.argmax(g))
    if g[i] <= 1.0:
        return 1.0, 0.0
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = optimize.minimize_scalar(lambda f: -abs(_freq_eval(num, den, f)) / h0, bounds=(lo, hi),
                                   method="bounded", options={"xatol": 1e-12})
    return float(-res.fun), float(res.x)


def equivalent_damping(curve: Curve, velocity_amplitude: float = DAMPER_REFERENCE_VELOCITY) -> float:
    """Energy-equivalent viscous coefficient (N s/m) of a signed damper curve.

    For a sinusoidal velocity of amplitude ``V`` the linear damper ``c_eq`` dissipates
    the same energy per cycle as the curve: ``c_eq = [int_0^pi (F_reb(V sin t) +
    F_comp(V sin t)) sin t dt] / (pi V)`` with ``F_reb``, ``F_comp`` the force magnitudes
    of the extension and compression branches.  A linear curve ``F = c v`` gives ``c``.

    Parameters
    ----------
    curve : Curve
        x: extension velocity (m/s, > 0 rebound), y: force (N, > 0 tension), as
        :meth:`rh_exudyn.files.spec.Damper.wheel_curve` returns at the wheel.
    velocity_amplitude : float
        V (m/s), > 0.
    """
    if not velocity_amplitude > 0.0:
        raise SpecError(f"expected a damper reference velocity > 0 m/s, got {velocity_amplitude!r}",
                        key="damper_reference_velocity")
    theta = np.linspace(0.0, math.pi, 4001)
    v = velocity_amplitude * np.sin(theta)
    force = curve(v) - curve(-v)  # rebound magnitude + compression magnitude
    integrand = force * np.sin(theta)
    integral = float(np.sum((integrand[1:] + integrand[:-1]) * np.diff(theta)) / 2.0)
    return integral / (math.pi * velocity_amplitude)


# --------------------------------------------------------------------------------------
# resolved inputs of the handling metrics
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HandlingInputs:
    """Everything the handling metrics use, resolved for one ballast (SI).

    Front/rear pairs are per axle unless the name says ``tyre``.  Geometry refers to the
    design position (the kerb condition of the vehicle file): roll centres are taken as
    fixed to the body, so static sag moves the CG and the roll axis together and leaves
    ``roll_arm`` unchanged.
    """

    ballast: str
    sprung_mass: float  # kg, kerb sprung mass + ballast (M of eqs. 4 and 10)
    total_mass: float  # kg, sprung + unsprung (M of eqs. 5 and 9)
    cg_to_front_axle: float  # m, a of the total-vehicle CG
    wheelbase: float  # m
    sprung_cg_to_front_axle: float  # m, a of the ballasted sprung CG
    sprung_cg_height: float  # m, ballasted sprung CG above the ground (design position)
    roll_axis_height_at_cg: float  # m, roll axis height below the sprung CG
    roll_arm: float  # m, H_r = sprung_cg_height - roll_axis_height_at_cg
    roll_stiffness_front: float  # N m/rad, (k_wheel + k_ar) t^2/2 (tyres in series if asked)
    roll_stiffness_rear: float  # N m/rad
    roll_damping_front: float  # N m s/rad, c t^2/2
    roll_damping_rear: float  # N m s/rad
    wheel_damping_front: float  # N s/m per corner, linearised wheel damper
    wheel_damping_rear: float  # N s/m
    roll_inertia_about_roll_axis: float  # kg m^2, J_x + M H_r^2 (sprung mass)
    yaw_inertia: float  # kg m^2, total vehicle (sprung + unsprung point masses) about the total CG
    tyre_load_front: float  # N, mean static load of a front tyre
    tyre_load_rear: float  # N
    axle_load_front: float  # N, static
    axle_load_rear: float  # N
    steering_ratio: float
    test_speed: float  # m/s
    test_radius: float  # m
    test_lateral_acceleration: float  # m/s^2
    tyres_in_roll_stiffness: bool = False
    damper_reference_velocity: float = DAMPER_REFERENCE_VELOCITY

    @property
    def roll_stiffness(self) -> float:
        """K_T, N m/rad."""
        return self.roll_stiffness_front + self.roll_stiffness_rear

    @property
    def roll_damping(self) -> float:
        """C_T, N m s/rad."""
        return self.roll_damping_front + self.roll_damping_rear

    @property
    def cg_to_rear_axle(self) -> float:
        """b of the total-vehicle CG, m."""
        return self.wheelbase - self.cg_to_front_axle


def _corner_vertical_rate(rv: ResolvedVehicle, i: int) -> float:
    """Tangent wheel rate (N/m) of corner ``i`` at its static position: spring, plus
    the jounce bumper or rebound stop when the static position already engages it."""
    cor = rv.corners[i]
    c = float(rv.static_travel[i])
    rate = cor.wheel_rate
    h = 1e-5
    if c > cor.bump_clearance_design:
        d = c - cor.bump_clearance_design
        rate += float(cor.bumper_curve(d + h) - cor.bumper_curve(max(d - h, 0.0))) / (d + h - max(d - h, 0.0))
    if -c > cor.rebound_clearance_design:
        d = -c - cor.rebound_clearance_design
        rate += float(cor.rebound_curve(d + h) - cor.rebound_curve(max(d - h, 0.0))) / (d + h - max(d - h, 0.0))
    return rate


def handling_inputs(vehicle: Vehicle, rv: ResolvedVehicle | None = None, *, ballast: str | None = None,
                    tyres_in_roll_stiffness: bool = False,
                    damper_reference_velocity: float = DAMPER_REFERENCE_VELOCITY) -> HandlingInputs:
    """Resolve the inputs of the handling metrics for one ballast.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle as read from its file.
    rv : ResolvedVehicle, optional
        ``resolve(vehicle, ballast)``; computed when not given.
    ballast : str, optional
        Ballast name, needed when ``rv`` is not given.
    tyres_in_roll_stiffness : bool
        If true, each axle's roll stiffness is the suspension's in series with the tyres'
        ``k_tyre t^2 / 2``; default false (springs and anti-roll only, METHOD 4.1).
    damper_reference_velocity : float
        Wheel-velocity amplitude (m/s) of the damper linearisation, see
        :func:`equivalent_damping`.
    """
    if rv is None:
        if ballast is None:
            raise SpecError("expected a resolved vehicle or a ballast name", key="ballast")
        rv = resolve(vehicle, ballast)
    L = rv.wheelbase
    m_s = rv.sprung_mass
    xs, ys, zs = rv.cg
    a_s = -xs

    # total vehicle: sprung mass + unsprung point masses at the wheel centres
    mu = np.array([c.unsprung_mass for c in rv.corners])
    wheel_xy = np.array([[c.position[0] + xs, c.position[1] + ys] for c in rv.corners])
    m_tot = m_s + float(mu.sum())
    x_tot = (m_s * xs + float(mu @ wheel_xy[:, 0])) / m_tot
    y_tot = (m_s * ys + float(mu @ wheel_xy[:, 1])) / m_tot
    yaw = (float(rv.inertia_tensor[2, 2]) + m_s * ((xs - x_tot) ** 2 + (ys - y_tot) ** 2)
           + float(mu @ ((wheel_xy[:, 0] - x_tot) ** 2 + (wheel_xy[:, 1] - y_tot) ** 2)))

    # roll axis: roll centres at the axles, interpolated at the sprung CG
    hf, hr = vehicle.front.roll_centre_height, vehicle.rear.roll_centre_height
    h_axis = hf + (hr - hf) * a_s / L
    roll_arm = zs - h_axis

    loads = np.asarray(rv.static_tyre_load, dtype=float)
    roll_k, roll_c, wheel_c = {}, {}, {}
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        t = axle.track
        k_wheel = 0.5 * (_corner_vertical_rate(rv, k) + _corner_vertical_rate(rv, k + 1))
        k_susp = (k_wheel + rv.corners[k].anti_roll_rate) * t * t / 2.0
        if tyres_in_roll_stiffness:
            k_tyre = rv.corners[k].tyre_rate * t * t / 2.0
            k_susp = k_susp * k_tyre / (k_susp + k_tyre)
        c_wheel = equivalent_damping(rv.corners[k].damper_curve, damper_reference_velocity)
        roll_k[axle.name] = k_susp
        wheel_c[axle.name] = c_wheel
        roll_c[axle.name] = c_wheel * t * t / 2.0

    tc = vehicle.test_conditions
    return HandlingInputs(
        ballast=rv.ballast, sprung_mass=m_s, total_mass=m_tot, cg_to_front_axle=-x_tot, wheelbase=L,
        sprung_cg_to_front_axle=a_s, sprung_cg_height=zs, roll_axis_height_at_cg=h_axis, roll_arm=roll_arm,
        roll_stiffness_front=roll_k["front"], roll_stiffness_rear=roll_k["rear"],
        roll_damping_front=roll_c["front"], roll_damping_rear=roll_c["rear"],
        wheel_damping_front=wheel_c["front"], wheel_damping_rear=wheel_c["rear"],
        roll_inertia_about_roll_axis=float(rv.inertia_tensor[0, 0]) + m_s * roll_arm**2,
        yaw_inertia=yaw,
        tyre_load_front=float(loads[0:2].mean()), tyre_load_rear=float(loads[2:4].mean()),
        axle_load_front=float(loads[0:2].sum()), axle_load_rear=float(loads[2:4].sum()),
        steering_ratio=vehicle.steering.ratio, test_speed=tc.speed, test_radius=tc.radius,
        test_lateral_acceleration=tc.lateral_acceleration,
        tyres_in_roll_stiffness=bool(tyres_in_roll_stiffness),
        damper_reference_velocity=float(damper_reference_velocity),
    )


# --------------------------------------------------------------------------------------
# understeer gradient, eqs. (5)-(7)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AxleTyreState:
    """Tyre quantities of one axle at the static load of a ballast (SI, per tyre unless
    ``axle``)."""

    static_load: float  # N per tyre
    load_transfer: float  # N, load moved from the inner to the outer tyre at the test a_y
    cornering_static: float  # N/rad, table value at the static load and the axle's pressure
    cornering_curvature: float  # N/rad per N^2, d^2C/dFz^2 of a quadratic fit of the table row
    cornering_axle_loaded: float  # N/rad, 2 C(Fz) + C'' dFz^2 at the test lateral acceleration
    aligning_static: float  # N m/rad per tyre at the static load
    camber_stiffness: float  # N/rad per tyre
    unsprung_cg_height: float  # m, height of the unsprung CG used in the load transfer


@dataclass(frozen=True)
class UndersteerBudget:
    """The understeer gradient term by term (rad per m/s^2; see :data:`BUDGET_TERMS`).

    ``effective_cornering_front/rear`` (N/rad per tyre) are the stiffnesses C' of
    eqs. (6)-(7): the bicycle model with them has exactly this understeer gradient, and
    eq. (9) uses them.  ``front_force``, ``rear_force`` (N per m/s^2) are the axle lateral
    forces, ``front_slip``, ``rear_slip`` (rad per m/s^2) the slip angles, ``front_steer``,
    ``rear_steer`` (rad per m/s^2, out of the turn) the compliance/kinematic steers.
    """

    terms: Mapping[str, float]
    effective_cornering_front: float
    effective_cornering_rear: float
    front: AxleTyreState
    rear: AxleTyreState
    front_force: float
    rear_force: float
    front_slip: float
    rear_slip: float
    front_steer: float
    rear_steer: float
    roll_gradient: float  # rad per m/s^2 used for roll steer and roll camber

    @property
    def total(self) -> float:
        """Understeer gradient K, rad per (m/s^2)."""
        return float(sum(self.terms.values()))


def _curvature(axle: Axle) -> float:
    """d^2 C / dFz^2 (N/rad per N^2) of a least-squares quadratic through the cornering
    table at the axle's pressure (0 with fewer than three load points)."""
    table = axle.tyre.cornering_stiffness
    loads = np.asarray(table.y, dtype=float)
    if loads.size < 3:
        return 0.0
    values = np.array([axle.tyre.cornering(float(fz)) for fz in loads])
    scale = float(loads.mean())
    c2 = np.polyfit(loads / scale, values, 2)[0]
    return float(2.0 * c2 / scale**2)


def unsprung_cg_heights(vehicle: Vehicle, inputs: HandlingInputs) -> tuple[float, float]:
    """Height (m) of the front and rear unsprung CGs above the ground: each axle's loaded
    tyre radius at its static load, ``free_radius - F_z / k_t`` (``F_z`` the mean static
    tyre load of the ballast, ``k_t`` the radial stiffness at the axle's pressure).

    The unsprung mass is taken at the wheel centre (wheel, hub and brake dominate it)."""
    return (vehicle.front.tyre.loaded_radius(inputs.tyre_load_front),
            vehicle.rear.tyre.loaded_radius(inputs.tyre_load_rear))


def _unsprung_heights(vehicle: Vehicle, inputs: HandlingInputs, unsprung_cg_height: float | None) -> dict:
    """{axle name: unsprung CG height}: the loaded tyre radii, or the override for both."""
    if unsprung_cg_height is None:
        front, rear = unsprung_cg_heights(vehicle, inputs)
    else:
        front = rear = float(unsprung_cg_height)
    return {"front": front, "rear": rear}


def _load_transfer(inp: HandlingInputs, vehicle: Vehicle, axle: Axle, a_y: float,
                   unsprung_cg_height: float, suspension_roll: float | None = None) -> float:
    """Lateral load transfer of one axle (N): elastic (roll moment shared in proportion
    to the roll stiffnesses, or ``K_phi,i phi_s,i`` for a given suspension roll per unit
    ``a_y``, which carries gravity's overturning moment), geometric (sprung axle load at
    the roll centre) and unsprung parts (``unsprung_cg_height``: this axle's, m)."""
    L = inp.wheelbase
    a_s = inp.sprung_cg_to_front_axle
    share = a_s / L if axle.name == "rear" else (L - a_s) / L
    k_axle = inp.roll_stiffness_front if axle.name == "front" else inp.roll_stiffness_rear
    if suspension_roll is None:
        elastic = inp.sprung_mass * inp.roll_arm * k_axle / inp.roll_stiffness
    else:
        elastic = k_axle * suspension_roll
    geometric = inp.sprung_mass * share * axle.roll_centre_height
    unsprung = 2.0 * axle.unsprung_mass * unsprung_cg_height
    return a_y * (elastic + geometric + unsprung) / axle.track


def _axle_state(inp, vehicle, axle, a_y, unsprung_cg_height, load_sensitivity, suspension_roll=None,
                table_secant=False) -> AxleTyreState:
    fz = inp.tyre_load_front if axle.name == "front" else inp.tyre_load_rear
    dfz = _load_transfer(inp, vehicle, axle, a_y, unsprung_cg_height, suspension_roll)
    c0 = axle.tyre.cornering(fz)
    c2 = _curvature(axle) if load_sensitivity else 0.0
    loaded = 2.0 * c0 + c2 * dfz * dfz
    if load_sensitivity and table_secant:  # the table itself at the two loads (clamped like it)
        loaded = axle.tyre.cornering(fz + dfz) + axle.tyre.cornering(fz - dfz)
    if loaded <= 0.0:
        raise SpecError(f"the {axle.name} axle's cornering stiffness vanishes with {dfz:.0f} N of lateral load "
                        f"transfer at the test lateral acceleration; check the tyre table's curvature",
                        file=vehicle.source or None, key=f"axles.{axle.name}.tyre.cornering_stiffness")
    return AxleTyreState(static_load=fz, load_transfer=dfz, cornering_static=c0, cornering_curvature=c2,
                         cornering_axle_loaded=loaded, aligning_static=axle.tyre.aligning(fz),
                         camber_stiffness=axle.tyre.camber_stiffness, unsprung_cg_height=unsprung_cg_height)


def understeer_budget(vehicle: Vehicle, inputs: HandlingInputs, *,
                      unsprung_cg_height: float | None = None,
                      load_sensitivity: bool = True, roll_axles=None) -> UndersteerBudget:
    """Understeer gradient as a budget (METHOD 4.2), per unit lateral acceleration.

    Steady state, linear in ``a_y`` (all quantities per m/s^2):

    * axle forces from the force balance and the yaw balance with the tyres' aligning
      moments, ``F_f + F_r = M`` and ``a F_f - b F_r - A_f alpha_f - A_r alpha_r = 0``;
    * tyre law ``F_i = C_i alpha_i - Cg_i gamma_i phi'`` (camber thrust lost to roll
      camber ``gamma_i``), ``C_i`` the axle stiffness at the static loads reduced by the
      lateral load transfer at the test lateral acceleration (secant stiffness);
    * steer out of the turn ``s_i = eps_i phi' + lambda_i F_i + tau_i A_i alpha_i``
      (front: ``tau_f`` plus the steering column's compliance);
    * ``K = alpha_f - alpha_r + s_f - s_r``.

    Parameters
    ----------
    vehicle : Vehicle
        For the tyre tables, compliances and steering.
    inputs : HandlingInputs
        From :func:`handling_inputs` for the same vehicle.
    unsprung_cg_height : float, optional
        Unsprung CG height (m) of both axles for the load transfer, an override; default
        each axle's loaded tyre radius at its static load (:func:`unsprung_cg_heights`).
    load_sensitivity : bool
        If false, the lateral load transfer term is omitted (``C_i`` at the static loads).
    roll_axles : tuple, optional
        ``(phi_s,f, phi_s,r, phi_t,f, phi_t,r)``: suspension and tyre roll per axle (rad
        per m/s^2) of the compliant roll model; roll steer then follows each axle's
        suspension roll and roll camber ``gamma phi_s + phi_t`` (camber to the ground), the
        elastic load transfer is ``K_phi,i phi_s,i`` (gravity's moment included) and the
        loaded axle stiffness is the table at the two wheel loads, ``C(F + dF) + C(F - dF)``
        (clamped like the table), instead of the quadratic fit's secant.
        Default: eq. (4)'s roll gradient for both, no tyre roll, the quadratic secant.
    """
    a_y = inputs.test_lateral_acceleration
    sus = (None, None) if roll_axles is None else roll_axles[:2]
    h_u = _unsprung_heights(vehicle, inputs, unsprung_cg_height)
    fr = _axle_state(inputs, vehicle, vehicle.front, a_y, h_u["front"], load_sensitivity, sus[0],
                     table_secant=roll_axles is not None)
    rr = _axle_state(inputs, vehicle, vehicle.rear, a_y, h_u["rear"], load_sensitivity, sus[1],
                     table_secant=roll_axles is not None)
    M, L = inputs.total_mass, inputs.wheelbase
    a, b = inputs.cg_to_front_axle, inputs.cg_to_rear_axle
    phi = roll_gradient(inputs.sprung_mass, inputs.roll_arm, inputs.roll_stiffness)
    psf, psr, ptf, ptr = (phi, phi, 0.0, 0.0) if roll_axles is None else roll_axles
    cf0, cr0 = 2.0 * fr.cornering_static, 2.0 * rr.cornering_static
    cf, cr = fr.cornering_axle_loaded, rr.cornering_axle_loaded
    af, ar = 2.0 * fr.aligning_static, 2.0 * rr.aligning_static
    cpf, cpr = vehicle.front.compliance, vehicle.rear.compliance
    gf = 2.0 * fr.camber_stiffness * (cpf.roll_camber * psf + ptf)
    gr = 2.0 * rr.camber_stiffness * (cpr.roll_camber * psr + ptr)
    pf, pr = af / cf, ar / cr  # pneumatic trails, m

    mf, mr = M * b / L, M * a / L
    k_tyre = mf / cf0 - mr / cr0
    k_loaded = mf / cf - mr / cr
    ff_p = M * (b + pr) / (L - pf + pr)
    k_align = ff_p / cf - (M - ff_p) / cr
    ff = (M * (b + pr) + pf * gf + pr * gr) / (L - pf + pr)
    fr_force = M - ff
    alpha_f, alpha_r = (ff + gf) / cf, (fr_force + gr) / cr
    col = vehicle.steering.column_compliance
    roll_steer = cpf.roll_steer * psf - cpr.roll_steer * psr
    force_steer = cpf.lateral_force_steer * ff - cpr.lateral_force_steer * fr_force
    steer_comp = (cpf.aligning_torque_steer + col) * af * alpha_f - cpr.aligning_torque_steer * ar * alpha_r
    terms = {
        "tyre_cornering": k_tyre,
        "lateral_load_transfer": k_loaded - k_tyre,
        "aligning_moment": k_align - k_loaded,
        "roll_camber": (alpha_f - alpha_r) - k_align,
        "roll_steer": roll_steer,
        "lateral_force_steer": force_steer,
        "steering_compliance": steer_comp,
    }
    s_f = cpf.roll_steer * psf + cpf.lateral_force_steer * ff + (cpf.aligning_torque_steer + col) * af * alpha_f
    s_r = cpr.roll_steer * psr + cpr.lateral_force_steer * fr_force + cpr.aligning_torque_steer * ar * alpha_r
    k_front, k_rear = alpha_f + s_f, alpha_r + s_r
    for name, k_axle in (("front", k_front), ("rear", k_rear)):
        if k_axle <= 0.0:
            raise SpecError(f"the {name} axle's compliances cancel its slip (net {k_axle:.3g} rad per m/s^2); "
                            f"no positive effective cornering stiffness exists", file=vehicle.source or None,
                            key=f"axles.{name}.compliance")
    return UndersteerBudget(
        terms=terms,
        effective_cornering_front=mf / k_front / 2.0, effective_cornering_rear=mr / k_rear / 2.0,
        front=fr, rear=rr, front_force=ff, rear_force=fr_force, front_slip=alpha_f, rear_slip=alpha_r,
        front_steer=s_f, rear_steer=s_r, roll_gradient=phi)


# --------------------------------------------------------------------------------------
# all metrics
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HandlingMetrics:
    """The handling metrics of one ballast, in reporting units (names carry the unit),
    with the resolved inputs and responses they came from."""

    ballast: str
    roll_gradient_deg_per_g: float
    roll_gradient_gravity_deg_per_g: float
    understeer_gradient_deg_per_g: float
    understeer_budget_deg_per_g: Mapping[str, float]
    steering_sensitivity_g_per_100deg: float  # constant radius, eq. (8)
    steering_sensitivity_constant_speed_g_per_100deg: float
    lateral_accel_bandwidth_hz: float  # eq. (9)
    null_gain_frequency_hz: float  # eq. (9)
    bicycle_bandwidth_hz: float  # full linear bicycle model
    bicycle_gain_minimum_hz: float  # frequency of the bicycle model's gain minimum
    roll_peak_ratio: float  # eq. (10)
    roll_peak_frequency_hz: float
    inputs: HandlingInputs
    budget: UndersteerBudget
    lateral_accel: FrequencyResponse = field(repr=False)  # eq. (9), m/s^2 per rad road-wheel
    lateral_accel_bicycle: FrequencyResponse = field(repr=False)
    roll: FrequencyResponse = field(repr=False)  # rad per m/s^2
    roll_gradient_model: str = DEFAULT_ROLL_GRADIENT_MODEL
    frequency_response_model: str = DEFAULT_FREQUENCY_RESPONSE_MODEL
    #: every form side by side: roll_gradient_{paper,compliant}_deg_per_g,
    #: lateral_accel_bandwidth_{printed,derived,bicycle}_hz, null_gain_frequency_{eq9,bicycle}_hz
    variants: Mapping[str, float] = field(default_factory=dict)
    #: the yaw-roll model's a_y/delta (m/s^2 per rad road-wheel), None if it has no solution
    lateral_accel_yaw_roll: FrequencyResponse | None = field(default=None, repr=False)
    #: ISO 7401 transient metrics of the linear model ``transient_model`` (TRANSIENT_METRICS)
    transient: Mapping[str, float] = field(default_factory=dict)
    #: ``yaw_roll`` or ``bicycle``: the linear model of the transient metrics
    transient_model: str = ""
    #: metric key -> why its figure is NaN (or why it cannot be trusted)
    notes: Mapping[str, str] = field(default_factory=dict)
    #: the transient model's r/delta ((rad/s)/rad) and a_y/delta ((m/s^2)/rad) over frequency
    yaw_rate_response: FrequencyResponse | None = field(default=None, repr=False)
    transient_lateral_accel: FrequencyResponse | None = field(default=None, repr=False)
    #: the transient model's step-steer history (``t``, ``steering_wheel_angle``, ``yaw_rate``, ``a_y``)
    step_history: Mapping | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The JSON record of ``rh-exudyn handling``: metrics and the inputs that
        reproduce them (SI for the inputs)."""
        inp = self.inputs
        return {
            "roll_gradient_deg_per_g": self.roll_gradient_deg_per_g,
            "roll_gradient_gravity_deg_per_g": self.roll_gradient_gravity_deg_per_g,
            "understeer_gradient_deg_per_g": self.understeer_gradient_deg_per_g,
            "understeer_budget": dict(self.understeer_budget_deg_per_g),
            "steering_sensitivity_g_per_100deg": self.steering_sensitivity_g_per_100deg,
            "steering_sensitivity_constant_speed_g_per_100deg": self.steering_sensitivity_constant_speed_g_per_100deg,
            "lateral_accel_bandwidth_hz": self.lateral_accel_bandwidth_hz,
            "null_gain_frequency_hz": self.null_gain_frequency_hz,
            "roll_peak_ratio": self.roll_peak_ratio,
            **{k: self.transient.get(k, math.nan) for k in TRANSIENT_METRICS},
            "roll_gradient_model": self.roll_gradient_model,
            "frequency_response_model": self.frequency_response_model,
            "transient_model": self.transient_model,
            "notes": dict(self.notes),
            "variants": dict(self.variants),
            "sprung_mass": inp.sprung_mass,
            "total_mass": inp.total_mass,
            "roll_axis_height_at_cg": inp.roll_axis_height_at_cg,
            "roll_arm": inp.roll_arm,
            "roll_stiffness_front": inp.roll_stiffness_front,
            "roll_stiffness_rear": inp.roll_stiffness_rear,
            "roll_damping": inp.roll_damping,
            "roll_inertia_about_roll_axis": inp.roll_inertia_about_roll_axis,
            "yaw_inertia": inp.yaw_inertia,
            "cg_to_front_axle": inp.cg_to_front_axle,
            "wheelbase": inp.wheelbase,
            "cornering_stiffness_front": self.budget.effective_cornering_front,
            "cornering_stiffness_rear": self.budget.effective_cornering_rear,
            "steering_ratio": inp.steering_ratio,
            "test_speed": inp.test_speed,
        }

    def metrics(self) -> dict[str, float]:
        """Every metric a targets file may score (``SCORABLE_METRICS``: the five of eq. (12),
        the constant-speed steering sensitivity, the null gain, the transient metrics),
        keyed as in the targets file."""
        d = self.to_dict()
        return {k: d[k] for k in SCORABLE_METRICS}


def _g_per_100deg(value: float, gravity: float = G) -> float:
    """(m/s^2) per rad of steering-wheel angle -> g per 100 deg."""
    return value * 100.0 * DEG / gravity


_RANK_WARNING = getattr(getattr(np, "exceptions", np), "RankWarning", None) or np.RankWarning


def _input_errors(fn):
    """The library boundary of the handling metrics: a numerical failure (overflow,
    division by zero, a singular matrix, a rank-deficient fit) comes from the vehicle's
    values, so it is a :class:`SpecError` naming the vehicle file and the ballast, never
    a traceback; numpy's floating-point warnings are not printed."""

    @functools.wraps(fn)
    def wrapper(vehicle, ballast, *args, **kwargs):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", _RANK_WARNING)
                with np.errstate(all="ignore"):
                    return fn(vehicle, ballast, *args, **kwargs)
        except (ArithmeticError, np.linalg.LinAlgError, _RANK_WARNING) as exc:
            raise SpecError(f"the handling metrics cannot be computed for ballast {ballast!r} "
                            f"({type(exc).__name__}: {quote(str(exc))}); check the vehicle's values",
                            file=getattr(vehicle, "source", None) or None, key=f"ballasts.{ballast}") from None

    return wrapper


@_input_errors
def handling_metrics(vehicle: Vehicle, ballast: str, *, rv: ResolvedVehicle | None = None,
                     tyres_in_roll_stiffness: bool = False,
                     damper_reference_velocity: float = DAMPER_REFERENCE_VELOCITY,
                     unsprung_cg_height: float | None = None,
                     load_sensitivity: bool = True,
                     frequency_hz=FREQUENCY_GRID_HZ,
                     roll_gradient_model: str = DEFAULT_ROLL_GRADIENT_MODEL,
                     frequency_response_model: str = DEFAULT_FREQUENCY_RESPONSE_MODEL) -> HandlingMetrics:
    """All handling metrics of ``vehicle`` at ``ballast``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    ballast : str
        One of ``vehicle.ballasts``.
    rv : ResolvedVehicle, optional
        ``resolve(vehicle, ballast)`` if already at hand.
    tyres_in_roll_stiffness, damper_reference_velocity
        See :func:`handling_inputs`.
    unsprung_cg_height, load_sensitivity
        See :func:`understeer_budget`.
    frequency_hz : array_like
        Frequencies (Hz) at which the responses are tabulated (the metrics themselves are
        found by root finding / scalar search, not on this grid).
    roll_gradient_model : {"compliant", "paper"}
        ``paper``: eq. (4), ``M g H_r / K_T`` (suspension only);
        ``compliant``: body against ground with the tyres' vertical compliance and
        gravity's overturning moment (:func:`roll_gradient_compliant`).
        With ``compliant`` the roll peak ratio of eq. (10) also counts gravity's
        overturning moment (``K_T - M_s g H_r``).
    frequency_response_model : {"yaw_roll", "bicycle", "derived", "printed"}
        Which lateral-acceleration response gives the bandwidth and the null gain:
        eq. (9) as printed, eq. (9) re-derived from the bicycle model (its null gain is
        the right-hand side's zero), the full linear bicycle model, or the linear
        yaw-roll model (:func:`yaw_roll_response`: roll steer dynamic, ``a_y`` at the
        sprung CG), the last two by their -3 dB bandwidth and gain minimum.
    """
    if roll_gradient_model not in ROLL_GRADIENT_MODELS:
        raise SpecError(f"expected roll_gradient_model in {list(ROLL_GRADIENT_MODELS)}, found "
                        f"{roll_gradient_model!r}", key="roll_gradient_model")
    if frequency_response_model not in FREQUENCY_RESPONSE_MODELS:
        raise SpecError(f"expected frequency_response_model in {list(FREQUENCY_RESPONSE_MODELS)}, found "
                        f"{frequency_response_model!r}", key="frequency_response_model")
    if rv is None:
        rv = resolve(vehicle, ballast)
    inp = handling_inputs(vehicle, rv, tyres_in_roll_stiffness=tyres_in_roll_stiffness,
                          damper_reference_velocity=damper_reference_velocity)
    comp_args = _compliant_roll_inputs(vehicle, rv, inp, unsprung_cg_height)
    comp = roll_gradient_compliant(*comp_args, full=True)
    roll_axles = None
    if roll_gradient_model == "compliant" and math.isfinite(comp[0]):
        roll_axles = (comp[0] - comp[1], comp[0] - comp[2], comp[1], comp[2])
    bud = understeer_budget(vehicle, inp, unsprung_cg_height=unsprung_cg_height,
                            load_sensitivity=load_sensitivity, roll_axles=roll_axles)
    K = bud.total
    k_roll = roll_gradient(inp.sprung_mass, inp.roll_arm, inp.roll_stiffness)
    k_roll_g = roll_gradient_with_gravity(inp.sprung_mass, inp.roll_arm, inp.roll_stiffness)

    bike = (inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase,
            bud.effective_cornering_front, bud.effective_cornering_rear, inp.test_speed)
    num9, den9 = eq9_polynomials(*bike)
    numb, denb = bicycle_polynomials(*bike)
    f_null = null_gain_frequency_hz(bud.effective_cornering_rear, inp.wheelbase, inp.yaw_inertia)
    rnum, rden = roll_polynomials(inp.roll_inertia_about_roll_axis, inp.roll_damping, inp.roll_stiffness,
                                  inp.sprung_mass, inp.roll_arm)
    ratio, f_peak = peak_ratio(rnum, rden)
    k_compliant = comp[0]
    nump, denp = eq9_printed_polynomials(*bike)
    f_min_bike = _gain_minimum_hz(numb, denb, 0.5 * f_null, 1.5 * f_null)
    variants = {
        "roll_gradient_paper_deg_per_g": per_g_deg(k_roll),
        "roll_gradient_compliant_deg_per_g": per_g_deg(k_compliant),
        "lateral_accel_bandwidth_printed_hz": bandwidth_hz(nump, denp),
        "lateral_accel_bandwidth_derived_hz": bandwidth_hz(num9, den9),
        "lateral_accel_bandwidth_bicycle_hz": bandwidth_hz(numb, denb),
        "null_gain_frequency_eq9_hz": f_null,
        "null_gain_frequency_bicycle_hz": f_min_bike,
    }
    # yaw-roll model: roll steer taken out of the effective stiffnesses and made dynamic
    phi_b = bud.roll_gradient
    eps_f, eps_r = vehicle.front.compliance.roll_steer, vehicle.rear.compliance.roll_steer
    psf, psr = (phi_b, phi_b) if roll_axles is None else roll_axles[:2]
    m_f, m_r = inp.total_mass * inp.cg_to_rear_axle / inp.wheelbase, inp.total_mass * inp.cg_to_front_axle / inp.wheelbase
    k_f_nr = m_f / (2.0 * bud.effective_cornering_front) - eps_f * psf
    k_r_nr = m_r / (2.0 * bud.effective_cornering_rear) - eps_r * psr
    if k_f_nr > 0 and k_r_nr > 0:
        yr_args = (inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase, m_f / (2.0 * k_f_nr),
                   m_r / (2.0 * k_r_nr), inp.test_speed, inp.sprung_mass, inp.roll_arm,
                   inp.roll_inertia_about_roll_axis, inp.roll_damping, inp.roll_stiffness, eps_f, eps_r)

        def yr(f):
            return yaw_roll_response(*yr_args, frequency_hz=f)

        variants["lateral_accel_bandwidth_yaw_roll_hz"] = _curve_bandwidth(yr)
        variants["null_gain_frequency_yaw_roll_hz"] = _curve_minimum(yr, 0.5 * f_null, 1.6 * f_null)
        fgrid = np.asarray(frequency_hz, dtype=float)
        yr_resp = FrequencyResponse(fgrid, yr(fgrid), float(yr(np.array([1e-6]))[0].real), label="yaw_roll")
    else:
        yr_resp = None
        variants["lateral_accel_bandwidth_yaw_roll_hz"] = math.nan
        variants["null_gain_frequency_yaw_roll_hz"] = math.nan
    net = inp.roll_stiffness - inp.sprung_mass * G * inp.roll_arm
    if net > 0:
        gnum, gden = roll_polynomials(inp.roll_inertia_about_roll_axis, inp.roll_damping, net, inp.sprung_mass,
                                      inp.roll_arm)
        g_ratio, g_peak = peak_ratio(gnum, gden)
        variants["roll_peak_ratio_gravity"] = g_ratio
        variants["roll_peak_ratio_eq10"] = ratio
    else:
        variants["roll_peak_ratio_gravity"] = math.nan
        variants["roll_peak_ratio_eq10"] = ratio
    fr_model = frequency_response_model
    notes: dict[str, str] = {}
    # the transient (ISO 7401) metrics of the selected linear model
    if fr_model == "yaw_roll":
        t_model = "yaw_roll"
        ss = None if yr_resp is None else yaw_roll_state_space(*yr_args)
    else:
        t_model = "bicycle"
        ss = yaw_roll_state_space(*bike)
    transient, step_h, yaw_resp, ay_resp = {k: math.nan for k in TRANSIENT_METRICS}, None, None, None
    if ss is None:
        for k in TRANSIENT_METRICS:
            notes[k] = ("the yaw-roll model has no positive cornering stiffness once its roll steer is taken out "
                        "of the effective ones")
    elif np.max(np.linalg.eigvals(ss[0]).real) >= 0.0:
        for k in TRANSIENT_METRICS:
            notes[k] = (f"the linear {t_model} model is unstable at {inp.test_speed * 3.6:.0f} km/h (above its "
                        f"critical speed): no transient response")
    else:
        transient, step_h = linear_transient_metrics(ss, inp.steering_ratio, notes)
        fgrid = np.asarray(frequency_hz, dtype=float)
        yaw_resp = FrequencyResponse(fgrid, state_space_response(ss, fgrid, 0),
                                     float(state_space_response(ss, [1e-6], 0)[0].real), label=t_model)
        ay_resp = FrequencyResponse(fgrid, state_space_response(ss, fgrid, 1),
                                    float(state_space_response(ss, [1e-6], 1)[0].real), label=t_model)
    roll_sel = variants[f"roll_gradient_{roll_gradient_model}_deg_per_g"]
    no_roll_eq = ("no stable roll equilibrium: gravity's overturning moment M_s g H_r (with the tyres' compliance "
                  "in the compliant form) exceeds the roll stiffness")
    if not math.isfinite(roll_sel):
        notes["roll_gradient_deg_per_g"] = no_roll_eq
    if not math.isfinite(k_roll_g):
        notes["roll_gradient_gravity_deg_per_g"] = no_roll_eq
    peak_sel = variants["roll_peak_ratio_gravity"] if roll_gradient_model == "compliant" else ratio
    if not math.isfinite(peak_sel):
        notes["roll_peak_ratio"] = no_roll_eq
    bw_sel = variants[f"lateral_accel_bandwidth_{fr_model}_hz"]
    if not math.isfinite(bw_sel):
        notes["lateral_accel_bandwidth_hz"] = (f"the {fr_model} model's normalised a_y gain does not fall to -3 dB "
                                               f"below 20 Hz, or the model is unstable at the test speed")
    k_cs = steering_sensitivity_constant_speed(K, inp.steering_ratio, inp.wheelbase, inp.test_speed)
    if not math.isfinite(k_cs):
        notes["steering_sensitivity_constant_speed_g_per_100deg"] = (
            f"the test speed {inp.test_speed * 3.6:.0f} km/h is at or above the critical speed: no steady state")
    return HandlingMetrics(
        ballast=inp.ballast,
        roll_gradient_deg_per_g=variants[f"roll_gradient_{roll_gradient_model}_deg_per_g"],
        roll_gradient_gravity_deg_per_g=per_g_deg(k_roll_g),
        understeer_gradient_deg_per_g=per_g_deg(K),
        understeer_budget_deg_per_g={k: per_g_deg(v) for k, v in bud.terms.items()},
        steering_sensitivity_g_per_100deg=_g_per_100deg(
            steering_sensitivity_constant_radius(K, inp.steering_ratio)),
        steering_sensitivity_constant_speed_g_per_100deg=_g_per_100deg(
            steering_sensitivity_constant_speed(K, inp.steering_ratio, inp.wheelbase, inp.test_speed)),
        lateral_accel_bandwidth_hz=variants[f"lateral_accel_bandwidth_{fr_model}_hz"],
        null_gain_frequency_hz=variants["null_gain_frequency_" + _NULL_FORM[fr_model] + "_hz"],
        bicycle_bandwidth_hz=variants["lateral_accel_bandwidth_bicycle_hz"],
        bicycle_gain_minimum_hz=f_min_bike,
        roll_peak_ratio=peak_sel,
        roll_peak_frequency_hz=g_peak if roll_gradient_model == "compliant" and net > 0 else f_peak,
        inputs=inp,
        budget=bud,
        lateral_accel=lateral_accel_response(*bike, model=fr_model if fr_model in ("printed", "derived") else "eq9",
                                             frequency_hz=frequency_hz),
        lateral_accel_bicycle=lateral_accel_response(*bike, model="bicycle", frequency_hz=frequency_hz),
        # the roll response of the form the peak ratio comes from (gravity's moment with
        # the compliant form), so a plot's curve and its peak marker agree with the table
        roll=roll_response(inp.roll_inertia_about_roll_axis, inp.roll_damping,
                           net if roll_gradient_model == "compliant" and net > 0 else inp.roll_stiffness,
                           inp.sprung_mass, inp.roll_arm, frequency_hz=frequency_hz),
        roll_gradient_model=roll_gradient_model,
        frequency_response_model=fr_model,
        variants=variants,
        lateral_accel_yaw_roll=yr_resp,
        transient=transient,
        transient_model=t_model,
        notes=notes,
        yaw_rate_response=yaw_resp,
        transient_lateral_accel=ay_resp,
        step_history=step_h,
    )


def compliant_roll_arm(vehicle: Vehicle, rv: ResolvedVehicle, inp: HandlingInputs) -> float:
    """Roll arm (m) at the ballast's static position when each roll centre migrates like
    the swing arm that gives the axle's roll camber ``gamma``: an axle whose body drops
    ``d`` (static sag and tyre deflection) lowers its roll centre by ``(1 - gamma) d``
    while the CG drops with the body (``gamma = 1`` keeps the roll centre on the ground's
    scale, ``gamma = 0`` moves it with the body)."""
    corner_z, _ = rv.corner_kinematics(rv.q_static)
    L, a_s = inp.wheelbase, inp.sprung_cg_to_front_axle
    rc = []
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        drop = -0.5 * float(corner_z[k] + corner_z[k + 1])
        rc.append(axle.roll_centre_height - (1.0 - axle.compliance.roll_camber) * drop)
    h_axis = rc[0] + (rc[1] - rc[0]) * a_s / L
    return inp.sprung_cg_height + float(rv.q_static[0]) - h_axis


_NULL_FORM = {"printed": "eq9", "derived": "eq9", "bicycle": "bicycle", "yaw_roll": "yaw_roll"}


def _compliant_roll_inputs(vehicle: Vehicle, rv: ResolvedVehicle, inp: HandlingInputs,
                           unsprung_cg_height: float | None):
    """Arguments of :func:`roll_gradient_compliant` for one ballast (per axle front, rear)."""
    L, a_s = inp.wheelbase, inp.sprung_cg_to_front_axle
    share = {"front": (L - a_s) / L, "rear": a_s / L}
    h_u = _unsprung_heights(vehicle, inp, unsprung_cg_height)
    tyre_k, moments, weights = [], [], []
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        t = axle.track
        tyre_k.append(0.5 * (rv.corners[k].tyre_rate + rv.corners[k + 1].tyre_rate) * t * t / 2.0)
        ms_h = inp.sprung_mass * share[axle.name] * axle.roll_centre_height
        moments.append(ms_h + 2.0 * axle.unsprung_mass * h_u[axle.name])
        weights.append(ms_h)
    return (inp.sprung_mass, compliant_roll_arm(vehicle, rv, inp), (inp.roll_stiffness_front, inp.roll_stiffness_rear),
            tuple(tyre_k), tuple(moments), tuple(weights))
