"""``rh-exudyn handling``: analytic handling metrics of a vehicle per ballast, and with
``--simulate`` the multibody virtual tests (ISO 4138 ramp, ISO 7401 sweep, and with
``--constant-radius`` the ISO 4138 constant-radius run) beside them."""

from __future__ import annotations

from pathlib import Path

from rh_exudyn.cli._common import atomic_output_dir, dumps
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.metrics.handling import handling_metrics
from rh_exudyn.report import handling as report
from rh_exudyn.study.correlate import handling_record


def register(subparsers) -> None:
    """Add the ``handling`` command to the top-level sub-parsers."""
    parser = subparsers.add_parser(
        "handling",
        help="handling metrics (roll and understeer gradients, steering sensitivity, frequency responses) "
             "per ballast, analytic or simulated",
        description=(
            "Compute the handling metrics of the paper's section 2.2 for a vehicle file: roll "
            "gradient (eq. 4), understeer gradient and its budget (eqs. 5-7), steering sensitivity "
            "(eq. 8), lateral-acceleration bandwidth and null-gain frequency (eq. 9) and roll "
            "peak/steady-state ratio (eq. 10), with the resolved inputs they used.  With --simulate "
            "the Exudyn full-vehicle model runs the ISO 4138 constant-speed ramp and the ISO 7401 "
            "sweep and the simulated metrics are compared with the analytic ones (eq. 11).  All "
            "ballasts of the vehicle unless --ballast is given.  See docs/handling.md."
        ),
    )
    parser.add_argument("vehicle", metavar="VEHICLE", help="vehicle file (schema rh-exudyn/vehicle)")
    parser.add_argument("--ballast", metavar="NAME", help="one ballast condition (default: all)")
    parser.add_argument("--simulate", action="store_true",
                        help="run the multibody virtual tests and compare them with the analytic metrics")
    parser.add_argument("--json", action="store_true",
                        help="print JSON: the flat record with --ballast, else {'by_ballast': {name: record}}")
    parser.add_argument("--out", metavar="DIR",
                        help="with --simulate: write steady_state.csv and frequency_response.csv (and "
                             "constant_radius.csv with --constant-radius) into DIR "
                             "(into DIR/<ballast>/ when several ballasts run)")
    parser.add_argument("--constant-radius", metavar="R_M", nargs="?", const="", default=None,
                        help="with --simulate: also run the ISO 4138 constant-radius test (path-following "
                             "driver, slow speed ramp) on a circle of R_M metres (>= 30 m; without a value the "
                             "vehicle file's test_conditions.radius); JSON block constant_radius, "
                             "constant_radius.csv with --out")
    parser.add_argument("--plot", metavar="DIR", help="write PNG plots per ballast into DIR")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    vehicle = load_vehicle(args.vehicle)
    names = [vehicle.ballast(args.ballast).name] if args.ballast else list(vehicle.ballasts)
    if args.out is not None and not args.simulate:
        raise SpecError("expected --out only with --simulate (the analytic metrics have no time histories)",
                        key="--out")
    if args.constant_radius is not None and not args.simulate:
        raise SpecError("expected --constant-radius only with --simulate", key="--constant-radius")
    if args.simulate:
        return _run_simulated(args, vehicle, names)
    results = {name: handling_metrics(vehicle, name) for name in names}
    if args.plot is not None:
        with atomic_output_dir(args.plot, "--plot") as tmp:
            report.write_plots(results, tmp, vehicle.name)
    if args.json:
        if args.ballast:
            print(dumps(results[args.ballast].to_dict()))
        else:
            print(dumps({"by_ballast": {n: m.to_dict() for n, m in results.items()}}))
    else:
        print(report.format_table(results, vehicle.name))
    return 0


def _radius(value, vehicle) -> float | None:
    """The --constant-radius value in m: None without the option, the vehicle file's
    test radius for the bare flag."""
    if value is None:
        return None
    if value == "":
        return vehicle.test_conditions.radius
    try:
        return float(value)
    except ValueError:
        raise SpecError(f"expected a path radius in m (a number), found {value!r}", key="--constant-radius") from None


def _run_simulated(args, vehicle, names) -> int:
    records, analytic, simulated = {}, {}, {}
    radius = _radius(args.constant_radius, vehicle)
    for name in names:  # every run finishes before anything is written
        records[name], analytic[name], simulated[name] = handling_record(vehicle, name, constant_radius=radius)
    if args.out is not None:
        with atomic_output_dir(args.out) as tmp:
            for name in names:
                folder = Path(tmp) if len(names) == 1 else Path(tmp) / name
                folder.mkdir(exist_ok=True)
                report.write_columns(folder / "steady_state.csv", simulated[name].steady_state_table())
                report.write_columns(folder / "frequency_response.csv", simulated[name].frequency_response_table())
                if simulated[name].constant_radius is not None:
                    report.write_columns(folder / "constant_radius.csv", simulated[name].constant_radius.table())
    if args.plot is not None:
        with atomic_output_dir(args.plot, "--plot") as tmp:
            report.write_simulated_plots(simulated, analytic, tmp, vehicle.name)
    if args.json:
        print(dumps(records[names[0]] if args.ballast else {"by_ballast": records}))
    else:
        print(report.format_simulated(records, vehicle.name))
    return 0
