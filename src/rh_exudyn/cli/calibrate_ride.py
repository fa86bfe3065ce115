"""``rh-exudyn calibrate-ride``: fit the ride weight matrix to subjective grades."""

from __future__ import annotations

import sys

from rh_exudyn.study.calibrate import calibrate
from rh_exudyn.errors import SpecError
from rh_exudyn.metrics.ride import load_grading, write_grading
from rh_exudyn.cli._common import dumps, output_file


def register(sub) -> None:
    p = sub.add_parser("calibrate-ride", help="fit ride-grade weights to expert ratings (least squares)",
                       description="RATINGS.csv: one row per rated vehicle/event with a 'metric' column "
                                   "(harshness, absorption, jounce_bumper, ride_balance), feature columns and "
                                   "a 'subjective_grade' column (0-10).  Writes a grading file.")
    p.add_argument("ratings", metavar="RATINGS.csv")
    p.add_argument("--out", metavar="GRADING.yaml", required=True, help="grading file to write")
    p.add_argument("--base", metavar="GRADING.yaml", help="grading whose feature lists are fitted and whose "
                   "unrated metrics are kept (default: the bundled scenarios/ride_grading.yaml)")
    p.add_argument("--features", action="append", metavar="METRIC=F1,F2",
                   help="fit METRIC on these features instead of the base grading's (repeatable)")
    p.add_argument("--alpha", type=float, default=0.05, help="confidence level 1 - alpha for intervals")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    if not 0 < args.alpha < 1:
        raise SpecError(f"expected 0 < alpha < 1, got {args.alpha:g}", key="--alpha")
    base = load_grading(args.base)
    overrides = {}
    for item in args.features or []:
        metric, _, feats = item.partition("=")
        if not feats:
            raise SpecError(f"expected METRIC=F1,F2, got {item!r}", key="--features")
        overrides[metric.strip()] = [f.strip() for f in feats.split(",") if f.strip()]
    out = output_file(args.out, inputs=[args.ratings, getattr(base, "source", None) or None])
    grading, fits = calibrate(args.ratings, base, features=overrides, alpha=args.alpha)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        write_grading(grading, tmp, header=f"Ride grading calibrated by rh-exudyn calibrate-ride from {args.ratings}")
        load_grading(tmp.absolute())  # what we wrote must read back (a path, never taken for a bundled name)
    except SpecError as exc:  # name the file the user asked for, not the temporary one
        tmp.unlink(missing_ok=True)
        raise SpecError(f"the calibrated grading does not read back: {exc.detail}", str(out), exc.key) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(out)
    for f in fits:
        if f.dropped_also:
            terms = "; ".join(f"{e} ({', '.join(w)})" for e, w in f.dropped_also.items())
            print(f"rh-exudyn calibrate-ride: warning: {f.metric}: the base grading also grades {terms}; the ratings "
                  f"give one event's features per row, so the calibrated {f.metric} grades "
                  f"{base.metrics[f.metric].event} alone (those terms are not in {out})", file=sys.stderr)
    if args.json:
        print(dumps({f.metric: {"offset": f.offset, "weights": f.weights, "conf_int": f.conf_int,
                                "p_values": f.p_values, "r2": f.r2, "loo_rmse": f.loo_rmse, "rows": f.rows,
                                "dropped_also": f.dropped_also}
                     for f in fits}))
        return 0
    level = 100 * (1 - args.alpha)
    for f in fits:
        print(f"{f.metric}: {f.rows} ratings, R^2 {f.r2:.3f}, leave-one-out RMS error {f.loo_rmse:.3f} grade points")
        print(f"  {'term':28s} {'coefficient':>12s}   {level:.0f} % confidence interval   p-value")
        for name in ("Intercept",) + f.features:
            value = f.offset if name == "Intercept" else f.weights[name]
            lo, hi = f.conf_int[name]
            print(f"  {name:28s} {value:12.5g}   [{lo:11.5g}, {hi:11.5g}]   {f.p_values[name]:.3g}")
    print(f"wrote {out}")
    return 0
