"""One recommendation from a study: the choice, its physical metrics, its confidence, its flags.

This module owns the decision the study report leads with.  Everything here is pure: it
takes plain data (each candidate's simulated responses per noise level, the fitted
surface, the targets and the grading) and returns JSON-able records, so it is tested on
planted data without a simulator.

- :func:`choose`: among the candidates the study simulated (surface optimum, refined
  optimum, the robust optimum's nominal design, the direct search), the best by the
  study's own criterion over the noise levels (``mean``, ``worst`` or ``mean-kstd``) on
  SIMULATED values; if none beats the car (the baseline), keep the car.
- :func:`metric_specs` and :func:`metric_table`: the physical metrics, baseline against
  recommendation at each noise level, each marked better/worse by the direction it is
  scored in (grades, scores, f_*: higher; ride features: the sign of their weight in the
  grading file; handling metrics: the direction their score moves).
- :func:`gain_interval`: the surface's prediction interval of the predicted gain.
- ``flag_*``: the flags in words (``on_bound``, ``nominal_outside_box``,
  ``score_saturated``, ``failed_runs``, ``tolerance_outside_box``,
  ``refinement_unconfirmed``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from rh_exudyn import deprecation
from rh_exudyn.study.optimise import combine, gain_percent
from rh_exudyn.study.rsm import model_matrix, points_at_levels

#: |coded| at least 1 - this is on the bound of the factor box
BOUND_TOL = 1e-6
#: two simulated values closer than this are equal (the simulator is deterministic)
SAME_TOL = 1e-9
#: outward step of the on_bound slope: 10 % of the range = 0.2 coded units
BOUND_STEP = 0.2

STAGES = ("surface optimum", "refined", "robust", "direct", "baseline")
#: a stage in a sentence
STAGE_WORDS = {"refined": "refined optimum", "robust": "robust optimum's nominal design", "direct": "direct search",
               "baseline": "car"}


def words(stage: str) -> str:
    return STAGE_WORDS.get(stage, stage)


# ------------------------------------------------------------------------- candidates


@dataclass
class Candidate:
    """A simulated design: ``responses[level][column]`` (NaN or missing where a run failed)."""

    stage: str
    coded: dict[str, float]
    responses: dict[str, dict[str, float]]
    predicted: float | None = None  # the surface's prediction of the criterion, if any
    predicted_per_noise: dict[str, float] | None = None
    natural: dict[str, float] = field(default_factory=dict)  # display units

    def per_noise(self, response: str, levels: Sequence[str]) -> list[float]:
        return [float(self.responses.get(lv, {}).get(response, math.nan)) for lv in levels]

    @deprecation.keywords(robust="criterion")
    def value(self, response: str, levels: Sequence[str], criterion: str = "mean", k: float = 1.0) -> float:
        """The study's criterion over the levels on the simulated values (NaN if a level failed)."""
        v = self.per_noise(response, levels)
        return float(combine(v, criterion, k)) if all(math.isfinite(x) for x in v) else math.nan

    def failed_levels(self, response: str, levels: Sequence[str]) -> list[str]:
        return [lv for lv, v in zip(levels, self.per_noise(response, levels)) if not math.isfinite(v)]


@dataclass
class Choice:
    chosen: Candidate
    why: str
    why_not: dict[int, str | None]  # index into the candidates -> why it was not chosen (None: chosen)
    keep_car: bool
    values: dict[int, float]  # index -> simulated criterion value


def _same_point(a: Mapping[str, float], b: Mapping[str, float], tol: float = 1e-9) -> bool:
    keys = set(a) | set(b)
    return all(abs(a.get(n, 0.0) - b.get(n, 0.0)) <= tol for n in keys)


@deprecation.keywords(robust="criterion")
def choose(baseline: Candidate, candidates: Sequence[Candidate], response: str, levels: Sequence[str],
           criterion: str = "mean", k: float = 1.0) -> Choice:
    """The best candidate by the simulated criterion, or the car when none beats it.

    Ties go to the earlier candidate (the order the study computed them in); a candidate
    whose simulation failed at any level is not eligible.
    """
    crit = _criterion_words(criterion, k)
    base = baseline.value(response, levels, criterion, k)
    values = {i: c.value(response, levels, criterion, k) for i, c in enumerate(candidates)}
    best = None
    for i, v in values.items():
        if math.isfinite(v) and (best is None or v > values[best] + SAME_TOL):
            best = i
    if best is None:
        keep_car = True
    else:  # a car whose own simulation failed is beaten by any candidate that ran
        keep_car = math.isfinite(base) and not values[best] > base + SAME_TOL
    why_not: dict[int, str | None] = {}
    if keep_car:
        chosen = baseline
        if best is None:
            why = "keep the car: no candidate's simulation succeeded at every noise level"
        else:
            why = (f"keep the car: no candidate beats it; the best, the {words(candidates[best].stage)}, simulated "
                   f"{values[best]:.3f} against the car's {base:.3f} ({crit} of {response})")
    else:
        chosen = candidates[best]
        others, same = [], []
        for i, c in enumerate(candidates):
            if i == best or not math.isfinite(values[i]):
                continue
            if abs(values[i] - values[best]) <= SAME_TOL and _same_point(c.coded, chosen.coded):
                same.append(words(c.stage))
            else:
                others.append(f"{values[i]:.3f} for the {words(c.stage)}")
        why = (f"{words(chosen.stage)}: simulated {values[best]:.3f} ({crit} of {response}) against "
               + ", ".join(others + [f"{base:.3f} for the car"]))
        if same:
            why += f" (the {' and the '.join(same)} found the same design)"
    for i, c in enumerate(candidates):
        v = values[i]
        if not keep_car and i == best:
            why_not[i] = None
        elif not math.isfinite(v):
            failed = c.failed_levels(response, levels)
            why_not[i] = f"its simulation failed at {', '.join(failed) or 'a noise level'}"
        elif keep_car:
            why_not[i] = f"simulated {v:.3f}, not better than the car's {base:.3f}"
        elif abs(v - values[best]) <= SAME_TOL and _same_point(c.coded, chosen.coded):
            why_not[i] = f"the same design as the {words(chosen.stage)}, found first"
        else:
            why_not[i] = f"simulated {v:.3f} against {values[best]:.3f} for the {words(chosen.stage)}"
    return Choice(chosen=chosen, why=why, why_not=why_not, keep_car=keep_car, values=values)


def _criterion_words(criterion: str, k: float) -> str:
    return {"mean": "mean", "worst": "worst", "mean-kstd": f"mean - {k:g} std"}.get(criterion, criterion) + \
        " over the noise levels"


# ----------------------------------------------------------------------- metric table


@dataclass(frozen=True)
class MetricSpec:
    """One row of the physical table: a results column and how it is judged."""

    name: str  # results column
    label: str
    unit: str
    better: str | None  # "higher" | "lower" | None (not scored)
    basis: str  # how ``better`` was decided
    group: str  # "objective" | "grade" | "handling" | "score" | "ride feature"
    scorer: object = None  # a handling metric's MetricTarget: the verdict follows its score
    scale: float | None = None  # a 0-10 quantity: changes are ranked in points of 10


HANDLING_LABELS = {
    "understeer_gradient_deg_per_g": ("understeer gradient", "deg/g"),
    "roll_gradient_deg_per_g": ("roll gradient", "deg/g"),
    "steering_sensitivity_g_per_100deg": ("steering sensitivity (constant radius)", "g/100deg"),
    "steering_sensitivity_constant_speed_g_per_100deg": ("steering sensitivity (constant speed)", "g/100deg"),
    "lateral_accel_bandwidth_hz": ("lateral-acceleration bandwidth", "Hz"),
    "roll_peak_ratio": ("roll peak ratio", "-"),
}
FEATURE_LABELS = {
    "seat_aw": ("seat a_w", "m/s^2"), "seat_peak": ("peak seat acceleration", "m/s^2"),
    "bumper_force_peak_front": ("peak bumper force front", "N"),
    "bumper_force_peak_rear": ("peak bumper force rear", "N"),
    "liftoff_time_front": ("lift-off time front", "s"), "liftoff_time_rear": ("lift-off time rear", "s"),
    "pitch_rate_peak_after": ("pitch rate peak after the obstacle", "rad/s"),
    "pitch_settling_time": ("pitch settling time", "s"),
    "seat_av": ("seat total value a_v (ISO 2631-1)", "m/s^2"), "seat_ax_aw": ("seat fore-aft a_w", "m/s^2"),
    "seat_ay_aw": ("seat lateral a_w", "m/s^2"), "roll_acc_we_rms": ("weighted roll acceleration", "rad/s^2"),
    "pitch_acc_we_rms": ("weighted pitch acceleration", "rad/s^2"),
    "head_ay_aw": ("head toss (lateral head a_w)", "m/s^2"),
}
#: features shown only for the ride metrics whose grading weighs them
EVENT_FEATURES = ("pitch_rate_peak_after", "pitch_settling_time")
#: a feature the grading file weighs nowhere: the direction a ride engineer reads it in
UNGRADED_DIRECTION = {"liftoff_time_front": "lower", "liftoff_time_rear": "lower",
                      # weighted seat vibration (ISO 2631-1): less is more comfortable
                      "seat_aw": "lower", "seat_av": "lower", "seat_ax_aw": "lower", "seat_ay_aw": "lower",
                      "roll_acc_we_rms": "lower", "pitch_acc_we_rms": "lower", "head_ay_aw": "lower"}
UNGRADED_REASON = {"liftoff_time_front": "a wheel off the ground is worse",
                   "liftoff_time_rear": "a wheel off the ground is worse"}


def _unit_of(name: str) -> str:
    for suffix, unit in (("_deg_per_g", "deg/g"), ("_g_per_100deg", "g/100deg"), ("_hz", "Hz")):
        if name.endswith(suffix):
            return unit
    return "-"


def metric_specs(targets, grading, ride_metrics: Sequence[str], features: Sequence[str],
                 columns: Sequence[str] | None = None) -> list[MetricSpec]:
    """The rows of the physical table, in report order: handling metrics, ride features per
    ride metric, grades, scores, f_ride, f_handling, f_optimisation.  ``columns``, if given,
    keeps only the rows that are results columns."""
    out = []
    for name, tgt in targets.handling.items():
        label, unit = HANDLING_LABELS.get(name, (name.replace("_", " "), _unit_of(name)))
        if tgt.shape in ("higher", "lower"):
            better, basis = tgt.shape, f"its score rises as it gets {tgt.shape} (target {tgt.target:g})"
        else:
            better, basis = None, f"its score peaks at the target {tgt.target:g} {unit}"
        out.append(MetricSpec(name, label, unit, better, basis, "handling", scorer=tgt))
    weights = {m: dict(g.weights) for m, g in grading.metrics.items()}
    owner = {}
    for m, g in grading.metrics.items():  # an `also` event: its features are rows too, weighed in its metric
        for event, ws in g.also.items():
            weights[event], owner[event] = dict(ws), m
    for metric in ride_metrics:
        for feat in features:
            if feat in EVENT_FEATURES and not weights.get(metric, {}).get(feat):
                continue  # pitch after the obstacle: a row only where the grading weighs it (the ditch)
            label, unit = FEATURE_LABELS.get(feat, (feat.replace("_", " "), "-"))
            w = weights.get(metric, {}).get(feat)
            if w is not None and w != 0:
                where = f"the {owner[metric]} grade ({metric})" if metric in owner else f"the {metric} grade"
                better, basis = ("lower" if w < 0 else "higher"), f"weight {w:g} in {where}"
            else:
                signs = {np.sign(ws[feat]) for ws in weights.values() if ws.get(feat)}
                if len(signs) == 1:
                    s = signs.pop()
                    better = "lower" if s < 0 else "higher"
                    basis = f"not in the {metric} grade; {'negative' if s < 0 else 'positive'} weight in another"
                elif feat in UNGRADED_DIRECTION:
                    better = UNGRADED_DIRECTION[feat]
                    basis = "not graded; " + UNGRADED_REASON.get(feat, "less weighted vibration is more comfortable "
                                                                       "(ISO 2631-1)")
                else:
                    better, basis = None, "not graded"
            out.append(MetricSpec(f"{metric}_{feat}", f"{metric.replace('_', ' ')} {label}", unit, better, basis,
                                  "ride feature"))
    for metric in ride_metrics:
        out.append(MetricSpec(f"grade_{metric}", f"{metric.replace('_', ' ')} grade", "0-10", "higher",
                              "higher is better", "grade", scale=10.0))
    for name in targets.handling:
        label = HANDLING_LABELS.get(name, (name.replace("_", " "),))[0]
        out.append(MetricSpec(f"score_{name}", f"{label} score", "0-10", "higher", "higher is better", "score",
                              scale=10.0))
    for name, label in (("f_ride", "f_ride"), ("f_handling", "f_handling"), ("f_optimisation", "f_optimisation")):
        out.append(MetricSpec(name, label, "0-10", "higher", "higher is better", "objective", scale=10.0))
    if columns is not None:
        cols = set(columns)
        out = [s for s in out if s.name in cols]
    return out


def _verdict(spec: MetricSpec, base: float, rec: float) -> str | None:
    if not (math.isfinite(base) and math.isfinite(rec)):
        return None
    if spec.scorer is not None:
        sb, sr = spec.scorer.score(base), spec.scorer.score(rec)
        d = sr - sb
    elif spec.better is None:
        return None
    else:
        d = (rec - base) if spec.better == "higher" else (base - rec)
    if abs(d) <= SAME_TOL * max(1.0, abs(base)):
        return "same"
    return "better" if d > 0 else "worse"


def metric_table(specs: Sequence[MetricSpec], baseline: Mapping[str, Mapping[str, float]],
                 recommendation: Mapping[str, Mapping[str, float]], levels: Sequence[str]) -> list[dict]:
    """``recommendation.metrics`` of study.json: per metric and noise level the baseline, the
    recommendation, the change (absolute, %) and the verdict (better | worse | same; None when
    the metric is not scored or a value is missing)."""
    rows = []
    for s in specs:
        per = {}
        for lv in levels:
            b = float(baseline.get(lv, {}).get(s.name, math.nan))
            r = float(recommendation.get(lv, {}).get(s.name, math.nan))
            ch = r - b
            per[lv] = {"baseline": b, "recommendation": r, "change": ch,
                       "change_percent": gain_percent(ch, b),
                       "verdict": _verdict(s, b, r)}
        better = s.better
        if s.scorer is not None and better is None:  # nominal: the direction toward the target from the car
            b0 = [per[lv]["baseline"] for lv in levels if math.isfinite(per[lv]["baseline"])]
            if b0:
                better = "higher" if float(np.mean(b0)) < s.scorer.target else "lower"
        rows.append({"name": s.name, "label": s.label, "unit": s.unit, "better": better, "basis": s.basis,
                     "group": s.group, "per_noise": per})
    return rows


def gives_up(rows: Sequence[dict], specs: Sequence[MetricSpec]) -> list[str]:
    """Every metric that gets worse, largest first, in words (``"gvm jounce bumper grade -0.30"``).

    A 0-10 quantity is ranked by its change as a share of the 10-point scale, a physical
    metric by its relative change, so "-0.3 of a grade" (3 %) ranks with "+3 %" of a_w."""
    by = {s.name: s for s in specs}
    items = []
    for row in rows:
        s = by[row["name"]]
        for lv, cell in row["per_noise"].items():
            if cell["verdict"] != "worse":
                continue
            if s.scale:
                size = 100.0 * abs(cell["change"]) / s.scale
                text = f"{lv} {row['label']} {cell['change']:+.2f}"
            else:
                p = cell["change_percent"]
                size = abs(p) if p is not None else 100.0  # from zero: ranked as a doubling
                pct = f"{p:+.1f} %" if p is not None else f"{cell['change']:+.3g} {row['unit']}"
                text = (f"{lv} {row['label']} {pct} ({cell['baseline']:.4g} -> {cell['recommendation']:.4g} "
                        f"{row['unit']})")
            items.append((size, text))
    items.sort(key=lambda t: -t[0])
    return [t for _, t in items]


# --------------------------------------------------------------------------- surface


@deprecation.keywords(robust="criterion")
def level_weights(per_level: Sequence[float], criterion: str, k: float) -> np.ndarray:
    """d criterion / d value of each level at ``per_level`` (mean: 1/L; worst: the worst level;
    mean - k std: 1/L - k (v_j - mean) / (L std))."""
    v = np.asarray(per_level, dtype=float)
    L = v.size
    if criterion == "worst":
        w = np.zeros(L)
        w[int(np.argmin(v))] = 1.0
        return w
    w = np.full(L, 1.0 / L)
    if criterion == "mean-kstd":
        s = float(v.std())
        if s > 0:
            w = w - k * (v - v.mean()) / (L * s)
    return w


def bound_side(c: float) -> str | None:
    """The box bound a coded value sits on; None inside the box and beyond it (a value past a
    bound, reached within the factor's engineering limits, sits on no bound of the box)."""
    if abs(c - 1.0) <= BOUND_TOL:
        return "high"
    if abs(c + 1.0) <= BOUND_TOL:
        return "low"
    return None


@deprecation.keywords(robust="criterion")
def bound_slopes(surface, coded: Mapping[str, float], noise: str | None, levels: Sequence[float],
                 criterion: str = "mean", k: float = 1.0) -> dict[str, dict]:
    """For each control on a bound of the box: which bound and what the surface promises per
    10 % of range outward (d criterion / d coded x times 0.2, outward positive = a gain)."""
    pts = points_at_levels(surface, coded, noise, levels)[0]
    pred = np.atleast_1d(surface.predict(pts))
    w = level_weights(pred, criterion, k)
    grad = np.atleast_2d(surface.gradient(pts))
    out = {}
    for j, f in enumerate(surface.factors):
        if f == noise or f not in coded:
            continue
        side = bound_side(float(coded[f]))
        if side is None:
            continue
        d = float(w @ grad[:, j])
        out[f] = {"bound": side, "slope_per_coded": d,
                  "per_10_percent_outward": d * BOUND_STEP * (1.0 if side == "high" else -1.0)}
    return out


@deprecation.keywords(robust="criterion")
def gain_interval(surface, X: np.ndarray, rec: Mapping[str, float], base: Mapping[str, float],
                  noise: str | None, levels: Sequence[float], criterion: str = "mean", k: float = 1.0,
                  level: float = 0.95) -> dict:
    """Prediction interval of the gain ``criterion(rec) - criterion(base)`` on the surface.

    The criterion is linearised over the levels (weights of :func:`level_weights` at each
    design's predicted values): predicted gain ``g = a' b`` with ``a = sum_j w_rj m(rec, j) -
    sum_j w_bj m(base, j)`` (``m`` the model row, ``b`` the coefficients), variance of a
    newly simulated gain ``s^2 (a' (X'X)^-1 a + sum w_r^2 + sum w_b^2)`` (the surface's
    coefficient uncertainty plus the residual scatter of each new run about the surface),
    t quantile on the residual degrees of freedom.  ``X``: the coded points the surface
    was fitted on (columns in ``surface.factors`` order)."""
    from scipy import stats as st

    terms = list(surface.terms)
    coef = np.array(list(surface.terms.values()))
    pr, pb = points_at_levels(surface, rec, noise, levels)[0], points_at_levels(surface, base, noise, levels)[0]
    Mr, Mb = model_matrix(pr, surface.factors, terms), model_matrix(pb, surface.factors, terms)
    wr, wb = level_weights(Mr @ coef, criterion, k), level_weights(Mb @ coef, criterion, k)
    a = wr @ Mr - wb @ Mb
    predicted = float(combine(Mr @ coef, criterion, k) - combine(Mb @ coef, criterion, k))
    sigma, df = float(surface.sigma), int(surface.residual_df)
    method = (f"{100 * level:g} % prediction interval of a simulated gain on the surface: coefficient "
              f"uncertainty plus each run's residual scatter (s = {sigma:.4g}, {df} residual df, t quantile); "
              "the criterion is linearised over the noise levels")
    out = {"predicted_gain": predicted, "low": math.nan, "high": math.nan, "level": level, "method": method}
    if not (math.isfinite(sigma) and df > 0):
        out["method"] = "no interval: the surface has no residual degrees of freedom"
        return out
    Xm = model_matrix(np.asarray(X, dtype=float), surface.factors, terms)
    cov = np.linalg.pinv(Xm.T @ Xm)
    var = sigma ** 2 * (float(a @ cov @ a) + float(wr @ wr) + float(wb @ wb))
    half = float(st.t.ppf(0.5 + level / 2.0, df)) * math.sqrt(max(var, 0.0))
    out.update(low=predicted - half, high=predicted + half, half_width=half)
    return out


# ----------------------------------------------------------------------------- flags


def _flag(kind: str, sentence: str, figures: dict, factors=(), metrics=()) -> dict:
    return {"kind": kind, "factors": list(factors), "metrics": list(metrics), "sentence": sentence,
            "figures": figures}


def flag_on_bound(slopes: Mapping[str, dict], factors, response: str, stage: str) -> dict | None:
    """``on_bound``: the recommendation sits on a bound of the box (``slopes`` of :func:`bound_slopes`)."""
    if not slopes:
        return None
    by = {f.name: f for f in factors}
    parts = []
    for name, s in slopes.items():
        f = by[name]
        value = f.display(f.high if s["bound"] == "high" else f.low)
        parts.append(f"{name} ({f.label}) at its {s['bound']} bound {value:g} {f.unit}, where the surface "
                     f"promises {s['per_10_percent_outward']:+.3f} of {response} per 10 % of range beyond it")
    sentence = (f"the recommendation ({words(stage)}) sits on the box: " + "; ".join(parts)
                + ". A positive figure means a wider range may gain more (the surface is extrapolated there).")
    return _flag("on_bound", sentence, {n: dict(s) for n, s in slopes.items()}, factors=list(slopes))


def flag_nominal_outside(outside: Sequence) -> list[dict]:
    """``nominal_outside_box``: one flag per factor whose car value lies outside its range
    (``study.baseline.OutsideBox``)."""
    return [_flag("nominal_outside_box", o.sentence(), {"value": o.value, "low": o.low, "high": o.high,
                                                          "coded": o.coded, "unit": o.unit}, factors=[o.factor])
            for o in outside]


def flag_score_saturated(columns: Mapping[str, Sequence[float]], n_runs: int) -> list[dict]:
    """``score_saturated``: a score or grade column that is 0 (or 10) in every simulated run of
    the design (``columns``: column -> values of the design's successful runs)."""
    out = []
    for name, values in columns.items():
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            continue
        for edge in (0.0, 10.0):
            if np.all(np.abs(v - edge) <= 1e-12):
                out.append(_flag("score_saturated",
                                 f"{name} is {edge:g} in every one of the design's {v.size} successful runs: "
                                 "it cannot steer the optimum (the target band lies beyond what the factors reach)",
                                 {"value": edge, "runs": int(v.size), "design_runs": int(n_runs)}, metrics=[name]))
    return out


def flag_failed_runs(runs_per_stage: Mapping[str, Mapping[str, int]], used: Mapping[str, str] | None = None
                     ) -> dict | None:
    """``failed_runs``: the stages with failed runs, counted per stage; ``used``: stage -> what the
    analysis that lost samples used (words)."""
    bad = {s: dict(v) for s, v in runs_per_stage.items() if v.get("failed", 0) > 0}
    if not bad:
        return None
    total = sum(v["failed"] for v in bad.values())
    parts = []
    for s, v in bad.items():
        text = f"{s} {v['failed']} of {v['runs']}"
        if used and used.get(s):
            text += f" ({used[s]})"
        parts.append(text)
    return _flag("failed_runs", f"{total} simulated run{'s' if total != 1 else ''} failed: " + "; ".join(parts)
                 + " (each failed row of the stage's results.csv says why)", {"per_stage": bad, "failed": total})


def flag_tolerance_outside(outside: Mapping[str, Mapping[str, float]]) -> list[dict]:
    """``tolerance_outside_box``: ``outside`` = design label -> {"share", "samples", "simulated_outside",
    "simulated", "factors"} of the robustness analysis."""
    out = []
    for label, o in outside.items():
        n = int(o["samples"])
        m = int(round(o["share"] * n))
        if m == 0 and not o.get("simulated_outside"):
            continue
        sentence = (f"at the {label}, {m} of the {n} tolerance samples ({100 * o['share']:.0f} %) fall outside the "
                    "factor box: the surface is extrapolated there, so that design's tolerance spread is a guess "
                    "beyond the runs")
        if o.get("simulated_outside"):
            sentence += (f"; {o['simulated_outside']} of its {o['simulated']} simulated samples lie outside too "
                         "(their vehicles are simulated as set)")
        out.append(_flag("tolerance_outside_box", sentence, {"design": label, "outside": m, "samples": n,
                                                              "share": o["share"],
                                                              "simulated_outside": o.get("simulated_outside", 0),
                                                              "simulated": o.get("simulated", 0)},
                         factors=o.get("factors", [])))
    return out


STOP_WORDS = {"stalled": "the gain stalled", "max_rounds": "the round limit was reached"}


def flag_refinement_unconfirmed(record: Mapping | None) -> dict | None:
    """``refinement_unconfirmed``: the refinement ended (``stop`` of study.refine) without a
    simulation within the surface's error of its prediction."""
    if not record or record.get("stop") == "confirmed":
        return None
    best = record.get("best") or {}
    n = len(record.get("rounds") or [])
    why = STOP_WORDS.get(record.get("stop"), str(record.get("stop")))
    pred, conf = best.get("predicted"), best.get("confirmed")
    sentence = (f"the refinement stopped after {n} round{'s' if n != 1 else ''} without confirming its prediction "
                f"({why}): its best point simulated {conf:.3f} against {pred:.3f} predicted"
                if pred is not None and conf is not None else
                f"the refinement stopped after {n} rounds without confirming its prediction ({why})")
    if n == 0:
        sentence += " (no refinement round was run: --refine 0)"
    return _flag("refinement_unconfirmed", sentence + "; the surfaces' predictions near the optimum are not "
                 "confirmed", {"stop": record.get("stop"), "rounds": n, "predicted": pred, "confirmed": conf})


# ---------------------------------------------------------------------- the record


def settings(factors, coded: Mapping[str, float], car_coded: Mapping[str, float]) -> list[dict]:
    """``recommendation.settings``: each factor in its display unit, the car's value, the change."""
    out = []
    for f in factors:
        c, b = float(coded.get(f.name, 0.0)), float(car_coded.get(f.name, 0.0))
        v, bv = f.display(f.natural(c)), f.display(f.natural(b))
        out.append({"factor": f.name, "label": f.label, "unit": f.unit, "value": v, "baseline": bv,
                    "change": v - bv, "change_percent": gain_percent(v - bv, bv),
                    "coded": c, "at_bound": bound_side(c), "at_limit": limit_side(f, c)})
    return out


def limit_side(factor, c: float) -> str | None:
    """The hard edge a coded value sits on: the factor's engineering limit, or the box bound
    of a factor without limits (``"low"``/``"high"``); None when the factor could move further.
    A value on a box bound whose limit lies further out is not at its limit."""
    lo, hi = factor.coded_limits
    if abs(c - hi) <= BOUND_TOL:
        return "high"
    if abs(c - lo) <= BOUND_TOL:
        return "low"
    return None


def _sim_dict(c: Candidate, response: str, levels, criterion, k) -> dict:
    d = dict(zip(levels, c.per_noise(response, levels)))
    d["value"] = c.value(response, levels, criterion, k)
    return d


@deprecation.keywords(robust="criterion")
def build(*, factors, levels: Sequence[str], response: str, criterion: str, k: float, baseline: Candidate,
          candidates: Sequence[Candidate], specs: Sequence[MetricSpec], surface=None, X=None,
          noise: str | None = None, coded_levels: Sequence[float] = (-1.0, 1.0), level: float = 0.95) -> dict:
    """The ``recommendation`` object of study.json (see docs/study.md)."""
    choice = choose(baseline, candidates, response, levels, criterion, k)
    rec = choice.chosen
    stage = "baseline" if choice.keep_car else rec.stage
    base_obj = _sim_dict(baseline, response, levels, criterion, k)
    rec_obj = _sim_dict(rec, response, levels, criterion, k)
    gain = rec_obj["value"] - base_obj["value"]
    objective = {"response": response, "criterion": criterion, "k": k, "baseline": base_obj, "recommendation": rec_obj,
                 "gain": gain, "gain_percent": gain_percent(gain, base_obj["value"]),
                 "gain_per_noise": {lv: rec_obj[lv] - base_obj[lv] for lv in levels}}
    residuals = {c.stage: c.value(response, levels, criterion, k) - c.predicted for c in [baseline, *candidates]
                 if c.predicted is not None and math.isfinite(c.value(response, levels, criterion, k))}
    objective["confirmation_residuals"] = residuals
    crit = _criterion_words(criterion, k)
    if choice.keep_car:
        objective.update(predicted_gain=0.0, interval=None)
        objective["sentence"] = (f"keep the car: no candidate the study simulated beats its {base_obj['value']:.3f} "
                                 f"({crit} of {response})")
    else:
        interval = gain_interval(surface, X, rec.coded, baseline.coded, noise, coded_levels, criterion, k, level) \
            if surface is not None and X is not None else None
        objective["predicted_gain"] = interval["predicted_gain"] if interval else None
        objective["interval"] = None if interval is None else {
            key: interval[key] for key in ("low", "high", "level", "method")}
        text = (f"simulated gain {gain:+.3f}" + (f" ({objective['gain_percent']:+.1f} %)"
                                                 if objective["gain_percent"] is not None else "")
                + f" in the {crit} of {response}")
        if interval and math.isfinite(interval["low"]):
            inside = interval["low"] <= gain <= interval["high"]
            objective["inside_interval"] = inside
            text += (f"; the surface predicted {interval['predicted_gain']:+.3f}, {100 * level:g} % prediction "
                     f"interval {interval['low']:+.3f} .. {interval['high']:+.3f}: the simulated gain falls "
                     + ("inside it" if inside else "OUTSIDE it, so the surface is not to be trusted this far"))
            if interval["low"] <= 0 and gain > 0:
                text += "; the interval includes no gain, so the surface alone could not promise one"
        elif interval:
            text += f"; the surface predicted {interval['predicted_gain']:+.3f} ({interval['method']})"
        worse = {lv: g for lv, g in objective["gain_per_noise"].items() if g < 0}
        if worse:
            text += ("; WORSE than the car at " + ", ".join(f"{lv} ({g:+.3f})" for lv, g in worse.items())
                     + ": its gain comes from the other noise level(s)")
        if residuals:
            text += "; confirmation residuals (simulated - predicted): " + ", ".join(
                f"{words(s)} {r:+.3f}" for s, r in residuals.items())
        objective["sentence"] = text
    rows = metric_table(specs, baseline.responses, rec.responses, levels) if not choice.keep_car else \
        metric_table(specs, baseline.responses, baseline.responses, levels)
    cands = []
    for i, c in enumerate(candidates):
        cands.append({"stage": c.stage, "coded": dict(c.coded), "natural": dict(c.natural),
                      "simulated": _sim_dict(c, response, levels, criterion, k), "predicted": c.predicted,
                      "chosen": (not choice.keep_car) and c is rec, "why_not": choice.why_not.get(i)})
    return {"stage": stage, "why": choice.why, "coded": dict(rec.coded), "natural": dict(rec.natural),
            "settings": settings(factors, rec.coded, baseline.coded), "objective": objective, "metrics": rows,
            "gives_up": [] if choice.keep_car else gives_up(rows, specs), "candidates": cands}
