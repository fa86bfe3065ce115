"""Robustness of a design to production tolerances, on the fitted surface.

This module owns what follows from the study file's ``tolerances`` section (read by the
schema layer into ``Study.tolerances``, :class:`rh_exudyn.files.spec.Tolerance`): a
built part is never the drawing.  Each tolerance scatters one factor around the
design's value:

- ``value`` in the factor's natural unit (``1 psi``, ``0.1 mm``) or in percent
  (``5 %``) of the factor's centre value; for a ``relative`` factor (the dampers, whose
  natural value is a fraction of the nominal curve) a percentage is that fraction
  (``10 %`` = +-0.1 of the nominal damping).  The spread is the same at every design;
- ``distribution: normal`` (``value`` is the standard deviation) or ``uniform``
  (``value`` is the half-width of +- value).

Monte Carlo on the surface: ``n`` seeded samples of the scatter (the same standard
sample for every design: common random numbers) give the distribution of the response
at each noise level and over the noise levels pooled: mean, standard deviation, 5th
percentile and the probability of falling below a reference (the baseline's nominal
value).  A scattered design may leave the factor box; the surface is then extrapolated
a little (the share of such samples is reported), which is why a stated number of
simulated samples checks it.

The robust optimum (:func:`robust_optimum`) maximises ``mean - k std`` over the noise
levels and the tolerance scatter together (a sample-average over a fixed sample),
by multi-start L-BFGS-B in the coded box.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.study.threads import single_threaded_blas
from rh_exudyn.files.spec import Tolerance
from rh_exudyn.study.rsm import predict_at_levels


def tolerance_record(tol, factor) -> dict:
    """JSON-able record of a tolerance (``files.spec.Tolerance``), its value in the factor's display unit."""
    return {"factor": tol.factor, "value": factor.display(tol.value), "unit": factor.unit,
            "distribution": tol.distribution}


def standard_sample(tolerances: Sequence[Tolerance], n: int, seed: int = 0) -> np.ndarray:
    """(n, len(tolerances)) standard draws: N(0, 1) for normal, U(-1, 1) for uniform (seeded)."""
    rng = np.random.default_rng(seed)
    cols = [rng.standard_normal(n) if t.distribution == "normal" else rng.uniform(-1.0, 1.0, n)
            for t in tolerances]
    return np.column_stack(cols) if cols else np.zeros((n, 0))


def scattered(x: Sequence[float], controls: Sequence[str], factors, tolerances: Sequence[Tolerance],
              z: np.ndarray) -> np.ndarray:
    """Coded designs (n, k) of the design ``x`` (coded, order ``controls``) under the scatter ``z``."""
    x = np.asarray(x, dtype=float)
    by_name = {f.name: f for f in factors}
    pts = np.repeat(x[None, :], z.shape[0], axis=0)
    for j, tol in enumerate(tolerances):
        i = list(controls).index(tol.factor)
        pts[:, i] = x[i] + z[:, j] * tol.value / by_name[tol.factor].half_range
    return pts


def stats(values: np.ndarray, reference: float) -> dict[str, float]:
    """Mean, std (ddof 0), 5th percentile and P(value < reference) of a sample."""
    v = np.asarray(values, dtype=float).ravel()
    return {"mean": float(v.mean()), "std": float(v.std()), "p5": float(np.percentile(v, 5)),
            "prob_below": float(np.mean(v < reference)), "n": int(v.size)}


@dataclass(frozen=True)
class Distribution:
    """The response of one design under the tolerance scatter (surface Monte Carlo)."""

    coded: dict[str, float]
    nominal_per_noise: dict[str, float]
    per_noise: dict[str, dict[str, float]]  # level -> stats
    pooled: dict[str, float]  # stats over every level and sample
    mean_over_noise: dict[str, float]  # stats of the per-sample mean over the levels
    outside_box: float  # share of samples with a factor outside [-1, 1]
    samples: np.ndarray  # (n,) per-sample mean over the levels (for the histogram)

    def to_dict(self) -> dict:
        return {"coded": self.coded, "nominal_per_noise": self.nominal_per_noise, "per_noise": self.per_noise,
                "pooled": self.pooled, "mean_over_noise": self.mean_over_noise, "outside_box": self.outside_box}


def distribution(surface, x: Mapping[str, float], factors, tolerances: Sequence[Tolerance], *, noise="ballast",
                 levels=(-1.0, 1.0), level_names=None, reference, n: int = 4000, seed: int = 0
                 ) -> Distribution:
    """Surface Monte Carlo of the response at the coded design ``x`` under ``tolerances``.

    ``reference`` is one value, or one per noise level (then their mean is the reference of
    the mean over the levels and of the pooled sample).
    """
    controls = [f for f in surface.factors if f != noise]
    x_arr = np.array([float(x.get(f, 0.0)) for f in controls])
    z = standard_sample(tolerances, n, seed)
    pts = scattered(x_arr, controls, factors, tolerances, z)
    P = predict_at_levels(surface, pts, noise, levels)
    nominal = predict_at_levels(surface, x_arr[None, :], noise, levels)[0]
    names = list(level_names or ([f"{noise}={v:g}" for v in levels] if noise else ["nominal"]))
    refs = np.broadcast_to(np.asarray(reference, dtype=float), (P.shape[1],))
    ref = float(refs.mean())
    return Distribution(coded=dict(zip(controls, x_arr.tolist())),
                        nominal_per_noise=dict(zip(names, nominal.tolist())),
                        per_noise={nm: stats(P[:, j], float(refs[j])) for j, nm in enumerate(names)},
                        pooled=stats(P, ref), mean_over_noise=stats(P.mean(axis=1), ref),
                        outside_box=float(np.mean(np.any(np.abs(pts) > 1.0 + 1e-12, axis=1))),
                        samples=P.mean(axis=1))


@dataclass(frozen=True)
class RobustOptimum:
    """The design that maximises mean - k std over the noise levels and the tolerance scatter."""

    coded: dict[str, float]
    value: float  # mean - k std (surface, pooled sample)
    mean: float
    std: float
    k: float
    nominal: float  # its nominal value (mean over the levels, no scatter)


def robust_value(surface, x: np.ndarray, controls, factors, tolerances, z, noise, levels, k: float):
    """(mean - k std, mean, std) of the pooled predictions at the design ``x`` under the scatter ``z``."""
    P = predict_at_levels(surface, scattered(x, controls, factors, tolerances, z), noise, levels)
    m, s = float(P.mean()), float(P.std())
    return m - k * s, m, s


@single_threaded_blas()
def robust_optimum(surface, factors, tolerances: Sequence[Tolerance], *, noise="ballast", levels=(-1.0, 1.0),
                   k: float = 1.0, n: int = 256, seed: int = 0, starts: Sequence[Mapping[str, float]] = (),
                   n_random: int = 8) -> RobustOptimum:
    """Maximise ``mean - k std`` over the noise levels and the tolerance scatter (fixed sample of ``n``).

    Multi-start L-BFGS-B (finite-difference gradient) in the coded box, from the given
    ``starts`` (e.g. the nominal optimum), the centre and ``n_random`` seeded points.
    """
    from scipy.optimize import minimize

    if not (math.isfinite(k) and k >= 0):
        raise SpecError(f"expected k >= 0, found {k!r}", key="k")
    controls = [f for f in surface.factors if f != noise]
    d = len(controls)
    z = standard_sample(tolerances, n, seed)
    rng = np.random.default_rng(seed)
    x0s = [np.array([float(s.get(f, 0.0)) for f in controls]) for s in starts]
    x0s += [np.zeros(d)] + list(rng.uniform(-1.0, 1.0, size=(n_random, d)))

    def neg(x):
        return -robust_value(surface, x, controls, factors, tolerances, z, noise, levels, k)[0]

    best = None
    for x0 in x0s:
        res = minimize(neg, np.clip(x0, -1, 1), method="L-BFGS-B", bounds=[(-1.0, 1.0)] * d,
                       options={"maxiter": 500})
        x = np.clip(res.x, -1.0, 1.0)
        val = -neg(x)
        if best is None or val > best[0]:
            best = (val, x)
    val, x = best
    v, m, s = robust_value(surface, x, controls, factors, tolerances, z, noise, levels, k)
    nominal = float(predict_at_levels(surface, x[None, :], noise, levels)[0].mean())
    return RobustOptimum(coded=dict(zip(controls, x.tolist())), value=v, mean=m, std=s, k=float(k),
                         nominal=nominal)
