"""``rh-exudyn optimise``: fit a response surface to a results CSV and maximise it.

The surface is fitted exactly as ``rh-exudyn rsm`` does; its criterion over the levels of
the noise factor (default ``ballast`` when it is a factor; ``--criterion``, formerly
``--robust``) is maximised in the coded box [-1, 1]^k (paper eq. 14).  Reported: the coded optimum (and its display values, in the
unit of each ``<factor>_<unit>`` column, converted by the factor the table rebuilt from
that column), the prediction at each noise level, the baseline (all controlled factors
at coded 0) and the gain.  ``--confirm`` simulates the study the manifest beside the
CSV names, after checking that none of its input files changed since the batch.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from rh_exudyn.study.doe import NOISE_FACTOR
from rh_exudyn.errors import SpecError
from rh_exudyn.cli._common import dumps, renamed_option
from rh_exudyn.cli.rsm import add_fit_arguments, fit, format_surface, rows_line, surface_json
from rh_exudyn.study import results

CRITERIA = ("mean", "worst", "mean-kstd")


def register(subparsers) -> None:
    """Add the ``optimise`` command to the top-level sub-parsers."""
    parser = subparsers.add_parser(
        "optimise",
        help="fit a response surface to a results CSV and maximise it over the noise levels",
        description=(
            "Fit the response surface of a results CSV (as 'rsm') and maximise it in the "
            "coded box [-1, 1] over the controlled factors, combining the predictions at "
            "the noise levels by their mean, worst case or mean - k std."
        ),
    )
    add_fit_arguments(parser)
    parser.add_argument("--criterion", choices=CRITERIA, default=None,
                        help="how the predictions at the noise levels are combined (default: mean)")
    parser.add_argument("--robust", choices=CRITERIA, default=None,
                        help="deprecated name of --criterion (goes in the next release)")
    parser.add_argument("--k", type=float, default=1.0,
                        help="k of mean-kstd (default: 1.0)")
    parser.add_argument("--noise", metavar="NAME",
                        help=f"noise factor, 'none' for none (default: '{NOISE_FACTOR}' if "
                        "it is a factor)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the random starts (default: 0)")
    parser.add_argument("--confirm", action="store_true",
                        help="simulate the baseline and the optimum at every noise level; needs the "
                        "manifest.json that 'doe' wrote beside RESULTS.csv (it names the study file)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(func=run)


def confirmation(results_path: Path, coded: dict, response: str) -> dict:
    """Confirmation runs of a doe results file: baseline and ``coded`` simulated at every
    noise level of the study named in the batch's manifest.

    Refused (SpecError naming the manifest and the key) when the manifest is missing or
    not JSON, names no study, or when any input file of that study (study, vehicle,
    targets, grading, events) no longer has the hash the batch recorded: the surface
    was fitted to another car.
    """
    from rh_exudyn.study.batch import input_hashes
    from rh_exudyn.study.pipeline import confirm, load_context, load_study

    man = results_path.parent / results.MANIFEST_FILE
    old = results.read_manifest(man, "--confirm")
    entry = (old.get("inputs") or {}).get("study") if isinstance(old.get("inputs"), dict) else None
    study_path = entry.get("path") if isinstance(entry, dict) else None
    if not isinstance(study_path, str):
        raise SpecError("expected the study file's path; --confirm is refused", file=str(man),
                        key="inputs.study.path")
    if not Path(study_path).is_file():
        raise SpecError(f"the study file {study_path!r} the batch ran is gone; --confirm is refused",
                        file=str(man), key="inputs.study.path")
    study = load_study(study_path)
    now = {role: v["sha256"] for role, v in input_hashes(study.inputs()).items()}
    changed = results.changed_inputs(old, now, str(man))
    if changed:
        raise SpecError(f"input file(s) {changed} changed since the batch ran; the surface was fitted to "
                        "another study, so --confirm is refused (run the batch again)", file=str(man),
                        key=f"inputs.{changed[0]}.sha256")
    sctx = load_context(study)
    if response != sctx.study.response:
        sctx.study = dataclasses.replace(sctx.study, response=response)
    base, opt = confirm(sctx, {}), confirm(sctx, coded)
    mb, mo = float(np.mean(list(base.values()))), float(np.mean(list(opt.values())))
    return {"study": study_path, "baseline": base, "optimum": opt, "baseline_mean": mb, "optimum_mean": mo,
            "gain": mo - mb}


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    from rh_exudyn.study.optimise import format_table6, gain_percent, predict, maximise, noise_table

    if args.seed < 0:
        raise SpecError(f"expected an integer >= 0, found {args.seed}", key="--seed")
    results.check_readable(args.file)
    table = results.read_table(Path(args.file), args.response, args.factors)
    surface = fit(table, args.alpha)
    warning = results.missing_runs_warning(args.file, table.n_total)
    if warning:
        print(warning, file=sys.stderr)
    if args.noise is None:
        noise = (NOISE_FACTOR,) if NOISE_FACTOR in table.factors else ()
    elif args.noise.strip().lower() in ("none", ""):
        noise = ()
    else:
        noise = tuple(n.strip() for n in args.noise.split(",") if n.strip())
        for n in noise:
            if n not in table.factors:
                raise SpecError(f"noise factor {n!r} is not one of the factors "
                                f"{list(table.factors)}", file=table.file, key="--noise")
    criterion = renamed_option(args, "robust", "criterion", "mean")
    if criterion == "mean-kstd" and not args.k >= 0:
        raise SpecError(f"--k must be a number >= 0. Got {args.k} instead.", key="--k")
    opt = maximise(surface, noise, criterion=criterion, k=args.k, seed=args.seed)
    base = predict(surface, {}, noise, criterion=criterion, k=args.k)
    controlled = [f for f in surface.factors if f not in noise]
    ranges = {f: r for f, r in table.ranges.items() if f in controlled}
    factors = {f: table.display[f] for f in controlled if f in table.display}
    display = {f: factor.display(factor.natural(opt.coded[f])) for f, factor in factors.items()}
    gain = opt.objective - base.objective
    percent = gain_percent(gain, base.objective)
    confirmed = confirmation(Path(args.file), opt.coded, table.response) if args.confirm else None

    if args.json:
        print(dumps({
            "criterion": opt.criterion,
            "robust": opt.criterion,  # the old key, beside the new one
            "k": opt.k,
            "noise": list(noise),
            "coded": opt.coded,
            "display": {f: display.get(f) for f in controlled},
            "units": {f: factor.unit for f, factor in factors.items()},
            "ranges": {f: list(r) for f, r in ranges.items()},
            "objective": opt.objective,
            "per_noise": opt.per_noise,
            "baseline": {"coded": base.coded, "objective": base.objective,
                         "per_noise": base.per_noise},
            "gain": gain,
            "gain_percent": percent,
            "source": opt.source,
            "inactive": list(opt.inactive),
            "surface": surface_json(surface, table),
            "confirmation": confirmed,
        }))
        return 0
    print(rows_line(table))
    print(format_surface(surface))
    print()
    noise_text = ", ".join(noise) if noise else "none"
    print(f"Optimum ({opt.criterion}{f', k = {opt.k:g}' if opt.criterion == 'mean-kstd' else ''} "
          f"over noise: {noise_text}; found at a {opt.source})")
    width = max(len("factor"), *(len(f) for f in controlled)) if controlled else 6
    print(f"{'factor':<{width}}  {'coded':>8}  {'value':>10}  unit")
    for f in controlled:
        nat = f"{display[f]:>10.4g}  {factors[f].unit or '-'}" if f in display else f"{'-':>10}"
        note = "  (in no term: held at 0)" if f in opt.inactive else ""
        print(f"{f:<{width}}  {opt.coded[f]:>+8.4f}  {nat}{note}")
    print()
    print(format_table6(noise_table(surface, {"baseline (coded 0)": {}, "optimum": opt},
                                    noise, criterion=criterion, k=args.k), surface.response))
    pct = "" if percent is None else f" ({percent:+.1f} %)"
    print(f"Criterion ({criterion}): baseline {base.objective:.4f} -> optimum {opt.objective:.4f}, "
          f"gain {gain:+.4f}{pct}")
    if confirmed:
        print(f"Confirmation (simulated {table.response}, study {confirmed['study']}):")
        for level in confirmed["baseline"]:
            print(f"  {level:12s} baseline {confirmed['baseline'][level]:.4f}   optimum {confirmed['optimum'][level]:.4f}")
        print(f"  mean         baseline {confirmed['baseline_mean']:.4f}   optimum {confirmed['optimum_mean']:.4f}   "
              f"gain {confirmed['gain']:+.4f}")
    return 0
