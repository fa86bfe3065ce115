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
    python benchmarks/bench_optimum.py --study-out study_out --widened --large 1500 --save de_wide.json
    python benchmarks/bench_optimum.py --study-out study_out --widened --load de_wide.json --local 200

Informational only (goal: >= 95 % of the best known gain at no more than twice the
runs the study made before refinement: the design, the car and the surface optimum).

``--widened``: the search box is each factor's engineering limits (the study file's
``limits``, coded), the space the study's move past its box explores; the study's figure
is then its recommendation (the best simulated candidate, the beyond-the-box point
included) and the goal is >= 98 % of the best known gain at no more than twice the
study's simulations.  ``--local N``: single-factor steps on the simulation from the best
point of the study's move past the box before its polish, with N simulations: a stronger
search of the study's own neighbourhood, for the best known point.  The study file is the
one the --study-out folder was made from (its manifest) unless --study-file says otherwise.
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
#: the stages before the refinement (the design, the car and the surface optimum simulated)
BEFORE_REFINEMENT_STAGES = ("base design", "augmentation", "baseline", "confirmation")


class Objective:
    """Simulated mean of the study's response over the noise levels at a coded point (picklable)."""

    def __init__(self, study_path: str, bounds=None):
        self.study_path = study_path
        self.bounds = bounds  # (k, 2) coded search bounds; None: the box
        self._sctx = None

    def __getstate__(self):
        return {"study_path": self.study_path, "bounds": self.bounds, "_sctx": None}

    def __call__(self, x) -> float:
        from rh_exudyn.study.pipeline import confirm, load_context, load_study

        if self._sctx is None:
            self._sctx = load_context(load_study(self.study_path))
        names = [f.name for f in self._sctx.study.factors]
        try:
            b = np.asarray(self.bounds if self.bounds is not None else [(-1.0, 1.0)] * len(names))
            values = confirm(self._sctx, dict(zip(names, np.clip(x, b[:, 0], b[:, 1]))))
        except Exception:  # a non-physical design: the worst score
            return 10.0
        return -float(np.mean(list(values.values())))


def search_bounds(study_path: str, widened: bool) -> list[tuple[float, float]]:
    """Coded search bounds: the box, or each factor's engineering limits."""
    from rh_exudyn.study.pipeline import load_study

    factors = load_study(study_path).factors
    return [f.coded_limits if widened else (-1.0, 1.0) for f in factors]


def differential_evolution(study_path: str, budget: int, seed: int, workers: int, widened: bool = False) -> dict:
    """DE on the simulation with at most about ``budget`` evaluations (stops at the first generation past it)."""
    from scipy.optimize import differential_evolution as de

    bounds = search_bounds(study_path, widened)
    k = len(bounds)
    popsize = max(2, min(5, budget // (4 * k)))  # individuals per generation = popsize * k
    maxiter = max(1, budget // (popsize * k) - 1)
    start = time.perf_counter()
    res = de(Objective(study_path, bounds), bounds, popsize=popsize, maxiter=maxiter, seed=seed, polish=False,
             tol=0.0, atol=0.0, init="latinhypercube", updating="deferred", workers=workers if workers > 1 else 1)
    return {"best": -float(res.fun), "x": [float(v) for v in res.x], "evaluations": int(res.nfev),
            "popsize": popsize, "maxiter": maxiter, "wall_time": time.perf_counter() - start}


def study_figures(folder: Path, widened: bool = False) -> dict:
    s = json.loads((folder / "study.json").read_text())
    ref = s["refinement"]
    L = len(s["confirmation"]["baseline"])
    stages = s.get("runs_per_stage") or {}
    before = sum(v["runs"] for k, v in stages.items() if k in BEFORE_REFINEMENT_STAGES) or s["runs"] + 2 * L
    runs = s["runs"] + 2 * L + ref["runs"]
    best = ref["best"]["confirmed"]
    if widened:  # every simulation of every stage, and the recommendation (beyond-the-box point included)
        runs = sum(v["runs"] for v in stages.values()) if stages else runs
        best = s["recommendation"]["objective"]["recommendation"]["value"]
    return {"best": best, "baseline": ref["baseline_confirmed_value"], "runs": runs, "before_refinement": before,
            "evaluations": runs / L, "start": ref["start"]["confirmed"],
            "rounds": len(ref["rounds"]), "study": s["study"], "levels": L}


def study_file_of(folder: Path) -> str:
    """The study file a finished study folder was made from (its manifest's ``study`` input)."""
    man = json.loads((folder / "manifest.json").read_text())
    try:
        return man["inputs"]["study"]["path"]
    except KeyError:
        sys.exit(f"{folder / 'manifest.json'}: inputs.study.path: expected the study file's path; give --study-file")


def ascent_best(folder: Path) -> list[float]:
    """The best point of the study's move past the box before its polish (coded), from study.json."""
    s = json.loads((folder / "study.json").read_text())
    b = s.get("beyond_box")
    if not b:
        sys.exit(f"{folder / 'study.json'}: beyond_box: expected a move past the box for --local")
    pts = [p for p in b["points"] if p["kind"] != "poll"] + [b["start"]]
    best = max(pts, key=lambda p: p["value"] if p["value"] is not None else -np.inf)
    return [best["coded"][f] for f in b["factors"]], best["value"]


def local_search(study_path: str, x0, v0: float, budget: int, widened: bool) -> dict:
    """Single-factor steps of 0.5 coded units on the simulation from ``x0`` (the first
    improvement kept, a direction that paid polled first, the step halved down to 0.125
    when none pays), with ``budget`` simulations: a stronger search of the study's own
    neighbourhood, for the best known point."""
    bounds = np.array(search_bounds(study_path, widened))
    lo, hi = bounds[:, 0], bounds[:, 1]
    f = Objective(study_path, bounds)
    seen = {tuple(np.round(x0, 9)): v0}
    start = time.perf_counter()

    def value(p):
        key = tuple(np.round(p, 9))
        if key not in seen:
            seen[key] = -f(p)
        return seen[key]

    x, v, step, sign = np.asarray(x0, float), float(v0), 0.5, np.ones(len(x0))
    levels = 2
    while step >= 0.125 and levels * (len(seen) - 1) + levels <= budget:
        improved = False
        for i in range(len(x)):
            for sg in (sign[i], -sign[i]):
                p = x.copy()
                p[i] = np.clip(x[i] + sg * step, lo[i], hi[i])
                if abs(p[i] - x[i]) < 1e-9 or (tuple(np.round(p, 9)) not in seen
                                                 and levels * len(seen) > budget):
                    continue
                vp = value(p)
                if vp > v + 1e-9:
                    x, v, sign[i], improved = p, vp, sg, True
                    break
        if not improved:
            step /= 2.0
    return {"best": v, "x": [float(c) for c in x], "evaluations": len(seen) - 1, "start": [float(c) for c in x0],
            "wall_time": time.perf_counter() - start}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--study-out", type=Path, required=True, help="folder of a finished 'rh-exudyn study'")
    p.add_argument("--study-file", default=None,
                   help="the study file (default: the one the --study-out folder was made from, its manifest)")
    p.add_argument("--local", type=int, default=0, metavar="SIMULATIONS",
                   help="also run single-factor steps on the simulation from the best point of the study's move past "
                        "the box before its polish, with this many simulations (a stronger local search, for the best "
                        "known point)")
    p.add_argument("--large", type=int, default=704, help="evaluations of the large search (default 704)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--save", type=Path, help="write the searches' results to this JSON file")
    p.add_argument("--load", type=Path, help="reuse searches saved with --save")
    p.add_argument("--widened", action="store_true",
                   help="search each factor's engineering limits (the study file's `limits`) instead of the box")
    args = p.parse_args()
    args.study_file = args.study_file or study_file_of(args.study_out)
    st = study_figures(args.study_out, args.widened)
    before = st["before_refinement"]
    print(f"study {st['study']} ({args.study_file}): baseline {st['baseline']:.4f}, surface optimum simulated "
          f"{st['start']:.4f}, {'recommendation' if args.widened else 'refined'} ({st['rounds']} refinement rounds) "
          f"{st['best']:.4f}; {st['runs']} runs = {st['evaluations']:.0f} evaluations "
          f"({st['runs'] / before:.2f}x the {before} runs before refinement); load {os.getloadavg()[0]:.2f}")
    if args.load:
        searches = json.loads(args.load.read_text())
    else:
        searches = {}
        budgets = [("same budget", int(round(st["evaluations"])))]
        if args.widened:
            budgets.append(("twice the budget", int(round(2 * st["evaluations"]))))
        for label, budget in budgets + [("large budget", args.large)]:
            searches[label] = differential_evolution(args.study_file, budget, args.seed, args.workers,
                                                     args.widened)
            d = searches[label]
            print(f"  DE {label}: best {d['best']:.4f} in {d['evaluations']} evaluations "
                  f"(popsize {d['popsize']}, {d['maxiter']} generations), {d['wall_time']:.0f} s wall", flush=True)
    if args.local:
        x0, v0 = ascent_best(args.study_out)
        d = searches[f"local, {args.local} simulations"] = local_search(args.study_file, x0, v0, args.local,
                                                                        args.widened)
        print(f"  local search from the ascent's best ({v0:.4f}): best {d['best']:.4f} in {d['evaluations']} "
              f"evaluations, {d['wall_time']:.0f} s wall", flush=True)
    if not searches:
        sys.exit("no search to compare with: run one, or --load a file saved with --save")
    if args.save:
        args.save.write_text(json.dumps(searches, indent=2) + "\n")
    best_known = max([st["best"]] + [d["best"] for d in searches.values()])
    gain = best_known - st["baseline"]
    print(f"best known mean {best_known:.4f}: gain {gain:+.4f} over the baseline")
    rows = [("study (surface optimum)", st["start"], before / st["levels"]),
            ("study (recommendation)" if args.widened else "study (refined)", st["best"], st["evaluations"])]
    rows += [(label if label.startswith("local") else f"DE, {label}", d["best"], d["evaluations"])
             for label, d in searches.items()]
    for label, value, evals in rows:
        frac = (value - st["baseline"]) / gain if gain > 0 else float("nan")
        print(f"  {label:24s} {value:.4f}  gain {value - st['baseline']:+.4f}  {100 * frac:5.1f} % of the best known "
              f"gain  {evals:5.0f} evaluations")
    frac = (st["best"] - st["baseline"]) / gain if gain > 0 else float("nan")
    if args.widened:
        de_same = [d for label, d in searches.items() if label in ("same budget", "twice the budget")]
        print(f"goal (informational): the study's recommendation >= 98 % of the best known gain over the "
              f"engineering limits: {'PASS' if frac >= 0.98 else 'FAIL'} ({100 * frac:.1f} %, {st['runs']} "
              f"simulations; DE with the same budget reached "
              + ", ".join(f"{100 * (d['best'] - st['baseline']) / gain:.1f} %" for d in de_same) + ")")
        return 0
    ok = frac >= 0.95 and st["runs"] <= 2 * before
    print(f"goal (informational): >= 95 % of the best known gain at <= 2x the runs before refinement: "
          f"{'PASS' if ok else 'FAIL'} ({100 * frac:.1f} %, {st['runs'] / before:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
