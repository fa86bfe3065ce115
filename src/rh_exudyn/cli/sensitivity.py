"""``rh-exudyn sensitivity``: Sobol indices of f_optimisation, f_ride and f_handling on the
surfaces of a study's results folder (no simulation; seconds).  Text and plot:
:mod:`rh_exudyn.report.analyses`."""

from __future__ import annotations

import sys
from pathlib import Path

from rh_exudyn.cli._analysis import add_folder_arguments
from rh_exudyn.cli._common import atomic_output_dir, dumps
from rh_exudyn.errors import SpecError
from rh_exudyn.report import analyses as text
from rh_exudyn.report import html as html_report
from rh_exudyn.study import analyses
from rh_exudyn.study.threads import single_threaded_blas


def register(sub) -> None:
    p = sub.add_parser("sensitivity", help="Sobol indices of the responses on the surfaces of a results folder",
                       description="First-order and total Sobol indices (SALib, bootstrap intervals) of "
                                   "f_optimisation, f_ride and f_handling over the factor box, per ballast and "
                                   "in the mean, on the surfaces fitted to RESULTS_DIR/results.csv.")
    add_folder_arguments(p, out_required=False, simulates=False)
    p.add_argument("--samples", type=int, default=1024, metavar="N",
                   help="base sample size (power of 2; N (k + 2) surface evaluations; default 1024)")
    p.set_defaults(func=run)


#: base samples of the Sobol design (Saltelli); with 2 or 4 the estimates broke their own bounds
#: (ST < S1, sum S1 > 1) on the mini study, from 16 on they held: 64 keeps a margin
MIN_SOBOL_SAMPLES = 64
#: beyond this the sample matrices need gigabytes
MAX_SOBOL_SAMPLES = 2**16


@single_threaded_blas()
def run(args) -> int:
    if not MIN_SOBOL_SAMPLES <= args.samples <= MAX_SOBOL_SAMPLES or args.samples & (args.samples - 1):
        # below 64 base samples the estimates break their own bounds (ST < S1, sum S1 > 1)
        raise SpecError(f"expected a power of 2 in [{MIN_SOBOL_SAMPLES}, {MAX_SOBOL_SAMPLES}], found "
                        f"{args.samples}", key="--samples")
    if args.out and Path(args.out).resolve() == Path(args.results_dir).resolve():
        raise SpecError("expected an output folder other than the results folder it reads", key="--out")
    study, sctx = analyses.load_folder(args.results_dir)
    surfs = analyses.surfaces(study, Path(args.results_dir) / "results.csv")
    notes: list[str] = []
    sens = analyses.sensitivity(study, surfs, n=args.samples, results_csv=Path(args.results_dir) / "results.csv",
                                notes=notes)
    for note in notes:
        print(f"rh-exudyn sensitivity: note: {note}", file=sys.stderr)
    if args.out:
        with atomic_output_dir(args.out) as tmp:
            plot = None if args.no_plots else text.sobol_plot(tmp, sens, study)
            (tmp / "sensitivity.json").write_text(dumps({"sensitivity": sens, "notes": notes}) + "\n")
            (tmp / "sensitivity.md").write_text("\n".join(text.sensitivity_section(study, sens, plot)))
            html_report.write_report(tmp, markdown_file="sensitivity.md", results_dir=args.results_dir,
                                     title=f"rh-exudyn sensitivity: {study.name}",
                                     loaded=(study, sctx))
    print(dumps({"sensitivity": sens, "notes": notes}) if args.json else text.sensitivity_console(sens))
    return 0
