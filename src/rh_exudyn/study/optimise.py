"""Maximisation of a response surface inside the coded box over the noise levels (paper eq. 14).

This module owns the optimisation step of METHOD section 6 and is the only importer of
``scipy.optimize`` (besides the static-equilibrium solver).  The surface is maximised
over the controlled factors in ``[-1, 1]^k`` by minimising the negative of an objective
over the noise levels; the noise factors (the ballast) are not controlled: the surface
is evaluated at each of their levels (:func:`rh_exudyn.study.rsm.predict_at_levels`) and
the predictions are combined by the study's *criterion* (``optimisation.criterion``):

- ``"mean"``: the mean over the noise levels (the paper's choice);
- ``"worst"``: the minimum over the noise levels;
- ``"mean-kstd"``: mean - ``k`` x standard deviation over the noise levels (population
  standard deviation, ``ddof=0``: for two levels it is half their difference).

Search: multi-start L-BFGS-B with the analytic gradient of the surface (a subgradient
for ``worst`` and for ``mean-kstd`` where the levels tie), started from the centre of
the box, ``n_starts`` seeded uniform points and the best vertex.  Because a linear or
bilinear surface (the paper's, which has main effects and two-factor interactions only)
attains its maximum on a vertex of the box, every one of the ``2^k`` vertices is also
evaluated when ``k <= 12``, and the best of all candidates is returned (a vertex wins a
tie within 1e-12, so vertex optima come back exactly at +-1).  A controlled factor that
appears in no term of the surface is held at coded 0 (the baseline) and listed in
``Optimum.inactive``; ``fixed`` holds others at chosen values.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from rh_exudyn import deprecation
from rh_exudyn.errors import SpecError
from rh_exudyn.study.rsm import Surface, noise_settings, parse_term, points_at_levels, predict_at_levels

#: the criteria over the noise levels (the study file's ``optimisation.criterion``)
CRITERIA = ("mean", "worst", "mean-kstd")
#: renamed module constants, importable under the old name for one release
__getattr__ = deprecation.module_attributes(__name__, {"ROBUST_MODES": "CRITERIA"}, globals())


@deprecation.keywords(robust="criterion")
def combine(values, criterion: str = "mean", k: float = 1.0) -> np.ndarray:
    """The study's criterion over the last axis (the noise levels): ``mean``, ``worst``
    (the minimum) or ``mean-kstd`` (mean - k x the population standard deviation, ddof 0).
    The one implementation: the optimiser, the refinement, the move past the box, the
    recommendation and the page's explorer all use it.  (``robust=`` is the deprecated
    name of ``criterion=``.)"""
    v = np.asarray(values, dtype=float)
    if criterion == "mean":
        return v.mean(axis=-1)
    if criterion == "worst":
        return v.min(axis=-1)
    if criterion == "mean-kstd":
        return v.mean(axis=-1) - k * v.std(axis=-1)
    raise SpecError(f"expected criterion in {list(CRITERIA)}, got {criterion!r}", key="criterion")


def gain_percent(gain: float, baseline: float) -> float | None:
    """A gain in percent of the baseline: ``100 gain / |baseline|``.

    ``baseline`` is the baseline's value of the same quantity as the gain (the same
    criterion over the noise levels, or the same metric); its magnitude is the
    denominator, so a gain keeps its sign whatever the baseline's.  None when the
    baseline is 0 or either value is not finite.  The one definition of every
    ``gain_percent`` and ``change_percent`` the study writes.
    """
    gain, baseline = float(gain), float(baseline)
    if baseline == 0.0 or not (math.isfinite(gain) and math.isfinite(baseline)):
        return None
    return 100.0 * gain / abs(baseline)


#: Up to this many controlled factors every vertex of the box is evaluated.
MAX_VERTEX_FACTORS = 12


@deprecation.fields(robust="criterion")
@dataclass(frozen=True)
class Optimum:
    """The optimum of a surface under the study's criterion over the noise levels.

    Attributes
    ----------
    factors : tuple of str
        Controlled factors, the order of ``x``.
    x : numpy.ndarray
        Coded optimum, in ``[-1, 1]`` (fixed factors excluded).
    coded : dict
        Every surface factor that is not noise -> coded value (fixed ones included).
    objective : float
        The criterion at the optimum (response units).
    per_noise : dict
        Noise-level label (``"ballast=-1"``, ``"nominal"`` without noise) -> prediction.
    criterion : str
        ``"mean"``, ``"worst"`` or ``"mean-kstd"`` (``robust`` is its deprecated name).
    k : float
        The ``k`` of ``mean-kstd``.
    noise : tuple of str
        Noise factors.
    coded_noise : tuple of tuple
        The noise settings, one tuple of coded values (order of ``noise``) per label of
        ``per_noise`` (a noise *level* is the name of a setting, e.g. ``gvm``; here only its
        coded value is known).
    source : str
        ``"vertex"``, ``"lbfgsb"`` or ``"given"`` (:func:`evaluate`): which candidate won.
    inactive : tuple of str
        Controlled factors that appear in no term of the surface; held at coded 0.
    n_local : int
        Number of local searches run.
    """

    factors: tuple[str, ...]
    x: np.ndarray = field(repr=False)
    coded: dict[str, float]
    objective: float
    per_noise: dict[str, float]
    criterion: str
    k: float
    noise: tuple[str, ...]
    coded_noise: tuple[tuple[float, ...], ...]
    source: str
    n_local: int
    inactive: tuple[str, ...] = ()


# --------------------------------------------------------------------------- problem


class _Problem:
    """The criterion over the controlled factors and its (sub)gradient."""

    def __init__(self, surface, noise, levels, criterion, k, fixed):
        if not isinstance(surface, Surface):
            raise SpecError(f"maximise needs a Surface. Got {type(surface).__name__}.",
                            key="surface")
        if criterion not in CRITERIA:
            raise SpecError(f"The 'criterion' parameter must be one of {list(CRITERIA)}. Got "
                            f"{criterion!r} instead.", key="criterion")
        if not (isinstance(k, (int, float)) and math.isfinite(k) and k >= 0):
            raise SpecError(f"The 'k' parameter must be a finite number >= 0. Got {k!r} "
                            "instead.", key="k")
        noise = (noise,) if isinstance(noise, str) else tuple(noise or ())
        factors = list(surface.factors)
        for n in noise:
            if n not in factors:
                raise SpecError(f"noise factor {n!r} is not a factor of the surface "
                                f"{factors}.", key="noise")
        fixed = {f: float(v) if isinstance(v, (int, float)) else v
                 for f, v in dict(fixed or {}).items()}
        for f, v in fixed.items():
            if f not in factors or f in noise:
                raise SpecError(f"fixed factor {f!r} must be a controlled factor of the "
                                f"surface {[g for g in factors if g not in noise]}.", key="fixed")
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise SpecError(f"fixed value of {f!r} must be a finite number. Got {v!r}.",
                                key="fixed")
        levels = np.asarray(levels, dtype=float).ravel()
        if noise and (levels.size < 1 or not np.all(np.isfinite(levels))):
            raise SpecError(f"noise 'levels' must be finite numbers. Got {levels.tolist()}.",
                            key="levels")
        self.surface = surface
        self.criterion = criterion
        self.k = float(k)
        self.noise = noise
        self.fixed = fixed
        # a controlled factor that appears in no term cannot move the objective: it is
        # held at the baseline (coded 0) instead of an arbitrary vertex
        used = set()
        for term in surface.terms:
            used |= set(parse_term(term)[1])
        self.inactive = tuple(f for f in factors
                              if f not in noise and f not in fixed and f not in used)
        for f in self.inactive:
            fixed[f] = 0.0
        self.controls = [f for f in factors if f not in noise and f not in fixed]
        self.levels = levels
        self.settings = noise_settings(noise, levels)
        idx = {f: i for i, f in enumerate(factors)}
        self.ci = [idx[f] for f in self.controls]
        every_control = [f for f in factors if f not in noise]
        self._free = [every_control.index(f) for f in self.controls]
        self._held = np.array([float(fixed.get(f, 0.0)) for f in every_control])
        self.labels = [", ".join(f"{n}={_num(v)}" for n, v in zip(noise, s)) or "nominal"
                       for s in self.settings]

    def _every_control(self, X: np.ndarray) -> np.ndarray:
        """(m, d) free controls -> (m, c) every control (the fixed and inactive ones at their values)."""
        X = np.atleast_2d(X)
        out = np.repeat(self._held[None, :], X.shape[0], axis=0)
        out[:, self._free] = X
        return out

    def full(self, X: np.ndarray) -> np.ndarray:
        """(m, d) controlled points -> (m, L, k) surface points."""
        return points_at_levels(self.surface, self._every_control(X), self.noise, self.levels)

    def per_level(self, X: np.ndarray) -> np.ndarray:
        return predict_at_levels(self.surface, self._every_control(X), self.noise, self.levels)

    def combine(self, P: np.ndarray) -> np.ndarray:
        return combine(P, self.criterion, self.k)

    def value(self, X: np.ndarray) -> np.ndarray:
        return self.combine(self.per_level(X))

    def neg_and_grad(self, x: np.ndarray):
        pts = self.full(x)[0]
        p = np.asarray(self.surface.predict(pts))
        g = self.surface.gradient(pts)[:, self.ci]
        if self.criterion == "mean":
            val, grad = p.mean(), g.mean(axis=0)
        elif self.criterion == "worst":
            i = int(np.argmin(p))
            val, grad = p[i], g[i]
        else:
            mean, std = p.mean(), p.std()
            gmean = g.mean(axis=0)
            gstd = ((p - mean)[:, None] * (g - gmean)).mean(axis=0) / std if std > 0 else \
                np.zeros_like(gmean)
            val, grad = mean - self.k * std, gmean - self.k * gstd
        return -float(val), -grad


# ------------------------------------------------------------------------- maximise


@deprecation.keywords(robust="criterion")
def maximise(
    surface: Surface,
    noise: str | Sequence[str] | None = None,
    levels: Sequence[float] = (-1.0, 1.0),
    criterion: str = "mean",
    k: float = 1.0,
    *,
    n_starts: int = 16,
    seed: int = 0,
    vertices: bool | str = "auto",
    fixed: Mapping[str, float] | None = None,
) -> Optimum:
    """Maximise the criterion of ``surface`` over the noise levels, over the controlled factors.

    Parameters
    ----------
    surface : rsm.Surface
        Fitted surface (coded units).
    noise : str or sequence of str, optional
        Uncontrolled factors (e.g. ``"ballast"``); each is set to every value of
        ``levels`` (all combinations when there are several).
    levels : sequence of float
        Coded values of the noise levels, default ``(-1, +1)``.
    criterion : {"mean", "worst", "mean-kstd"}
        How the predictions at the noise levels are combined (see module docstring;
        ``robust=`` is its deprecated name).
    k : float
        Weight of the standard deviation in ``"mean-kstd"`` (>= 0).
    n_starts : int
        Seeded uniform random starts of L-BFGS-B (plus the centre and the best vertex).
    seed : int
        Seed of ``numpy.random.default_rng`` for the starts.
    vertices : {"auto", True, False}
        Evaluate every vertex of the box; ``"auto"``: when there are at most 12
        controlled factors.
    fixed : dict, optional
        Controlled factors held at a coded value instead of being optimised.

    Returns
    -------
    Optimum

    Notes
    -----
    Display or natural values of the optimum come from the study's factors
    (``factor.display(factor.natural(opt.coded[name]))``), never from here.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SpecError(f"The 'seed' parameter must be an int >= 0. Got {seed!r} instead.", key="seed")
    prob = _Problem(surface, noise, levels, criterion, k, fixed)
    if isinstance(n_starts, bool) or not isinstance(n_starts, (int, np.integer)) or n_starts < 0:
        raise SpecError(f"The 'n_starts' parameter must be an int >= 0. Got {n_starts!r} "
                        "instead.", key="n_starts")
    d = len(prob.controls)
    candidates: list[tuple[float, int, np.ndarray, str]] = []
    n_local = 0
    if d == 0:
        x = np.zeros(0)
        candidates.append((float(prob.value(x[None, :])[0]), 0, x, "vertex"))
    else:
        starts = [np.zeros(d)]
        use_vertices = (d <= MAX_VERTEX_FACTORS) if vertices == "auto" else bool(vertices)
        if use_vertices:
            V = np.array(list(itertools.product((-1.0, 1.0), repeat=d)))
            vals = prob.value(V)
            best = int(np.argmax(vals))
            candidates.append((float(vals[best]), 0, V[best].copy(), "vertex"))
            starts.append(V[best].copy())
        rng = np.random.default_rng(seed)
        starts += list(rng.uniform(-1.0, 1.0, size=(n_starts, d)))
        for x0 in starts:
            res = minimize(prob.neg_and_grad, x0, jac=True, method="L-BFGS-B",
                           bounds=[(-1.0, 1.0)] * d,
                           options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 2000})
            n_local += 1
            x = np.clip(res.x, -1.0, 1.0)
            candidates.append((float(prob.value(x[None, :])[0]), 1, x, "lbfgsb"))
    top = max(c[0] for c in candidates)
    # among candidates within 1e-12 of the best, prefer a vertex (exact coordinates)
    winner = min((c for c in candidates if c[0] >= top - 1e-12 * max(1.0, abs(top))),
                 key=lambda c: c[1])
    value, _, x, source = winner
    return _optimum(prob, x, source, n_local)


@deprecation.keywords(robust="criterion")
def predict(surface: Surface, point: Mapping[str, float] | None = None,
            noise: str | Sequence[str] | None = None, levels: Sequence[float] = (-1.0, 1.0),
            criterion: str = "mean", k: float = 1.0) -> Optimum:
    """The criterion and the per-noise predictions at one coded point (no search).

    ``point`` maps controlled factors to coded values; factors not given sit at the
    centre (coded 0).  Returned as an :class:`Optimum` with ``source == "given"``.
    """
    point = dict(point or {})
    noise_t = (noise,) if isinstance(noise, str) else tuple(noise or ())
    for f in point:
        if f not in surface.factors or f in noise_t:
            raise SpecError(f"{f!r} is not a controlled factor of the surface.", key=f)
    fixed = {f: float(point.get(f, 0.0)) for f in surface.factors if f not in noise_t}
    prob = _Problem(surface, noise_t, levels, criterion, k, fixed)
    return _optimum(prob, np.zeros(0), "given", 0)


def _optimum(prob: _Problem, x: np.ndarray, source: str, n_local: int) -> Optimum:
    per = prob.per_level(x[None, :])[0]
    coded = {}
    for f in prob.surface.factors:
        if f in prob.noise:
            continue
        coded[f] = float(prob.fixed[f]) if f in prob.fixed else \
            float(x[prob.controls.index(f)])
    x = np.array(x, dtype=float)
    x.setflags(write=False)
    return Optimum(factors=tuple(prob.controls), x=x, coded=coded,
                   objective=float(prob.combine(per[None, :])[0]),
                   per_noise={lab: float(v) for lab, v in zip(prob.labels, per)},
                   criterion=prob.criterion, k=prob.k, noise=prob.noise,
                   coded_noise=tuple(tuple(s) for s in prob.settings), source=source,
                   n_local=n_local, inactive=prob.inactive)


# --------------------------------------------------------------------------- Table 6


@deprecation.keywords(robust="criterion")
def noise_table(surface: Surface, designs: Mapping[str, Mapping[str, float] | Optimum],
                noise: str | Sequence[str] = "ballast", levels: Sequence[float] = (-1.0, 1.0),
                criterion: str = "mean", k: float = 1.0) -> list[dict]:
    """The paper's Table 6: the surface at each noise level for chosen designs.

    Parameters
    ----------
    surface : rsm.Surface
    designs : dict
        Label -> coded point (controlled factors; missing ones at 0) or an
        :class:`Optimum`.  E.g. ``{"baseline": {}, "optimum": opt}``.
    noise, levels, criterion, k
        As for :func:`maximise`.

    Returns
    -------
    list of dict
        One row per design: ``design``, ``coded``, ``per_noise``, ``mean``, ``worst``,
        ``criterion`` (the value of the chosen criterion; also under its old key ``robust``).
    """
    rows = []
    for label, point in designs.items():
        if isinstance(point, Optimum):
            point = point.coded
        ev = predict(surface, point, noise, levels, criterion, k)
        vals = np.array(list(ev.per_noise.values()))
        rows.append({"design": label, "coded": ev.coded, "per_noise": ev.per_noise,
                     "mean": float(vals.mean()), "worst": float(vals.min()),
                     "criterion": ev.objective, "robust": ev.objective})
    return rows


def format_table6(rows: list[dict], response: str = "objective") -> str:
    """Text table of :func:`noise_table` rows."""
    if not rows:
        return ""
    levels = list(rows[0]["per_noise"])
    width = max(len("Design"), *(len(r["design"]) for r in rows))
    cols = [max(len(lv), 9) for lv in levels]
    head = f"{'Design':<{width}}  " + "  ".join(f"{lv:>{w}}" for lv, w in zip(levels, cols)) \
        + f"  {'mean':>9}  {'worst':>9}"
    lines = [f"Table 6 - {response} predicted at each noise level", head]
    for r in rows:
        vals = "  ".join(f"{r['per_noise'][lv]:>{w}.4f}" for lv, w in zip(levels, cols))
        lines.append(f"{r['design']:<{width}}  {vals}  {r['mean']:>9.4f}  {r['worst']:>9.4f}")
    return "\n".join(lines)


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else f"{v:g}"


# ---------------------------------------------------------------------- direct search


@dataclass(frozen=True)
class DirectResult:
    """Outcome of a bounded direct search on an expensive function (e.g. the simulation)."""

    x: np.ndarray  # best coded point found
    value: float  # its value (maximised)
    start_value: float  # value at the start point
    evaluations: int
    history: tuple[tuple[tuple[float, ...], float], ...]  # (point, value) in evaluation order


def direct_search(func, x0: Sequence[float], *, max_evaluations: int = 40, step: float = 0.5) -> DirectResult:
    """Maximise an expensive ``func(x)`` over the coded box [-1, 1]^k from ``x0``.

    Derivative-free, bounded Powell search (scipy) with a hard cap on function
    evaluations; repeated points are served from a cache.  Used to check a response
    surface's optimum on the simulation itself (the paper's confirmation, taken one
    step further).
    """
    x0 = np.clip(np.asarray(x0, dtype=float), -1.0, 1.0)
    if max_evaluations < 1:
        raise SpecError(f"expected at least 1 evaluation, got {max_evaluations}", key="max_evaluations")
    cache: dict[tuple[float, ...], float] = {}
    history: list[tuple[tuple[float, ...], float]] = []

    class _Budget(Exception):
        pass

    def value(x):
        key = tuple(float(round(v, 12)) for v in np.clip(x, -1.0, 1.0))
        if key not in cache:
            if len(cache) >= max_evaluations:
                raise _Budget
            cache[key] = float(func(np.array(key)))
            history.append((key, cache[key]))
        return -cache[key]

    start = -value(x0)
    try:
        minimize(value, x0, method="Powell", bounds=[(-1.0, 1.0)] * len(x0),
                 options={"maxfev": max_evaluations, "xtol": 1e-3, "ftol": 1e-4,
                          "direc": np.eye(len(x0)) * step})
    except _Budget:
        pass
    best_key = max(cache, key=cache.get)
    return DirectResult(x=np.array(best_key), value=cache[best_key], start_value=start,
                        evaluations=len(cache), history=tuple(history))
