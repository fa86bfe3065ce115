"""Calibrating the ride weight matrix against expert drivers' subjective grades.

For each ride metric, the subjective grades (0-10) of the rated vehicles/events are
regressed on that metric's features by ordinary least squares (statsmodels)::

    subjective_grade = w0 + sum_j W_j * feature_j + error

The fit (statsmodels OLS through :func:`rh_exudyn.study.rsm.linear_fit`) reports coefficients
with confidence intervals, R^2 and the leave-one-out (PRESS) prediction error, and
refuses under-determined fits (fewer rows than coefficients + 1).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from dataclasses import dataclass

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.inputfile import read_text
from rh_exudyn.metrics.ride import FEATURES, RIDE_METRICS, Grading, MetricGrading
from rh_exudyn.study.rsm import linear_fit

METRIC_COLUMN = "metric"
GRADE_COLUMN = "subjective_grade"


@dataclass(frozen=True)
class MetricFit:
    """Least-squares fit of one ride metric's weights."""

    metric: str
    features: tuple[str, ...]
    offset: float
    weights: dict[str, float]
    conf_int: dict[str, tuple[float, float]]  # 95 % (or the requested level), Intercept included
    p_values: dict[str, float]
    r2: float
    loo_rmse: float  # leave-one-out RMS prediction error, grade points
    rows: int
    #: the base metric's ``also`` terms (event -> {feature: weight}), not in the calibrated metric:
    #: a ratings row holds one event's features, so the fit grades the metric's own event alone
    dropped_also: dict = None


def read_ratings(path: str) -> tuple[list[str], list[dict[str, str]]]:
    """Read RATINGS.csv: a header row with ``metric``, ``subjective_grade`` and feature columns."""
    try:
        text = read_text(path, "csv", what="ratings file")  # a regular file within the size limit: no FIFO, no device
    except UnicodeDecodeError:
        raise SpecError("not a UTF-8 text file", path) from None
    reader = csv.DictReader(io.StringIO(text, newline=""), skipinitialspace=True)
    try:
        rows = [(reader.line_num, row) for row in reader]  # line_num: the file's line of the row
    except csv.Error as exc:
        raise SpecError(f"not a readable CSV file: {exc}", path) from None
    header = [h.strip() for h in (reader.fieldnames or [])]
    for col in (METRIC_COLUMN, GRADE_COLUMN):
        if col not in header:
            raise SpecError(f"missing column; expected a header with {METRIC_COLUMN!r}, {GRADE_COLUMN!r} and "
                            f"feature columns, got {header}", path, col)
    unknown = [h for h in header if h not in (METRIC_COLUMN, GRADE_COLUMN) and h not in FEATURES
               and h not in ("vehicle", "event", "ballast", "rater", "note")]
    if unknown:
        raise SpecError(f"unknown feature column; expected features from {sorted(FEATURES)}", path, unknown[0])
    out = []
    for line, r in rows:
        cells = [v for k, v in r.items() if k is not None]
        extra = r.get(None)  # csv.DictReader keeps cells beyond the header under the key None
        if extra or any(v is None for v in cells):
            found = len(header) + len(extra or []) - sum(v is None for v in cells)
            raise SpecError(f"expected {len(header)} cells (one per header column), found {found}", path,
                            f"row {line}")
        out.append({k.strip(): v.strip() for k, v in r.items()})
    return header, out


def _number(path, row_no, col, text) -> float:
    try:
        value = float(text)
    except ValueError:
        raise SpecError(f"expected a number in row {row_no}, got {text!r}", path, col) from None
    if not math.isfinite(value):
        raise SpecError(f"expected a finite number in row {row_no}, got {text!r}", path, col)
    return value


def fit_metric(metric: str, features: list[str], X: np.ndarray, y: np.ndarray, *, alpha: float = 0.05,
               source: str = "") -> MetricFit:
    """OLS of ``y`` (grades) on the columns of ``X`` (features) with an intercept."""
    n, p = X.shape
    if n < p + 2:
        raise SpecError(f"ride metric {metric!r}: {n} rated row(s) cannot determine {p + 1} coefficients "
                        f"(offset + {p} feature weights) with an error estimate; need at least {p + 2} rows",
                        source or None, METRIC_COLUMN)
    A = np.column_stack([np.ones(n), X])
    if np.linalg.matrix_rank(A) < p + 1:
        raise SpecError(f"ride metric {metric!r}: the feature columns {features} are collinear (or constant) in "
                        f"the ratings; the weights are not identifiable", source or None, METRIC_COLUMN)
    fit = linear_fit(X, y, features, alpha)
    return MetricFit(metric=metric, features=tuple(features), offset=fit.params["Intercept"],
                     weights={f: fit.params[f] for f in features}, conf_int=fit.conf_int, p_values=fit.p_values,
                     r2=fit.r2, loo_rmse=fit.loo_rmse, rows=n)


def calibrate(path: str, base: Grading, *, features: dict[str, list[str]] | None = None,
              alpha: float = 0.05) -> tuple[Grading, list[MetricFit]]:
    """Fit every metric present in the ratings; others keep ``base``'s weights.

    ``features`` overrides, per metric, which features are fitted (default: the base
    grading's features for that metric).
    """
    header, rows = read_ratings(path)
    by_metric: dict[str, list[tuple[int, dict]]] = {}
    for i, r in enumerate(rows, start=2):
        m = r.get(METRIC_COLUMN, "")
        if m not in RIDE_METRICS:
            raise SpecError(f"unknown ride metric in row {i}; expected one of {list(RIDE_METRICS)}, got {m!r}",
                            path, METRIC_COLUMN)
        by_metric.setdefault(m, []).append((i, r))
    if not by_metric:
        raise SpecError("no rated rows", path)
    fits = []
    metrics = dict(base.metrics)
    for m, items in by_metric.items():
        feats = (features or {}).get(m) or list(base.metrics[m].weights)
        missing = [f for f in feats if f not in header]
        if missing:
            raise SpecError(f"ride metric {m!r} is fitted on {feats}; the ratings have no column for them",
                            path, missing[0])
        X = np.array([[_number(path, i, f, r[f]) for f in feats] for i, r in items])
        y = np.array([_number(path, i, GRADE_COLUMN, r[GRADE_COLUMN]) for i, r in items])
        if np.any((y < 0) | (y > 10)):
            raise SpecError("subjective grades must lie in [0, 10]", path, GRADE_COLUMN)
        fit = fit_metric(m, feats, X, y, alpha=alpha, source=path)
        dropped = {e: dict(w) for e, w in base.metrics[m].also.items()}
        fit = dataclasses.replace(fit, dropped_also=dropped)
        fits.append(fit)
        without = (f"; the base's also-events {sorted(dropped)} are not graded (one event's features per rating)"
                   if dropped else "")
        metrics[m] = MetricGrading(name=m, event=base.metrics[m].event, offset=fit.offset, weights=fit.weights,
                                   note=f"least-squares fit to {fit.rows} subjective ratings from {path} "
                                        f"(R^2 {fit.r2:.3f}, leave-one-out RMS error {fit.loo_rmse:.3f}){without}")
    return Grading(metrics=metrics, source=""), fits
