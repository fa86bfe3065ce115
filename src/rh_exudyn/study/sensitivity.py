"""Global, variance-based (Sobol) sensitivity of the responses over the factor box.

This module owns the question "which factors matter" over the whole box, not at one
point: for a response ``y = f(x)`` with the controlled factors independent and uniform
on their coded range [-1, 1], the first-order index ``S1_i = V[E(y | x_i)] / V(y)`` is
the share of the variance that ``x_i`` explains alone, and the total index ``ST_i =
E[V(y | x_~i)] / V(y)`` the share it takes part in, interactions included
(``ST_i >= S1_i``; ``sum S1 <= 1``).  They are estimated with SALib (Saltelli's
sampling on Sobol' sequences, Jansen's total-effect estimator) on the fitted response
surfaces, which cost microseconds, with bootstrap confidence intervals.  Per noise
level the noise factor is held at that level; the ``mean`` is the surface's mean over
the levels (the study's objective).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.study.rsm import predict_at_levels

#: Base sample size of Saltelli's scheme: N (k + 2) evaluations (power of 2)
DEFAULT_N = 1024


def sobol_indices(func: Callable[[np.ndarray], np.ndarray], names: Sequence[str], *, n: int = DEFAULT_N,
                  bounds: Sequence[tuple[float, float]] | None = None, seed: int = 0, num_resamples: int = 100,
                  conf_level: float = 0.95) -> dict[str, dict[str, float]]:
    """First-order and total Sobol indices of a vectorised ``func`` over a box.

    Parameters
    ----------
    func : callable
        ``func(X)`` with ``X`` of shape (m, k) returns (m,) responses.
    names : sequence of str
        Factor names (k >= 2), the columns of ``X``.
    n : int
        Base sample size (a power of 2; Saltelli's scheme evaluates ``n (k + 2)`` points).
    bounds : sequence of (low, high), optional
        Uniform range of each factor; default the coded box [-1, 1].
    seed, num_resamples, conf_level
        Seed of the sample and of the bootstrap (any integer, 0 included: two calls with the same
        seed agree bit for bit); bootstrap resamples; confidence level.

    Returns
    -------
    dict
        Factor -> ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (half-widths of the
        ``conf_level`` bootstrap intervals, as SALib reports them), ``S1_interval`` and
        ``ST_interval`` ([low, high]).  A response with no variance gives zeros.
    """
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    names = list(names)
    k = len(names)
    if k < 2:
        raise SpecError(f"Sobol indices need at least 2 factors, got {names}", key="factors")
    if n < 2 or n & (n - 1):
        raise SpecError(f"expected a sample size that is a power of 2, got {n}", key="n")
    problem = {"num_vars": k, "names": names, "bounds": [list(b) for b in (bounds or [(-1.0, 1.0)] * k)]}
    X = sobol_sample.sample(problem, int(n), calc_second_order=False, seed=seed)
    Y = np.asarray(func(X), dtype=float).ravel()
    if Y.shape[0] != X.shape[0] or not np.all(np.isfinite(Y)):
        raise SpecError("the response must be finite at every sample point", key="response")
    if np.ptp(Y) <= 1e-12 * max(1.0, float(np.max(np.abs(Y)))):
        return {f: {"S1": 0.0, "S1_conf": 0.0, "ST": 0.0, "ST_conf": 0.0, "S1_interval": [0.0, 0.0],
                    "ST_interval": [0.0, 0.0]} for f in names}
    # SALib's analyze seeds its bootstrap only for a truthy seed (``if seed:``), so seed 0 would draw from
    # numpy's global state; a Generator is always truthy and gives the same draws as the integer seed
    res = sobol_analyze.analyze(problem, Y, calc_second_order=False, num_resamples=int(num_resamples),
                                conf_level=float(conf_level), seed=np.random.default_rng(seed))
    out = {}
    for i, f in enumerate(names):
        s1, c1, st, ct = (float(res[key][i]) for key in ("S1", "S1_conf", "ST", "ST_conf"))
        out[f] = {"S1": s1, "S1_conf": c1, "ST": st, "ST_conf": ct, "S1_interval": [s1 - c1, s1 + c1],
                  "ST_interval": [st - ct, st + ct]}
    return out


def surface_sobol(surface, noise: str | None = "ballast", levels: Sequence[float] = (-1.0, 1.0),
                  level_names: Sequence[str] | None = None, **kwargs) -> dict:
    """Sobol indices of a response surface over its controlled factors, per noise level and in the mean.

    Returns ``{"mean": {factor: {...}}, "per_noise": {level name: {factor: {...}}}}``
    (:func:`sobol_indices` entries; ``per_noise`` empty without a noise factor).
    """
    factors = list(surface.factors)
    controls = [f for f in factors if f != noise]
    if not noise or noise not in factors:
        return {"mean": sobol_indices(lambda X: surface.predict(X), controls, **kwargs), "per_noise": {}}
    level_names = list(level_names or [f"{noise}={v:g}" for v in levels])

    def at(level):
        return lambda X: predict_at_levels(surface, X, noise, [level])[:, 0]

    per = {name: sobol_indices(at(lv), controls, **kwargs) for name, lv in zip(level_names, levels)}
    mean = sobol_indices(lambda X: predict_at_levels(surface, X, noise, levels).mean(axis=1), controls, **kwargs)
    return {"mean": mean, "per_noise": per}


def ranked(indices: dict[str, dict[str, float]]) -> list[str]:
    """Factors by total index, largest first."""
    return sorted(indices, key=lambda f: (-indices[f]["ST"], f))


# ------------------------------------------------------------- responses beyond the objective

#: the physical ride metrics of a results file, by the end of their column name (SI: m/s^2, N)
PHYSICAL_SUFFIXES = ("_seat_aw", "_seat_av", "_head_ay_aw", "_bumper_force_peak_front", "_bumper_force_peak_rear")

#: the objective and its two halves: the ``sensitivity`` keys every study has
AGGREGATES = ("f_optimisation", "f_ride", "f_handling")


def extra_responses(columns: Sequence[str], handling_metrics: Sequence[str] = ()) -> list[str]:
    """The responses of a results file besides the aggregates, in file order: every ride grade
    (``grade_*``), handling score (``score_*``) and handling metric (``handling_metrics``),
    and the physical ride metrics (seat a_w and peak bumper forces per ride metric's event)."""
    handling = set(handling_metrics)
    return [c for c in columns if c not in AGGREGATES and (
        c.startswith(("grade_", "score_")) or c in handling or c.endswith(PHYSICAL_SUFFIXES))]


def is_physical(response: str) -> bool:
    return response.endswith(PHYSICAL_SUFFIXES)


def low_high_effects(X, y, names: Sequence[str], noise: str | None, levels: Sequence[float] = (-1.0, 1.0),
                     level_names: Sequence[str] | None = None) -> dict[str, dict]:
    """What each factor does to a response in the simulated runs: the mean at the factor's high
    level minus the mean at its low level (coded +-1; the other factors averaged over the
    runs), per noise level and their mean.

    ``X`` (n, k) coded runs with columns ``names`` (the noise among them), ``y`` (n,) the
    response (NaN rows are left out).  Returns factor -> ``{"mean": d, "per_noise": {level
    name: d}, "n_low": {...}, "n_high": {...}}``; a change no run can estimate is NaN.
    """
    X = np.asarray(X, float)
    y = np.asarray(y, float)
    names = list(names)
    ok = np.isfinite(y)
    if noise and noise in names:
        jn = names.index(noise)
        level_names = list(level_names or [f"{noise}={v:g}" for v in levels])
        groups = [(name, ok & np.isclose(X[:, jn], v)) for name, v in zip(level_names, levels)]
    else:
        groups = [("all", ok)]
    out = {}
    for j, f in enumerate(names):
        if f == noise:
            continue
        per, n_lo, n_hi = {}, {}, {}
        for name, rows in groups:
            lo, hi = rows & np.isclose(X[:, j], -1.0), rows & np.isclose(X[:, j], 1.0)
            n_lo[name], n_hi[name] = int(lo.sum()), int(hi.sum())
            per[name] = float(np.mean(y[hi]) - np.mean(y[lo])) if lo.any() and hi.any() else float("nan")
        vals = list(per.values())
        mean = float(np.mean(vals)) if vals and all(np.isfinite(vals)) else float("nan")
        out[f] = {"mean": mean, "per_noise": per if noise in names else {}, "n_low": n_lo, "n_high": n_hi}
    return out


def cancelled_in_aggregate(sens: dict, effects: dict[str, dict[str, dict]], *, small_st: float = 0.05,
                           share: float = 0.25, aggregate: str = "f_optimisation") -> dict[str, list[str]]:
    """Factors whose total index on ``aggregate`` is small (ST < ``small_st``) although they move a
    physical metric: |change low -> high| at some noise level at least ``share`` of the largest
    factor's on that metric.  Factor -> the metrics it moves that much.

    ``effects``: response -> :func:`low_high_effects`.  Such a factor's effects cancel (or are
    weighted away) in the aggregate: a small index there is no evidence that it does nothing.
    """
    agg = sens.get(aggregate) or {}
    out: dict[str, list[str]] = {}
    for resp, eff in effects.items():
        if not is_physical(resp):
            continue
        size = {f: max([abs(v) for v in e["per_noise"].values() if np.isfinite(v)] or
                       ([abs(e["mean"])] if np.isfinite(e["mean"]) else [0.0])) for f, e in eff.items()}
        top = max(size.values(), default=0.0)
        if top <= 0.0:
            continue
        for f, s in size.items():
            st = agg.get(f, {}).get("ST")
            if st is not None and np.isfinite(st) and st < small_st and s >= share * top:
                out.setdefault(f, []).append(resp)
    return out


def constant_levels(y, noise_values, levels: Sequence[float], level_names: Sequence[str]) -> list[str]:
    """The noise levels at which every simulated run gave one value (no variance to share there).

    A surface fitted over both levels is not exactly constant at such a level (its terms
    cancel there only up to the fit's residuals), so its Sobol indices at that level would
    be the fit's noise, not the factors' shares: the caller reports zeros instead.
    """
    y = np.asarray(y, dtype=float)
    noise_values = np.asarray(noise_values, dtype=float)
    scale = max(1.0, float(np.max(np.abs(y)))) if y.size else 1.0
    out = []
    for lv, name in zip(levels, level_names):
        at = y[np.abs(noise_values - lv) < 1e-9]
        if at.size and np.ptp(at) <= 1e-12 * scale:
            out.append(name)
    return out
