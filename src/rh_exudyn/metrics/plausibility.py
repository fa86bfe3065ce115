"""Plausibility warnings on handling metrics: figures the tool computes but cannot fully
stand behind, said in one sentence each (docs/handling.md, "Plausibility warnings").

:func:`check` is pure: it takes metric records in reporting units (the keys of
``rh-exudyn handling --json``) and returns a list of warnings, each a dict

* ``kind``: ``near_neutral_steer``, ``sign_disagreement``, ``disagreement``,
  ``implausible_roll_gradient``, ``implausible_understeer`` or ``outside_targets_scope``;
* ``metric``: the metric key it concerns (``""`` for the whole car);
* ``sentence``: one line for a person, with the figures and the bound;
* ``figures``: the numbers behind the sentence (reporting units, keys carry them).

Nothing here changes a figure or a score: the warnings travel beside them.
"""

from __future__ import annotations

import math
from typing import Mapping

from rh_exudyn.metrics.scoring import correlation_level
from rh_exudyn.units import DEG, G

__all__ = ["NEAR_NEUTRAL_UNDERSTEER", "ROLL_GRADIENT_BOUNDS", "UNDERSTEER_BOUNDS", "DISAGREEMENT_LEVEL",
           "KINDS", "check"]

#: |K| (deg/g) below which a car is near-neutral: ``1 / (K r)`` and the critical or
#: characteristic speed ``sqrt(L / |K|)`` change by 20 % or more for a 0.1 deg/g error in K
#: (the analytic budget's spread against the multibody model), so they are not reliable
NEAR_NEUTRAL_UNDERSTEER = 0.5
#: (lowest, highest) plausible roll gradient of a passenger car, deg/g: sports cars 2-4,
#: family cars 4-7, SUVs 6-9; below 1.5 (a negative one: the body leaning into the turn)
#: means a roll axis at or above the CG, above 10 a roll stiffness a fraction of any car's
#: (check the spring, anti-roll and roll-centre data)
ROLL_GRADIENT_BOUNDS = (1.5, 10.0)
#: (lowest, highest) plausible understeer gradient of a passenger car, deg/g: production
#: cars understeer (about 1-6 deg/g); a negative K (oversteer) or one beyond 8 deg/g points
#: to tyre or compliance data rather than a design
UNDERSTEER_BOUNDS = (0.0, 8.0)
#: correlation level (eq. 11) below which analytic and simulated figures are far apart:
#: the correlation study finds 0.9 and more over the design space for every metric
DISAGREEMENT_LEVEL = 0.75

KINDS = ("near_neutral_steer", "sign_disagreement", "disagreement", "implausible_roll_gradient",
         "implausible_understeer", "outside_targets_scope")

#: metrics whose analytic and simulated figures are compared (both records carry them)
_COMPARED = (
    "roll_gradient_deg_per_g", "understeer_gradient_deg_per_g", "steering_sensitivity_g_per_100deg",
    "steering_sensitivity_constant_speed_g_per_100deg", "lateral_accel_bandwidth_hz", "null_gain_frequency_hz",
    "roll_peak_ratio", "yaw_rate_response_time_s", "yaw_rate_peak_response_time_s",
    "lateral_accel_response_time_s", "yaw_rate_gain_1hz", "yaw_rate_phase_1hz_deg",
    "lateral_accel_phase_1hz_deg", "yaw_rate_bandwidth_hz",
)


def _num(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)


def _warning(kind: str, metric: str, sentence: str, **figures) -> dict:
    return {"kind": kind, "metric": metric, "sentence": sentence, "figures": figures}


def check(metrics: Mapping, *, simulated: Mapping | None = None, targets=None, total_mass: float | None = None,
          wheelbase: float | None = None, steering_ratio: float | None = None) -> list[dict]:
    """Plausibility warnings on one ballast's handling metrics.

    Parameters
    ----------
    metrics : mapping
        The analytic (or only) metrics, reporting units (``understeer_gradient_deg_per_g``,
        ``roll_gradient_deg_per_g``, ``steering_sensitivity_g_per_100deg``, ...).
    simulated : mapping, optional
        The simulated metrics of the same car, same keys; compared with ``metrics``.
    targets : optional
        A :class:`~rh_exudyn.metrics.scoring.Targets`; its ``applies_to`` is checked
        against ``total_mass`` (kg) and ``wheelbase`` (m).
    total_mass, wheelbase : float, optional
        The car at this ballast (kg, m).
    steering_ratio : float, optional
        For the figures of the near-neutral warning.

    Returns
    -------
    list of dict
        Warnings (``kind``, ``metric``, ``sentence``, ``figures``), in a stable order.
    """
    out: list[dict] = []
    K = _num(metrics.get("understeer_gradient_deg_per_g"))
    if math.isfinite(K) and abs(K) < NEAR_NEUTRAL_UNDERSTEER:
        figures = {"understeer_gradient_deg_per_g": K, "bound_deg_per_g": NEAR_NEUTRAL_UNDERSTEER,
                   "steering_sensitivity_g_per_100deg": _num(metrics.get("steering_sensitivity_g_per_100deg"))}
        speed = ""
        if wheelbase is not None and K != 0.0:
            v = math.sqrt(wheelbase / (abs(K) * DEG / G))
            figures["critical_or_characteristic_speed_km_h"] = v * 3.6
            speed = (f" and its {'critical' if K < 0 else 'characteristic'} speed {v * 3.6:.0f} km/h")
        out.append(_warning(
            "near_neutral_steer", "understeer_gradient_deg_per_g",
            f"near-neutral steer: |K| = {abs(K):.2f} deg/g is below {NEAR_NEUTRAL_UNDERSTEER:g} deg/g, so the "
            f"constant-radius steering sensitivity 1/(K r) ({figures['steering_sensitivity_g_per_100deg']:.3g} "
            f"g/100 deg){speed} move by 20 % or more for a 0.1 deg/g error in K and are not reliable; the "
            f"constant-speed sensitivity stays finite", **figures))
    if simulated is not None:
        for key in _COMPARED:
            a, s = _num(metrics.get(key)), _num(simulated.get(key))
            if not (math.isfinite(a) and math.isfinite(s)):
                continue
            if a * s < 0.0:
                out.append(_warning("sign_disagreement", key,
                                    f"{key}: the analytic {a:.4g} and the simulated {s:.4g} have opposite signs; "
                                    f"neither can be trusted until the cause is found", analytic=a, simulated=s))
            elif a != 0.0 or s != 0.0:
                level = correlation_level(s, a)
                if level < DISAGREEMENT_LEVEL:
                    out.append(_warning("disagreement", key,
                                        f"{key}: the analytic {a:.4g} and the simulated {s:.4g} are far apart "
                                        f"(correlation level {100 * level:.0f} %, below "
                                        f"{100 * DISAGREEMENT_LEVEL:.0f} %)", analytic=a, simulated=s,
                                        correlation_level=level, bound=DISAGREEMENT_LEVEL))
    lo, hi = ROLL_GRADIENT_BOUNDS
    for source, rec in (("analytic", metrics), ("simulated", simulated or {})):
        phi = _num(rec.get("roll_gradient_deg_per_g"))
        if math.isfinite(phi) and not lo <= phi <= hi:
            why = ("the body leans into the turn: the roll axis is above the CG" if phi < 0 else
                   "a roll axis at or near the CG height" if phi < lo else
                   "a roll stiffness a fraction of any car's: check the spring, anti-roll and roll-centre data")
            out.append(_warning("implausible_roll_gradient", "roll_gradient_deg_per_g",
                                f"the {source} roll gradient {phi:.2f} deg/g is outside the {lo:g}-{hi:g} deg/g of "
                                f"passenger cars ({why})", value=phi, bounds=[lo, hi], source=source))
    lo, hi = UNDERSTEER_BOUNDS
    for source, rec in (("analytic", metrics), ("simulated", simulated or {})):
        k = _num(rec.get("understeer_gradient_deg_per_g"))
        if math.isfinite(k) and not lo <= k <= hi:
            why = ("the car oversteers; production cars understeer" if k < lo else
                   "beyond any production car: check the tyre and compliance data")
            out.append(_warning("implausible_understeer", "understeer_gradient_deg_per_g",
                                f"the {source} understeer gradient {k:.2f} deg/g is outside the {lo:g}-{hi:g} deg/g "
                                f"of passenger cars ({why})", value=k, bounds=[lo, hi], source=source))
    scope = getattr(targets, "applies_to", None) if targets is not None else None
    if scope:
        for key, value, unit in (("mass", total_mass, "kg"), ("wheelbase", wheelbase, "m")):
            rng = scope.get(key)
            if rng is None or value is None:
                continue
            if not rng[0] <= value <= rng[1]:
                label = "mass" if key == "mass" else "wheelbase"
                fmt = ".0f" if key == "mass" else ".3f"
                cls = f" ({scope['vehicle_class']})" if scope.get("vehicle_class") else ""
                out.append(_warning(
                    "outside_targets_scope", "",
                    f"the car's {label} {value:{fmt}} {unit} is outside the {rng[0]:{fmt}}-{rng[1]:{fmt}} {unit} the "
                    f"targets {getattr(targets, 'name', '')!s}{cls} are for: their zero points may not suit it",
                    **{f"{key}_{unit}": value, f"{key}_range_{unit}": list(rng)}))
    return out
