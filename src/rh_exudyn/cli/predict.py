"""``rh-exudyn predict``: every response surface of a results folder at one point.

The point is given in the study file's display units (``--set x2=21``); factors not set
stay at the car's own values (clamped into the fitted range, with a note, when the car
lies outside it).  The surfaces and their evaluation are those of
:mod:`rh_exudyn.study.explore`, the same numbers the explorer of ``report.html`` shows.
"""

from __future__ import annotations

import math
import sys

from rh_exudyn.cli._common import dumps
from rh_exudyn.errors import SpecError, quote
from rh_exudyn.study import analyses, explore


def register(sub) -> None:
    p = sub.add_parser("predict", help="the response surfaces of a results folder at one point",
                       description="Predict f_optimisation, f_ride, f_handling and every grade and score at one "
                                   "point from the surfaces fitted to RESULTS_DIR/results.csv (as the study "
                                   "fits them). Values in the study file's display units; factors not set stay "
                                   "at the car's values.")
    p.add_argument("results_dir", metavar="RESULTS_DIR",
                   help="a study's results folder (results.csv and manifest.json, from 'study' or 'doe')")
    p.add_argument("--set", dest="set", action="append", default=[], metavar="FACTOR=VALUE",
                   help="a factor's value in the study file's unit (repeatable), e.g. --set x2=21")
    p.add_argument("--noise", metavar="LEVEL",
                   help="one noise level by name (default: every level and the study's criterion over them)")
    p.add_argument("--json", action="store_true", help="print the prediction as JSON")
    p.set_defaults(func=run)


def parse_settings(items) -> dict[str, float]:
    """``["x2=21", "x4=19.5"]`` -> {"x2": 21.0, "x4": 19.5}; a malformed item is a SpecError on --set."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = str(item).partition("=")
        name = name.strip()
        if not sep or not name:
            raise SpecError(f"expected FACTOR=VALUE, found {quote(item)}", key="--set")
        try:
            if "_" in value:  # Python's digit grouping (2_1 = 21) is no engineering notation
                raise ValueError(value)
            number = float(value)
        except ValueError:
            raise SpecError(f"expected a number after {name}=, found {quote(value)}", key="--set") from None
        if not math.isfinite(number):
            raise SpecError(f"expected a finite number after {name}=, found {quote(value)}", key="--set")
        if name in out:
            raise SpecError(f"expected each factor once, found {name} twice", key="--set")
        out[name] = number
    return out


def prediction_json(ex: explore.Explorer, pred: explore.Prediction, noise: str | None) -> dict:
    units = {f.name: f.unit for f in ex.factors}
    return {
        "study": ex.study, "objective": ex.objective, "noise": noise,
        "criterion": None if noise is not None else {"mode": ex.criterion, "k": ex.k},
        "robust": None if noise is not None else {"mode": ex.criterion, "k": ex.k},  # the old key
        "point": {n: {"value": pred.display[n], "unit": units[n], "coded": pred.coded[n], "source": pred.source[n]}
                  for n in ex.names},
        "clamped": {n: {"car": v, "used": pred.display[n], "unit": units[n]} for n, v in pred.clamped.items()},
        "per_noise": pred.per_noise,
        "combined": pred.combined,
        "skipped": ex.skipped,
    }


def _text(ex: explore.Explorer, pred: explore.Prediction) -> str:
    lines = [f"{ex.study}: surfaces of results.csv at"]
    lw = max(len(f.label) for f in ex.factors)
    for f in ex.factors:
        src = "set" if pred.source[f.name] == "set" else "the car's value"
        if f.name in pred.clamped:
            src = f"the car's {pred.clamped[f.name]:g} {f.unit}, clamped into the fitted range"
        lines.append(f"  {f.name:<6} {f.label:<{lw}}  {pred.display[f.name]:>10.4g} {f.unit:<6} "
                     f"(coded {round(pred.coded[f.name], 3) + 0.0:+.3f}, {src})")
    cols = list(pred.per_noise)
    heads = cols + ([explore.combination_label(ex.criterion, ex.k)] if pred.combined is not None else [])
    width = max(len(r) for r in ex.surfaces)
    lines.append("")
    lines.append(f"  {'response':<{width}}  " + "  ".join(f"{h:>16}" for h in heads))
    for r in ex.surfaces:
        vals = [pred.per_noise[c][r] for c in cols] + ([pred.combined[r]] if pred.combined is not None else [])
        lines.append(f"  {r:<{width}}  " + "  ".join(f"{v:>16.6f}" for v in vals))
    for r, why in ex.skipped.items():
        lines.append(f"  {r}: no surface ({why})")
    return "\n".join(lines)


def run(args) -> int:
    values = parse_settings(args.set)
    loaded = analyses.load_folder(args.results_dir)
    study = loaded[0]
    names = [f.name for f in study.factors]
    where = f"(surfaces of {args.results_dir})"
    for name in values:  # checked before the surfaces are fitted
        if name not in names:
            raise SpecError(f"expected one of the study's factors {names}, found {name!r} {where}", key="--set")
    if args.noise is not None and args.noise not in study.noise_levels:
        raise SpecError(f"expected a noise level of {study.noise_name} among {list(study.noise_levels)}, found "
                        f"{args.noise!r} {where}", key="--noise")
    ex = explore.from_folder(args.results_dir, loaded=loaded)
    try:
        pred = ex.predict(values, args.noise)
    except SpecError as exc:  # name the folder whose fitted range or noise levels the value missed
        raise SpecError(f"{exc.detail} {where}", key=exc.key) from None
    for name, car in pred.clamped.items():
        f = ex.factor(name)
        print(f"note: the car's {name} ({car:g} {f.unit}) lies outside the fitted range {f.low:g} .. {f.high:g} "
              f"{f.unit}; predicted at {pred.display[name]:g} {f.unit}", file=sys.stderr)
    print(dumps(prediction_json(ex, pred, args.noise)) if args.json else _text(ex, pred))
    return 0
