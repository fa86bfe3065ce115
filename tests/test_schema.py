"""The schema layer (rh_exudyn.files.schema and the per-kind declarations): one bad-input
contract for every file kind, the study checks made before any simulation, YAML-level
robustness and the JSON Schemas that ``rh-exudyn schema KIND`` prints.

Every expected message is the contract of the error layer: ``file: key: expected ...,
got ...`` on one line, with the key path as the user wrote it."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path

import jsonschema
import pytest
import yaml

from conftest import assert_one_line_error
from conftest import set_key as _set
from rh_exudyn.errors import QUOTE_LIMIT, SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files import io
from rh_exudyn.files.kinds import KINDS, json_schema
from rh_exudyn.files.study import read_study
from rh_exudyn.files.vehicle import PARAMETERS
from rh_exudyn.metrics import ride, scoring
from rh_exudyn.study.factors import apply
from rh_exudyn.study.pipeline import MAX_RUNS, load_study
from rh_exudyn.units import PSI

LOADERS = {"vehicle": io.load_vehicle, "scenario": io.load_scenario, "grading": ride.load_grading,
           "targets": scoring.load_targets, "study": load_study}
SOURCES = {"vehicle": "compact_hatchback", "scenario": "potholes", "grading": "ride_grading",
           "targets": "targets", "study": "paper_study"}


def _source_data(kind: str) -> dict:
    path = bundled.find(SOURCES[kind])
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if kind == "study":  # the copy lives elsewhere: name the bundled files by name
        data["vehicle"], data["targets"], data["grading"] = "compact_hatchback", "targets", "ride_grading"
        data["events"] = [Path(e).stem for e in data["events"]]
    return data


def _write(tmp_path: Path, kind: str, data: dict, name: str | None = None) -> Path:
    path = tmp_path / (name or f"{kind}.yaml")
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path




# --------------------------------------------------------------------------------------
# one contract, every kind
# --------------------------------------------------------------------------------------
# (kind, key as edited, value, key path in the message, regex on the message)
WRONG_DIMENSION = [
    ("vehicle", "axles.front.spring.rate", "20 psi", "axles.front.spring.rate", r"unknown unit 'psi' for a stiffness"),
    ("scenario", "speed", "40 psi", "speed", r"unknown unit 'psi' for a speed"),
    ("grading", "metrics.harshness.offset", "3 kg", "metrics.harshness.offset",
     r"unknown unit 'kg' for a dimensionless"),
    ("targets", "handling.roll_peak_ratio.target", "1.5 N", "handling.roll_peak_ratio.target",
     r"expected a plain number in - \(the unit is implied"),
    ("study", "factors.1.low", "18 psi", "factors[1].low", r"unknown unit 'psi' for a stiffness"),
]
OUT_OF_RANGE = [
    ("vehicle", "body.sprung_mass", "-960 kg", "body.sprung_mass", r"expected a value >= 50 and <= 50000 kg"),
    ("scenario", "time_step", "20 ms", "time_step", r"expected a value > 0 and <= 0\.01 s"),
    ("grading", "metrics.harshness.offset", float("nan"), "metrics.harshness.offset", r"expected a finite number"),
    ("targets", "balance_constant", 0, "balance_constant", r"expected a value > 0"),
    ("study", "design.centre_points", 100000000, "design.centre_points", r"expected an integer >= 0 and <= 100"),
]


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("version", [True, "1", 2, 1.0000001, None])
def test_malformed_version_is_refused_for_every_kind(tmp_path, kind, version):
    # `version: true` is 1 in Python; the contract wants the integer 1 and nothing else
    path = _write(tmp_path, kind, _set(_source_data(kind), "version", version))
    with pytest.raises(SpecError, match=r"expected 1 \(the version this tool reads\), got") as info:
        LOADERS[kind](path)
    assert (info.value.file, info.value.key) == (str(path), "version")


@pytest.mark.parametrize("kind", list(KINDS))
def test_wrong_schema_header_is_refused_for_every_kind(tmp_path, kind):
    other = "rh-exudyn/study" if kind != "study" else "rh-exudyn/vehicle"
    path = _write(tmp_path, kind, _set(_source_data(kind), "schema", other))
    with pytest.raises(SpecError, match=rf"schema: expected '{KINDS[kind].schema_id}', got '{other}'"):
        LOADERS[kind](path)


@pytest.mark.parametrize("kind, key, value, where, match", WRONG_DIMENSION, ids=[c[0] for c in WRONG_DIMENSION])
def test_unit_of_the_wrong_dimension_for_every_kind(tmp_path, kind, key, value, where, match):
    path = _write(tmp_path, kind, _set(_source_data(kind), key, value))
    with pytest.raises(SpecError, match=match) as info:
        LOADERS[kind](path)
    assert (info.value.file, info.value.key) == (str(path), where)
    assert str(info.value).startswith(f"{path}: {where}: ")


@pytest.mark.parametrize("kind, key, value, where, match", OUT_OF_RANGE, ids=[c[0] for c in OUT_OF_RANGE])
def test_value_out_of_range_for_every_kind(tmp_path, kind, key, value, where, match):
    path = _write(tmp_path, kind, _set(_source_data(kind), key, value))
    with pytest.raises(SpecError, match=match) as info:
        LOADERS[kind](path)
    assert (info.value.file, info.value.key) == (str(path), where)
    assert str(info.value).startswith(f"{path}: {where}: expected")


@pytest.mark.parametrize("kind", list(KINDS))
def test_unknown_key_for_every_kind(tmp_path, kind):
    data = _source_data(kind)
    data["colour"] = "red"
    path = _write(tmp_path, kind, data)
    with pytest.raises(SpecError, match=r": colour: unknown key; expected one of \[.*'schema'.*'version'.*\]") \
            as info:
        LOADERS[kind](path)
    assert (info.value.file, info.value.key) == (str(path), "colour")


@pytest.mark.parametrize("kind", list(KINDS))
def test_duplicate_key_for_every_kind(tmp_path, kind):
    path = _write(tmp_path, kind, _source_data(kind))
    text = path.read_text(encoding="utf-8")
    path.write_text(text + "version: 1\n", encoding="utf-8")
    line = len(text.splitlines()) + 1
    with pytest.raises(SpecError, match=rf"not valid YAML at line {line}, column 1: duplicate key 'version'"):
        LOADERS[kind](path)


@pytest.mark.parametrize("kind", list(KINDS))
def test_byte_order_mark_is_accepted_by_every_kind(tmp_path, kind):
    path = _write(tmp_path, kind, _source_data(kind))
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    plain = _write(tmp_path, kind, _source_data(kind), name=f"plain_{kind}.yaml")
    a, b = LOADERS[kind](path), LOADERS[kind](plain)
    where = "path" if kind == "study" else "source"  # the only difference: which file was read
    assert dataclasses.replace(a, **{where: ""}) == dataclasses.replace(b, **{where: ""})


# --------------------------------------------------------------------------------------
# YAML-level robustness: one clean line
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("text, match", [
    ("schema: rh-exudyn/vehicle\n? [a, b]\n: 1\n", r"a key must be a plain name, found a list"),
    ("schema: rh-exudyn/vehicle\n? {a: 1}\n: 1\n", r"a key must be a plain name, found a mapping"),
    ("schema: rh-exudyn/vehicle\nbody: " + "[" * 100_000 + "]" * 100_000 + "\n", r"not valid YAML"),
])
def test_hostile_yaml_gives_one_line(tmp_path, text, match):
    path = tmp_path / "hostile.yaml"
    path.write_text(text)
    with pytest.raises(SpecError, match=match) as info:
        io.load_vehicle(path)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("key, where, match", [
    ("name", "name", r"expected a string, got a list of 9 items"),
    ("version", "version", r"expected 1 \(the version this tool reads\), got \[\["),
    ("body", "body.sprung_mass", r"expected a mass \(number or string with unit 'kg', 't', 'g'\), got list \[\["),
])
def test_alias_bomb_is_not_expanded_into_the_message(tmp_path, key, where, match):
    data = _source_data("vehicle")
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")  # 9**9 strings if expanded
    bomb = "\n".join(lines) + "\n"
    value = "*a8" if key != "body" else "{sprung_mass: *a8}"
    data.pop(key)
    path = tmp_path / "bomb.yaml"
    path.write_text(bomb + f"{key}: {value}\n" + yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SpecError, match=match) as info:
        io.load_vehicle(path)
    assert info.value.key == where
    assert len(info.value.detail) < 2 * QUOTE_LIMIT + 150  # the quoted value is capped


def test_integer_ballast_key_is_refused_cleanly(tmp_path):
    data = _source_data("vehicle")
    data["ballasts"][1] = data["ballasts"]["gvm"]
    path = _write(tmp_path, "vehicle", data)
    with pytest.raises(SpecError, match=r"ballasts\.1: expected a ballast name \(text; quote a number: '1'\), "
                                        r"got int 1") as info:
        io.load_vehicle(path)
    assert info.value.key == "ballasts.1"


def test_integer_ballast_on_the_command_line(cli):
    code, out, err = cli("vehicle", "compact_hatchback", "--ballast", "1")
    assert code == 2 and out == ""
    assert_one_line_error(err, "ballast: unknown ballast '1'; expected one of ['gvm', 'kerb_2front']")


def test_ratings_csv_with_byte_order_mark(tmp_path):
    from rh_exudyn.study.calibrate import read_ratings

    path = tmp_path / "ratings.csv"
    with open(path, "w", newline="", encoding="utf-8-sig") as fh:  # Excel's "CSV UTF-8"
        w = csv.writer(fh)
        w.writerow(["metric", "seat_aw", "subjective_grade"])
        w.writerow(["harshness", 0.5, 7])
    header, rows = read_ratings(str(path))
    assert header[0] == "metric" and rows[0]["metric"] == "harshness"


# --------------------------------------------------------------------------------------
# keys other developers rely on
# --------------------------------------------------------------------------------------
def test_targets_model_choices_and_defaults(tmp_path):
    t = scoring.load_targets("targets")
    # defaults chosen by the correlation with the multibody model (docs/handling.md)
    assert (t.roll_gradient_model, t.frequency_response_model) == ("compliant", "yaw_roll")
    data = _source_data("targets")
    data.update(roll_gradient_model="paper", frequency_response_model="derived")
    t2 = scoring.load_targets(_write(tmp_path, "targets", data))
    assert (t2.roll_gradient_model, t2.frequency_response_model) == ("paper", "derived")
    data["frequency_response_model"] = "measured"
    with pytest.raises(SpecError, match=r"frequency_response_model: expected one of \['printed', 'derived', "
                                        r"'bicycle', 'yaw_roll'\], got 'measured'"):
        scoring.load_targets(_write(tmp_path, "targets", data))


def test_aligning_stiffness_of_zero_is_accepted(tmp_path):
    data = _source_data("vehicle")
    table = data["axles"]["rear"]["tyre"]["aligning_stiffness"]
    table["values"] = [[0] * len(table["loads"]) for _ in table["pressures"]]
    v = io.load_vehicle(_write(tmp_path, "vehicle", data))
    assert v.rear.tyre.aligning(3000.0) == 0.0  # a tyre without aligning moment
    table["values"][0][0] = -1
    with pytest.raises(SpecError, match=r"aligning_stiffness\.values\[0\]: expected values >= 0"):
        io.load_vehicle(_write(tmp_path, "vehicle", data))


def test_opencrg_road_type_is_declared(tmp_path):
    data = _source_data("scenario")
    data["road"] = {"type": "opencrg", "file": "roads/track.crg", "v_offset": "0.5 m", "repeat": 3}
    sc = io.load_scenario(_write(tmp_path, "scenario", data))
    assert sc.road_kind == "opencrg"
    # the path is relative to the scenario file; unset u_start/u_end mean the file's own ends
    assert sc.road_params == {"file": str(tmp_path / "roads" / "track.crg"), "v_offset": 0.5, "u_start": None,
                              "u_end": None, "repeat": 3}
    data["road"]["repeat"] = 0
    with pytest.raises(SpecError, match=r"road\.repeat: expected an integer >= 1 and <= 1000, got 0"):
        io.load_scenario(_write(tmp_path, "scenario", data))


def test_road_generators_use_the_declared_parameters():
    import inspect

    from rh_exudyn.files.roads import ROAD_TYPES
    from rh_exudyn.sim import road

    for kind, gen in road.GENERATORS.items():
        assert gen.params is ROAD_TYPES[kind].params  # one declaration, no copy
        sig = inspect.signature(gen.func).parameters
        assert set(sig) == set(gen.params), kind
        for name, spec in gen.params.items():
            default = sig[name].default
            assert (default is inspect.Parameter.empty) == spec.required, (kind, name)
            if not spec.required:
                assert default == spec.default, (kind, name)


# --------------------------------------------------------------------------------------
# study: checks before any simulation
# --------------------------------------------------------------------------------------
def _study(tmp_path, edit) -> Path:
    data = _source_data("study")
    edit(data)
    return _write(tmp_path, "study", data)


def _second_factor_on_x2(d):
    d["factors"].append(dict(d["factors"][1], name="x9"))


def _twelve_factor_full_factorial(d):
    d["design"] = {"type": "full_factorial"}
    for i, p in enumerate(("front.unsprung_mass", "rear.unsprung_mass", "front.bumper.clearance",
                           "rear.bumper.clearance")):
        d["factors"].append({"name": f"z{i}", "parameter": p, "low": 0.01 if "clear" in p else 30,
                             "high": 0.02 if "clear" in p else 40})


STUDY_ERRORS = [
    ("same-parameter", _second_factor_on_x2, "factors[8].parameter", r"a second factor on 'front\.spring\.rate'"),
    ("duplicate-noise", lambda d: d["noise"].update(levels=["gvm", "gvm"]), "noise.levels",
     r"expected two different ballasts"),
    ("unknown-ballast", lambda d: d["noise"].update(levels=["kerb_2front", "heavy"]), "noise.levels",
     r"unknown ballast 'heavy'"),
    ("factor-named-status", lambda d: d["factors"][0].update(name="status"), "factors[0].name",
     r"a factor name must not be a results column name, got 'status'"),
    ("noise-named-objective", lambda d: d["noise"].update(name="f_optimisation"), "noise.name",
     r"the noise name must not be a results column name, got 'f_optimisation'"),
    ("noise-named-factor", lambda d: d["noise"].update(name="x1"), "noise.name", r"not a factor's, got 'x1'"),
    ("unknown-response", lambda d: d.update(response="f_comfort"), "response",
     r"expected a response among the results columns \(f_optimisation, f_ride, .*got 'f_comfort'"),
    # a physical metric is a results column but has no better direction the study knows: the study
    # would maximise a roll gradient (a wrong answer with exit 0)
    ("lower-is-better-response", lambda d: d.update(response="roll_gradient_deg_per_g"), "response",
     r"expected a response the study can maximise .*got 'roll_gradient_deg_per_g'"),
    ("pressure-outside-tyre-table", lambda d: d["factors"][4].update(low="24 psi"), "factors[4].low",
     r"inflation pressure 24 psi lies outside the radial_stiffness table \(26 \.\. 34 psi\)"),
    ("too-few-events", lambda d: d["events"].remove("cats_eyes"), "events",
     r"the events give no grade for \['absorption'\]; the grading needs the events \{'absorption': 'cats_eyes'\}"),
    ("event-twice", lambda d: d["events"].append("potholes"), "events[5]",
     r"a second event for the ride metric 'jounce_bumper'"),
    ("event-not-graded", lambda d: d["events"].append("iso8608_class_c"), "events[5]",
     r"no ride metric of the grading .* is graded on the event 'iso8608_class_c'"),
    # the grading's absorption also grades the head-toss waves: a study without them cannot grade it
    ("also-event-missing", lambda d: d["events"].remove("single_sided_waves"), "events",
     r"the grading .* also grades the events \['single_sided_waves'\] \(inside \{'single_sided_waves': "
     r"'absorption'\}\); expected them among the study's events"),
    ("also-event-twice", lambda d: d["events"].append("single_sided_waves"), "events[5]",
     r"the event 'single_sided_waves' is named twice \(events\[2\] too\)"),
    ("centre-points", lambda d: d["design"].update(centre_points=100000000), "design.centre_points",
     r"expected an integer >= 0 and <= 100, got 100000000"),
    ("design-too-large", _twelve_factor_full_factorial, "design",
     rf"expected a design of at most {MAX_RUNS} simulations, got 4096 rows x 2 noise levels = 8192"),
    # the paper's centre point of a 0.01 .. 0.02 N/mm spring would put the car on its bumpers
    ("spring-levels-out-of-range", lambda d: d["factors"][1].update(low="0.01 N/mm", high="0.02 N/mm"),
     "factors[1].low", r"expected a value >= 1000 and <= 1e\+07 N/m, got '0\.01 N/mm'"),
    ("relative-level-out-of-range", lambda d: d["factors"][6].update(low="-120 %"), "factors[6].low",
     r"expected a relative change > -100 %"),
    ("unknown-parameter", lambda d: d["factors"][0].update(parameter="rear.anti_roll.rate"), "factors[0].parameter",
     r"expected a numeric vehicle parameter path such as 'front\.spring\.rate' \(closest: "
     r"rear\.anti_roll\..*'rh-exudyn schema study' lists all 61\), got 'rear\.anti_roll\.rate'"),
    ("handling-mode", lambda d: d.update(handling="measured"), "handling",
     r"expected one of \['analytic', 'simulated'\], got 'measured'"),
    ("tolerance-unknown-factor", lambda d: d.update(tolerances=[{"factor": "x99", "value": "1 N/mm"}]),
     "tolerances[0].factor", r"expected the name of a factor \(x1, .*got 'x99'"),
    ("tolerance-negative-sigma", lambda d: d.update(tolerances=[{"factor": "x2", "value": "-1 N/mm"}]),
     "tolerances[0].value", r"expected a standard deviation >= 0, got '-1 N/mm'"),
    ("tolerance-wider-than-range", lambda d: d.update(tolerances=[{"factor": "x2", "value": "3 N/mm",
                                                                   "distribution": "uniform"}]),
     "tolerances[0].value", r"expected a tolerance within the factor's range .*got '3 N/mm'"),
    ("targets-unknown-grade", None, "ride_weights.comfort", r"unknown ride grade"),
    ("unknown-bundled-event", lambda d: d["events"].append("cobbles"), "events[5]",
     r"expected the name of a bundled scenario file \(.*\), got 'cobbles'"),
]


@pytest.mark.parametrize("edit, where, match", [c[1:] for c in STUDY_ERRORS], ids=[c[0] for c in STUDY_ERRORS])
def test_study_is_refused_before_any_simulation(tmp_path, edit, where, match):
    if edit is None:  # a targets file whose weights name an unknown grade, named by the study
        targets = _source_data("targets")
        targets["ride_weights"]["comfort"] = 1
        tpath = _write(tmp_path, "targets", targets, name="my_targets.yaml")
        path = _study(tmp_path, lambda d: d.update(targets=str(tpath)))
        expected_file = str(tpath)
    else:
        path = _study(tmp_path, edit)
        expected_file = str(path)
    with pytest.raises(SpecError, match=match) as info:
        load_study(path)
    assert (info.value.file, info.value.key) == (expected_file, where)


def test_study_refusal_through_the_cli_is_one_line(tmp_path, cli):
    path = _study(tmp_path, lambda d: d["noise"].update(levels=["gvm", "gvm"]))
    code, out, err = cli("doe", str(path), "--out", str(tmp_path / "out"))
    assert code == 2
    assert_one_line_error(err, f"{path}: noise.levels: expected two different ballasts")
    assert not (tmp_path / "out").exists()  # refused before any run


def test_tolerances_are_si_and_handling_defaults_to_analytic(tmp_path):
    path = _study(tmp_path, lambda d: d.update(tolerances=[
        {"factor": "x2", "value": "0.5 N/mm"},                            # sigma in the factor's units
        {"factor": "x5", "value": "2 %", "distribution": "uniform"},      # 2 % of the 30 psi centre
        {"factor": "x7", "value": "5 %"},                                 # relative factor: a fraction
    ]))
    s = load_study(path)
    assert s.handling == "analytic"
    t = {x.factor: x for x in s.tolerances}
    assert t["x2"].value == pytest.approx(500.0, rel=1e-12)                # 0.5 N/mm = 500 N/m
    assert t["x5"].value == pytest.approx(0.02 * 30 * PSI, rel=1e-12)
    assert t["x5"].distribution == "uniform"
    assert t["x7"].value == pytest.approx(0.05, rel=1e-12)
    # the bundled study declares its production tolerances (springs +-5 % of 20 N/mm = +-1 N/mm, ...)
    bundled = {x.factor: x for x in load_study("paper_study").tolerances}
    assert bundled["x2"].value == pytest.approx(1000.0, rel=1e-12) and bundled["x2"].distribution == "uniform"


def test_study_paths_resolve_against_the_study_file(tmp_path):
    data = _source_data("study")
    data["vehicle"] = "cars/my car.yaml"  # relative path, with a space
    (tmp_path / "cars").mkdir()
    (tmp_path / "cars" / "my car.yaml").write_text(bundled.find("compact_hatchback").read_text())
    s = read_study(_write(tmp_path, "study", data))
    assert s.vehicle_path == str(tmp_path / "cars" / "my car.yaml")
    assert s.targets_path == str(bundled.find("targets"))  # a bare name is the bundled file
    assert load_study(tmp_path / "study.yaml").vehicle_path == s.vehicle_path


def test_factor_parameters_and_ranges_come_from_the_vehicle_schema():
    # the ranges written in the vehicle declaration (files/vehicle.py), e.g. a spring rate
    # of 1 .. 10000 N/mm and a roll centre that may lie below the ground
    assert PARAMETERS["front.spring.rate"].dimension == "stiffness"
    assert not PARAMETERS["front.spring.rate"].allows(15.0)                 # 0.015 N/mm
    assert PARAMETERS["rear.anti_roll.added_wheel_rate"].allows(0.0)        # no bar
    assert PARAMETERS["front.roll_centre_height"].allows(-0.05)
    assert not PARAMETERS["front.anti_roll.diameter"].allows(0.0)
    study = load_study("paper_study")
    vehicle = io.load_vehicle(study.vehicle_path)
    # x2 is 18 .. 22 N/mm: coded -10 is 20 - 10 x 2 = 0 N/mm, outside the declared range
    with pytest.raises(SpecError, match=r"factor 'x2' at coded level -10 sets front\.spring\.rate to 0 \(SI\); "
                                        r"expected a value >= 1000 and <= 1e\+07 N/m"):
        apply(vehicle, study.factors, [0, -10, 0, 0, 0, 0, 0, 0])
    assert math.isclose(apply(vehicle, study.factors, [0, -1, 0, 0, 0, 0, 0, 0]).front.spring.rate, 18e3)


# --------------------------------------------------------------------------------------
# JSON Schema
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(bundled.catalogue()))
def test_every_bundled_file_validates_against_its_printed_schema(cli, name):
    entry = bundled.catalogue()[name]
    code, out, err = cli("schema", entry.kind)
    assert code == 0 and err == ""
    schema = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(schema)
    data = yaml.safe_load(entry.path.read_text(encoding="utf-8"))
    errors = [f"{list(e.path)}: {e.message}" for e in jsonschema.Draft202012Validator(schema).iter_errors(data)]
    assert errors == []


@pytest.mark.parametrize("kind", list(KINDS))
def test_printed_schema_refuses_an_unknown_key_and_describes_units(kind):
    schema = json_schema(kind)
    data = _source_data(kind)
    data["colour"] = "red"
    assert not jsonschema.Draft202012Validator(schema).is_valid(data)
    assert schema["properties"]["schema"]["const"] == KINDS[kind].schema_id


def test_vehicle_schema_carries_units_and_ranges():
    rate = json_schema("vehicle")["properties"]["axles"]["properties"]["front"]["properties"]["spring"][
        "properties"]["rate"]
    assert rate["x-unit"] == "N/m" and rate["x-dimension"] == "stiffness"
    assert "'N/mm'" in rate["description"] and ">= 1000" in rate["description"]
    validator = jsonschema.Draft202012Validator(rate)
    assert validator.is_valid("20 N/mm") and validator.is_valid(20000) and validator.is_valid("2.2e5")
    assert not validator.is_valid("20 psi") and not validator.is_valid(5)  # 5 N/m is below the range


def test_a_fraction_of_a_large_design_is_within_the_bound(tmp_path):
    # 12 factors: 2^12 x 2 noise levels = 8192 full-factorial runs exceed MAX_RUNS, but a
    # resolution IV fraction needs 2^(12-p) rows (p >= 4 for 12 factors, Montgomery Table 8.14)
    def edit(d):
        _twelve_factor_full_factorial(d)
        d["design"] = {"type": "fractional_factorial", "resolution": 4}
    study = load_study(_study(tmp_path, edit))
    from rh_exudyn.study.pipeline import inner_design

    assert len(study.factors) == 12 and inner_design(study).n_runs <= 2 ** 8


@pytest.mark.parametrize("row, found", [(["harshness", 0.6, 6, 99], 4), (["harshness", 0.6], 2)])
def test_ratings_row_with_extra_or_missing_cells(tmp_path, cli, row, found):
    path = tmp_path / "ratings.csv"
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["metric", "seat_aw", "subjective_grade"])
        w.writerow(["harshness", 0.5, 7])
        w.writerow(row)  # the file's line 3
    code, out, err = cli("calibrate-ride", str(path), "--out", str(tmp_path / "g.yaml"))
    assert code == 2
    assert_one_line_error(err, f"{path}: row 3: expected 3 cells (one per header column), found {found}")
    assert not (tmp_path / "g.yaml").exists()
