"""``rh-exudyn ride``: one vehicle over one road event, with time histories and a summary."""

from __future__ import annotations

import sys
import warnings

from rh_exudyn.metrics import ride as ride_features
from rh_exudyn.sim import simulation
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.files.scenario import at_speed
from rh_exudyn.sim.road import RoadWarning
from rh_exudyn.units import DEG
from rh_exudyn.cli._common import atomic_output_dir, dumps

_ENVELOPING = {"on": None, "off": "none", "tandem": "tandem", "moving_average": "moving_average", "none": "none"}


def register(sub) -> None:
    p = sub.add_parser("ride", help="run a vehicle over a ride scenario (or a measured road CSV / OpenCRG file)",
                       description="Run the 7-DOF Exudyn model of VEHICLE over SCENARIO (a scenario YAML) "
                                   "or over a measured road given with --road-csv or --road-crg and --speed.")
    p.add_argument("vehicle", metavar="VEHICLE", help="vehicle YAML file")
    p.add_argument("scenario", metavar="SCENARIO", nargs="?", help="scenario YAML file")
    p.add_argument("--ballast", default="kerb_2front", help="ballast condition (default: kerb_2front)")
    p.add_argument("--road-csv", metavar="FILE", help="measured road: CSV with columns x, z_left, z_right (m)")
    p.add_argument("--road-crg", metavar="FILE", help="OpenCRG road surface (.crg, text or binary); each wheel "
                                                      "runs on its own line at +-track/2")
    p.add_argument("--v-offset", type=float, metavar="M", default=0.0,
                   help="--road-crg: vehicle centre line across the surface, m (left positive; default 0)")
    p.add_argument("--u-start", type=float, metavar="M", help="--road-crg: start of the section driven, m")
    p.add_argument("--u-end", type=float, metavar="M", help="--road-crg: end of the section driven, m")
    p.add_argument("--repeat", type=int, metavar="N", default=1,
                   help="--road-crg: drive the section N times end to end (default 1)")
    p.add_argument("--speed", type=float, metavar="KPH", help="speed over --road-csv / --road-crg, km/h; with "
                                                              "SCENARIO: the event at that speed (same road, "
                                                              "same length, duration re-timed)")
    p.add_argument("--duration", type=float, metavar="S", help="simulated time, s (also shortens a scenario)")
    p.add_argument("--time-step", type=float, metavar="S", default=None,
                   help="time step for --road-csv / --road-crg, s (default 0.0005, the impact step: a "
                        "measured road may hold sharp edges)")
    p.add_argument("--enveloping", choices=sorted(_ENVELOPING), default="on",
                   help="tyre enveloping filter: on (the scenario's, tandem for CSV) or off (point contact)")
    p.add_argument("--out", metavar="DIR", help="write DIR/timeseries.csv and DIR/summary.json")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--plot", metavar="DIR", help="write PNG figures of the run into DIR (road, seat, body, "
                                                 "travel, forces)")
    p.set_defaults(func=run)


_CRG_ONLY = (("v_offset", 0.0, "--v-offset"), ("u_start", None, "--u-start"), ("u_end", None, "--u-end"),
             ("repeat", 1, "--repeat"))


def _scenario(args, vehicle):
    measured = [name for name, value in (("--road-csv", args.road_csv), ("--road-crg", args.road_crg)) if value]
    if len(measured) > 1:
        raise SpecError("give either --road-csv or --road-crg, not both", key="--road-crg")
    if measured and args.scenario:
        raise SpecError(f"give either SCENARIO or {measured[0]}, not both", key="SCENARIO")
    if not args.road_crg:
        for attr, default, option in _CRG_ONLY:
            if getattr(args, attr) != default:
                raise SpecError(f"{option} applies to --road-crg only", key=option)
    if measured:
        if args.speed is None:
            raise SpecError(f"{measured[0]} needs --speed (km/h)", key="--speed")
        if not args.speed > 0:
            raise SpecError(f"expected a speed > 0 km/h, got {args.speed:g}", key="--speed")
        dt = 5e-4 if args.time_step is None else args.time_step
        if not 0 < dt <= 0.01:
            raise SpecError(f"expected a time step in (0, 0.01] s, got {dt:g}", key="--time-step")
        if args.road_crg:
            return simulation.crg_scenario(args.road_crg, args.speed / 3.6, duration=args.duration, time_step=dt,
                                           wheelbase=vehicle.wheelbase, v_offset=args.v_offset,
                                           u_start=args.u_start, u_end=args.u_end, repeat=args.repeat)
        return simulation.csv_scenario(args.road_csv, args.speed / 3.6, duration=args.duration, time_step=dt,
                                       wheelbase=vehicle.wheelbase)
    if not args.scenario:
        raise SpecError("expected a SCENARIO file, or --road-csv / --road-crg FILE --speed KPH", key="SCENARIO")
    scenario = load_scenario(args.scenario)
    if args.speed is not None:  # the same event at another speed: its length stays, its duration follows
        scenario = at_speed(scenario, args.speed / 3.6, key="--speed")
    if args.time_step is not None:
        raise SpecError("--time-step applies to --road-csv / --road-crg only; a scenario file sets its own",
                        key="--time-step")
    return scenario


def run(args) -> int:
    vehicle = load_vehicle(args.vehicle)
    vehicle.ballast(args.ballast)
    scenario = _scenario(args, vehicle)
    enveloping = _ENVELOPING[args.enveloping]
    duration = args.duration if (args.scenario and args.duration is not None) else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RoadWarning)
        try:
            ride = simulation.run(vehicle, scenario, args.ballast, duration=duration, enveloping=enveloping)
        except SpecError as exc:
            if duration is not None and exc.key == "duration":  # the value came from the option, not the file
                raise SpecError(exc.detail, key="--duration") from None
            raise
    summary = simulation.summary(ride)
    summary["warnings"] = [str(w.message) for w in caught if issubclass(w.category, RoadWarning)] + \
        summary.get("warnings", [])
    for w in caught:
        if not issubclass(w.category, RoadWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    summary.update(ride_features.event_report(ride))
    if args.out is not None:
        with atomic_output_dir(args.out) as tmp:
            ride.history.to_csv(tmp / "timeseries.csv")
            (tmp / "summary.json").write_text(dumps(summary) + "\n")
    if args.plot is not None:
        from rh_exudyn.report import ride as ride_report

        with atomic_output_dir(args.plot, "--plot") as tmp:
            ride_report.write_figures(ride, tmp)
    for text in summary.get("warnings", []):
        print(f"rh-exudyn ride: warning: {text}", file=sys.stderr)
    if args.json:
        print(dumps(summary))
    else:
        print(format_summary(summary))
    return 0


def format_summary(s: dict) -> str:
    """Readable summary table (engineering units)."""
    lines = [
        f"{s['vehicle']} at {s['ballast']} over {s['scenario']} "
        f"({s['speed'] * 3.6:.0f} km/h, {s['duration']:.2f} s, step {s['time_step'] * 1e3:g} ms, "
        f"enveloping {s['enveloping']})",
        f"  seat vertical acceleration: peak {s['seat_az_peak']:.2f} m/s^2, RMS {s['seat_az_rms']:.3f} m/s^2; "
        f"fore-aft peak {s['seat_ax_peak']:.3f} m/s^2, lateral peak {s['seat_ay_peak']:.3f} m/s^2",
        f"  body pitch acc peak {s['body_pitch_acc_peak']:.2f} rad/s^2 ({s['body_pitch_acc_peak'] / DEG:.0f} deg/s^2), "
        f"roll acc peak {s['body_roll_acc_peak']:.2f} rad/s^2",
        "  corner   spring pk   damper pk   bumper pk   rebound pk   tyre min..max     travel +/- (mm)  "
        "bump clr (mm)  lift-off (s)",
    ]
    for c, v in s["corners"].items():
        lines.append(
            f"  {c:6s} {v['spring_force_peak']:9.0f} N {v['damper_force_peak']:9.0f} N {v['bumper_force_peak']:9.0f} N "
            f"{v['rebound_force_peak']:10.0f} N {v['tyre_force_min']:7.0f}..{v['tyre_force_peak']:<7.0f} N "
            f"{v['travel_max_compression'] * 1e3:6.1f}/{v['travel_max_extension'] * 1e3:<6.1f} "
            f"{v['bump_clearance_static'] * 1e3:12.1f} {v['liftoff_time']:12.3f}")
    lines.append(f"  tyre lift-off: {'yes' if s['liftoff'] else 'no'}")
    if s.get("beyond_curves"):
        lines.append(f"  warning: travel went past the last point of the bumper or rebound-stop curve at "
                     f"{', '.join(s['beyond_curves'])}; the curve was extended linearly there, check the input "
                     f"and the curves' range")
    for text in s.get("warnings", []):
        lines.append(f"  WARNING: {text}")
    feats = s.get("features") or {}
    if "seat_av" in feats:
        lines.append(f"  ISO 2631-1 seat a_w: x {feats['seat_ax_aw']:.3f}, y {feats['seat_ay_aw']:.3f}, "
                     f"z {feats['seat_aw']:.3f} m/s^2, roll {feats['roll_acc_we_rms']:.3f}, pitch "
                     f"{feats['pitch_acc_we_rms']:.3f} rad/s^2; total value a_v {feats['seat_av']:.3f} m/s^2")
    for name, reason in (s.get("nan_features") or {}).items():
        lines.append(f"  {name}: not defined ({reason})")
    if "head_ay_aw" in feats:
        lines.append(f"  head toss (head lateral, Wd) a_w {feats['head_ay_aw']:.3f} m/s^2")
    excludes = s.get("grade_excludes")
    part = f"; this event's terms only, without {', '.join(excludes)} (graded in the same metric)" if excludes else ""
    if "grade" in s and s["grade"] is not None and s["grade"] == s["grade"]:
        lines.append(f"  ride grade ({s.get('ride_metric', '')}): {s['grade']:.2f} / 10{part}")
    elif "grade" in s and s["grade"] is not None:
        lines.append(f"  ride grade ({s.get('ride_metric', '')}): not defined (a feature it weighs is NaN){part}")
    for metric, points in (s.get("graded_in") or {}).items():
        lines.append(f"  graded in {metric}: {points:+.2f} points (this event's terms; the metric's own event "
                     f"gives the rest)")
    return "\n".join(lines)

