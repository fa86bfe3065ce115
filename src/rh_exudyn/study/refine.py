"""Sequential refinement of a response-surface optimum in a trust region (Myers and Montgomery).

This module owns the step after the confirmation run: when the simulation confirms
less than the surface predicted, by more than the surface's own error, the optimum is
a guess of a surface that is too coarse where it matters.  The classical answer of
response-surface methodology is sequential experimentation: a smaller second-order
design centred on the current optimum, a local surface fitted there, its optimum
confirmed, and the region moved and shrunk until the prediction holds.

One round:

1. The trust region is the box of half-width ``radius`` (coded units of the whole
   study) around the current best point, slid inward so that it stays inside the
   factor box ``[-1, 1]^k`` (a point on a face gets the region ``[1 - 2r, 1]``).
2. The local design is a face-centred composite on the smallest resolution-IV
   fraction (:func:`local_design`: 2^(8-4) + 16 axial + 1 centre = 33 points for the
   paper's 8 factors), in the region's own coded units, run at every noise level.
3. The local surface (:func:`rh_exudyn.study.rsm.fit_surface`, main effects, the
   estimable two-factor interactions, noise interactions and pure quadratics, with
   backward elimination) is maximised inside the region with the study's criterion
   over the noise levels (:func:`rh_exudyn.study.optimise.maximise`).
4. Its optimum is simulated at every noise level (the round's confirmation).  If it
   beats the best point so far it becomes the new centre; the radius is kept when the
   round delivered at least a quarter of the improvement it predicted and shrunk by
   ``shrink`` otherwise.

Stop when the confirmation agrees with the prediction within the surface's own error
(its residual standard error; the study's surface for the start), when an accepted
round gains less than ``stall`` over the best so far or two rounds in a row find
nothing better, or after ``max_rounds``.

Everything here is pure: the simulation comes in as a callback, so the algorithm is
tested on planted functions without a simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.study.threads import single_threaded_blas
from rh_exudyn.study import doe
from rh_exudyn import deprecation
from rh_exudyn.study.optimise import combine, maximise  # noqa: F401 - combine re-exported
from rh_exudyn.study.rsm import Surface, fit_surface

#: simulate(points (m, k) coded, round index, purpose "design" | "confirm") -> (m, L) response per noise level
Simulator = Callable[[np.ndarray, int, str], np.ndarray]


def local_design(names: Sequence[str]) -> np.ndarray:
    """Coded local design of a refinement round: factorial part of the smallest resolution-IV
    fraction, the 2k axial points, one centre (rows x factors, in [-1, 1])."""
    base = doe.fractional_factorial(list(names), resolution=4)
    fact = base.coded[np.all(np.abs(base.coded) == 1.0, axis=1)]
    return np.vstack([fact, doe.axial_points(len(names)), np.zeros((1, len(names)))])


def trust_region(centre: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) coded bounds of the box of half-width ``radius`` around ``centre``, inside [-1, 1]."""
    r = min(float(radius), 1.0)
    low = np.clip(np.asarray(centre, dtype=float) - r, -1.0, 1.0 - 2.0 * r)
    return low, low + 2.0 * r


@dataclass(frozen=True)
class Round:
    """One refinement round (coded units of the study; values of the criterion over the noise levels)."""

    index: int
    centre: tuple[float, ...]
    radius: float
    low: tuple[float, ...]
    high: tuple[float, ...]
    runs: int  # simulated runs of this round (design + confirmation), each at one noise level
    surface_sigma: float  # residual standard error of the local surface
    surface_r2: float
    point: tuple[float, ...]  # the local surface's optimum (coded, study units)
    predicted: float
    predicted_per_noise: tuple[float, ...]
    confirmed: float
    confirmed_per_noise: tuple[float, ...]
    accepted: bool  # the point became the new best
    within_error: bool  # confirmed >= predicted - surface_sigma
    surface: Surface = field(repr=False, default=None)


@dataclass(frozen=True)
class Refinement:
    """The outcome of :func:`refine`.

    ``start_*`` describe the study surface's optimum (its prediction, confirmation and the
    surface's error); ``best_*`` the best confirmed point after the rounds and the
    prediction that proposed it.  ``stop`` says why the rounds ended: ``"confirmed"``
    (the start or a round agreed with its surface within its error), ``"stalled"``
    (a round gained less than ``stall``), ``"max_rounds"``.
    """

    factors: tuple[str, ...]
    rounds: tuple[Round, ...]
    start_point: tuple[float, ...]
    start_predicted: float
    start_confirmed: float
    start_error: float
    best_point: tuple[float, ...]
    best_predicted: float
    best_predicted_per_noise: tuple[float, ...]
    best_confirmed: float
    best_confirmed_per_noise: tuple[float, ...]
    stop: str
    runs: int  # simulated runs of all rounds

    def to_dict(self, levels: Sequence[str]) -> dict:
        """JSON-able record (``levels`` name the noise levels)."""
        def per(vals):
            return dict(zip(levels, vals))
        return {
            "factors": list(self.factors), "stop": self.stop, "runs": self.runs,
            "start": {"coded": dict(zip(self.factors, self.start_point)), "predicted": self.start_predicted,
                      "confirmed": self.start_confirmed, "surface_error": self.start_error},
            "best": {"coded": dict(zip(self.factors, self.best_point)), "predicted": self.best_predicted,
                     "predicted_per_noise": per(self.best_predicted_per_noise),
                     "confirmed": self.best_confirmed, "confirmed_per_noise": per(self.best_confirmed_per_noise)},
            "rounds": [{"round": r.index, "centre": dict(zip(self.factors, r.centre)), "radius": r.radius,
                        "low": dict(zip(self.factors, r.low)), "high": dict(zip(self.factors, r.high)),
                        "runs": r.runs, "surface_sigma": r.surface_sigma, "surface_r2": r.surface_r2,
                        "coded": dict(zip(self.factors, r.point)), "predicted": r.predicted,
                        "predicted_per_noise": per(r.predicted_per_noise), "confirmed": r.confirmed,
                        "confirmed_per_noise": per(r.confirmed_per_noise), "accepted": r.accepted,
                        "within_error": r.within_error} for r in self.rounds],
        }


@deprecation.keywords(robust="criterion")
@single_threaded_blas()
def refine(simulate: Simulator, factors: Sequence[str], start: Sequence[float], start_predicted: float,
           start_confirmed_per_noise: Sequence[float], start_error: float, *,
           start_predicted_per_noise: Sequence[float] | None = None, noise: str | None = "ballast",
           levels: Sequence[float] = (-1.0, 1.0), criterion: str = "mean", k: float = 1.0, alpha: float = 0.05,
           radius: float = 0.5, shrink: float = 0.5, max_rounds: int = 2, stall: float = 0.01,
           seed: int = 0) -> Refinement:
    """Trust-region refinement of an optimum on an expensive function (see the module docstring).

    Parameters
    ----------
    simulate : callable
        ``simulate(points, round, purpose)``: ``points`` (m, k) coded in the study's box,
        returns (m, L) responses, one column per noise level of ``levels`` (NaN for a
        failed run).
    factors : sequence of str
        Controlled factor names (the columns of ``points``).
    start, start_predicted, start_confirmed_per_noise, start_error
        The study surface's optimum (coded), its prediction (the criterion), its
        simulated response per noise level, and the surface's error (residual standard
        error, response units).
    start_predicted_per_noise : sequence of float, optional
        The surface's prediction of the start at each noise level (for the record).
    noise : str or None
        Name of the noise factor in the local fits (None: a single level).
    levels : sequence of float
        Coded noise levels, the columns of ``simulate``'s result.
    criterion, k
        The criterion over the noise levels (as :func:`rh_exudyn.study.optimise.maximise`; ``robust=`` is
        its deprecated name).
    alpha : float
        Significance level of the local fits' elimination.
    radius, shrink : float
        Initial half-width of the trust region (coded, in (0, 1]) and its shrink factor (0, 1).
    max_rounds : int
        At most this many rounds (0: only the stop test of the start).
    stall : float
        A round that gains less than this over the best so far ends the refinement
        (response units).
    seed : int
        Seed of the maximiser's random starts.
    """
    factors = tuple(factors)
    kf = len(factors)
    if not 0.0 < radius <= 1.0:
        raise SpecError(f"expected a trust-region radius in (0, 1], got {radius!r}", key="radius")
    if not 0.0 < shrink < 1.0:
        raise SpecError(f"expected a shrink factor in (0, 1), got {shrink!r}", key="shrink")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, int) or max_rounds < 0:
        raise SpecError(f"expected max_rounds >= 0, got {max_rounds!r}", key="max_rounds")
    levels = tuple(float(v) for v in levels) if noise else (0.0,)
    best_x = np.clip(np.asarray(start, dtype=float), -1.0, 1.0)
    best_conf = np.asarray(start_confirmed_per_noise, dtype=float)
    best_val = float(combine(best_conf, criterion, k))
    best_pred = float(start_predicted)
    best_pred_per = tuple(float(v) for v in start_predicted_per_noise) if start_predicted_per_noise is not None \
        else tuple(math.nan for _ in levels)
    error = float(start_error) if math.isfinite(start_error) else 0.0
    rounds: list[Round] = []
    total = 0
    stop = "confirmed" if best_val >= best_pred - error else "max_rounds"
    local = local_design(factors)
    r = float(radius)
    names = list(factors) + ([noise] if noise else [])
    for index in range(1, max_rounds + 1):
        if stop == "confirmed":
            break
        low, high = trust_region(best_x, r)
        mid, half = 0.5 * (low + high), 0.5 * (high - low)
        points = mid + local * half
        y = np.asarray(simulate(points, index, "design"), dtype=float).reshape(len(points), len(levels))
        total += y.size
        X = np.vstack([np.column_stack([local, np.full(len(local), lv)]) if noise else local for lv in levels])
        Y = np.concatenate([y[:, j] for j in range(len(levels))])
        ok = np.isfinite(Y)
        surf = fit_surface((X[ok], Y[ok]), "local", names, alpha=alpha)
        opt = maximise(surf, noise, levels if noise else (-1.0, 1.0), criterion=criterion, k=k, seed=seed)
        xl = np.array([opt.coded[f] for f in factors])
        point = np.clip(mid + xl * half, -1.0, 1.0)
        conf = np.asarray(simulate(point[None, :], index, "confirm"), dtype=float).reshape(len(levels))
        total += conf.size
        value = float(combine(conf, criterion, k)) if np.all(np.isfinite(conf)) else -math.inf
        sigma = surf.sigma if math.isfinite(surf.sigma) else 0.0
        predicted_gain = opt.objective - best_val
        gained = value - best_val
        accepted = gained > 0
        within = value >= opt.objective - sigma
        rounds.append(Round(index=index, centre=tuple(best_x.tolist()), radius=r, low=tuple(low.tolist()),
                            high=tuple(high.tolist()), runs=int(y.size + conf.size), surface_sigma=float(surf.sigma),
                            surface_r2=float(surf.r2), point=tuple(point.tolist()), predicted=float(opt.objective),
                            predicted_per_noise=tuple(opt.per_noise.values()), confirmed=value,
                            confirmed_per_noise=tuple(conf.tolist()), accepted=accepted, within_error=bool(within),
                            surface=surf))
        if accepted:
            best_x, best_conf, best_val = point, conf, value
            best_pred, best_pred_per = float(opt.objective), tuple(opt.per_noise.values())
        if not (predicted_gain > 0 and gained >= 0.25 * predicted_gain):
            r *= shrink
        rejected_before = bool(rounds[:-1]) and not rounds[-2].accepted
        if within and accepted:
            stop = "confirmed"
        elif (accepted and gained < stall) or (not accepted and rejected_before):
            stop = "stalled"
            break
        else:
            stop = "max_rounds"
    return Refinement(factors=factors, rounds=tuple(rounds), start_point=tuple(np.asarray(start, float).tolist()),
                      start_predicted=float(start_predicted),
                      start_confirmed=float(combine(np.asarray(start_confirmed_per_noise, float), criterion, k)),
                      start_error=error, best_point=tuple(best_x.tolist()), best_predicted=best_pred,
                      best_predicted_per_noise=best_pred_per, best_confirmed=best_val,
                      best_confirmed_per_noise=tuple(best_conf.tolist()), stop=stop, runs=total)
