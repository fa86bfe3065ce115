"""Report text and plots of the analyses beyond the paper: the refinement rounds, the
trade-off front, the Sobol indices and the tolerance study.

This module owns the markdown sections and console lines of these analyses, for the
study report and for their own commands (``rh-exudyn pareto | sensitivity |
robustness``).  It reads the JSON-able records of :mod:`rh_exudyn.study.analyses` and
runs nothing.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.report import plots
from rh_exudyn.report.plots import markdown_table

FRONT_PLOT = "tradeoff_front.png"
SOBOL_PLOT = "sobol_indices.png"
TOLERANCE_PLOT = "tolerance_histogram.png"


def _f(v, digits=3) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def _g(v, digits=3) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:+.{digits}f}"


def _stop_words(stop: str) -> str:
    return {"confirmed": "the simulation confirmed the prediction within the surface's error",
            "stalled": "the gain stalled", "max_rounds": "the round limit was reached"}.get(stop, stop)


def refinement_section(study, ref: dict) -> list[str]:
    """Markdown of the refinement rounds."""
    start = ref["start"]
    lines = ["## Sequential refinement of the optimum (trust region)", "",
             f"The study surface predicted {_f(start['predicted'])} at its optimum; the simulation gave "
             f"{_f(start['confirmed'])}, a shortfall of {_f(start['predicted'] - start['confirmed'])} against the "
             f"surface's residual standard error {_f(start['surface_error'])}."]
    if not ref["rounds"]:
        lines += ["The prediction was confirmed within that error: no refinement round was needed.", ""]
        return lines
    lines += ["Each round ran a face-centred composite on the smallest resolution-IV fraction (plus one centre) "
              "in a box around the best point so far, at every ballast, fitted a local quadratic surface and "
              "simulated its optimum. Runs of round n: `refinement/round_<n>/results.csv`, its optimum's in `refinement/round_<n>_confirmation/`.", ""]
    rows = []
    for r in ref["rounds"]:
        rows.append([r["round"], f"{r['radius']:.3g}", r["runs"], _f(r["surface_sigma"], 4), _f(r["predicted"]),
                     _f(r["confirmed"]), "yes" if r["within_error"] else "no", "yes" if r["accepted"] else "no"])
    lines.append(markdown_table(["round", "half-width (coded)", "runs", "local surface error", "predicted",
                                 "simulated", "within error", "new best"], rows))
    lines += ["", "Refined optimum (best simulated point):", ""]
    lines.append(markdown_table(["factor", "coded", "natural", "unit"], [
        [f.name, f"{ref['best']['coded'][f.name]:+.3f}", f"{ref['natural'][f.name]:.4g}", f.unit]
        for f in study.factors]))
    return lines + [""]


# ------------------------------------------------------------------------------ pareto


def over_levels(study) -> str:
    """The noise levels by name, for "mean over ...": ``kerb_2front and gvm``."""
    levels = list(getattr(study, "noise_levels", ()) or ())
    return " and ".join(levels) if levels else "the noise levels"


def factor_texts(study) -> dict[str, str]:
    """Factor name -> its label and unit, for plots (``front spring stiffness [N/mm]``)."""
    return {f.name: plots.factor_label(f) for f in study.factors} if study is not None else {}


def front_plot(out: Path, study, rec: dict, designs=None, baseline=None, optimum=None) -> str:
    plots.front_plot(Path(out) / FRONT_PLOT, rec["front"], designs, baseline, optimum, over=over_levels(study))
    return FRONT_PLOT


def pareto_section(study, rec: dict, plot_file: str | None = None) -> list[str]:
    """Markdown of the trade-off front: method, plot, table of front points in natural units."""
    front = rec["front"]
    lines = ["## Trade-off front between ride and handling", "",
             f"Surfaces of `f_ride` and `f_handling` (with their ballast terms) give the non-dominated designs by "
             f"a sweep of eq. 13's weights w = p_ride / (p_ride + p_handling) over {len(rec['weights'])} values; "
             f"each point maximises w f_ride + (1 - w) f_handling (mean over ballast), so the front's slope there "
             f"is -w / (1 - w) points of handling per point of ride. {len(front)} distinct points; "
             f"{rec['confirmed_points']} simulated. Completeness check: of {rec['gap_samples']} random designs "
             f"none lies more than {rec['gap']:.3f} above the front's polyline"
             f"{' (the chord error of the sweep)' if rec['gap'] < 0.02 else ': the front may have non-convex parts the sweep misses'}.",
             ""]
    conf = [p for p in front if p.get("confirmed")]
    if conf:
        dr = [p["confirmed"]["f_ride"] - p["f_ride"] for p in conf]
        dh = [p["confirmed"]["f_handling"] - p["f_handling"] for p in conf]
        lines += [f"Simulated against the surfaces at the {len(conf)} simulated points: f_ride {min(dr):+.3f} to "
                  f"{max(dr):+.3f}, f_handling {min(dh):+.3f} to {max(dh):+.3f}"
                  + (": the surfaces' front is optimistic; read the simulated points as the achievable front."
                     if min(min(dr), min(dh)) < -0.1 else "."), ""]
    if plot_file:
        lines += [f"![Trade-off front]({plot_file})", ""]
    names = [f.name for f in study.factors]
    head = ["w (ride)", "f_ride", "f_handling", "f_ride sim.", "f_handling sim."] + \
        [f"{f.name} ({f.unit})" if f.unit else f.name for f in study.factors]
    rows = []
    for p in front:
        c = p.get("confirmed") or {}
        rows.append([f"{p['weight_ride']:.2f}", _f(p["f_ride"]), _f(p["f_handling"]), _f(c.get("f_ride")),
                     _f(c.get("f_handling"))] + [f"{p['natural'][n]:.4g}" for n in names])
    lines.append(markdown_table(head, rows))
    return lines + [""]


def pareto_console(rec: dict) -> str:
    lines = [f"trade-off front ({rec['method']}): {len(rec['front'])} points, {rec['confirmed_points']} simulated",
             f"{'w':>5}  {'f_ride':>7}  {'f_hand':>7}  {'sim ride':>8}  {'sim hand':>8}"]
    for p in rec["front"]:
        c = p.get("confirmed") or {}
        lines.append(f"{p['weight_ride']:5.2f}  {p['f_ride']:7.3f}  {p['f_handling']:7.3f}  "
                     f"{_f(c.get('f_ride')):>8}  {_f(c.get('f_handling')):>8}")
    return "\n".join(lines)


# ------------------------------------------------------------------------- sensitivity


#: the responses the Sobol plot shows (the objective and its two halves, and f_ride composed from the
#: grades, where a factor the direct fit of f_ride drops keeps its share); the others are in the tables
SOBOL_PLOT_RESPONSES = ("f_optimisation", "f_ride", "f_ride_from_grades", "f_handling")


def sobol_plot(out: Path, sens: dict, study=None) -> str:
    """The Sobol plot of the objective and its two halves; factors by label and unit when ``study`` is given."""
    shown = {r: sens[r] for r in SOBOL_PLOT_RESPONSES if r in sens} or dict(list(sens.items())[:3])
    plots.sobol_plot(Path(out) / SOBOL_PLOT, shown, factor_texts(study),
                     over=over_levels(study) if study is not None else "ballast")
    return SOBOL_PLOT


def sobol_checks(ind: dict) -> dict:
    """The consistency of a response's indices: ST >= S1 within the intervals, sum S1 <= 1 within its interval."""
    st_ge = all(v["ST"] + v["ST_conf"] >= v["S1"] - v["S1_conf"] for v in ind.values())
    s = sum(v["S1"] for v in ind.values())
    s_conf = math.sqrt(sum(v["S1_conf"] ** 2 for v in ind.values()))
    return {"total_ge_first": st_ge, "sum_S1": s, "sum_S1_conf": s_conf, "sum_S1_le_1": s - s_conf <= 1.0}


AGGREGATES = ("f_optimisation", "f_ride", "f_ride_from_grades", "f_handling")


def _aggregates(sens: dict) -> dict:
    return {r: v for r, v in sens.items() if r in AGGREGATES} or dict(sens)


def _metric_words(resp: str, events: dict[str, str]) -> tuple[str, str, float]:
    """(words, unit, SI -> unit scale) of a physical ride metric's column name."""
    for suffix, words, unit in (("_seat_aw", "seat a_w", "m/s^2"), ("_seat_av", "seat total value a_v", "m/s^2"),
                                ("_head_ay_aw", "head toss (lateral head a_w)", "m/s^2"),
                                ("_bumper_force_peak_front", "peak front bumper force", "N"),
                                ("_bumper_force_peak_rear", "peak rear bumper force", "N")):
        if resp.endswith(suffix):
            metric = resp[: -len(suffix)]
            event = events.get(metric)
            return f"{words}, {metric}" + (f" ({event})" if event else ""), unit, 1.0
    return resp, "", 1.0


def _short_words(resp: str) -> str:
    """``harshness_seat_aw`` -> "harshness seat a_w" (for a list in a sentence)."""
    words, _, _ = _metric_words(resp, {})
    what, _, metric = words.partition(", ")
    return f"{metric} {what}" if metric else words


def _events(study) -> dict[str, str]:
    """Ride metric -> its event, from the study's grading file (empty if it cannot be read)."""
    try:
        from rh_exudyn.metrics.ride import load_grading

        return {name: m.event for name, m in load_grading(study.grading_path).metrics.items()}
    except (SpecError, OSError, ValueError, KeyError, AttributeError):  # the names alone still read
        return {}


def _st_cell(v, levels) -> str:
    """ST at each noise level, ``0.12 / 0.30`` (the mean over the levels can hide a factor that
    works in opposite directions at the two)."""
    out = []
    for lv in levels:
        st = (v.get("per_noise") or {}).get(lv, {}).get("ST")
        out.append("-" if st is None or not math.isfinite(st) else f"{st:.2f}")
    return " / ".join(out)


def _signed(v: float, unit: str) -> str:
    """A change with its sign; one that rounds to zero is written without one."""
    if v is None or not math.isfinite(v):
        return "-"
    digits = 0 if unit == "N" else 3
    text = f"{v:+.{digits}f}"
    return f"{0.0:.{digits}f}" if float(text) == 0.0 else text


def sensitivity_section(study, sens: dict, plot_file: str | None = None) -> list[str]:
    from rh_exudyn.study.sensitivity import cancelled_in_aggregate, is_physical

    lines = ["## Which factors matter: Sobol indices on the surfaces", "",
             "Variance-based indices over the whole factor box (each factor uniform on its range), computed with "
             "SALib on the fitted surfaces, 95 % bootstrap intervals. S1: share of the variance a factor explains "
             "alone; ST: share it takes part in, interactions included. Mean over ballast; per ballast in "
             "`study.json`.", ""]
    if plot_file:
        lines += [f"![Sobol indices]({plot_file})", ""]
    labels = {f.name: f.label for f in study.factors}
    for resp, ind in _aggregates(sens).items():
        chk = sobol_checks(ind)
        order = sorted(ind, key=lambda f: -ind[f]["ST"])
        rows = [[f, labels.get(f, f), f"{ind[f]['S1']:.3f} +- {ind[f]['S1_conf']:.3f}",
                 f"{ind[f]['ST']:.3f} +- {ind[f]['ST_conf']:.3f}"]
                + [f"{ind[f]['per_noise'][lv]['ST']:.3f}" for lv in study.noise_levels] for f in order]
        if resp == "f_ride_from_grades":
            lines += ["**f_ride from the grade surfaces**: f_ride as the targets file computes it (weights, balance "
                      "factor) from the four grades' own surfaces. Backward elimination keeps in each grade what "
                      "moves it; a factor whose effect on f_ride is small beside the direct fit's lack of fit (the "
                      "bumper contacts') is dropped from `f_ride`'s own surface but keeps its share here.", ""]
        lines += [f"**{resp}** (sum of S1 {chk['sum_S1']:.3f} +- {chk['sum_S1_conf']:.3f}; totals >= first order "
                  f"within intervals: {'yes' if chk['total_ge_first'] else 'NO'})", "",
                  markdown_table(["factor", "meaning", "S1", "ST"] + [f"ST at {lv}" for lv in study.noise_levels],
                                 rows), ""]
    physical = {r: v for r, v in sens.items() if is_physical(r)}
    effects = {r: {f: {"mean": e.get("effect", float("nan")),
                       "per_noise": {lv: e["per_noise"].get(lv, {}).get("effect", float("nan"))
                                     for lv in study.noise_levels}} for f, e in v.items()}
               for r, v in physical.items()}
    lines += ["A small index on an aggregate (f_optimisation, f_ride, f_handling) means little net effect on that "
              "aggregate, not that the factor does nothing: a factor that raises one grade and lowers another, or "
              "helps at one ballast and hurts at the other, cancels there. What each factor does to each grade, "
              "score and physical metric is below."]
    cancelled = cancelled_in_aggregate(sens, effects) if effects else {}
    for f, metrics in cancelled.items():
        st = sens["f_optimisation"][f]["ST"]
        words = [_short_words(m) for m in metrics[:3]]
        lines += ["", f"- **{f} ({labels.get(f, f)}) has ST {st:.2f} on f_optimisation but is not without effect:** "
                      f"it moves {', '.join(words)}{' and more' if len(metrics) > 3 else ''} by at least a quarter of "
                      "the largest factor's change (table below); those effects cancel or are weighted away in the "
                      "objective."]
    lines.append("")
    others = {r: v for r, v in sens.items() if r not in AGGREGATES}
    if others:
        names = [f.name for f in study.factors]
        lv_text = " / ".join(study.noise_levels)
        lines += [f"### Every grade, score and metric: total Sobol index ST at {lv_text}", "",
                  "Each on its own response surface, fitted to the same runs as the objective's; the mean over "
                  "ballast and the intervals are in `study.json` (`sensitivity.<response>`).", ""]
        head = ["response"] + [f"{n} {labels.get(n, '')}".strip() for n in names]
        lines.append(markdown_table(head, [[f"`{r}`"] + [_st_cell(v.get(n, {}), study.noise_levels) for n in names]
                                           for r, v in others.items()]))
        lines.append("")
    if physical:
        events = _events(study)
        names = [f.name for f in study.factors]
        lines += ["### What each factor does to the physical ride metrics (simulated runs)", "",
                  "Change of each metric when the factor goes from its low to its high level: mean of the runs at "
                  "the high level minus the mean at the low level, the other factors averaged over the design, at "
                  "each ballast (sign: + raises the metric; lower a_w and bumper forces are better).", ""]
        rows = []
        for r, v in physical.items():
            words, unit, _ = _metric_words(r, events)
            for lv in study.noise_levels:
                rows.append([words, unit, lv] + [_signed(v.get(n, {}).get("per_noise", {}).get(lv, {}).get("effect"),
                                                         unit) for n in names])
        head = ["metric", "unit", "ballast"] + [f"{n} {labels.get(n, '')}".strip() for n in names]
        lines += [markdown_table(head, rows), ""]
    return lines


def sensitivity_console(sens: dict) -> str:
    lines = []
    for resp, ind in _aggregates(sens).items():
        chk = sobol_checks(ind)
        lines.append(f"{resp}: sum S1 {chk['sum_S1']:.3f}; factor  S1 (+-)  ST (+-), largest ST first")
        for f in sorted(ind, key=lambda f: -ind[f]["ST"]):
            v = ind[f]
            lines.append(f"  {f:6s} {v['S1']:6.3f} ({v['S1_conf']:.3f})  {v['ST']:6.3f} ({v['ST_conf']:.3f})")
    more = len(sens) - len(_aggregates(sens))
    if more > 0:
        lines.append(f"(and {more} grades, scores and metrics: in the JSON and the report)")
    return "\n".join(lines)


# -------------------------------------------------------------------------- robustness


def tolerance_plot(out: Path, study, stage) -> str:
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a sample failed at every level: NaN, not a warning
        sims = {k: np.nanmean(v, axis=1) for k, v in (stage.simulated or {}).items()}
    plots.tolerance_histogram(Path(out) / TOLERANCE_PLOT, {k: d.samples for k, d in stage.distributions.items()},
                              stage.record["reference"], study.response, sims, over=over_levels(study))
    return TOLERANCE_PLOT


def robustness_section(study, rec: dict, plot_file: str | None = None, optimum_simulated: float | None = None
                       ) -> list[str]:
    tol_rows = [[t["factor"], f"{t['value']:.4g} {t['unit']}".strip(), t["distribution"]] for t in rec["tolerances"]]
    lines = ["## Robustness to production tolerances", "",
             markdown_table(["factor", "tolerance", "distribution (normal: value = sigma; uniform: +- value)"],
                            tol_rows), "",
             f"Monte Carlo on the `{study.response}` surface, {rec['samples']} seeded samples per design (the same "
             f"scatter for every design); reference: the {rec['reference_meaning']} = {rec['reference']:.3f}.", ""]
    rows = []
    for label, d in rec["designs"].items():
        for lv, s in list(d["per_noise"].items()) + [("mean over ballast", d["mean_over_noise"])]:
            rows.append([label, lv, _f(s["mean"]), _f(s["std"], 4), _f(s["p5"]), f"{100 * s['prob_below']:.1f} %"])
        rows[-1][0] = label + (f" ({100 * d['outside_box']:.0f} % of samples outside the box)"
                               if d["outside_box"] > 0 else "")
    lines.append(markdown_table(["design", "ballast", "mean", "std", "5th percentile", "P(below reference)"], rows))
    chk = rec.get("simulated_check") or {}
    if chk:
        lines += ["", f"Check by simulation: {rec['simulated_samples']} scattered samples of each design at every "
                      "ballast (`robustness/results.csv`):", ""]
        srows = []
        for label, c in chk.items():
            m = c.get("mean_over_noise")
            surf = rec["designs"][label]["mean_over_noise"]
            srows.append([label, c["n"], _f(m["mean"]) if m else "-", _f(surf["mean"]), _f(m["std"], 4) if m else "-",
                          _f(surf["std"], 4)])
        lines.append(markdown_table(["design", "samples", "simulated mean", "surface mean", "simulated std",
                                     "surface std"], srows))
    ro = rec["robust_optimum"]
    lines += ["", f"Robust optimum ({ro['criterion']}, found on the surface): value {_f(ro['value'])} (mean "
                  f"{_f(ro['mean'])}, std {_f(ro['std'], 4)}); nominally {_f(ro['nominal'])} on the surface"
                  + (f", {_f(ro['nominal_simulated'])} simulated" if ro.get("nominal_simulated") is not None else "")
                  + (f" (the refined optimum simulates {_f(optimum_simulated)})" if optimum_simulated is not None
                     else "") + "."]
    if ro.get("gives_up") is not None:
        no = ro["nominal_optimum"]
        lines.append(f"The surface's nominal optimum predicts {_f(no['nominal'])} nominally and {_f(no['robust_value'])} "
                     f"under the tolerances; the robust optimum gives up {_f(ro['gives_up'])} of nominal performance "
                     f"for {_g(ro['robust_gain'])} in the robust criterion (both on the same surface).")
    lines += ["", markdown_table(["factor", "coded", "natural"],
                                 [[c, f"{v:+.3f}", f"{ro['natural'][c]:.4g}"] for c, v in ro["coded"].items()])]
    if plot_file:
        lines += ["", f"![Tolerance distributions]({plot_file})"]
    return lines + [""]


def robustness_console(rec: dict) -> str:
    lines = [f"tolerance Monte Carlo on the surface ({rec['samples']} samples), reference {rec['reference']:.3f}:"]
    for label, d in rec["designs"].items():
        s = d["mean_over_noise"]
        lines.append(f"  {label:10s} mean {s['mean']:.3f}  std {s['std']:.4f}  p5 {s['p5']:.3f}  "
                     f"P(below) {100 * s['prob_below']:.1f} %")
    for label, c in (rec.get("simulated_check") or {}).items():
        m = c.get("mean_over_noise")
        if m:
            lines.append(f"  simulated {label}: {c['n']} samples, mean {m['mean']:.3f}, std {m['std']:.4f}")
    ro = rec["robust_optimum"]
    lines.append(f"robust optimum ({ro['criterion']}): {ro['value']:.3f}, nominal {ro['nominal']:.3f} on the surface"
                 + (f" ({ro['nominal_simulated']:.3f} simulated)" if ro.get("nominal_simulated") is not None else "")
                 + (f", gives up {ro['gives_up']:.3f} of the nominal optimum's {ro['nominal_optimum']['nominal']:.3f}"
                    if ro.get("gives_up") is not None else ""))
    return "\n".join(lines)
