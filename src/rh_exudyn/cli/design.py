"""``rh-exudyn design``: the study's design, its generators, resolution and aliases."""

from __future__ import annotations

import csv

from rh_exudyn.study.doe import DEFAULT_RESOLUTION, roman, full_factorial_note
from rh_exudyn.study.pipeline import crossed_design, design_record, inner_design, load_study
from rh_exudyn.cli._common import dumps, output_file


def register(sub) -> None:
    p = sub.add_parser("design", help="print (and write) the study's coded design with its properties",
                       description="Build the study's design (inner array crossed with the noise factor), "
                                   "verify its resolution from the matrix and print generators, defining "
                                   "relation and alias chains up to two-factor interactions.")
    p.add_argument("study", metavar="STUDY")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", metavar="design.csv", help="write the coded design as CSV")
    p.set_defaults(func=run)


def run(args) -> int:
    study = load_study(args.study)
    out = None if args.out is None else output_file(
        args.out, inputs=[study.path, study.vehicle_path, study.targets_path, study.grading_path, *study.event_paths])
    inner = inner_design(study)
    design = crossed_design(study)
    rec = design_record(design)
    rec["inner"] = {k: v for k, v in design_record(inner).items() if k not in ("runs", "std_order")}
    requested = study.resolution if study.design_type == "fractional_factorial" else None
    if requested is None and study.design_type == "fractional_factorial" and study.generators is None:
        requested = DEFAULT_RESOLUTION
    note = full_factorial_note(inner, requested) if inner.kind == "full_factorial" or not inner.generators else None
    # a full factorial has no defining relation: its resolution is not a number
    rec["inner"]["resolution"] = None if note else inner.resolution
    if note:
        rec["resolution"] = None
    rec["inner"]["requested_resolution"] = requested
    rec["inner"]["resolution_note"] = note
    if args.out is not None:
        with open(out, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["run", "std_order"] + list(design.names))
            for i, (so, row) in enumerate(zip(design.std_order, design.coded)):
                w.writerow([i + 1, int(so)] + [f"{v:g}" for v in row])
    if args.json:
        print(dumps(rec))
        return 0
    print(f"{study.name}: {inner.kind.replace('_', ' ')} of {inner.n_factors} factors, {inner.n_runs} runs, "
          f"crossed with {study.noise_name} ({', '.join(study.noise_levels)}) -> {design.n_runs} runs")
    if inner.generators:
        print("generators:       " + ", ".join(f"{g} = {w}" for g, w in inner.generators_named.items()))
        print("defining relation: I = " + " = ".join(inner.word_names(w) for w in inner.defining_relation))
    if note:
        print(f"resolution:       none: {note}")
    else:
        asked = f"; {roman(requested)} asked" if requested and requested != inner.resolution else ""
        print(f"resolution:       {roman(inner.resolution)} (shortest word of the defining relation, verified "
              f"from the design matrix{asked})")
    chains = {k: v for k, v in inner.aliases.items() if v}
    if chains:
        print("alias chains (up to two-factor interactions):")
        for k, v in chains.items():
            print(f"  {k} = " + " = ".join(v))
    else:
        print("no main effect or two-factor interaction is aliased with another of order <= 2")
    for f in study.factors:
        print(f"  {f.name}: {f.label}; {f.display(f.low):g} .. {f.display(f.high):g} {f.unit} -> {f.parameter}")
    if args.out is not None:
        print(f"wrote {args.out}")
    return 0
