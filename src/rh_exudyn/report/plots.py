"""Study report: markdown tables (the paper's Tables 4-6, confirmation) and PNG plots.

matplotlib is imported lazily with the Agg backend, so nothing here needs a display.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# ------------------------------------------------------------------------ names and units

def response_label(response: str) -> str:
    """Axis text of a response, with its scale: grades, scores and the objectives built from them are 0-10."""
    if response.startswith(("f_", "grade_", "score_")):
        return f"{response} [0-10]"
    return response


def factor_label(factor, unit: bool = True, width: int | None = None) -> str:
    """A factor's label from the study file (its name when it has none), with ``[unit]``."""
    text = factor.label or factor.name
    if unit and factor.unit:
        text += f" [{factor.unit}]"
    if width:
        import textwrap

        text = "\n".join(textwrap.wrap(text, width)) or text
    return text


def term_label(term: str, factors, noise: str | None = None) -> str:
    """A surface term in words: ``x2`` -> "front spring stiffness [N/mm]", ``x3:ballast`` ->
    "rear spring stiffness x ballast", ``x1^2`` -> "rear ... stiffness, squared"."""
    by_name = {f.name: f for f in factors}
    parts = term.split(":")
    if len(parts) == 1:
        name = parts[0]
        squared = name.endswith("^2")
        name = name[:-2] if squared else name
        f = by_name.get(name)
        text = factor_label(f, unit=not squared) if f is not None else name
        return text + (", squared" if squared else "")
    return " x ".join(factor_label(by_name[p], unit=False) if p in by_name else p for p in parts)


def _save(fig, path: Path) -> None:
    plt = _plt()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -------------------------------------------------------------------------- surface plots


def pareto_figure(surface, factors=(), noise: str | None = None):
    """Pareto chart of the partial regression coefficients (coded units), largest first."""
    plt = _plt()
    terms = [(t, c) for t, c in surface.terms.items() if t != "Intercept"]
    terms.sort(key=lambda tc: -abs(tc[1]))
    import textwrap

    names = ["\n".join(textwrap.wrap(term_label(t, factors, noise), 60)) for t, _ in terms][::-1]
    vals = [c for _, c in terms][::-1]
    fig, ax = plt.subplots(figsize=(10.0, 0.34 * max(4, len(terms)) + 1.6))
    ax.barh(range(len(vals)), np.abs(vals), color=["tab:blue" if v > 0 else "tab:red" for v in vals])
    ax.set_yticks(range(len(vals)))
    ax.set_yticklabels(names, fontsize=8)
    ax.set_xlabel(f"|coefficient| of {response_label(surface.response)}\n(change from the centre to the high "
                  "level, per half range of the factor)", fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Response-surface terms, largest first (blue: raises, red: lowers the response)", fontsize=10)
    fig.tight_layout()
    return fig


def pareto_plot(surface, path: Path, factors=(), noise: str | None = None) -> None:
    _save(pareto_figure(surface, factors, noise), path)


def predicted_vs_simulated_plot(y_sim, y_pred, path: Path, response: str, noise_coded=None,
                                noise_levels: tuple[str, str] | None = None) -> None:
    """The surface against the simulated runs, one colour per noise level (by name)."""
    plt = _plt()
    y_sim, y_pred = np.asarray(y_sim, float), np.asarray(y_pred, float)
    fig, ax = plt.subplots(figsize=(5.8, 5.5))
    if noise_coded is not None and noise_levels is not None:
        noise_coded = np.asarray(noise_coded, float)
        for code, name, m, col in ((-1.0, noise_levels[0], "o", "tab:blue"), (1.0, noise_levels[1], "s", "tab:red")):
            sel = np.isclose(noise_coded, code)
            ax.scatter(y_sim[sel], y_pred[sel], s=16, marker=m, color=col, label=name, alpha=0.8)
        ax.legend(fontsize=8, title="ballast", title_fontsize=8)
    else:
        ax.scatter(y_sim, y_pred, s=14)
    lo, hi = float(min(np.min(y_sim), np.min(y_pred))), float(max(np.max(y_sim), np.max(y_pred)))
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    ax.set_xlabel(f"simulated {response_label(response)}")
    ax.set_ylabel(f"response surface {response_label(response)}")
    ax.set_title("Surface against simulation (Table 5)", fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)


def _grid(plt, k: int, width: float = 3.3, height: float = 2.9):
    ncols = min(4, k)
    nrows = -(-k // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols + 0.6, height * nrows + 1.3), sharey=True,
                             squeeze=False)
    for ax in axes.ravel()[k:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:k]


def _ticks(ax) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 5, 10]))
    ax.tick_params(labelsize=8)


MAIN_EFFECT_POINTS = 41


def main_effects_figure(surface, factors, noise: str | None, noise_levels=(), *, at: dict | None = None,
                        at_text: str = "the other factors at the box centre", X=None, y=None,
                        n_points: int = MAIN_EFFECT_POINTS):
    """One panel per factor: the fitted surface over the factor's whole range (natural display
    units), the other factors held at ``at`` (coded; missing: 0), one line per noise level
    (by name), and the simulated runs' means at the low, centre and high levels as markers.

    ``factors`` are the controlled factors' specs (label, unit, range); ``surface.factors``
    gives the column order of ``X`` (the simulated runs, coded) and ``y``.
    """
    from rh_exudyn.study.rsm import predict_at_levels

    plt = _plt()
    names = list(surface.factors)
    at = dict(at or {})
    has_noise = bool(noise) and noise in names
    levels = [(-1.0, noise_levels[0]), (1.0, noise_levels[1])] if has_noise else [(None, None)]
    colors = ["tab:blue", "tab:red"]
    fig, axes = _grid(plt, len(factors))
    X = None if X is None else np.asarray(X, float)
    y = None if y is None else np.asarray(y, float)
    for ax, f in zip(axes, factors):
        j = names.index(f.name)
        c = np.linspace(-1.0, 1.0, n_points)
        x_disp = np.array([f.display(f.natural(v)) for v in c])
        controls = [n for n in names if not (has_noise and n == noise)]
        pts = np.array([[at.get(n, 0.0) for n in controls]] * n_points, dtype=float)
        pts[:, controls.index(f.name)] = c
        for (code, lname), col in zip(levels, colors):
            line = predict_at_levels(surface, pts, noise if has_noise else None, [code])[:, 0]
            ax.plot(x_disp, line, "-", color=col, label=f"surface, {lname}" if lname else "surface")
            if X is not None and y is not None:
                rows = np.ones(len(y), bool) if code is None else np.isclose(X[:, names.index(noise)], code)
                mx, my = [], []
                for lvl in (-1.0, 0.0, 1.0):
                    sel = rows & np.isclose(X[:, j], lvl) & np.isfinite(y)
                    if sel.any():
                        mx.append(f.display(f.natural(lvl)))
                        my.append(float(np.mean(y[sel])))
                ax.plot(mx, my, "o", color=col, ms=5, mfc="white", mew=1.5,
                        label=f"simulated runs' mean, {lname}" if lname else "simulated runs' mean")
        ax.set_xlabel(factor_label(f, width=30), fontsize=8)
        _ticks(ax)
        ax.grid(alpha=0.3)
    for ax in axes[:: min(4, len(factors))]:
        ax.set_ylabel(response_label(surface.response), fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(f"Main effects on {surface.response}: the fitted surface over each factor's range, {at_text}\n"
                 "markers: mean of the simulated runs at the factor's low, centre and high level", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.93))
    return fig


def main_effects_plot(surface, factors, noise, noise_levels, path: Path, **kwargs) -> None:
    _save(main_effects_figure(surface, factors, noise, noise_levels, **kwargs), path)


def noise_interactions_figure(X, y, names, factors, noise: str, noise_levels, response: str):
    """Each factor's interaction with the noise: the simulated runs' mean at the factor's low and
    high level, one line per noise level (by name); parallel lines mean no interaction."""
    plt = _plt()
    X, y = np.asarray(X, float), np.asarray(y, float)
    names = list(names)
    jn = names.index(noise)
    fig, axes = _grid(plt, len(factors))
    for ax, f in zip(axes, factors):
        j = names.index(f.name)
        xs = [f.display(f.natural(v)) for v in (-1.0, 1.0)]
        for code, lname, style, col in ((-1.0, noise_levels[0], "o-", "tab:blue"),
                                        (1.0, noise_levels[1], "s--", "tab:red")):
            rows = np.isclose(X[:, jn], code) & np.isfinite(y)
            ax.plot(xs, [float(np.mean(y[rows & np.isclose(X[:, j], v)])) if (rows & np.isclose(X[:, j], v)).any()
                         else np.nan for v in (-1.0, 1.0)], style, color=col, label=lname)
        ax.set_xticks(xs)
        ax.set_xticklabels([f"{v:g}" for v in xs])
        ax.tick_params(labelsize=8)
        ax.set_xlabel(factor_label(f, width=30), fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[:: min(4, len(factors))]:
        ax.set_ylabel(f"mean {response_label(response)}", fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False,
               title=noise, title_fontsize=8)
    fig.suptitle(f"Interactions with {noise}: mean of the simulated runs at each factor's low and high level",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return fig


def noise_interactions_plot(X, y, names, factors, noise, noise_levels, response, path: Path) -> None:
    _save(noise_interactions_figure(X, y, names, factors, noise, noise_levels, response), path)


def markdown_table(header: list[str], rows: list[list]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(_cell(v) for v in r) + " |")
    return "\n".join(out)


def _cell(v) -> str:
    if isinstance(v, float):
        if not np.isfinite(v):
            return "-"
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.3e}"
    return str(v)


def front_plot(path: Path, front: list[dict], designs=None, baseline=None, optimum=None,
               over: str = "ballast") -> None:
    """f_handling against f_ride: the front predicted (line) and confirmed (markers, joined to
    their predictions), every design run (mean over the noise levels), the baseline and the
    f_optimisation optimum."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 5.0))
    if designs is not None and len(designs):
        d = np.asarray(designs)
        ax.scatter(d[:, 0], d[:, 1], s=10, c="0.7", label="design runs (simulated)")
    r = [p["f_ride"] for p in front]
    h = [p["f_handling"] for p in front]
    ax.plot(r, h, "-o", ms=3, color="tab:blue", label="front (surfaces)")
    conf = [p for p in front if p.get("confirmed")]
    if conf:
        for p in conf:
            ax.plot([p["f_ride"], p["confirmed"]["f_ride"]], [p["f_handling"], p["confirmed"]["f_handling"]],
                    ":", color="tab:orange", lw=1)
        ax.scatter([p["confirmed"]["f_ride"] for p in conf], [p["confirmed"]["f_handling"] for p in conf],
                   marker="D", s=36, color="tab:orange", zorder=3, label="front points (simulated)")
    if baseline is not None:
        ax.scatter([baseline[0]], [baseline[1]], marker="s", s=60, color="k", zorder=4, label="baseline (simulated)")
    if optimum is not None:
        ax.scatter([optimum[0]], [optimum[1]], marker="*", s=160, color="tab:red", zorder=4,
                   label="f_optimisation optimum (simulated)")
    ax.set_xlabel(f"f_ride [0-10], mean over {over}")
    ax.set_ylabel(f"f_handling [0-10], mean over {over}")
    ax.set_title("Ride-handling trade-off front")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sobol_figure(sensitivity: dict[str, dict[str, dict]], labels: dict[str, str] | None = None,
                 over: str = "ballast"):
    """Ranked bars of the first-order and total Sobol indices (with their intervals), one panel
    per response; factors by ``labels`` (name -> label with unit)."""
    import textwrap

    plt = _plt()
    labels = labels or {}
    responses = list(sensitivity)
    fig, axes = plt.subplots(1, len(responses), figsize=(5.2 * len(responses), 0.42 * max(
        len(v) for v in sensitivity.values()) + 2.0), squeeze=False)
    for ax, resp in zip(axes[0], responses):
        ind = sensitivity[resp]
        order = sorted(ind, key=lambda f: -ind[f]["ST"])
        y = np.arange(len(order))[::-1]
        ax.barh(y + 0.2, [ind[f]["ST"] for f in order], height=0.4, xerr=[ind[f]["ST_conf"] for f in order],
                color="tab:blue", label="total ST")
        ax.barh(y - 0.2, [ind[f]["S1"] for f in order], height=0.4, xerr=[ind[f]["S1_conf"] for f in order],
                color="tab:orange", label="first order S1")
        ax.set_yticks(y)
        ax.set_yticklabels(["\n".join(textwrap.wrap(labels.get(f, f), 26)) for f in order], fontsize=7)
        ax.set_xlim(left=min(0.0, min(ind[f]["S1"] - ind[f]["S1_conf"] for f in order)))
        ax.set_xlabel("share of the variance [-]", fontsize=8)
        ax.tick_params(axis="x", labelsize=8)
        ax.set_title(resp, fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"Sobol indices on the surfaces (mean over {over}), largest total first", fontsize=10)
    fig.tight_layout()
    return fig


def sobol_plot(path: Path, sensitivity: dict[str, dict[str, dict]], labels: dict[str, str] | None = None,
               over: str = "ballast") -> None:
    _save(sobol_figure(sensitivity, labels, over), path)


def tolerance_histogram(path: Path, samples: dict[str, np.ndarray], reference: float, response: str,
                        simulated: dict[str, np.ndarray] | None = None, over: str = "ballast") -> None:
    """Histograms of the response under production scatter, one per design, with the baseline's
    nominal value and the simulated samples (ticks)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    colors = ["0.5", "tab:red", "tab:green", "tab:blue"]
    for (label, vals), c in zip(samples.items(), colors):
        ax.hist(vals, bins=50, alpha=0.5, color=c, label=f"{label} (surface Monte Carlo)", density=True)
        if simulated and label in simulated and len(simulated[label]):
            s = np.asarray(simulated[label])
            ax.plot(s, np.zeros_like(s), "|", ms=18, mew=2, color=c, label=f"{label} (simulated)")
    ax.axvline(reference, color="k", ls="--", lw=1, label="baseline nominal (simulated)")
    ax.set_xlabel(f"{response_label(response)}, mean over {over}")
    ax.set_ylabel("density")
    ax.set_title("Production tolerances: distribution of the objective")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
