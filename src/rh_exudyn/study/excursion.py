"""Leaving the factor box within engineering limits: sequential RSM by steepest ascent.

When the study's confirmed optimum sits on a bound of the factor box and the study
declares per-factor ``limits`` (hard engineering limits, wider than the DOE range), the
best car probably lies outside the box.  Response-surface methodology's answer is
sequential experimentation (Myers and Montgomery, *Response Surface Methodology*, ch. 5
and 6): follow the path of steepest ascent of the current surface, confirm each step
by simulation, and where the simulated response stops improving run a new local
design and fit a new surface there.

One move (all coordinates are coded units of the study's box; the box is
``[-1, 1]^k``, the limits ``[lo_i, hi_i]`` with ``lo_i <= -1`` and ``hi_i >= 1``):

1. The *outward set*: the factors at a bound of the current region (the box at first,
   then the last local design's region) whose surface gradient points outward and
   whose limit lies further out.  Empty: stop (``interior`` when the optimum is
   inside the region or the surface points inward; ``at_limit`` when every factor that
   the surface would push further already sits at its limit).
2. The path: from the current best point, steps of ``step`` coded units along the
   gradient restricted to the outward set (the largest component moves ``step``),
   clipped to the limits.  Each step is simulated at every noise level; the path ends
   at the first step that does not improve the criterion over the noise levels, at a limit, or after
   ``max_path`` steps.  No improving step: stop (``no_gain``).
3. A local face-centred composite (:func:`rh_exudyn.study.refine.local_design`) of
   half-width ``radius`` around the best path point, slid to stay inside the limits, is
   simulated; a local surface is fitted (:func:`rh_exudyn.study.rsm.fit_surface`) and
   maximised in its region, and that optimum is confirmed.  The better of it and the
   best path point is the new best; the local region becomes the current region.

Stop also when the next simulation would exceed the run ``budget`` (``budget``).

Then, with the budget left, a *polish on the simulation*: a pattern search (Hooke and
Jeeves, J. ACM 8, 1961; Kolda, Lewis and Torczon, SIAM Review 45, 2003) from the best
simulated point.  The surfaces' lack of
fit on the bundled car (s of about 0.2 from the bumper contacts and the clipped scores)
is larger than the gains left near the optimum, so a quadratic cannot resolve them and a
direct search on the simulation can.  An exploratory sweep moves each factor in turn by
``polish_step`` coded units up or down (the factors in the order of the last surface's
slopes, the side that last paid first), clipped to the limits, simulated at every noise
level and kept where it improves; after a sweep that improved, a pattern move repeats the
sweep's whole displacement and explores around the point it reaches, for as long as that
pays (this follows a ridge across several factors, such as the balance between the front
and rear anti-roll bars, which single-factor steps cannot); when a sweep improves
nothing, the step halves, down to ``polish_min_step``
(``converged``: a local optimum of the simulation at that resolution) or until the next
poll would exceed the budget (``budget``).  It runs only after the ascent simulated
something (an interior box optimum is the refinement's business, not this stage's).

Every point reported as best was simulated: the excursion never returns a prediction
as a result.  Everything here is pure (the simulation comes in as a callback), so the
algorithm is tested on planted functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from rh_exudyn import deprecation
from rh_exudyn.errors import SpecError
from rh_exudyn.study.optimise import combine, maximise
from rh_exudyn.study.optimise import predict as surface_at
from rh_exudyn.study.refine import local_design
from rh_exudyn.study.rsm import Surface, fit_surface
from rh_exudyn.study.threads import single_threaded_blas

#: simulate(points (m, k) coded study units, purpose "path" | "design" | "confirm") -> (m, L)
Simulator = Callable[[np.ndarray, str], np.ndarray]

#: a coordinate within this of a bound sits on it (coded units)
ON_BOUND = 1e-6

STOP_REASONS = {
    "interior": "the confirmed optimum is inside the explored region, or the surface promises nothing further out",
    "at_limit": "every factor the surface would push further already sits at its engineering limit",
    "no_gain": "the first step along the path of steepest ascent did not improve the simulated objective",
    "budget": "the next simulation would exceed the run budget",
}

POLISH_STOPS = {
    "converged": "no single-factor step of the smallest size improved the simulated objective (a local optimum "
                 "of the simulation at that resolution)",
    "budget": "the next poll would exceed the run budget",
    "skipped": "nothing was left to polish (the ascent simulated nothing or spent the budget)",
}


@dataclass(frozen=True)
class Point:
    """A simulated point of the excursion (coded, study units)."""

    kind: str  # "path" | "design" (a local design's run) | "confirm" | "poll"
    move: int
    coded: tuple[float, ...]
    per_noise: tuple[float, ...]
    value: float  # the criterion over the noise levels (-inf when a run failed)
    predicted: float | None = None
    accepted: bool | None = None  # a poll: it improved on the best so far and became the new best


@dataclass(frozen=True)
class Move:
    """One move: its path, the local region and surface, and the point it ended at."""

    index: int
    outward: tuple[str, ...]
    direction: tuple[float, ...]
    path: tuple[Point, ...]
    low: tuple[float, ...] | None = None
    high: tuple[float, ...] | None = None
    design_runs: int = 0
    design_failed: int = 0
    confirm: Point | None = None
    surface: Surface | None = field(default=None, repr=False)
    #: a run of the local design that beat both its surface's optimum and the best before (it becomes the best)
    design_best: Point | None = None

    def points(self) -> tuple[Point, ...]:
        """Its points in the order they were simulated: the path, the design's best run, the confirmation."""
        return (*self.path, *([self.design_best] if self.design_best else []), *([self.confirm] if self.confirm else []))


@dataclass(frozen=True)
class Excursion:
    factors: tuple[str, ...]
    start_point: tuple[float, ...]
    start_value: float
    best_point: tuple[float, ...]
    best_value: float
    best_per_noise: tuple[float, ...]
    moves: tuple[Move, ...]
    stop: str
    runs: int
    budget: int
    failed: int
    at_limit: tuple[str, ...]  # factors of the best point sitting on a limit
    polish: tuple[Point, ...] = ()  # the pattern search's polls, in order (move = 0)
    polish_stop: str = "skipped"
    polish_step: float | None = None  # the last step size polled (coded units)
    polish_runs: int = 0
    polish_gain: float = 0.0  # simulated gain of the polish over the ascent's best

    @property
    def gain(self) -> float:
        """Simulated gain of the best point over the start (the criterion over the noise levels)."""
        return self.best_value - self.start_value

    @property
    def left_box(self) -> bool:
        return bool(np.any(np.abs(np.asarray(self.best_point)) > 1.0 + ON_BOUND))

    def to_dict(self, levels: Sequence[str]) -> dict:
        def per(vals):
            return dict(zip(levels, vals))

        def pt(p: Point) -> dict:
            return {"kind": p.kind, "move": p.move, "coded": dict(zip(self.factors, p.coded)),
                    "simulated": per(p.per_noise), "value": p.value, "predicted": p.predicted,
                    **({} if p.accepted is None else {"accepted": p.accepted})}

        return {"factors": list(self.factors), "stop": self.stop, "stop_reason": STOP_REASONS[self.stop],
                "runs": self.runs, "budget": self.budget, "failed": self.failed,
                "start": {"coded": dict(zip(self.factors, self.start_point)), "value": self.start_value},
                "best": {"coded": dict(zip(self.factors, self.best_point)), "value": self.best_value,
                         "simulated": per(self.best_per_noise)},
                "gain": self.gain, "left_box": self.left_box, "at_limit": list(self.at_limit),
                "moves": [{"move": m.index, "outward": list(m.outward),
                           "direction": dict(zip(self.factors, m.direction)), "path": [pt(p) for p in m.path],
                           "region": None if m.low is None else {"low": dict(zip(self.factors, m.low)),
                                                                 "high": dict(zip(self.factors, m.high))},
                           "design_runs": m.design_runs, "design_failed": m.design_failed,
                           "design_best": None if m.design_best is None else pt(m.design_best),
                           "confirm": None if m.confirm is None else pt(m.confirm)} for m in self.moves],
                "polish": {"stop": self.polish_stop, "stop_reason": POLISH_STOPS[self.polish_stop],
                           "runs": self.polish_runs, "gain": self.polish_gain, "step": self.polish_step,
                           "polls": len(self.polish), "improved": sum(1 for p in self.polish if p.accepted)},
                "points": [pt(p) for m in self.moves for p in m.points()] + [pt(p) for p in self.polish]}


def _snap(x: np.ndarray) -> np.ndarray:
    """Round-off of a sum of steps to the nearest multiple of 1e-9 coded units (a path that returns
    to the box centre of a relative factor reads 0 %, not 4e-15 %)."""
    return np.round(x, 9)


def region(centre: np.ndarray, radius: float, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Box of half-width ``radius`` around ``centre``, slid (then shrunk if needed) to stay in [lo, hi]."""
    half = np.minimum(float(radius), 0.5 * (hi - lo))
    low = np.clip(centre - half, lo, hi - 2.0 * half)
    return low, low + 2.0 * half


class _Model:
    """A surface and the coding of the region it was fitted on (study coded -> local coded)."""

    def __init__(self, surface: Surface, factors, noise, levels, criterion, k, mid=None, half=None):
        self.surface, self.factors, self.noise, self.levels = surface, tuple(factors), noise, levels
        self.criterion, self.k = criterion, k
        n = len(self.factors)
        self.mid = np.zeros(n) if mid is None else np.asarray(mid, float)
        self.half = np.ones(n) if half is None else np.asarray(half, float)

    def value(self, x: np.ndarray) -> float:
        u = (np.asarray(x, float) - self.mid) / self.half
        return surface_at(self.surface, dict(zip(self.factors, u)), self.noise, self.levels, self.criterion,
                          self.k).objective

    def gradient(self, x: np.ndarray, h: float = 1e-5) -> np.ndarray:
        """Central differences of the criterion (exact for the polynomial surfaces up to round-off;
        the worst-level criterion is piecewise smooth)."""
        x = np.asarray(x, float)
        g = np.zeros_like(x)
        for i in range(len(x)):
            e = np.zeros_like(x)
            e[i] = h
            g[i] = (self.value(x + e) - self.value(x - e)) / (2.0 * h)
        return g


@deprecation.keywords(robust="criterion")
@single_threaded_blas()
def excursion(simulate: Simulator, factors: Sequence[str], start: Sequence[float],
              start_per_noise: Sequence[float], surface: Surface, lo: Sequence[float], hi: Sequence[float], *,
              noise: str | None = "ballast", levels: Sequence[float] = (-1.0, 1.0), criterion: str = "mean",
              k: float = 1.0, alpha: float = 0.05, budget: int = 200, step: float = 0.5, radius: float = 0.5,
              max_path: int = 8, seed: int = 0, polish: bool = True, polish_step: float = 0.5,
              polish_min_step: float = 0.125) -> Excursion:
    """Sequential steepest ascent beyond the factor box within the limits (see the module docstring).

    Parameters
    ----------
    simulate : callable
        ``simulate(points, purpose)``: ``points`` (m, k) in the study's coded units (they
        may lie outside [-1, 1], never outside the limits), returns (m, L) responses, one
        column per noise level of ``levels`` (NaN for a failed run).
    factors, start, start_per_noise
        Controlled factor names, the confirmed optimum (coded) and its simulated response
        per noise level.
    surface : Surface
        The study's surface (coded units of the box).
    lo, hi : sequence of float
        The engineering limits in the study's coded units (``lo <= -1``, ``hi >= 1``).
    budget : int
        Most simulations (runs at one noise level) the excursion may spend.
    step, radius : float
        Step along the path and half-width of a local design (coded units of the box).
    max_path : int
        Most steps of one path.
    polish, polish_step, polish_min_step
        Whether the budget left after the ascent goes to the pattern search on the simulation,
        its first and smallest step (coded units of the box).
    """
    factors = tuple(factors)
    n = len(factors)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if lo.shape != (n,) or hi.shape != (n,):
        raise SpecError(f"expected limits for the {n} factors, got {lo.shape} and {hi.shape}", key="limits")
    if np.any(lo > -1.0 + ON_BOUND) or np.any(hi < 1.0 - ON_BOUND):
        raise SpecError("expected limits outside the factor box (coded lo <= -1, hi >= 1)", key="limits")
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 0:
        raise SpecError(f"expected a run budget >= 0, got {budget!r}", key="budget")
    if not (step > 0 and radius > 0 and max_path >= 1):
        raise SpecError(f"expected step > 0, radius > 0, max_path >= 1, got {step}, {radius}, {max_path}", key="step")
    if polish and not (ON_BOUND < polish_min_step <= polish_step < math.inf):
        raise SpecError(f"expected {ON_BOUND:g} < polish_min_step <= polish_step < inf, got {polish_min_step}, "
                        f"{polish_step}", key="polish_step")
    lv = tuple(float(v) for v in levels) if noise else (0.0,)
    L = len(lv)
    names = list(factors) + ([noise] if noise else [])
    x = np.clip(np.asarray(start, float), lo, hi)
    y0 = np.asarray(start_per_noise, float)
    val = float(combine(y0, criterion, k)) if np.all(np.isfinite(y0)) else -math.inf
    start_val, best_per = val, tuple(y0.tolist())
    model = _Model(surface, factors, noise, lv, criterion, k)
    reg_lo, reg_hi = -np.ones(n), np.ones(n)
    moves: list[Move] = []
    stop = "interior"

    def crit(y: np.ndarray) -> float:
        return float(combine(y, criterion, k)) if np.all(np.isfinite(y)) else -math.inf

    known = _Known(simulate, L)
    known.add(x, y0)  # the start: simulated by the study before

    def outward(room) -> tuple[str, ...]:
        return tuple(f for f, r in zip(factors, room) if r)

    for index in range(1, 10_000):
        g = model.gradient(x)
        up = (x >= reg_hi - ON_BOUND) & (g > 0)
        down = (x <= reg_lo + ON_BOUND) & (g < 0)
        room = (up & (x < hi - ON_BOUND)) | (down & (x > lo + ON_BOUND))
        if not room.any():
            stop = "at_limit" if (up | down).any() else "interior"
            break
        d = np.where(room, g, 0.0)
        d = d / np.max(np.abs(d))
        path: list[Point] = []
        best_path = None
        p_prev = x
        for j in range(1, max_path + 1):
            p = _on_grid(x + j * step * d, lo, hi)
            if np.allclose(p, p_prev, atol=ON_BOUND, rtol=0.0):
                break  # the path has reached the limits
            if known.runs + known.cost(p[None, :]) > budget:
                stop = "budget"
                break
            y = known.run(p[None, :], "path")[0]
            p = known.point_of(p)  # the coordinates it was simulated at (within SAME_POINT of p)
            v = crit(y)
            path.append(Point("path", index, tuple(p.tolist()), tuple(y.tolist()), v, model.value(p)))
            p_prev = p
            if v > (best_path[2] if best_path else val) + GAIN_TOL:
                best_path = (p, y, v)
            else:
                break  # the simulated objective stopped improving
        if best_path is None:
            moves.append(Move(index, outward(room), tuple(d.tolist()), tuple(path)))
            if stop != "budget":
                stop = "no_gain"
            break
        x, val, best_per = best_path[0], best_path[2], tuple(best_path[1].tolist())
        local = local_design(factors)
        low, high = region(x, radius, lo, hi)
        mid, half = 0.5 * (low + high), 0.5 * (high - low)
        design = np.clip(mid + local * half, lo, hi)
        if known.runs + known.cost(design) + L > budget:
            moves.append(Move(index, outward(room), tuple(d.tolist()), tuple(path)))
            stop = "budget"
            break
        before = (known.runs, known.failed)
        yd = known.run(design, "design")
        design_runs, design_failed = known.runs - before[0], known.failed - before[1]
        X = np.vstack([np.column_stack([local, np.full(len(local), v)]) if noise else local for v in lv])
        Y = np.concatenate([yd[:, j] for j in range(L)])
        ok = np.isfinite(Y)
        surf = fit_surface((X[ok], Y[ok]), "local", names, alpha=alpha)
        opt = maximise(surf, noise, lv if noise else (-1.0, 1.0), criterion=criterion, k=k, seed=seed)
        p = _on_grid(mid + np.array([opt.coded[f] for f in factors]) * half, lo, hi)
        yc = known.run(p[None, :], "confirm")[0]
        p = known.point_of(p)  # the coordinates it was simulated at (a design point already run: that one)
        conf = Point("confirm", index, tuple(p.tolist()), tuple(yc.tolist()), crit(yc), float(opt.objective))
        dv = np.array([crit(r) for r in yd])
        jb = int(np.argmax(dv))
        design_best = None
        if dv[jb] > max(val, conf.value) + GAIN_TOL:  # a run of the design beat its surface's optimum
            at = known.point_of(design[jb])
            design_best = Point("design", index, tuple(at.tolist()), tuple(yd[jb].tolist()), float(dv[jb]),
                                model.value(at))
        moves.append(Move(index, outward(room), tuple(d.tolist()), tuple(path), tuple(low.tolist()),
                          tuple(high.tolist()), design_runs, design_failed, conf, surf, design_best))
        for cand in (conf, design_best):
            if cand is not None and cand.value > val + GAIN_TOL:
                x, val, best_per = np.asarray(cand.coded), cand.value, cand.per_noise
        model = _Model(surf, factors, noise, lv, criterion, k, mid=mid, half=half)
        reg_lo, reg_hi = low, high
    polls: list[Point] = []
    polish_stop, last_step, ascent_runs, ascent_val = "skipped", None, known.runs, val
    if polish and known.runs > 0:  # the ascent simulated something (a local design that did not fit leaves budget)
        x, val, best_per, polls, polish_stop, last_step = _pattern_search(
            known, crit, model, x, val, best_per, lo, hi, budget, polish_step, polish_min_step)
    at_limit = tuple(f for f, xi, a, b in zip(factors, x, lo, hi) if xi <= a + ON_BOUND or xi >= b - ON_BOUND)
    return Excursion(factors=factors, start_point=tuple(np.asarray(start, float).tolist()), start_value=start_val,
                     best_point=tuple(np.asarray(x, float).tolist()), best_value=val, best_per_noise=tuple(best_per),
                     moves=tuple(moves), stop=stop, runs=known.runs, budget=int(budget), failed=known.failed,
                     at_limit=at_limit, polish=tuple(polls), polish_stop=polish_stop, polish_step=last_step,
                     polish_runs=known.runs - ascent_runs, polish_gain=val - ascent_val if polls else 0.0)


#: a simulated improvement smaller than this (criterion units) is no improvement (round-off)
GAIN_TOL = 1e-9
#: two coded points closer than this (max norm) are the same point (simulated once)
SAME_POINT = 1e-9


def _on_grid(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """A computed point rounded to 1e-9 coded units, then clipped: the limits themselves are exact."""
    return np.clip(_snap(np.asarray(x, float)), lo, hi)


class _Known:
    """Every point the excursion simulated (coded) with its per-noise responses: a point within
    :data:`SAME_POINT` of one of them is never simulated again.  Counts the runs and failures."""

    def __init__(self, simulate: Simulator, L: int):
        self.simulate, self.L = simulate, L
        self.points: list[np.ndarray] = []
        self.ys: list[np.ndarray] = []
        self.runs = self.failed = 0

    def find(self, p) -> int | None:
        if not self.points:
            return None
        dist = np.max(np.abs(np.asarray(self.points) - np.asarray(p, float)), axis=1)
        i = int(np.argmin(dist))
        return i if dist[i] <= SAME_POINT else None

    def add(self, p, y) -> None:
        self.points.append(np.asarray(p, float).copy())
        self.ys.append(np.asarray(y, float).copy())

    def point_of(self, p) -> np.ndarray:
        i = self.find(p)
        return np.asarray(p, float) if i is None else self.points[i]

    def cost(self, points) -> int:
        """Runs that simulating ``points`` would take (the new ones, once each)."""
        fresh: list[np.ndarray] = []
        for p in np.atleast_2d(points):
            if self.find(p) is None and not any(np.max(np.abs(q - p)) <= SAME_POINT for q in fresh):
                fresh.append(p)
        return len(fresh) * self.L

    def run(self, points, purpose: str) -> np.ndarray:
        """(m, L) responses at ``points``: the new ones simulated (one batch), the others as they were."""
        pts = np.atleast_2d(np.asarray(points, float))
        new = []
        for j, p in enumerate(pts):
            if self.find(p) is None and not any(np.max(np.abs(pts[i] - p)) <= SAME_POINT for i in new):
                new.append(j)
        if new:
            y = np.asarray(self.simulate(pts[new], purpose), dtype=float).reshape(len(new), self.L)
            self.runs += y.size
            self.failed += int(np.sum(~np.isfinite(y)))
            for j, row in zip(new, y):
                self.add(pts[j], row)
        return np.array([self.ys[self.find(p)] for p in pts]).reshape(len(pts), self.L)


def _pattern_search(known: _Known, crit, model: _Model, x: np.ndarray, val: float, best_per, lo: np.ndarray,
                    hi: np.ndarray, budget: int, step: float, min_step: float):
    """Pattern search on the simulation from ``x`` within [lo, hi] (Hooke and Jeeves; see the
    module docstring).

    ``known`` holds every point simulated so far (each no better than ``x``: they are not
    polled again) and simulates the polls; ``budget`` is the excursion's whole run budget.
    Returns the best point simulated, its criterion and per-noise responses, the polls, the
    stop and the last step size polled."""
    polls: list[Point] = []
    best = [np.array(x, float), float(val), tuple(best_per)]
    g = model.gradient(x)
    order = sorted(range(len(x)), key=lambda i: -abs(g[i]))  # the surface's steepest factors first
    sign = np.where(g >= 0, 1.0, -1.0)  # the side polled first; the side that last paid, from then on

    class _Spent(Exception):
        pass

    def value_at(p: np.ndarray) -> float:
        i = known.find(p)
        if i is not None:
            return crit(known.ys[i])
        if known.runs + known.L > budget:
            raise _Spent
        y = known.run(p[None, :], "poll")[0]
        v = crit(y)
        better = v > best[1] + GAIN_TOL
        polls.append(Point("poll", 0, tuple(p.tolist()), tuple(y.tolist()), v, model.value(p), accepted=better))
        if better:
            best[:] = [p.copy(), v, tuple(y.tolist())]
        return v

    def explore(centre: np.ndarray, v_centre: float, h: float) -> tuple[np.ndarray, float]:
        """Each factor in turn one step up or down from the point reached so far, kept where it pays."""
        e, ve = centre.copy(), v_centre
        for i in order:
            for s in (sign[i], -sign[i]):
                p = e.copy()
                p[i] = _on_grid(e[i] + s * h, lo[i], hi[i])
                if abs(p[i] - e[i]) <= ON_BOUND:
                    continue  # at the limit on that side
                vp = value_at(p)
                if vp > ve + GAIN_TOL:
                    e, ve, sign[i] = p, vp, s
                    break
        return e, ve

    base, v_base = np.array(x, float), float(val)
    try:
        while True:
            e, ve = explore(base, v_base, step)
            if ve > v_base + GAIN_TOL:
                while True:  # pattern moves: repeat the last move's whole displacement while it pays
                    previous, base, v_base = base, e, ve
                    p = _on_grid(e + (e - previous), lo, hi)
                    e, ve = explore(p, value_at(p), step)
                    if not ve > v_base + GAIN_TOL:
                        break  # back to the base; explore there again at the same step
                continue
            if step / 2.0 < min_step * (1.0 - 1e-9):
                return (*best, polls, "converged", step)
            step /= 2.0
    except _Spent:
        return (*best, polls, "budget", step)
