"""The recommendation's text: the headline of ``report.md`` and of the console.

It reads the ``recommendation``, ``flags``, ``baseline`` and ``runs_per_stage`` objects
of ``study.json`` (built by :mod:`rh_exudyn.study.recommend`) and runs nothing.
"""

from __future__ import annotations

import math

from rh_exudyn.report.plots import markdown_table
from rh_exudyn.study.recommend import words

VERDICT_MARK = {"better": "better", "worse": "**worse**", "same": "same", None: "-"}


def _f(v, fmt=".3f") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt)


def run_count(runs_per_stage: dict) -> tuple[int, int, str]:
    """(runs, failed, words) over every stage: "164 runs (6 failed: robustness 6 of 18)"."""
    runs = sum(v["runs"] for v in runs_per_stage.values())
    failed = sum(v["failed"] for v in runs_per_stage.values())
    if failed:
        per = "; ".join(f"{s} {v['failed']} of {v['runs']}" for s, v in runs_per_stage.items() if v["failed"])
        words = f"{runs} runs in all stages ({failed} failed: {per})"
    else:
        words = f"{runs} runs in all stages (none failed)"
    return runs, failed, words


def headline_line(rec: dict) -> str:
    """One sentence: what to release."""
    obj = rec["objective"]
    if rec["stage"] == "baseline":
        return f"Recommendation: keep the car as given. {rec['why'][0].upper() + rec['why'][1:]}."
    changes = ", ".join(
        f"{s['factor']} {s['label']} {s['value']:.4g} {s['unit']} ({s['change']:+.3g} {s['unit']})"
        for s in rec["settings"] if abs(s["change"]) > 1e-9 * max(1.0, abs(s["baseline"])))
    return (f"Recommendation ({words(rec['stage'])}): {changes or 'the car unchanged'}; {obj['response']} "
            f"{_f(obj['baseline']['value'])} -> {_f(obj['recommendation']['value'])} "
            f"({obj['criterion']} over the noise levels, simulated).")


def flags_markdown(flags: list[dict]) -> list[str]:
    if not flags:
        return ["**Flags:** none.", ""]
    lines = ["**Flags:**", ""]
    for f in flags:
        lines.append(f"- `{f['kind']}`: {f['sentence']}")
    return lines + [""]


def settings_table(rec: dict) -> str:
    rows = []
    for s in rec["settings"]:
        rows.append([s["factor"], s["label"], s["unit"], f"{s['baseline']:.4g}", f"{s['value']:.4g}",
                     f"{s['change']:+.4g}", "-" if s["change_percent"] is None else f"{s['change_percent']:+.1f} %",
                     s["at_bound"] or "", s.get("at_limit") or ""])
    return markdown_table(["factor", "description", "unit", "car", "recommended", "change", "change %", "on box bound",
                           "at its limit"], rows)


def metrics_table(rec: dict, levels) -> str:
    head = ["metric", "unit", "better"]
    for lv in levels:
        head += [f"{lv} car", f"{lv} rec.", f"{lv} change", f"{lv}"]
    rows = []
    for m in rec["metrics"]:
        row = [m["label"], m["unit"], m["better"] or "-"]
        for lv in levels:
            c = m["per_noise"][lv]
            pct = "" if c["change_percent"] is None or m["unit"] == "0-10" else f" ({c['change_percent']:+.1f} %)"
            row += [_f(c["baseline"], ".4g"), _f(c["recommendation"], ".4g"), _f(c["change"], "+.3g") + pct,
                    VERDICT_MARK.get(c["verdict"], "-")]
        rows.append(row)
    return markdown_table(head, rows)


def candidates_table(rec: dict, levels) -> str:
    rows = []
    for c in rec["candidates"]:
        sim = c["simulated"]
        rows.append([words(c["stage"]), *[_f(sim.get(lv)) for lv in levels], _f(sim.get("value")), _f(c["predicted"]),
                     "chosen" if c["chosen"] else (c["why_not"] or "")])
    return markdown_table(["candidate", *[f"{lv} simulated" for lv in levels], "criterion", "surface predicted",
                           "verdict"], rows)


def markdown(summ: dict, study) -> list[str]:
    """The top of report.md: headline, flags, settings, confidence, what is given up, the table."""
    rec, flags, base = summ["recommendation"], summ["flags"], summ["baseline"]
    levels = study.noise_levels
    obj = rec["objective"]
    lines = ["## Recommendation", "", f"**{headline_line(rec)}**", "", f"Why: {rec['why']}.", ""]
    lines += flags_markdown(flags)
    lines += [f"Baseline: the car as given (`{study.vehicle_path}`), simulated at every noise level: "
              + ", ".join(f"{lv} {_f(base['simulated'][lv])}" for lv in levels)
              + f"; {obj['criterion']} {_f(base['simulated_value'])}.", ""]
    lines += ["### Settings", "", settings_table(rec), ""]
    lines += ["### How sure", "", obj["sentence"][0].upper() + obj["sentence"][1:] + ".", ""]
    if obj.get("interval"):
        lines += [f"Interval: {obj['interval']['method']}.", ""]
    if rec["stage"] != "baseline":
        if rec["gives_up"]:
            lines += ["### What is given up", "", "Every metric that gets worse, largest first (0-10 quantities "
                      "ranked by points of 10, physical metrics by their relative change):", ""]
            lines += [f"- {g}" for g in rec["gives_up"]] + [""]
        else:
            lines += ["### What is given up", "", "Nothing: no metric gets worse at any noise level.", ""]
    lines += ["### Physical metrics, car against recommendation (simulated)", "",
              "`better`: the direction the metric is scored in (grades, scores and f_*: higher; ride features: the "
              "sign of their weight in the grading file; handling metrics: the direction their score moves, a "
              "verdict by the score itself).", "", metrics_table(rec, levels), ""]
    lines += ["### Candidates", "", "Every design the study simulated as an optimum, judged by the study's "
              f"criterion ({obj['criterion']} over the noise levels) on the simulated values:", "",
              candidates_table(rec, levels), ""]
    return lines


def console_lines(summ: dict, study) -> list[str]:
    rec, flags = summ["recommendation"], summ["flags"]
    lines = [headline_line(rec), f"  why: {rec['why']}", f"  {rec['objective']['sentence']}"]
    for g in rec["gives_up"][:5]:
        lines.append(f"  gives up: {g}")
    if len(rec["gives_up"]) > 5:
        lines.append(f"  ... and {len(rec['gives_up']) - 5} more worse metric values (report.md)")
    for f in flags:
        lines.append(f"FLAG {f['kind']}: {f['sentence']}")
    return lines
