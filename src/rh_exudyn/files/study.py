"""Declaration of the study file (``schema: rh-exudyn/study``), its reader and its checks.

A study names a vehicle, targets, a grading and the events (paths relative to the study
file, or bare names of bundled files), the design factors (each a vehicle parameter
by the spec path the vehicle schema declares, ``front.spring.rate``), the noise factor
(two ballasts), the design, the response and the analysis options.

Factor levels go through the vehicle schema's range checks (the same dimension and
range as in the vehicle file), so every design point in [low, high] is a vehicle the
file reader would accept.  :func:`load_study` also reads the files the study names and
refuses, before any simulation: two factors on one parameter, duplicate noise levels,
ballasts the vehicle lacks, a tyre-pressure range outside a tyre table, events that do
not give every grade the grading needs, and bad tolerances.
"""

from __future__ import annotations

import os

from rh_exudyn import units
from rh_exudyn.deprecation import module_attributes
from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files import grading as grading_file
from rh_exudyn.files import scenario as scenario_file
from rh_exudyn.files import targets as targets_file
from rh_exudyn.files import vehicle as vehicle_file
from rh_exudyn.files.bundled import is_bare_name, locate
from rh_exudyn.files.schema import (
    Any_,
    At,
    FileKind,
    Flag,
    Integer,
    ListOf,
    Obj,
    Quantity,
    Text,
    header,
)
from rh_exudyn.files.spec import (
    FACTOR_MODES,
    TOLERANCE_DISTRIBUTIONS,
    Factor,
    Study,
    Tolerance,
    Vehicle,
)

SCHEMA_ID = "rh-exudyn/study"
DESIGN_TYPES = ("fractional_factorial", "full_factorial", "face_centred_composite")
#: the criteria over the noise levels (``optimisation.criterion``)
CRITERIA = ("mean", "worst", "mean-kstd")
HANDLING_MODES = ("analytic", "simulated")
#: most factors a study may have
MAX_FACTORS = 15
#: most centre points per noise level
MAX_CENTRE_POINTS = 100
#: simulations beyond the box, by default and at most (factors with limits only)
DEFAULT_EXCURSION_BUDGET = 200
MAX_EXCURSION_BUDGET = 4096

#: renamed module constants, importable under the old name for one release
__getattr__ = module_attributes(__name__, {"ROBUST": "CRITERIA", "MAX_CENTER_POINTS": "MAX_CENTRE_POINTS"}, globals())

_LEVEL_JSON = {"anyOf": [{"type": "number"}, {"type": "string"}]}


def _display(value, dim: str) -> tuple[str, float]:
    """Display unit and its SI factor from how the file wrote a value."""
    if isinstance(value, str):
        parts = value.strip().split(None, 1)
        if len(parts) == 2 and parts[1] in units.UNITS[dim]:
            return parts[1], units.UNITS[dim][parts[1]]
    return "", 1.0


def _factor(v, at: At) -> Factor:
    q = vehicle_file.parameter(v["parameter"], file=at.file, key=at.child("parameter").path)
    relative = v["mode"] == "relative"
    dim = "dimensionless" if relative else q.dimension
    levels = {}
    for key in ("low", "high"):
        where = at.child(key)
        levels[key] = units.parse_quantity(v[key], dim, file=where.file, key=where.path)
        if not relative:  # the vehicle file's range: every design point is a valid vehicle
            q.check(levels[key], v[key], where)
        elif levels[key] <= -1.0:
            raise where.error(f"expected a relative change > -100 % (the parameter times 1 + value), "
                              f"got {quote(v[key])}")
    if not levels["high"] > levels["low"]:
        raise at.child("high").error(f"expected high > low, got low {quote(v['low'])}, high {quote(v['high'])}")
    limits = _limits(v["limits"], levels, q, dim, relative, at.child("limits"))
    unit, scale = _display(v["low"], dim)
    return Factor(name=v["name"], parameter=v["parameter"], low=levels["low"], high=levels["high"],
                  label=v["label"] if v["label"] is not None else v["name"], unit=unit, display_scale=scale,
                  mode=v["mode"], limit_low=limits[0], limit_high=limits[1])


def _limits(raw, levels: dict, q, dim: str, relative: bool, at: At) -> tuple[float | None, float | None]:
    """(low, high) engineering limits of a factor (SI), each at or beyond the factor's low / high."""
    if raw is None:
        return None, None
    if not isinstance(raw, list) or len(raw) != 2:
        raise at.error(f"expected a list of two values [lowest, highest] (null: the factor's low or high), "
                       f"got {quote(raw)}")
    out = []
    for i, (value, side) in enumerate(zip(raw, ("low", "high"))):
        where = at.item(i)
        if value is None:
            out.append(None)
            continue
        x = units.parse_quantity(value, dim, file=where.file, key=where.path)
        if not relative:
            q.check(x, value, where)
        elif x <= -1.0:
            raise where.error(f"expected a relative change > -100 % (the parameter times 1 + value), "
                              f"got {quote(value)}")
        if (side == "low" and x > levels["low"]) or (side == "high" and x < levels["high"]):
            word = "at or below the factor's low" if side == "low" else "at or above the factor's high"
            raise where.error(f"expected an engineering limit {word} (the limits widen the box), got {quote(value)}")
        out.append(x)
    return out[0], out[1]


class _ParameterPath(Text):
    """A vehicle parameter path; the JSON Schema lists every one (editors complete them)."""

    def json(self) -> dict:
        out = super().json()
        out["enum"] = sorted(vehicle_file.PARAMETERS)
        return out


#: a factor or noise name: a results.csv column and a term of the fitted model
#: (``I`` and ``Intercept`` are terms of the model formula)
NAME_PATTERN = r"(?!(?:I|Intercept)$)[A-Za-z_][A-Za-z0-9_]*"
_NAME_WHAT = ("a name of letters, digits and '_' not starting with a digit, other than 'I' and 'Intercept' "
              "(x1, spring_front)")

_FACTOR = Obj({
    "name": Text("factor name (x1 ...): a column name of results.csv", pattern=NAME_PATTERN,
                 pattern_what=_NAME_WHAT),
    "label": Text("what the factor is, for reports", default=None),
    "parameter": _ParameterPath("vehicle parameter, by its spec path (front.spring.rate ...); its dimension "
                                "and range are the vehicle file's"),
    "mode": Text("set: the level is the parameter's value; relative: the parameter times (1 + level)",
                 default="set", choices=FACTOR_MODES),
    "low": Any_("coded -1: a value in the parameter's dimension (relative: a fraction or %), inside the "
                "vehicle file's range for that parameter", json_schema=_LEVEL_JSON),
    "high": Any_("coded +1 (> low)", json_schema=_LEVEL_JSON),
    "limits": Any_("[lowest, highest]: hard engineering limits, at or beyond low and high, inside the vehicle "
                   "file's range; the study may leave the box up to them when its optimum sits on a bound "
                   "(null for a side: that bound is hard)", default=None,
                   json_schema={"type": "array", "minItems": 2, "maxItems": 2,
                                "items": {"anyOf": [{"type": "number"}, {"type": "string"}, {"type": "null"}]}}),
}, "a two-level design factor", build=_factor)

_TOLERANCE = Obj({
    "factor": Text("name of the factor"),
    "value": Any_("the factor's natural units, or % of its centre value (of the fraction for a relative factor)",
                  json_schema=_LEVEL_JSON),
    "distribution": Text("normal: value is the standard deviation; uniform: value is the half width (+-)",
                         default="normal", choices=TOLERANCE_DISTRIBUTIONS),
}, "manufacturing tolerance of a factor")


def _noise(v, at: At):
    levels = v["levels"]
    if levels[0] == levels[1]:
        raise at.child("levels").error(f"expected two different ballasts (coded -1, +1), got {levels}")
    return v


STUDY = Obj({
    **header(SCHEMA_ID),
    "name": Text("study name"),
    "description": Text("one-line description", default=""),
    "vehicle": Text("vehicle file, relative to this file, or a bundled vehicle's name"),
    "targets": Text("targets file, relative to this file, or a bundled name"),
    "grading": Text("ride grading file, relative to this file, or a bundled name"),
    "events": ListOf(Text("scenario file, relative to this file, or a bundled name"),
                     "the ride events; together they give every grade of the grading", min_items=1,
                     what="scenario files"),
    "factors": ListOf(_FACTOR, "the control factors", min_items=1, max_items=MAX_FACTORS, what="factors"),
    "noise": Obj({
        "name": Text("name of the noise factor (a column name of results.csv)", pattern=NAME_PATTERN,
                     pattern_what=_NAME_WHAT),
        "levels": ListOf(Text("a ballast of the vehicle"), "two ballast names (coded -1, +1)", min_items=2,
                         max_items=2, what="ballast names"),
    }, "the noise factor: two ballast conditions", build=_noise),
    "design": Obj({
        "type": Text("design of the control factors", choices=DESIGN_TYPES),
        "resolution": Integer("resolution of a fractional factorial", default=None, lo=3),
        "generators": Any_("generators of a fractional factorial (e.g. ['G = ABCD', ...])", default=None,
                           json_schema={"type": "array", "items": {"type": "string"}}),
        "centre_points": Integer("centre points per noise level", default=0, lo=0, hi=MAX_CENTRE_POINTS),
        "seed": Integer("run-order randomisation (0: standard order)", default=0, lo=0),
        "augment": Flag("add the axial points when the centre points show curvature", default=True),
    }, "the design", renamed={"center_points": "centre_points"}),
    "response": Text("the response the surface is fitted to (a results.csv column)", default="f_optimisation"),
    "handling": Text("how the handling metrics are obtained", default="analytic", choices=HANDLING_MODES),
    "rsm": Obj({"alpha": Quantity("dimensionless", "backward elimination threshold", default=0.05, lo=0, hi=1,
                                  lo_open=True, hi_open=True)}, "response surface options", default=None),
    "optimisation": Obj({
        "criterion": Text("how the response is combined over the noise levels", default="mean", choices=CRITERIA),
        "k": Quantity("dimensionless", "k of mean-kstd", default=1.0, lo=0),
        "excursion_budget": Integer("most simulations (runs at one noise level) the study spends beyond the "
                                    "box, along the path of steepest ascent and in local designs, when factors "
                                    "declare limits", default=DEFAULT_EXCURSION_BUDGET, lo=0,
                                    hi=MAX_EXCURSION_BUDGET),
    }, "optimisation options", default=None, renamed={"robust": "criterion"}),
    "tolerances": ListOf(_TOLERANCE, "manufacturing tolerances of factors", default=None, what="tolerances"),
}, "a DOE / response-surface study for rh-exudyn", title="rh-exudyn study")

KIND = FileKind("study", SCHEMA_ID, "rh-exudyn study file", STUDY)


def _tolerances(raw: list, factors: tuple[Factor, ...], at: At) -> tuple[Tolerance, ...]:
    by_name = {f.name: f for f in factors}
    out, seen = [], set()
    for i, t in enumerate(raw):
        where = at.item(i)
        f = by_name.get(t["factor"])
        if f is None:
            raise where.child("factor").error(f"expected the name of a factor ({', '.join(by_name)}), "
                                              f"got {quote(t['factor'])}")
        if f.name in seen:
            raise where.child("factor").error(f"a second tolerance for the factor {f.name!r}")
        seen.add(f.name)
        raw_value = t["value"]
        key = where.child("value")
        if isinstance(raw_value, str) and raw_value.strip().endswith("%"):
            fraction = units.parse_quantity(raw_value, "dimensionless", file=key.file, key=key.path)
            value = fraction if f.mode == "relative" else fraction * abs(f.mid)
        else:
            dim = "dimensionless" if f.mode == "relative" else vehicle_file.PARAMETERS[f.parameter].dimension
            value = units.parse_quantity(raw_value, dim, file=key.file, key=key.path)
        what = "standard deviation" if t["distribution"] == "normal" else "half width"
        if value < 0:
            raise key.error(f"expected a {what} >= 0, got {quote(raw_value)}")
        if 2.0 * value > f.high - f.low:
            raise key.error(f"expected a tolerance within the factor's range (+-{what} at most half of "
                            f"{f.display(f.high - f.low):g} {f.unit or 'SI'}), got {quote(raw_value)}")
        out.append(Tolerance(factor=f.name, value=value, distribution=t["distribution"]))
    return tuple(out)


def read_study(path: str | os.PathLike) -> Study:
    """Read and validate the study file alone (its keys and values; no other file read)."""
    path = str(locate(path, "study"))
    v = KIND.read(path)
    at = At(path, "")
    base = os.path.dirname(os.path.abspath(path))

    def rel(p: str, kind: str, key: str) -> str:
        if is_bare_name(p):  # a bundled file by name
            try:
                return str(locate(p, kind))
            except SpecError as exc:
                raise SpecError(exc.detail, path, key) from None
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))

    factors = tuple(v["factors"])
    names: dict[str, int] = {}
    params: dict[str, int] = {}
    for i, f in enumerate(factors):
        where = at.child("factors").item(i)
        if f.name in names:
            raise where.child("name").error(f"factor names must be unique; {f.name!r} is also factors[{names[f.name]}]")
        if f.parameter in params:
            raise where.child("parameter").error(f"a second factor on {f.parameter!r} (factors[{params[f.parameter]}] "
                                                 f"sets it already)")
        names[f.name], params[f.parameter] = i, i
    noise = v["noise"]
    if noise["name"] in names:
        raise at.child("noise").child("name").error(f"expected a name that is not a factor's, got {noise['name']!r}")
    design = v["design"]
    rsm = v["rsm"] or {"alpha": 0.05}
    opt = v["optimisation"] or {"criterion": "mean", "k": 1.0, "excursion_budget": DEFAULT_EXCURSION_BUDGET}
    tolerances = _tolerances(v["tolerances"] or [], factors, at.child("tolerances"))
    return Study(name=v["name"], path=path, vehicle_path=rel(v["vehicle"], "vehicle", "vehicle"),
                 targets_path=rel(v["targets"], "targets", "targets"),
                 grading_path=rel(v["grading"], "grading", "grading"),
                 event_paths=tuple(rel(e, "scenario", f"events[{i}]") for i, e in enumerate(v["events"])), factors=factors,
                 noise_name=noise["name"], noise_levels=tuple(noise["levels"]), design_type=design["type"],
                 resolution=design["resolution"], generators=design["generators"],
                 centre_points=design["centre_points"], seed=design["seed"], augment=design["augment"],
                 response=v["response"], alpha=rsm["alpha"], criterion=opt["criterion"], k=opt["k"],
                 handling=v["handling"], tolerances=tolerances, description=v["description"],
                 excursion_budget=opt["excursion_budget"])


def check_factor_levels(study: Study, vehicle: Vehicle) -> None:
    """Every factor level is a value the vehicle accepts: relative levels through the
    vehicle schema's range, tyre pressures through the tyre tables (both ends of the
    range; every design point lies between them)."""
    for i, f in enumerate(study.factors):
        where = At(study.path, f"factors[{i}]")
        q = vehicle_file.PARAMETERS[f.parameter]
        nominal = _get(vehicle, f.parameter)
        ends = [("low", f.low), ("high", f.high)]
        ends += [(f"limits[{i}]", lim) for i, lim in enumerate((f.limit_low, f.limit_high)) if lim is not None]
        for key, level in ends:
            value = nominal * (1.0 + level) if f.mode == "relative" else level
            if f.mode == "relative" and not q.allows(value):
                raise where.child(key).error(f"{f.parameter} = {nominal:g} x (1 + {level:g}) = {value:g} (SI); "
                                             f"expected {q.range_text()}")
            if f.parameter.endswith("tyre.pressure"):
                tyre = _get(vehicle, f.parameter.rsplit(".", 1)[0])
                problem = tyre.pressure_problem(value)
                if problem:
                    raise where.child(key).error(problem)


def _get(obj, path: str):
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def check_inputs(study: Study) -> None:
    """Read every file the study names and refuse what would make runs fail or mislead."""
    vehicle = vehicle_file.load_vehicle(study.vehicle_path)
    targets_file.read_targets(study.targets_path)
    grading = grading_file.read_grading(study.grading_path)
    events = [scenario_file.load_scenario(p) for p in study.event_paths]
    for i, level in enumerate(study.noise_levels):
        if level not in vehicle.ballasts:
            raise SpecError(f"unknown ballast {level!r}; the vehicle has {sorted(vehicle.ballasts)}", study.path,
                            "noise.levels")
    check_factor_levels(study, vehicle)  # static equilibrium at every noise level: rh_exudyn.study.context
    grading_file.check_events(grading, events, study.path, "events")


def load_study(path: str | os.PathLike) -> Study:
    """Read and validate a study file and the files it names (no simulation)."""
    study = read_study(path)
    check_inputs(study)
    return study
