"""``rh-exudyn study``: the whole study in one command.

design -> batch (results.csv, manifest.json) -> response surface (backward elimination,
Tables 4-5) -> robust optimum and Table 6 -> simulation of the car as given and of the
optimum at every noise level -> refinement and analyses -> one recommendation against
the car, with flags -> ``report.md`` with the tables and PNG plots.  The text and plots
come from :mod:`rh_exudyn.report.study`; a car value outside a factor's range is a
warning on stderr before any run.
"""

from __future__ import annotations

from pathlib import Path

from rh_exudyn.cli._common import dumps, output_path
from rh_exudyn.cli.doe import add_batch_arguments, retry_failed
from rh_exudyn.cli.rsm import surface_json
from rh_exudyn.errors import SpecError
from rh_exudyn.report import html as html_report
from rh_exudyn.report import study as study_report
from rh_exudyn.study.pipeline import load_study, run_study


def register(sub) -> None:
    p = sub.add_parser("study", help="design, batch, response surface, optimum, confirmation, one "
                                     "recommendation against the car, and report",
                       description="Run the study of STUDY end to end and write DIR/report.md, led by one "
                                   "recommendation against the car as given with its flags, with tables and "
                                   "plots (plus results.csv, manifest.json, study.json).")
    add_batch_arguments(p)
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--direct", type=int, default=0, metavar="N",
                   help="after the confirmation, search the simulation itself from the surface optimum "
                        "with at most N evaluations (each at every ballast; default 0: off)")
    p.add_argument("--refine", type=int, default=2, metavar="N",
                   help="at most N rounds of trust-region refinement of the optimum when the simulation falls "
                        "short of the prediction by more than the surface's error (default 2; 0: off)")
    p.add_argument("--no-analyses", action="store_true",
                   help="skip the trade-off front, the Sobol indices and the tolerance study")
    p.set_defaults(func=run)


def run(args) -> int:
    study = load_study(args.study)
    out = output_path(args.out)
    if args.direct < 0:
        raise SpecError(f"expected --direct >= 0 evaluations, got {args.direct}", key="--direct")
    if args.refine < 0:
        raise SpecError(f"expected --refine >= 0 rounds, found {args.refine}", key="--refine")
    retry_failed(args, out, "study")
    res = run_study(study, out, workers=args.workers, executor=args.executor, scheduler=args.scheduler,
                    resume=args.resume, quiet=args.quiet, direct_evaluations=args.direct, refine_rounds=args.refine,
                    analyses=not args.no_analyses)
    summary = study_report.summary(res, surface_json(res.surface, res.table))
    (out / "study.json").write_text(dumps(summary) + "\n")
    plot_files = {} if args.no_plots else study_report.write_plots(out, res)
    (out / "report.md").write_text(study_report.report_markdown(res, summary, plot_files))
    html_report.write_report(out)  # report.html beside report.md
    print(study_report.console_text(res, summary, out))
    return 0
