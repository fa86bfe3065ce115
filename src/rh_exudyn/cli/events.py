"""``rh-exudyn events``: a vehicle over every bundled proving-ground event at every ballast."""

from __future__ import annotations

from rh_exudyn.sim import simulation
from rh_exudyn.study.evaluate import load_events
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.cli._common import dumps


def register(sub) -> None:
    p = sub.add_parser("events", help="run the bundled ride events at every ballast and tabulate",
                       description="Run VEHICLE over belgian_blocks, cats_eyes, single_sided_waves, potholes and cross_ditch "
                                   "at each ballast and print one summary table.")
    p.add_argument("vehicle", metavar="VEHICLE", help="vehicle YAML file")
    p.add_argument("--scenarios", metavar="DIR", default=None,
                   help="folder holding the five event files (default: the bundled scenarios/)")
    p.add_argument("--ballast", action="append", help="ballast (repeatable; default: every ballast of the vehicle)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    vehicle = load_vehicle(args.vehicle)
    scenarios = load_events(args.scenarios)
    ballasts = list(dict.fromkeys(args.ballast or vehicle.ballasts))  # each once, in the order given
    for b in ballasts:
        vehicle.ballast(b)
    rows = []
    for b in ballasts:
        for sc in scenarios:
            rows.append(simulation.summary(simulation.run(vehicle, sc, b)))
    if args.json:
        print(dumps({"runs": rows}))
        return 0
    print(f"{vehicle.name}: {len(scenarios)} proving-ground events at {len(ballasts)} ballast(s)")
    head = (f"{'event':16s} {'ballast':12s} {'seat pk':>8s} {'seat RMS':>9s} {'pitch acc':>9s} "
            f"{'bumper F/R':>13s} {'damper F/R':>13s} {'spring dyn F/R':>15s} {'lift-off':>8s}")
    print(head)
    print("-" * len(head))
    for r in rows:
        c = r["corners"]
        bump = f"{max(c['FL']['bumper_force_peak'], c['FR']['bumper_force_peak']):.0f}/" \
               f"{max(c['RL']['bumper_force_peak'], c['RR']['bumper_force_peak']):.0f}"
        damp = f"{max(c['FL']['damper_force_peak'], c['FR']['damper_force_peak']):.0f}/" \
               f"{max(c['RL']['damper_force_peak'], c['RR']['damper_force_peak']):.0f}"
        spr = f"{max(c['FL']['spring_force_dynamic_peak'], c['FR']['spring_force_dynamic_peak']):.0f}/" \
              f"{max(c['RL']['spring_force_dynamic_peak'], c['RR']['spring_force_dynamic_peak']):.0f}"
        lift = max(v["liftoff_time"] for v in c.values())
        print(f"{r['scenario']:16s} {r['ballast']:12s} {r['seat_az_peak']:8.2f} {r['seat_az_rms']:9.3f} "
              f"{r['body_pitch_acc_peak']:9.2f} {bump:>13s} {damp:>13s} {spr:>15s} {lift:7.3f}s")
    print("units: accelerations m/s^2 (pitch rad/s^2), forces N (peak; F/R = front/rear axle), lift-off s")
    return 0
