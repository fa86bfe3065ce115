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


def pareto_plot(surface, path: Path, labels: dict[str, str] | None = None) -> None:
    """Pareto chart of the partial regression coefficients (coded units), largest first."""
    plt = _plt()
    terms = [(t, c) for t, c in surface.terms.items() if t != "Intercept"]
    terms.sort(key=lambda tc: -abs(tc[1]))
    fig, ax = plt.subplots(figsize=(7.5, 0.35 * max(4, len(terms)) + 1.2))
    names = [t for t, _ in terms][::-1]
    vals = [c for _, c in terms][::-1]
    ax.barh(names, np.abs(vals), color=["tab:blue" if v > 0 else "tab:red" for v in vals])
    ax.set_xlabel(f"|partial regression coefficient| of {surface.response} (coded units)")
    ax.set_title("Pareto of the response-surface terms (blue +, red -)")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def predicted_vs_simulated_plot(y_sim, y_pred, path: Path, response: str) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.scatter(y_sim, y_pred, s=14)
    lo, hi = float(min(np.min(y_sim), np.min(y_pred))), float(max(np.max(y_sim), np.max(y_pred)))
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    ax.set_xlabel(f"simulated {response}")
    ax.set_ylabel(f"response surface {response}")
    ax.set_title("Surface vs simulation (Table 5)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def effects_plots(X, y, factors, noise: str, path_main: Path, path_noise: Path, response: str) -> None:
    """Main effects (mean response at coded -1 / +1) and each factor's interaction with the noise."""
    plt = _plt()
    X = np.asarray(X)
    y = np.asarray(y)
    controls = [f for f in factors if f != noise]
    j_noise = list(factors).index(noise) if noise in factors else None
    fig, axes = plt.subplots(1, len(factors), figsize=(1.9 * len(factors) + 1, 3.0), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, factors):
        j = list(factors).index(name)
        means = [y[np.isclose(X[:, j], lvl)].mean() for lvl in (-1.0, 1.0)]
        ax.plot([-1, 1], means, "o-")
        ax.set_title(name)
        ax.set_xticks([-1, 1])
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"mean {response}")
    fig.suptitle("Main effects")
    fig.tight_layout()
    fig.savefig(path_main, dpi=110)
    plt.close(fig)
    if j_noise is None:
        return
    fig, axes = plt.subplots(1, len(controls), figsize=(1.9 * len(controls) + 1, 3.0), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, controls):
        j = list(factors).index(name)
        for lvl, style in ((-1.0, "o-"), (1.0, "s--")):
            rows = np.isclose(X[:, j_noise], lvl)
            means = [y[rows & np.isclose(X[:, j], c)].mean() for c in (-1.0, 1.0)]
            ax.plot([-1, 1], means, style, label=f"{noise} {lvl:+.0f}")
        ax.set_title(name)
        ax.set_xticks([-1, 1])
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"mean {response}")
    axes[-1].legend(fontsize=7)
    fig.suptitle(f"Interactions with the noise factor ({noise})")
    fig.tight_layout()
    fig.savefig(path_noise, dpi=110)
    plt.close(fig)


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


def front_plot(path: Path, front: list[dict], designs=None, baseline=None, optimum=None) -> None:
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
    ax.set_xlabel("f_ride (mean over ballast)")
    ax.set_ylabel("f_handling (mean over ballast)")
    ax.set_title("Ride-handling trade-off front")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sobol_plot(path: Path, sensitivity: dict[str, dict[str, dict]], labels: dict[str, str] | None = None) -> None:
    """Ranked bars of the first-order and total Sobol indices (with their intervals), one panel
    per response."""
    plt = _plt()
    responses = list(sensitivity)
    fig, axes = plt.subplots(1, len(responses), figsize=(4.2 * len(responses), 4.0), squeeze=False)
    for ax, resp in zip(axes[0], responses):
        ind = sensitivity[resp]
        order = sorted(ind, key=lambda f: -ind[f]["ST"])
        y = np.arange(len(order))[::-1]
        ax.barh(y + 0.2, [ind[f]["ST"] for f in order], height=0.4, xerr=[ind[f]["ST_conf"] for f in order],
                color="tab:blue", label="total ST")
        ax.barh(y - 0.2, [ind[f]["S1"] for f in order], height=0.4, xerr=[ind[f]["S1_conf"] for f in order],
                color="tab:orange", label="first order S1")
        ax.set_yticks(y)
        ax.set_yticklabels(order)
        ax.set_xlim(left=min(0.0, min(ind[f]["S1"] - ind[f]["S1_conf"] for f in order)))
        ax.set_title(resp)
        ax.grid(axis="x", alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Sobol indices on the surfaces (mean over ballast), largest total first")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def tolerance_histogram(path: Path, samples: dict[str, np.ndarray], reference: float, response: str,
                        simulated: dict[str, np.ndarray] | None = None) -> None:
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
    ax.set_xlabel(f"{response}, mean over ballast")
    ax.set_ylabel("density")
    ax.set_title("Production tolerances: distribution of the objective")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
