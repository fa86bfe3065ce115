"""The study's move past its factor box, simulated: glue between :mod:`~rh_exudyn.study.excursion`
and the batch.

Runs only when a factor declares ``limits`` wider than its range and the study's
``optimisation.excursion_budget`` is positive.  Every simulation goes through
:func:`rh_exudyn.study.analyses.simulate` into ``beyond_box/<nn>_<purpose>/`` (one batch
per folder: a path step, a local design, a confirmation), so a resumed study resumes
them.  Returns the JSON-able record (``study.json`` -> ``beyond_box``) and the
excursion for the report's path plot.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rh_exudyn.study import analyses as an
from rh_exudyn.study.excursion import Excursion, excursion
from rh_exudyn.study.optimise import gain_percent

FOLDER = "beyond_box"


@dataclass
class BeyondBoxStage:
    excursion: Excursion
    record: dict
    #: noise level -> response column -> value at the best point (None: the start stayed best)
    best_responses: dict | None = None


def wanted(study) -> bool:
    """The study may leave its box: a factor with limits and a positive budget."""
    return study.excursion_budget > 0 and any(f.has_limits for f in study.factors)


def beyond_box(sctx, surface, start: dict[str, float], start_per_noise, out,
               opts: an.RunOptions = an.RunOptions(), *, ledger: dict | None = None) -> BeyondBoxStage | None:
    """Sequential steepest ascent from ``start`` (coded; its simulated response per noise level)
    beyond the box within the factors' limits, then the pattern search on the simulation with
    the budget left; None when the study declares no limits.
    With a ``ledger`` its runs and failures are counted under the stage ``beyond the box``."""
    study = sctx.study
    if not wanted(study):
        return None
    names = [f.name for f in study.factors]
    lo, hi = (np.array(v) for v in zip(*(f.coded_limits for f in study.factors)))
    folder = Path(out) / FOLDER
    counter = itertools.count(1)
    simulated: list[tuple[np.ndarray, dict]] = []

    def sim(points, purpose):
        i = next(counter)
        res = an.simulate(sctx, points, folder / f"{i:02d}_{purpose}", opts,
                          purpose=f"beyond the box, {purpose} {i}", stage="beyond the box", ledger=ledger,
                          all_failed_ok=True)  # a point that cannot run is a NaN the search steps past
        for j, p in enumerate(np.atleast_2d(points)):
            simulated.append((np.asarray(p, float), an.per_level(res, j, study.noise_levels)))
        return res[study.response]

    ex = excursion(sim, names, [start.get(n, 0.0) for n in names], list(start_per_noise), surface, lo, hi,
                   noise=study.noise_name, levels=(-1.0, 1.0), criterion=study.criterion, k=study.k, alpha=study.alpha,
                   budget=study.excursion_budget, seed=study.seed)
    record = ex.to_dict(study.noise_levels)
    by = {f.name: f for f in study.factors}

    def natural(coded: dict) -> dict:
        return {n: by[n].display(by[n].natural(c)) for n, c in coded.items()}

    record["best"]["natural"] = natural(record["best"]["coded"])
    record["start"]["natural"] = natural(record["start"]["coded"])
    for p in record["points"]:
        p["natural"] = natural(p["coded"])
    record["limits"] = {f.name: {"low": f.display(f.limit_low if f.limit_low is not None else f.low),
                                 "high": f.display(f.limit_high if f.limit_high is not None else f.high),
                                 "unit": f.unit} for f in study.factors}
    record["gain_percent"] = gain_percent(ex.gain, ex.start_value)
    best = None
    if ex.gain > 0:
        x = np.asarray(ex.best_point)
        for p, resp in reversed(simulated):
            if np.allclose(p, x, atol=1e-12, rtol=0.0):
                best = resp
                break
    return BeyondBoxStage(excursion=ex, record=record, best_responses=best)


def flag(record: dict, recommendation: dict, factors) -> dict:
    """The ``beyond_box`` flag: where the study went past its box, why it stopped, what it gained,
    and whether the recommendation lies outside the box (the surfaces of the box do not hold there)."""
    by = {f.name: f for f in factors}
    best = record["best"]["coded"]
    outside = [n for n, c in best.items() if abs(c) > 1.0 + 1e-6]
    moved = ", ".join(f"{n} to {by[n].display(by[n].natural(best[n])):.4g} {by[n].unit}".rstrip()
                      for n in outside) or "nowhere"
    rec_outside = [n for n, c in (recommendation.get("coded") or {}).items() if abs(c) > 1.0 + 1e-6]
    if record["gain"] > 0:
        what = (f"the move past the box gained {record['gain']:+.3f} in simulation "
                f"({moved})")
    else:
        what = "the move past the box found no simulated gain"
    sentence = f"{what}; the ascent stopped because {record['stop_reason']}"
    pol = record.get("polish") or {}
    if pol.get("polls"):
        sentence += (f"; a pattern search on the simulation from its best point then gained {pol['gain']:+.3f} "
                     f"({pol['improved']} of {pol['polls']} polls improved) and stopped because {pol['stop_reason']}")
    sentence += f" ({record['runs']} of {record['budget']} simulations)"
    if rec_outside:
        sentence += ("; the recommendation lies outside the DOE box (within the engineering limits): its "
                     "prediction and interval come from the box's surface extrapolated, the simulated figures "
                     "stand")
    at_limit = [n for n in record["at_limit"] if by[n].has_limits]  # a declared limit
    at_box = [n for n in record["at_limit"] if not by[n].has_limits]  # a bound of the box the study may not leave
    if at_limit:
        sentence += "; at their engineering limit: " + ", ".join(at_limit)
    if at_box:
        sentence += "; on a bound of the box without limits (hard): " + ", ".join(at_box)
    return {"kind": "beyond_box", "factors": sorted(set(outside) | set(at_limit)), "metrics": [],
            "sentence": sentence,
            "figures": {"gain": record["gain"], "runs": record["runs"], "budget": record["budget"],
                        "stop": record["stop"], "best_coded": best, "at_limit": at_limit, "at_hard_bound": at_box,
                        "recommendation_outside_box": rec_outside}}
