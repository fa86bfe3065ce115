"""``rh-exudyn handling``: analytic handling metrics of a vehicle, per ballast."""

from __future__ import annotations

from pathlib import Path

from rh_exudyn.metrics.handling import BUDGET_TERMS, HandlingMetrics, handling_metrics
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.units import DEG, G
from rh_exudyn.cli._common import atomic_output_dir, dumps


def register(subparsers) -> None:
    """Add the ``handling`` command to the top-level sub-parsers."""
    parser = subparsers.add_parser(
        "handling",
        help="analytic handling metrics (roll and understeer gradients, steering sensitivity, "
             "frequency responses) per ballast",
        description=(
            "Compute the handling metrics of the paper's section 2.2 for a vehicle file: roll "
            "gradient (eq. 4), understeer gradient and its budget (eqs. 5-7), steering sensitivity "
            "(eq. 8), lateral-acceleration bandwidth and null-gain frequency (eq. 9) and roll "
            "peak/steady-state ratio (eq. 10), with the resolved inputs they used.  All ballasts "
            "of the vehicle unless --ballast is given.  See docs/handling.md."
        ),
    )
    parser.add_argument("vehicle", metavar="VEHICLE", help="vehicle file (schema rh-exudyn/vehicle)")
    parser.add_argument("--ballast", metavar="NAME", help="one ballast condition (default: all)")
    parser.add_argument("--json", action="store_true",
                        help="print JSON: the flat record with --ballast, else {'by_ballast': {name: record}}")
    parser.add_argument("--plot", metavar="DIR",
                        help="write PNG gain plots (lateral acceleration, roll) per ballast into DIR")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    vehicle = load_vehicle(args.vehicle)
    names = [vehicle.ballast(args.ballast).name] if args.ballast else list(vehicle.ballasts)
    results = {name: handling_metrics(vehicle, name) for name in names}
    if args.plot:
        write_plots(results, args.plot, vehicle.name)
    if args.json:
        if args.ballast:
            print(dumps(results[args.ballast].to_dict()))
        else:
            print(dumps({"by_ballast": {n: m.to_dict() for n, m in results.items()}}))
    else:
        print(format_table(results, vehicle.name))
    return 0


_ROWS = (
    # (label, key of to_dict(), unit, scale, format)
    ("roll gradient, eq. 4", "roll_gradient_deg_per_g", "deg/g", 1.0, ".3f"),
    ("roll gradient with gravity moment", "roll_gradient_gravity_deg_per_g", "deg/g", 1.0, ".3f"),
    ("understeer gradient, eqs. 5-7", "understeer_gradient_deg_per_g", "deg/g", 1.0, ".3f"),
    ("steering sensitivity, constant radius (eq. 8)", "steering_sensitivity_g_per_100deg", "g/100 deg SWA", 1.0,
     ".3f"),
    ("steering sensitivity, constant speed", "steering_sensitivity_constant_speed_g_per_100deg",
     "g/100 deg SWA", 1.0, ".3f"),
    ("lateral accel. bandwidth -3 dB, eq. 9", "lateral_accel_bandwidth_hz", "Hz", 1.0, ".3f"),
    ("null-gain frequency, eq. 9", "null_gain_frequency_hz", "Hz", 1.0, ".3f"),
    ("roll peak / steady-state ratio, eq. 10", "roll_peak_ratio", "-", 1.0, ".3f"),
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
    lines = [f"vehicle {vehicle_name}: handling metrics (docs/handling.md)"]
    for k, (lab, unit, vals) in enumerate(rows):
        if k == 0:
            cells = [f"{n:>{wv[i]}}" for i, n in enumerate(names)]
        else:
            cells = [f"{v:>{wv[i]}}" for i, v in enumerate(vals)]
        lines.append(f"{lab:<{w0}}  {'  '.join(cells)}  {unit:<{w1}}".rstrip())
    return "\n".join(lines)


def write_plots(results: dict[str, HandlingMetrics], out_dir, vehicle_name: str) -> list[Path]:
    """Write ``lateral_accel_<ballast>.png`` (normalised a_y/delta gain of eq. 9 and of
    the bicycle model, bandwidth and null gain marked; like the paper's figure 6) and
    ``roll_<ballast>.png`` (roll gradient over frequency, peak and steady state marked;
    figure 7) into ``out_dir``.  matplotlib is imported here, with the Agg canvas only."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    written = []
    with atomic_output_dir(out_dir) as tmp:
        for name, m in results.items():
            fig = Figure(figsize=(7.0, 4.5))
            FigureCanvasAgg(fig)
            ax = fig.add_subplot(1, 1, 1)
            la, lb = m.lateral_accel, m.lateral_accel_bicycle
            ax.plot(la.frequency_hz, la.normalised_gain, label="eq. (9)")
            ax.plot(lb.frequency_hz, lb.normalised_gain, "--", label="linear bicycle model")
            ax.axhline(10 ** (-3 / 20), color="0.5", lw=0.8, ls=":", label="-3 dB")
            if m.lateral_accel_bandwidth_hz == m.lateral_accel_bandwidth_hz:
                ax.axvline(m.lateral_accel_bandwidth_hz, color="C2", lw=1.0,
                           label=f"bandwidth {m.lateral_accel_bandwidth_hz:.2f} Hz")
            ax.axvline(m.null_gain_frequency_hz, color="C3", lw=1.0,
                       label=f"null gain {m.null_gain_frequency_hz:.2f} Hz")
            ax.set_xscale("log")
            ax.set_xlim(0.05, 10.0)
            ax.set_ylim(0.0, max(1.2, float(lb.normalised_gain.max()) * 1.05))
            ax.set_xlabel("steering frequency (Hz)")
            ax.set_ylabel("a_y / delta, normalised to 0 Hz (-)")
            ax.set_title(f"{vehicle_name}, {name}: lateral acceleration response, "
                         f"{m.inputs.test_speed * 3.6:.0f} km/h")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
            path = Path(tmp) / f"lateral_accel_{name}.png"
            fig.savefig(path, dpi=120)
            written.append(Path(out_dir) / path.name)

            fig = Figure(figsize=(7.0, 4.5))
            FigureCanvasAgg(fig)
            ax = fig.add_subplot(1, 1, 1)
            r = m.roll
            gain = r.gain * G / DEG  # deg/g
            ss = abs(r.steady_state) * G / DEG
            ax.plot(r.frequency_hz, gain, label="eq. (10)")
            ax.axhline(ss, color="0.5", lw=0.8, ls=":", label=f"steady state {ss:.2f} deg/g")
            if m.roll_peak_frequency_hz > 0:
                ax.plot([m.roll_peak_frequency_hz], [ss * m.roll_peak_ratio], "o", color="C3",
                        label=f"peak x{m.roll_peak_ratio:.2f} at {m.roll_peak_frequency_hz:.2f} Hz")
            ax.set_xscale("log")
            ax.set_xlim(0.05, 10.0)
            ax.set_xlabel("steering frequency (Hz)")
            ax.set_ylabel("roll gradient (deg/g)")
            ax.set_title(f"{vehicle_name}, {name}: roll response")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
            path = Path(tmp) / f"roll_{name}.png"
            fig.savefig(path, dpi=120)
            written.append(Path(out_dir) / path.name)
    return written
