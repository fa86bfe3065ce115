"""How much of the gain that exists does the study's confirmed optimum reach?

Compares the refined, simulated optimum of ``rh-exudyn study`` with a direct global
search on the simulation itself: scipy's differential evolution (seeded, no polishing)
on the simulated mean of f_optimisation over the ballasts, once with the study's own
evaluation budget and once with a large one.  Prints each method's best simulated mean,
its gain over the baseline, the fraction of the best known gain and the evaluations it
used (an evaluation = one design at every ballast = 2 runs).

    python benchmarks/bench_optimum.py --study-out study_out           # use a finished study folder
    python benchmarks/bench_optimum.py --study-out study_out --large 704 --workers 2 --save de.json
    python benchmarks/bench_optimum.py --study-out study_out --load de.json   # reuse saved searches

Informational only (goal: >= 95 % of the best known gain at no more than twice the
evaluations the study used before refinement, 164 batch runs + 4 confirmation runs).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BEFORE_REFINEMENT_RUNS = 168  # 164 batch runs + baseline and optimum at 2 ballasts (measured on main)


class Objective:
    """Simulated mean of the study's response over the noise levels at a coded point (picklable)."""

    def __init__(self, study_path: str):
        self.study_path = study_path
        self._sctx = None

    def __getstate__(self):
        return {"study_path": self.study_path, "_sctx": None}

    def __call__(self, x) -> float:
        from rh_exudyn.study.pipeline import confirm, load_context, load_study

        if self._sctx is None:
            self._sctx = load_context(load_study(self.study_path))
        names = [f.name for f in self._sctx.study.factors]
        try:
            values = confirm(self._sctx, dict(zip(names, np.clip(x, -1, 1))))
        except Exception:  # a non-physical design: the worst score
            return 10.0
        return -float(np.mean(list(values.values())))


def differential_evolution(study_path: str, budget: int, seed: int, workers: int) -> dict:
    """DE on the simulation with at most about ``budget`` evaluations (stops at the first generation past it)."""
    from scipy.optimize import differential_evolution as de

    from rh_exudyn.study.pipeline import load_study

    k = len(load_study(study_path).factors)
    popsize = max(2, min(5, budget // (4 * k)))  # individuals per generation = popsize * k
    maxiter = max(1, budget // (popsize * k) - 1)
    start = time.perf_counter()
    res = de(Objective(study_path), [(-1.0, 1.0)] * k, popsize=popsize, maxiter=maxiter, seed=seed, polish=False,
             tol=0.0, atol=0.0, init="latinhypercube", updating="deferred", workers=workers if workers > 1 else 1)
    return {"best": -float(res.fun), "x": [float(v) for v in res.x], "evaluations": int(res.nfev),
            "popsize": popsize, "maxiter": maxiter, "wall_time": time.perf_counter() - start}


def study_figures(folder: Path) -> dict:
    s = json.loads((folder / "study.json").read_text())
    ref = s["refinement"]
    runs = s["runs"] + 2 * len(s["confirmation"]["baseline"]) + ref["runs"]
    return {"best": ref["best"]["confirmed"], "baseline": ref["baseline_confirmed_value"], "runs": runs,
            "evaluations": runs / len(s["confirmation"]["baseline"]), "start": ref["start"]["confirmed"],
            "rounds": len(ref["rounds"]), "study": s["study"]}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--study-out", type=Path, required=True, help="folder of a finished 'rh-exudyn study'")
    p.add_argument("--study-file", default=str(ROOT / "studies" / "paper_study.yaml"))
    p.add_argument("--large", type=int, default=704, help="evaluations of the large search (default 704)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--save", type=Path, help="write the searches' results to this JSON file")
    p.add_argument("--load", type=Path, help="reuse searches saved with --save")
    args = p.parse_args()
    st = study_figures(args.study_out)
    print(f"study {st['study']}: baseline {st['baseline']:.4f}, surface optimum simulated {st['start']:.4f}, "
          f"refined ({st['rounds']} rounds) {st['best']:.4f}; {st['runs']} runs = {st['evaluations']:.0f} evaluations "
          f"({st['runs'] / BEFORE_REFINEMENT_RUNS:.2f}x the {BEFORE_REFINEMENT_RUNS} runs before refinement); "
          f"load {os.getloadavg()[0]:.2f}")
    if args.load:
        searches = json.loads(args.load.read_text())
    else:
        searches = {}
        for label, budget in (("same budget", int(round(st["evaluations"]))), ("large budget", args.large)):
            searches[label] = differential_evolution(args.study_file, budget, args.seed, args.workers)
            d = searches[label]
            print(f"  DE {label}: best {d['best']:.4f} in {d['evaluations']} evaluations "
                  f"(popsize {d['popsize']}, {d['maxiter']} generations), {d['wall_time']:.0f} s wall", flush=True)
        if args.save:
            args.save.write_text(json.dumps(searches, indent=2) + "\n")
    best_known = max([st["best"]] + [d["best"] for d in searches.values()])
    gain = best_known - st["baseline"]
    print(f"best known mean {best_known:.4f}: gain {gain:+.4f} over the baseline")
    rows = [("study (surface optimum)", st["start"], BEFORE_REFINEMENT_RUNS / 2),
            ("study (refined)", st["best"], st["evaluations"])]
    rows += [(f"DE, {label}", d["best"], d["evaluations"]) for label, d in searches.items()]
    for label, value, evals in rows:
        frac = (value - st["baseline"]) / gain if gain > 0 else float("nan")
        print(f"  {label:24s} {value:.4f}  gain {value - st['baseline']:+.4f}  {100 * frac:5.1f} % of the best known "
              f"gain  {evals:5.0f} evaluations")
    frac = (st["best"] - st["baseline"]) / gain if gain > 0 else float("nan")
    ok = frac >= 0.95 and st["runs"] <= 2 * BEFORE_REFINEMENT_RUNS
    print(f"goal (informational): >= 95 % of the best known gain at <= 2x the runs before refinement: "
          f"{'PASS' if ok else 'FAIL'} ({100 * frac:.1f} %, {st['runs'] / BEFORE_REFINEMENT_RUNS:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
