"""Batch execution: results file contract, failures inside a batch, resume after a kill,
process pool and Dask LocalCluster giving the same rows as a serial run."""

from __future__ import annotations

import csv
import dataclasses
import json
import multiprocessing
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import assert_one_line_error
from rh_exudyn.cli import main
from rh_exudyn.cli.doe import execute
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.study.pipeline import load_study

DATA = Path(__file__).resolve().parent / "data" / "mini"
STUDY = DATA / "study.yaml"
N_RUNS = 16  # 2^3 full factorial crossed with two ballasts


def absolute_paths(data: dict) -> dict:
    """A study dict whose relative paths are made absolute (bundled names stay names)."""
    def fix(p):
        return p if "/" not in p and not p.endswith(".yaml") else str((DATA / p).resolve())
    for key in ("vehicle", "targets", "grading"):
        data[key] = fix(data[key])
    data["events"] = [fix(e) for e in data["events"]]
    return data


def read_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def serial_out(tmp_path_factory):
    """A finished serial batch of the mini study (do not modify: copy it)."""
    out = tmp_path_factory.mktemp("serial") / "run"
    _, _, summary = execute(load_study(STUDY), out, executor="serial", quiet=True)
    assert summary["failures"] == 0
    assert summary["workers"] == 1  # a serial batch says so (it used to report the cores)
    return out


@pytest.fixture(scope="module")
def serial_rows(serial_out):
    return read_rows(serial_out / "results.csv")


@pytest.fixture
def copy_of(serial_out, tmp_path):
    """A private copy of the finished serial batch folder."""
    def make(name="copy"):
        return Path(shutil.copytree(serial_out, tmp_path / name))
    return make


def _responses(rows):
    return {int(r["run_id"]): (r["status"], float(r["f_optimisation"])) for r in rows}


def test_results_file_contract(serial_rows, tmp_path):
    rows = serial_rows
    assert len(rows) == N_RUNS
    assert sorted(int(r["run_id"]) for r in rows) == list(range(1, N_RUNS + 1))
    for col in ("run_id", "ballast", "coded_x2", "coded_x4", "coded_x7", "coded_ballast", "x2_N_per_mm",
                "x4_mm", "x7_percent", "f_optimisation", "f_ride", "f_handling", "grade_harshness",
                "score_roll_gradient_deg_per_g", "roll_gradient_deg_per_g", "status", "error", "wall_time"):
        assert col in rows[0], col
    for r in rows:
        assert r["status"] == "ok" and r["error"] == ""
        assert 0.0 <= float(r["f_optimisation"]) <= 10.0
        # natural values follow the coded ones through the factor's own conversion
        assert float(r["x2_N_per_mm"]) == pytest.approx(20.0 + 2.0 * float(r["coded_x2"]), abs=1e-9)  # N/mm
        assert float(r["x7_percent"]) == pytest.approx(20.0 * float(r["coded_x7"]), abs=1e-9)  # %
        assert r["ballast"] == ("gvm" if float(r["coded_ballast"]) > 0 else "kerb_2front")
    # ballast is the dominant noise: GVM evaluates lower on average (paper Table 4: -0.50)
    f = np.array([float(r["f_optimisation"]) for r in rows])
    b = np.array([float(r["coded_ballast"]) for r in rows])
    assert f[b > 0].mean() < f[b < 0].mean()


def test_manifest_records_versions_hashes_and_design(serial_out):
    man = json.loads((serial_out / "manifest.json").read_text())
    for key in ("version", "exudyn", "numpy", "inputs", "seeds", "design"):
        assert key in man
    assert set(man["inputs"]) >= {"study", "vehicle", "targets", "grading"}
    # each recorded hash is the SHA-256 of the file it names, read here with hashlib
    import hashlib

    import exudyn

    for role, entry in man["inputs"].items():
        assert entry["sha256"] == hashlib.sha256(Path(entry["path"]).read_bytes()).hexdigest(), role
    study = load_study(STUDY)
    assert Path(man["inputs"]["study"]["path"]).resolve() == STUDY.resolve()
    assert Path(man["inputs"]["vehicle"]["path"]).resolve() == Path(study.vehicle_path).resolve()
    assert man["exudyn"] == exudyn.__version__ and man["numpy"] == np.__version__
    assert man["design"]["n_runs"] == N_RUNS
    assert man["results_format"] == 2 and man["columns"][:4] == ["run_id", "std_order", "ballast", "coded_x2"]
    assert [f["name"] for f in man["factors"]] == ["x2", "x4", "x7"]


def test_failure_inside_a_batch_is_recorded_and_the_batch_goes_on(tmp_path):
    # a study file cannot ask for a negative spring any more (its levels are range-checked
    # at load time, see test_schema.py); a study built in code still can, and the batch
    # must record the bad runs and go on
    study = load_study(STUDY)
    bad = dataclasses.replace(study.factors[0], low=-10e3)  # coded -1 gives a negative front spring
    study = dataclasses.replace(study, factors=(bad,) + study.factors[1:])
    _, _, summary = execute(study, tmp_path / "out", executor="serial", quiet=True)
    rows = read_rows(tmp_path / "out" / "results.csv")
    assert len(rows) == N_RUNS and summary["failures"] == N_RUNS // 2
    for r in rows:
        if float(r["coded_x2"]) < 0:
            assert r["status"] == "failed"
            assert "front.spring.rate" in r["error"] and "expected a value >= 1000" in r["error"]
            assert r["f_optimisation"] == "nan"
        else:
            assert r["status"] == "ok"


def test_existing_results_need_resume(copy_of, capsys):
    out = copy_of()
    code = main(["doe", str(STUDY), "--out", str(out), "--executor", "serial", "--quiet"])
    assert code == 2
    assert_one_line_error(capsys.readouterr().err, "results.csv exists; resume this batch or choose another "
                          "output folder")


def test_resume_after_sigkill_has_every_run_exactly_once(tmp_path, serial_rows):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "rh_exudyn", "doe", str(STUDY), "--out", str(out), "--executor", "serial",
           "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    results = out / "results.csv"
    deadline = time.time() + 120
    while time.time() < deadline:
        if results.exists() and results.read_text().count("\n") >= 4:  # header + 3 finished runs
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = read_rows(results)
    assert 3 <= len(before) < N_RUNS, "the kill must land mid-batch"
    # a torn last line (as a kill mid-write could leave) must be dropped, not duplicated
    with open(results, "a") as fh:
        fh.write("999,1,kerb_2front,1.0,")
    assert main(["doe", str(STUDY), "--out", str(out), "--executor", "serial", "--resume", "--quiet"]) == 0
    after = read_rows(results)
    ids = [int(r["run_id"]) for r in after]
    assert sorted(ids) == list(range(1, N_RUNS + 1))  # each finished run exactly once
    # rows written before the kill are kept as they were
    assert {int(r["run_id"]): r for r in after if int(r["run_id"]) in {int(b["run_id"]) for b in before}} == \
        {int(b["run_id"]): b for b in before}
    # and the resumed batch gives the serial run's responses (deterministic model)
    assert _responses(after) == _responses(serial_rows)


def test_resume_refuses_changed_inputs(tmp_path):
    out = tmp_path / "run"
    study = tmp_path / "study.yaml"
    data = absolute_paths(yaml.safe_load(STUDY.read_text()))
    study.write_text(yaml.safe_dump(data))
    execute(load_study(study), out, executor="serial", quiet=True)
    data["description"] = "edited"
    study.write_text(yaml.safe_dump(data))
    with pytest.raises(Exception, match="changed since the batch started"):
        execute(load_study(study), out, executor="serial", resume=True, quiet=True)


def test_process_pool_equals_serial(tmp_path, serial_rows):
    out = tmp_path / "pool"
    execute(load_study(STUDY), out, executor="process", workers=2, quiet=True)
    assert _responses(read_rows(out / "results.csv")) == _responses(serial_rows)


@pytest.mark.slow  # a local Dask cluster costs ~18 s of start-up; run with -m slow
def test_dask_local_cluster_equals_process_pool(tmp_path, serial_rows):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    execute(load_study(STUDY), out, executor="dask", workers=2, quiet=True)
    assert _responses(read_rows(out / "results.csv")) == _responses(serial_rows)


@pytest.mark.slow  # ~30 s; the study command end to end is also run planted (test_analyses_cli) and on a small car (test_recommend_study)
def test_small_study_end_to_end(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["study", str(STUDY), "--out", str(out), "--executor", "serial", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "Table 4" in text and "Table 5" in text and "Table 6" in text and "confirmation" in text
    for name in ("report.md", "results.csv", "manifest.json", "study.json", "pareto.png",
                 "predicted_vs_simulated.png", "main_effects.png", "noise_interactions.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "study.json").read_text())
    # the ballast main effect dominates and is negative (GVM is worse), as in the paper
    terms = summary["surface"]["terms"]
    assert terms["ballast"] < 0 and abs(terms["ballast"]) == max(abs(v) for k, v in terms.items() if k != "Intercept")
    # confirmation: the simulated optimum is no worse than the simulated baseline (within
    # the surface's own accuracy, Table 5 mean absolute difference)
    conf = summary["confirmation"]
    tol = summary["surface"]["accuracy"]["mean_abs"]
    assert conf["optimum_mean"] >= conf["baseline_mean"] - tol
    # and the surface predicted the optimum's simulated value within its largest error
    acc = summary["surface"]["accuracy"]
    for level, sim in conf["optimum"].items():
        pred = summary["optimum"]["predicted_per_noise"][level]
        assert acc["max_neg"] - 1e-9 <= pred - sim <= acc["max_pos"] + 1e-9 + tol


def test_significant_curvature_adds_axial_points_and_quadratic_terms(centre_study):
    out = centre_study
    summary = json.loads((out / "study.json").read_text())
    assert summary["curvature"]["significant"] and summary["augmented_with_axial_points"]
    rows = read_rows(out / "results.csv")
    # 2^3 x 2 ballasts + 2 centres x 2 + 2k = 6 axial points x 2 ballasts
    assert len(rows) == 16 + 4 + 12 and len({r["run_id"] for r in rows}) == len(rows)
    axial = [r for r in rows if sum(abs(float(r[f"coded_{f}"])) for f in ("x2", "x4", "x7")) == 1.0]
    assert len(axial) == 12
    # with three levels per factor the pure quadratic terms were candidates of the fit
    log = summary["surface"].get("elimination", [])
    terms = set(summary["surface"]["terms"]) | {step["term"] for step in log if isinstance(step, dict) and "term" in step}
    assert any(t.endswith("^2") for t in terms)
    assert "axial points were run" in (out / "report.md").read_text()


def test_optimise_confirm_simulates_the_optimum(copy_of, capsys, serial_rows):
    out = copy_of()
    assert main(["optimise", str(out / "results.csv"), "--confirm", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    conf = data["confirmation"]
    assert set(conf["baseline"]) == {"kerb_2front", "gvm"}
    # the baseline (coded 0) is not a design point of the 2^3 factorial; its simulated
    # value must still lie within the range the batch saw at each ballast
    for level, value in conf["baseline"].items():
        seen = [float(r["f_optimisation"]) for r in serial_rows if r["ballast"] == level]
        assert min(seen) - 0.5 <= value <= max(seen) + 0.5
    assert conf["gain"] == pytest.approx(conf["optimum_mean"] - conf["baseline_mean"], abs=1e-12)
    # the simulated optimum is the optimum's car evaluated on its own: a vehicle file with the
    # optimum's natural values written in (tests/data/mini/study.yaml: x2 = 20 + 2 c N/mm,
    # x4 = 20 + 2 c mm, x7 = damper scale 1 + 0.2 c), run by `rh-exudyn evaluate` on the
    # study's events
    c = data["coded"]
    car = yaml.safe_load(open(load_study(STUDY).vehicle_path).read())
    car["axles"]["front"]["spring"]["rate"] = f"{20.0 + 2.0 * c['x2']!r} N/mm"
    car["axles"]["front"]["anti_roll"]["diameter"] = f"{20.0 + 2.0 * c['x4']!r} mm"
    car["axles"]["front"]["damper"]["scale"] = 1.0 + 0.2 * c["x7"]
    vehicle_file = out / "optimum_vehicle.yaml"
    vehicle_file.write_text(yaml.safe_dump(car, sort_keys=False))
    assert main(["evaluate", str(vehicle_file), "--scenarios", str(DATA), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)["by_ballast"]
    assert set(conf["optimum"]) == {"kerb_2front", "gvm"}
    for level, value in conf["optimum"].items():
        assert value == pytest.approx(evaluated[level]["f_optimisation"], abs=1e-6), level
    assert conf["optimum_mean"] == pytest.approx(np.mean([evaluated[b]["f_optimisation"] for b in conf["optimum"]]),
                                                 abs=1e-6)
    # no manifest, no confirmation: a clear error
    (out / "manifest.json").unlink()
    assert main(["optimise", str(out / "results.csv"), "--confirm"]) == 2
    assert "manifest.json" in capsys.readouterr().err


# --------------------------------------------------------------------------- resume refusals


def _doe(out, *extra):
    return main(["doe", str(STUDY), "--out", str(out), "--executor", "serial", "--quiet", *extra])


def _edit_results(out, edit):
    path = out / "results.csv"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(edit(lines))


@pytest.mark.parametrize("damage, fragments", [
    (lambda out: (out / "manifest.json").unlink(), ("manifest.json", "no manifest.json", "resuming is refused")),
    (lambda out: (out / "manifest.json").write_text("{ truncated"), ("manifest.json", "not valid JSON (line 1")),
    (lambda out: (out / "results.csv").write_text(""), ("results.csv", "the file is empty (0 bytes")),
    (lambda out: _edit_results(out, lambda ls: "".join(ls[1:])), ("results.csv", "line 1: the header is not")),
    (lambda out: _edit_results(out, lambda ls: "".join(ls[:5]) + "#garbage\n" + "".join(ls[5:])),
     ("results.csv", "line 6: expected", "cells, found 1")),
    (lambda out: _edit_results(out, lambda ls: ls[0] + re.sub(r"^\d+", "7.5", ls[1]) + "".join(ls[2:])),
     ("results.csv: run_id: line 2: expected an integer run id, found '7.5'",)),
    (lambda out: _edit_results(out, lambda ls: "".join(ls) + ls[3]), ("run_id", "line 18: run", "already on line 4")),
])
def test_resume_refuses_a_folder_it_cannot_continue_exactly(copy_of, cli, damage, fragments):
    # before: a missing manifest resumed blindly, bad JSON or a bad run_id gave a traceback, and
    # the rows after a garbage line were dropped and rerun
    out = copy_of()
    damage(out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.name != "results.lock"}
    code, _, err = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 2
    assert_one_line_error(err, *fragments)
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.name != "results.lock"}
    assert after == before  # nothing rewritten, nothing run


def _edit_cells(out, line, **cells):
    """Set cells of one data line (file line number, header = 1) of results.csv."""
    path = out / "results.csv"
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    head = rows[0]
    for col, value in cells.items():
        rows[line - 1][head.index(col)] = value(rows[line - 1][head.index(col)]) if callable(value) else value
    with open(path, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def _as_centre_point(out):
    """Line 4 rewritten as a centre point of another study, keeping its run id."""
    _edit_cells(out, 4, coded_x2="0.0", coded_x4="0.0", coded_x7="0.0", x2_N_per_mm="20.0", x4_mm="20.0",
                x7_percent="0.0")


@pytest.mark.parametrize("damage, column, line", [
    (_as_centre_point, "coded_x2", 4),
    (lambda out: _edit_cells(out, 3, std_order=lambda v: str(int(v) % 16 + 1)), "std_order", 3),
    (lambda out: _edit_cells(out, 5, ballast=lambda v: "gvm" if v == "kerb_2front" else "kerb_2front"),
     "ballast", 5),
    (lambda out: _edit_cells(out, 6, coded_x2=lambda v: repr(-float(v))), "coded_x2", 6),
    (lambda out: _edit_cells(out, 7, coded_ballast=lambda v: repr(-float(v))), "coded_ballast", 7),
    # 1e-6 of the 4 N/mm range: far above the stated tolerance (1e-9 of the range)
    (lambda out: _edit_cells(out, 8, x2_N_per_mm=lambda v: repr(float(v) + 4e-6)), "x2_N_per_mm", 8),
    (lambda out: _edit_cells(out, 9, f_optimisation="banana"), "f_optimisation", 9),
])
def test_resume_refuses_rows_that_contradict_the_design(copy_of, cli, damage, column, line):
    # before: these rows were kept as finished runs; a resumed study then fitted a design it never ran
    out = copy_of()
    damage(out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.name != "results.lock"}
    code, _, err = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 2
    assert_one_line_error(err, "results.csv", f": {column}: line {line}:")
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.name != "results.lock"}
    assert after == before


def test_resume_accepts_display_values_within_the_tolerance(copy_of, cli):
    # 1e-12 of the 4 N/mm range (a reformatted number) is inside the 1e-9-of-range tolerance
    out = copy_of()
    _edit_cells(out, 8, x2_N_per_mm=lambda v: repr(float(v) + 4e-12))
    code, text, err = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 0, err
    assert f"0 run now, {N_RUNS} already done" in text


def test_an_unreachable_scheduler_leaves_no_folder(tmp_path, cli):
    # before: the --out folder was created with its results.lock, then the connection failed
    # (without dask installed the refusal is "needs dask.distributed", also before the folder);
    # a closed port times out after the client's 10 s, an unknown scheme fails at once
    for command, address in (("doe", "tcp://127.0.0.1:9"), ("study", "nonsense://127.0.0.1:9")):
        out = tmp_path / f"new_{command}"
        code, _, err = cli(command, STUDY, "--out", out, "--executor", "dask", "--scheduler", address, "--quiet")
        assert code == 2
        assert_one_line_error(err, "dask")
        assert not out.exists()


def test_rsm_and_optimise_refuse_a_folder_a_batch_is_writing(copy_of, cli):
    # before: both printed a full report from the rows written so far, with exit 0
    out = copy_of()
    proc = subprocess.Popen([sys.executable, "-c", HOLD_BATCH, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        for command in ("rsm", "optimise"):
            code, text, err = cli(command, out / "results.csv")
            assert code == 2 and text == ""
            assert_one_line_error(err, str(out), f"in use by a running batch (pid {proc.pid}")
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    code, _, err = cli("rsm", out / "results.csv")  # the lock died with its holder
    assert code == 0 and err == ""


def test_rsm_and_optimise_warn_about_an_incomplete_batch(copy_of, cli):
    out = copy_of()
    _edit_results(out, lambda ls: "".join(ls[:13]))  # header + 12 of the 16 runs
    for command in ("rsm", "optimise"):
        code, text, err = cli(command, out / "results.csv")
        assert code == 0 and "Table 4" in text
        assert f"12 of {N_RUNS} runs of the design" in err and "manifest.json" in err


def test_resume_refuses_a_format_1_folder(copy_of, cli):
    out = copy_of()
    man = json.loads((out / "manifest.json").read_text())
    del man["results_format"]
    (out / "manifest.json").write_text(json.dumps(man))
    code, _, err = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 2
    assert_one_line_error(err, "manifest.json: results_format: written in results format 1",
                          "run the batch again into a new --out")


def test_a_complete_folder_resumes_without_running(copy_of, cli, serial_rows):
    out = copy_of()
    code, text, _ = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 0 and f"{N_RUNS} runs: 0 run now, {N_RUNS} already done" in text
    assert read_rows(out / "results.csv") == serial_rows


# --------------------------------------------------------------------------------- the lock

HOLD_BATCH = """
import sys, time
from rh_exudyn.study.results import FolderLock
with FolderLock(sys.argv[1]):
    print("locked", flush=True)
    time.sleep(60)
"""


def test_a_second_batch_on_a_locked_folder_is_refused(copy_of, cli):
    # before: two batches on one --out interleaved their rows (64 rows for 36 runs)
    out = copy_of()
    proc = subprocess.Popen([sys.executable, "-c", HOLD_BATCH, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        for extra in ((), ("--resume",)):
            code, _, err = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", *extra)
            assert code == 2
            assert_one_line_error(err, str(out), f"in use by another batch (pid {proc.pid}")
        for extra in ((), ("--resume",)):
            code, _, err = cli("study", STUDY, "--out", out, "--executor", "serial", "--quiet", *extra)
            assert code == 2
            assert_one_line_error(err, str(out), f"in use by another batch (pid {proc.pid}")
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    # the SIGKILLed holder leaves no stale lock
    code, _, _ = cli("doe", STUDY, "--out", out, "--executor", "serial", "--quiet", "--resume")
    assert code == 0


# --------------------------------------------------------------------- failures and interrupts


def _no_workers_left(timeout: float = 5.0) -> bool:
    """True once no child process is alive (a terminated worker can take a moment to be
    reaped on a loaded machine; a worker left computing would outlive this by far)."""
    import time

    end = time.monotonic() + timeout
    while multiprocessing.active_children():
        if time.monotonic() > end:
            return False
        time.sleep(0.05)
    return True


def test_a_batch_where_every_run_fails_exits_non_zero(tmp_path, monkeypatch, cli):
    # a study file cannot ask for a negative spring (its levels are range-checked at load time);
    # a study built in code still can: every level here gives a negative front spring
    study = load_study(STUDY)
    bad = dataclasses.replace(study.factors[0], low=-10e3, high=-5e3)
    study = dataclasses.replace(study, factors=(bad,) + study.factors[1:])
    # before: exit 0 with 16 failed rows
    with pytest.raises(SimulationError, match=rf"every run of the batch failed \({N_RUNS} of {N_RUNS};"):
        execute(study, tmp_path / "out", executor="serial", quiet=True)
    assert len(read_rows(tmp_path / "out" / "results.csv")) == N_RUNS  # the rows say why
    # through the command line: exit 3, one line
    from rh_exudyn.cli import doe as cli_doe

    monkeypatch.setattr(cli_doe, "load_study", lambda path: study)
    code, _, err = cli("doe", STUDY, "--out", tmp_path / "out2", "--executor", "serial", "--quiet")
    assert code == 3
    assert_one_line_error(err, f"every run of the batch failed ({N_RUNS} of {N_RUNS}", "front.spring.rate")


FAKE = '''
import os, sys, time
from pathlib import Path
from rh_exudyn.study import batch, results as rf
from rh_exudyn.study.factors import Factor

def fake_run(ctx, task):
    """Stands in for a simulation: marks who ran it, takes a while, or kills its worker."""
    (Path(MARKS) / f"{task.run_id}.{os.getpid()}").touch()
    if task.run_id == KILL_AT:
        os.kill(os.getpid(), 9)
    time.sleep(SLEEP)
    return {"run_id": task.run_id, "std_order": task.run_id, "noise_level": "a", "coded_noise": -1.0,
            "coded": list(task.coded), "responses": {"f_optimisation": 1.0}, "status": "ok", "error": "",
            "wall_time": SLEEP}

F = Factor("x1", "front.spring.rate", 1.0, 2.0)
LAYOUT = rf.Layout((F,), "noise", ("f_optimisation",))
CTX = batch.Context(None, (F,), (), None, None)
TASKS = [batch.Task(i, i, (1.0,), "a", -1.0) for i in range(1, N + 1)]

def run(out, workers=2, executor="process"):
    with rf.FolderLock(out):
        return batch.run_batch(CTX, TASKS, out, layout=LAYOUT, executor=executor, workers=workers, quiet=True)
'''


def _fake(tmp_path, monkeypatch, n=40, sleep=0.25, kill_at=-1):
    """The fake batch of FAKE, its run_task patched in for this test only (forked workers inherit it)."""
    from rh_exudyn.study import batch

    marks = tmp_path / "marks"
    marks.mkdir()
    ns = {}
    exec(FAKE.replace("MARKS", repr(str(marks))).replace("KILL_AT", str(kill_at))
         .replace("SLEEP", str(sleep)).replace("N + 1", str(n + 1)), ns)
    monkeypatch.setattr(batch, "run_task", ns["fake_run"])
    return ns, marks


def _started(marks):
    return {int(p.name.split(".")[0]): int(p.name.split(".")[1]) for p in marks.iterdir()}


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def test_workers_are_capped_to_the_tasks_and_cores(tmp_path, monkeypatch):
    ns, _ = _fake(tmp_path, monkeypatch, n=3, sleep=0.0)
    summary = ns["run"](tmp_path / "out", workers=64)
    # before: 64 worker processes for 3 runs
    assert summary["workers"] == min(3, os.cpu_count()) and summary["run_now"] == 3
    assert _no_workers_left()


def test_a_write_error_stops_the_pool_at_once_and_keeps_the_finished_rows(tmp_path, monkeypatch):
    import errno

    from rh_exudyn.study import results as rf

    ns, marks = _fake(tmp_path, monkeypatch, n=40, sleep=0.2)
    real, calls = rf.append_line, []

    def failing(path, text, create=False):
        calls.append(text)
        if len(calls) == 4:  # the header and two rows went through
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(path, text, create=create)

    monkeypatch.setattr(rf, "append_line", failing)
    with pytest.raises(SpecError, match=r"results.csv: cannot write \(No space left on device\); the pool was "
                                        r"stopped and 2 of 40 runs are in the file"):
        ns["run"](tmp_path / "out")
    assert len(read_rows(tmp_path / "out" / "results.csv")) == 2
    assert _no_workers_left()  # workers terminated, not left computing
    # before: the pool computed every remaining run (about 40 s of the paper study) first;
    # now nothing starts after the error (40 runs x 0.2 s on 2 workers would take 4 s)
    started = len(_started(marks))
    time.sleep(0.5)
    assert len(_started(marks)) == started < 20


def test_a_killed_pool_worker_is_one_clean_error(tmp_path, monkeypatch):
    ns, marks = _fake(tmp_path, monkeypatch, n=12, sleep=0.05, kill_at=5)
    # before: BrokenProcessPool traceback
    with pytest.raises(SimulationError, match="a pool worker process died .* resume the batch to continue"):
        ns["run"](tmp_path / "out")
    assert _no_workers_left()
    assert 5 not in {int(r["run_id"]) for r in read_rows(tmp_path / "out" / "results.csv")}


PARENT = FAKE + '''
import sys
batch.run_task = fake_run  # forked workers inherit it
run(sys.argv[1])
'''


@pytest.mark.parametrize("how", ["sigint", "sigterm", "sigkill"])
def test_interrupting_the_batch_keeps_rows_and_leaves_no_worker(tmp_path, how):
    marks = tmp_path / "marks"
    marks.mkdir()
    out = tmp_path / "out"
    script = PARENT.replace("MARKS", repr(str(marks))).replace("KILL_AT", "-1").replace("SLEEP", "0.25") \
        .replace("N + 1", "61")
    proc = subprocess.Popen([sys.executable, "-c", script, str(out)], stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.time() + 60
    while time.time() < deadline and not ((out / "results.csv").exists()
                                          and (out / "results.csv").read_text().count("\n") >= 4):
        time.sleep(0.02)
    if how == "sigint":  # Ctrl-C: the terminal signals the whole process group, workers included
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGTERM if how == "sigterm" else signal.SIGKILL)
    _, err = proc.communicate(timeout=30)
    workers = set(_started(marks).values())
    assert workers and proc.pid not in workers
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.05)
    assert not any(_alive(p) for p in workers), "orphaned pool workers"
    rows = read_rows(out / "results.csv")
    ids = [int(r["run_id"]) for r in rows]
    assert 3 <= len(ids) < 60 and len(set(ids)) == len(ids)
    assert len(_started(marks)) < 30  # stopped at once: 60 runs x 0.25 s on 2 workers take 7.5 s
    if how == "sigint":
        assert f"batch stopped: {len(ids)} of 60 runs" in err
        assert err.count("Traceback") == 1  # the script's own: the workers ignore Ctrl-C


def test_cli_arguments_are_one_line_errors(tmp_path, cli, copy_of):
    # (a design too large is refused by the study loader and by doe: test_schema.py, test_doe.py)
    code, _, err = cli("doe", STUDY, "--out", tmp_path / "o", "--workers", "0")
    assert code == 2 and "--workers: expected an integer >= 1, found 0" in err
    assert not (tmp_path / "o").exists()  # refused before the folder is touched
    out = copy_of()
    code, _, err = cli("rsm", out / "results.csv", "--factors", ",")
    assert code == 2  # before: a numpy traceback
    assert_one_line_error(err, "--factors: expected comma-separated factor columns, found ','")
    code, _, err = cli("optimise", out / "results.csv", "--seed", "-1")
    assert code == 2  # before: a numpy traceback
    assert_one_line_error(err, "--seed: expected an integer >= 0, found -1")
    pytest.importorskip("dask.distributed")
    code, _, err = cli("doe", STUDY, "--out", tmp_path / "d", "--executor", "dask", "--scheduler", "not an address")
    assert code == 2  # before: a traceback from distributed
    assert_one_line_error(err, "--scheduler: cannot connect to the dask scheduler 'not an address'")
    assert not (tmp_path / "d" / "results.csv").exists()


def test_optimise_confirm_refuses_an_edited_study(copy_of, cli, tmp_path):
    out = copy_of()
    man = json.loads((out / "manifest.json").read_text())
    # the study file the batch ran is edited afterwards: another car (a stiffer front spring)
    vehicle = yaml.safe_load(Path(_bundled("compact_hatchback")).read_text())
    vehicle["axles"]["front"]["spring"]["rate"] = "30 N/mm"
    (tmp_path / "stiff.yaml").write_text(yaml.safe_dump(vehicle))
    data = absolute_paths(yaml.safe_load(STUDY.read_text()))
    data["vehicle"] = str(tmp_path / "stiff.yaml")
    edited = tmp_path / "study.yaml"
    edited.write_text(yaml.safe_dump(data))
    man["inputs"]["study"]["path"] = str(edited)
    (out / "manifest.json").write_text(json.dumps(man))
    code, text, err = cli("optimise", out / "results.csv", "--confirm")
    # before: exit 0, the optimum of the old car "confirmed" on the new one
    assert code == 2 and text == ""
    assert_one_line_error(err, "manifest.json: inputs.study.sha256: input file(s) ['study', 'vehicle'] changed")
    (out / "manifest.json").write_text("[not json")
    code, _, err = cli("optimise", out / "results.csv", "--confirm")
    assert code == 2  # before: a JSONDecodeError traceback
    assert_one_line_error(err, "manifest.json: not valid JSON")


def _bundled(name):
    from rh_exudyn.files.bundled import find

    return find(name)


# ------------------------------------------------------------------ kill and resume a study


def _study_state(out):
    """What an interrupted-and-resumed study must reproduce: rows (without their wall time), the
    report with its wall times masked, and study.json without wall times."""
    rows = {int(r["run_id"]): {k: v for k, v in r.items() if k != "wall_time"}
            for r in read_rows(out / "results.csv")}
    report = re.sub(r"\d+(\.\d+)? s\b", "T s", (out / "report.md").read_text())
    summary = json.loads((out / "study.json").read_text())
    summary = {k: v for k, v in summary.items() if not k.endswith("wall_time")}
    return rows, report, summary


@pytest.fixture(scope="module")
def centre_study(tmp_path_factory):
    """The uninterrupted mini study with centre points (augmented with its axial points)."""
    out = tmp_path_factory.mktemp("centre") / "study"
    assert main(["study", str(DATA / "study_centre.yaml"), "--out", str(out), "--executor", "serial", "--quiet",
                 "--no-plots"]) == 0
    return out


def _run_until(cmd, results, n_lines):
    """Start ``cmd``, SIGKILL it once results.csv has ``n_lines`` lines; return the lines it had."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if results.exists() and results.read_text().count("\n") >= n_lines:
            break
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return results.read_text().count("\n")


@pytest.mark.slow  # ~50 s; the kill after the batch resumes to the same report in the default suite
def test_study_killed_in_base_runs_and_in_augmentation_resumes_to_the_same_report(tmp_path, centre_study):
    # 2^3 x 2 ballasts + 2 centres x 2 = 20 base runs, then 6 axial x 2 = 12 augmented runs
    study = DATA / "study_centre.yaml"
    out = tmp_path / "study"
    cmd = [sys.executable, "-m", "rh_exudyn", "study", str(study), "--out", str(out), "--executor", "serial",
           "--quiet", "--no-plots"]
    lines = _run_until(cmd, out / "results.csv", 1 + 4)
    assert 1 + 4 <= lines < 1 + 20, "the first kill must land in the base runs"
    lines = _run_until(cmd + ["--resume"], out / "results.csv", 1 + 20 + 2)
    assert 1 + 20 + 2 <= lines < 1 + 32, "the second kill must land in the augmentation"
    assert "augmented_runs" in json.loads((out / "manifest.json").read_text())["design"]
    # before: the resumed study fitted 26 of 32 runs, said "not augmented" and moved the optimum
    assert main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet", "--no-plots",
                 "--resume"]) == 0
    assert _study_state(out) == _study_state(centre_study)


def test_study_killed_after_its_batch_resumes_to_the_same_report(tmp_path, centre_study):
    out = Path(shutil.copytree(centre_study, tmp_path / "study"))
    # the kill came while the report was written: study.json gone, report.md torn
    (out / "study.json").unlink()
    text = (out / "report.md").read_text()
    (out / "report.md").write_text(text[: len(text) // 2])
    assert main(["study", str(DATA / "study_centre.yaml"), "--out", str(out), "--executor", "serial", "--quiet",
                 "--no-plots", "--resume"]) == 0
    assert _study_state(out) == _study_state(centre_study)


def _sleepy(ctx, item):  # a pool item that would take 30 s
    time.sleep(30.0)
    return item


def test_the_pool_stops_at_once_on_sigint_and_leaves_no_worker():
    """map_in_pool (the pool correlate shares with the batch): SIGINT 1 s in stops it long before
    the running items (30 s each) would end, and no worker process survives.  The bound, 20 s,
    leaves room for a loaded machine's pool start-up and termination."""
    import multiprocessing
    import os
    import signal
    import threading

    from rh_exudyn.study.batch import map_in_pool, stop_on_signals

    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    start = time.perf_counter()
    got = []
    with stop_on_signals(), pytest.raises(KeyboardInterrupt):
        map_in_pool(None, _sleepy, list(range(4)), got.append, 2)
    assert time.perf_counter() - start < 20.0 and got == []
    assert multiprocessing.active_children() == []


def test_retry_failed_runs_the_failed_runs_again_and_keeps_their_rows(tmp_path, monkeypatch, capsys):
    """`doe --resume --retry-failed`: a run that failed for a cause since removed completes; the
    failed rows move to results.failed.csv (nothing lost) and no run id appears twice."""
    from rh_exudyn.study import evaluate as ev
    from rh_exudyn.study.results import FAILED_FILE

    out = tmp_path / "out"
    real = ev.evaluate_ballast
    calls = {"n": 0}

    def flaky(*args, **kwargs):  # the first three runs fail (a cause outside the model: a full disk, a kill)
        calls["n"] += 1
        if calls["n"] <= 3:
            raise OSError("No space left on device")
        return real(*args, **kwargs)

    monkeypatch.setattr(ev, "evaluate_ballast", flaky)
    assert main(["doe", str(STUDY), "--out", str(out), "--executor", "serial", "--quiet"]) == 0
    first = read_rows(out / "results.csv")
    failed_ids = sorted(int(r["run_id"]) for r in first if r["status"] == "failed")
    assert len(failed_ids) == 3 and len(first) == N_RUNS
    capsys.readouterr()
    # without --resume it is refused, and nothing is touched
    assert main(["doe", str(STUDY), "--out", str(out), "--retry-failed", "--executor", "serial", "--quiet"]) == 2
    assert "expected --retry-failed with --resume" in capsys.readouterr().err
    assert read_rows(out / "results.csv") == first and not (out / FAILED_FILE).exists()
    # a plain resume keeps the failures; --retry-failed runs them again
    assert main(["doe", str(STUDY), "--out", str(out), "--resume", "--retry-failed", "--executor", "serial",
                 "--quiet"]) == 0
    assert "3 failed run(s) set aside in results.failed.csv" in capsys.readouterr().err
    rows = read_rows(out / "results.csv")
    ids = [int(r["run_id"]) for r in rows]
    assert sorted(ids) == sorted(int(r["run_id"]) for r in first) and len(set(ids)) == len(ids)
    assert all(r["status"] == "ok" for r in rows)
    aside = read_rows(out / FAILED_FILE)
    assert sorted(int(r["run_id"]) for r in aside) == failed_ids
    assert all("No space left on device" in r["error"] for r in aside)
    # the rows that were ok are kept as they were
    before_ok = {r["run_id"]: r for r in first if r["status"] == "ok"}
    assert all(next(r for r in rows if r["run_id"] == k) == v for k, v in before_ok.items())
