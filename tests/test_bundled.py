"""The bundled data files: found by name from any folder, one source of truth, list/show."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.metrics.ride import load_grading
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.study.pipeline import load_study

from conftest import REPO, assert_one_line_error

LOADERS = {"vehicle": load_vehicle, "scenario": load_scenario, "grading": load_grading,
           "targets": load_targets, "study": load_study}


def test_every_bundled_file_loads_with_the_loader_of_its_kind():
    cat = bundled.catalogue()
    assert {f.kind for f in cat.values()} == set(LOADERS)
    for entry in cat.values():
        LOADERS[entry.kind](entry.name)  # by bare name
        LOADERS[entry.kind](entry.path)  # and by path
        assert entry.description, f"{entry.path}: no one-line description"


def test_bundled_data_is_inside_the_package():
    root = bundled.data_dir()
    assert root.parent == Path(bundled.__file__).resolve().parents[1]
    assert (root / "scenarios" / "data" / "example_road.csv").is_file()


@pytest.mark.parametrize("folder", ["vehicles", "scenarios", "studies"])
def test_top_level_folders_are_the_bundled_files(folder):
    """One source of truth: the checkout's folders are links to the package's data."""
    top = REPO / folder
    assert top.is_symlink(), f"{top} should link to src/rh_exudyn/data/{folder}"
    assert top.resolve() == (bundled.data_dir() / folder).resolve()


@pytest.mark.parametrize("arg, bare", [("compact_hatchback", True), ("potholes", True),
                                       ("potholes.yaml", False), ("./potholes", False),
                                       ("my dir/car.yml", False), ("road.crg", False)])
def test_bare_name_or_path(arg, bare):
    assert bundled.is_bare_name(arg) is bare


def test_unknown_name_lists_the_bundled_ones():
    with pytest.raises(SpecError, match=r"expected the name of a bundled vehicle file \(compact_hatchback\)"):
        load_vehicle("compact_hatchbak")
    with pytest.raises(SpecError, match="bundled scenario file"):
        load_scenario("compact_hatchback")  # a vehicle is not a scenario


def test_a_users_study_names_bundled_files(tmp_path):
    study = tmp_path / "my study.yaml"
    text = (REPO / "tests" / "data" / "mini" / "study.yaml").read_text()
    text = text.replace("events: [belgian_blocks.yaml, cats_eyes.yaml, single_sided_waves.yaml, potholes.yaml, "
                        "cross_ditch.yaml]", "events: [belgian_blocks, cats_eyes, single_sided_waves, potholes, "
                        "cross_ditch]")
    study.write_text(text)
    s = load_study(study)
    names = ["belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch"]
    assert [Path(e) for e in s.event_paths] == [bundled.find(n) for n in names]
    assert Path(s.vehicle_path) == bundled.find("compact_hatchback")


def test_commands_find_bundled_names_from_any_folder_and_write_nothing(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli("vehicle", "compact_hatchback", "--json")
    assert code == 0, err
    assert json.loads(out)["sprung_mass"] > 0
    code, out, err = cli("handling", "compact_hatchback", "--json")
    assert code == 0, err
    assert os.listdir(tmp_path) == []


def test_list_and_show(cli, tmp_path):
    code, out, _ = cli("list", "--json")
    assert code == 0
    listed = {f["name"]: f["kind"] for f in json.loads(out)}
    assert listed == {n: f.kind for n, f in bundled.catalogue().items()}
    code, out, _ = cli("list")
    assert "compact_hatchback" in out and "paper_study" in out
    code, out, _ = cli("show", "compact_hatchback")
    assert code == 0
    assert out == bundled.find("compact_hatchback").read_text()
    copy = tmp_path / "with space" / "car.yaml"
    copy.parent.mkdir()
    copy.write_text(out)
    assert load_vehicle(copy).name == load_vehicle("compact_hatchback").name
    code, _, err = cli("show", "nope")
    assert code == 2
    assert_one_line_error(err, "NAME", "nope", "compact_hatchback")
