"""Hostile input files: each case is a bundled file with one key changed, as a tester
wrote it, that used to crash (traceback), flood stderr, pass and fail later without a
file name, or be accepted by one of the schema and the loader and refused by the other.

The contract checked everywhere: exit 2 and ONE stderr line ``file: key: expected ...``
with the key path as written, no traceback, no numpy warning (warnings are errors here)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from conftest import assert_one_line_error
from conftest import set_key as _set
from rh_exudyn.cli._common import atomic_output_dir
from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled, io, resolve
from rh_exudyn.files.kinds import json_schema
from rh_exudyn.files.yamlfile import load_yaml
from rh_exudyn.metrics import handling, scoring
from rh_exudyn.study.pipeline import load_study


def _data(name: str) -> dict:
    return yaml.safe_load(bundled.find(name).read_text(encoding="utf-8"))




def _copy(tmp_path: Path, name: str, key: str | None = None, value=None, file: str | None = None) -> Path:
    data = _data(name)
    if key is not None:
        _set(data, key, value)
    path = tmp_path / (file or f"{name}.yaml")
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture
def strict_cli(cli):
    """The in-process CLI with every warning (numpy's RuntimeWarning, RankWarning) an error."""

    def run(*argv):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return cli(*argv)

    return run


def _refused(strict_cli, path: Path, key: str, *argv, command: str = "vehicle") -> str:
    first = ["compact_hatchback", path] if command == "ride" else [path]
    code, out, err = strict_cli(command, *first, *argv)
    line = assert_one_line_error(err, f"{path}: {key}: ")
    assert code == 2, line
    return line


# ------------------------------------------------------------ 1, 2: physical ranges
@pytest.mark.parametrize("key, value, expect", [
    ("axles.front.spring.installation_ratio", 1.0e200, "expected a value >= 0.2 and <= 3"),  # was OverflowError
    ("axles.front.damper.scale", 1.0e300, "expected a value >= 0 and <= 10"),  # was LinAlgError
    ("axles.front.tyre.contact_length", 0, "expected a value > 0 and <= 1 m"),  # was accepted, ride failed later
    ("axles.front.damper.rebound.points", [[0, 0], [0.1, 1e308]], "expected a force >= 0 and <= 1e+10 N"),
])
def test_vehicle_values_outside_physical_ranges_are_refused(tmp_path, strict_cli, key, value, expect):
    path = _copy(tmp_path, "compact_hatchback", key, value)
    line = _refused(strict_cli, path, key if "points" not in key else f"{key}[1][1]")
    assert expect in line


@pytest.mark.parametrize("key, value, where", [
    ("test_conditions.speed", 1.0e-300, "test_conditions.speed"),  # was ZeroDivisionError
    ("test_conditions.speed", 1.0e300, "test_conditions.speed"),  # was OverflowError
    ("axles.front.tyre.cornering_stiffness.loads", [1, 2, 3, 1e300], "axles.front.tyre.cornering_stiffness.loads[3]"),
    ("ballasts.gvm.masses.0.mass", 1e30, "ballasts.gvm.masses[0].mass"),  # was LinAlgError
    ("test_conditions.lateral_acceleration", "1e300 g", "test_conditions.lateral_acceleration"),
])
def test_handling_inputs_outside_physical_ranges_are_refused(tmp_path, strict_cli, key, value, where):
    path = _copy(tmp_path, "compact_hatchback", key, value)
    line = _refused(strict_cli, path, where, command="handling")
    assert "expected" in line and len(line) < 400  # '1e300 g' once printed a 300-digit number


def test_numerical_failure_of_the_static_equilibrium_names_the_ballast(monkeypatch):
    def singular(residual, guess):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(resolve, "_solve", singular)
    vehicle = io.load_vehicle("compact_hatchback")
    with pytest.raises(SpecError, match=r"ballasts\.gvm: no static equilibrium found for ballast 'gvm' "
                                        r"\(LinAlgError") as info:
        resolve.resolve(vehicle, "gvm")
    assert info.value.file == vehicle.source


def test_numerical_failure_of_the_handling_metrics_is_an_input_error(monkeypatch):
    # the library boundary: an ArithmeticError inside the metrics names the vehicle file
    def overflow(*args, **kwargs):
        raise OverflowError("(34, 'Numerical result out of range')")

    monkeypatch.setattr(handling, "understeer_budget", overflow)
    vehicle = io.load_vehicle("compact_hatchback")
    with pytest.raises(SpecError, match=r"ballasts\.gvm: the handling metrics cannot be computed") as info:
        handling.handling_metrics(vehicle, "gvm")
    assert info.value.file == vehicle.source


# ------------------------------------------------------------------ 3, 10, 11: YAML
def test_an_integer_too_long_for_python_is_one_line(tmp_path, strict_cli):
    path = tmp_path / "v.yaml"
    text = bundled.find("compact_hatchback").read_text(encoding="utf-8")
    path.write_text(text.replace("sprung_mass: 960 kg", "sprung_mass: " + "9" * 5000, 1), encoding="utf-8")
    code, _, err = strict_cli("vehicle", path)
    assert code == 2
    assert len(assert_one_line_error(err, f"{path}: not valid YAML at line", "too long")) < 400


def test_merge_keys_are_read_and_duplicates_still_refused(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("base: &b {a: 1, b: 2}\nx:\n  <<: *b\n  b: 3\n", encoding="utf-8")
    assert load_yaml(path) == yaml.safe_load(path.read_text())  # the mapping's own key wins, as in safe_load
    path.write_text("base: &b {a: 1}\nx:\n  <<: *b\n  c: 1\n  c: 2\n", encoding="utf-8")
    with pytest.raises(SpecError, match=r"duplicate key 'c' \(line 5\)"):
        load_yaml(path)


@pytest.mark.parametrize("written", ["yes", "~", "1.5"])
def test_a_key_yaml_reads_as_no_text_is_reported_as_written(tmp_path, written):
    path = tmp_path / "v.yaml"
    text = bundled.find("compact_hatchback").read_text(encoding="utf-8")
    assert "\n  gvm:" in text
    path.write_text(text.replace("\n  gvm:", f"\n  {written}:", 1), encoding="utf-8")
    with pytest.raises(SpecError, match=rf"ballasts\.{written.replace('.', '[.]')}: expected a ballast name"):
        io.load_vehicle(path)


def test_a_lone_surrogate_in_a_name_is_refused(tmp_path, strict_cli):
    # YAML's "\ud800" escape makes a str no output can encode: printing it crashed
    path = tmp_path / "v.yaml"
    text = bundled.find("compact_hatchback").read_text(encoding="utf-8")
    path.write_text(text.replace("\nname: ", '\nname: "\\ud800" #', 1), encoding="utf-8")
    code, _, err = strict_cli("vehicle", path)
    assert code == 2
    assert_one_line_error(err, f"{path}: name: expected text that UTF-8 can encode")


# ---------------------------------------------------------------- 4: road sizes
def test_a_road_too_long_is_refused_with_its_key(tmp_path, strict_cli):
    path = _copy(tmp_path, "potholes", "road.length", "1e6 m")
    _refused(strict_cli, path, "road.length", "--duration", "0.2", command="ride")  # was 14 GB of road
    with pytest.raises(SpecError, match=r"road\.length: expected a value > 0 and <= 5000 m, got '1e6 m'"):
        io.load_scenario(path)
    # within every range but too many samples: (lead_in + length + run_out) / dx
    data = _data("potholes")
    data["road"].update(length="4000 m", dx="0.1 mm")
    (tmp_path / "fine.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(SpecError, match=r"road\.length: expected a road of at most 2000000 samples"):
        io.load_scenario(tmp_path / "fine.yaml")



def test_waves_too_many_samples_are_refused_with_their_key(tmp_path):
    """The waves' length is waves x wavelength (no ``length`` key): 100 waves of 100 m at
    dx 0.1 mm were 1e8 samples, a MemoryError traceback, before."""
    data = _data("single_sided_waves")
    data["road"].update(wavelength="100 m", waves=100, dx="0.1 mm")
    (tmp_path / "waves.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(SpecError, match=r"road\.waves: expected a road of at most 2000000 samples "
                                        r"\(\(lead_in \+ waves x wavelength \+ run_out\) / dx; 200 m at "
                                        r"dx = 0\.0001 m\), got 10015 m"):
        io.load_scenario(tmp_path / "waves.yaml")

# ------------------------------------------------------- 5, 6: study checks up front
def _study(tmp_path: Path, edit=None, events=None) -> Path:
    data = _data("paper_study")
    data["vehicle"], data["targets"], data["grading"] = "compact_hatchback", "targets", "ride_grading"
    data["events"] = events or [Path(e).stem for e in data["events"]]
    if edit:
        edit(data)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def test_a_study_refuses_an_event_whose_road_is_bad_before_simulating(tmp_path, strict_cli):
    bad = _copy(tmp_path, "potholes", "road.depth", "-60 mm")
    events = ["belgian_blocks", "cats_eyes", str(bad), "cross_ditch"]
    path = _study(tmp_path, events=events)
    for command in ("design", "doe"):
        argv = [command, path] + (["--out", tmp_path / "doe"] if command == "doe" else [])
        code, out, err = strict_cli(*argv)
        assert code == 2
        assert_one_line_error(err, f"{bad}: road.depth: expected a value >= 0")
    assert not (tmp_path / "doe").exists()


def test_a_study_refuses_a_road_the_generator_refuses(tmp_path):
    # a relation between road keys (chamfer < block_length) is the generator's check
    bad = _copy(tmp_path, "belgian_blocks", "road.chamfer", "0.2 m")
    path = _study(tmp_path, events=[str(bad), "cats_eyes", "single_sided_waves", "potholes", "cross_ditch"])
    with pytest.raises(SpecError, match=r"road\.chamfer") as info:
        load_study(path)
    assert info.value.file == str(bad)


def test_a_study_refuses_a_noise_level_without_static_equilibrium(tmp_path):
    # 5 t on a boom 10 m ahead of the front axle: every key in range, the car tips forward
    vehicle = _copy(tmp_path, "compact_hatchback", "ballasts.gvm.masses.0",
                    {"name": "boom", "mass": "5000 kg", "x": "10 m", "y": 0.0, "z": "0.5 m"})
    io.load_vehicle(vehicle)  # the reader accepts it: only resolving the ballast fails
    path = _study(tmp_path, edit=lambda d: d.update(vehicle=str(vehicle)))
    with pytest.raises(SpecError, match=r"ballasts\.gvm") as info:
        load_study(path)
    assert info.value.file == str(vehicle)


@pytest.mark.parametrize("name", ["", "front spring", "I", "1x"])
def test_factor_names_are_identifiers(tmp_path, strict_cli, name):
    path = _study(tmp_path, edit=lambda d: d["factors"][1].update(name=name))
    code, _, err = strict_cli("design", path)
    assert code == 2
    assert_one_line_error(err, f"{path}: factors[1].name: expected a name of letters, digits and '_'")
    pattern = json_schema("study")["properties"]["factors"]["items"]["properties"]["name"]["pattern"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(name, {"type": "string", "pattern": pattern})
    jsonschema.validate("x_1", {"type": "string", "pattern": pattern})


# ------------------------------------------------------------- 7: targets bounded
def test_a_huge_targets_weight_is_refused_when_read(tmp_path):
    path = _copy(tmp_path, "targets", "handling.roll_gradient_deg_per_g.weight", 1e308)
    with pytest.raises(SpecError, match=r"handling\.roll_gradient_deg_per_g\.weight: expected a value >= 0 and "
                                        r"<= 1000, got 1e\+308") as info:
        scoring.load_targets(path)
    assert info.value.file == str(path)


# ------------------------------------------------- 8, 9: schema and loader agree
def _schema_accepts(kind: str, data: dict) -> bool:
    try:
        jsonschema.validate(data, json_schema(kind))
    except jsonschema.ValidationError:
        return False
    return True


def _loader_accepts(tmp_path: Path, loader, data: dict, name: str) -> bool:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    try:
        loader(path)
    except SpecError:
        return False
    return True


@pytest.mark.parametrize("kind, source, key, value", [
    ("vehicle", "compact_hatchback", "version", 1.0),  # the JSON number 1: both accept
    ("vehicle", "compact_hatchback", "description", None),  # null: both refuse
    ("scenario", "potholes", "seed", "5"),  # an integer as a string: both refuse
    ("scenario", "potholes", "road.depth", 0.6),  # road ranges are in the schema now
    ("scenario", "potholes", "road.length", 1e6),
    ("vehicle", "compact_hatchback", "axles.front.tyre.cornering_stiffness.values",
     [["10 %", 1, 1, 1]] * 3),  # a unit in a table cell: both refuse
    ("study", "paper_study", "design.resolution", 5.0),
])
def test_schema_and_loader_agree(tmp_path, kind, source, key, value):
    data = _data(source)
    if kind == "study":
        data["vehicle"], data["targets"], data["grading"] = "compact_hatchback", "targets", "ride_grading"
        data["events"] = [Path(e).stem for e in data["events"]]
        data["design"]["type"] = "fractional_factorial"
    loader = {"vehicle": io.load_vehicle, "scenario": io.load_scenario, "study": load_study}[kind]
    assert _schema_accepts(kind, data) and _loader_accepts(tmp_path, loader, data, "ok.yaml")
    _set(data, key, value)
    assert _schema_accepts(kind, data) == _loader_accepts(tmp_path, loader, data, "edit.yaml")


def test_the_version_schema_is_the_integer_one():
    assert json_schema("vehicle")["properties"]["version"]["type"] == "integer"
    assert json_schema("vehicle")["properties"]["version"]["const"] == 1


def test_road_parameters_carry_their_ranges_in_the_schema():
    variants = json_schema("scenario")["properties"]["road"]["allOf"]
    potholes = next(v["then"] for v in variants if v["if"]["properties"]["type"]["const"] == "potholes")
    number = potholes["properties"]["length"]["anyOf"][0]
    assert number == {"type": "number", "exclusiveMinimum": 0.0, "maximum": 5000.0}
    assert "<= 5000 m" in potholes["properties"]["length"]["description"]


# ----------------------------------------------------- 12, 13: output paths
@pytest.mark.parametrize("argv", [
    ["ride", "compact_hatchback", "potholes", "--duration", "0.2", "--out", ""],
    ["ride", "compact_hatchback", "potholes", "--duration", "0.2", "--plot", ""],
    ["handling", "compact_hatchback", "--plot", ""],
])
def test_an_empty_output_path_is_refused(tmp_path, monkeypatch, strict_cli, argv):
    monkeypatch.chdir(tmp_path)
    code, out, err = strict_cli(*argv)
    assert code == 2
    assert_one_line_error(err, f"{argv[-2]}: expected a path, got ''")
    assert list(tmp_path.iterdir()) == []


def test_output_errors_name_the_target_not_the_temporary_folder(tmp_path, monkeypatch, strict_cli):
    code, _, err = strict_cli("handling", "compact_hatchback", "--plot", "/proc/nope")
    assert code == 2
    line = assert_one_line_error(err, "/proc/nope: ")
    assert "/proc/.nope" not in line

    def denied(path, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr("rh_exudyn.cli._common.os.mkdir", denied)  # root ignores mode 555
    with pytest.raises(OSError) as info:
        with atomic_output_dir(tmp_path / "ro" / "x"):
            pass
    assert info.value.filename == str(tmp_path / "ro" / "x")


def test_a_write_error_inside_the_block_names_the_target(tmp_path):
    target = tmp_path / "out"
    with pytest.raises(OSError) as info:
        with atomic_output_dir(target) as tmp:
            open(tmp / "sub" / "f.csv", "w")
    assert info.value.filename == str(target / "sub" / "f.csv")
    assert not target.exists() and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------ 14: bounded quotes
def test_a_very_long_path_is_cut_in_the_message(tmp_path, strict_cli):
    long_name = "a" * 6000 + ".yaml"
    code, _, err = strict_cli("vehicle", f"{tmp_path}/{long_name}")
    assert code == 2
    line = assert_one_line_error(err, "...")
    assert len(line) < 500 and line.rstrip().endswith(("File name too long", "file not found"))


def test_the_json_output_is_unchanged_for_a_bundled_vehicle(strict_cli):
    # the tightened ranges accept every bundled file (sanity: the CLI still answers)
    code, out, _ = strict_cli("handling", "compact_hatchback", "--ballast", "gvm", "--json")
    assert code == 0 and "roll_gradient_deg_per_g" in json.loads(out)
