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
