"""Declaration of the handling targets file (``schema: rh-exudyn/targets``) and its reader.

Targets, zero-score points and weights of the scored handling metrics (plain numbers in
the unit each metric's name carries: the paper's five, with either form of the steering
sensitivity, and optionally any of :data:`SCORABLE_METRICS`), the ride-grade weights,
the weights of eq. (13), the balance constant and the aggregation, which handling models
produce the metrics, and optionally what vehicles the file is for (``applies_to``).  The
reader returns the validated values (:class:`TargetsValues`);
:func:`rh_exudyn.metrics.scoring.load_targets` builds the library's ``Targets``.
"""

from __future__ import annotations

from dataclasses import dataclass

from types import MappingProxyType

from rh_exudyn.files.bundled import DEFAULT_TARGETS, locate
from rh_exudyn.files.schema import At, FileKind, ListOf, MapOf, Number, Obj, Text, header
from rh_exudyn.files.spec import HANDLING_METRICS, RIDE_METRICS

SCHEMA_ID = "rh-exudyn/targets"
#: largest weight (eq. 12, 13 and the ride grades): weights are relative, 0 .. 1000
MAX_WEIGHT = 1000.0
#: largest magnitude of a target, tolerance, floor or ceiling (in the metric's unit)
MAX_METRIC_VALUE = 1e6
SHAPES = ("nominal", "higher", "lower")
AGGREGATIONS = ("weighted_mean", "derringer_suich")
DEFAULT_BALANCE_CONSTANT = 2.0
ROLL_GRADIENT_MODELS = ("paper", "compliant")
FREQUENCY_RESPONSE_MODELS = ("printed", "derived", "bicycle", "yaw_roll")

#: every handling metric a targets file may score, with its reporting unit: the paper's
#: five (eq. 12), the constant-speed steering sensitivity (the bundled file scores it in
#: place of the constant-radius form, whose 1 / K has a pole at neutral steer), the null
#: gain and the ISO 7401 transient metrics (step steer, and the sweep's yaw rate and
#: phases; docs/handling.md)
SCORABLE_METRICS = MappingProxyType({
    "roll_gradient_deg_per_g": HANDLING_METRICS["roll_gradient_deg_per_g"],
    "understeer_gradient_deg_per_g": HANDLING_METRICS["understeer_gradient_deg_per_g"],
    "steering_sensitivity_g_per_100deg": HANDLING_METRICS["steering_sensitivity_g_per_100deg"],
    "steering_sensitivity_constant_speed_g_per_100deg": "g/100 deg SWA",
    "roll_peak_ratio": HANDLING_METRICS["roll_peak_ratio"],
    "lateral_accel_bandwidth_hz": HANDLING_METRICS["lateral_accel_bandwidth_hz"],
    "null_gain_frequency_hz": "Hz",
    "yaw_rate_response_time_s": "s",
    "yaw_rate_peak_response_time_s": "s",
    "yaw_rate_overshoot_percent": "%",
    "lateral_accel_response_time_s": "s",
    "yaw_rate_gain_1hz": "-",
    "yaw_rate_phase_1hz_deg": "deg",
    "lateral_accel_phase_1hz_deg": "deg",
    "yaw_rate_bandwidth_hz": "Hz",
})
#: the paper's five metrics each need a target (weight 0 leaves one out); the steering
#: sensitivity in either form
REQUIRED_METRICS = (
    ("roll_gradient_deg_per_g",),
    ("understeer_gradient_deg_per_g",),
    ("steering_sensitivity_constant_speed_g_per_100deg", "steering_sensitivity_g_per_100deg"),
    ("roll_peak_ratio",),
    ("lateral_accel_bandwidth_hz",),
)
VEHICLE_CLASSES = ("a_segment", "b_segment", "c_segment", "d_segment", "e_segment", "suv", "mpv", "sports",
                   "light_commercial")


@dataclass(frozen=True)
class TargetsValues:
    """A validated targets file (``handling``: metric -> dict of MetricTarget fields)."""

    name: str
    handling: dict
    ride_weights: dict
    p_ride: float
    p_handling: float
    balance_constant: float | None
    aggregation: str
    roll_gradient_model: str
    frequency_response_model: str
    description: str = ""
    source: str = ""
    #: ``{"vehicle_class": str or None, "mass": (lo, hi) kg or None, "wheelbase": (lo, hi) m
    #: or None}``, or None when the file does not say what it is for
    applies_to: dict | None = None


def _metric(name: str) -> Obj:
    unit = SCORABLE_METRICS[name]

    def build(v, at):
        shape, target = v["shape"], v["target"]
        out = {"name": name, "shape": shape, "target": target, "weight": v["weight"]}
        allowed = {"nominal": ("tolerance", "tolerance_below", "tolerance_above"), "higher": ("floor",),
                   "lower": ("ceiling",)}[shape]
        if shape == "nominal":
            has_sym = v["tolerance"] is not None
            has_pair = v["tolerance_below"] is not None or v["tolerance_above"] is not None
            if has_sym == has_pair or (has_pair and None in (v["tolerance_below"], v["tolerance_above"])):
                raise at.child("tolerance").error(
                    "a nominal-the-better metric needs either 'tolerance' (symmetric) or both 'tolerance_below' "
                    "and 'tolerance_above' (zero score at target - below and target + above)")
            below, above = (v["tolerance"], v["tolerance"]) if has_sym else (v["tolerance_below"],
                                                                             v["tolerance_above"])
            out.update(tolerance_below=below, tolerance_above=above)
        elif shape == "higher":
            if v["floor"] is None:
                raise at.child("floor").error("missing required key")
            if not v["floor"] < target:
                raise at.child("floor").error(f"the zero-score floor of a higher-the-better metric must be below "
                                              f"its target {target:g} {unit}, got {v['floor']:g}")
            out["floor"] = v["floor"]
        else:
            if v["ceiling"] is None:
                raise at.child("ceiling").error("missing required key")
            if not v["ceiling"] > target:
                raise at.child("ceiling").error(f"the zero-score ceiling of a lower-the-better metric must be "
                                                f"above its target {target:g} {unit}, got {v['ceiling']:g}")
            out["ceiling"] = v["ceiling"]
        for key in ("tolerance", "tolerance_below", "tolerance_above", "floor", "ceiling"):
            if v[key] is not None and key not in allowed:
                raise at.child(key).error(f"unknown key for a {shape!r} metric; expected one of "
                                          f"{sorted(('shape', 'target', 'weight') + allowed)}")
        return out

    return Obj({
        "shape": Text("normalisation: nominal (10 at the target), higher or lower the better", choices=SHAPES),
        "target": Number("where the score reaches 10", unit=unit, lo=-MAX_METRIC_VALUE, hi=MAX_METRIC_VALUE),
        "weight": Number("p_i of eq. (12) (0 .. 1000)", default=1.0, nonnegative=True, hi=MAX_WEIGHT),
        "tolerance": Number("nominal: symmetric zero-score distance from the target", unit=unit, default=None,
                            positive=True, hi=MAX_METRIC_VALUE),
        "tolerance_below": Number("nominal: zero score at target - tolerance_below", unit=unit, default=None,
                                  positive=True, hi=MAX_METRIC_VALUE),
        "tolerance_above": Number("nominal: zero score at target + tolerance_above", unit=unit, default=None,
                                  positive=True, hi=MAX_METRIC_VALUE),
        "floor": Number("higher: zero score at or below floor", unit=unit, default=None, lo=-MAX_METRIC_VALUE,
                        hi=MAX_METRIC_VALUE),
        "ceiling": Number("lower: zero score at or above ceiling", unit=unit, default=None, lo=-MAX_METRIC_VALUE,
                          hi=MAX_METRIC_VALUE),
    }, f"target of {name} [{unit}]", build=build, default=None)


def _handling(v, at):
    v = {k: t for k, t in v.items() if t is not None}
    if not any(t["weight"] > 0 for t in v.values()):
        raise at.error("every handling weight is zero; at least one must be > 0")
    return v


class _AllMetrics(Obj):
    """The handling section: each of the paper's five metrics needs a target (the steering
    sensitivity in either form; the message names the rule); the others are optional."""

    def read(self, raw, at: At):
        if isinstance(raw, dict):
            for slot in REQUIRED_METRICS:
                if not any(m in raw for m in slot):
                    either = " or ".join(repr(m) for m in slot)
                    raise at.child(slot[0]).error(
                        f"missing handling metric (the paper's five each need a target: {either}; set weight: 0 "
                        f"to leave one out)")
        return super().read(raw, at)


def _range(what: str, unit: str, hi: float) -> ListOf:
    return ListOf(Number(f"{what} [{unit}]", unit=unit, positive=True, hi=hi),
                  f"[lowest, highest] {what} the zero points suit [{unit}]", min_items=2, max_items=2,
                  default=None, what=f"two {what}s [{unit}]")


def _applies_to(v, at):
    for key in ("mass", "wheelbase"):
        if v[key] is not None and not v[key][0] < v[key][1]:
            raise at.child(key).error(f"expected [lowest, highest] with lowest < highest, got {v[key]}")
    if all(v[k] is None for k in v):
        raise at.error("expected at least one of 'vehicle_class', 'mass', 'wheelbase'")
    return {"vehicle_class": v["vehicle_class"], "mass": None if v["mass"] is None else tuple(v["mass"]),
            "wheelbase": None if v["wheelbase"] is None else tuple(v["wheelbase"])}


APPLIES_TO = Obj({
    "vehicle_class": Text("class of vehicle the zero points were chosen for", default=None, choices=VEHICLE_CLASSES),
    "mass": _range("vehicle mass (kerb to GVM)", "kg", 1e5),
    "wheelbase": _range("wheelbase", "m", 20.0),
}, "what vehicles the targets are for: a vehicle outside gets a warning that the zero points may not suit it",
    build=_applies_to, default=None)


def _ride_weights(v, at):
    for grade in RIDE_METRICS:
        if grade not in v:
            raise at.child(grade).error(f"missing ride grade weight (every one of {list(RIDE_METRICS)} needs a "
                                        f"weight; set 0 to leave one out)")
    if not any(w > 0 for w in v.values()):
        raise at.error("expected at least one ride grade with a weight > 0")
    return v


def _weights(v, at):
    if v["ride"] + v["handling"] <= 0:
        raise at.error("expected p_ride + p_handling > 0, got both zero")
    return v


TARGETS = Obj({
    **header(SCHEMA_ID),
    "name": Text("name of the targets"),
    "description": Text("one-line description", default=""),
    "aggregation": Text("how scores aggregate: weighted mean (eq. 12) or weighted geometric mean",
                        default="weighted_mean", choices=AGGREGATIONS),
    "balance_constant": Number("c of the balance factor h(s) = (10 + c)/(s + c); null: no balance factor",
                               default=DEFAULT_BALANCE_CONSTANT, positive=True, nullable=True, hi=MAX_METRIC_VALUE),
    "weights": Obj({"ride": Number("p_ride of eq. (13) (0 .. 1000)", nonnegative=True, hi=MAX_WEIGHT),
                    "handling": Number("p_handling of eq. (13) (0 .. 1000)", nonnegative=True, hi=MAX_WEIGHT)},
                   "weights of f(ride) and f(handling) in f(optimisation)", build=_weights),
    "applies_to": APPLIES_TO,
    "handling": _AllMetrics({m: _metric(m) for m in SCORABLE_METRICS}, "targets of the handling metrics",
                            build=_handling),
    "ride_weights": MapOf(Number("weight of the ride grade (0 .. 1000)", nonnegative=True, hi=MAX_WEIGHT), "weights of f(ride) over the ride "
                          "grades", keys=RIDE_METRICS, key_what="a ride grade name", build=_ride_weights, required_keys=RIDE_METRICS,
                          unknown=f"unknown ride grade; expected one of {list(RIDE_METRICS)}"),
    "roll_gradient_model": Text("roll gradient model of the handling metrics: paper (rigid, eq. 4) or "
                                "compliant (default: tyre compliance and gravity, chosen by the correlation "
                                "with the multibody model)", default="compliant", choices=ROLL_GRADIENT_MODELS),
    "frequency_response_model": Text("frequency-response figures: printed (the paper's), derived, bicycle or "
                                     "yaw_roll (default, chosen by the correlation with the multibody model)",
                                     default="yaw_roll", choices=FREQUENCY_RESPONSE_MODELS),
}, "handling targets and scoring for rh-exudyn", title="rh-exudyn targets",
    build=lambda v, at: TargetsValues(
        name=v["name"], handling=v["handling"], ride_weights=v["ride_weights"], p_ride=v["weights"]["ride"],
        p_handling=v["weights"]["handling"], balance_constant=v["balance_constant"], aggregation=v["aggregation"],
        roll_gradient_model=v["roll_gradient_model"], frequency_response_model=v["frequency_response_model"],
        description=v["description"], source=at.file or "", applies_to=v["applies_to"]))

KIND = FileKind("targets", SCHEMA_ID, "rh-exudyn targets file", TARGETS)


def read_targets(path=None) -> TargetsValues:
    """Read and validate a targets file; a bare name is a bundled one (default: the bundled targets)."""
    return KIND.read(str(locate(path or DEFAULT_TARGETS, "targets")))
