"""Batch execution: results file contract, failures inside a batch, resume after a kill,
process pool and Dask LocalCluster giving the same rows as a serial run."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from rh_exudyn.cli import main
from rh_exudyn.cli.doe import execute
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
def serial_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    _, _, summary = execute(load_study(STUDY), out, executor="serial", quiet=True)
    assert summary["failures"] == 0
    return read_rows(out / "results.csv")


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


def test_manifest_records_versions_hashes_and_design(tmp_path):
    out = tmp_path / "run"
    execute(load_study(STUDY), out, executor="serial", quiet=True)
    man = json.loads((out / "manifest.json").read_text())
    for key in ("version", "exudyn", "numpy", "inputs", "seeds", "design"):
        assert key in man
    assert set(man["inputs"]) >= {"study", "vehicle", "targets", "grading"}
    assert all(len(v["sha256"]) == 64 for v in man["inputs"].values())
    assert man["design"]["n_runs"] == N_RUNS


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


def test_existing_results_need_resume(tmp_path, capsys):
    out = tmp_path / "run"
    execute(load_study(STUDY), out, executor="serial", quiet=True)
    code = main(["doe", str(STUDY), "--out", str(out), "--executor", "serial", "--quiet"])
    assert code == 2
    assert "pass --resume" in capsys.readouterr().err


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


def test_dask_local_cluster_equals_process_pool(tmp_path, serial_rows):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    execute(load_study(STUDY), out, executor="dask", workers=2, quiet=True)
    assert _responses(read_rows(out / "results.csv")) == _responses(serial_rows)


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


def test_significant_curvature_adds_axial_points_and_quadratic_terms(tmp_path, capsys):
    study = DATA / "study_centre.yaml"
    out = tmp_path / "study"
    assert main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet"]) == 0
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


def test_optimise_confirm_simulates_the_optimum(tmp_path, capsys, serial_rows):
    out = tmp_path / "run"
    execute(load_study(STUDY), out, executor="serial", quiet=True)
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
    # no manifest, no confirmation: a clear error
    (out / "manifest.json").unlink()
    assert main(["optimise", str(out / "results.csv"), "--confirm"]) == 2
    assert "manifest.json" in capsys.readouterr().err
