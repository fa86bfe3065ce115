"""Failing reproducers from a hostile review of the commands (analysis outputs into folders
that hold other files, outputs equal to inputs, resume/retry on edited folders, road and
option edge cases).  Each test states what the tool should do."""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_analyses_cli import results_folder, study_file  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
VEHICLE = REPO / "vehicles" / "compact_hatchback.yaml"
SCENARIOS = REPO / "scenarios"
MINI = Path(__file__).resolve().parent / "data" / "mini"


def _cli(*argv, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    env = {"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"}
    return subprocess.run([sys.executable, "-m", "rh_exudyn", *map(str, argv)], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=timeout)


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# --------------------------------------------------------------------------------------
# analysis commands: an --out folder that holds the user's files
# --------------------------------------------------------------------------------------

def test_robustness_keeps_a_users_own_baseline_folder_in_out(tmp_path):
    """``robustness --out PROJ --simulate 0`` where PROJ already has the user's own folder
    ``baseline/`` (a common name; never written by rh-exudyn, no record in it): the
    folder is removed whole (``_remove_stale_folder``: 'a folder without a record ... is
    removed whole'), the user's notes with it.  README: 'never a file you put there'."""
    study = study_file(tmp_path, [{"factor": "x2", "value": "5 %", "distribution": "uniform"}])
    folder = results_folder(tmp_path, study)
    proj = tmp_path / "proj"
    (proj / "baseline").mkdir(parents=True)
    (proj / "baseline" / "notes.txt").write_text("my notes\n")
    r = _cli("robustness", folder, "--out", proj, "--simulate", "0", "--samples", "200", "--no-plots", "--quiet")
    assert r.returncode == 0, r.stderr
    assert (proj / "baseline" / "notes.txt").read_text() == "my notes\n", "the user's own file was deleted"


def test_pareto_keeps_a_users_own_pareto_folder_in_out(tmp_path):
    """The same for ``pareto --confirm 0``: a user's ``pareto/ideas.txt`` in --out is deleted."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    proj = tmp_path / "proj"
    (proj / "pareto").mkdir(parents=True)
    (proj / "pareto" / "ideas.txt").write_text("mine\n")
    r = _cli("pareto", folder, "--out", proj, "--confirm", "0", "--no-plots", "--quiet")
    assert r.returncode == 0, r.stderr
    assert (proj / "pareto" / "ideas.txt").read_text() == "mine\n", "the user's own file was deleted"


def test_sensitivity_refuses_the_results_folder_as_out_like_pareto_and_robustness(tmp_path):
    """``pareto`` and ``robustness`` refuse ``--out RESULTS_DIR``; ``sensitivity`` writes into
    it and replaces the study's ``report.html`` with a sensitivity-only page (title
    'rh-exudyn sensitivity: ...'): the study's report is lost."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    (folder / "report.html").write_text("<html>the study's report</html>\n")
    before = _tree(folder)
    r = _cli("sensitivity", folder, "--out", folder, "--samples", "64", "--no-plots")
    assert (folder / "report.html").read_text() == "<html>the study's report</html>\n", \
        "the study's report.html was replaced by the sensitivity page"
    assert r.returncode == 2 and "--out" in r.stderr and "Traceback" not in r.stderr
    assert _tree(folder) == before


# --------------------------------------------------------------------------------------
# an output path equal to an input file
# --------------------------------------------------------------------------------------

def _ratings(path: Path) -> None:
    rng = np.random.default_rng(1)
    aw, damp = rng.uniform(0.3, 1.6, 10), rng.uniform(200, 700, 10)
    grade = 9.2 - 3.1 * aw - 0.0021 * damp + rng.normal(0, 0.1, 10)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["metric", "seat_av", "damper_force_rms_front", "subjective_grade"])
        w.writerows(["harshness", a, d, g] for a, d, g in zip(aw, damp, grade))


def test_calibrate_ride_out_equal_to_the_ratings_does_not_overwrite_them(tmp_path):
    """``calibrate-ride r.csv --out r.csv`` (a slip of the tab key): the expert ratings are
    replaced by the grading YAML, exit 0.  Expected: exit 2 naming --out, ratings kept."""
    ratings = tmp_path / "r.csv"
    _ratings(ratings)
    before = ratings.read_bytes()
    r = _cli("calibrate-ride", ratings, "--out", ratings)
    assert ratings.read_bytes() == before, "the ratings file was overwritten by the grading"
    assert r.returncode == 2 and "--out" in r.stderr and "Traceback" not in r.stderr


def test_design_out_equal_to_the_study_does_not_overwrite_it(tmp_path):
    """``design study.yaml --out study.yaml``: the study file is replaced by the design CSV
    ('wrote study.yaml', exit 0); every later command on it fails."""
    study = study_file(tmp_path)
    before = study.read_bytes()
    r = _cli("design", study, "--out", study)
    assert study.read_bytes() == before, "the study file was overwritten by the design CSV"
    assert r.returncode == 2 and "--out" in r.stderr


def test_design_out_to_a_fifo_is_refused_not_blocking(tmp_path):
    """Input FIFOs are refused ('not a file'); ``design --out FIFO`` blocks forever in
    open() (no reader)."""
    fifo = tmp_path / "design.csv"
    os.mkfifo(fifo)
    try:
        r = _cli("design", MINI / "study.yaml", "--out", fifo, timeout=20)
    except subprocess.TimeoutExpired:
        pytest.fail("design --out FIFO blocked (no error)")
    assert r.returncode == 2 and str(fifo) in r.stderr


# --------------------------------------------------------------------------------------
# doe --resume --retry-failed
# --------------------------------------------------------------------------------------

HEADER = ["run_id", "status", "error", "f_optimisation"]


def _write(path: Path, rows) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def test_retry_failed_leaves_a_users_own_results_copy_in_a_subfolder_alone(tmp_path):
    """``set_failed_aside`` rewrites every ``results.csv`` found by ``rglob`` under --out: a
    backup the user keeps in ``DIR/my_backup/results.csv`` loses its failed rows (and gets a
    results.failed.csv and a results.lock beside it).  Only the batch's own stage folders
    should be touched."""
    from rh_exudyn.study.results import set_failed_aside

    out = tmp_path / "run"
    rows = [HEADER, ["1", "ok", "", "5.0"], ["2", "failed", "boom", ""]]
    _write(out / "results.csv", rows)
    _write(out / "my_backup" / "results.csv", rows)
    before = (out / "my_backup" / "results.csv").read_bytes()
    set_failed_aside(out)
    assert (out / "my_backup" / "results.csv").read_bytes() == before, "the user's backup was rewritten"
    assert sorted(p.name for p in (out / "my_backup").iterdir()) == ["results.csv"]


def test_retry_failed_does_not_glue_a_row_onto_a_torn_results_failed_csv(tmp_path):
    """A results.failed.csv from an earlier retry whose last line is torn (no newline: a
    full disk, a kill): the next retry appends its failed row on the same line, one
    corrupt row of 2 x the cells (nothing says so)."""
    from rh_exudyn.study.results import set_failed_aside

    out = tmp_path / "run"
    _write(out / "results.csv", [HEADER, ["1", "ok", "", "5.0"], ["2", "failed", "boom", ""]])
    (out / "results.failed.csv").write_text("run_id,status,error,f_optimisation\n3,failed,ea")
    try:
        set_failed_aside(out)
    except Exception as exc:  # a clear refusal is fine too
        assert "results.failed.csv" in str(exc)
        return
    rows = list(csv.reader((out / "results.failed.csv").open(newline="")))
    assert all(len(r) == len(HEADER) for r in rows), f"rows of {[len(r) for r in rows]} cells"


# --------------------------------------------------------------------------------------
# ride: a measured CSV road driven far past its end
# --------------------------------------------------------------------------------------

def test_ride_csv_road_driven_past_its_end_is_refused_like_opencrg(tmp_path):
    """docs/roads.md refuses an OpenCRG run longer than its section ('beyond the last cross
    section the profile is flat ... a flat road nobody measured').  A measured CSV road of
    20 m driven for 30 s at 36 km/h (300 m: 280 m of invented flat road) runs with exit 0;
    its a_w is diluted from ~1 to 0.33 m/s^2 and its grade improves accordingly."""
    x = np.arange(0.0, 20.0 + 1e-9, 0.01)
    z = 0.01 * np.sin(2 * np.pi * x / 2.0)
    road = tmp_path / "road.csv"
    road.write_text("x,z_left,z_right\n" + "".join(f"{a},{b},{b}\n" for a, b in zip(x, z)))
    r = _cli("ride", VEHICLE, "--road-csv", road, "--speed", "36", "--duration", "30", "--json")
    assert r.returncode == 2, "a 20 m measured road driven for 300 m was accepted"
    assert "--duration" in r.stderr or "duration" in r.stderr


def test_ride_duration_option_error_names_the_option_not_the_scenario_file():
    """``ride ... cats_eyes.yaml --duration 1e6``: the error is
    'scenarios/cats_eyes.yaml: duration: 1e+06 s ...', blaming a key of the file the user
    did not write; the value came from --duration."""
    r = _cli("ride", VEHICLE, SCENARIOS / "cats_eyes.yaml", "--duration", "1e6")
    assert r.returncode == 2
    assert "--duration" in r.stderr, r.stderr


# --------------------------------------------------------------------------------------
# rsm / predict / events: numbers and messages
# --------------------------------------------------------------------------------------

def test_rsm_refuses_a_response_that_overflows_the_fit(tmp_path):
    """One edited row with f_optimisation = 1e300 (finite, so the reader takes it): the fit
    overflows (numpy RuntimeWarnings on stderr), R^2 'n/a', every term eliminated and a
    300-digit intercept printed, exit 0.  Expected: exit 2 naming the file and column."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    rows = list(csv.reader((folder / "results.csv").open(newline="")))
    col = rows[0].index("f_optimisation")
    rows[5][col] = "1e300"
    _write(folder / "results.csv", rows)
    r = _cli("rsm", folder / "results.csv")
    assert "RuntimeWarning" not in r.stderr and "Traceback" not in r.stderr
    assert r.returncode == 2 and "f_optimisation" in r.stderr


def test_rsm_alpha_error_names_the_option_not_the_results_file(tmp_path):
    """``rsm results.csv --alpha 0``: 'results.csv: alpha: The 'alpha' parameter must be a
    float in (0, 1). Got 0.0 instead.' -- it blames a key of the file; calibrate-ride says
    '--alpha: expected 0 < alpha < 1, got 0'."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    r = _cli("rsm", folder / "results.csv", "--alpha", "0")
    assert r.returncode == 2
    assert "--alpha" in r.stderr, r.stderr


def test_predict_range_error_shows_the_value_given_not_a_rounded_one(tmp_path):
    """``predict --set x2=22.0000001`` with the fitted range 18 .. 22 N/mm: refused as
    'found 22 N/mm' -- a value inside the range it states."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    r = _cli("predict", folder, "--set", "x2=22.0000001")
    assert r.returncode == 2
    assert "found 22 N/mm" not in r.stderr, r.stderr


def test_events_runs_a_repeated_ballast_once_like_evaluate():
    """``events --ballast gvm --ballast gvm``: '5 proving-ground events at 2 ballast(s)' and
    every row twice; ``evaluate`` with the same options runs gvm once."""
    r = _cli("events", VEHICLE, "--ballast", "gvm", "--ballast", "gvm")
    assert r.returncode == 0, r.stderr
    assert "at 1 ballast(s)" in r.stdout, r.stdout.splitlines()[0]


# --------------------------------------------------------------------------------------
# comfort: --settle and --column
# --------------------------------------------------------------------------------------

def _record(path: Path) -> Path:
    t = np.arange(0.0, 10.0, 0.001)
    path.write_text("t,seat_az\n" + "".join(f"{x},{y}\n" for x, y in zip(t, np.sin(2 * np.pi * 5 * t))))
    return path


def test_comfort_a_huge_settle_is_an_input_error_not_an_overflow_traceback(tmp_path):
    """``comfort FILE --settle 1e308``: finite and >= 0, so it passes the check, then
    ``int(round(settle * fs))`` raises OverflowError: a traceback, exit 1.  ``--settle 1e20``
    gives the proper 'dropping ... leaves 0 s' error."""
    r = _cli("comfort", _record(tmp_path / "rec.csv"), "--settle", "1e308")
    assert "Traceback" not in r.stderr, r.stderr.splitlines()[-1]
    assert r.returncode == 2 and "--settle" in r.stderr


def test_comfort_refuses_the_time_column_as_the_acceleration(tmp_path):
    """``comfort FILE --column t`` assesses the time base as an acceleration (a_w of a ramp,
    'not uncomfortable'), exit 0."""
    r = _cli("comfort", _record(tmp_path / "rec.csv"), "--column", "t")
    assert r.returncode == 2 and "--column" in r.stderr, r.stdout[:200]


def test_an_output_folder_that_is_a_file_is_refused_before_the_work(tmp_path, monkeypatch, capsys):
    """``correlate --out EXISTING_FILE`` simulated for 38 s (``--points 0``) before refusing the
    file as the output folder: every command with an output folder refuses it before its work."""
    from rh_exudyn.cli import main
    from rh_exudyn.study import correlate

    def no_work(*args, **kwargs):
        raise AssertionError("the simulations ran before --out was checked")

    monkeypatch.setattr(correlate, "correlate_study", no_work)
    out = tmp_path / "taken.txt"
    out.write_text("the user's file\n")
    assert main(["correlate", str(MINI / "study.yaml"), "--points", "0", "--out", str(out)]) == 2
    assert "the output path exists and is not a folder" in capsys.readouterr().err
    assert out.read_text() == "the user's file\n"


def test_retry_failed_refuses_a_results_file_that_is_not_text(tmp_path):
    """A results.csv with bytes that are not UTF-8: one error line naming it, nothing rewritten."""
    from rh_exudyn.errors import SpecError
    from rh_exudyn.study.results import set_failed_aside

    out = tmp_path / "run"
    _write(out / "results.csv", [HEADER, ["1", "ok", "", "5.0"], ["2", "failed", "boom", ""]])
    before = (out / "results.csv").read_bytes() + b"\xff\xfe\n"
    (out / "results.csv").write_bytes(before)
    with pytest.raises(SpecError, match="expected a UTF-8 text file") as info:
        set_failed_aside(out)
    assert info.value.file == str(out / "results.csv")
    assert (out / "results.csv").read_bytes() == before and not (out / "results.failed.csv").exists()
