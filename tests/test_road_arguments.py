"""One declaration per road parameter: a generator's keyword arguments and a scenario
file's road keys are the declarations of :data:`rh_exudyn.files.roads.ROAD_TYPES`, checked
by the same rule with the same message."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest
import yaml

from rh_exudyn.errors import SpecError
from rh_exudyn.files.roads import MAX_ROAD_SAMPLES, REQUIRED, ROAD_TYPES, UNIT_HINT
from rh_exudyn.files.scenario import load_scenario
from rh_exudyn.sim import crg, road

#: the fewest valid arguments of each road type (SI)
BASE = {
    "belgian_blocks": dict(length=10.0, seed=1),
    "cats_eyes": dict(length=10.0),
    "single_sided_waves": dict(),
    "potholes": dict(length=10.0, seed=1),
    "cross_ditch": dict(),
    "iso8608": dict(road_class="C", length=10.0, seed=1),
    "csv": dict(path="road.csv"),
    "opencrg": dict(file="road.crg"),
}


def _outside(spec):
    """Values just outside a declared range: (label, value) pairs."""
    out = []
    if spec.kind == "int":
        if spec.lo is not None:
            out.append(("below", int(spec.lo) - 1))
        if spec.hi is not None:
            out.append(("above", int(spec.hi) + 1))
    elif spec.kind == "quantity":
        if spec.lo is not None:
            out.append(("below", spec.lo if spec.lo_open else (spec.lo - 1.0 if spec.lo <= 0 else spec.lo / 2)))
        if spec.hi is not None:
            out.append(("above", spec.hi if spec.hi_open else (spec.hi + 1.0 if spec.hi <= 0 else spec.hi * 2)))
    elif spec.choices is not None:
        out.append(("not a choice", "nowhere"))
    return out


CASES = [pytest.param(kind, name, value, id=f"{kind}-{name}-{label}")
         for kind, declared in ROAD_TYPES.items() for name, spec in declared.params.items()
         for label, value in _outside(spec)]


def _library_error(kind: str, args: dict) -> SpecError:
    with pytest.raises(SpecError) as info:
        road.FUNCTIONS[kind](**args)
    return info.value


def _file_error(tmp_path, kind: str, args: dict) -> SpecError:
    path = tmp_path / "event.yaml"
    path.write_text(yaml.safe_dump({
        "schema": "rh-exudyn/scenario", "version": 1, "name": "event", "speed": 10.0, "duration": 1.0,
        "time_step": 0.001, "seed": 1, "road": {"type": kind, **args}}))
    with pytest.raises(SpecError) as info:
        load_scenario(path)
    assert info.value.file == str(path)
    return info.value


def test_every_bounded_parameter_has_a_case():
    assert {(kind, name) for kind, name, _ in (c.values for c in CASES)} >= {
        ("belgian_blocks", "length"), ("belgian_blocks", "height_sigma"), ("cats_eyes", "spacing"),
        ("single_sided_waves", "waves"), ("potholes", "edge_length"), ("cross_ditch", "run_out"),
        ("iso8608", "n_max"), ("opencrg", "repeat"), ("opencrg", "v_offset")}


@pytest.mark.parametrize("kind, name, value", CASES)
def test_a_value_the_file_refuses_the_library_refuses_with_the_same_message(tmp_path, kind, name, value):
    args = {**BASE[kind], name: value}
    lib = _library_error(kind, args)
    file = _file_error(tmp_path, kind, args)
    assert (lib.key, file.key) == (name, f"road.{name}")
    assert lib.file is None
    # the same rule and words; a file's number also gets the unit hint ("write e.g. '6000.0 mm'"), which a
    # call or a command-line option (a plain number, SI) does not
    assert lib.detail == UNIT_HINT.sub("", file.detail)
    assert not UNIT_HINT.search(lib.detail)
    assert repr(value) in lib.detail


@pytest.mark.parametrize("kind, args, message", [
    ("belgian_blocks", dict(length=6000.0, seed=1), "length: expected a value > 0 and <= 5000 m, got 6000.0"),
    ("belgian_blocks", dict(length=10.0, seed=1, height_sigma=0.3),
     "height_sigma: expected a value >= 0 and <= 0.2 m, got 0.3"),
    ("belgian_blocks", dict(length=10.0, seed=1, chamfer=0.0), "chamfer: expected a value > 0 and <= 5 m, got 0.0"),
    ("single_sided_waves", dict(waves=101), "waves: expected an integer >= 1 and <= 100, got 101"),
    ("cats_eyes", dict(length=10.0, side="centre"), "side: expected one of ['left', 'right'], got 'centre'"),
    ("opencrg", dict(file="road.crg", repeat=1001), "repeat: expected an integer >= 1 and <= 1000, got 1001"),
], ids=["length", "height_sigma", "chamfer", "waves", "side", "repeat"])
def test_the_shared_message_names_the_argument_the_range_with_its_unit_and_the_value(tmp_path, kind, args, message):
    assert str(_library_error(kind, args)) == message
    assert UNIT_HINT.sub("", _file_error(tmp_path, kind, args).detail) == message.split(": ", 1)[1]


def test_the_road_size_limit_is_the_files_for_a_library_call(tmp_path):
    args = dict(length=200.0, seed=1, dx=1e-4)  # 204 m / 0.1 mm = 2 040 000 samples
    assert (2.0 + 200.0 + 2.0) / 1e-4 > MAX_ROAD_SAMPLES
    lib = _library_error("belgian_blocks", args)
    file = _file_error(tmp_path, "belgian_blocks", args)
    assert (lib.key, file.key) == ("length", "road.length")
    assert lib.detail == file.detail == ("expected a road of at most 2000000 samples ((lead_in + length + run_out) / "
                                         "dx; 200 m at dx = 0.0001 m), got 204 m")


def test_every_generator_takes_exactly_its_declared_parameters():
    assert list(road.FUNCTIONS) == list(ROAD_TYPES)
    for kind, func in road.FUNCTIONS.items():
        declared = ROAD_TYPES[kind].params
        signature = inspect.signature(func).parameters
        assert list(signature) == list(declared), kind
        for name, spec in declared.items():
            default = signature[name].default
            assert default == (inspect.Parameter.empty if spec.default is REQUIRED else spec.default), (kind, name)
    crg_fields = dataclasses.fields(crg.CrgRoad)
    assert [f.name for f in crg_fields] == list(ROAD_TYPES["opencrg"].params)
    assert [f.default for f in crg_fields] == [dataclasses.MISSING if p.default is REQUIRED else p.default
                                               for p in ROAD_TYPES["opencrg"].params.values()]
    assert crg.MAX_REPEAT == ROAD_TYPES["opencrg"].params["repeat"].hi


def test_numpy_scalars_and_unit_strings_are_read_as_the_numbers_they_hold():
    plain = road.belgian_blocks(length=3.0, seed=4, correlated=True, dx=0.002)
    assert road.belgian_blocks(length=np.float64(3.0), seed=np.int64(4), correlated=np.bool_(True),
                               dx="2 mm") == plain
