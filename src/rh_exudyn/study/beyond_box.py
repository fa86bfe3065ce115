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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rh_exudyn.study import analyses as an
from rh_exudyn.study.excursion import Excursion, excursion

FOLDER = "beyond_box"


@dataclass
class BeyondBoxStage:
    excursion: Excursion
    record: dict
    #: mean over the noise levels of every response at the best point (None: the start stayed best)
    best_responses: dict | None = None
    responses: dict = field(default_factory=dict)  # point index -> response -> per-noise values


def wanted(study) -> bool:
    """The study may leave its box: a factor with limits and a positive budget."""
    return study.excursion_budget > 0 and any(f.has_limits for f in study.factors)


def beyond_box(sctx, surface, start: dict[str, float], start_per_noise, out,
               opts: an.RunOptions = an.RunOptions()) -> BeyondBoxStage | None:
    """Sequential steepest ascent from ``start`` (coded; its simulated response per noise level)
    beyond the box within the factors' limits; None when the study declares no limits."""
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
                          purpose=f"beyond the box, {purpose} {i}")
        for j, p in enumerate(np.atleast_2d(points)):
            simulated.append((np.asarray(p, float), {r: v[j] for r, v in res.items()}))
        return res[study.response]

    ex = excursion(sim, names, [start.get(n, 0.0) for n in names], list(start_per_noise), surface, lo, hi,
                   noise=study.noise_name, levels=(-1.0, 1.0), robust=study.robust, k=study.k, alpha=study.alpha,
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
    record["gain_percent"] = 100.0 * ex.gain / abs(ex.start_value) if ex.start_value else None
    best = None
    if ex.gain > 0:
        x = np.asarray(ex.best_point)
        for p, resp in reversed(simulated):
            if np.allclose(p, x, atol=1e-12, rtol=0.0):
                best = {r: float(np.mean(v)) for r, v in resp.items()}
                break
    return BeyondBoxStage(excursion=ex, record=record, best_responses=best)
