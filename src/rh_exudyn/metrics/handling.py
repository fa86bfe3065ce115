"""Analytic handling metrics (METHOD section 4, paper section 2.2), per ballast.

This module owns the assembly of the handling record: :func:`handling_metrics` turns a
:class:`~rh_exudyn.files.spec.Vehicle` and one ballast into :class:`HandlingMetrics`
(reporting units, every analytic form side by side, the curves behind them, and the
reason for each NaN), in named steps over the modules that own the concerns:

* :mod:`rh_exudyn.metrics.handling_inputs`: the resolved inputs of one ballast
  (:class:`~rh_exudyn.metrics.handling_inputs.HandlingInputs`);
* :mod:`rh_exudyn.metrics.roll_gradient`: the roll gradient, eq. (4), with gravity's
  overturning moment and the tyres' compliance;
* :mod:`rh_exudyn.metrics.understeer`: the understeer gradient, eqs. (5)-(7), as a budget
  of seven terms with the effective cornering stiffnesses, and the steering
  sensitivity, eq. (8);
* :mod:`rh_exudyn.metrics.linear_response`: the lateral-acceleration response to
  sinusoidal steering, eq. (9), beside the full linear bicycle and yaw-roll models
  (bandwidth, null gain), the roll response, eq. (10), and the ISO 7401 transient
  metrics of the linear models;
* :mod:`rh_exudyn.metrics.frequency_response`: the one frequency-response type and its
  bandwidth / gain-minimum searches, shared with the simulated sweeps.

Every name those modules defined here before is still importable from here.

Figures that cannot be computed are NaN with the reason in ``HandlingMetrics.notes``.
Every quantity is SI inside (kg, m, s, N, rad); the conversions to deg/g, g/100 deg and
Hz are made once, in :class:`HandlingMetrics`, whose field names carry the unit.
Formulas, sign conventions and decisions are written down in ``docs/handling.md``.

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
from typing import Mapping, NamedTuple

import numpy as np

from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files.spec import Vehicle
from rh_exudyn.files.targets import SCORABLE_METRICS
from rh_exudyn.mechanics.resolve import ResolvedVehicle, resolve
from rh_exudyn.metrics.frequency_response import FrequencyResponse
from rh_exudyn.metrics.handling_inputs import (  # noqa: F401 - re-exported
    DAMPER_REFERENCE_VELOCITY,
    HandlingInputs,
    equivalent_damping,
    handling_inputs,
    unsprung_cg_heights,
)
from rh_exudyn.metrics.linear_response import (  # noqa: F401 - re-exported
    ANALYTIC_STEP,
    ANALYTIC_STEP_TIME_STEP,
    FREQUENCY_GRID_HZ,
    TRANSIENT_METRICS,
    bandwidth_hz,
    bicycle_polynomials,
    eq9_polynomials,
    eq9_printed_polynomials,
    lateral_accel_response,
    linear_step_history,
    linear_transient_metrics,
    null_gain_frequency_hz,
    peak_ratio,
    roll_polynomials,
    roll_response,
    state_space_frequency_response,
    state_space_response,
    yaw_roll_response,
    yaw_roll_state_space,
)
from rh_exudyn.metrics.roll_gradient import (  # noqa: F401 - re-exported
    compliant_roll_arm,
    compliant_roll_inputs,
    roll_gradient,
    roll_gradient_compliant,
    roll_gradient_with_gravity,
)
from rh_exudyn.metrics.understeer import (  # noqa: F401 - re-exported
    BUDGET_TERMS,
    AxleTyreState,
    UndersteerBudget,
    steering_sensitivity_constant_radius,
    steering_sensitivity_constant_speed,
    understeer_budget,
)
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

#: :func:`rh_exudyn.metrics.roll_gradient.compliant_roll_inputs` by the private name it
#: had here before the module was split by concern
_compliant_roll_inputs = compliant_roll_inputs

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


ROLL_GRADIENT_MODELS = ("paper", "compliant")
FREQUENCY_RESPONSE_MODELS = ("printed", "derived", "bicycle", "yaw_roll")
#: defaults chosen by the measured correlation with the multibody simulation
#: (``rh-exudyn correlate paper_study``; docs/handling.md)
DEFAULT_ROLL_GRADIENT_MODEL = "compliant"
DEFAULT_FREQUENCY_RESPONSE_MODEL = "yaw_roll"


def per_g_deg(value: float, gravity: float = G) -> float:
    """Convert rad per (m/s^2) into deg per g."""
    return float(value) * gravity / DEG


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
        sprung CG), the last two by their -3 dB bandwidth and gain minimum
        (:class:`~rh_exudyn.metrics.frequency_response.FrequencyResponse`'s searches).
    """
    _check_models(roll_gradient_model, frequency_response_model)
    if rv is None:
        rv = resolve(vehicle, ballast)
    inp = handling_inputs(vehicle, rv, tyres_in_roll_stiffness=tyres_in_roll_stiffness,
                          damper_reference_velocity=damper_reference_velocity)
    # steady state: roll (the compliant form's per-axle roll feeds the budget), understeer
    comp = roll_gradient_compliant(*compliant_roll_inputs(vehicle, rv, inp, unsprung_cg_height), full=True)
    roll_axles = None
    if roll_gradient_model == "compliant" and math.isfinite(comp[0]):
        roll_axles = (comp[0] - comp[1], comp[0] - comp[2], comp[1], comp[2])
    bud = understeer_budget(vehicle, inp, unsprung_cg_height=unsprung_cg_height,
                            load_sensitivity=load_sensitivity, roll_axles=roll_axles)
    K = bud.total
    k_roll_g = roll_gradient_with_gravity(inp.sprung_mass, inp.roll_arm, inp.roll_stiffness)
    # every form side by side, the selected ones picked below
    bike = _bicycle_args(inp, bud)
    f_null = null_gain_frequency_hz(bud.effective_cornering_rear, inp.wheelbase, inp.yaw_inertia)
    lateral, bicycle_minimum_reason = _lateral_accel_variants(bike, f_null)
    yr_args = _yaw_roll_args(vehicle, inp, bud, roll_axles)
    yaw_roll = _yaw_roll_form(yr_args, f_null, inp.test_speed)
    roll = _roll_peak(inp, roll_gradient_model)
    variants = {
        "roll_gradient_paper_deg_per_g": per_g_deg(roll_gradient(inp.sprung_mass, inp.roll_arm, inp.roll_stiffness)),
        "roll_gradient_compliant_deg_per_g": per_g_deg(comp[0]),
        **lateral,
        "lateral_accel_bandwidth_yaw_roll_hz": yaw_roll.bandwidth_hz,
        "null_gain_frequency_yaw_roll_hz": yaw_roll.gain_minimum_hz,
        **roll.variants,
    }
    fr_model = frequency_response_model
    notes: dict[str, str] = {}
    transient = _transient(fr_model, yr_args, bike, inp, frequency_hz, notes)
    k_cs = steering_sensitivity_constant_speed(K, inp.steering_ratio, inp.wheelbase, inp.test_speed)
    selected = {
        "roll_gradient_deg_per_g": variants[f"roll_gradient_{roll_gradient_model}_deg_per_g"],
        "roll_gradient_gravity_deg_per_g": per_g_deg(k_roll_g),
        "roll_peak_ratio": roll.ratio,
        "lateral_accel_bandwidth_hz": variants[f"lateral_accel_bandwidth_{fr_model}_hz"],
        "null_gain_frequency_hz": variants["null_gain_frequency_" + _NULL_FORM[fr_model] + "_hz"],
        "steering_sensitivity_constant_speed_g_per_100deg": _g_per_100deg(k_cs),
    }
    notes.update(_nan_notes(selected, fr_model, inp.test_speed, null_gain_reason=(
        yaw_roll.gain_minimum_reason if fr_model == "yaw_roll" else bicycle_minimum_reason)))
    return HandlingMetrics(
        ballast=inp.ballast,
        roll_gradient_deg_per_g=selected["roll_gradient_deg_per_g"],
        roll_gradient_gravity_deg_per_g=selected["roll_gradient_gravity_deg_per_g"],
        understeer_gradient_deg_per_g=per_g_deg(K),
        understeer_budget_deg_per_g={k: per_g_deg(v) for k, v in bud.terms.items()},
        steering_sensitivity_g_per_100deg=_g_per_100deg(
            steering_sensitivity_constant_radius(K, inp.steering_ratio)),
        steering_sensitivity_constant_speed_g_per_100deg=selected["steering_sensitivity_constant_speed_g_per_100deg"],
        lateral_accel_bandwidth_hz=selected["lateral_accel_bandwidth_hz"],
        null_gain_frequency_hz=selected["null_gain_frequency_hz"],
        bicycle_bandwidth_hz=variants["lateral_accel_bandwidth_bicycle_hz"],
        bicycle_gain_minimum_hz=variants["null_gain_frequency_bicycle_hz"],
        roll_peak_ratio=roll.ratio,
        roll_peak_frequency_hz=roll.frequency_hz,
        inputs=inp,
        budget=bud,
        lateral_accel=lateral_accel_response(*bike, model=fr_model if fr_model in ("printed", "derived") else "eq9",
                                             frequency_hz=frequency_hz),
        lateral_accel_bicycle=lateral_accel_response(*bike, model="bicycle", frequency_hz=frequency_hz),
        # the roll response of the form the peak ratio comes from (gravity's moment with
        # the compliant form), so a plot's curve and its peak marker agree with the table
        roll=roll_response(inp.roll_inertia_about_roll_axis, inp.roll_damping, roll.roll_stiffness,
                           inp.sprung_mass, inp.roll_arm, frequency_hz=frequency_hz),
        roll_gradient_model=roll_gradient_model,
        frequency_response_model=fr_model,
        variants=variants,
        lateral_accel_yaw_roll=None if yaw_roll.response is None else yaw_roll.response.resampled(frequency_hz),
        transient=transient.metrics,
        transient_model=transient.model,
        notes=notes,
        yaw_rate_response=transient.yaw_rate,
        transient_lateral_accel=transient.lateral_accel,
        step_history=transient.step_history,
    )


# --------------------------------------------------------------------------------------
# the steps of handling_metrics
# --------------------------------------------------------------------------------------
#: the null gain of each frequency-response form: eq. (9)'s closed form for both eq. (9)
#: forms, the model's own gain minimum for the others
_NULL_FORM = {"printed": "eq9", "derived": "eq9", "bicycle": "bicycle", "yaw_roll": "yaw_roll"}

#: the band (multiples of eq. (9)'s null-gain frequency) searched for each model's gain minimum
_BICYCLE_MINIMUM_BAND = (0.5, 1.5)
_YAW_ROLL_MINIMUM_BAND = (0.5, 1.6)


def _check_models(roll_gradient_model: str, frequency_response_model: str) -> None:
    if roll_gradient_model not in ROLL_GRADIENT_MODELS:
        raise SpecError(f"expected roll_gradient_model in {list(ROLL_GRADIENT_MODELS)}, found "
                        f"{roll_gradient_model!r}", key="roll_gradient_model")
    if frequency_response_model not in FREQUENCY_RESPONSE_MODELS:
        raise SpecError(f"expected frequency_response_model in {list(FREQUENCY_RESPONSE_MODELS)}, found "
                        f"{frequency_response_model!r}", key="frequency_response_model")


def _bicycle_args(inp: HandlingInputs, bud: UndersteerBudget) -> tuple:
    """Arguments of the bicycle model and of eq. (9): the budget's effective cornering
    stiffnesses (so that the responses' steady state has the budget's understeer)."""
    return (inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase,
            bud.effective_cornering_front, bud.effective_cornering_rear, inp.test_speed)


def _lateral_accel_variants(bike: tuple, f_null: float) -> tuple[dict[str, float], str]:
    """Bandwidths (Hz) of eq. (9) as printed, eq. (9) re-derived and the bicycle model;
    eq. (9)'s null gain ``f_null`` and the bicycle model's gain minimum near it (Hz); and
    why that minimum is NaN."""
    numb, denb = bicycle_polynomials(*bike)
    lo, hi = _BICYCLE_MINIMUM_BAND
    f_min, _, why = FrequencyResponse.from_polynomials(numb, denb, label="bicycle").gain_minimum(lo * f_null,
                                                                                                hi * f_null)
    return {
        "lateral_accel_bandwidth_printed_hz": bandwidth_hz(*eq9_printed_polynomials(*bike)),
        "lateral_accel_bandwidth_derived_hz": bandwidth_hz(*eq9_polynomials(*bike)),
        "lateral_accel_bandwidth_bicycle_hz": bandwidth_hz(numb, denb),
        "null_gain_frequency_eq9_hz": f_null,
        "null_gain_frequency_bicycle_hz": f_min,
    }, why


def _yaw_roll_args(vehicle: Vehicle, inp: HandlingInputs, bud: UndersteerBudget, roll_axles) -> tuple | None:
    """Arguments of :func:`yaw_roll_response`: the roll steer taken out of the effective
    stiffnesses and made dynamic; None when no positive stiffness remains."""
    phi_b = bud.roll_gradient
    eps_f, eps_r = vehicle.front.compliance.roll_steer, vehicle.rear.compliance.roll_steer
    psf, psr = (phi_b, phi_b) if roll_axles is None else roll_axles[:2]
    m_f = inp.total_mass * inp.cg_to_rear_axle / inp.wheelbase
    m_r = inp.total_mass * inp.cg_to_front_axle / inp.wheelbase
    k_f_nr = m_f / (2.0 * bud.effective_cornering_front) - eps_f * psf
    k_r_nr = m_r / (2.0 * bud.effective_cornering_rear) - eps_r * psr
    if not (k_f_nr > 0 and k_r_nr > 0):
        return None
    return (inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase, m_f / (2.0 * k_f_nr),
            m_r / (2.0 * k_r_nr), inp.test_speed, inp.sprung_mass, inp.roll_arm,
            inp.roll_inertia_about_roll_axis, inp.roll_damping, inp.roll_stiffness, eps_f, eps_r)


_NO_YAW_ROLL = ("the yaw-roll model has no positive cornering stiffness once its roll steer is taken out of the "
                "effective ones")


class _YawRollForm(NamedTuple):
    response: FrequencyResponse | None  # on the search grid
    bandwidth_hz: float
    gain_minimum_hz: float
    gain_minimum_reason: str


def _yaw_roll_form(yr_args: tuple | None, f_null: float, speed: float) -> _YawRollForm:
    """The yaw-roll model's a_y/delta, -3 dB bandwidth and gain minimum near ``f_null``; NaN
    with the reason when the model is unstable at the test ``speed`` (m/s): a frequency
    response of an unstable system describes no motion the car makes."""
    if yr_args is None:
        return _YawRollForm(None, math.nan, math.nan, _NO_YAW_ROLL)
    if np.max(np.linalg.eigvals(yaw_roll_state_space(*yr_args)[0]).real) >= 0.0:
        return _YawRollForm(None, math.nan, math.nan, f"the linear yaw_roll model is unstable at {speed * 3.6:.0f} "
                                                      f"km/h (above its critical speed): no frequency response")
    resp = FrequencyResponse.from_system(functools.partial(yaw_roll_response, *yr_args), label="yaw_roll")
    lo, hi = _YAW_ROLL_MINIMUM_BAND
    f_min, _, why = resp.gain_minimum(lo * f_null, hi * f_null)
    return _YawRollForm(resp, resp.bandwidth_hz(), f_min, why)


class _RollPeak(NamedTuple):
    variants: dict  # roll_peak_ratio_gravity, roll_peak_ratio_eq10
    ratio: float  # of the selected form
    frequency_hz: float
    roll_stiffness: float  # N m/rad of the selected form's oscillator


def _roll_peak(inp: HandlingInputs, roll_gradient_model: str) -> _RollPeak:
    """Roll peak ratio of eq. (10) and with gravity's overturning moment (``K_T - M_s g
    H_r``, NaN without a stable roll equilibrium); the compliant form selects the latter."""
    J, C, M, H = inp.roll_inertia_about_roll_axis, inp.roll_damping, inp.sprung_mass, inp.roll_arm
    ratio, f_peak = peak_ratio(*roll_polynomials(J, C, inp.roll_stiffness, M, H))
    net = inp.roll_stiffness - M * G * H
    g_ratio, g_peak = peak_ratio(*roll_polynomials(J, C, net, M, H)) if net > 0 else (math.nan, math.nan)
    variants = {"roll_peak_ratio_gravity": g_ratio, "roll_peak_ratio_eq10": ratio}
    if roll_gradient_model != "compliant":
        return _RollPeak(variants, ratio, f_peak, inp.roll_stiffness)
    if net > 0:
        return _RollPeak(variants, g_ratio, g_peak, net)
    return _RollPeak(variants, math.nan, f_peak, inp.roll_stiffness)


class _Transient(NamedTuple):
    model: str  # yaw_roll or bicycle
    metrics: dict
    step_history: dict | None = None
    yaw_rate: FrequencyResponse | None = None
    lateral_accel: FrequencyResponse | None = None


def _transient(fr_model: str, yr_args: tuple | None, bike: tuple, inp: HandlingInputs, frequency_hz,
               notes: dict) -> _Transient:
    """The ISO 7401 transient metrics of the selected linear model (the yaw-roll model
    for ``yaw_roll``, the bicycle model for every other form) and its responses on
    ``frequency_hz``; reasons for NaN go into ``notes``."""
    if fr_model == "yaw_roll":
        model, ss = "yaw_roll", None if yr_args is None else yaw_roll_state_space(*yr_args)
    else:
        model, ss = "bicycle", yaw_roll_state_space(*bike)
    nan = {k: math.nan for k in TRANSIENT_METRICS}
    if ss is None:
        notes.update(dict.fromkeys(TRANSIENT_METRICS, _NO_YAW_ROLL))
        return _Transient(model, nan)
    if np.max(np.linalg.eigvals(ss[0]).real) >= 0.0:
        notes.update(dict.fromkeys(TRANSIENT_METRICS, f"the linear {model} model is unstable at "
                                   f"{inp.test_speed * 3.6:.0f} km/h (above its critical speed): no transient "
                                   f"response"))
        return _Transient(model, nan)
    metrics, step_h = linear_transient_metrics(ss, inp.steering_ratio, notes)
    return _Transient(model, metrics, step_h, state_space_frequency_response(ss, 0, frequency_hz, model),
                      state_space_frequency_response(ss, 1, frequency_hz, model))


_NO_ROLL_EQUILIBRIUM = ("no stable roll equilibrium: gravity's overturning moment M_s g H_r (with the tyres' "
                        "compliance in the compliant form) exceeds the roll stiffness")


def _nan_notes(selected: Mapping[str, float], fr_model: str, speed: float, null_gain_reason: str) -> dict[str, str]:
    """Why each NaN among the ``selected`` figures is NaN (``speed`` the test speed, m/s)."""
    why = {
        "roll_gradient_deg_per_g": _NO_ROLL_EQUILIBRIUM,
        "roll_gradient_gravity_deg_per_g": _NO_ROLL_EQUILIBRIUM,
        "roll_peak_ratio": _NO_ROLL_EQUILIBRIUM,
        "lateral_accel_bandwidth_hz": (f"the {fr_model} model's normalised a_y gain does not fall to -3 dB between "
                                       f"1 mHz and 20 Hz (or is below it already at 1 mHz), or the model is "
                                       f"unstable at the test speed"),
        "null_gain_frequency_hz": f"the {fr_model} model's a_y gain: {null_gain_reason}",
        "steering_sensitivity_constant_speed_g_per_100deg": (
            f"the test speed {speed * 3.6:.0f} km/h is at or above the critical speed: no steady state"),
    }
    return {k: why[k] for k, v in selected.items() if not math.isfinite(v)}
