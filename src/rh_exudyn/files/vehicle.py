"""Declaration of the vehicle file (``schema: rh-exudyn/vehicle``) and its reader.

Every key with its dimension, range, default and description; the reader builds the
frozen :class:`~rh_exudyn.files.spec.Vehicle`.  :func:`parameter` gives the declaration
of a scalar vehicle parameter by its spec path (``front.spring.rate``), which is how a
study's factors are checked: the same dimension and the same range as in the file.
"""

from __future__ import annotations

import difflib
import os
import re

from rh_exudyn import units
from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files.bundled import locate
from rh_exudyn.files.schema import (
    At,
    si_unit,
    Decl,
    FileKind,
    ListOf,
    MapOf,
    Obj,
    Quantity,
    Tagged,
    Text,
    header,
    scalar_paths,
)
from rh_exudyn.files.spec import (
    AntiRollBar,
    Axle,
    AxleCompliance,
    Ballast,
    Curve,
    Damper,
    PointMass,
    Spring,
    Steering,
    Stop,
    Table1D,
    Table2D,
    TestConditions,
    Tyre,
    TwistBeam,
    Vehicle,
)
from rh_exudyn.files.yamlfile import describe

SCHEMA_ID = "rh-exudyn/vehicle"
#: tyre tables: inflation pressures (Pa) and vertical loads per tyre (N)
TABLE_PRESSURE = (3e4, 1.5e6)
TABLE_LOAD = (0.0, 5e4)
#: ballast conditions every vehicle file defines
REQUIRED_BALLASTS = ("kerb_2front", "gvm")
#: a ballast name becomes part of file and folder names (``roll_gvm.png``, ``--out DIR/gvm/``):
#: ASCII letters, digits, '_', '-', '.', not starting with '.', at most 64 characters
BALLAST_NAME = r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}"
BALLAST_NAME_TEXT = ("a ballast name of ASCII letters, digits, '_', '-' and '.', not starting with '.', at most 64 "
                     "characters (it names output files)")


# --------------------------------------------------------------------------------------
# tables: a unit per column, then the numbers
# --------------------------------------------------------------------------------------
class UnitName(Decl):
    """The name of a unit of ``dimension`` (a table column's unit)."""

    def __init__(self, dimension: str, description: str = ""):
        self.dimension, self.description = dimension, description

    def read(self, raw, at: At) -> float:
        if not isinstance(raw, str):
            raise at.error(f"expected a string, got {describe(raw)}")
        if raw not in units.UNITS[self.dimension]:
            raise at.error(f"unknown unit {raw!r}; expected one of {units.expected_units(self.dimension)}")
        return units.UNITS[self.dimension][raw]

    def json(self) -> dict:
        return self._doc({"type": "string", "enum": [u for u in units.UNITS[self.dimension] if u]})


_NUMBER_JSON = {"anyOf": [{"type": "number"}, {"type": "string", "pattern": r"^\s*[+-]?(?:\d+\.?\d*|\.\d+)"
                                                                         r"(?:[eE][+-]?\d+)?\s*$"}]}


_PLAIN_NUMBER = re.compile(r"^\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*$")


def _num(raw, at: At) -> float:
    """A table cell: a plain number (a number written as a string is one); the column's
    unit applies, so a unit or ``%`` in the cell is refused."""
    if isinstance(raw, str) and not _PLAIN_NUMBER.match(raw):
        raise at.error(f"expected a plain number (the column's unit applies), got {quote(raw)}")
    return units.parse_quantity(raw, "dimensionless", file=at.file, key=at.path)


def _bounded(at: At, values, lo: float, hi: float, what: str, unit: str) -> None:
    """Refuse a table or curve whose SI values leave [lo, hi] (a physical range)."""
    for i, value in enumerate(values):
        if not lo <= value <= hi:
            raise at.item(i).error(f"expected {what} >= {lo:g} and <= {hi:g} {unit}, got {value:g} {unit} (SI)")


class Points(Decl):
    """``[[x, y], ...]``: at least two pairs of plain numbers (the columns' units apply)."""

    def __init__(self, x_key: str, y_key: str, description: str = ""):
        self.x_key, self.y_key, self.description = x_key, y_key, description

    def read(self, raw, at: At) -> list[tuple[float, float]]:
        if not isinstance(raw, list) or len(raw) < 2:
            raise at.error(f"expected a list of at least two [{self.x_key}, {self.y_key}] pairs, got {describe(raw)}")
        out = []
        for i, p in enumerate(raw):
            if not (isinstance(p, list) and len(p) == 2):
                raise at.item(i).error(f"expected a pair [{self.x_key}, {self.y_key}], got {describe(p)}")
            out.append((_num(p[0], At(at.file, f"{at.path}[{i}][0]")), _num(p[1], At(at.file, f"{at.path}[{i}][1]"))))
        return out

    def json(self) -> dict:
        return self._doc({"type": "array", "minItems": 2,
                          "items": {"type": "array", "minItems": 2, "maxItems": 2, "items": _NUMBER_JSON}})


class NumberList(Decl):
    """A non-empty, strictly increasing list of plain numbers."""

    def __init__(self, description: str = ""):
        self.description = description

    def read(self, raw, at: At) -> list[float]:
        if not isinstance(raw, list) or not raw:
            raise at.error(f"expected a non-empty list of numbers, got {describe(raw)}")
        out = [_num(v, at.item(i)) for i, v in enumerate(raw)]
        for i in range(1, len(out)):
            if out[i] <= out[i - 1]:
                raise at.item(i).error(f"values must be strictly increasing, got {raw[i - 1]!r} then {raw[i]!r}")
        return out

    def json(self) -> dict:
        return self._doc({"type": "array", "minItems": 1, "items": _NUMBER_JSON})


class Rows(Decl):
    """Rows of plain numbers (a 2-D table's values; sizes checked by the table)."""

    def __init__(self, description: str = ""):
        self.description = description

    def read(self, raw, at: At):
        if not isinstance(raw, list):
            raise at.error(f"expected a list of rows, got {describe(raw)}")
        return raw

    def json(self) -> dict:
        return self._doc({"type": "array", "items": {"type": "array", "items": _NUMBER_JSON}})


def _monotonic(at: At, xs, ys, *, start_at_zero: bool, what: str):
    for i in range(1, len(xs)):
        if xs[i] <= xs[i - 1]:
            raise at.child("points").item(i).error(
                f"{what}: x values must be strictly increasing, got {xs[i - 1]:g} then {xs[i]:g} (SI)")
        if ys[i] < ys[i - 1]:
            raise at.child("points").item(i).error(
                f"{what}: force must not decrease with travel/velocity, got {ys[i - 1]:g} N then {ys[i]:g} N")
    if start_at_zero and (xs[0] != 0.0 or ys[0] != 0.0):
        raise at.child("points").item(0).error(
            f"{what}: the first point must be [0, 0], got [{xs[0]:g}, {ys[0]:g}] (SI)")
    if any(y < 0 for y in ys):
        raise at.child("points").error(f"{what}: forces are magnitudes and must be >= 0")


#: largest force of a damper, bumper or rebound-stop curve, N (far beyond any real
#: component; a stiffer "wall" is a simulation failure, not a reading error)
MAX_CURVE_FORCE = 1e10
#: largest x of a curve by its dimension: damper velocity (m/s), stop deflection (m)
MAX_CURVE_X = {"speed": 10.0, "length": 0.5}


def force_curve(x_dim: str, x_key: str, what: str, description: str) -> Obj:
    """A force curve ``{<x_key>: unit, force: unit, points: [[x, F], ...]}`` from (0, 0).

    x up to :data:`MAX_CURVE_X` (10 m/s, 0.5 m), forces up to :data:`MAX_CURVE_FORCE` (1e7 N)."""
    x_unit = "m/s" if x_dim == "speed" else "m"

    def build(v, at):
        xs = [x * v[x_key] for x, _ in v["points"]]
        ys = [y * v["force"] for _, y in v["points"]]
        pts = at.child("points")
        for i, (x, y) in enumerate(zip(xs, ys)):
            _bounded(pts.item(i), [x], 0.0, MAX_CURVE_X[x_dim], f"a {x_key}", x_unit)
            _bounded(pts.item(i), [0.0, y], 0.0, MAX_CURVE_FORCE, "a force", "N")
        _monotonic(at, xs, ys, start_at_zero=True, what=what)
        return Curve(tuple(xs), tuple(ys))

    return Obj({x_key: UnitName(x_dim, f"unit of the {x_key} column"),
                "force": UnitName("force", "unit of the force column"),
                "points": Points(x_key, "force", f"[{x_key}, force] pairs, increasing, starting at [0, 0]; "
                                                 f"{x_key} <= {MAX_CURVE_X[x_dim]:g} {x_unit}, force <= "
                                                 f"{MAX_CURVE_FORCE:g} N")},
               description, build=build, atomic=True)


def _radial_table():
    def build(v, at):
        ps = [p * v["pressure"] for p, _ in v["points"]]
        ks = [k * v["stiffness"] for _, k in v["points"]]
        for i, pressure in enumerate(ps):
            _bounded(at.child("points").item(i), [pressure], *TABLE_PRESSURE, "an inflation pressure", "Pa")
        _monotonic(at, ps, ks, start_at_zero=False, what="tyre radial stiffness table")
        if min(ks) < 2e4 or max(ks) > 1e7:
            raise at.child("points").error(f"expected radial stiffnesses between 20 and 10000 N/mm, got "
                                           f"{min(ks) / 1e3:g} .. {max(ks) / 1e3:g} N/mm")
        return Table1D(tuple(ps), tuple(ks))

    return Obj({"pressure": UnitName("pressure", "unit of the pressure column"),
                "stiffness": UnitName("stiffness", "unit of the stiffness column"),
                "points": Points("pressure", "stiffness", "[pressure, stiffness] pairs, pressure increasing")},
               "radial stiffness over inflation pressure (20 .. 10000 N/mm)", build=build, atomic=True)


def _load_table(value_dim: str, description: str, *, allow_zero: bool = False, hi: float = 1e7) -> Obj:
    """``{pressure: unit, load: unit, value: unit, pressures: [...], loads: [...], values: [[...]]}``

    Pressures 30 kPa .. 1.5 MPa, loads 0 .. 50 kN per tyre, values up to ``hi`` (SI)."""
    unit = si_unit(value_dim)

    def build(v, at):
        pressures = [p * v["pressure"] for p in v["pressures"]]
        loads = [f * v["load"] for f in v["loads"]]
        _bounded(at.child("pressures"), pressures, *TABLE_PRESSURE, "an inflation pressure", "Pa")
        _bounded(at.child("loads"), loads, *TABLE_LOAD, "a vertical load per tyre", "N")
        rows = v["values"]
        if len(rows) != len(pressures):
            raise at.child("values").error(f"expected {len(pressures)} rows (one per pressure), got {describe(rows)}")
        values = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != len(loads):
                raise at.child("values").item(i).error(
                    f"expected {len(loads)} values (one per load), got {describe(row)}")
            vals = [_num(x, At(at.file, f"{at.path}.values[{i}][{j}]")) * v["value"] for j, x in enumerate(row)]
            if min(vals) < 0 or (min(vals) == 0 and not allow_zero):
                raise at.child("values").item(i).error(f"expected values {'>=' if allow_zero else '>'} 0, got {row}")
            _bounded(At(at.file, f"{at.path}.values[{i}]"), vals, 0.0, hi, "a value", unit)
            values.append(tuple(vals))
        return Table2D(tuple(pressures), tuple(loads), tuple(values))

    return Obj({"pressure": UnitName("pressure", "unit of the pressures"),
                "load": UnitName("force", "unit of the vertical loads"),
                "value": UnitName(value_dim, "unit of the values"),
                "pressures": NumberList("inflation pressures (rows), increasing"),
                "loads": NumberList("vertical loads per tyre (columns), increasing"),
                "values": Rows(f"one row per pressure, one value per load ({'>= 0' if allow_zero else '> 0'}, "
                               f"<= {hi:g} {unit})")},
               description, build=build, atomic=True)


# --------------------------------------------------------------------------------------
# components
# --------------------------------------------------------------------------------------
def _position(description: str) -> Obj:
    return Obj({k: Quantity("length", f"{k} in the vehicle frame (ISO 8855: x forward, y left, z up; "
                                      f"origin on the ground below the front axle centre)", lo=-20.0, hi=20.0)
                for k in "xyz"},
               description, build=lambda v, at: (v["x"], v["y"], v["z"]), atomic=True)


def _ir(what: str) -> Quantity:
    return Quantity("dimensionless", f"installation ratio ({what} / wheel travel); physical range 0.2 .. 3",
                    lo=0.2, hi=3.0)


def _stop(what: str) -> Obj:
    return Obj({
        "clearance": Quantity("length", f"{what} clearance at the component, kerb design position", lo=0, hi=0.5),
        "installation_ratio": _ir(what),
        "curve": force_curve("length", "deflection", f"{what} curve",
                             f"{what} force against deflection beyond the clearance"),
    }, what, build=lambda v, at: Stop(**v))


_SPRING = Obj({
    "rate": Quantity("stiffness", "coil spring rate at the spring", lo=1e3, hi=1e7),
    "installation_ratio": _ir("spring"),
}, "coil spring", build=lambda v, at: Spring(**v))

_DAMPER = Obj({
    "rebound": force_curve("speed", "velocity", "damper rebound curve", "rebound force magnitude against "
                                                                       "extension velocity at the damper"),
    "compression": force_curve("speed", "velocity", "damper compression curve",
                               "compression force magnitude against compression velocity at the damper"),
    "installation_ratio": _ir("damper"),
    "scale": Quantity("dimensionless", "multiplies the damper forces (1 = nominal; 0 .. 10)", default=1.0, lo=0,
                      hi=10.0),
}, "damper", build=lambda v, at: Damper(**v))


def _anti_roll_bar(v, at):
    del v["type"]
    return AntiRollBar(**v)


def _twist_beam(v, at):
    del v["type"]
    return TwistBeam(**v)


_ANTI_ROLL = Tagged({
    "bar": Obj({
        "type": Text(choices=("bar",)),
        "diameter": Quantity("length", "bar diameter", lo=0, lo_open=True, hi=0.1),
        "active_length": Quantity("length", "twisting length of the bar", lo=0.01, hi=4.0),
        "lever_arm": Quantity("length", "lever arm of the bar ends", lo=0.01, hi=2.0),
        "shear_modulus": Quantity("pressure", "shear modulus of the bar material (steel: 80 GPa)", lo=1e9,
                                  hi=5e11),
        "installation_ratio": _ir("bar end"),
    }, "torsion anti-roll bar by its geometry", build=_anti_roll_bar),
    "twist_beam": Obj({
        "type": Text(choices=("twist_beam",)),
        "torsional_stiffness": Quantity("torsional_stiffness", "roll stiffness of the twist beam", lo=0, hi=1e7),
        "added_wheel_rate": Quantity("stiffness", "added anti-roll wheel rate (e.g. an integrated bar)",
                                     default=0.0, lo=0, hi=1e7),
    }, "twist-beam axle", build=_twist_beam),
    "none": Obj({"type": Text(choices=("none",))}, "no anti-roll device",
                build=lambda v, at: TwistBeam(torsional_stiffness=0.0, added_wheel_rate=0.0)),
}, "anti-roll device: type bar, twist_beam or none")


def _tyre(v, at):
    try:
        return Tyre(**v)  # Tyre.pressure_problem: the one tyre-pressure range check
    except SpecError as exc:
        raise at.child("pressure").error(exc.detail) from None


_TYRE = Obj({
    "pressure": Quantity("pressure", "inflation pressure (inside every tyre table)", lo=3e4, hi=1.5e6),
    "radial_stiffness": _radial_table(),
    "cornering_stiffness": _load_table("cornering_stiffness", "cornering stiffness per tyre over pressure "
                                                              "(rows) and vertical load (columns)", hi=1e7),
    "aligning_stiffness": _load_table("torsional_stiffness", "aligning-moment stiffness per tyre over pressure "
                                                             "and load (0: a tyre without aligning moment)",
                                      allow_zero=True, hi=1e6),
    "damping": Quantity("damping", "radial damping of the tyre", lo=0, hi=1e5),
    "contact_length": Quantity("length", "contact patch length (enveloping filter)", lo=0, lo_open=True, hi=1.0),
    "free_radius": Quantity("length", "free (unloaded) tyre radius", lo=0.15, hi=0.6),
    "camber_stiffness": Quantity("cornering_stiffness", "camber thrust stiffness per tyre", default=0.0, lo=0,
                                 hi=1e7),
}, "tyre", build=_tyre)

_COMPLIANCE = Obj({
    "roll_steer": Quantity("angle_per_angle", "steer out of the turn per body roll", default=0.0, lo=-1.0,
                           hi=1.0),
    "lateral_force_steer": Quantity("steer_compliance", "steer out of the turn per axle lateral force",
                                    default=0.0, lo=-1e-3, hi=1e-3),
    "roll_camber": Quantity("angle_per_angle", "camber change toward the outside per body roll", default=0.0,
                            lo=-3.0, hi=3.0),
    "aligning_torque_steer": Quantity("steer_torque_compliance", "steer per axle aligning moment "
                                                                 "(suspension only)", default=0.0, lo=0, hi=1e-2),
}, "handling kinematics and compliance of the axle", build=lambda v, at: AxleCompliance(**v),
    default=None)


def _axle(name: str) -> Obj:
    def build(v, at):
        if v["compliance"] is None:
            v["compliance"] = AxleCompliance()
        return Axle(name=name, **v)

    return Obj({
        "track": Quantity("length", "track width", lo=0.3, hi=4.0),
        "roll_centre_height": Quantity("length", "roll centre height above the ground (may be negative)",
                                       lo=-2.0, hi=2.0),
        "unsprung_mass": Quantity("mass", "unsprung mass per corner", lo=1.0, hi=2000.0),
        "spring": _SPRING,
        "damper": _DAMPER,
        "bumper": _stop("jounce bumper"),
        "rebound_stop": _stop("rebound stop"),
        "anti_roll": _ANTI_ROLL,
        "tyre": _TYRE,
        "compliance": _COMPLIANCE,
    }, f"{name} axle (values per corner)", build=build)


def _point_mass():
    return Obj({
        "name": Text("name of the mass", default=None),
        "mass": Quantity("mass", "mass (a person, luggage, a load: up to 5000 kg)", lo=0, lo_open=True, hi=5000.0),
        "x": Quantity("length", "x in the vehicle frame", lo=-20.0, hi=20.0),
        "y": Quantity("length", "y in the vehicle frame", lo=-20.0, hi=20.0),
        "z": Quantity("length", "z above the ground", lo=0, hi=20.0),
    }, "a point mass")


def _ballasts(entries: dict, at: At) -> dict:
    out = {}
    for bname, v in entries.items():
        masses = tuple(PointMass(name=m["name"] if m["name"] is not None else f"mass{i}", mass=m["mass"],
                                 x=m["x"], y=m["y"], z=m["z"]) for i, m in enumerate(v["masses"]))
        out[bname] = Ballast(name=bname, masses=masses, description=v["description"])
    for required in REQUIRED_BALLASTS:
        if required not in out:
            raise at.child(required).error("missing required ballast condition "
                                           "(a vehicle file defines at least 'kerb_2front' and 'gvm')")
    return out


_BALLAST = Obj({
    "description": Text("what the load condition is", default=""),
    "masses": ListOf(_point_mass(), "point masses added to the kerb body", what="point masses (name, mass, x, y, z)"),
}, "a load condition")

_TEST_CONDITIONS = Obj({
    "speed": Quantity("speed", "speed of the frequency responses (1 .. 400 km/h)", default=TestConditions.speed,
                      lo=1 / 3.6, hi=400 / 3.6),
    "radius": Quantity("length", "radius of the constant-radius tests (5 .. 2000 m)",
                       default=TestConditions.radius, lo=5.0, hi=2000.0),
    "lateral_acceleration": Quantity("acceleration", "lateral acceleration of the steady-state metrics "
                                     "(> 0 .. 2 g)", default=TestConditions.lateral_acceleration, lo=0,
                                     lo_open=True, hi=2 * units.G),
}, "handling test conditions", build=lambda v, at: TestConditions(**v), default=None)


def _vehicle(v, at):
    cg = v["cg"]
    if cg[2] <= 0:
        raise at.child("body").child("cg").child("z").error(
            f"expected a CG height > 0 m above the ground, got {cg[2]:g} m")
    if not 0.0 < -cg[0] < v["wheelbase"]:
        raise at.child("body").child("cg").child("x").error(
            f"expected the CG between the axles (x between 0 and {-v['wheelbase']:g} m in the vehicle frame, "
            f"front axle at x = 0, x forward), got {cg[0]:g} m")
    return Vehicle(name=v["name"], sprung_mass=v["sprung_mass"], cg=cg, inertia=v["inertia"],
                   wheelbase=v["wheelbase"], front=v["front"], rear=v["rear"], seat=v["seat"],
                   ballasts=v["ballasts"], steering=v["steering"],
                   test_conditions=v["test_conditions"] or TestConditions(), source=at.file or "")


VEHICLE = Obj({
    **header(SCHEMA_ID),
    "name": Text("vehicle name"),
    "description": Text("one-line description", default=""),
    "body": Obj({
        "sprung_mass": Quantity("mass", "sprung mass (kerb)", lo=50.0, hi=50000.0),
        "cg": _position("sprung mass CG (kerb); x between 0 and -wheelbase, z > 0"),
        "inertia": Obj({k: Quantity("inertia", f"{k} moment of inertia about the CG", lo=1.0, hi=1e6)
                        for k in ("roll", "pitch", "yaw")}, "sprung mass inertia about its CG",
                       build=lambda v, at: (v["roll"], v["pitch"], v["yaw"]), atomic=True),
    }, "sprung body"),
    "geometry": Obj({"wheelbase": Quantity("length", "wheelbase", lo=0.5, hi=10.0)}, "geometry"),
    "axles": Obj({"front": _axle("front"), "rear": _axle("rear")}, "the two axles"),
    "seat": _position("driver's seat on the body: the seat-surface point where ISO 2631-1 measures; z is the "
                      "seat-surface height, which sets the fore-aft / lateral seat acceleration that pitch and "
                      "roll produce about the sprung CG"),
    "ballasts": MapOf(_BALLAST, "named load conditions (at least kerb_2front and gvm)",
                      key_what="a ballast name", build=_ballasts, key_pattern=BALLAST_NAME,
                      key_expected=BALLAST_NAME_TEXT, required_keys=REQUIRED_BALLASTS),
    "steering": Obj({
        "ratio": Quantity("dimensionless", "overall steering ratio (steering-wheel / road-wheel angle)", lo=1,
                          hi=100),
        "column_compliance": Quantity("steer_torque_compliance", "steering column compliance referred to the "
                                      "road wheels", default=0.0, lo=0, hi=1e-2),
    }, "steering system", build=lambda v, at: Steering(**v)),
    "test_conditions": _TEST_CONDITIONS,
}, "a passenger car for rh-exudyn (SI inside; any value may carry a unit)",
    flatten=("body", "geometry", "axles"), title="rh-exudyn vehicle")


def _build_vehicle(v, at):
    flat = {**{k: v[k] for k in ("name", "seat", "ballasts", "steering", "test_conditions")},
            **v["body"], **v["geometry"], **v["axles"]}
    return _vehicle(flat, at)


VEHICLE.build = _build_vehicle
KIND = FileKind("vehicle", SCHEMA_ID, "rh-exudyn vehicle file", VEHICLE)

#: every scalar vehicle parameter a factor may set, by spec path
PARAMETERS: dict[str, Quantity] = scalar_paths(VEHICLE)


def parameter(path: str, *, file: str | None = None, key: str | None = None) -> Quantity:
    """The declaration of the scalar vehicle parameter at spec ``path`` (``front.spring.rate``)."""
    try:
        return PARAMETERS[path]
    except KeyError:
        close = difflib.get_close_matches(path, list(PARAMETERS), n=4, cutoff=0.5)
        hint = f"closest: {', '.join(close)}; " if close else ""
        raise SpecError(f"expected a numeric vehicle parameter path such as 'front.spring.rate' ({hint}"
                        f"'rh-exudyn schema study' lists all {len(PARAMETERS)}), got {quote(path)}", file, key) from None


def load_vehicle(path: str | os.PathLike) -> Vehicle:
    """Read and validate a vehicle file (``schema: rh-exudyn/vehicle``); a bare name is a bundled one."""
    return KIND.read(str(locate(path, "vehicle")))

