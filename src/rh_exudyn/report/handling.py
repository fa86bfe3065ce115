"""Handling reports: the analytic metrics table and gain plots, the simulated-vs-analytic
record of the virtual tests (table, CSV files, plots) and the correlation study's report
(``correlation.md``, ``correlation.csv``, scatter plots).

Every writer writes into a folder the caller has created (the command line makes it
atomic).  matplotlib is imported lazily with the Agg canvas only.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from rh_exudyn.metrics.handling import HandlingMetrics
from rh_exudyn.metrics.understeer import BUDGET_TERMS
from rh_exudyn.units import DEG, G
from rh_exudyn.files.inputfile import child_path

_ROWS = (
    # (label, key of to_dict(), unit, scale, format)
    ("roll gradient (selected form)", "roll_gradient_deg_per_g", "deg/g", 1.0, ".3f"),
    ("roll gradient with gravity moment", "roll_gradient_gravity_deg_per_g", "deg/g", 1.0, ".3f"),
    ("understeer gradient, eqs. 5-7", "understeer_gradient_deg_per_g", "deg/g", 1.0, ".3f"),
    ("steering sensitivity, constant radius (eq. 8, pole at K = 0)", "steering_sensitivity_g_per_100deg",
     "g/100 deg SWA", 1.0, ".3f"),
    ("steering sensitivity, constant speed (bundled targets score it)",
     "steering_sensitivity_constant_speed_g_per_100deg",
     "g/100 deg SWA", 1.0, ".3f"),
    ("lateral accel. bandwidth -3 dB (selected form)", "lateral_accel_bandwidth_hz", "Hz", 1.0, ".3f"),
    ("null-gain frequency (selected form)", "null_gain_frequency_hz", "Hz", 1.0, ".3f"),
    ("roll peak / steady-state ratio, eq. 10", "roll_peak_ratio", "-", 1.0, ".3f"),
    ("yaw-rate response time (step, 90 %)", "yaw_rate_response_time_s", "s", 1.0, ".3f"),
    ("yaw-rate peak response time (step)", "yaw_rate_peak_response_time_s", "s", 1.0, ".3f"),
    ("yaw-rate overshoot (step)", "yaw_rate_overshoot_percent", "%", 1.0, ".1f"),
    ("lateral accel. response time (step, 90 %)", "lateral_accel_response_time_s", "s", 1.0, ".3f"),
    ("yaw-rate gain at 1 Hz / 0 Hz", "yaw_rate_gain_1hz", "-", 1.0, ".3f"),
    ("yaw-rate phase at 1 Hz", "yaw_rate_phase_1hz_deg", "deg", 1.0, ".1f"),
    ("lateral accel. phase at 1 Hz", "lateral_accel_phase_1hz_deg", "deg", 1.0, ".1f"),
    ("yaw-rate bandwidth -3 dB", "yaw_rate_bandwidth_hz", "Hz", 1.0, ".3f"),
)

_INPUTS = (
    ("sprung mass M (eqs. 4, 10)", "sprung_mass", "kg", 1.0, ".1f"),
    ("total mass (eqs. 5, 9)", "total_mass", "kg", 1.0, ".1f"),
    ("roll axis height at the sprung CG", "roll_axis_height_at_cg", "mm", 1e3, ".1f"),
    ("roll arm H_r", "roll_arm", "mm", 1e3, ".1f"),
    ("roll stiffness front", "roll_stiffness_front", "N m/deg", DEG, ".1f"),
    ("roll stiffness rear", "roll_stiffness_rear", "N m/deg", DEG, ".1f"),
    ("roll damping C_T", "roll_damping", "N m s/rad", 1.0, ".1f"),
    ("roll inertia about the roll axis", "roll_inertia_about_roll_axis", "kg m^2", 1.0, ".1f"),
    ("yaw inertia J_z (total vehicle)", "yaw_inertia", "kg m^2", 1.0, ".1f"),
    ("total CG to front axle a", "cg_to_front_axle", "m", 1.0, ".4f"),
    ("wheelbase L", "wheelbase", "m", 1.0, ".4f"),
    ("cornering stiffness front C'_f (per tyre)", "cornering_stiffness_front", "N/deg", DEG,
     ".1f"),
    ("cornering stiffness rear C'_r (per tyre)", "cornering_stiffness_rear", "N/deg", DEG,
     ".1f"),
    ("steering ratio", "steering_ratio", "-", 1.0, ".2f"),
    ("test speed", "test_speed", "km/h", 3.6, ".1f"),
)


def format_table(results: dict[str, HandlingMetrics], vehicle_name: str) -> str:
    """Readable table with one column per ballast and units."""
    names = list(results)
    records = {n: m.to_dict() for n, m in results.items()}
    rows = [("metric", "unit", names)]

    def add(label, key, unit, scale, fmt, sub=None):
        vals = []
        for n in names:
            v = records[n][key] if sub is None else records[n][key][sub]
            vals.append("n/a" if v is None or v != v else format(v * scale, fmt))
        rows.append((label, unit, vals))

    for r in _ROWS:
        add(*r)
    rows.append(("understeer budget", "", [""] * len(names)))
    for term in BUDGET_TERMS:
        add(f"  {term}", "understeer_budget", "deg/g", 1.0, ".3f", sub=term)
    rows.append(("inputs", "", [""] * len(names)))
    for r in _INPUTS:
        label, key, unit, scale, fmt = r
        add(f"  {label}", key, unit, scale, fmt)
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    wv = [max(len(n), *(len(r[2][i]) for r in rows[1:])) for i, n in enumerate(names)]
    first = next(iter(records.values()))
    lines = [f"vehicle {vehicle_name}: handling metrics (docs/handling.md); forms: roll gradient "
             f"{first['roll_gradient_model']}, frequency response {first['frequency_response_model']}, transient "
             f"(step steer, yaw rate) {first.get('transient_model', '')}"]
    for k, (lab, unit, vals) in enumerate(rows):
        if k == 0:
            cells = [f"{n:>{wv[i]}}" for i, n in enumerate(names)]
        else:
            cells = [f"{v:>{wv[i]}}" for i, v in enumerate(vals)]
        lines.append(f"{lab:<{w0}}  {'  '.join(cells)}  {unit:<{w1}}".rstrip())
    for n in names:
        for key, why in records[n].get("notes", {}).items():
            lines.append(f"{n}: {key}: n/a: {why}")
    return "\n".join(lines)


def format_warnings(warnings_by_ballast: dict[str, list]) -> str:
    """The plausibility warnings, one line each (``""`` when there is none)."""
    lines = [f"warning ({b}): {w['sentence']}" for b, ws in warnings_by_ballast.items() for w in ws]
    return "\n".join(lines)


#: ticks of the frequency axes (Hz): labelled plainly so that they never overlap
_FREQ_TICKS = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0)


def _frequency_axis(ax, lo: float, hi: float, label: bool = True) -> None:
    """Log frequency axis from ``lo`` to ``hi`` Hz with plain, non-overlapping labels."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    ticks = [t for t in _FREQ_TICKS if lo <= t <= hi]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    if label:
        ax.set_xlabel("steering frequency (Hz)")


def _roll_panel(ax, m: HandlingMetrics, extra=None) -> None:
    """Roll gradient over frequency of the model the table's peak ratio comes from, its
    steady state and its peak (the marker sits on the curve); ``extra``: (f, deg/g, label)."""
    r = m.roll
    gain = r.gain * G / DEG  # deg/g
    ss = abs(r.steady_state) * G / DEG
    form = "eq. (10) with gravity's moment" if m.roll_gradient_model == "compliant" else "eq. (10)"
    ax.plot(r.frequency_hz, gain, label=f"analytic, {form}")
    if extra is not None:
        ax.plot(extra[0], extra[1], ".", ms=3, color="C1", label=extra[2])
    ax.axhline(ss, color="0.5", lw=0.8, ls=":", label=f"steady state {ss:.2f} deg/g")
    ratio = m.roll_peak_ratio
    if m.roll_peak_frequency_hz > 0 and math.isfinite(ratio):
        ax.plot([m.roll_peak_frequency_hz], [ss * ratio], "o", color="C3",
                label=f"peak x{ratio:.2f} at {m.roll_peak_frequency_hz:.2f} Hz")
    ax.set_ylabel("roll / a_y (deg/g)")
    ax.legend(fontsize=7)


def _step_panels(ax1, ax2, curves) -> None:
    """Normalised yaw rate and a_y of step steers: ``curves`` is a list of (history, label,
    style); each normalised by its own last-second mean, time from the steering's 50 %."""
    for h, label, style, t50 in curves:
        t = np.asarray(h["t"]) - t50
        last = t >= t[-1] - 1.0
        for ax, key in ((ax1, "yaw_rate"), (ax2, "a_y")):
            y = np.asarray(h[key])
            ss = float(np.mean(y[last]))
            if ss:
                ax.plot(t, y / ss, style, label=label)
    for ax, what in ((ax1, "yaw rate"), (ax2, "lateral acceleration")):
        ax.axhline(0.9, color="0.5", lw=0.8, ls=":", label="90 %")
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xlim(-0.3, 2.0)
        ax.set_xlabel("time from 50 % steering input (s)")
        ax.set_ylabel(f"{what} / steady state (-)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)


def write_plots(results: dict[str, HandlingMetrics], out_dir, vehicle_name: str) -> list[Path]:
    """Write into the existing folder ``out_dir`` (the caller makes it atomic), per ballast:

    * ``lateral_accel_<ballast>.png``: normalised a_y/delta gain of eq. (9), the bicycle
      and the yaw-roll models (bandwidth and null gain marked; the paper's figure 6) with
      their phases beside, and the transient model's yaw-rate gain and phase below;
    * ``roll_<ballast>.png``: roll gradient over frequency of the selected form, peak and
      steady state marked (figure 7);
    * ``step_steer_<ballast>.png``: the transient model's step-steer yaw rate and a_y.

    matplotlib is imported here, with the Agg canvas only."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    written = []
    tmp = Path(out_dir)
    for name, m in results.items():
        fig = Figure(figsize=(11.0, 8.0))
        FigureCanvasAgg(fig)
        (ax, axp), (ay_, ayp) = fig.subplots(2, 2)
        la, lb = m.lateral_accel, m.lateral_accel_bicycle
        curves = [(la, "-", "eq. (9)"), (lb, "--", "linear bicycle model")]
        if m.lateral_accel_yaw_roll is not None:
            curves.append((m.lateral_accel_yaw_roll, "-.", "yaw-roll model"))
        for resp, style, label in curves:
            ax.plot(resp.frequency_hz, resp.normalised_gain, style, label=label)
            axp.plot(resp.frequency_hz, resp.phase_deg, style, label=label)
        ax.axhline(10 ** (-3 / 20), color="0.5", lw=0.8, ls=":", label="-3 dB")
        if m.lateral_accel_bandwidth_hz == m.lateral_accel_bandwidth_hz:
            ax.axvline(m.lateral_accel_bandwidth_hz, color="C2", lw=1.0,
                       label=f"bandwidth {m.lateral_accel_bandwidth_hz:.2f} Hz")
        if m.null_gain_frequency_hz == m.null_gain_frequency_hz:
            ax.axvline(m.null_gain_frequency_hz, color="C3", lw=1.0,
                       label=f"null gain {m.null_gain_frequency_hz:.2f} Hz")
        ax.set_ylim(0.0, max(1.2, float(lb.normalised_gain.max()) * 1.05))
        ax.set_ylabel("a_y / delta, normalised to 0 Hz (-)")
        axp.set_ylabel("a_y / delta phase (deg)")
        for a_ in (ax, axp):
            _frequency_axis(a_, 0.05, 10.0, label=False)
            a_.legend(fontsize=7)
        if m.yaw_rate_response is not None:
            yr = m.yaw_rate_response
            ay_.plot(yr.frequency_hz, yr.normalised_gain, label=f"{m.transient_model} model")
            ay_.axhline(10 ** (-3 / 20), color="0.5", lw=0.8, ls=":", label="-3 dB")
            bw = m.transient.get("yaw_rate_bandwidth_hz", math.nan)
            if bw == bw:
                ay_.axvline(bw, color="C2", lw=1.0, label=f"yaw-rate bandwidth {bw:.2f} Hz")
            ayp.plot(yr.frequency_hz, yr.phase_deg, label=f"{m.transient_model} model")
            ph = m.transient.get("yaw_rate_phase_1hz_deg", math.nan)
            if ph == ph:
                ayp.plot([1.0], [ph], "o", color="C3", label=f"{ph:.1f} deg at 1 Hz")
        ay_.set_ylabel("yaw rate / delta, normalised (-)")
        ayp.set_ylabel("yaw rate / delta phase (deg)")
        for a_ in (ay_, ayp):
            _frequency_axis(a_, 0.05, 10.0)
            a_.legend(fontsize=7)
        fig.suptitle(f"{vehicle_name}, {name}: lateral acceleration and yaw-rate response, "
                     f"{m.inputs.test_speed * 3.6:.0f} km/h")
        fig.tight_layout()
        path = child_path(Path(tmp), f"lateral_accel_{name}.png", what="ballast name")
        fig.savefig(path, dpi=110)
        written.append(path)

        fig = Figure(figsize=(7.0, 4.5))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        _roll_panel(ax, m)
        _frequency_axis(ax, 0.05, 10.0)
        ax.set_title(f"{vehicle_name}, {name}: roll response")
        fig.tight_layout()
        path = child_path(Path(tmp), f"roll_{name}.png", what="ballast name")
        fig.savefig(path, dpi=120)
        written.append(path)

        if m.step_history is not None:
            from rh_exudyn.metrics.linear_response import ANALYTIC_STEP

            fig = Figure(figsize=(10.0, 4.0))
            FigureCanvasAgg(fig)
            ax1, ax2 = fig.subplots(1, 2)
            _step_panels(ax1, ax2, [(m.step_history, f"{m.transient_model} model", "-",
                                     ANALYTIC_STEP.settle + 0.5 * ANALYTIC_STEP.rise)])
            fig.suptitle(f"{vehicle_name}, {name}: step steer (ISO 7401), {m.inputs.test_speed * 3.6:.0f} km/h")
            fig.tight_layout()
            path = child_path(Path(tmp), f"step_steer_{name}.png", what="ballast name")
            fig.savefig(path, dpi=110)
            written.append(path)
    return written


# --------------------------------------------------------------------------------------
# simulated against analytic (``rh-exudyn handling --simulate``)
# --------------------------------------------------------------------------------------
#: (label, key, unit, format) of the compared metrics
SIMULATED_ROWS = (
    ("roll gradient", "roll_gradient_deg_per_g", "deg/g", ".3f"),
    ("understeer gradient", "understeer_gradient_deg_per_g", "deg/g", ".3f"),
    ("steering sensitivity, constant radius", "steering_sensitivity_g_per_100deg", "g/100 deg", ".3f"),
    ("steering sensitivity, constant speed", "steering_sensitivity_constant_speed_g_per_100deg", "g/100 deg",
     ".3f"),
    ("lateral accel. bandwidth -3 dB", "lateral_accel_bandwidth_hz", "Hz", ".3f"),
    ("null-gain frequency", "null_gain_frequency_hz", "Hz", ".3f"),
    ("roll peak / steady-state ratio", "roll_peak_ratio", "-", ".3f"),
    ("yaw-rate response time (step, 90 %)", "yaw_rate_response_time_s", "s", ".3f"),
    ("yaw-rate peak response time (step)", "yaw_rate_peak_response_time_s", "s", ".3f"),
    ("yaw-rate overshoot (step)", "yaw_rate_overshoot_percent", "%", ".1f"),
    ("lateral accel. response time (step)", "lateral_accel_response_time_s", "s", ".3f"),
    ("yaw-rate gain at 1 Hz / 0 Hz", "yaw_rate_gain_1hz", "-", ".3f"),
    ("yaw-rate phase at 1 Hz", "yaw_rate_phase_1hz_deg", "deg", ".1f"),
    ("lateral accel. phase at 1 Hz", "lateral_accel_phase_1hz_deg", "deg", ".1f"),
    ("yaw-rate bandwidth -3 dB", "yaw_rate_bandwidth_hz", "Hz", ".3f"),
)


def _fmt(v, fmt: str) -> str:
    return "n/a" if v is None or not isinstance(v, (int, float)) or not math.isfinite(v) else format(v, fmt)


def _percent(level) -> str:
    """A correlation level as a percentage; ``n/a`` (no number, no %) when undefined."""
    text = _fmt(None if level is None else 100.0 * level, ".1f")
    return text if text == "n/a" else f"{text}%"


def format_simulated(records: dict[str, dict], vehicle_name: str) -> str:
    """Table of simulated, analytic and correlation level (eq. 11) per ballast."""
    lines = [f"vehicle {vehicle_name}: handling metrics, multibody virtual tests against the analytic models "
             f"(docs/handling.md)"]
    for name, rec in records.items():
        s = rec["solver"]
        lines.append("")
        lines.append(f"ballast {name}: {rec['test_speed'] * 3.6:.0f} km/h; {s['integrator']} at "
                     f"{s['time_step'] * 1e3:g} ms; analytic forms: roll gradient "
                     f"{rec['analytic_models']['roll_gradient_model']}, frequency response "
                     f"{rec['analytic_models']['frequency_response_model']}, transient "
                     f"{rec.get('transient_model', '')}; simulation "
                     f"{sum(rec['wall_time'].values()):.1f} s")
        w = max(len(r[0]) for r in SIMULATED_ROWS)
        lines.append(f"{'metric':<{w}}  {'simulated':>9}  {'analytic':>9}  {'level':>6}  unit")
        for label, key, unit, fmt in SIMULATED_ROWS:
            lv = rec["correlation_level"][key]
            lines.append(f"{label:<{w}}  {_fmt(rec['simulated'][key], fmt):>9}  {_fmt(rec['analytic'][key], fmt):>9}"
                         f"  {_percent(lv):>6}  {unit}")
        for key, why in rec.get("simulated_notes", {}).items():
            lines.append(f"  simulated {key}: n/a: {why}")
        for key, why in rec.get("analytic_notes", {}).items():
            lines.append(f"  analytic {key}: n/a: {why}")
        for w in rec.get("warnings", []):
            lines.append(f"  warning: {w['sentence']}")
        if "constant_radius" in rec:
            lines += format_constant_radius(rec)
    return "\n".join(lines)


def format_constant_radius(rec: dict) -> list[str]:
    """Lines of the constant-radius run of one ballast's record: its metrics beside the
    constant-speed ramp's, and their agreement (eq. 11)."""
    ct = rec["constant_radius_test"]
    d = ct["driver"]
    lo, hi = ct["speed_range"]
    out = ["", f"ISO 4138 constant radius {ct['radius']:g} m: speed ramp {ct['acceleration']:g} m/s^2, "
               f"{lo * 3.6:.0f}-{hi * 3.6:.0f} km/h over the fit range; driver path loop "
               f"{d['path_frequency_rad_per_s']:g} rad/s (damping {d['path_damping_ratio']:g}), yaw-rate loop "
               f"{d['yaw_rate_gain_per_s']:g} 1/s; radial error within {ct['max_radius_error']:.3f} m"]
    w = max(len(r[0]) for r in SIMULATED_ROWS[:4])
    out.append(f"{'metric':<{w}}  {'const. R':>9}  {'const. V':>9}  {'agree':>6}  unit")
    for label, key, unit, fmt in SIMULATED_ROWS[:4]:
        lv = rec["constant_radius_agreement"][key]
        note = " (at the test speed)" if key == "steering_sensitivity_constant_speed_g_per_100deg" else ""
        out.append(f"{label:<{w}}  {_fmt(rec['constant_radius'][key], fmt):>9}  {_fmt(rec['simulated'][key], fmt):>9}"
                   f"  {_fmt(None if lv is None else 100.0 * lv, '.1f'):>5}%  {unit}{note}")
    return out


def write_columns(path, columns: dict[str, np.ndarray]) -> None:
    """CSV with a header row (SI, full precision) from equal-length columns."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")


def write_simulated_plots(sim_by_ballast: dict, analytic_by_ballast: dict, out_dir, vehicle_name: str) -> list[Path]:
    """Into the existing folder ``out_dir``, per ballast: ``steady_state_<ballast>.png``
    (steering-wheel angle and roll against a_y), ``frequency_response_<ballast>.png``
    (the sweep's a_y and yaw-rate gains with their phases beside, against the analytic
    responses; the roll response of the table's form with its peak; coherence),
    ``step_steer_<ballast>.png`` (simulated and analytic step steer) and, after a
    constant-radius run, ``constant_radius_<ballast>.png``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    written = []
    for name, sim in sim_by_ballast.items():
        an = analytic_by_ballast[name]
        h = sim.ramp
        fig = Figure(figsize=(10.0, 4.0))
        FigureCanvasAgg(fig)
        ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
        moving = np.asarray(h["steering_wheel_angle"]) > 0
        ay_g = np.asarray(h["a_y"])[moving] / G
        ax1.plot(ay_g, np.asarray(h["steering_wheel_angle"])[moving] / DEG, label="simulated ramp")
        lo, hi = sim.steady.fit_range
        ax1.axvspan(lo / G, hi / G, color="0.9", label="fit range")
        ax1.set_xlabel("a_y (g)")
        ax1.set_ylabel("steering-wheel angle (deg)")
        ax1.grid(True, alpha=0.3)
        ax1.legend(fontsize=8)
        ax2.plot(ay_g, np.asarray(h["roll"])[moving] / DEG, label="simulated")
        grid = np.linspace(0.0, float(ay_g.max()), 20)
        if math.isfinite(an.roll_gradient_deg_per_g):
            ax2.plot(grid, an.roll_gradient_deg_per_g * grid, "--", label=f"analytic ({an.roll_gradient_model})")
        ax2.set_xlabel("a_y (g)")
        ax2.set_ylabel("roll (deg, left side up)")
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize=8)
        fig.suptitle(f"{vehicle_name}, {name}: ISO 4138 constant-speed ramp")
        fig.tight_layout()
        path = child_path(Path(out_dir), f"steady_state_{name}.png", what="ballast name")
        fig.savefig(path, dpi=110)
        written.append(path)

        if sim.constant_radius is not None:
            written.append(_constant_radius_plot(sim, name, out_dir, vehicle_name))

        r = sim.response
        g0 = sim.metrics.get("steady_gain") or 1.0 / sim.steady.steer_gradient  # the sweep's own
        f_lo, f_hi = 0.1, 4.0
        fig = Figure(figsize=(11.0, 11.0))
        FigureCanvasAgg(fig)
        (ag, ap), (yg, yp), (rg, co) = fig.subplots(3, 2)
        ag.plot(r.f, r.gain / g0, label="simulated sweep")
        ap.plot(r.f, r.phase_deg, label="simulated sweep")
        curves = [(an.lateral_accel_bicycle, "--", "bicycle model"), (an.lateral_accel, ":", "eq. (9)")]
        if an.lateral_accel_yaw_roll is not None:
            curves.append((an.lateral_accel_yaw_roll, "-.", "yaw-roll model"))
        for resp, style, label in curves:
            ag.plot(resp.frequency_hz, resp.normalised_gain, style, label=label)
            ap.plot(resp.frequency_hz, resp.phase_deg, style, label=label)
        ag.axhline(10 ** (-3 / 20), color="0.5", lw=0.8, ls=":", label="-3 dB")
        ag.set_ylabel("a_y / delta_sw, normalised (-)")
        ap.set_ylabel("a_y / delta_sw phase (deg)")
        yr_sim = r.yaw_rate_response
        if yr_sim is not None:
            y0 = yr_sim.steady_state if math.isfinite(yr_sim.steady_state) else float(yr_sim.gain[0])
            yg.plot(yr_sim.frequency_hz, yr_sim.gain / y0, label="simulated sweep")
            yp.plot(yr_sim.frequency_hz, yr_sim.phase_deg, label="simulated sweep")
        if an.yaw_rate_response is not None:
            yr = an.yaw_rate_response
            yg.plot(yr.frequency_hz, yr.normalised_gain, "-.", label=f"{an.transient_model} model")
            yp.plot(yr.frequency_hz, yr.phase_deg, "-.", label=f"{an.transient_model} model")
        yg.axhline(10 ** (-3 / 20), color="0.5", lw=0.8, ls=":", label="-3 dB")
        yg.set_ylabel("yaw rate / delta_sw, normalised (-)")
        yp.set_ylabel("yaw rate / delta_sw phase (deg)")
        r0 = abs(sim.steady.roll_gradient) or float(r.roll_gain[0])
        _roll_panel(rg, an, extra=(r.f, r.roll_gain / r0 * abs(an.roll.steady_state) * G / DEG,
                                   "simulated |roll/a_y|, scaled to the analytic steady state"))
        co.plot(r.f, r.coherence)
        co.set_ylim(0.0, 1.05)
        co.set_ylabel("coherence a_y / delta_sw")
        for a_ in (ag, ap, yg, yp, rg, co):
            _frequency_axis(a_, f_lo, f_hi, label=a_ in (rg, co))
            if a_ is not co and a_ is not rg:
                a_.legend(fontsize=7)
        fig.suptitle(f"{vehicle_name}, {name}: ISO 7401 sweep, {an.inputs.test_speed * 3.6:.0f} km/h")
        fig.tight_layout()
        path = child_path(Path(out_dir), f"frequency_response_{name}.png", what="ballast name")
        fig.savefig(path, dpi=100)
        written.append(path)

        if sim.step is not None:
            from rh_exudyn.metrics.linear_response import ANALYTIC_STEP

            fig = Figure(figsize=(10.0, 4.0))
            FigureCanvasAgg(fig)
            ax1, ax2 = fig.subplots(1, 2)
            st = sim.step_test
            curves = [(sim.step, "simulated", "-", st.settle + 0.5 * st.rise)]
            if an.step_history is not None:
                curves.append((an.step_history, f"analytic ({an.transient_model} model)", "--",
                               ANALYTIC_STEP.settle + 0.5 * ANALYTIC_STEP.rise))
            _step_panels(ax1, ax2, curves)
            fig.suptitle(f"{vehicle_name}, {name}: ISO 7401 step steer, {an.inputs.test_speed * 3.6:.0f} km/h")
            fig.tight_layout()
            path = child_path(Path(out_dir), f"step_steer_{name}.png", what="ballast name")
            fig.savefig(path, dpi=110)
            written.append(path)
    return written


def _constant_radius_plot(sim, name: str, out_dir, vehicle_name: str) -> Path:
    """``constant_radius_<ballast>.png``: road-wheel angle (steering wheel / ratio) and
    radial path error against a_y."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    cr = sim.constant_radius
    h = cr.history
    ratio = cr.fit.steering_ratio
    run = np.asarray(h["t"]) >= cr.test.settle
    ay_g = np.asarray(h["a_y"])[run] / G
    fig = Figure(figsize=(9.0, 4.0))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    ax1.plot(ay_g, np.asarray(h["steering_wheel_angle"])[run] / ratio / DEG,
             label=f"constant radius {cr.test.radius:g} m")
    lo, hi = cr.fit.fit_range
    ax1.axvspan(lo / G, hi / G, color="0.9", label="fit range")
    ax1.set_xlabel("a_y (g)")
    ax1.set_ylabel("steering-wheel angle / ratio (deg)")
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    ax2.plot(ay_g, np.asarray(h["path_radius_error"])[run] * 1e3)
    ax2.set_xlabel("a_y (g)")
    ax2.set_ylabel("radial path error (mm, + outside)")
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"{vehicle_name}, {name}: ISO 4138 constant radius, K = "
                 f"{cr.metrics['understeer_gradient_deg_per_g']:.2f} deg/g")
    fig.tight_layout()
    path = child_path(Path(out_dir), f"constant_radius_{name}.png", what="ballast name")
    fig.savefig(path, dpi=110)
    return path


# --------------------------------------------------------------------------------------
# the correlation study (``rh-exudyn correlate``)
# --------------------------------------------------------------------------------------
def correlation_columns(rows: list[dict], factor_names, metrics, alternatives) -> list[str]:
    """Header of correlation.csv."""
    cols = ["point", "kind", "ballast"] + [f"coded_{n}" for n in factor_names]
    for k in metrics:
        cols += [f"analytic_{k}", f"simulated_{k}", f"correlation_{k}"]
    cols += [f"analytic_{a}" for alts in alternatives.values() for a in alts]
    return cols + ["status", "error", "wall_time"]


def write_correlation_csv(path, rows: list[dict], factor_names, metrics, alternatives) -> None:
    """One row per point and ballast (NaN for a failed run's values)."""
    from rh_exudyn.metrics.scoring import correlation_level

    cols = correlation_columns(rows, factor_names, metrics, alternatives)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            out = [r["point"], r["kind"], r["ballast"]] + [f"{c:.6g}" for c in r["coded"]]
            ok = r["status"] == "ok"
            for k in metrics:
                a = r["analytic"][k] if ok else math.nan
                s = r["simulated"][k] if ok else math.nan
                a = math.nan if a is None else a
                s = math.nan if s is None else s
                lv = correlation_level(s, a) if ok and math.isfinite(a) and math.isfinite(s) else math.nan
                out += [f"{a:.9g}", f"{s:.9g}", f"{lv:.6g}"]
            out += [f"{(r['variants'][a] if ok else math.nan):.9g}" for alts in alternatives.values() for a in alts]
            out += [r["status"], r["error"], f"{r['wall_time']:.3f}"]
            w.writerow(out)


def correlation_markdown(rows: list[dict], summary: dict, labels=SIMULATED_ROWS) -> str:
    """``correlation.md``: a Table 1 like the paper's at the baseline (analytic, simulated,
    correlation level per ballast), then the spread over every point."""
    lines = [f"# Analytic against multibody handling metrics: {summary['study']}", "",
             f"Points: baseline, {2 * len(summary['factors'])} axial, and Latin-hypercube points (seed "
             f"{summary['seed']}); {summary['points']} points x {len(summary['noise_levels'])} ballasts = "
             f"{summary['runs']} runs, {summary['failures']} failed.  Analytic forms: roll gradient "
             f"`{summary['roll_gradient_model']}`, frequency response `{summary['frequency_response_model']}`. "
             f"Simulation: generalized-alpha at {summary['solver']['time_step'] * 1e3:g} ms.", "",
             "## Table 1 at the baseline", ""]
    base = {r["ballast"]: r for r in rows if r["kind"] == "baseline"}
    head = "| metric | unit |" + "".join(f" analytic {b} | simulated {b} | level {b} |" for b in base)
    lines += [head, "|" + "---|" * (2 + 3 * len(base))]
    for label, key, unit, fmt in labels:
        cells = f"| {label} | {unit} |"
        for b, r in base.items():
            if r["status"] != "ok":
                cells += " failed | failed | - |"
                continue
            a, s = r["analytic"][key], r["simulated"][key]
            from rh_exudyn.metrics.scoring import correlation_level

            ok = all(isinstance(v, (int, float)) and math.isfinite(v) for v in (a, s))
            lv = f"{100 * correlation_level(s, a):.1f} %" if ok else "-"
            cells += f" {_fmt(a, fmt)} | {_fmt(s, fmt)} | {lv} |"
        lines.append(cells)
    lines += ["", "## Over every point and ballast", "",
              "| metric | mean level | min level | Pearson r | Spearman rho | mean error (analytic - simulated) |",
              "|---|---|---|---|---|---|"]
    for label, key, unit, fmt in labels:
        s = summary["metrics"][key]
        lines.append(f"| {label} | {_fmt(100 * s['mean_correlation'], '.1f')} % | "
                     f"{_fmt(100 * s['min_correlation'], '.1f')} % | {_fmt(s['pearson_r'], '.3f')} | "
                     f"{_fmt(s['spearman_rho'], '.3f')} | {_fmt(s['mean_error'], '.4f')} {unit} |")
    if summary.get("alternatives"):
        lines += ["", "## Analytic alternatives (same simulated reference)", "",
                  "| form | mean level | min level | Pearson r | Spearman rho |", "|---|---|---|---|---|"]
        for name, s in summary["alternatives"].items():
            lines.append(f"| `{name}` | {_fmt(100 * s['mean_correlation'], '.1f')} % | "
                         f"{_fmt(100 * s['min_correlation'], '.1f')} % | {_fmt(s['pearson_r'], '.3f')} | "
                         f"{_fmt(s['spearman_rho'], '.3f')} |")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        lines += ["", "## Failed runs", ""] + [f"- point {r['point']} ({r['kind']}), {r['ballast']}: {r['error']}"
                                               for r in failed]
    return "\n".join(lines) + "\n"


def write_scatter_plots(rows: list[dict], out_dir, labels=SIMULATED_ROWS) -> list[Path]:
    """``scatter_<metric>.png``: analytic against simulated, one colour per ballast, the
    1:1 line, into the existing folder ``out_dir``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    good = [r for r in rows if r["status"] == "ok"]
    ballasts = sorted({r["ballast"] for r in good})
    written = []
    for label, key, unit, _ in labels:
        fig = Figure(figsize=(5.0, 5.0))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        allv = []
        for i, b in enumerate(ballasts):
            pts = [(r["simulated"][key], r["analytic"][key]) for r in good if r["ballast"] == b]
            pts = [(s, a) for s, a in pts if s is not None and a is not None and math.isfinite(s) and math.isfinite(a)]
            if not pts:
                continue
            s, a = np.array(pts).T
            allv += list(s) + list(a)
            ax.plot(s, a, "o", ms=4, color=f"C{i}", label=b)
        if allv:
            lo, hi = min(allv), max(allv)
            pad = 0.05 * (hi - lo or 1.0)
            ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], "k--", lw=0.8, label="1:1")
        ax.set_xlabel(f"simulated ({unit})")
        ax.set_ylabel(f"analytic ({unit})")
        ax.set_title(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = Path(out_dir) / f"scatter_{key}.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    return written
