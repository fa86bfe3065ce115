"""The results table: column names with units, coded/display conversion through the factors,
strict reading before a resume, table reading for a fit, manifest checks and the folder lock.
No simulation here: rows are written by the module itself from planted values."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study import results as rf
from rh_exudyn.study.factors import Factor

# paper Table 2 style factors: front spring 18-22 N/mm, front damping -20 % .. +20 % (relative),
# a bar diameter given in plain SI numbers (no unit in the study file)
SPRING = Factor("x2", "front.spring.rate", 18e3, 22e3, unit="N/mm", display_scale=1e3)
DAMPER = Factor("x7", "front.damper.scale", -0.2, 0.2, unit="%", display_scale=0.01, mode="relative")
BAR = Factor("x4", "front.anti_roll.diameter", 0.018, 0.022)
LAYOUT = rf.Layout(factors=(SPRING, DAMPER, BAR), noise_name="ballast",
                   response_names=("f_optimisation", "f_ride"))


def row(run_id, coded, coded_noise=-1.0, f=7.0, status="ok"):
    return {"run_id": run_id, "std_order": run_id, "noise_level": "gvm" if coded_noise > 0 else "kerb_2front",
            "coded_noise": coded_noise, "coded": coded, "responses": {"f_optimisation": f, "f_ride": f - 1},
            "status": status, "error": "" if status == "ok" else "bad\nlevel", "wall_time": 0.1}


def write(path: Path, rows, layout=LAYOUT) -> Path:
    rf.append_line(path, ",".join(layout.columns) + "\n", create=True)
    for r in rows:
        rf.append_line(path, layout.line(r))
    return path


def test_columns_carry_units_and_display_values_come_from_the_factors(tmp_path):
    assert LAYOUT.columns == [
        "run_id", "std_order", "ballast", "coded_x2", "coded_x7", "coded_x4", "coded_ballast",
        "x2_N_per_mm", "x7_percent", "x4_si", "f_optimisation", "f_ride", "status", "error", "wall_time"]
    line = LAYOUT.line(row(3, (0.5, -1.0, 1.0), 1.0))
    cells = dict(zip(LAYOUT.columns, line.rstrip("\n").split(",")))
    # 20 N/mm + 0.5 x 2 N/mm = 21 N/mm; -20 % damping; 22 mm bar in SI metres (hand values)
    assert float(cells["x2_N_per_mm"]) == pytest.approx(21.0, abs=1e-12)
    assert float(cells["x7_percent"]) == pytest.approx(-20.0, abs=1e-12)
    assert float(cells["x4_si"]) == pytest.approx(0.022, abs=1e-15)
    assert cells["ballast"] == "gvm" and cells["coded_ballast"] == "1.0"
    assert line.endswith("\n") and line.count("\n") == 1  # one whole line, an error's newline flattened
    assert "bad level" in LAYOUT.line(row(4, (0, 0, 0), status="failed"))
    assert rf.unit_slug("N s/m") == "N_s_per_m" and rf.unit_slug("kg m^2") == "kg_m2"


def test_reserved_names_and_collisions():
    assert {"run_id", "status", "f_optimisation", "wall_time"} <= rf.RESERVED_COLUMNS
    bad = Factor("status", "front.spring.rate", 1.0, 2.0)
    assert rf.name_collisions((bad,), "ballast") == ["'status' is a results column"]
    assert rf.name_collisions((SPRING,), "f_optimisation")
    assert rf.name_collisions((SPRING,), "ballast", ("grade_harshness",)) == []
    # a noise factor named like a factor's display column would make two columns of one name
    assert rf.name_collisions((SPRING,), "x2_N_per_mm") == ["column 'x2_N_per_mm' would appear twice"]


def test_read_table_rebuilds_display_factors(tmp_path):
    rows = [row(i + 1, (a, b, c), n, f=7 + 0.1 * a) for i, (a, b, c, n) in enumerate(
        np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 4).tolist())]
    rows[0]["status"] = "failed"
    path = write(tmp_path / "results.csv", rows)
    table = rf.read_table(path)
    assert table.factors == ("x2", "x7", "x4", "ballast")
    assert (table.n_total, table.n_excluded, table.y.size) == (16, 1, 15)
    assert table.units == {"x2": "N/mm", "x7": "%", "x4": ""}
    # SI inside: the rebuilt factor of x2 has the study's 18e3 .. 22e3 N/m
    assert table.display["x2"].low == pytest.approx(18e3) and table.display["x2"].high == pytest.approx(22e3)
    assert table.ranges["x7"] == pytest.approx((-20.0, 20.0))
    assert sorted(table.run_ids.tolist()) == list(range(2, 17))
    only = rf.read_table(path, run_ids=[2, 3, 4])
    assert only.n_total == 3 and sorted(only.run_ids.tolist()) == [2, 3, 4]


@pytest.mark.parametrize("text, match", [
    ("", "file is empty"),
    ("coded_x,f_optimisation\n1,2\n3,4,5\n", "line 3 has 3 cells; the header has 2"),
    ("coded_x,f_optimisation\n1,2\n-1\n", "line 3 has 1 cells"),
    ("coded_x,f_optimisation\n1,abc\n-1,2\n", "f_optimisation: non-numeric value 'abc' on line 2"),
])
def test_read_table_bad_files(tmp_path, text, match):
    path = tmp_path / "r.csv"
    path.write_text(text)
    with pytest.raises(SpecError, match=match):
        rf.read_table(path)


def test_read_table_refuses_a_run_twice(tmp_path):
    # before: two batches in one folder left duplicated runs and rsm fitted them all
    path = write(tmp_path / "results.csv", [row(1, (1, 1, 1)), row(2, (-1, -1, -1)), row(1, (1, 1, 1))])
    with pytest.raises(SpecError, match=r"run_id: run 1 appears twice \(lines 2 and 4\)"):
        rf.read_table(path)


def test_factors_option_needs_a_name(tmp_path):
    path = write(tmp_path / "results.csv", [row(1, (1, 1, 1)), row(2, (-1, -1, -1))])
    with pytest.raises(SpecError, match=r"factors: expected comma-separated factor columns, found ','"):
        rf.read_table(path, factors=",")


def _finished(tmp_path, edit):
    path = write(tmp_path / "results.csv", [row(1, (1, 1, 1)), row(2, (-1, 1, 1)), row(3, (1, -1, 1))])
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(edit(lines))
    return rf.read_finished(path, LAYOUT.columns, range(1, 9))


def test_strict_reading_keeps_whole_rows_and_reports_a_torn_tail(tmp_path):
    fin = _finished(tmp_path, lambda lines: "".join(lines) + "4,4,gvm,1.0,")
    assert sorted(fin.rows) == [1, 2, 3] and fin.torn
    assert fin.good_bytes == len("".join(_lines(tmp_path)).encode()) - len("4,4,gvm,1.0,")


def _lines(tmp_path):
    return (tmp_path / "results.csv").read_text().splitlines(keepends=True)


@pytest.mark.parametrize("edit, match", [
    (lambda lines: "", r"results.csv: the file is empty \(0 bytes"),
    (lambda lines: "".join(lines[1:]), "line 1: the header is not this study's"),
    (lambda lines: lines[0] + "garbage,,\n" + "".join(lines[1:]), "line 2: expected 15 cells, found 3"),
    (lambda lines: lines[0] + lines[1].replace("1,1,", "one,1,", 1) + "".join(lines[2:]),
     "run_id: line 2: expected an integer run id, found 'one'"),
    (lambda lines: "".join(lines) + lines[2], "run_id: line 5: run 2 is already on line 3"),
    (lambda lines: lines[0] + lines[1].replace("1,1,", "99,1,", 1), "run_id: line 2: run 99 is not a run"),
    (lambda lines: lines[0].replace("x2_N_per_mm", "natural_x2") + "".join(lines[1:]), "results format 1"),
])
def test_strict_reading_refuses_what_it_cannot_trust(tmp_path, edit, match):
    # before, rows after a garbage line were dropped silently and rerun, duplicates were kept
    with pytest.raises(SpecError, match=match):
        _finished(tmp_path, edit)


def _manifest(**extra):
    base = {"results_format": rf.RESULTS_FORMAT, "version": "1", "exudyn": "1.13", "columns": LAYOUT.columns,
            "inputs": {"study": {"path": "s.yaml", "sha256": "a" * 64}, "vehicle": {"path": "v", "sha256": "b" * 64}},
            "design": {"runs": [[1, 1]], "std_order": [1]}}
    base.update(extra)
    return base


def test_manifest_checks(tmp_path):
    rf.check_same_study(_manifest(), _manifest(), "m.json")
    changed = _manifest(inputs={"study": {"path": "s.yaml", "sha256": "c" * 64},
                                "vehicle": {"path": "v", "sha256": "b" * 64}})
    with pytest.raises(SpecError, match=r"m.json: inputs.study.sha256: input file\(s\) \['study'\] changed"):
        rf.check_same_study(_manifest(), changed, "m.json")
    old = {k: v for k, v in _manifest().items() if k != "results_format"}
    with pytest.raises(SpecError, match="results_format: written in results format 1"):
        rf.check_same_study(old, _manifest(), "m.json")
    with pytest.raises(SpecError, match="design.runs: the design differs"):
        rf.check_same_study(_manifest(), _manifest(design={"runs": [[1, -1]], "std_order": [1]}), "m.json")
    path = tmp_path / "manifest.json"
    path.write_text("{not json")
    with pytest.raises(SpecError, match=r"manifest.json: not valid JSON \(line 1, column 2"):
        rf.read_manifest(path, "resuming")
    path.write_text(json.dumps([1, 2]))
    with pytest.raises(SpecError, match="expected a JSON object, found list"):
        rf.read_manifest(path, "resuming")
    with pytest.raises(SpecError, match="no manifest.json: cannot tell which study"):
        rf.read_manifest(tmp_path / "nothing.json", "resuming")


HOLD = """
import sys, time
from rh_exudyn.study.results import FolderLock
with FolderLock(sys.argv[1]):
    print("locked", flush=True)
    time.sleep(60)
"""


def test_folder_lock_refuses_a_second_owner_and_dies_with_its_process(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(tmp_path)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(SpecError, match=rf"in use by another batch \(pid {proc.pid} on "):
            with rf.FolderLock(tmp_path):
                pass
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    # the kernel dropped the killed owner's lock: no stale lock file blocks the next batch
    with rf.FolderLock(tmp_path) as lock:
        assert str(os.getpid()) in lock.path.read_text()


def test_lock_of_a_file_path_is_refused(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(SpecError, match="expected a folder for the results"):
        with rf.FolderLock(target):
            pass


def test_a_manifest_write_error_names_the_manifest_not_its_temporary_file(tmp_path, monkeypatch):
    real = Path.write_text

    def full_disk(self, *args, **kwargs):
        if self.name.endswith(".tmp"):
            raise OSError(28, "No space left on device", str(self))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", full_disk)
    with pytest.raises(SpecError) as exc:
        rf.write_json(tmp_path / "manifest.json", {"a": 1})
    assert str(exc.value) == f"{tmp_path / 'manifest.json'}: cannot write (No space left on device)"
    assert not list(tmp_path.iterdir())
