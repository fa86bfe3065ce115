"""Handling benchmark: the two virtual tests at one ballast on one core, and the
correlation study on 40 Latin-hypercube points x 2 ballasts on 2 cores.

    python benchmarks/bench_handling.py            # both parts
    python benchmarks/bench_handling.py --tests    # the virtual tests only (median of 3)

Prints figures; no pass/fail decides anything.  Targets (informational): both virtual
tests at one ballast <= 5 s on one core; ``correlate`` on 40 points x 2 ballasts <= 5 min
on 2 cores (the study adds the baseline and the 2k axial points to the 40: with the
paper study's 8 factors that is 57 points, 114 runs, reported beside the 80 the target
names).  The machine is shared: load average and CPU count are printed with the figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import handling
from rh_exudyn.study import correlate as corr
from rh_exudyn.study.pipeline import load_study


def machine() -> str:
    load = os.getloadavg()
    return f"{os.cpu_count()} CPUs, load average {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} (shared machine)"


def bench_tests(repeats: int = 3) -> None:
    vehicle = load_vehicle("compact_hatchback")
    rv = resolve(vehicle, "kerb_2front")
    an = handling.handling_metrics(vehicle, "kerb_2front", rv=rv)
    ramp, sweep, total = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        sim = corr.simulate_handling_metrics(vehicle, "kerb_2front", rv=rv, analytic=an)
        total.append(time.perf_counter() - start)
        ramp.append(sim.wall_time["ramp"])
        sweep.append(sim.wall_time["sweep"])
    s = sim.settings
    print(f"virtual tests, kerb_2front, one core ({machine()}):")
    print(f"  ramp  {sim.ramp['t'][-1]:.1f} s simulated: median {statistics.median(ramp):.2f} s "
          f"(min {min(ramp):.2f}, max {max(ramp):.2f})")
    print(f"  sweep {sim.sweep['t'][-1]:.1f} s simulated: median {statistics.median(sweep):.2f} s "
          f"(min {min(sweep):.2f}, max {max(sweep):.2f})")
    print(f"  both incl. extraction: median {statistics.median(total):.2f} s (target <= 5 s); "
          f"generalized-alpha at {s.solver.time_step * 1e3:g} ms")


def bench_correlate(points: int = 40, workers: int = 2) -> None:
    study = load_study("paper_study")
    start = time.perf_counter()
    rows, summary = corr.correlate_study(study, points, workers=workers)
    wall = time.perf_counter() - start
    n = summary["runs"]
    print(f"correlate paper_study --points {points} on {workers} workers ({machine()}):")
    print(f"  {summary['points']} points x {len(study.noise_levels)} ballasts = {n} runs "
          f"({summary['failures']} failed) in {wall:.0f} s wall = {wall / n:.2f} s per run")
    print(f"  scaled to 40 points x 2 ballasts (80 runs): {wall / n * 80:.0f} s (target <= 300 s)")
    for k, s in summary["metrics"].items():
        print(f"  {k:50s} mean {100 * s['mean_correlation']:.1f} %  min {100 * s['min_correlation']:.1f} %  "
              f"spearman {s['spearman_rho']:.3f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tests", action="store_true", help="the virtual tests only")
    p.add_argument("--points", type=int, default=40)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    bench_tests()
    if not args.tests:
        bench_correlate(args.points, args.workers)


if __name__ == "__main__":
    main()
