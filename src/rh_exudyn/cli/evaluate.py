"""``rh-exudyn evaluate``: the single 0-10 objective of eq. (13) with everything behind it."""

from __future__ import annotations

from rh_exudyn.metrics import plausibility, ride
from rh_exudyn.study.evaluate import evaluate, load_events
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.cli._common import dumps


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="ride grades + handling scores -> f(optimisation) per ballast",
                       description="Run the ride events of the grading (the bundled: four of the paper plus the head-toss "
                                   "waves) and the handling metrics of VEHICLE at each "
                                   "ballast and combine them into f(ride), f(handling), f(optimisation).")
    p.add_argument("vehicle", metavar="VEHICLE")
    p.add_argument("--targets", metavar="FILE", help="targets file (default: vehicles/targets.yaml)")
    p.add_argument("--grading", metavar="FILE", help="ride grading file (default: scenarios/ride_grading.yaml)")
    p.add_argument("--scenarios", metavar="DIR", help="folder with the grading's event files, <event>.yaml (default: the bundled scenarios/)")
    p.add_argument("--ballast", action="append", help="ballast (repeatable; default: all)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    vehicle = load_vehicle(args.vehicle)
    for b in args.ballast or []:
        vehicle.ballast(b)
    targets = load_targets(args.targets)
    grading = ride.load_grading(args.grading)
    events = load_events(args.scenarios, grading)
    result = evaluate(vehicle, events, grading, targets, args.ballast)
    by = result["by_ballast"]
    warnings = {b: plausibility.check(e.handling, targets=targets, total_mass=e.handling.get("total_mass"),
                                      wheelbase=e.handling.get("wheelbase"),
                                      steering_ratio=e.handling.get("steering_ratio")) for b, e in by.items()}
    if args.json:
        print(dumps({"vehicle": vehicle.name,
                     "by_ballast": {b: {**e.to_dict(), "warnings": warnings[b]} for b, e in by.items()},
                     "f_optimisation_mean": result["f_optimisation_mean"]}))
        return 0
    names = list(by)
    first = by[names[0]]
    # the paper's constant-radius steering sensitivity is reported beside the scored metrics
    shown = [k for k in ("steering_sensitivity_g_per_100deg",) if k not in first.metrics]
    w = max(40, *(len(k) + 14 for k in shown), *(len(k) for k in first.metrics))
    print(f"{vehicle.name}: ride and handling evaluation")
    print(f"{'':{w + 2}s}" + "".join(f"{b:>16s}" for b in names))
    print("handling metrics (value / score)")
    for k in first.metrics:
        print(f"  {k:{w}s}" + "".join(f"{by[b].metrics[k]:9.3f} /{by[b].scores[k]:5.2f}" for b in names))
    for k in shown:
        print(f"  {k + ' (not scored)':{w}s}" + "".join(f"{by[b].handling.get(k, float('nan')):9.3f}       "
                                                       for b in names))
    print("ride grades")
    for k in first.grades:
        print(f"  {k:{w}s}" + "".join(f"{by[b].grades[k]:16.2f}" for b in names))
    for label, attr in (("f(ride)", "f_ride"), ("f(handling)", "f_handling"), ("f(optimisation)", "f_optimisation")):
        print(f"{label:{w + 2}s}" + "".join(f"{getattr(by[b], attr):16.3f}" for b in names))
    print(f"f(optimisation), mean over ballasts: {result['f_optimisation_mean']:.3f}")
    for b, ws in warnings.items():
        for w in ws:
            print(f"warning ({b}): {w['sentence']}")
    return 0
