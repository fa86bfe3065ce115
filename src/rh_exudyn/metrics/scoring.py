"""From metrics to one number (METHOD section 5, paper section 2.3).

This module owns the 0-10 normalisation of the handling metrics (three linear shapes,
the paper's figures 8-10), the balance factor (figure 11), the aggregations
``f(handling)`` (eq. 12) and ``f(ride)``, the combined objective ``f(optimisation)``
(eq. 13), the correlation level (eq. 11) and the targets file that holds targets,
zero-score points and weights (``schema: rh-exudyn/targets``, version 1).

Scores are dimensionless, 0 (unacceptable) to 10 (at or beyond the target).  Metric
values are in the reporting units their names carry (``deg/g``, ``g/100 deg``, ``Hz``).
Every function is pure; bad input raises :class:`~rh_exudyn.errors.SpecError`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import HANDLING_METRICS
from rh_exudyn.files.targets import AGGREGATIONS, DEFAULT_BALANCE_CONSTANT, SCHEMA_ID as TARGETS_SCHEMA, SHAPES
from rh_exudyn.files.targets import SCORABLE_METRICS, read_targets

__all__ = [
    "AGGREGATIONS",
    "DEFAULT_BALANCE_CONSTANT",
    "HANDLING_METRICS",
    "SCORABLE_METRICS",
    "SHAPES",
    "TARGETS_SCHEMA",
    "MetricTarget",
    "Targets",
    "aggregate",
    "balance_factor",
    "correlation_level",
    "f_handling",
    "f_optimisation",
    "f_ride",
    "handling_scores",
    "load_targets",
    "score",
]

# --------------------------------------------------------------------------------------
# normalisation, balance factor, aggregation
# --------------------------------------------------------------------------------------
def _finite(value, what: str, key: str | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise SpecError(f"expected a number for {what}, got {value!r}", key=key)
    value = float(value)
    if not math.isfinite(value):
        raise SpecError(f"expected a finite number for {what}, got {value!r}", key=key)
    return value


def score(value: float, shape: str, target: float, *, tolerance=None, floor: float | None = None,
          ceiling: float | None = None) -> float:
    """Score ``value`` 0-10 with a linear normalisation of the given ``shape``.

    Parameters
    ----------
    value : float
        The metric, in its reporting unit.  NaN (an undefined metric, e.g. no bandwidth
        because the car is unstable) scores 0.
    shape : {"nominal", "higher", "lower"}
        ``nominal``: 10 at ``target``, falling linearly to 0 at ``target - tolerance`` and
        ``target + tolerance`` (``tolerance`` a number, or a pair ``(below, above)``);
        ``higher``: 0 at or below ``floor``, 10 at or above ``target``;
        ``lower``: 10 at or below ``target``, 0 at or above ``ceiling``.
    target : float
        Where the score reaches 10.
    tolerance, floor, ceiling
        The zero-score point(s) of the shape; exactly the one the shape needs, on the
        right side of the target.

    Returns
    -------
    float
        The score in [0, 10].
    """
    target = _finite(target, "the target")
    given = {"tolerance": tolerance, "floor": floor, "ceiling": ceiling}
    needed = {"nominal": "tolerance", "higher": "floor", "lower": "ceiling"}.get(shape)
    if needed is None:
        raise SpecError(f"expected a shape in {list(SHAPES)}, got {shape!r}", key="shape")
    extra = [k for k, v in given.items() if v is not None and k != needed]
    if given[needed] is None or extra:
        raise SpecError(f"a {shape!r} metric takes a {needed!r} zero-score point and nothing else, "
                        f"got {({k: v for k, v in given.items() if v is not None})}", key=needed)
    if isinstance(value, bool):
        raise SpecError(f"expected a metric value, got {value!r}", key="value")
    value = float(value)
    if math.isnan(value):
        return 0.0
    if shape == "nominal":
        below, above = (tolerance, tolerance) if np.isscalar(tolerance) else tuple(tolerance)
        below, above = _finite(below, "the tolerance"), _finite(above, "the tolerance")
        if below <= 0 or above <= 0:
            raise SpecError(f"expected tolerances > 0, got {tolerance!r}", key="tolerance")
        dev = value - target
        frac = 1.0 - (dev / above if dev >= 0 else -dev / below)
    elif shape == "higher":
        floor = _finite(floor, "the floor")
        if not floor < target:
            raise SpecError(f"the floor of a higher-the-better metric must be below its target {target:g}, "
                            f"got {floor:g}", key="floor")
        frac = (value - floor) / (target - floor)
    else:
        ceiling = _finite(ceiling, "the ceiling")
        if not ceiling > target:
            raise SpecError(f"the ceiling of a lower-the-better metric must be above its target {target:g}, "
                            f"got {ceiling:g}", key="ceiling")
        frac = (ceiling - value) / (ceiling - target)
    return float(10.0 * min(1.0, max(0.0, frac)))


def balance_factor(s, c: float = DEFAULT_BALANCE_CONSTANT):
    """Hyperbolic balance factor of figure 11, ``h(s) = (10 + c) / (s + c)``.

    ``h(10) = 1`` and ``h(0) = 1 + 10/c`` (6 for the default ``c = 2``): a low score's
    weight grows so that a brilliant metric cannot buy a bad one.  ``s`` is a score (or
    an array of scores) in [0, 10]; ``c > 0``.
    """
    c = _finite(c, "the balance constant c", key="balance_constant")
    if c <= 0:
        raise SpecError(f"expected a balance constant c > 0, got {c:g}", key="balance_constant")
    s_arr = np.asarray(s, dtype=float)
    if np.any(~np.isfinite(s_arr)) or np.any(s_arr < 0) or np.any(s_arr > 10):
        raise SpecError(f"expected scores in [0, 10], got {s!r}", key="scores")
    out = (10.0 + c) / (s_arr + c)
    return float(out) if out.ndim == 0 else out


def aggregate(scores: Mapping[str, float], weights: Mapping[str, float] | None = None, *,
              balance_constant: float | None = DEFAULT_BALANCE_CONSTANT,
              aggregation: str = "weighted_mean") -> float:
    """Aggregate 0-10 scores into one 0-10 number.

    Each score ``s_i`` gets the weight ``w_i = p_i h(s_i)`` (``p_i`` from ``weights``, 1
    when ``weights`` is None; ``h`` the :func:`balance_factor`, or 1 when
    ``balance_constant`` is None).  ``weighted_mean``: ``sum(w_i s_i) / sum(w_i)``
    (eq. 12 with the balance factor); ``derringer_suich``: the weighted geometric mean
    ``10 prod((s_i / 10)^(w_i / sum w))`` (one zero score gives 0).

    Parameters
    ----------
    scores : mapping
        Name -> score in [0, 10].
    weights : mapping, optional
        Name -> p_i >= 0, same names as ``scores``; not all zero.
    balance_constant : float or None
        c of the balance factor, or None for plain weights.
    aggregation : {"weighted_mean", "derringer_suich"}
    """
    if aggregation not in AGGREGATIONS:
        raise SpecError(f"expected an aggregation in {list(AGGREGATIONS)}, got {aggregation!r}",
                        key="aggregation")
    if not scores:
        raise SpecError("expected at least one score", key="scores")
    names = list(scores)
    if weights is None:
        weights = {n: 1.0 for n in names}
    if set(weights) != set(names):
        missing = sorted(set(names) - set(weights))
        unknown = sorted(set(weights) - set(names))
        raise SpecError(f"weights and scores must name the same metrics; missing weights {missing}, "
                        f"weights without a score {unknown}", key="weights")
    s = np.array([_finite(scores[n], f"the score of {n!r}", key=n) for n in names])
    p = np.array([_finite(weights[n], f"the weight of {n!r}", key=n) for n in names])
    if np.any(s < 0) or np.any(s > 10):
        raise SpecError(f"expected scores in [0, 10], got {dict(scores)}", key="scores")
    if np.any(p < 0) or not np.any(p > 0):
        raise SpecError(f"expected weights >= 0, not all zero, got {dict(weights)}", key="weights")
    h = np.ones_like(s) if balance_constant is None else np.asarray(balance_factor(s, balance_constant))
    w = p * h
    if aggregation == "weighted_mean":
        return float(np.sum(w * s) / np.sum(w))
    used = w > 0
    if np.any(s[used] == 0.0):
        return 0.0
    return float(10.0 * np.exp(np.sum(w[used] * np.log(s[used] / 10.0)) / np.sum(w[used])))


def f_handling(scores: Mapping[str, float], weights: Mapping[str, float] | None = None, *,
               balance_constant: float | None = DEFAULT_BALANCE_CONSTANT,
               aggregation: str = "weighted_mean") -> float:
    """``f(handling)`` of eq. (12): the handling scores aggregated with weights
    ``p_i h(s_i)``; see :func:`aggregate` for the parameters."""
    return aggregate(scores, weights, balance_constant=balance_constant, aggregation=aggregation)


def f_ride(grades: Mapping[str, float], weights: Mapping[str, float] | None = None, *,
           balance_constant: float | None = DEFAULT_BALANCE_CONSTANT,
           aggregation: str = "weighted_mean") -> float:
    """``f(ride)``: the ride grades (0-10) aggregated exactly like the handling scores."""
    return aggregate(grades, weights, balance_constant=balance_constant, aggregation=aggregation)


def f_optimisation(f_ride: float, f_handling: float, p_ride: float = 1.0, p_handling: float = 1.0) -> float:
    """``f(optimisation)`` of eq. (13): ``(p_ride f_ride + p_handling f_handling) /
    (p_ride + p_handling)``, 0-10; weights >= 0, not both zero."""
    fr = _finite(f_ride, "f(ride)")
    fh = _finite(f_handling, "f(handling)")
    pr = _finite(p_ride, "p_ride", key="weights.ride")
    ph = _finite(p_handling, "p_handling", key="weights.handling")
    if pr < 0 or ph < 0 or pr + ph <= 0:
        raise SpecError(f"expected p_ride, p_handling >= 0 and not both zero, got {pr:g}, {ph:g}",
                        key="weights")
    return (pr * fr + ph * fh) / (pr + ph)


def correlation_level(ref: float, model: float) -> float:
    """Correlation level of eq. (11), ``min(ref, model) / max(ref, model)`` (0-1).

    For negative values the magnitudes are compared; values of opposite sign (or one
    zero) correlate 0, and two zeros correlate 1.
    """
    r, m = _finite(ref, "the reference value"), _finite(model, "the model value")
    if r == 0.0 and m == 0.0:
        return 1.0
    if r * m <= 0.0:
        return 0.0
    r, m = abs(r), abs(m)
    return min(r, m) / max(r, m)


# --------------------------------------------------------------------------------------
# targets file
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MetricTarget:
    """Target and normalisation of one handling metric (values in its reporting unit).

    ``tolerance_below``/``tolerance_above`` for ``nominal``, ``floor`` for ``higher``,
    ``ceiling`` for ``lower``; ``weight`` is p_i of eq. (12).
    """

    name: str
    shape: str
    target: float
    weight: float = 1.0
    tolerance_below: float | None = None
    tolerance_above: float | None = None
    floor: float | None = None
    ceiling: float | None = None

    def score(self, value: float) -> float:
        """Score (0-10) of ``value``."""
        if self.shape == "nominal":
            return score(value, "nominal", self.target, tolerance=(self.tolerance_below, self.tolerance_above))
        if self.shape == "higher":
            return score(value, "higher", self.target, floor=self.floor)
        return score(value, "lower", self.target, ceiling=self.ceiling)


@dataclass(frozen=True)
class Targets:
    """Everything of a targets file: per-metric targets, ride-grade weights, the weights
    of eq. (13), the balance constant (None: no balance factor) and the aggregation."""

    name: str
    handling: Mapping[str, MetricTarget]
    ride_weights: Mapping[str, float]
    p_ride: float = 1.0
    p_handling: float = 1.0
    balance_constant: float | None = DEFAULT_BALANCE_CONSTANT
    aggregation: str = "weighted_mean"
    description: str = ""
    source: str = ""
    #: roll gradient model of the handling metrics (``paper`` or ``compliant``)
    roll_gradient_model: str = "compliant"
    #: frequency-response figures (``printed``, ``derived``, ``bicycle`` or ``yaw_roll``)
    frequency_response_model: str = "yaw_roll"
    #: what vehicles the zero points suit (``vehicle_class``, ``mass`` and ``wheelbase``
    #: ranges in kg and m, each None when not said), or None
    applies_to: Mapping | None = None

    @property
    def handling_weights(self) -> dict[str, float]:
        return {k: t.weight for k, t in self.handling.items()}

    def f_handling(self, metrics: Mapping[str, float]) -> float:
        """eq. (12) for a mapping of handling metric values (reporting units)."""
        return f_handling(handling_scores(metrics, self), self.handling_weights,
                          balance_constant=self.balance_constant, aggregation=self.aggregation)

    def f_ride(self, grades: Mapping[str, float]) -> float:
        """``f(ride)`` for a mapping of ride grades (0-10)."""
        return f_ride(grades, self.ride_weights, balance_constant=self.balance_constant,
                      aggregation=self.aggregation)

    def f_optimisation(self, f_ride_value: float, f_handling_value: float) -> float:
        """eq. (13) with this file's ``p_ride`` and ``p_handling``."""
        return f_optimisation(f_ride_value, f_handling_value, self.p_ride, self.p_handling)


def handling_scores(metrics: Mapping[str, float], targets: Targets) -> dict[str, float]:
    """Score each handling metric of ``targets`` (0-10) from ``metrics`` (reporting units;
    extra entries are ignored, a missing one is an error)."""
    missing = [k for k in targets.handling if k not in metrics]
    if missing:
        raise SpecError(f"no value for the handling metric(s) {missing}", key="metrics")
    return {k: t.score(metrics[k]) for k, t in targets.handling.items()}


def load_targets(path: str | os.PathLike | None = None) -> Targets:
    """Read and validate a targets file (``schema: rh-exudyn/targets``, version 1).

    The keys are declared in :mod:`rh_exudyn.files.targets`; unknown or missing keys,
    wrong shapes, non-numeric values and zero-score points on the wrong side of the
    target raise :class:`SpecError` naming the file and the key.  A bare name is a
    bundled file (default: the bundled targets).
    """
    v = read_targets(path)
    handling = {name: MetricTarget(**fields) for name, fields in v.handling.items()}
    return Targets(name=v.name, handling=handling, ride_weights=dict(v.ride_weights), p_ride=v.p_ride,
                   p_handling=v.p_handling, balance_constant=v.balance_constant, aggregation=v.aggregation,
                   description=v.description, source=v.source, roll_gradient_model=v.roll_gradient_model,
                   frequency_response_model=v.frequency_response_model, applies_to=v.applies_to)
