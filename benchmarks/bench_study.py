"""Study benchmark: wall time of the bundled paper study on all cores and serially,
parallel efficiency, time per evaluation, and memory against the number of runs.

    python benchmarks/bench_study.py            # full: paper study, process pool and serial
    python benchmarks/bench_study.py --quick    # the small test study only

Prints figures and ratios; no pass/fail decides anything (targets are informational:
paper study <= 60 s wall on 2 cores with the default executor, parallel efficiency
>= 85 % on 2 workers, memory flat in the number of runs).
"""

from __future__ import annotations

import argparse
import gc
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def timed_study(study: Path, executor: str, workers: int | None) -> tuple[float, int]:
    """Wall time of ``rh-exudyn study`` and the number of runs in its results.csv."""
    out = Path(tempfile.mkdtemp(prefix="bench_study_"))
    cmd = [sys.executable, "-m", "rh_exudyn", "study", str(study), "--out", str(out / "o"), "--quiet",
           "--no-plots", "--executor", executor]
    if workers:
        cmd += ["--workers", str(workers)]
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    with open(out / "o" / "results.csv") as fh:
        runs = sum(1 for _ in fh) - 1
    shutil.rmtree(out, ignore_errors=True)
    return wall, runs


def memory_profile(runs: int) -> list[tuple[int, float]]:
    """RSS of one process after 0, runs/4, ... runs evaluations of the bundled vehicle."""
    from rh_exudyn.metrics import ride
    from rh_exudyn.study.evaluate import evaluate_ballast, load_events
    from rh_exudyn.files.io import load_vehicle
    from rh_exudyn.metrics.scoring import load_targets

    vehicle = load_vehicle(ROOT / "vehicles" / "compact_hatchback.yaml")
    events = load_events(ROOT / "scenarios")
    grading = ride.load_grading(ROOT / "scenarios" / "ride_grading.yaml")
    targets = load_targets(ROOT / "vehicles" / "targets.yaml")
    marks = []
    for i in range(runs + 1):
        if i % max(1, runs // 4) == 0:
            gc.collect()
            marks.append((i, rss_mb()))
        if i < runs:
            evaluate_ballast(vehicle, "kerb_2front" if i % 2 else "gvm", events, grading, targets)
    return marks


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small test study only, short memory profile")
    args = p.parse_args()
    study = ROOT / ("tests/data/mini/study.yaml" if args.quick else "studies/paper_study.yaml")
    cores = os.cpu_count() or 1
    print(f"study {study.relative_to(ROOT)}; {cores} cores; load {os.getloadavg()[0]:.2f}")
    t_par, runs = timed_study(study, "process", None)
    t_ser, _ = timed_study(study, "serial", None)
    workers = cores
    speedup = t_ser / t_par
    print(f"  all cores (process pool, {workers} workers): {t_par:8.1f} s wall")
    print(f"  serial:                                  {t_ser:8.1f} s wall")
    print(f"  speed-up {speedup:.2f}x, parallel efficiency {100 * speedup / workers:.0f} % "
          "(includes the serial surface fit, optimum and confirmation)")
    from rh_exudyn.study.pipeline import load_study

    n = runs + 2 * len(load_study(study).noise_levels)
    print(f"  {n} evaluations ({runs} batch runs + confirmation of baseline and optimum): "
          f"{t_ser / n:.3f} s each serially, {t_par / n:.3f} s each on all cores")
    marks = memory_profile(8 if args.quick else 40)
    print("  memory of one process against evaluations (RSS, MB): "
          + ", ".join(f"{i}: {m:.1f}" for i, m in marks))
    growth = (marks[-1][1] - marks[1][1]) / max(1, marks[-1][0] - marks[1][0])
    print(f"  growth after warm-up: {growth * 1024:.1f} kB per evaluation")
    print(f"  targets (informational): <= 60 s wall on all cores: {'PASS' if t_par <= 60 else 'FAIL'}; "
          f"efficiency >= 85 %: {'PASS' if speedup / workers >= 0.85 else 'FAIL'}; "
          f"memory flat (< 100 kB/evaluation): {'PASS' if growth * 1024 < 100 else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
