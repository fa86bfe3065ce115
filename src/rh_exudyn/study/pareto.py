"""The trade-off front between ride and handling, on the fitted surfaces.

This module owns the two-objective view of the study: which designs inside the factor
box cannot gain in ``f_ride`` without losing in ``f_handling`` (non-dominated designs).

Method: a sweep of the weights of eq. (13).  ``f(optimisation)`` *is* the weighted
mean ``(p_ride f_ride + p_handling f_handling) / (p_ride + p_handling)``; with
``w = p_ride / (p_ride + p_handling)`` swept over [0, 1], each maximum of
``w f_ride + (1 - w) f_handling`` (the two surfaces' terms added with those weights:
again a quadratic surface) is a non-dominated design, found by the study's own
maximiser (multi-start L-BFGS-B plus every vertex).  Reasons for this choice over a
genetic multi-objective search (NSGA-II):

- every front point is the exact optimum of a weighting the engineer can put in the
  targets file, and the front's slope there is ``-w / (1 - w)``: what one more point of
  handling costs in ride;
- it is deterministic, needs no new dependency, and reuses the tested maximiser;
- its limit is stated and checked: only the *supported* (convex-hull) part of the front
  is found.  :func:`front` therefore also samples the box (uniformly, and around each
  front point) and reports how far any sampled design lies beyond the swept front
  (``gap``), so a non-convex bulge would be seen.

The objectives are the surfaces' mean over the noise levels (per-level values are kept
for the report).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.study.threads import single_threaded_blas
from rh_exudyn.study.optimise import maximise
from rh_exudyn.study.optimise import predict as surface_at
from rh_exudyn.study.rsm import Surface, predict_at_levels


@dataclass(frozen=True)
class FrontPoint:
    """A non-dominated design on the surfaces."""

    weight: float  # w = p_ride / (p_ride + p_handling) that makes it optimal
    coded: dict[str, float]
    f_ride: float  # mean over the noise levels (surface)
    f_handling: float
    f_ride_per_noise: dict[str, float]
    f_handling_per_noise: dict[str, float]


@dataclass(frozen=True)
class Front:
    """The swept front, with the sampling check of its completeness."""

    points: tuple[FrontPoint, ...]  # sorted by f_ride, increasing
    weights: tuple[float, ...]
    samples: int
    gap: float  # largest distance a sampled design lies beyond the front (0 when none does)


def weighted(a: Surface, b: Surface, w: float, name: str = "weighted") -> Surface:
    """The surface ``w a + (1 - w) b`` (same factors; terms added)."""
    if tuple(a.factors) != tuple(b.factors):
        raise SpecError(f"the surfaces have different factors {a.factors} and {b.factors}", key="factors")
    terms: dict[str, float] = {}
    for t, c in a.terms.items():
        terms[t] = terms.get(t, 0.0) + w * c
    for t, c in b.terms.items():
        terms[t] = terms.get(t, 0.0) + (1.0 - w) * c
    return replace(a, response=name, terms=terms, p_values={t: float("nan") for t in terms},
                   std_errors={t: float("nan") for t in terms}, conf_int={}, elimination_log=[], curvature=None,
                   fitted=None, observed=None)


def nondominated(F: np.ndarray) -> np.ndarray:
    """Mask of the rows of ``F`` (n, 2), both columns maximised, that no other row dominates."""
    F = np.asarray(F, dtype=float)
    keep = np.ones(len(F), dtype=bool)
    for i in range(len(F)):
        dominated = np.all(F >= F[i], axis=1) & np.any(F > F[i], axis=1)
        keep[i] = not dominated.any()
    return keep


@single_threaded_blas()
def front(ride: Surface, handling: Surface, noise: str | None = "ballast", levels: Sequence[float] = (-1.0, 1.0),
          *, n_weights: int = 21, samples: int = 4000, seed: int = 0, n_starts: int = 4) -> Front:
    """Non-dominated designs of (``ride``, ``handling``), both maximised, by a weight sweep.

    Parameters
    ----------
    ride, handling : rsm.Surface
        Surfaces of the two objectives over the same factors (coded).
    noise, levels
        Noise factor and its coded levels; the objectives are the mean over them.
    n_weights : int
        Weights ``w`` evenly spaced on [0, 1] (>= 2).
    samples : int
        Uniform random designs in the box for the completeness check (``Front.gap``).
    seed : int
        Seed of the maximiser and of the sample.
    n_starts : int
        Random starts of the maximiser per weight (besides the centre and the best vertex).

    Returns
    -------
    Front
        Distinct non-dominated points (closer than 1e-6 in both objectives merged).
    """
    if n_weights < 2:
        raise SpecError(f"expected at least 2 weights, got {n_weights}", key="n_weights")
    weights = np.linspace(0.0, 1.0, int(n_weights))
    found: list[FrontPoint] = []
    for w in weights:
        # the end weights are nudged inside (0, 1) by 1e-4 so that a factor that only the other
        # objective uses is not left at an arbitrary value (a weakly dominated end point)
        w_eff = min(max(float(w), 1e-4), 1.0 - 1e-4)
        opt = maximise(weighted(ride, handling, w_eff), noise, levels, "mean", seed=seed, n_starts=n_starts)
        r = surface_at(ride, opt.coded, noise, levels)
        h = surface_at(handling, opt.coded, noise, levels)
        found.append(FrontPoint(weight=float(w), coded=dict(opt.coded), f_ride=r.objective, f_handling=h.objective,
                                f_ride_per_noise=dict(r.per_noise), f_handling_per_noise=dict(h.per_noise)))
    F = np.array([[p.f_ride, p.f_handling] for p in found])
    mask = nondominated(F)
    points: list[FrontPoint] = []
    for p, m in sorted(zip(found, mask), key=lambda pm: (pm[0].f_ride, -pm[0].f_handling)):
        if m and not any(abs(p.f_ride - q.f_ride) < 1e-6 and abs(p.f_handling - q.f_handling) < 1e-6
                         for q in points):
            points.append(p)
    if not points:
        raise SpecError("the trade-off front is empty", key="front")
    gap = _gap(ride, handling, noise, levels, points, samples, seed)
    return Front(points=tuple(points), weights=tuple(weights.tolist()), samples=int(samples), gap=gap)


def _gap(ride, handling, noise, levels, points, samples, seed) -> float:
    """Largest distance of a uniformly sampled design beyond the front's polyline (outside:
    above f_handling interpolated along f_ride; distance: Euclidean, to the nearest
    segment).  For a front the sweep found whole it is the chord error of the sweep;
    a larger value marks a non-convex stretch the sweep cannot reach."""
    if samples <= 0:
        return 0.0
    controls = [f for f in ride.factors if f != noise]
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1.0, 1.0, size=(int(samples), len(controls)))
    # uniform designs rarely come near the front: add designs scattered around each front point
    # (normal, 0.1 coded, clipped to the box), where a missed non-convex stretch would show
    near = np.array([[p.coded.get(f, 0.0) for f in controls] for p in points])
    local = np.repeat(near, max(1, int(samples) // (4 * len(points))), axis=0)
    X = np.vstack([X, np.clip(local + rng.normal(0.0, 0.1, size=local.shape), -1.0, 1.0)])
    r = predict_at_levels(ride, X, noise, levels).mean(axis=1)
    h = predict_at_levels(handling, X, noise, levels).mean(axis=1)
    pr = np.array([p.f_ride for p in points])
    ph = np.array([p.f_handling for p in points])
    outside = h - np.interp(r, pr, ph) > 0
    if not outside.any():
        return 0.0
    S = np.column_stack([r[outside], h[outside]])
    P = np.column_stack([pr, ph])
    if len(P) == 1:
        return float(np.max(np.linalg.norm(S - P[0], axis=1)))
    a, d = P[:-1], np.diff(P, axis=0)  # segments a + t d, t in [0, 1]
    t = np.clip(np.einsum("skj,kj->sk", S[:, None, :] - a[None], d) / np.maximum(np.sum(d * d, axis=1), 1e-300),
                0.0, 1.0)
    dist = np.linalg.norm(S[:, None, :] - (a[None] + t[..., None] * d[None]), axis=2).min(axis=1)
    return float(np.max(dist))


def select(points: Sequence[FrontPoint], n: int) -> list[FrontPoint]:
    """``n`` points spread along the front by f_ride (both ends included); all if fewer."""
    pts = list(points)
    if len(pts) <= n:
        return pts
    idx = np.unique(np.round(np.linspace(0, len(pts) - 1, n)).astype(int))
    return [pts[i] for i in idx]
