"""Tests of the strict loader (rh_exudyn.files.io), unit parsing (rh_exudyn.units) and the
bad-input contract of the library: every bad vehicle, scenario or road CSV raises a
SpecError naming the file and the key path, with what was expected and what was found."""

from __future__ import annotations

import math

import pytest

from conftest import SCENARIOS, VEHICLE
from rh_exudyn.files import io
from rh_exudyn.sim import road
from rh_exudyn.sim import simulation
from rh_exudyn import units
from rh_exudyn.errors import SpecError
from rh_exudyn.mechanics.resolve import resolve

PSI = 6894.757293168361  # Pa per psi (NIST: 1 lbf/in^2 = 6894.757 Pa)


# --------------------------------------------------------------------------------------
# units
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("value, dimension, si", [
    ("20 N/mm", "stiffness", 20_000.0),          # 1 N/mm = 1000 N/m
    ("30 psi", "pressure", 30 * PSI),
    ("50 km/h", "speed", 50 / 3.6),
    ("57 mm", "length", 0.057),
    ("100 N s/m", "damping", 100.0),
    ("2500 N m/rad", "torsional_stiffness", 2500.0),
    ("0.04 deg/kN", "steer_compliance", 0.04 * math.pi / 180 / 1000),
    ("0.4 g", "acceleration", 0.4 * 9.80665),    # standard gravity, ISO 80000-3
    ("2.2e5", "stiffness", 220_000.0),           # YAML 1.1 string '2.2e5': a plain SI number
    ("2.2e5 N/mm", "stiffness", 2.2e8),
    (" 1.5e-3  m ", "length", 1.5e-3),           # spaces around number and unit
    (960, "mass", 960.0),
    (0.55, "length", 0.55),
])
def test_parse_quantity_to_si(value, dimension, si):
    # reference: the unit definitions (SI brochure), computed by hand above
    assert units.parse_quantity(value, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("value, match", [
    ("20 psi", r"k: unknown unit 'psi' for a stiffness; expected one of 'N/m', 'N/mm'.*got '20 psi'"),
    ("heavy", r"k: expected a stiffness such as '20 N/mm', got 'heavy'"),
    ([1, 2], r"k: expected a stiffness .*got list \[1, 2\]"),
    (True, r"k: expected a stiffness .*got True"),
    (None, r"k: expected a stiffness .*got NoneType None"),
    (float("nan"), r"k: expected a finite number, got nan"),
    (float("inf"), r"k: expected a finite number, got inf"),
    ("1e400 N/mm", r"k: expected a finite number, got '1e400 N/mm'"),
    ("1e308 kN/mm", r"k: expected a finite number, got '1e308 kN/mm' \(overflows"),
    (10**400, r"k: expected a finite number, got an integer of 1329 bits"),
])
def test_parse_quantity_rejects(value, match):
    with pytest.raises(SpecError, match=match) as info:
        units.parse_quantity(value, "stiffness", file="f.yaml", key="k")
    assert info.value.file == "f.yaml" and info.value.key == "k"


# --------------------------------------------------------------------------------------
# the bundled files load, in SI
# --------------------------------------------------------------------------------------
def test_bundled_vehicle_loads_in_si():
    v = io.load_vehicle(VEHICLE)
    # references: the values written in vehicles/compact_hatchback.yaml, converted by hand
    assert v.name == "compact_hatchback"
    assert v.sprung_mass == 960.0
    assert v.cg == pytest.approx((-0.97, 0.0, 0.55), abs=1e-15)
    assert v.inertia == (380.0, 1350.0, 1450.0)
    assert v.wheelbase == 2.42
    assert v.front.spring.rate == pytest.approx(20_000.0, rel=1e-15)      # 20 N/mm
    assert v.front.tyre.pressure == pytest.approx(30 * PSI, rel=1e-15)     # 30 psi
    assert v.front.bumper.clearance == pytest.approx(0.057, rel=1e-15)     # 57 mm
    assert v.front.anti_roll.shear_modulus == pytest.approx(80e9, rel=1e-15)  # 80 GPa
    assert v.front.damper.rebound.y[-1] == 1600.0                           # last point [1.0, 1600]
    assert v.rear.anti_roll.added_wheel_rate == pytest.approx(5000.0, rel=1e-15)  # 5 N/mm
    # 175/65 R14: 14 x 25.4 / 2 + 0.65 x 175 = 291.55 mm, written 0.2916 m on both axles
    assert v.front.tyre.free_radius == v.rear.tyre.free_radius == 0.2916
    assert set(v.ballasts) == {"kerb_2front", "gvm"}
    assert v.ballasts["kerb_2front"].mass == 150.0                          # 2 x 75 kg
    assert v.ballasts["gvm"].mass == 410.0                                  # 2x75 + 3x70 + 50 kg
    assert v.test_conditions.speed == pytest.approx(100 / 3.6, rel=1e-15)


@pytest.mark.parametrize("name, speed_kph, duration, time_step", [
    # references: the scenario files (speed, duration, time_step keys)
    ("belgian_blocks", 50, 6.0, 1e-3),
    ("cats_eyes", 50, 4.0, 5e-4),
    ("potholes", 40, 4.0, 5e-4),
    ("cross_ditch", 40, 4.2, 1e-3),
    ("iso8608_class_c", 80, 10.0, 1e-3),
])
def test_bundled_scenarios_load(name, speed_kph, duration, time_step):
    sc = io.load_scenario(SCENARIOS / f"{name}.yaml")
    assert sc.name == name
    assert sc.speed == pytest.approx(speed_kph / 3.6, rel=1e-15)
    assert sc.duration == pytest.approx(duration, rel=1e-15)
    assert sc.time_step == pytest.approx(time_step, rel=1e-15)
    assert sc.road_kind == ("iso8608" if name.startswith("iso") else name)


def test_bare_2_2e5_in_yaml_is_the_number_220000(variants):
    path = variants.change("axles.front.spring.rate", "2.2e5")
    # the file really holds the bare scalar a user would type (PyYAML 1.1 reads it as a string)
    assert "rate: 2.2e5\n" in path.read_text()
    v = io.load_vehicle(path)
    assert v.front.spring.rate == pytest.approx(220_000.0, rel=1e-15)  # SI, N/m
    assert v.rear.spring.rate == pytest.approx(20_000.0, rel=1e-15)    # untouched: 20 N/mm


def test_2_2e5_with_unit_in_yaml(variants):
    path = variants.change("axles.front.spring.rate", "2.2e1 N/mm")
    v = io.load_vehicle(path)
    assert v.front.spring.rate == pytest.approx(2.2e4, rel=1e-15)  # 2.2e1 N/mm = 2.2e4 N/m


# --------------------------------------------------------------------------------------
# bad vehicle files
# --------------------------------------------------------------------------------------
BAD_VEHICLES = [
    # (id, action, key, value, expected key path in the error, regex on the message)
    ("typo", "add", "body.sprung_mas", "960 kg", "body.sprung_mas",
     r"body\.sprung_mas: unknown key; expected one of \['cg', 'inertia', 'sprung_mass'\]"),
    ("typo-nested", "add", "ballasts.gvm.masses[0].mas", "75 kg", "ballasts.gvm.masses[0].mas",
     r"ballasts\.gvm\.masses\[0\]\.mas: unknown key"),
    ("missing", "remove", "body.sprung_mass", None, "body.sprung_mass",
     r"body\.sprung_mass: missing required key"),
    ("missing-section", "remove", "axles.rear.tyre", None, "axles.rear.tyre",
     r"axles\.rear\.tyre: missing required key"),
    # the tyre radius is required (no 0.28 m guess): the message names the range it expects
    ("missing-free-radius", "remove", "axles.front.tyre.free_radius", None, "axles.front.tyre.free_radius",
     r"axles\.front\.tyre\.free_radius: missing required key; expected a value >= 0\.15 and <= 0\.6 m "
     r"\(free \(unloaded\) tyre radius\)$"),
    ("missing-rear-free-radius", "remove", "axles.rear.tyre.free_radius", None, "axles.rear.tyre.free_radius",
     r"axles\.rear\.tyre\.free_radius: missing required key; expected a value >= 0\.15 and <= 0\.6 m"),
    ("free-radius-in-inches", "change", "axles.rear.tyre.free_radius", 14, "axles.rear.tyre.free_radius",
     r"axles\.rear\.tyre\.free_radius: expected a value >= 0\.15 and <= 0\.6 m, got 14"),
    ("list-for-number", "change", "body.sprung_mass", [960, 100], "body.sprung_mass",
     r"body\.sprung_mass: expected a mass .*got list \[960, 100\]"),
    ("string-for-number", "change", "body.sprung_mass", "heavy", "body.sprung_mass",
     r"body\.sprung_mass: expected a mass such as .*got 'heavy'"),
    ("mapping-for-section", "change", "body", [1, 2], "body",
     r"body: expected a mapping, got a list of 2 items"),
    ("negative-mass", "change", "body.sprung_mass", "-960 kg", "body.sprung_mass",
     r"body\.sprung_mass: expected a value >= 50 and <= 50000 kg, got '-960 kg'"),
    ("negative-mass-number", "change", "axles.front.unsprung_mass", -38, "axles.front.unsprung_mass",
     r"axles\.front\.unsprung_mass: expected a value >= 1 and <= 2000 kg, got -38"),
    ("negative-ballast-mass", "change", "ballasts.gvm.masses[5].mass", "-50 kg", "ballasts.gvm.masses[5].mass",
     r"ballasts\.gvm\.masses\[5\]\.mass: expected a value > 0 and <= 5000 kg, got '-50 kg'"),
    ("negative-bump-clearance", "change", "axles.front.bumper.clearance", "-5 mm", "axles.front.bumper.clearance",
     r"axles\.front\.bumper\.clearance: expected a value >= 0 and <= 0\.5 m, got '-5 mm'"),
    ("negative-rebound-clearance", "change", "axles.rear.rebound_stop.clearance", -0.01,
     "axles.rear.rebound_stop.clearance", r"axles\.rear\.rebound_stop\.clearance: expected a value >= 0 and <= 0\.5 m"),
    ("damper-force-decreasing", "change", "axles.front.damper.rebound.points",
     [[0, 0], [0.1, 380], [0.3, 300]], "axles.front.damper.rebound.points[2]",
     r"axles\.front\.damper\.rebound\.points\[2\]: damper rebound curve: force must not decrease.*380 N then 300 N"),
    ("damper-velocity-unsorted", "change", "axles.rear.damper.compression.points",
     [[0, 0], [0.3, 360], [0.1, 400]], "axles.rear.damper.compression.points[2]",
     r"axles\.rear\.damper\.compression\.points\[2\]: .*x values must be strictly increasing, got 0\.3 then 0\.1"),
    ("bumper-force-decreasing", "change", "axles.rear.bumper.curve.points",
     [[0, 0], [5, 300], [10, 200]], "axles.rear.bumper.curve.points[2]",
     r"axles\.rear\.bumper\.curve\.points\[2\]: jounce bumper curve: force must not decrease"),
    ("bumper-deflection-repeated", "change", "axles.front.bumper.curve.points",
     [[0, 0], [5, 300], [5, 800]], "axles.front.bumper.curve.points[2]",
     r"axles\.front\.bumper\.curve\.points\[2\]: jounce bumper curve: x values must be strictly increasing"),
    ("curve-not-from-zero", "change", "axles.front.rebound_stop.curve.points",
     [[1, 0], [3, 500]], "axles.front.rebound_stop.curve.points[0]",
     r"points\[0\]: rebound stop curve: the first point must be \[0, 0\]"),
    ("psi-for-spring-rate", "change", "axles.front.spring.rate", "20 psi", "axles.front.spring.rate",
     r"axles\.front\.spring\.rate: unknown unit 'psi' for a stiffness; expected one of .*'N/mm'.*got '20 psi'"),
    ("mass-unit-for-length", "change", "geometry.wheelbase", "2.42 kg", "geometry.wheelbase",
     r"geometry\.wheelbase: unknown unit 'kg' for a length"),
    ("bad-table-unit", "change", "axles.front.tyre.radial_stiffness.stiffness", "psi",
     "axles.front.tyre.radial_stiffness.stiffness", r"radial_stiffness\.stiffness: unknown unit 'psi'"),
    ("nan", "change", "axles.front.tyre.damping", float("nan"), "axles.front.tyre.damping",
     r"axles\.front\.tyre\.damping: expected a finite number, got nan"),
    ("unknown-schema", "change", "schema", "rh-exudyn/car", "schema",
     r"schema: expected 'rh-exudyn/vehicle', got 'rh-exudyn/car'"),
    ("scenario-schema", "change", "schema", "rh-exudyn/scenario", "schema",
     r"schema: expected 'rh-exudyn/vehicle', got 'rh-exudyn/scenario'"),
    ("no-schema", "remove", "schema", None, "schema", r"schema: missing required key"),
    ("unknown-version", "change", "version", 2, "version",
     r"version: expected 1 \(the version this tool reads\), got 2"),
    ("version-as-bool", "change", "version", True, "version", r"version: expected 1 .*got True"),
    ("version-as-string", "change", "version", "1", "version", r"version: expected 1 .*got '1'"),
    ("unknown-choice", "change", "axles.front.anti_roll.type", "barr", "axles.front.anti_roll.type",
     r"axles\.front\.anti_roll\.type: expected one of \['bar', 'twist_beam', 'none'\], got 'barr'"),
    ("required-ballast", "remove", "ballasts.gvm", None, "ballasts.gvm",
     r"ballasts\.gvm: missing required ballast condition"),
    ("cg-behind-rear-axle", "change", "body.cg.x", "-2.5 m", "body.cg.x",
     r"body\.cg\.x: expected the CG between the axles"),
]


@pytest.mark.parametrize("action, key, value, where, match",
                         [case[1:] for case in BAD_VEHICLES], ids=[case[0] for case in BAD_VEHICLES])
def test_bad_vehicle_raises_spec_error(variants, action, key, value, where, match):
    path = variants.remove(key) if action == "remove" else getattr(variants, action)(key, value)
    with pytest.raises(SpecError, match=match) as info:
        io.load_vehicle(path)
    err = info.value
    assert err.file == str(path)
    assert err.key == where
    assert str(err).startswith(f"{path}: {where}: ")


def test_unknown_ballast_names_the_known_ones():
    v = io.load_vehicle(VEHICLE)
    with pytest.raises(SpecError, match=r"ballast: unknown ballast 'heavy'; expected one of \['gvm', 'kerb_2front'\]") \
            as info:
        resolve(v, "heavy")
    assert info.value.file == str(VEHICLE)


@pytest.mark.parametrize("loader", [io.load_vehicle, io.load_scenario], ids=["vehicle", "scenario"])
def test_file_not_found(tmp_path, loader):
    path = tmp_path / "absent.yaml"
    with pytest.raises(SpecError, match=r"absent\.yaml: file not found") as info:
        loader(path)
    assert info.value.file == str(path)


def test_not_yaml_and_not_a_mapping(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("schema: rh-exudyn/vehicle\nbody: [1, 2\n")
    with pytest.raises(SpecError, match=r"broken\.yaml: not valid YAML at line \d+, column \d+"):
        io.load_vehicle(broken)
    listing = tmp_path / "list.yaml"
    listing.write_text("- 1\n- 2\n")
    with pytest.raises(SpecError, match=r"list\.yaml: expected a mapping at the top level, got a list of 2 items"):
        io.load_vehicle(listing)


# --------------------------------------------------------------------------------------
# bad scenario files
# --------------------------------------------------------------------------------------
POTHOLES = SCENARIOS / "potholes.yaml"

BAD_SCENARIOS = [
    ("speed-zero", "change", "speed", "0 km/h", "speed", r"speed: expected a value >= 0.0277778 and <= 111.111 m/s, got '0 km/h'"),
    ("speed-negative", "change", "speed", -5, "speed", r"speed: expected a value >= 0.0277778 and <= 111.111 m/s, got -5"),
    ("speed-wrong-unit", "change", "speed", "40 psi", "speed", r"speed: unknown unit 'psi' for a speed"),
    ("speed-string", "change", "speed", "fast", "speed", r"speed: expected a speed such as .*got 'fast'"),
    ("unknown-schema", "change", "schema", "rh-exudyn/vehicle", "schema",
     r"schema: expected 'rh-exudyn/scenario', got 'rh-exudyn/vehicle'"),
    ("unknown-version", "change", "version", 3, "version", r"version: expected 1 .*got 3"),
    ("typo", "add", "durration", "3 s", "durration", r"durration: unknown key; expected one of \[.*'duration'"),
    ("road-typo", "add", "road.dept", "60 mm", "road.dept", r"road\.dept: unknown key; expected one of \[.*'depth'"),
    ("road-missing", "remove", "road.length", None, "road.length",
     r"road\.length: missing required key for a 'potholes' road"),
    ("road-kind", "change", "road.type", "cobbles", "road.type", r"road\.type: expected one of \[.*got 'cobbles'"),
    ("road-choice", "change", "road.tracks", "all", "road.tracks", r"road\.tracks: expected one of .*got 'all'"),
    ("duration-and-length", "add", "length", "30 m", "duration",
     r"duration: expected exactly one of 'duration' .* or 'length'"),
    ("neither-duration-nor-length", "remove", "duration", None, "duration",
     r"duration: expected exactly one of 'duration'"),
    ("time-step-too-large", "change", "time_step", "20 ms", "time_step",
     r"time_step: expected a value > 0 and <= 0\.01 s, got '20 ms'"),
    ("negative-seed", "change", "seed", -1, "seed", r"seed: expected an integer >= 0, got -1"),
    ("float-seed", "change", "seed", 1.5, "seed", r"seed: expected an integer, got float 1\.5"),
    ("enveloping", "change", "enveloping", "foo", "enveloping", r"enveloping: expected one of .*got 'foo'"),
]


@pytest.mark.parametrize("action, key, value, where, match",
                         [case[1:] for case in BAD_SCENARIOS], ids=[case[0] for case in BAD_SCENARIOS])
def test_bad_scenario_raises_spec_error(variants, action, key, value, where, match):
    path = variants.remove(key, POTHOLES) if action == "remove" else getattr(variants, action)(key, value, POTHOLES)
    with pytest.raises(SpecError, match=match) as info:
        io.load_scenario(path)
    assert info.value.file == str(path)
    assert info.value.key == where


@pytest.mark.parametrize("key, value, match", [
    ("road.length", "-30 m", r"road\.length: expected a value > 0 and <= 5000 m, got '-30 m'"),
    ("road.depth", "-60 mm", r"road\.depth: expected a value >= 0 and <= 0\.5 m, got '-60 mm'"),
    ("road.spacing_jitter", 1.5, r"road\.spacing_jitter: expected a value >= 0 and < 1, got 1\.5"),
])
def test_bad_road_value_names_scenario_file_and_key(variants, key, value, match):
    # the road declarations (files/roads.py) carry the ranges: the reader refuses them
    path = variants.change(key, value, POTHOLES)
    with pytest.raises(SpecError, match=match) as info:
        io.load_scenario(path)
    assert info.value.file == str(path)
    assert info.value.key == key


def test_csv_scenario_path_is_relative_to_the_scenario_file(tmp_path, write_csv):
    write_csv("measured.csv", [(0, 0, 0), (1, 0.01, 0.02), (2, 0, 0)])
    (tmp_path / "sc.yaml").write_text(
        "schema: rh-exudyn/scenario\nversion: 1\nname: measured\nspeed: 36 km/h\nduration: 1 s\n"
        "time_step: 1 ms\nseed: 0\nroad: {type: csv, path: measured.csv}\n")
    sc = io.load_scenario(tmp_path / "sc.yaml")
    assert sc.road_params["path"] == str(tmp_path / "measured.csv")
    profile = simulation.build_profile(sc)
    assert list(profile.z_right) == [0.0, 0.02, 0.0]  # the file's z_right column, exactly


# --------------------------------------------------------------------------------------
# road CSV files (library: road.from_csv via simulation.csv_scenario)
# --------------------------------------------------------------------------------------
BAD_CSVS = [
    # (id, header, rows, key, regex)
    ("nan", "x,z_left,z_right", [(0, 0, 0), (1, "nan", 0), (2, 0, 0)], "row 3",
     r"road\.csv: row 3: column 'z_left': expected a finite number \(m\), found 'nan'"),
    ("unsorted-x", "x,z_left,z_right", [(0, 0, 0), (2, 0, 0), (1, 0, 0)], "row 4",
     r"road\.csv: row 4: x must be strictly increasing .*found x = 1\.0 after x = 2\.0"),
    ("repeated-x", "x,z_left,z_right", [(0, 0, 0), (1, 0, 0), (1, 0, 0)], "row 4",
     r"road\.csv: row 4: x must be strictly increasing"),
    ("missing-column", "x,z_left", [(0, 0), (1, 0)], "z_right",
     r"road\.csv: z_right: missing column 'z_right'; expected header x, z_left, z_right, found 'x', 'z_left'"),
    ("unknown-column", "x,z_left,z_right,z_lft", [(0, 0, 0, 0), (1, 0, 0, 0)], "z_lft",
     r"road\.csv: z_lft: unknown column 'z_lft'"),
    ("non-numeric", "x,z_left,z_right", [(0, 0, 0), (1, 0, "abc")], "row 3",
     r"road\.csv: row 3: column 'z_right': expected a number \(m\), found 'abc'"),
    ("short-row", "x,z_left,z_right", [(0, 0, 0), (1, 0)], "row 3",
     r"road\.csv: row 3: expected 3 cells, found 2"),
    ("one-row", "x,z_left,z_right", [(0, 0, 0)], "x", r"road\.csv: x: a road profile needs at least 2 data rows"),
]


@pytest.mark.parametrize("header, rows, where, match", [c[1:] for c in BAD_CSVS], ids=[c[0] for c in BAD_CSVS])
def test_bad_road_csv(write_csv, header, rows, where, match):
    path = write_csv("road.csv", rows, header=header)
    with pytest.raises(SpecError, match=match) as info:
        simulation.csv_scenario(str(path), 10.0)
    assert info.value.file == str(path)
    assert info.value.key == where


def test_road_csv_not_found(tmp_path):
    path = tmp_path / "absent.csv"
    with pytest.raises(SpecError, match=r"absent\.csv: road profile CSV not found") as info:
        road.from_csv(path)
    assert info.value.file == str(path)


@pytest.mark.parametrize("speed", [0.0, -5 / 3.6, float("nan"), float("inf")])
def test_csv_scenario_rejects_bad_speed(write_csv, speed):
    path = write_csv("road.csv", [(0, 0, 0), (1, 0, 0)])
    with pytest.raises(SpecError, match=r"^speed: expected a speed >= 0.1 km/h"):
        simulation.csv_scenario(str(path), speed)


def test_csv_scenario_default_duration(write_csv):
    path = write_csv("road.csv", [(5, 0, 0), (25, 0.01, 0)])
    sc = simulation.csv_scenario(str(path), 10.0, wheelbase=2.42)
    # documented in csv_scenario: the rear axle leaves the profile, then 1 s of settling
    assert sc.duration == pytest.approx((25 - 5 + 2.42) / 10.0 + simulation.CSV_SETTLE_TIME, rel=1e-12)
    assert sc.time_step == 5e-4  # the impact step: measured roads may hold sharp edges
