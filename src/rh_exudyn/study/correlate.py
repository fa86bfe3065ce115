"""The correlation study of the paper's Table 1 over a study's design space: the baseline,
the 2k axial points and N Latin-hypercube points of the study's factors, at every noise
level, the analytic handling metrics against the simulated ones
(:mod:`rh_exudyn.study.virtual_handling`, eq. 11), through the batch's process pool.
"""

from __future__ import annotations

import math
import time
import traceback
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.stats import qmc

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files.spec import Vehicle
from rh_exudyn.metrics import handling
from rh_exudyn.metrics.scoring import correlation_level
from rh_exudyn.study.batch import capped_workers, map_in_pool, stop_on_signals
from rh_exudyn.study.factors import apply
from rh_exudyn.study.virtual_handling import (  # noqa: F401 - the simulated metrics, re-exported
    ALTERNATIVES, CONSTANT_RADIUS_COLUMNS, METRICS, ConstantRadiusRun, Point, SimulatedHandling, VirtualTestSettings,
    constant_radius_precheck, constant_radius_test, correlation_levels, critical_speed, handling_record,
    simulate_constant_radius_metrics, simulate_handling_metrics, yaw_time_constant)


def design_points(n_factors: int, n_points: int, seed: int) -> list[tuple[str, tuple[float, ...]]]:
    """Baseline, the 2k axial points and ``n_points`` Latin-hypercube points (seeded) in
    coded units [-1, 1]."""
    if isinstance(n_points, bool) or not isinstance(n_points, int) or not 0 <= n_points <= MAX_POINTS:
        raise SpecError(f"expected a number of points >= 0 and <= {MAX_POINTS}, found {n_points!r}", key="points")
    out = [("baseline", (0.0,) * n_factors)]
    for i in range(n_factors):
        for v in (-1.0, 1.0):
            c = [0.0] * n_factors
            c[i] = v
            out.append(("axial", tuple(c)))
    if n_points:
        u = qmc.LatinHypercube(d=n_factors, seed=seed).random(n_points)
        out += [("lhs", tuple(float(x) for x in 2.0 * row - 1.0)) for row in u]
    return out


@dataclass(frozen=True)
class CorrelationContext:
    """What every correlation run needs (pickled once per worker)."""

    vehicle: Vehicle
    factors: tuple
    settings: VirtualTestSettings
    roll_gradient_model: str
    frequency_response_model: str


def run_point(ctx: CorrelationContext, p: Point) -> dict:
    """Analytic and simulated metrics at one point; never raises for a bad run."""
    start = time.perf_counter()
    row = {"point": p.point, "kind": p.kind, "ballast": p.ballast, "coded": list(p.coded)}
    try:
        vehicle = apply(ctx.vehicle, ctx.factors, p.coded)
        rec, an, sim = handling_record(vehicle, p.ballast, settings=ctx.settings,
                                       roll_gradient_model=ctx.roll_gradient_model,
                                       frequency_response_model=ctx.frequency_response_model)
        row.update(analytic=rec["analytic"], simulated=rec["simulated"], variants=dict(an.variants),
                   extra=rec["simulated_extra"], status="ok", error="")
    except (SpecError, SimulationError) as exc:
        row.update(status="failed", error=str(exc))
    except Exception as exc:  # a bug must not kill the study; the row says what
        row.update(status="failed", error="internal error: " + traceback.format_exception_only(type(exc), exc)[-1]
                   .strip())
    row["wall_time"] = time.perf_counter() - start
    return row


#: most Latin-hypercube points a correlation study may ask for (each is a ramp and a sweep
#: at every noise level: 4096 points are hours of simulation; a typo is an input error)
MAX_POINTS = 4096


def run_points(ctx: CorrelationContext, points: list[Point], workers: int | None = None, progress=None) -> list[dict]:
    """Run every point; rows in point order.  Through the batch's process pool
    (:func:`rh_exudyn.study.batch.map_in_pool`): never more workers than the cores or the
    points, workers that die with this process, SIGINT and SIGTERM stop at once."""
    n = capped_workers(workers, len(points))
    rows = []

    def record(row):
        rows.append(row)
        if progress:
            progress(1)

    with stop_on_signals():
        if n == 1:
            for p in points:
                record(run_point(ctx, p))
        else:
            map_in_pool(ctx, run_point, points, record, n)
    rows.sort(key=lambda r: (r["point"], r["ballast"]))
    return rows


def _stats(a: np.ndarray, s: np.ndarray) -> dict:
    ok = np.isfinite(a) & np.isfinite(s)
    a, s = a[ok], s[ok]
    if a.size == 0:
        return {"mean_correlation": math.nan, "min_correlation": math.nan, "pearson_r": math.nan,
                "spearman_rho": math.nan, "mean_error": math.nan, "n": 0}
    lv = np.array([correlation_level(x, y) for x, y in zip(s, a)])
    const = a.size < 3 or np.ptp(a) == 0 or np.ptp(s) == 0
    return {
        "mean_correlation": float(lv.mean()),
        "min_correlation": float(lv.min()),
        "pearson_r": math.nan if const else float(stats.pearsonr(a, s)[0]),
        "spearman_rho": math.nan if const else float(stats.spearmanr(a, s)[0]),
        "mean_error": float(np.mean(a - s)),
        "n": int(a.size),
    }


def summarise(rows: list[dict]) -> dict:
    """Per metric over every successful row: mean and min correlation level, Pearson r,
    Spearman rho and the mean error (analytic - simulated, metric units); the analytic
    alternatives likewise."""
    good = [r for r in rows if r["status"] == "ok"]
    out = {"metrics": {}, "alternatives": {}, "points": len({r["point"] for r in rows}), "runs": len(rows),
           "failures": len(rows) - len(good)}
    for k in METRICS:
        a = np.array([r["analytic"][k] if r["analytic"][k] is not None else math.nan for r in good], dtype=float)
        s = np.array([r["simulated"][k] if r["simulated"][k] is not None else math.nan for r in good], dtype=float)
        out["metrics"][k] = _stats(a, s)
        for alt in ALTERNATIVES.get(k, ()):
            av = np.array([r["variants"][alt] for r in good], dtype=float)
            out["alternatives"][alt] = _stats(av, s)
    return out


def correlate_study(study, n_points: int, *, workers: int | None = None, progress=None,
                    settings: VirtualTestSettings = VirtualTestSettings(),
                    roll_gradient_model: str | None = None, frequency_response_model: str | None = None):
    """The correlation study of ``study`` (a :class:`~rh_exudyn.study.pipeline.Study`):
    returns ``(rows, summary)``.  Analytic forms from the study's targets file unless
    given."""
    from rh_exudyn.files.io import load_vehicle
    from rh_exudyn.metrics.scoring import load_targets

    vehicle = load_vehicle(study.vehicle_path)
    targets = load_targets(study.targets_path)
    rg = roll_gradient_model or getattr(targets, "roll_gradient_model", None) or handling.DEFAULT_ROLL_GRADIENT_MODEL
    fr = (frequency_response_model or getattr(targets, "frequency_response_model", None)
          or handling.DEFAULT_FREQUENCY_RESPONSE_MODEL)
    for lvl in study.noise_levels:
        vehicle.ballast(lvl)
    ctx = CorrelationContext(vehicle=vehicle, factors=tuple(study.factors), settings=settings,
                             roll_gradient_model=rg, frequency_response_model=fr)
    pts = []
    for i, (kind, coded) in enumerate(design_points(len(study.factors), n_points, study.seed)):
        for lvl in study.noise_levels:
            pts.append(Point(point=i, kind=kind, coded=coded, ballast=lvl))
    rows = run_points(ctx, pts, workers=workers, progress=progress)
    summary = summarise(rows)
    summary.update(study=study.name, seed=study.seed, factors=[f.name for f in study.factors],
                   noise_levels=list(study.noise_levels), roll_gradient_model=rg, frequency_response_model=fr,
                   solver=settings.solver.to_dict())
    return rows, summary
