"""`make study` run twice: the second run replaces the first one's folder; a failed run leaves
the previous folder as it was; a folder a running study holds is refused and left alone.

The recipe runs on a stand-in venv whose ``rh-exudyn`` writes a small study folder under the
real folder lock (the study itself is covered by test_batch); one slow test runs the real
mini study twice."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rh_exudyn.study import results as rf

ROOT = Path(__file__).resolve().parents[1]
MINI = ROOT / "tests" / "data" / "mini" / "study.yaml"

FAKE_CLI = """#!{python}
import os, sys
from pathlib import Path
from rh_exudyn.study.results import FolderLock
args = sys.argv[1:]
out = Path(args[args.index("--out") + 1])
if out.exists() and (out / "results.csv").exists():
    sys.exit("rh-exudyn study: error: results.csv exists")
with FolderLock(out):
    (out / "results.csv").write_text("run_id\\n")
    if os.environ.get("FAKE_FAIL"):
        sys.exit(3)
    (out / "report.md").write_text(os.environ.get("FAKE_TEXT", "report") + "\\n")
"""


def _venv(tmp_path: Path, real: bool = False) -> Path:
    """A checkout copy with a stand-in .venv (python is this interpreter; rh-exudyn fake or real)."""
    work = tmp_path / "checkout"
    work.mkdir()
    shutil.copy(ROOT / "Makefile", work / "Makefile")
    (work / "pyproject.toml").write_text("")
    bin_ = work / ".venv" / "bin"
    bin_.mkdir(parents=True)
    py = bin_ / "python"  # a wrapper, not a symlink: a symlinked venv python loses its venv
    py.write_text(f'#!/bin/sh\nexec "{sys.executable}" "$@"\n')
    py.chmod(0o755)
    cli = bin_ / "rh-exudyn"
    cli.write_text(f"#!{sys.executable}\nfrom rh_exudyn.cli import main\nimport sys\nsys.exit(main())\n" if real
                   else FAKE_CLI.format(python=sys.executable))
    cli.chmod(cli.stat().st_mode | stat.S_IXUSR)
    installed = bin_ / ".installed"
    installed.touch()
    later = time.time() + 60  # newer than pyproject.toml: make does not try to install
    os.utime(installed, (later, later))
    return work


def _make(work: Path, *args, **env) -> subprocess.CompletedProcess:
    e = dict(os.environ, PYTHONPATH=str(ROOT / "src"), **env)
    return subprocess.run(["make", "-s", "-C", str(work), "study", *args], capture_output=True, text=True, env=e,
                          timeout=600)


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_a_second_make_study_replaces_the_folder(tmp_path):
    work = _venv(tmp_path)
    first = _make(work, FAKE_TEXT="first")
    assert first.returncode == 0, first.stderr
    assert (work / "study_out" / "report.md").read_text() == "first\n"
    second = _make(work, FAKE_TEXT="second")  # before: refused, results.csv exists
    assert second.returncode == 0, second.stderr
    assert (work / "study_out" / "report.md").read_text() == "second\n"
    assert not (work / "study_out.new").exists()
    assert rf.lock_holder(work / "study_out") is None
    # a failed run keeps the previous folder and leaves its partial results beside it
    failed = _make(work, FAKE_TEXT="third", FAKE_FAIL="1")
    assert failed.returncode != 0
    assert (work / "study_out" / "report.md").read_text() == "second\n"
    assert (work / "study_out.new" / "results.csv").exists()
    # and the next run starts afresh again
    assert _make(work, FAKE_TEXT="fourth").returncode == 0
    assert (work / "study_out" / "report.md").read_text() == "fourth\n"


HOLD = """
import sys, time
from rh_exudyn.study.results import FolderLock
with FolderLock(sys.argv[1]):
    print("locked", flush=True)
    time.sleep(60)
"""


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_study_leaves_a_folder_in_use_alone(tmp_path):
    work = _venv(tmp_path)
    assert _make(work, FAKE_TEXT="first").returncode == 0
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    for held in ("study_out", "study_out.new"):
        proc = subprocess.Popen([sys.executable, "-c", HOLD, str(work / held)], stdout=subprocess.PIPE, text=True,
                                env=env)
        try:
            assert proc.stdout.readline().strip() == "locked"
            res = _make(work, FAKE_TEXT="second")
        finally:
            proc.kill()
            proc.wait()
        assert res.returncode != 0
        assert f"make study: {held} is in use by a running study (pid {proc.pid} on " in res.stderr
        assert (work / "study_out" / "report.md").read_text() == "first\n"
        assert (work / held).is_dir()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_study_twice_on_the_mini_study(tmp_path):
    work = _venv(tmp_path, real=True)
    for _ in range(2):
        res = _make(work, f"STUDY={MINI}", "STUDY_OUT=out")
        assert res.returncode == 0, res.stderr[-2000:]
        assert (work / "out" / "report.md").is_file() and (work / "out" / "study.json").is_file()
    assert not (work / "out.new").exists()
    assert (work / "out" / rf.LOCK_FILE).read_text().startswith("free: ")
