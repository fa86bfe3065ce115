"""Response surfaces in coded units: OLS, backward elimination, Lenth, PRESS, curvature.

This module owns the regression of METHOD section 6 (the paper's Tables 4 and 5) and is
the only importer of statsmodels.  The model matrix is built here, with named columns
(``Intercept``, ``A``, ``A:B``, ``A^2``), and every statsmodels result is read by name.

Model building (:func:`fit_surface`):

1. Candidate terms: intercept, every main effect, every two-factor interaction, and a
   pure quadratic ``A^2`` for each factor observed at 3 or more levels (``quadratic``).
2. Estimability: candidates are taken in that order and a term whose column is a linear
   combination of columns already taken is set aside as *aliased* (with the terms it
   is aliased with), e.g. ``C:D`` in a 2^(4-1) design with ``D = ABC`` is ``A:B``.  With
   ``quadratic="auto"`` the quadratics are kept only if every one is estimable (centre
   points alone make them one column: then curvature is tested instead).
3. Backward elimination: drop the least significant removable term, refit, repeat;
   stop when every removable term has ``p < alpha``.  With ``hierarchy=True`` a term is
   removable only if no remaining term contains it (``A`` stays while ``A:B`` or
   ``A^2`` stays).  The intercept is never removed.
4. Saturated start (no residual degrees of freedom): significance is decided with
   Lenth's pseudo standard error on the coefficients (for +-1 columns a coefficient is
   half the effect; Lenth's ratios are scale free).  t-like ratios ``t = c / PSE`` are
   referred to Student's t with ``m / 3`` degrees of freedom (``m`` effects; Lenth 1989),
   i.e. a term is significant when ``|c| > ME = t(1 - alpha/2, m/3) * PSE``.  The
   non-significant terms are dropped one at a time, smallest ``|t|`` first, hierarchy
   kept (in an orthogonal design the coefficients do not change as terms are dropped,
   so the one-pass ratios stay valid); the freed degrees of freedom then feed the
   ordinary OLS elimination of step 3.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from rh_exudyn import deprecation
from rh_exudyn.errors import SpecError
# the results table is read by its owner, study.results; re-exported for the callers of rsm
from rh_exudyn.study.results import ResultsTable
from rh_exudyn.study.results import read_table as read_results  # noqa: F401

INTERCEPT = "Intercept"


# -------------------------------------------------------------------------- results


@deprecation.fields(n_center="n_centre")
@dataclass(frozen=True)
class Curvature:
    """Curvature test from centre points.

    Attributes
    ----------
    estimate : float
        Mean of the factorial runs minus mean of the centre runs (response units);
        for a quadratic surface it estimates the sum of the pure quadratic
        coefficients.
    std_error, t, p_value : float
        Its standard error, t ratio and two-sided p-value (NaN if no residual df).
    df : int
        Degrees of freedom of the error estimate.
    n_factorial, n_centre : int
        Runs with every factor at +-1 and runs with every factor at 0 (``n_center`` is the
        deprecated name of ``n_centre``).
    significant : bool
        ``p_value < alpha``.

    Notes
    -----
    Computed as the t-test of an indicator column (1 at factorial runs, 0 at centre
    runs) added to the final model: its coefficient is exactly
    ``mean(factorial) - mean(centre)`` when the model's other columns are balanced over
    the factorial runs and zero at the centre (regular two-level designs).  The error
    is the residual mean square of that augmented fit, i.e. pure error from replicated
    centres pooled with lack of fit - necessary because a deterministic simulation
    repeats its centre runs exactly (zero pure error).
    """

    estimate: float
    std_error: float
    t: float
    p_value: float
    df: int
    n_factorial: int
    n_centre: int
    significant: bool


@dataclass(frozen=True)
class Surface:
    """A fitted response surface in coded units.

    Attributes
    ----------
    response : str
        Name of the response.
    factors : tuple of str
        Factor names, the column order of :meth:`predict` arrays.
    terms : dict
        Remaining term -> coefficient (coded units; response units per coded unit).
    p_values, std_errors : dict
        Term -> p-value / standard error (OLS; Lenth's if the final model is saturated).
    conf_int : dict
        Term -> (low, high) confidence interval at level ``1 - alpha``.
    r2, r2_adj, r2_pred : float
        R^2, adjusted R^2 and predicted R^2 ``1 - PRESS / SS_total`` (NaN when
        undefined: zero total variation, no residual df, a run of leverage 1).
    residual_df : int
        Residual degrees of freedom of the final model.
    accuracy : dict
        ``mean_abs`` mean of ``|surface - data|``, ``max_pos`` largest
        ``surface - data`` (surface above the simulation), ``max_neg`` smallest
        (most negative) ``surface - data``: the paper's Table 5.
    elimination_log : list of dict
        One entry per dropped term: ``step``, ``term``, ``p_value``, ``method``
        (``"ols"`` or ``"lenth"``).
    curvature : Curvature or None
        Centre-point curvature test, ``None`` without centre and factorial runs, when
        other runs exist, or when quadratic terms are in the model.  A centre run has
        every factor observed at 3+ levels at 0 (a two-level noise factor may be +-1).
    significance : str
        ``"ols"`` or ``"lenth"``: how the final p-values were computed.
    aliased : dict
        Candidate term -> terms it is aliased with (not estimable separately).
    n_obs : int
        Number of runs fitted.
    alpha : float
        Significance level used.
    sigma : float
        Residual standard error (NaN if no residual df).
    fitted, observed : numpy.ndarray
        Surface prediction and data at the fitted runs.
    """

    response: str
    factors: tuple[str, ...]
    terms: dict[str, float]
    p_values: dict[str, float]
    std_errors: dict[str, float]
    conf_int: dict[str, tuple[float, float]]
    r2: float
    r2_adj: float
    r2_pred: float
    residual_df: int
    accuracy: dict[str, float]
    elimination_log: list[dict] = field(repr=False)
    curvature: Curvature | None
    significance: str = "ols"
    aliased: dict[str, list[str]] = field(default_factory=dict, repr=False)
    n_obs: int = 0
    alpha: float = 0.05
    sigma: float = math.nan
    fitted: np.ndarray = field(default=None, repr=False)
    observed: np.ndarray = field(default=None, repr=False)

    def _points(self, x) -> np.ndarray:
        """Coded points as an (n, k) array from an array or a name -> value dict."""
        k = len(self.factors)
        if isinstance(x, Mapping):
            missing = [f for f in self.factors if f not in x]
            unknown = [n for n in x if n not in self.factors]
            if missing or unknown:
                raise SpecError(f"predict needs a value for every factor {list(self.factors)}"
                                f"; missing {missing}, unknown {unknown}.", key="x")
            cols = np.broadcast_arrays(*[np.atleast_1d(np.asarray(x[f], dtype=float))
                                         for f in self.factors])
            return np.column_stack([c.ravel() for c in cols])
        arr = np.asarray(x, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] != k:
            raise SpecError(f"predict needs coded points of shape (n, {k}) (factors "
                            f"{list(self.factors)}). Got shape {np.shape(x)} instead.", key="x")
        return arr

    def predict(self, x):
        """Surface value at coded point(s).

        Parameters
        ----------
        x : array_like or dict
            ``(k,)`` or ``(n, k)`` coded values in the order of ``factors``, or a dict
            factor -> value(s) with every factor.

        Returns
        -------
        float or numpy.ndarray
            A float for one point given as ``(k,)`` or as a dict of scalars, else
            ``(n,)``.
        """
        pts = self._points(x)
        X = model_matrix(pts, self.factors, list(self.terms))
        y = X @ np.array(list(self.terms.values()))
        scalar = (isinstance(x, Mapping) and all(np.ndim(v) == 0 for v in x.values())) or \
            (not isinstance(x, Mapping) and np.ndim(x) == 1)
        return float(y[0]) if scalar else y

    def gradient(self, x) -> np.ndarray:
        """Gradient of the surface w.r.t. the coded factors: ``(k,)`` or ``(n, k)``."""
        pts = self._points(x)
        g = np.zeros_like(pts)
        idx = {f: i for i, f in enumerate(self.factors)}
        for term, coef in self.terms.items():
            kind, parts = parse_term(term)
            if kind == "linear":
                g[:, idx[parts[0]]] += coef
            elif kind == "interaction":
                a, b = idx[parts[0]], idx[parts[1]]
                g[:, a] += coef * pts[:, b]
                g[:, b] += coef * pts[:, a]
            elif kind == "quadratic":
                a = idx[parts[0]]
                g[:, a] += 2.0 * coef * pts[:, a]
        return g[0] if (not isinstance(x, Mapping) and np.ndim(x) == 1) else g


# ---------------------------------------------------------------- at the noise levels


def _noise_names(noise) -> tuple[str, ...]:
    return (noise,) if isinstance(noise, str) and noise else tuple(noise or ())


def noise_settings(noise: str | Sequence[str] | None, levels: Sequence[float] = (-1.0, 1.0)
                   ) -> list[tuple[float, ...]]:
    """The noise settings a surface is predicted at: every combination of ``levels`` over the
    noise factors (the last factor changing fastest), ``[()]`` without noise."""
    names = _noise_names(noise)
    if not names:
        return [()]
    return list(itertools.product([float(v) for v in np.asarray(levels, dtype=float).ravel()],
                                  repeat=len(names)))


def points_at_levels(surface, x, noise: str | Sequence[str] | None = None,
                     levels: Sequence[float] = (-1.0, 1.0)) -> np.ndarray:
    """The surface points of control points ``x`` at every noise setting: ``(n, L, k)``.

    Parameters
    ----------
    surface : Surface or any object with ``factors``
        Gives the factor order ``k`` of the points.
    x : array_like or dict
        ``(n, d)`` or ``(d,)`` coded control values, the columns in the order of
        ``surface.factors`` without the noise factors; or a dict control -> coded value
        (one point; a control left out is at the centre, 0).
    noise : str, sequence of str or None
        Noise factors.  None (or empty): one setting, ``L = 1``, every factor a control.  A
        noise factor the surface does not have is not a column: the surface does not
        depend on it and its prediction is the same at each of its levels.
    levels : sequence of float
        Coded noise levels; the settings are those of :func:`noise_settings`, so
        ``L = len(levels) ** len(noise)``.

    Returns
    -------
    numpy.ndarray
        ``(n, L, k)`` coded points, the noise columns set to each setting.
    """
    names = _noise_names(noise)
    factors = list(surface.factors)
    controls = [f for f in factors if f not in names]
    if isinstance(x, Mapping):
        unknown = [c for c in x if c not in controls]
        if unknown:
            raise SpecError(f"expected controls of the surface {controls}, got {unknown}", key="x")
        X = np.array([[float(x.get(c, 0.0)) for c in controls]])
    else:
        X = np.asarray(x, dtype=float)
        X = X[None, :] if X.ndim == 1 else X
        if X.ndim != 2 or X.shape[1] != len(controls):
            raise SpecError(f"expected control points of shape (n, {len(controls)}) (controls {controls}), got "
                            f"shape {np.shape(x)}", key="x")
    settings = noise_settings(names, levels)
    pts = np.zeros((X.shape[0], len(settings), len(factors)))
    pts[:, :, [factors.index(c) for c in controls]] = X[:, None, :]
    for j, name in enumerate(names):
        if name in factors:
            pts[:, :, factors.index(name)] = np.array([s[j] for s in settings])[None, :]
    return pts


def predict_at_levels(surface, x, noise: str | Sequence[str] | None = None,
                      levels: Sequence[float] = (-1.0, 1.0)) -> np.ndarray:
    """The surface at control points ``x`` at every noise setting: ``(n, L)`` predictions.

    The one place a surface is evaluated "at each noise level": the optimiser, the
    trade-off front, the tolerance Monte Carlo, the Sobol indices and the recommendation
    all call it.  Arguments as :func:`points_at_levels`; ``surface`` needs only
    ``factors`` and ``predict`` (``(m, k)`` points -> ``(m,)`` values).  Without noise
    the one column is ``surface.predict(x)``.
    """
    pts = points_at_levels(surface, x, noise, levels)
    n, L, k = pts.shape
    return np.asarray(surface.predict(pts.reshape(n * L, k)), dtype=float).reshape(n, L)


@dataclass(frozen=True)
class LenthResult:
    """Lenth's test on a vector of effects (or coefficients).

    Attributes
    ----------
    pse : float
        Pseudo standard error.
    t : numpy.ndarray
        ``effects / pse``.
    p_values : numpy.ndarray
        Two-sided p-values from Student's t with ``df`` degrees of freedom.
    df : float
        ``m / 3``.
    me : float
        Margin of error ``t(1 - alpha/2, df) * pse``.
    """

    pse: float
    t: np.ndarray
    p_values: np.ndarray
    df: float
    me: float


# ---------------------------------------------------------------------------- Lenth


def lenth_pse(effects: Sequence[float]) -> float:
    """Lenth's (1989) pseudo standard error of a set of effects.

    ``s0 = 1.5 median(|c|)``; ``PSE = 1.5 median(|c| : |c| < 2.5 s0)``.

    Parameters
    ----------
    effects : sequence of float
        Effects or coefficients of orthogonal contrasts (intercept excluded).

    Returns
    -------
    float
        The pseudo standard error (same units as ``effects``).
    """
    c = np.abs(np.asarray(effects, dtype=float).ravel())
    if c.size < 2 or not np.all(np.isfinite(c)):
        raise SpecError(f"Lenth's PSE needs at least 2 finite effects. Got {c.size}.",
                        key="effects")
    s0 = 1.5 * np.median(c)
    trimmed = c[c < 2.5 * s0]
    if trimmed.size == 0:
        return 0.0
    return float(1.5 * np.median(trimmed))


def lenth_test(effects: Sequence[float], alpha: float = 0.05) -> LenthResult:
    """Lenth's t-like ratios, p-values (t with m/3 df) and margin of error."""
    e = np.asarray(effects, dtype=float).ravel()
    pse = lenth_pse(e)
    df = e.size / 3.0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(pse > 0, e / pse, np.where(e == 0, 0.0, np.inf))
    p = 2.0 * stats.t.sf(np.abs(t), df)
    me = float(stats.t.ppf(1.0 - alpha / 2.0, df) * pse)
    return LenthResult(pse=pse, t=t, p_values=p, df=df, me=me)


# --------------------------------------------------------------------- model matrix


def parse_term(term: str) -> tuple[str, tuple[str, ...]]:
    """``"Intercept"`` -> ("intercept", ()), ``"A"`` -> ("linear", ("A",)),
    ``"A:B"`` -> ("interaction", ("A", "B")), ``"A^2"`` -> ("quadratic", ("A",))."""
    if term == INTERCEPT:
        return "intercept", ()
    if term.endswith("^2"):
        return "quadratic", (term[:-2],)
    if ":" in term:
        a, b = term.split(":")
        return "interaction", (a, b)
    return "linear", (term,)


def _contains(big: str, small: str) -> bool:
    """Whether term ``big`` contains term ``small`` (hierarchy)."""
    if big == small or small == INTERCEPT:
        return False
    kb, pb = parse_term(big)
    ks, ps = parse_term(small)
    if ks == "linear":
        return ps[0] in pb and kb in ("interaction", "quadratic")
    return False


def model_matrix(points: np.ndarray, factors: Sequence[str], terms: Sequence[str]) -> np.ndarray:
    """Columns of ``terms`` at coded ``points`` (n x k, in the order of ``factors``)."""
    idx = {f: i for i, f in enumerate(factors)}
    pts = np.asarray(points, dtype=float)
    cols = []
    for term in terms:
        kind, parts = parse_term(term)
        if kind == "intercept":
            cols.append(np.ones(pts.shape[0]))
        elif kind == "linear":
            cols.append(pts[:, idx[parts[0]]])
        elif kind == "interaction":
            cols.append(pts[:, idx[parts[0]]] * pts[:, idx[parts[1]]])
        else:
            cols.append(pts[:, idx[parts[0]]] ** 2)
    return np.column_stack(cols) if cols else np.zeros((pts.shape[0], 0))


def candidate_terms(factors: Sequence[str], quadratic: Sequence[str] = ()) -> list[str]:
    """Intercept, main effects, all 2FIs (factor order), then quadratics of ``quadratic``."""
    terms = [INTERCEPT] + list(factors)
    terms += [f"{a}:{b}" for a, b in itertools.combinations(factors, 2)]
    terms += [f"{q}^2" for q in quadratic]
    return terms


def _estimable(X: np.ndarray, terms: list[str], tol: float = 1e-9):
    """Greedy rank selection: (kept terms, aliased term -> list of terms it equals)."""
    n = X.shape[0]
    Q = np.zeros((n, 0))
    kept: list[int] = []
    aliased: dict[str, list[str]] = {}
    for j, term in enumerate(terms):
        c = X[:, j]
        norm = np.linalg.norm(c)
        r = c - Q @ (Q.T @ c)
        r = r - Q @ (Q.T @ r)
        if norm > 0 and np.linalg.norm(r) > tol * max(norm, 1.0):
            Q = np.column_stack([Q, r / np.linalg.norm(r)])
            kept.append(j)
        else:
            if kept:
                coef = np.linalg.lstsq(X[:, kept], c, rcond=None)[0]
                aliased[term] = [("-" if v < 0 else "") + terms[kept[i]]
                                 for i, v in enumerate(coef) if abs(v) > 1e-8]
            else:
                aliased[term] = []
    return [terms[j] for j in kept], aliased


# ----------------------------------------------------------------------------- fit


def _data(data, response: str, factors):
    """(points n x k, y n, factor names) from a mapping of columns or an (X, y) pair."""
    if isinstance(data, tuple):
        if len(data) != 2:
            raise SpecError("fit_surface data must be a mapping of columns or an (X, y) pair.",
                            key="data")
        X = np.asarray(data[0], dtype=float)
        y = np.asarray(data[1], dtype=float).ravel()
        if X.ndim == 1:
            X = X[:, None]
        if factors is None:
            factors = [f"x{i + 1}" for i in range(X.shape[1])]
        factors = list(factors)
        if X.ndim != 2 or X.shape[1] != len(factors):
            raise SpecError(f"X has shape {X.shape}; expected (n, {len(factors)}) for factors "
                            f"{factors}.", key="X")
        cols = {f: X[:, i] for i, f in enumerate(factors)}
        cols[response] = y
    else:
        if factors is None:
            raise SpecError("fit_surface needs 'factors' when data is a mapping of columns.",
                            key="factors")
        factors = list(factors)
        cols = {}
        for name in factors + [response]:
            try:
                cols[name] = np.asarray(data[name], dtype=float).ravel()
            except KeyError:
                raise SpecError(f"no column {name!r} in the data.", key=name) from None
            except (TypeError, ValueError):
                raise SpecError(f"column {name!r} is not numeric.", key=name) from None
    if not factors:
        raise SpecError("fit_surface needs at least one factor.", key="factors")
    if len(set(factors)) != len(factors) or response in factors:
        raise SpecError(f"factors must be unique and differ from the response; got {factors} "
                        f"and response {response!r}.", key="factors")
    for f in factors:
        if any(c in f for c in ":^") or f == INTERCEPT:
            raise SpecError(f"factor names may not contain ':' or '^' nor be 'Intercept'. Got "
                            f"{f!r}.", key=f)
    n = cols[response].size
    for name, v in cols.items():
        if v.size != n:
            raise SpecError(f"column {name!r} has {v.size} values; the response has {n}.",
                            key=name)
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise SpecError(f"column {name!r} has {bad.size} non-finite value(s) (first at "
                            f"row {bad[0] + 1}); every value must be a finite number.", key=name)
    pts = np.column_stack([cols[f] for f in factors])
    return pts, cols[response], factors


def _ols(y: np.ndarray, X: np.ndarray, terms: list[str]):
    """statsmodels OLS on a DataFrame with named columns (results read by name)."""
    import pandas as pd
    import statsmodels.api as sm

    frame = pd.DataFrame(X, columns=terms)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # df_resid == 0: divide by zero
        return sm.OLS(y, frame).fit()


@dataclass(frozen=True)
class LinearFit:
    """Ordinary least squares with an intercept, read by name (for the ride calibration)."""

    names: tuple[str, ...]  # "Intercept" first
    params: dict[str, float]
    conf_int: dict[str, tuple[float, float]]
    p_values: dict[str, float]
    r2: float
    loo_rmse: float  # leave-one-out (PRESS) RMS prediction error, response units
    rows: int


def linear_fit(X: np.ndarray, y: np.ndarray, names: Sequence[str], alpha: float = 0.05) -> LinearFit:
    """``y ~ Intercept + X`` by statsmodels OLS, with ``1 - alpha`` confidence intervals.

    The caller checks identifiability (rows >= columns + 2, full rank).
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    terms = ["Intercept"] + list(names)
    A = np.column_stack([np.ones(len(y)), X])
    res = _ols(y, A, terms)
    ci = res.conf_int(alpha)
    hat = np.einsum("ij,ji->i", A, np.linalg.pinv(A))
    loo = res.resid.to_numpy() / np.where(1 - hat > 1e-12, 1 - hat, np.nan)
    r2 = float(res.rsquared) if np.var(y) > 0 else 1.0
    return LinearFit(names=tuple(terms), params={t: float(res.params[t]) for t in terms},
                     conf_int={t: (float(ci.loc[t, 0]), float(ci.loc[t, 1])) for t in terms},
                     p_values={t: float(res.pvalues[t]) for t in terms}, r2=r2,
                     loo_rmse=float(np.sqrt(np.nanmean(loo ** 2))), rows=len(y))


#: the largest response magnitude a fit takes (its sums of squares stay far from overflow)
MAX_RESPONSE = 1e100


def fit_surface(
    data,
    response: str = "y",
    factors: Sequence[str] | None = None,
    alpha: float = 0.05,
    quadratic: str | bool = "auto",
    hierarchy: bool = True,
) -> Surface:
    """Fit a response surface in coded units by OLS with backward elimination.

    Parameters
    ----------
    data : mapping or tuple
        A mapping of columns (dict of arrays, pandas DataFrame) containing ``factors``
        and ``response``, or a pair ``(X, y)`` with ``X`` of shape (n, k) coded.
    response : str
        Response column (or its label for an ``(X, y)`` pair).
    factors : sequence of str, optional
        Coded factor columns (required for a mapping; default ``x1..xk`` for a pair).
    alpha : float
        Significance level of the elimination, the confidence intervals and the
        curvature test; in (0, 1).
    quadratic : {"auto", True, False}
        Pure quadratic terms for factors with >= 3 levels: ``"auto"`` only if all of
        them are estimable, ``True`` every estimable one, ``False`` none.
    hierarchy : bool
        Keep a main effect while an interaction or quadratic containing it remains.

    Returns
    -------
    Surface

    Raises
    ------
    SpecError
        Missing or non-finite data, a bad option, too few runs for the model (the
        intercept and every main effect must be estimable), a constant factor.
    """
    if not (isinstance(alpha, (int, float)) and 0.0 < alpha < 1.0):
        raise SpecError(f"The 'alpha' parameter must be a float in (0, 1). Got {alpha!r} "
                        "instead.", key="alpha")
    if quadratic not in ("auto", True, False):
        raise SpecError(f"The 'quadratic' parameter must be 'auto', True or False. Got "
                        f"{quadratic!r} instead.", key="quadratic")
    pts, y, factors = _data(data, response, factors)
    big = np.flatnonzero(np.abs(y) > MAX_RESPONSE)
    if big.size:  # its squares overflow: the fit would be numbers of no meaning
        raise SpecError(f"expected response values of at most {MAX_RESPONSE:g} in magnitude (a least-squares fit "
                        f"squares them), got {y[big[0]]:g} in row {int(big[0]) + 1}", key=response)
    n, k = pts.shape
    for j, f in enumerate(factors):
        if np.ptp(pts[:, j]) == 0:
            raise SpecError(f"factor {f!r} is constant (every run at {pts[0, j]:g}); it has no "
                            "effect to estimate.", key=f)
    if n < k + 2:
        raise SpecError(f"too few rows for the model: {n} runs for {k} factors; need at least "
                        f"{k + 2} (intercept, {k} main effects and one more).", key="rows")

    multilevel = [f for j, f in enumerate(factors) if np.unique(pts[:, j]).size >= 3]
    quad = multilevel if quadratic in ("auto", True) else []
    cands = candidate_terms(factors, quad)
    Xc = model_matrix(pts, factors, cands)
    kept, aliased = _estimable(Xc, cands)
    missing_main = [f for f in [INTERCEPT] + factors if f not in kept]
    if missing_main:
        raise SpecError(f"too few rows for the model: the columns of {missing_main} are not "
                        f"estimable from these {n} runs (aliased with {aliased.get(missing_main[0])}"
                        ").", key="rows")
    if quadratic == "auto" and any(f"{q}^2" in aliased for q in quad):
        # quadratics only partly estimable (e.g. centre points only): use none
        aliased = {t: a for t, a in aliased.items() if not t.endswith("^2")}
        kept = [t for t in kept if not t.endswith("^2")]
        quad = []
    active = list(kept)
    col = {t: i for i, t in enumerate(cands)}

    def design(terms):
        return Xc[:, [col[t] for t in terms]]

    def removable(terms):
        out = []
        for t in terms:
            if t == INTERCEPT:
                continue
            if hierarchy and any(_contains(u, t) for u in terms):
                continue
            out.append(t)
        return out

    log: list[dict] = []
    significance = "ols"
    lenth_p: dict[str, float] | None = None
    fit = _ols(y, design(active), active)
    if int(round(fit.df_resid)) == 0:
        effects = [t for t in active if t != INTERCEPT]
        lt = lenth_test([fit.params[t] for t in effects], alpha)
        lenth_p = {t: float(p) for t, p in zip(effects, lt.p_values)}
        lenth_t = {t: abs(float(v)) for t, v in zip(effects, lt.t)}
        lenth_se = lt.pse
        lenth_df = lt.df
        while True:
            cand = [t for t in removable(active) if lenth_p[t] >= alpha]
            if not cand:
                break
            worst = min(cand, key=lambda t: (lenth_t[t], t))
            active.remove(worst)
            log.append({"step": len(log) + 1, "term": worst, "p_value": lenth_p[worst],
                        "method": "lenth"})
        fit = _ols(y, design(active), active)
        if int(round(fit.df_resid)) == 0:
            significance = "lenth"
    if significance == "ols":
        while True:
            cand = removable(active)
            if not cand:
                break
            worst = max(cand, key=lambda t: (float(fit.pvalues[t]), t))
            p = float(fit.pvalues[worst])
            if not p >= alpha:
                break
            active.remove(worst)
            log.append({"step": len(log) + 1, "term": worst, "p_value": p, "method": "ols"})
            fit = _ols(y, design(active), active)

    X = design(active)
    params = {t: float(fit.params[t]) for t in active}
    df_resid = int(round(fit.df_resid))
    if significance == "lenth":
        p_values = {t: (0.0 if t == INTERCEPT else lenth_p[t]) for t in active}
        se = {t: (math.nan if t == INTERCEPT else lenth_se) for t in active}
        q = stats.t.ppf(1.0 - alpha / 2.0, lenth_df)
        ci = {t: (params[t] - q * se[t], params[t] + q * se[t]) for t in active}
        p_values[INTERCEPT] = math.nan
        sigma = math.nan
    else:
        p_values = {t: float(fit.pvalues[t]) for t in active}
        se = {t: float(fit.bse[t]) for t in active}
        conf = fit.conf_int(alpha)
        ci = {t: (float(conf.loc[t, 0]), float(conf.loc[t, 1])) for t in active}
        sigma = float(np.sqrt(fit.scale)) if df_resid > 0 else math.nan

    fitted = X @ np.array([params[t] for t in active])
    resid = y - fitted
    sse = float(resid @ resid)
    sst = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - sse / sst if sst > 0 else math.nan
    r2_adj = (1.0 - (sse / df_resid) / (sst / (n - 1))) if (sst > 0 and df_resid > 0) else math.nan
    r2_pred = _r2_pred(X, resid, sst)
    diff = fitted - y
    accuracy = {"mean_abs": float(np.mean(np.abs(diff))), "max_pos": float(np.max(diff)),
                "max_neg": float(np.min(diff))}
    curvature = None if quad else _curvature(pts, y, X, alpha)
    fitted.setflags(write=False)
    y = y.copy()
    y.setflags(write=False)
    return Surface(response=response, factors=tuple(factors), terms=params, p_values=p_values,
                   std_errors=se, conf_int=ci, r2=r2, r2_adj=r2_adj, r2_pred=r2_pred,
                   residual_df=df_resid, accuracy=accuracy, elimination_log=log,
                   curvature=curvature, significance=significance, aliased=aliased,
                   n_obs=n, alpha=float(alpha), sigma=sigma, fitted=fitted, observed=y)


def press(X: np.ndarray, residuals: np.ndarray) -> float:
    """PRESS = sum (e_i / (1 - h_ii))^2 for model matrix ``X`` and OLS ``residuals``.

    Returns NaN when a run has leverage 1 (its left-out prediction is undefined).
    """
    Q, _ = np.linalg.qr(X)
    h = np.sum(Q * Q, axis=1)
    if np.any(h > 1.0 - 1e-10):
        return math.nan
    return float(np.sum((residuals / (1.0 - h)) ** 2))


def _r2_pred(X, resid, sst) -> float:
    if not sst > 0:
        return math.nan
    p = press(X, resid)
    return 1.0 - p / sst if math.isfinite(p) else math.nan


def _curvature(pts, y, X, alpha) -> Curvature | None:
    fact = np.all(np.abs(np.abs(pts) - 1.0) < 1e-12, axis=1)
    # centre runs: every factor observed at 3+ levels is at 0; two-level-only factors
    # (a crossed noise factor) may sit at +-1, so centres repeated at each ballast count
    multi = np.array([np.unique(pts[:, j]).size >= 3 for j in range(pts.shape[1])])
    if not multi.any():
        return None
    centre = np.all(np.abs(pts[:, multi]) < 1e-12, axis=1)
    if not fact.any() or not centre.any() or not np.all(fact | centre):
        return None
    Xa = np.column_stack([X, fact.astype(float)])
    names = [f"c{i}" for i in range(X.shape[1])] + ["curvature"]
    fit = _ols(y, Xa, names)
    df = int(round(fit.df_resid))
    est = float(fit.params["curvature"])
    if df > 0 and fit.scale > 0:
        se = float(fit.bse["curvature"])
        t = est / se
        p = float(2.0 * stats.t.sf(abs(t), df))
    elif df > 0:  # exact fit with residual df: the curvature is certain (or exactly 0)
        se = 0.0
        t = math.inf if est != 0 else 0.0
        p = 0.0 if est != 0 else 1.0
    else:
        se = t = p = math.nan
    return Curvature(estimate=est, std_error=se, t=t, p_value=p, df=df,
                     n_factorial=int(fact.sum()), n_centre=int(centre.sum()),
                     significant=bool(p < alpha))


# ----------------------------------------------------------------------------- tables


def table4(surface: Surface) -> list[tuple[str, float, float]]:
    """Rows (term, coefficient, p-value): intercept first, then largest |coefficient|."""
    rows = [(t, c, surface.p_values.get(t, math.nan)) for t, c in surface.terms.items()]
    head = [r for r in rows if r[0] == INTERCEPT]
    rest = sorted((r for r in rows if r[0] != INTERCEPT), key=lambda r: (-abs(r[1]), r[0]))
    return head + rest


def _describe(term: str, labels: Mapping[str, str] | None) -> str:
    if term == INTERCEPT:
        return "Intercept"
    kind, parts = parse_term(term)
    if not labels:
        return term
    names = [labels.get(p, p) for p in parts]
    if kind == "interaction":
        return f"{names[0]} x {names[1]}"
    if kind == "quadratic":
        return f"{names[0]}^2"
    return names[0]


def format_table4(surface: Surface, labels: Mapping[str, str] | None = None) -> str:
    """The paper's Table 4: remaining terms and partial regression coefficients."""
    rows = table4(surface)
    desc = [_describe(t, labels) for t, _, _ in rows]
    width = max([len("Term")] + [len(d) for d in desc])
    src = "Lenth" if surface.significance == "lenth" else "OLS"
    lines = [f"Table 4 - remaining terms of {surface.response} (coded units), largest "
             "|coefficient| first",
             f"{'Term':<{width}}  {'coefficient':>12}  {'p-value':>9}"]
    for d, (t, c, p) in zip(desc, rows):
        lines.append(f"{d:<{width}}  {c:>+12.4f}  {_fmt_p(p):>9}")
    lines.append(f"R^2 = {_fmt(surface.r2)}   adjusted R^2 = {_fmt(surface.r2_adj)}   "
                 f"predicted R^2 (PRESS) = {_fmt(surface.r2_pred)}   residual df = "
                 f"{surface.residual_df}   p-values: {src}")
    return "\n".join(lines)


def format_table5(surface: Surface) -> str:
    """The paper's Table 5: accuracy of the surface against the data it was fitted to."""
    a = surface.accuracy
    rows = [("Mean absolute difference |surface - data|", f"{a['mean_abs']:.4f}"),
            ("Maximum positive difference (surface > data)", f"{a['max_pos']:+.4f}"),
            ("Maximum negative difference (surface < data)", f"{a['max_neg']:+.4f}")]
    width = max(len(r[0]) for r in rows)
    return "\n".join([f"Table 5 - accuracy of the {surface.response} surface "
                      f"({surface.n_obs} runs)"]
                     + [f"{name:<{width}}  {value:>9}" for name, value in rows])


def _fmt(v: float) -> str:
    return "n/a" if not math.isfinite(v) else f"{v:.4f}"


def _fmt_p(p: float) -> str:
    if not math.isfinite(p):
        return "n/a"
    return "<1e-4" if p < 1e-4 else f"{p:.4f}"


def fit(table: ResultsTable, alpha: float):
    """Fit the surface of ``table``; SpecErrors name the file and the column."""
    try:
        return fit_surface((table.X, table.y), table.response, table.factors, alpha=alpha)
    except SpecError as exc:
        key = {"y": table.response}.get(exc.key, exc.key)
        if key in table.factors:
            key = table.columns[table.factors.index(key)]
        raise SpecError(exc.detail, file=table.file, key=key) from None


