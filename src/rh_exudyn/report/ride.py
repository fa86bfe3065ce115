"""Figures of one ride run (``rh-exudyn ride ... --plot DIR``): what an engineer looks at
before trusting the run's numbers.

One PNG per group, each a function of a finished :class:`~rh_exudyn.sim.simulation.RideRun`:

* ``road.png`` - the road under each wheel: the surface at the contact point (dashed)
  and the tyre's effective input after enveloping (solid), front and rear;
* ``seat.png`` - seat vertical acceleration, raw and ISO 2631-1 Wk-weighted, with the
  weighted 1 s running r.m.s., and the fore-aft and lateral seat accelerations
  Wd-weighted;
* ``body.png`` - body heave, roll and pitch;
* ``travel.png`` - suspension travel per corner against the bump and rebound clearances
  (where the bumper and the rebound stop engage);
* ``forces.png`` - spring, damper, bumper, rebound-stop and tyre forces per corner, with
  tyre lift-off shaded.

Engineering units on the axes (mm, deg, kN, m/s^2); matplotlib's object API on the Agg
canvas (no pyplot state, no display).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rh_exudyn.metrics import comfort
from rh_exudyn.sim.simulation import RideRun
from rh_exudyn.units import DEG

CORNERS = ("FL", "FR", "RL", "RR")
FIGURES = ("road.png", "seat.png", "body.png", "travel.png", "forces.png")
_DPI = 110
_COLOURS = {"FL": "tab:blue", "FR": "tab:orange", "RL": "tab:green", "RR": "tab:red"}


def _figure(rows: int, cols: int, height: float = 2.6, width: float = 10.0):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height * rows + 0.6))
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    return fig, axes


def _title(ride: RideRun) -> str:
    sc, rv = ride.scenario, ride.vehicle
    return (f"{rv.name} at {rv.ballast} over {sc.name}: {sc.speed * 3.6:.0f} km/h, "
            f"step {sc.time_step * 1e3:g} ms, enveloping {sc.enveloping}")


def _save(fig, path: Path, rect=None) -> Path:
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=_DPI)
    return path


def _intervals(mask: np.ndarray, t: np.ndarray) -> list[tuple[float, float]]:
    """Time intervals where ``mask`` is true (each sample covering half a step either side)."""
    if not np.any(mask):
        return []
    m = np.concatenate([[False], mask.astype(bool), [False]])
    starts = np.flatnonzero(~m[:-1] & m[1:])
    ends = np.flatnonzero(m[:-1] & ~m[1:]) - 1
    half = 0.5 * (t[1] - t[0]) if t.size > 1 else 0.0
    return [(float(t[a] - half), float(t[b] + half)) for a, b in zip(starts, ends)]


def road_figure(ride: RideRun, path: Path) -> Path:
    """Road under each wheel: surface at the contact point and effective (enveloped) input."""
    h, sc, rv = ride.history, ride.scenario, ride.vehicle
    t = h.t
    x_front = float(ride.profile.x[0]) + sc.speed * t
    x_rear = x_front - rv.wheelbase
    rear = ride.rear_profile if ride.rear_profile is not None else ride.profile
    raw = {}
    raw["FL"], raw["FR"] = ride.profile.heights(x_front)
    raw["RL"], raw["RR"] = rear.heights(x_rear)
    fig, axes = _figure(2, 1)
    for ax, pair, axle in ((axes[0, 0], ("FL", "FR"), "front"), (axes[1, 0], ("RL", "RR"), "rear")):
        for c in pair:
            ax.plot(t, raw[c] * 1e3, "--", color=_COLOURS[c], lw=0.8, alpha=0.7, label=f"{c} surface")
            ax.plot(t, h[f"road_z_{c}"] * 1e3, color=_COLOURS[c], lw=1.2, label=f"{c} tyre input")
        ax.set_ylabel(f"{axle} road height (mm)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=2)
    axes[1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(f"Road under each wheel\n{_title(ride)}", fontsize=10)
    return _save(fig, path)


def seat_figure(ride: RideRun, path: Path) -> Path:
    """Seat vertical acceleration, raw and Wk-weighted, the weighted 1 s running r.m.s.,
    and the Wd-weighted fore-aft and lateral seat accelerations."""
    h = ride.history
    t, seat = h.t, h["seat_az"]
    fs = 1.0 / ride.scenario.time_step
    weighted = comfort.apply_weighting(seat, fs, "Wk")
    fig, axes = _figure(3, 1)
    ax = axes[0, 0]
    ax.plot(t, seat, color="0.55", lw=0.8, label="raw")
    ax.plot(t, weighted, color="tab:blue", lw=1.0, label="ISO 2631-1 Wk weighted")
    ax.set_ylabel("seat acceleration (m/s^2)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(f"Seat vertical acceleration\n{_title(ride)}", fontsize=10)
    ax = axes[1, 0]
    if t.size >= round(fs):
        ax.plot(t, comfort.running_rms(weighted, fs, 1.0), color="tab:blue", lw=1.2,
                label="weighted running r.m.s. (1 s)")
    ax.axhline(comfort.weighted_rms(weighted), color="k", lw=0.8, ls="--", label="a_w (whole run)")
    ax.set_ylabel("r.m.s. (m/s^2)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[2, 0]
    for name, label, color in (("seat_ax", "fore-aft (x)", "tab:green"), ("seat_ay", "lateral (y)", "tab:red")):
        ax.plot(t, comfort.apply_weighting(h[name], fs, "Wd"), color=color, lw=0.9, label=f"{label}, Wd weighted")
    ax.set_ylabel("seat acceleration (m/s^2)")
    ax.set_xlabel("time (s)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def body_figure(ride: RideRun, path: Path) -> Path:
    """Body heave (mm), roll and pitch (deg) from the static position of the run."""
    h = ride.history
    t = h.t
    fig, axes = _figure(3, 1, height=2.1)
    series = (("body_z", 1e3, "heave (mm)"), ("body_roll", 1.0 / DEG, "roll (deg, left up +)"),
              ("body_pitch", 1.0 / DEG, "pitch (deg, nose down +)"))
    for ax, (name, scale, label) in zip(axes[:, 0], series):
        ax.plot(t, (h[name] - h[name][0]) * scale, color="tab:purple", lw=1.1)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title(f"Body motion from the start position\n{_title(ride)}", fontsize=10)
    axes[-1, 0].set_xlabel("time (s)")
    return _save(fig, path)


def travel_figure(ride: RideRun, path: Path) -> Path:
    """Suspension travel per corner (compression +) against the bump and rebound clearances."""
    h, rv = ride.history, ride.vehicle
    t = h.t
    fig, axes = _figure(2, 2, height=2.8, width=11.0)
    for k, c in enumerate(CORNERS):
        ax = axes[k // 2, k % 2]
        ax.plot(t, h[f"travel_{c}"] * 1e3, color=_COLOURS[c], lw=1.1, label="travel")
        ax.axhline(rv.bump_clearance[k] * 1e3, color="k", ls="--", lw=0.9, label="bumper engages")
        ax.axhline(-rv.rebound_clearance[k] * 1e3, color="0.4", ls=":", lw=1.1, label="rebound stop engages")
        ax.set_title(c, fontsize=9)
        ax.set_ylabel("travel (mm, compression +)")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Suspension travel from the static position\n{_title(ride)}", fontsize=10)
    # one legend below the axes: inside them it covered the travel peaks
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    return _save(fig, path, rect=(0.0, 0.05, 1.0, 1.0))


def forces_figure(ride: RideRun, path: Path) -> Path:
    """Spring, damper, bumper, rebound-stop and tyre forces per corner; lift-off shaded."""
    h = ride.history
    t = h.t
    fig, axes = _figure(2, 2, height=2.9, width=11.0)
    series = (("spring_force", "spring", "tab:blue"), ("damper_force", "damper", "tab:orange"),
              ("bumper_force", "bumper", "tab:red"), ("rebound_force", "rebound stop", "tab:brown"),
              ("tyre_force", "tyre", "k"))
    for k, c in enumerate(CORNERS):
        ax = axes[k // 2, k % 2]
        for name, label, colour in series:
            ax.plot(t, h[f"{name}_{c}"] * 1e-3, color=colour, lw=1.0, label=label)
        spans = _intervals(h[f"liftoff_{c}"] > 0, t)
        for i, (a, b) in enumerate(spans):
            ax.axvspan(a, b, color="gold", alpha=0.45, lw=0, label="tyre lift-off" if i == 0 else None)
        ax.set_title(c + (f" - lift-off {sum(b - a for a, b in spans):.3f} s" if spans else ""), fontsize=9)
        ax.set_ylabel("force on the body / wheel (kN)")
        ax.grid(alpha=0.3)
        if k == 0 or spans:
            ax.legend(loc="upper right", fontsize=7, ncol=2)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Corner forces (up +)\n{_title(ride)}", fontsize=10)
    return _save(fig, path)


def write_figures(ride: RideRun, out_dir) -> list[Path]:
    """Write every figure of :data:`FIGURES` into ``out_dir`` (an existing folder)."""
    out = Path(out_dir)
    makers = (road_figure, seat_figure, body_figure, travel_figure, forces_figure)
    return [make(ride, out / name) for make, name in zip(makers, FIGURES)]
