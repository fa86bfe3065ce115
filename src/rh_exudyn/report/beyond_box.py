"""Report of the study's move past its factor box: the path plot, the section and the console line.

Reads the JSON-able record of :mod:`rh_exudyn.study.beyond_box` (``study.json`` ->
``beyond_box``) and runs nothing.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np

from rh_exudyn.report.plots import markdown_table

PATH_PLOT = "beyond_box_path.png"


def _moved(rec: dict) -> list[str]:
    """Factors whose value changed anywhere along the excursion, in study order."""
    start = rec["start"]["coded"]
    return [n for n in rec["factors"] if any(abs(p["coded"][n] - start[n]) > 1e-9 for p in rec["points"])]


def path_plot(out: Path, study, rec: dict) -> str | None:
    """Simulated objective and the moved factors' values (natural units) at each simulated point."""
    if not rec["points"]:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by = {f.name: f for f in study.factors}
    moved = _moved(rec)
    pts = [rec["start"]] + rec["points"]
    steps = list(range(len(pts)))
    fig, axes = plt.subplots(1 + len(moved), 1, figsize=(9.5, 2.6 + 1.8 * len(moved)), sharex=True, squeeze=False)
    ax = axes[0, 0]
    vals = [p["value"] if math.isfinite(p["value"]) else float("nan") for p in pts]
    ax.plot(steps, vals, "o-", color="C0", ms=4, lw=0.8, label="simulated point")
    ax.plot(steps, np.fmax.accumulate(vals), "-", color="k", lw=1.2, drawstyle="steps-post", label="best so far")
    polls = [i for i, p in enumerate(pts) if p.get("kind") == "poll"]
    if polls:
        ax.axvspan(polls[0] - 0.5, polls[-1] + 0.5, color="0.9", zorder=0, label="pattern search polls")
        kept = [i for i in polls if pts[i].get("accepted")]
        ax.plot(kept, [vals[i] for i in kept], "^", color="C2", label="poll kept (new best)")
    for i, p in enumerate(pts):
        if p.get("kind") == "confirm":
            ax.plot([i], [vals[i]], "s", color="C3", label="local-design optimum (confirmed)" if i == steps[-1] or
                    not any(q.get("kind") == "confirm" for q in pts[i + 1:]) else None)
    ax.axhline(rec["start"]["value"], color="0.5", lw=0.8, ls="--", label="start (in the box)")
    ax.set_ylabel(f"{study.response}\n(simulated, {study.criterion})")
    ax.set_title("Beyond the box: simulated points (path of steepest ascent, local optima, polls)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    for j, n in enumerate(moved, start=1):
        f = by[n]
        a = axes[j, 0]
        a.plot(steps, [f.display(f.natural(p["coded"][n])) for p in pts], "o-", color="C1")
        lo, hi = rec["limits"][n]["low"], rec["limits"][n]["high"]
        a.axhspan(f.display(f.low), f.display(f.high), color="C2", alpha=0.12, label="DOE box")
        a.axhline(lo, color="C3", lw=0.8, ls=":")
        a.axhline(hi, color="C3", lw=0.8, ls=":", label="engineering limit")
        a.axhline(f.display(f.natural(rec["best"]["coded"][n])), color="k", lw=1.0, ls="--",
                  label="best simulated point")  # the points around it are the search's, not the answer
        name = textwrap.fill(f.label or n, 26)  # a long label must not run into the next panel's
        a.set_ylabel(f"{name}\n[{f.unit}]" if f.unit else name, fontsize=8)
        if j == 1:
            a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    from matplotlib.ticker import MaxNLocator

    axes[-1, 0].xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[-1, 0].set_xlabel("simulated point (0: the start; path steps, local-design bests, local optima, polls; "
                           "the local designs' other runs not shown)", fontsize=8)
    fig.tight_layout()
    fig.savefig(Path(out) / PATH_PLOT, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return PATH_PLOT


def _steps(last: float | None) -> str:
    if last is None or last >= 0.5 - 1e-12:
        return "steps of 0.5 coded units, a quarter of the box"
    return f"steps of 0.5 coded units, halved down to {last:g}"


def section(study, rec: dict, plot: str | None) -> list[str]:
    """Markdown of the excursion past the box."""
    by = {f.name: f for f in study.factors}
    lines = ["## Beyond the box: sequential steepest ascent within the engineering limits", "",
             f"The study may leave its factor box up to the limits its file declares (budget "
             f"{rec['budget']} simulations). From the best confirmed point in the box (simulated "
             f"{rec['start']['value']:.3f}, {study.criterion} of {study.response}) it followed the surface's path of "
             f"steepest ascent, simulating each step, and ran a local design where the simulation stopped "
             f"improving. The ascent stopped because {rec['stop_reason']}."]
    pol = rec.get("polish") or {}
    if pol.get("polls"):
        lines[-1] += (f" With the budget left, a pattern search on the simulation (single-factor sweeps and "
                      f"pattern moves) started from the best point ({_steps(pol['step'])}, each poll simulated at "
                      f"every noise level): "
                      f"{pol['improved']} of its {pol['polls']} polls improved, a gain of "
                      f"{pol['gain']:+.3f}; it stopped because {pol['stop_reason']}.")
    lines[-1] += f" In all {rec['runs']} simulations ({rec['failed']} failed)."
    lines.append("")
    gain = rec["gain"]
    if gain > 0:
        pct = "" if rec["gain_percent"] is None else f" ({rec['gain_percent']:+.1f} %)"
        lines.append(f"Best simulated point: {rec['best']['value']:.3f}, a gain of {gain:+.3f} beyond the box's "
                     f"best{pct}.")
    else:
        lines.append("No simulated point beat the box's best: the box's optimum stands.")
    lines.append("")
    rows = []
    for n in rec["factors"]:
        f = by[n]
        lim = rec["limits"][n]
        rows.append([n, f.label, f"{f.display(f.low):g} .. {f.display(f.high):g}", f"{lim['low']:g} .. {lim['high']:g}",
                     f"{rec['start']['natural'][n]:.4g}", f"{rec['best']['natural'][n]:.4g}", f.unit])
    lines.append(markdown_table(["factor", "description", "box", "limits", "start", "best", "unit"], rows))
    lines.append("")
    if rec["moves"]:
        mrows = []
        for m in rec["moves"]:
            conf = m["confirm"]
            mrows.append([m["move"], ", ".join(m["outward"]), len(m["path"]),
                          max((p["value"] for p in m["path"]), default=float("nan")), m["design_runs"],
                          float("nan") if conf is None else conf["predicted"],
                          float("nan") if conf is None else conf["value"]])
        lines.append(markdown_table(["move", "pushed outward", "path steps", "best path value", "local design runs",
                                     "local optimum predicted", "local optimum simulated"], mrows))
        lines.append("")
    if plot:
        lines += [f"![Path beyond the box]({plot})", ""]
    return lines


def console(rec: dict) -> str:
    pol = rec.get("polish") or {}
    polish = (f", polish {pol['gain']:+.3f} in {pol['polls']} polls (stop: {pol['stop']})"
              if pol.get("polls") else "")
    start = rec["start"]["value"]
    versus = (f"{rec['gain']:+.3f} beyond the box's best" if math.isfinite(start)
              else "the box's best did not simulate, so no gain is given")
    return (f"beyond the box: {rec['runs']} of {rec['budget']} simulations, stop: {rec['stop']}{polish}; best "
            f"simulated {rec['best']['value']:.3f} ({versus})")
