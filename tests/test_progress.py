"""Batch progress: labelled by stage, plain lines off a terminal, silent with --quiet; the
results folder's lock file once the batch is done."""

from __future__ import annotations

import io
import os
import re

import pytest

from rh_exudyn.study import batch
from rh_exudyn.study import results as rf
from rh_exudyn.study.factors import Factor


class FakeClock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_plain_lines_every_interval_off_a_terminal():
    clock, out = FakeClock(), io.StringIO()  # a StringIO is not a TTY: a log or CI
    p = batch.Progress(132, "base design", stream=out, interval=5.0, clock=clock)
    for i in range(64):
        clock.t += 41.0 / 64  # 64 runs in 41 s
        p.update(1, failures=2 if i >= 10 else 0)
    lines = out.getvalue().splitlines()
    # a line every 5 s of the 41 s (the clock is exact to 1e-9 s here): 8 lines, not one per run
    assert len(lines) == 8
    # the last: 64 done in 41 s -> 68 left at 41/64 s each = 43.6 s
    assert lines[-1] == "[base design] 64/132 runs, 2 failed, 41 s, ETA 44 s"
    p.close()  # the last line already gave 64/132: not printed twice
    assert len(out.getvalue().splitlines()) == 8
    p.update(1)
    clock.t += 100
    p.update(1)
    assert len(out.getvalue().splitlines()) == 8  # nothing after close
    # a stage whose last runs came between two lines ends with one line that says so
    out2 = io.StringIO()
    q = batch.Progress(3, "baseline", stream=out2, interval=5.0, clock=clock)
    clock.t += 1
    q.update(3)
    q.close()
    assert out2.getvalue().splitlines() == ["[baseline] 3/3 runs, 0 failed, 1 s"]


def test_resumed_runs_count_in_the_total_not_in_the_eta():
    clock, out = FakeClock(), io.StringIO()
    p = batch.Progress(100, "augmentation", done=80, stream=out, interval=1.0, clock=clock)
    clock.t += 10.0
    p.update(5)  # 5 runs in 10 s -> 15 left take 30 s
    assert out.getvalue().strip() == "[augmentation] 85/100 runs, 0 failed, 10 s, ETA 30 s"


def test_quiet_prints_nothing():
    clock, out = FakeClock(), io.StringIO()
    p = batch.Progress(10, "baseline", stream=out, interval=0.0, clock=clock, quiet=True)
    for _ in range(10):
        clock.t += 1
        p.update(1)
    p.close()
    assert out.getvalue() == ""


@pytest.mark.parametrize("record, label", [
    (None, "base design"),
    ({"kind": "fractional_factorial"}, "base design"),
    ({"kind": "fractional_factorial", "augmented_runs": [[1.0, 0.0]]}, "augmentation"),
    ({"purpose": "baseline"}, "baseline"),
    ({"purpose": "refinement round 1 design"}, "refinement round 1 design"),
    ({"purpose": "refinement round 2 confirm"}, "refinement round 2 confirm"),
    ({"purpose": "confirmation of trade-off front points and anchors"}, "trade-off front"),
    ({"purpose": "simulated tolerance samples, then the robust optimum's nominal design"}, "robustness"),
])
def test_stage_label_from_the_design_record(record, label):
    assert batch.stage_label(record) == label


F = Factor("x1", "front.spring.rate", 1.0, 2.0)
LAYOUT = rf.Layout((F,), "noise", ("f_optimisation",))


def _fake_run(ctx, task):
    return {"run_id": task.run_id, "std_order": task.run_id, "noise_level": "a", "coded_noise": -1.0,
            "coded": list(task.coded), "responses": {"f_optimisation": 1.0},
            "status": "ok" if task.run_id % 3 else "failed", "error": "" if task.run_id % 3 else "planted",
            "wall_time": 0.0}


@pytest.mark.parametrize("quiet", [False, True])
def test_run_batch_reports_its_stage_on_a_non_tty_stderr(tmp_path, monkeypatch, quiet):
    monkeypatch.setattr(batch, "run_task", _fake_run)
    monkeypatch.setattr(batch, "PROGRESS_INTERVAL", 0.0)  # a line per run
    err = io.StringIO()
    monkeypatch.setattr(batch.sys, "stderr", err)
    tasks = [batch.Task(i, i, (1.0,), "a", -1.0) for i in range(1, 7)]
    with rf.FolderLock(tmp_path / "out"):
        batch.run_batch(batch.Context(None, (F,), (), None, None), tasks, tmp_path / "out", layout=LAYOUT,
                        executor="serial", quiet=quiet, design_record={"purpose": "refinement round 1 design"})
    lines = err.getvalue().splitlines()
    if quiet:
        assert lines == []
        return
    assert lines, "no progress at all off a terminal"
    assert all(re.fullmatch(r"\[refinement round 1 design\] \d/6 runs, \d failed, \d+ s(, ETA \d+ s)?", ln)
               for ln in lines), lines
    assert lines[-1].startswith("[refinement round 1 design] 6/6 runs, 2 failed")  # runs 3 and 6 failed


def test_a_finished_folder_lock_says_it_is_free(tmp_path):
    with rf.FolderLock(tmp_path) as lock:
        assert lock.path.read_text().startswith(f"pid {os.getpid()} on ")
    text = (tmp_path / rf.LOCK_FILE).read_text()
    assert text.startswith("free: no batch holds this folder") and "safe to keep or delete" in text
    assert rf.lock_holder(tmp_path) is None
    with rf.FolderLock(tmp_path) as lock:  # and the next batch takes it as usual
        assert lock.path.read_text().startswith(f"pid {os.getpid()} on ")


def test_a_terminal_gets_a_labelled_bar():
    out = io.StringIO()
    p = batch.Progress(4, "refinement round 2 design", done=1, stream=out, tty=True)
    p.update(1, failures=1)
    p.close()
    text = out.getvalue()
    assert "refinement round 2 design" in text and "2/4" in text and "failed=1" in text
    assert "[refinement round 2 design]" not in text  # the bar, not the plain lines
