"""Hostile output paths: names from the inputs that would leave the output folder, re-runs
into a folder holding the user's files, failures and SIGTERM mid-write.

Contract: a ballast name becomes a file name inside the output folder or is refused (at
the vehicle file, and again where the path is made); a command removes only what it
wrote; an output folder is written whole or not at all, parents made for it included."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import assert_one_line_error
from rh_exudyn.cli._common import WRITTEN, atomic_output_dir
from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled, io

SRC = str(Path(__file__).resolve().parents[1] / "src")


def _vehicle_with_ballast(tmp_path: Path, name: str) -> Path:
    data = yaml.safe_load(bundled.find("compact_hatchback").read_text(encoding="utf-8"))
    data["ballasts"][name] = data["ballasts"]["gvm"]
    path = tmp_path / "car.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["../escape", "/tmp/abs", ".hidden", "a/b", "x\\y", "sp ace", "a" * 65])
def test_a_ballast_name_that_is_not_a_file_name_is_refused(cli, tmp_path, name):
    path = _vehicle_with_ballast(tmp_path, name)
    code, _, err = cli("handling", path, "--plot", tmp_path / "plots")
    assert code == 2
    assert_one_line_error(err, f"{path}: ballasts.", "expected a ballast name of ASCII letters, digits, '_', '-' "
                                                     "and '.', not starting with '.'")
    assert not (tmp_path / "plots").exists() and not (tmp_path / "escape.png").exists()


@pytest.mark.parametrize("name", ["gvm_2", "kerb-3.5t", "A1"])
def test_ordinary_ballast_names_pass(tmp_path, name):
    assert name in io.load_vehicle(_vehicle_with_ballast(tmp_path, name)).ballasts


@pytest.mark.parametrize("name", ["../escape", "/tmp/abs", ".hidden", "a/b", "", "a\0b"])
def test_the_path_maker_refuses_a_name_that_leaves_its_folder(tmp_path, name):
    from rh_exudyn.files.inputfile import child_path

    with pytest.raises(SpecError, match="ballast name"):
        child_path(tmp_path, name, what="ballast name")
    assert child_path(tmp_path, "roll_gvm.png") == tmp_path / "roll_gvm.png"


def test_the_handling_plots_refuse_a_forged_ballast_name(tmp_path):
    # a name that bypassed the vehicle reader (a spec built in code): the plot writer
    # refuses it instead of writing ../escape.png beside the folder
    from rh_exudyn.metrics.handling import handling_metrics
    from rh_exudyn.report import handling as report

    metrics = handling_metrics(io.load_vehicle("compact_hatchback"), "gvm")
    out = tmp_path / "plots"
    out.mkdir()
    with pytest.raises(SpecError, match="ballast name"):
        report.write_plots({"../../escape": metrics}, out, "car")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plots"]


# ------------------------------------------------------------ a command removes only what it wrote
def _run(target, files: dict[str, str], owned=()):
    with atomic_output_dir(target, owned=owned) as tmp:
        for rel, text in files.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_text(text)


def test_a_rerun_keeps_the_users_file_inside_the_commands_subfolder(tmp_path):
    out = tmp_path / "out"
    _run(out, {"gvm/steady_state.csv": "1", "gvm/frequency_response.csv": "1", "summary.json": "1"})
    (out / "gvm" / "notes.txt").write_text("mine")
    (out / "notes.txt").write_text("mine too")
    _run(out, {"gvm/steady_state.csv": "2", "summary.json": "2"})
    assert (out / "gvm" / "notes.txt").read_text() == "mine"  # was deleted with the whole gvm/ folder
    assert (out / "notes.txt").read_text() == "mine too"
    assert (out / "gvm" / "steady_state.csv").read_text() == "2"
    assert not (out / "gvm" / "frequency_response.csv").exists()  # the earlier run's, not written again


def test_an_owned_folder_not_written_again_loses_only_the_earlier_runs_files(tmp_path):
    out = tmp_path / "out"
    owned = ("pareto", "pareto.json")
    _run(out, {"pareto/results.csv": "1", "pareto/manifest.json": "1", "pareto.json": "1"}, owned)
    (out / "pareto" / "notes.txt").write_text("mine")
    _run(out, {"pareto.json": "2"}, owned)
    # the record of what rh-exudyn wrote there (now nothing) stays beside the user's file
    assert sorted(p.name for p in (out / "pareto").iterdir()) == [WRITTEN, "notes.txt"]
    _run(out, {"pareto.json": "3"}, owned)  # the user's file alone keeps the folder
    assert (out / "pareto" / "notes.txt").read_text() == "mine"


def test_a_file_where_the_outputs_need_a_folder_is_refused_before_anything_moves(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "gvm").write_text("a file of the user's")
    (out / "summary.json").write_text("old")
    with pytest.raises(SpecError, match=r"gvm exists as a file where the command writes a folder"):
        _run(out, {"summary.json": "new", "gvm/steady_state.csv": "1"})
    assert (out / "summary.json").read_text() == "old" and (out / "gvm").read_text() == "a file of the user's"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


# ------------------------------------------------------------ whole or not at all
def test_a_failure_removes_the_parent_folders_made_for_the_output(tmp_path):
    with pytest.raises(RuntimeError):
        with atomic_output_dir(tmp_path / "a" / "b" / "out"):
            raise RuntimeError("the run failed")
    assert list(tmp_path.iterdir()) == []


def test_a_failing_handling_simulate_leaves_no_folder(cli, tmp_path):
    # the radius is refused after the output folders are made (before any simulation)
    code, _, err = cli("handling", "compact_hatchback", "--simulate", "--constant-radius", "10",
                       "--out", tmp_path / "a" / "b" / "out", "--plot", tmp_path / "c" / "plots")
    assert code == 2
    assert_one_line_error(err, "--constant-radius")
    assert list(tmp_path.iterdir()) == []  # a/b and c were left behind


_CHILD = """
import sys, time
from pathlib import Path
sys.path.insert(0, {src!r})
from rh_exudyn.cli._common import atomic_output_dir

def run(args):
    with atomic_output_dir({target!r}) as tmp:
        (tmp / "part.csv").write_text("half")
        print("ready", flush=True)
        time.sleep(60)
    return 0

try:
    run(None)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    raise SystemExit(130)
"""


def test_sigterm_mid_write_leaves_no_temporary_folder(tmp_path):
    target = tmp_path / "sub" / "out"
    child = subprocess.Popen([sys.executable, "-c", _CHILD.format(src=SRC, target=str(target))],
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        hidden = [p.name for p in (tmp_path / "sub").iterdir()]
        assert len(hidden) == 1 and hidden[0].startswith(".out.")  # the temporary sibling, mid-run
        child.send_signal(signal.SIGTERM)
        code = child.wait(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
    assert code == 130
    assert list(tmp_path.iterdir()) == []  # no .out.* folder, no target, no sub/


@pytest.mark.slow  # a real handling run in a child process (~20 s); the mechanism is tested above in 2 s
def test_sigterm_during_handling_simulate_leaves_no_output(tmp_path):
    # the real command, killed mid-run: its temporary folders exist before the first simulation
    out = tmp_path / "run"
    child = subprocess.Popen([sys.executable, "-m", "rh_exudyn", "handling", "compact_hatchback", "--simulate",
                              "--out", str(out), "--plot", str(tmp_path / "plots")],
                             env={**os.environ, "PYTHONPATH": SRC}, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and child.poll() is None:
            names = [p.name for p in tmp_path.iterdir()]
            if any(n.startswith(".run.") for n in names) and any(n.startswith(".plots.") for n in names):
                break
            time.sleep(0.05)
        assert child.poll() is None, "the command finished before its temporary folders were seen"
        time.sleep(1.0)  # inside the simulation
        child.send_signal(signal.SIGTERM)
        code = child.wait(timeout=180)
    finally:
        if child.poll() is None:
            child.kill()
    assert code == 130 and "interrupted" in child.stderr.read()
    assert list(tmp_path.iterdir()) == []
