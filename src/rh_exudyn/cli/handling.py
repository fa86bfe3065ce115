"""``rh-exudyn handling``: analytic handling metrics of a vehicle per ballast, and with
``--simulate`` the multibody virtual tests (ISO 4138 ramp, ISO 7401 sweep and step steer,
and with ``--constant-radius`` the ISO 4138 constant-radius run) beside them; plausibility
warnings under the table and in the JSON (``warnings``)."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from rh_exudyn.cli._common import atomic_output_dir, dumps, output_path
from rh_exudyn.errors import SpecError
from rh_exudyn.files.inputfile import child_path
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.files.vehicle import VEHICLE
from rh_exudyn.metrics import plausibility
from rh_exudyn.metrics.handling import handling_metrics
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.report import handling as report
from rh_exudyn.study.virtual_handling import handling_record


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
            "peak/steady-state ratio (eq. 10) and the ISO 7401 transient metrics (step-steer response "
            "times and overshoot, yaw-rate gain, phase and bandwidth) of the linear models, with the "
            "resolved inputs they used and plausibility warnings.  With --simulate the Exudyn "
            "full-vehicle model runs the ISO 4138 constant-speed ramp, the ISO 7401 sweep and step steer "
            "and the simulated metrics are compared with the analytic ones (eq. 11).  All "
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
                        help="with --simulate: write steady_state.csv, frequency_response.csv and "
                             "step_steer.csv (and "
                             "constant_radius.csv with --constant-radius) into DIR "
                             "(into DIR/<ballast>/ when several ballasts run)")
    parser.add_argument("--constant-radius", metavar="R_M", nargs="?", const="", default=None,
                        help="with --simulate: also run the ISO 4138 constant-radius test (path-following "
                             "driver, slow speed ramp) on a circle of R_M metres (>= 30 m; without a value the "
                             "vehicle file's test_conditions.radius); JSON block constant_radius, "
                             "constant_radius.csv with --out")
    parser.add_argument("--plot", metavar="DIR", help="write PNG plots per ballast into DIR")
    parser.add_argument("--targets", metavar="FILE",
                        help="targets file whose applies_to the car is checked against for the plausibility "
                             "warnings (default: the bundled targets)")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    vehicle = load_vehicle(args.vehicle)
    if args.ballast is not None and not args.ballast.strip():
        raise SpecError(f"expected a ballast name, one of {sorted(vehicle.ballasts)}, found {args.ballast!r}",
                        key="--ballast")
    names = [vehicle.ballast(args.ballast).name] if args.ballast else list(vehicle.ballasts)
    if args.out is not None and not args.simulate:
        raise SpecError("expected --out only with --simulate (the analytic metrics have no time histories)",
                        key="--out")
    if args.constant_radius is not None and not args.simulate:
        raise SpecError("expected --constant-radius only with --simulate", key="--constant-radius")
    outputs = {o: getattr(args, o) for o in ("out", "plot") if getattr(args, o) is not None}
    for option, path in outputs.items():  # every output path is checked before any simulation
        output_path(path, f"--{option}")
        _check_output_path(path, f"--{option}")
    if len(outputs) == 2 and Path(outputs["out"]).resolve() == Path(outputs["plot"]).resolve():
        raise SpecError("expected different folders for --out and --plot, found the same", key="--plot")
    targets = load_targets(args.targets)
    if args.simulate:
        return _run_simulated(args, vehicle, names, targets)
    results = {name: handling_metrics(vehicle, name) for name in names}
    warnings = {name: plausibility.check(m.to_dict(), targets=targets, total_mass=m.inputs.total_mass,
                                         wheelbase=m.inputs.wheelbase, steering_ratio=m.inputs.steering_ratio)
                for name, m in results.items()}
    if args.plot is not None:
        with _output_folders({"plot": args.plot}) as tmp:
            report.write_plots(results, tmp["plot"], vehicle.name)
            _remove_stale(args.plot, tmp["plot"], [f"{p}_{b}.png" for b in vehicle.ballasts
                                                   for p in ("lateral_accel", "roll", "yaw_rate", "step_steer")])
    if args.json:
        recs = {n: {**m.to_dict(), "warnings": warnings[n]} for n, m in results.items()}
        print(dumps(recs[args.ballast] if args.ballast else {"by_ballast": recs}))
    else:
        print(report.format_table(results, vehicle.name))
        text = report.format_warnings(warnings)
        if text:
            print(text)
    return 0


def _radius(value, vehicle) -> float | None:
    """The --constant-radius value in m: None without the option, the vehicle file's
    test radius for the bare flag."""
    if value is None:
        return None
    if value == "":
        return vehicle.test_conditions.radius
    try:
        radius = float(value)
    except ValueError:
        raise SpecError(f"expected a path radius in m (a number), found {value!r}", key="--constant-radius") from None
    hi = VEHICLE.fields["test_conditions"].fields["radius"].hi  # the vehicle file's range: the run's steps fit
    if radius > hi:
        raise SpecError(f"expected a path radius <= {hi:g} m (as test_conditions.radius; a larger circle needs a "
                        f"run whose samples do not fit), found {value}", key="--constant-radius")
    return radius


#: the files ``--out`` owns in its folder (and in each ``<ballast>/`` subfolder)
OUT_FILES = ("steady_state.csv", "frequency_response.csv", "step_steer.csv", "constant_radius.csv")


def _check_output_path(path: str, option: str) -> None:
    """Refuse an output path that exists and is not a folder, or that cannot be created
    (naming the user's path, before anything runs)."""
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise SpecError("expected a folder or a new path, found an existing file", file=path, key=option)
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not (parent.is_dir() and os.access(parent, os.W_OK | os.X_OK)) or (
            target.is_dir() and not os.access(target, os.W_OK | os.X_OK)):
        raise SpecError(f"expected a writable location, found none at {parent}", file=path, key=option)


@contextlib.contextmanager
def _output_folders(paths: dict[str, str]):
    """Temporary folders for every output (``{option: path}``), each committed only after
    the block has completed all of them; an OSError names the user's path."""
    with contextlib.ExitStack() as stack:
        tmp = {}
        for option, path in paths.items():
            try:
                tmp[option] = Path(stack.enter_context(atomic_output_dir(path, f"--{option}")))
            except OSError as exc:
                raise SpecError(f"expected a writable folder, found {exc.strerror or exc}", file=path,
                                key=f"--{option}") from None
        yield tmp


def _remove_stale(target: str, new: Path, owned) -> None:
    """Remove from an existing ``target`` the files this command owns (``owned``, paths
    relative to it) that the new outputs in ``new`` do not replace, and folders left
    empty by that, so an old run's files are never mixed with new ones."""
    root = Path(target)
    if not root.is_dir():
        return
    for rel in owned:
        old = root / rel
        if old.is_file() and not (new / rel).exists():
            old.unlink()
            with contextlib.suppress(OSError):
                if old.parent != root:
                    old.parent.rmdir()  # only if now empty


def _run_simulated(args, vehicle, names, targets) -> int:
    records, analytic, simulated = {}, {}, {}
    radius = _radius(args.constant_radius, vehicle)
    paths = {o: getattr(args, o) for o in ("out", "plot") if getattr(args, o) is not None}
    # the temporary output folders are made first, so an unwritable path fails before any
    # simulation; both are complete before either is committed, and removed on any failure
    with _output_folders(paths) as tmp:
        for name in names:  # every run finishes before anything is written
            records[name], analytic[name], simulated[name] = handling_record(vehicle, name, constant_radius=radius)
            if analytic[name] is not None:  # the targets file's scope, per ballast
                inp = analytic[name].inputs
                records[name].setdefault("warnings", []).extend(plausibility.check(
                    {}, targets=targets, total_mass=inp.total_mass, wheelbase=inp.wheelbase))
        if paths:
            if "out" in tmp:
                for name in names:
                    folder = tmp["out"] if len(names) == 1 else child_path(tmp["out"], name, what="ballast name")
                    folder.mkdir(exist_ok=True)
                    report.write_columns(folder / "steady_state.csv", simulated[name].steady_state_table())
                    report.write_columns(folder / "frequency_response.csv",
                                         simulated[name].frequency_response_table())
                    if getattr(simulated[name], "step", None) is not None:
                        report.write_columns(folder / "step_steer.csv", simulated[name].step_table())
                    if simulated[name].constant_radius is not None:
                        report.write_columns(folder / "constant_radius.csv",
                                             simulated[name].constant_radius.table())
            if "plot" in tmp:
                report.write_simulated_plots(simulated, analytic, tmp["plot"], vehicle.name)
            if "out" in tmp:
                _remove_stale(args.out, tmp["out"], [*OUT_FILES, *(f"{b}/{f}" for b in vehicle.ballasts
                                                                    for f in OUT_FILES)])
            if "plot" in tmp:
                _remove_stale(args.plot, tmp["plot"], [f"{p}_{b}.png" for b in vehicle.ballasts
                                                       for p in ("steady_state", "frequency_response", "step_steer",
                                                                 "roll_response", "constant_radius")])
    if args.json:
        print(dumps(records[names[0]] if args.ballast else {"by_ballast": records}))
    else:
        print(report.format_simulated(records, vehicle.name))
    return 0
