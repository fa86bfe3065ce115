"""The only YAML reader of the package: strict keys, units, ``file: key`` in every error.

Every file starts with a ``schema`` and a ``version`` header.  Unknown keys, missing
keys, wrong types, non-finite numbers, out-of-range values and non-monotonic curves
raise :class:`~rh_exudyn.errors.SpecError` naming the file, the key path, the
expectation and the value found.  Only the safe loader is used (duplicate keys refused).
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from rh_exudyn import units
from rh_exudyn.errors import SpecError
from rh_exudyn.files.bundled import locate
from rh_exudyn.files.spec import (
    RIDE_METRICS,
    AntiRollBar,
    Axle,
    AxleCompliance,
    Ballast,
    Curve,
    Damper,
    PointMass,
    Scenario,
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

VEHICLE_SCHEMA = "rh-exudyn/vehicle"
SCENARIO_SCHEMA = "rh-exudyn/scenario"
SUPPORTED_VERSION = 1

_MISSING = object()


# --------------------------------------------------------------------------------------
# generic strict reader
# --------------------------------------------------------------------------------------
class Node:
    """A mapping read from a file, remembering its file and key path.

    Every access is recorded; :meth:`done` raises on keys that were never read.
    """

    def __init__(self, data, file: str, path: str = ""):
        if not isinstance(data, dict):
            raise SpecError(f"expected a mapping, got {_describe(data)}", file, path or "<top>")
        self.data = data
        self.file = file
        self.path = path
        self._used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def error(self, name: str | None, message: str) -> SpecError:
        return SpecError(message, self.file, self.key(name) if name else (self.path or None))

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default=_MISSING):
        """The raw value under ``name`` (a missing required key is an error)."""
        self._used.add(name)
        if name not in self.data or self.data[name] is None and default is not _MISSING:
            if default is _MISSING:
                raise self.error(name, "missing required key")
            return default
        return self.data[name]

    def node(self, name: str) -> "Node":
        return Node(self.raw(name), self.file, self.key(name))

    def optional_node(self, name: str) -> "Node | None":
        value = self.raw(name, None)
        return None if value is None else Node(value, self.file, self.key(name))

    def quantity(self, name: str, dimension: str, *, default=_MISSING, lo=None, hi=None,
                 lo_open=False, hi_open=False) -> float:
        """A number in SI (a plain number, or a string with a unit of ``dimension``)."""
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return float(value) if value is not None else None
        number = units.parse_quantity(value, dimension, file=self.file, key=self.key(name))
        _check_range(number, value, lo, hi, lo_open, hi_open, self.file, self.key(name), dimension)
        return number

    def integer(self, name: str, *, default=_MISSING, lo=None) -> int:
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        if isinstance(value, str):
            try:
                value = int(value.strip())
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f"expected an integer, got {_describe(value)}")
        if lo is not None and value < lo:
            raise self.error(name, f"expected an integer >= {lo}, got {value}")
        return value

    def string(self, name: str, *, default=_MISSING, choices=None) -> str:
        value = self.raw(name, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, str):
            raise self.error(name, f"expected a string, got {_describe(value)}")
        if choices is not None and value not in choices:
            raise self.error(name, f"expected one of {list(choices)}, got {value!r}")
        return value

    def boolean(self, name: str, *, default=_MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"expected true or false, got {_describe(value)}")
        return value

    def done(self) -> None:
        """Raise on keys that were never read (typos, unsupported options)."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            known = sorted(self._used)
            raise self.error(str(unknown[0]), f"unknown key; expected one of {known}")


def _describe(value) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if value is None:
        return "nothing (null)"
    return f"{type(value).__name__} {value!r}"


def _check_range(number, value, lo, hi, lo_open, hi_open, file, key, dimension):
    bad = False
    if lo is not None and (number < lo or (lo_open and number == lo)):
        bad = True
    if hi is not None and (number > hi or (hi_open and number == hi)):
        bad = True
    if bad:
        parts = []
        if lo is not None:
            parts.append(f"{'>' if lo_open else '>='} {lo:g}")
        if hi is not None:
            parts.append(f"{'<' if hi_open else '<='} {hi:g}")
        si = _si_unit(dimension)
        hint = ""
        if si and number > 0 and (isinstance(value, (int, float)) or (isinstance(value, str) and not value.strip(
                "0123456789.eE+- "))):
            hint = f" (a number without a unit is read as {si}; write e.g. '{value} {units._example(dimension)}')"
        raise SpecError(f"expected a value {' and '.join(parts)}{(' ' + si) if si else ''}, got {value!r}{hint}",
                        file, key)


def _si_unit(dimension: str) -> str:
    for unit, factor in units.UNITS[dimension].items():
        if factor == 1.0 and unit not in ("", "-"):
            return unit
    return ""


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (the last one would silently win)."""


def _mapping_no_duplicates(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            mark = key_node.start_mark
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {mark.line + 1})", mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates)


def load_yaml(path: str | os.PathLike) -> dict:
    """Read a YAML file with the safe loader (errors name the file and the line)."""
    path = Path(path)
    if not path.is_file():
        raise SpecError("file not found" if not path.exists() else "not a file", str(path))
    try:
        with open(path, encoding="utf-8") as fh:
            loader = _StrictLoader(fh)  # yaml.safe_load's loader, refusing duplicate keys
            try:
                data = loader.get_single_data()
            finally:
                loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(f"not valid YAML{where}: {problem}", str(path)) from None
    except UnicodeDecodeError:
        raise SpecError("not a UTF-8 text file", str(path)) from None
    if not isinstance(data, dict):
        raise SpecError(f"expected a mapping at the top level, got {_describe(data)}", str(path))
    return data


def _header(node: Node, schema: str) -> None:
    found = node.raw("schema")
    if found != schema:
        raise node.error("schema", f"expected {schema!r}, got {found!r}")
    version = node.raw("version")
    if isinstance(version, bool) or version != SUPPORTED_VERSION:  # True == 1 in Python
        raise node.error("version", f"expected {SUPPORTED_VERSION} (the version this tool reads), got {version!r}")


def read_table_points(node: Node, name: str, x_dim: str, y_dim: str, *, x_key="x", y_key="y"):
    """Read ``{<x_key>: unit, <y_key>: unit, points: [[x, y], ...]}`` into SI lists."""
    sub = node.node(name)
    x_unit = sub.string(x_key)
    y_unit = sub.string(y_key)
    for key, unit, dim in ((x_key, x_unit, x_dim), (y_key, y_unit, y_dim)):
        if unit not in units.UNITS[dim]:
            raise sub.error(key, f"unknown unit {unit!r}; expected one of {units.expected_units(dim)}")
    fx = units.UNITS[x_dim][x_unit]
    fy = units.UNITS[y_dim][y_unit]
    points = sub.raw("points")
    if not isinstance(points, list) or len(points) < 2:
        raise sub.error("points", f"expected a list of at least two [{x_key}, {y_key}] pairs, got {_describe(points)}")
    xs, ys = [], []
    for i, p in enumerate(points):
        if not (isinstance(p, list) and len(p) == 2):
            raise sub.error(f"points[{i}]", f"expected a pair [{x_key}, {y_key}], got {_describe(p)}")
        vals = []
        for j, v in enumerate(p):
            vals.append(units.parse_quantity(v, "dimensionless", file=sub.file, key=sub.key(f"points[{i}][{j}]")))
        xs.append(vals[0] * fx)
        ys.append(vals[1] * fy)
    sub.done()
    return sub, xs, ys


def _monotonic(sub: Node, xs, ys, *, start_at_zero: bool, what: str, increasing_y: bool = True):
    for i in range(1, len(xs)):
        if xs[i] <= xs[i - 1]:
            raise sub.error(f"points[{i}]", f"{what}: x values must be strictly increasing, got "
                            f"{xs[i - 1]:g} then {xs[i]:g} (SI)")
        if increasing_y and ys[i] < ys[i - 1]:
            raise sub.error(f"points[{i}]", f"{what}: force must not decrease with travel/velocity, got "
                            f"{ys[i - 1]:g} N then {ys[i]:g} N")
    if start_at_zero and (xs[0] != 0.0 or ys[0] != 0.0):
        raise sub.error("points[0]", f"{what}: the first point must be [0, 0], got [{xs[0]:g}, {ys[0]:g}] (SI)")
    if any(y < 0 for y in ys):
        raise sub.error("points", f"{what}: forces are magnitudes and must be >= 0")


def _curve(node: Node, name: str, x_dim: str, x_key: str, what: str) -> Curve:
    sub, xs, ys = read_table_points(node, name, x_dim, "force", x_key=x_key, y_key="force")
    _monotonic(sub, xs, ys, start_at_zero=True, what=what)
    return Curve(tuple(xs), tuple(ys))


# --------------------------------------------------------------------------------------
# vehicle
# --------------------------------------------------------------------------------------
def load_vehicle(path: str | os.PathLike) -> Vehicle:
    """Read and validate a vehicle file (``schema: rh-exudyn/vehicle``); a bare name is a bundled one."""
    path = str(locate(path, "vehicle"))
    top = Node(load_yaml(path), path)
    _header(top, VEHICLE_SCHEMA)
    name = top.string("name")
    top.raw("description", "")

    body = top.node("body")
    sprung_mass = body.quantity("sprung_mass", "mass", lo=50.0, hi=50000.0)
    cg = _position(body, "cg")
    if cg[2] <= 0:
        raise body.error("cg.z", f"expected a CG height > 0 m above the ground, got {cg[2]:g} m")
    inertia_node = body.node("inertia")
    inertia = tuple(inertia_node.quantity(k, "inertia", lo=0, lo_open=True) for k in ("roll", "pitch", "yaw"))
    inertia_node.done()
    body.done()

    geo = top.node("geometry")
    wheelbase = geo.quantity("wheelbase", "length", lo=0.5, hi=10.0)
    geo.done()
    if not 0.0 < -cg[0] < wheelbase:
        raise body.error("cg.x", f"expected the CG between the axles (x between 0 and {-wheelbase:g} m in the "
                         f"vehicle frame, front axle at x = 0, x forward), got {cg[0]:g} m")

    axles = top.node("axles")
    front = _axle(axles.node("front"), "front")
    rear = _axle(axles.node("rear"), "rear")
    axles.done()

    seat = _position(top, "seat")

    ballast_node = top.node("ballasts")
    ballasts = {}
    for bname in ballast_node.data:
        ballasts[bname] = _ballast(ballast_node.node(bname), bname)
    ballast_node.done()
    for required in ("kerb_2front", "gvm"):
        if required not in ballasts:
            raise ballast_node.error(required, "missing required ballast condition "
                                     "(a vehicle file defines at least 'kerb_2front' and 'gvm')")

    st = top.node("steering")
    steering = Steering(
        ratio=st.quantity("ratio", "dimensionless", lo=1, lo_open=False),
        column_compliance=st.quantity("column_compliance", "steer_torque_compliance", default=0.0, lo=0),
    )
    st.done()

    tc = top.optional_node("test_conditions")
    if tc is None:
        test_conditions = TestConditions()
    else:
        d = TestConditions()
        test_conditions = TestConditions(
            speed=tc.quantity("speed", "speed", default=d.speed, lo=0, lo_open=True),
            radius=tc.quantity("radius", "length", default=d.radius, lo=0, lo_open=True),
            lateral_acceleration=tc.quantity("lateral_acceleration", "acceleration",
                                             default=d.lateral_acceleration, lo=0, lo_open=True),
        )
        tc.done()
    top.done()
    return Vehicle(name=name, sprung_mass=sprung_mass, cg=cg, inertia=inertia, wheelbase=wheelbase,
                   front=front, rear=rear, seat=seat, ballasts=ballasts, steering=steering,
                   test_conditions=test_conditions, source=path)


def _position(node: Node, name: str) -> tuple[float, float, float]:
    sub = node.node(name)
    out = tuple(sub.quantity(k, "length") for k in ("x", "y", "z"))
    sub.done()
    return out


def _axle(node: Node, name: str) -> Axle:
    track = node.quantity("track", "length", lo=0.3, hi=4.0)
    rch = node.quantity("roll_centre_height", "length")
    unsprung = node.quantity("unsprung_mass", "mass", lo=1.0, hi=2000.0)

    sp = node.node("spring")
    spring = Spring(rate=sp.quantity("rate", "stiffness", lo=1e3, hi=1e7),
                    installation_ratio=sp.quantity("installation_ratio", "dimensionless", lo=0, lo_open=True))
    sp.done()

    dn = node.node("damper")
    damper = Damper(
        rebound=_curve(dn, "rebound", "speed", "velocity", "damper rebound curve"),
        compression=_curve(dn, "compression", "speed", "velocity", "damper compression curve"),
        installation_ratio=dn.quantity("installation_ratio", "dimensionless", lo=0, lo_open=True),
        scale=dn.quantity("scale", "dimensionless", default=1.0, lo=0),
    )
    dn.done()

    bumper = _stop(node.node("bumper"), "jounce bumper")
    rebound = _stop(node.node("rebound_stop"), "rebound stop")

    ar = node.node("anti_roll")
    kind = ar.string("type", choices=("bar", "twist_beam", "none"))
    if kind == "bar":
        anti_roll = AntiRollBar(
            diameter=ar.quantity("diameter", "length", lo=0, lo_open=True),
            active_length=ar.quantity("active_length", "length", lo=0, lo_open=True),
            lever_arm=ar.quantity("lever_arm", "length", lo=0, lo_open=True),
            shear_modulus=ar.quantity("shear_modulus", "pressure", lo=0, lo_open=True),
            installation_ratio=ar.quantity("installation_ratio", "dimensionless", lo=0, lo_open=True),
        )
    elif kind == "twist_beam":
        anti_roll = TwistBeam(
            torsional_stiffness=ar.quantity("torsional_stiffness", "torsional_stiffness", lo=0),
            added_wheel_rate=ar.quantity("added_wheel_rate", "stiffness", default=0.0, lo=0),
        )
    else:
        anti_roll = TwistBeam(torsional_stiffness=0.0, added_wheel_rate=0.0)
    ar.done()

    tyre = _tyre(node.node("tyre"))

    cn = node.optional_node("compliance")
    if cn is None:
        compliance = AxleCompliance()
    else:
        compliance = AxleCompliance(
            roll_steer=cn.quantity("roll_steer", "angle_per_angle", default=0.0),
            lateral_force_steer=cn.quantity("lateral_force_steer", "steer_compliance", default=0.0),
            roll_camber=cn.quantity("roll_camber", "angle_per_angle", default=0.0),
            aligning_torque_steer=cn.quantity("aligning_torque_steer", "steer_torque_compliance", default=0.0, lo=0),
        )
        cn.done()
    node.done()
    return Axle(name=name, track=track, roll_centre_height=rch, unsprung_mass=unsprung, spring=spring,
                damper=damper, bumper=bumper, rebound_stop=rebound, anti_roll=anti_roll, tyre=tyre,
                compliance=compliance)


def _stop(node: Node, what: str) -> Stop:
    stop = Stop(
        clearance=node.quantity("clearance", "length", lo=0, hi=0.5),
        installation_ratio=node.quantity("installation_ratio", "dimensionless", lo=0, lo_open=True),
        curve=_curve(node, "curve", "length", "deflection", f"{what} curve"),
    )
    node.done()
    return stop


def _tyre(node: Node) -> Tyre:
    pressure = node.quantity("pressure", "pressure", lo=3e4, hi=1.5e6)
    sub, ps, ks = read_table_points(node, "radial_stiffness", "pressure", "stiffness",
                                    x_key="pressure", y_key="stiffness")
    _monotonic(sub, ps, ks, start_at_zero=False, what="tyre radial stiffness table")
    if min(ks) < 2e4 or max(ks) > 1e7:
        raise sub.error("points", f"expected radial stiffnesses between 20 and 10000 N/mm, got "
                                  f"{min(ks) / 1e3:g} .. {max(ks) / 1e3:g} N/mm")
    radial = Table1D(tuple(ps), tuple(ks))
    cornering = _table2d(node, "cornering_stiffness", "cornering_stiffness")
    aligning = _table2d(node, "aligning_stiffness", "torsional_stiffness")
    for name, table_pressures in (("radial_stiffness", ps), ("cornering_stiffness", cornering.x),
                                  ("aligning_stiffness", aligning.x)):
        if len(table_pressures) > 1 and not min(table_pressures) <= pressure <= max(table_pressures):
            raise node.error("pressure", f"inflation pressure {pressure / units.PSI:.4g} psi lies outside the "
                             f"{name} table ({min(table_pressures) / units.PSI:.4g} .. "
                             f"{max(table_pressures) / units.PSI:.4g} psi); extend the table, the tool does "
                             f"not extrapolate tyre data")
    tyre = Tyre(
        pressure=pressure,
        radial_stiffness=radial,
        cornering_stiffness=cornering,
        aligning_stiffness=aligning,
        damping=node.quantity("damping", "damping", lo=0),
        contact_length=node.quantity("contact_length", "length", lo=0),
        camber_stiffness=node.quantity("camber_stiffness", "cornering_stiffness", default=0.0, lo=0),
    )
    node.done()
    return tyre


def _table2d(node: Node, name: str, value_dim: str) -> Table2D:
    """``{pressure: unit, load: unit, value: unit, pressures: [...], loads: [...], values: [[...]]}``"""
    sub = node.node(name)
    p_unit, l_unit, v_unit = sub.string("pressure"), sub.string("load"), sub.string("value")
    for key, unit, dim in (("pressure", p_unit, "pressure"), ("load", l_unit, "force"), ("value", v_unit, value_dim)):
        if unit not in units.UNITS[dim]:
            raise sub.error(key, f"unknown unit {unit!r}; expected one of {units.expected_units(dim)}")
    pressures = _number_list(sub, "pressures", units.UNITS["pressure"][p_unit])
    loads = _number_list(sub, "loads", units.UNITS["force"][l_unit])
    rows = sub.raw("values")
    if not isinstance(rows, list) or len(rows) != len(pressures):
        raise sub.error("values", f"expected {len(pressures)} rows (one per pressure), got {_describe(rows)}")
    fv = units.UNITS[value_dim][v_unit]
    values = []
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != len(loads):
            raise sub.error(f"values[{i}]", f"expected {len(loads)} values (one per load), got {_describe(row)}")
        vals = [units.parse_quantity(v, "dimensionless", file=sub.file, key=sub.key(f"values[{i}][{j}]")) * fv
                for j, v in enumerate(row)]
        if min(vals) <= 0:
            raise sub.error(f"values[{i}]", f"expected values > 0, got {row}")
        values.append(tuple(vals))
    sub.done()
    return Table2D(tuple(pressures), tuple(loads), tuple(values))


def _number_list(node: Node, name: str, factor: float) -> list[float]:
    raw = node.raw(name)
    if not isinstance(raw, list) or not raw:
        raise node.error(name, f"expected a non-empty list of numbers, got {_describe(raw)}")
    out = [units.parse_quantity(v, "dimensionless", file=node.file, key=node.key(f"{name}[{i}]")) * factor
           for i, v in enumerate(raw)]
    for i in range(1, len(out)):
        if out[i] <= out[i - 1]:
            raise node.error(f"{name}[{i}]", f"values must be strictly increasing, got {raw[i - 1]!r} then {raw[i]!r}")
    return out


def _ballast(node: Node, name: str) -> Ballast:
    description = node.string("description", default="")
    raw = node.raw("masses")
    if not isinstance(raw, list):
        raise node.error("masses", f"expected a list of point masses (name, mass, x, y, z), got {_describe(raw)}")
    masses = []
    for i, item in enumerate(raw):
        pm = Node(item, node.file, node.key(f"masses[{i}]"))
        masses.append(PointMass(
            name=pm.string("name", default=f"mass{i}"),
            mass=pm.quantity("mass", "mass", lo=0, lo_open=True),
            x=pm.quantity("x", "length"), y=pm.quantity("y", "length"), z=pm.quantity("z", "length", lo=0)))
        pm.done()
    node.done()
    return Ballast(name=name, masses=tuple(masses), description=description)


# --------------------------------------------------------------------------------------
# scenario
# --------------------------------------------------------------------------------------
ENVELOPING = ("tandem", "moving_average", "none")
#: shortest run accepted, in time steps (features such as jerk and VDV need a few samples)
MIN_STEPS = 100


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read and validate a scenario file (``schema: rh-exudyn/scenario``)."""
    from rh_exudyn.sim.road import GENERATORS

    path = str(locate(path, "scenario"))
    top = Node(load_yaml(path), path)
    _header(top, SCENARIO_SCHEMA)
    name = top.string("name")
    description = top.string("description", default="")
    ride_metric = top.string("ride_metric", default="", choices=("",) + RIDE_METRICS)
    speed = top.quantity("speed", "speed", lo=0, lo_open=True)
    time_step = top.quantity("time_step", "time", lo=0, lo_open=True, hi=0.01)
    seed = top.integer("seed", lo=0)
    enveloping = top.string("enveloping", default="tandem", choices=ENVELOPING)

    road = top.node("road")
    kind = road.string("type", choices=tuple(GENERATORS))
    params = road_params(road, kind, seed, base_dir=os.path.dirname(path))
    road.done()

    has_duration, has_length = top.has("duration"), top.has("length")
    if has_duration == has_length:
        raise top.error("duration", "expected exactly one of 'duration' (simulated time) or 'length' "
                        "(distance the front axle travels)")
    if has_duration:
        duration = top.quantity("duration", "time", lo=0, lo_open=True)
    else:
        duration = top.quantity("length", "length", lo=0, lo_open=True) / speed
    if duration / time_step < MIN_STEPS:
        raise top.error("duration" if has_duration else "length",
                        f"the run must last at least {MIN_STEPS} time steps ({MIN_STEPS * time_step:g} s at "
                        f"{time_step:g} s), got {duration:g} s")
    top.done()
    return Scenario(name=name, speed=speed, duration=duration, time_step=time_step, seed=seed,
                    road_kind=kind, road_params=params, enveloping=enveloping, ride_metric=ride_metric,
                    description=description, source=path)


def road_params(node: Node, kind: str, seed: int, base_dir: str = "") -> dict:
    """Validate a road section's keys against the generator's declared parameters."""
    from rh_exudyn.sim.road import GENERATORS, REQUIRED

    gen = GENERATORS[kind]
    out = {}
    for pname, spec in gen.params.items():
        if pname == "seed":
            out["seed"] = node.integer("seed", default=seed, lo=0)
            continue
        present = node.has(pname)
        if not present:
            if spec.default is REQUIRED:
                raise node.error(pname, f"missing required key for a {kind!r} road ({spec.doc})")
            out[pname] = spec.default
            continue
        out[pname] = spec.convert(node.raw(pname), name=pname, file=node.file, key=node.key(pname))
        if pname == "path" and base_dir and not os.path.isabs(out[pname]):
            out[pname] = os.path.join(base_dir, out[pname])
    return out


def dump_yaml(data: dict, path: str | os.PathLike, header: str = "") -> None:
    """Write ``data`` as YAML (plain types only), with an optional comment header."""
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    with open(path, "w", encoding="utf-8") as fh:
        if header:
            fh.write("".join(f"# {line}\n" if line else "#\n" for line in header.splitlines()))
        fh.write(text)

