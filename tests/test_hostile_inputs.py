"""Hostile input paths: devices, FIFOs, folders and oversized files given where a file is
read.  Each one is refused with ONE line naming the path and what it is, exit 2, before
anything opens it (a FIFO never blocks, /dev/zero is never read)."""

from __future__ import annotations

import io
import os
import sys
from pathlib import Path

import pytest

from conftest import assert_one_line_error
from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files.yamlfile import load_yaml
from rh_exudyn.sim import road

@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "road.crg"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize("option", ["--road-crg", "--road-csv"])
def test_a_fifo_as_a_road_is_refused_without_blocking(cli, fifo, option):
    # no writer ever opens the FIFO: opening it for reading would block for ever (the
    # check is one stat; before it, this test hung)
    code, _, err = cli("ride", "compact_hatchback", option, fifo, "--speed", 50)
    assert code == 2
    assert_one_line_error(err, str(fifo), "expected a regular", "FIFO")


@pytest.mark.parametrize("argv", [
    ("ride", "compact_hatchback", "--road-crg", "/dev/zero", "--speed", 50),
    ("ride", "compact_hatchback", "--road-csv", "/dev/zero", "--speed", 50),
    ("vehicle", "/dev/zero"),
    ("ride", "/dev/zero", "potholes"),
])
def test_dev_zero_is_refused_as_a_device(cli, argv):
    code, _, err = cli(*argv)
    assert code == 2
    assert_one_line_error(err, "/dev/zero", "expected a regular", "character device")


def test_a_folder_as_a_road_crg_is_one_line(cli, tmp_path):
    code, _, err = cli("ride", "compact_hatchback", "--road-crg", tmp_path, "--speed", 50)
    assert code == 2
    assert_one_line_error(err, str(tmp_path), "found a folder")


def test_every_reader_refuses_a_file_above_its_limit(tmp_path, monkeypatch):
    from rh_exudyn.files import inputfile

    # the limits are made small so the test writes 2 kB, not 32 MB
    monkeypatch.setitem(inputfile.LIMITS, "yaml", 1000)
    monkeypatch.setitem(inputfile.LIMITS, "csv", 1000)
    big_yaml = tmp_path / "big.yaml"
    big_yaml.write_text("a: [" + ", ".join(["1"] * 700) + "]\n")
    with pytest.raises(SpecError, match=r"big\.yaml: expected a file of at most 1000 bytes, found 2"):
        load_yaml(big_yaml)
    big_csv = tmp_path / "big.csv"
    big_csv.write_text("x,z_left,z_right\n" + "".join(f"{i},0,0\n" for i in range(300)))
    with pytest.raises(SpecError, match=r"big\.csv: expected a road profile CSV of at most 1000 bytes"):
        road.from_csv(big_csv)


def test_the_limits_leave_room_for_real_files():
    from rh_exudyn.files import inputfile

    # a vehicle file is ~10 kB; a 10 km road CSV at 1 mm spacing is ~300 MB; a 1 km binary
    # OpenCRG surface of 100,001 x 61 float32 nodes is 24 MB (docs/roads.md, section 7)
    assert inputfile.LIMITS["yaml"] >= 1_000_000
    assert inputfile.LIMITS["csv"] >= 300_000_000
    assert inputfile.LIMITS["crg"] >= 100 * 24_400_000


def test_a_regular_file_passes_and_reports_its_size(tmp_path):
    from rh_exudyn.files import inputfile

    path = tmp_path / "a.yaml"
    path.write_text("a: 1\n")
    assert inputfile.check_input_file(path, "yaml") == 5
    assert load_yaml(path) == {"a": 1}


def _ascii_streams(monkeypatch):
    """stdout and stderr as under ``LC_ALL=C PYTHONIOENCODING=ascii``: strict ASCII."""
    out = io.TextIOWrapper(io.BytesIO(), encoding="ascii", errors="strict")
    err = io.TextIOWrapper(io.BytesIO(), encoding="ascii", errors="strict")
    monkeypatch.setattr(sys, "stdout", out)
    monkeypatch.setattr(sys, "stderr", err)

    def text(stream):
        stream.flush()
        return stream.buffer.getvalue().decode("ascii")

    return lambda: (text(out), text(err))


def test_a_non_ascii_vehicle_name_prints_under_an_ascii_locale(tmp_path, monkeypatch):
    from rh_exudyn.cli import main

    text = bundled.find("compact_hatchback").read_text(encoding="utf-8")
    lines = [("name: Voiture \u00e9l\u00e9gante \u00fc" if line.startswith("name:") else line)
             for line in text.splitlines()]
    car = tmp_path / "voiture.yaml"
    car.write_text("\n".join(lines) + "\n", encoding="utf-8")
    read = _ascii_streams(monkeypatch)
    assert main(["handling", str(car), "--ballast", "gvm"]) == 0
    out, err = read()
    assert "Voiture \\xe9l\\xe9gante \\xfc" in out  # backslash-escaped, not lost
    assert main(["vehicle", str(tmp_path / "absent_\u00e9.yaml")]) == 2
    out, err = read()
    assert_one_line_error(err, "absent_\\xe9.yaml", "file not found")


@pytest.mark.parametrize("radius", ["1e300", "2001"])
def test_a_constant_radius_whose_run_does_not_fit_is_refused_with_the_limit(cli, radius):
    # 1e300 m made the constant-radius run's sample count overflow numpy's dimension
    # (ValueError traceback); the limit is the vehicle file's test_conditions.radius range
    code, _, err = cli("handling", "compact_hatchback", "--simulate", "--ballast", "gvm", "--constant-radius", radius)
    assert code == 2
    assert_one_line_error(err, "--constant-radius: expected a path radius <= 2000 m", radius)


def test_a_missing_yaml_file_is_said_to_be_missing_not_invalid(tmp_path):
    # a SpecError is a ValueError: the YAML reader's ValueError branch must not re-label the
    # input-file check's "not found" as invalid YAML
    from rh_exudyn.errors import SpecError
    from rh_exudyn.files.yamlfile import load_yaml

    with pytest.raises(SpecError) as exc:
        load_yaml(tmp_path / "gone.yaml")
    assert "not found" in str(exc.value) and "not valid YAML" not in str(exc.value)
