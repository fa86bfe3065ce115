"""The response surfaces of a results folder as data, and their evaluation on natural values.

This module is the single reference for what ``rh-exudyn predict`` prints and what the
response-surface explorer of ``report.html`` computes in the browser.  An
:class:`Explorer` holds, for every fitted response (``f_optimisation``, ``f_ride``,
``f_handling`` and each ``grade_*`` / ``score_*`` column of ``results.csv``), the
surface's terms as factor/power lists with their coefficients (coded units), and for
every factor its natural mid point, half range and display scale, so that

    coded = (display_value * display_scale - mid) / half_range
    y     = sum_t coef_t * prod_j coded[factor_tj] ** power_tj

with the noise factor coded -1 / +1 at the study's first / second level.  The page's
JavaScript evaluates the same sums from :meth:`Explorer.to_dict`; :meth:`Explorer.predict`
does it here, independently of :meth:`rh_exudyn.study.rsm.Surface.predict`.

Every surface is fitted as the study fits its objective (:func:`rh_exudyn.study.analyses.surfaces`:
backward elimination at the study's alpha).  Without a noise level the predictions at every
level are combined as the study combines its objective (its ``criterion``: ``mean``, ``worst``
or ``mean-kstd`` with the population standard deviation).
"""

from __future__ import annotations

import csv
import json
import sys
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rh_exudyn import deprecation
from rh_exudyn.errors import SpecError
from rh_exudyn.study import analyses, results
from rh_exudyn.study.baseline import car_coded
from rh_exudyn.study.optimise import combine as optimize_combine
from rh_exudyn.study.rsm import fit, parse_term

#: the response columns besides RESPONSES that get a surface: the ride grades and handling scores
EXTRA_PREFIXES = ("grade_", "score_")
#: fitted range: a value this far (relative to the range) past an end is still inside (round-off)
RANGE_TOL = 1e-9
SCHEMA = "rh-exudyn/explorer"


@dataclass(frozen=True)
class FactorScale:
    """A controlled factor: natural (SI) mid and half range, display unit and scale, fitted range."""

    name: str
    label: str
    unit: str
    mid: float
    half_range: float
    display_scale: float
    coded_low: float  # the fitted range, coded (the lowest and highest level in results.csv)
    coded_high: float

    def coded(self, display_value: float) -> float:
        return (display_value * self.display_scale - self.mid) / self.half_range

    def display(self, coded: float) -> float:
        return (self.mid + coded * self.half_range) / self.display_scale

    @property
    def low(self) -> float:
        """Lower end of the fitted range, display unit."""
        return self.display(self.coded_low)

    @property
    def high(self) -> float:
        return self.display(self.coded_high)


@dataclass(frozen=True)
class ExportedSurface:
    """One response's surface as terms: (factors, powers, coefficient)."""

    response: str
    terms: tuple[tuple[tuple[str, ...], tuple[int, ...], float], ...]
    r2: float = math.nan
    sigma: float = math.nan

    def value(self, coded: Mapping[str, float]) -> float:
        total = 0.0
        for factors, powers, coef in self.terms:
            prod = coef
            for f, p in zip(factors, powers):
                prod *= coded[f] ** p
            total += prod
        return total


def export_surface(surface) -> ExportedSurface:
    """A fitted :class:`~rh_exudyn.study.rsm.Surface` as factor/power lists."""
    terms = []
    for term, coef in surface.terms.items():
        kind, parts = parse_term(term)
        if kind == "quadratic":
            terms.append(((parts[0],), (2,), float(coef)))
        else:  # intercept: no factor; linear: one; interaction: two, each to the power 1
            terms.append((tuple(parts), (1,) * len(parts), float(coef)))
    return ExportedSurface(response=surface.response, terms=tuple(terms), r2=float(surface.r2),
                           sigma=float(surface.sigma))


@deprecation.keywords(robust="criterion")
def combine(values, criterion: str, k: float) -> float:
    """The study's criterion over the per-level predictions
    (:func:`rh_exudyn.study.optimise.combine`), as a float."""
    return float(optimize_combine(values, criterion, k))


@deprecation.keywords(robust="criterion")
def combination_label(criterion: str, k: float) -> str:
    return {"mean": "mean over levels", "worst": "worst level"}.get(criterion, f"mean - {k:g} std over levels")


@dataclass(frozen=True)
class Prediction:
    """The responses at one point: per noise level and combined."""

    display: dict[str, float]  # factor -> display value used (after clamping the car's values)
    coded: dict[str, float]
    source: dict[str, str]  # factor -> "set" or "car"
    clamped: dict[str, float]  # factor -> the car's own display value, where it lay outside the fitted range
    per_noise: dict[str, dict[str, float]]  # level -> response -> value
    combined: dict[str, float] | None  # response -> the criterion over the levels (None with one level asked)


@deprecation.fields(robust="criterion")
@dataclass(frozen=True)
class Explorer:
    """Every surface of a results folder, the factors' scales and the noise levels (``criterion``:
    how the levels are combined; ``robust`` is its deprecated name)."""

    study: str
    objective: str
    factors: tuple[FactorScale, ...]
    noise_name: str
    noise_levels: tuple[tuple[str, float], ...]  # (name, coded)
    surfaces: dict[str, ExportedSurface]
    criterion: str = "mean"
    k: float = 1.0
    baseline_coded: dict[str, float] = field(default_factory=dict)
    baseline_source: str = "vehicle"
    recommendation_coded: dict[str, float] | None = None
    skipped: dict[str, str] = field(default_factory=dict)  # response -> why no surface

    @property
    def names(self) -> list[str]:
        return [f.name for f in self.factors]

    def factor(self, name: str) -> FactorScale:
        for f in self.factors:
            if f.name == name:
                return f
        raise SpecError(f"expected one of the study's factors {self.names}, found {name!r}", key="--set")

    def baseline_display(self) -> dict[str, float]:
        return {f.name: f.display(self.baseline_coded.get(f.name, 0.0)) for f in self.factors}

    def point(self, values: Mapping[str, float] | None = None) -> tuple[dict, dict, dict, dict]:
        """(display, coded, source, clamped) of the point: ``values`` (display units) for the factors
        given, the car's values (clamped into the fitted range) for the others.  A given value outside
        the fitted range is a SpecError."""
        values = dict(values or {})
        for name in values:
            self.factor(name)
        display, coded, source, clamped = {}, {}, {}, {}
        for f in self.factors:
            if f.name in values:
                v = float(values[f.name])
                if not math.isfinite(v):
                    raise SpecError(f"expected a finite number for {f.name}, found {v!r}", key="--set")
                c = f.coded(v)
                span = f.coded_high - f.coded_low
                if c < f.coded_low - RANGE_TOL * span or c > f.coded_high + RANGE_TOL * span:
                    raise SpecError(f"expected {f.name} within the fitted range {f.low:g} .. {f.high:g} {f.unit}, "
                                    f"found {float(v)!r} {f.unit}", key="--set")
                source[f.name] = "set"
            else:
                c = self.baseline_coded.get(f.name, 0.0)
                if c < f.coded_low or c > f.coded_high:
                    clamped[f.name] = f.display(c)
                    c = min(max(c, f.coded_low), f.coded_high)
                v = f.display(c)
                source[f.name] = "car"
            display[f.name], coded[f.name] = v, c
        return display, coded, source, clamped

    def predict(self, values: Mapping[str, float] | None = None, noise: str | None = None) -> Prediction:
        """Every response at ``values`` (display units; others at the car's values), at noise level
        ``noise`` or at every level and combined."""
        display, coded, source, clamped = self.point(values)
        levels = dict(self.noise_levels)
        if noise is not None and noise not in levels:
            raise SpecError(f"expected a noise level of {self.noise_name} among {list(levels)}, found {noise!r}",
                            key="--noise")
        asked = [noise] if noise is not None else list(levels)
        per_noise = {}
        for lv in asked:
            point = dict(coded, **{self.noise_name: levels[lv]})
            per_noise[lv] = {r: s.value(point) for r, s in self.surfaces.items()}
        combined = None
        if noise is None:
            combined = {r: combine([per_noise[lv][r] for lv in asked], self.criterion, self.k) for r in self.surfaces}
        return Prediction(display=display, coded=coded, source=source, clamped=clamped, per_noise=per_noise,
                          combined=combined)

    def to_dict(self) -> dict:
        """The JSON object the page evaluates (schema ``rh-exudyn/explorer``, version 1)."""
        criterion = {"mode": self.criterion, "k": self.k, "label": combination_label(self.criterion, self.k)}
        return {
            "schema": SCHEMA, "version": 1, "study": self.study, "objective": self.objective,
            "criterion": criterion, "robust": criterion,  # the old key beside the new one
            "factors": [{"name": f.name, "label": f.label, "unit": f.unit, "mid": f.mid, "half_range": f.half_range,
                         "display_scale": f.display_scale, "coded_low": f.coded_low, "coded_high": f.coded_high,
                         "low": f.low, "high": f.high} for f in self.factors],
            "noise": {"name": self.noise_name, "levels": [{"name": n, "coded": c} for n, c in self.noise_levels]},
            "surfaces": {r: {"terms": [{"factors": list(fs), "powers": list(ps), "coef": c} for fs, ps, c in s.terms],
                             "r2": s.r2 if math.isfinite(s.r2) else None,
                             "sigma": s.sigma if math.isfinite(s.sigma) else None}
                         for r, s in self.surfaces.items()},
            "skipped": dict(self.skipped),
            "baseline": {"coded": dict(self.baseline_coded), "source": self.baseline_source},
            "recommendation": None if self.recommendation_coded is None else {"coded": dict(self.recommendation_coded)},
        }


def response_columns(results_csv) -> list[str]:
    """f_optimisation, f_ride, f_handling, then the grade_* and score_* columns of a results file."""
    with Path(results_csv).open(newline="", encoding="utf-8-sig") as fh:
        head = [h.strip() for h in next(csv.reader(fh), [])]
    extra = [h for h in head if h.startswith(EXTRA_PREFIXES)]
    return [r for r in analyses.RESPONSES if r in head] + extra


def _noise_coding(table, study) -> tuple[tuple[str, float], ...]:
    """(level name, coded) of the noise factor: first level -1, second +1 (the batch's coding)."""
    levels = list(study.noise_levels)
    if len(levels) == 2:
        return ((levels[0], -1.0), (levels[1], 1.0))
    coded = sorted(set(table.X[:, -1].tolist()))
    return tuple(zip(levels, coded))


def study_json(results_dir) -> dict | None:
    """The folder's study.json, or None (absent, unreadable or not an object)."""
    path = Path(results_dir) / "study.json"
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "not valid JSON"
        print(f"warning: {path}: {reason}; the car's values come from its vehicle file and the page shows no "
              "recommendation", file=sys.stderr)
        return None
    if not isinstance(data, dict):
        print(f"warning: {path}: expected a JSON object; ignored", file=sys.stderr)
        return None
    return data


def _coded_of(record, names) -> dict[str, float] | None:
    """``record["coded"]`` as factor -> float when it names every factor with a finite number."""
    coded = record.get("coded") if isinstance(record, dict) else None
    if not isinstance(coded, dict):
        return None
    try:
        out = {n: float(coded[n]) for n in names}
    except (KeyError, TypeError, ValueError):
        return None
    return out if all(math.isfinite(v) for v in out.values()) else None


def from_folder(results_dir, *, loaded=None) -> Explorer:
    """The explorer of a results folder (from ``rh-exudyn study`` or ``doe``): every surface refitted
    from results.csv as the study fits its objective.  ``loaded``: the (study, context) pair of
    :func:`rh_exudyn.study.analyses.load_folder`, when the caller has it."""
    study, ctx = loaded if loaded is not None else analyses.load_folder(results_dir)
    csv_path = Path(results_dir) / results.RESULTS_FILE
    responses = response_columns(csv_path)
    fitted, skipped = {}, {}
    for r in dict.fromkeys([study.response, *responses]):
        try:  # as analyses.surfaces fits the study's responses
            fitted[r] = fit(results.read_table(csv_path, r), study.alpha)
        except SpecError as exc:
            if r in (study.response, *analyses.RESPONSES):
                raise
            skipped[r] = str(exc)
    table = results.read_table(csv_path, study.response)
    names = [f.name for f in study.factors]
    if list(table.factors[:-1]) != names or table.factors[-1] != study.noise_name:
        raise SpecError(f"expected the factor columns {names + [study.noise_name]} of the study, found "
                        f"{list(table.factors)}", file=str(csv_path))
    scales = []
    for j, f in enumerate(study.factors):
        col = table.X[:, j]
        scales.append(FactorScale(name=f.name, label=f.label, unit=f.unit, mid=f.mid, half_range=f.half_range,
                                  display_scale=f.display_scale, coded_low=float(col.min()),
                                  coded_high=float(col.max())))
    summary = study_json(results_dir) or {}
    base = _coded_of(summary.get("baseline"), names)
    source = "study.json"
    if base is None:
        base, source = car_coded(ctx.vehicle, study.factors), "vehicle"
    rec = _coded_of(summary.get("recommendation"), names)
    return Explorer(study=study.name, objective=study.response, factors=tuple(scales), noise_name=study.noise_name,
                    noise_levels=_noise_coding(table, study),
                    surfaces={r: export_surface(s) for r, s in fitted.items()}, criterion=study.criterion, k=study.k,
                    baseline_coded=base, baseline_source=source, recommendation_coded=rec, skipped=skipped)
