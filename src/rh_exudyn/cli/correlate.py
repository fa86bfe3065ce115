"""``rh-exudyn correlate``: analytic against simulated handling metrics over a study's
design space (the paper's Table 1, at the baseline, the axial points and N
Latin-hypercube points, every noise level)."""

from __future__ import annotations

import sys

from rh_exudyn.cli._common import atomic_output_dir, dumps
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.report import handling as report
from rh_exudyn.study import correlate as corr
from rh_exudyn.study.pipeline import load_study


def register(sub) -> None:
    p = sub.add_parser(
        "correlate",
        help="correlate the analytic handling metrics with the multibody virtual tests over a study's factors",
        description="Run the ISO 4138 ramp and the ISO 7401 sweep on the Exudyn handling model at the "
                    "study's baseline, its 2k axial points and N Latin-hypercube points (seeded by the "
                    "study's design seed), at every noise level, and compare with the analytic metrics "
                    "(eq. 11, Pearson, Spearman).  Writes DIR/correlation.csv, DIR/correlation.md and "
                    "DIR/scatter_<metric>.png.  See docs/handling.md.")
    p.add_argument("study", metavar="STUDY", help="study file (schema rh-exudyn/study) or a bundled name")
    p.add_argument("--out", metavar="DIR", required=True)
    p.add_argument("--points", type=int, default=40, metavar="N", help="Latin-hypercube points (default 40)")
    p.add_argument("--workers", type=int, default=None, help="parallel processes (default: all cores)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    if not 0 <= args.points <= corr.MAX_POINTS:
        raise SpecError(f"expected --points >= 0 and <= {corr.MAX_POINTS}, found {args.points}", key="--points")
    if args.workers is not None and args.workers < 1:
        raise SpecError(f"expected --workers >= 1, found {args.workers}", key="--workers")
    study = load_study(args.study)
    with atomic_output_dir(args.out) as tmp:  # a bad --out is refused before any run
        rows, summary = corr.correlate_study(study, args.points, workers=args.workers)
        if summary["failures"] == summary["runs"]:
            first = next(r for r in rows)
            raise SimulationError(f"every run failed; the first: {first['error']}", study.path)
        report.write_correlation_csv(f"{tmp}/correlation.csv", rows, summary["factors"], corr.METRICS,
                                     corr.ALTERNATIVES)
        with open(f"{tmp}/correlation.md", "w") as fh:
            fh.write(report.correlation_markdown(rows, summary))
        report.write_scatter_plots(rows, tmp)
    if args.json:
        print(dumps({"metrics": {k: {n: v for n, v in s.items() if n != "n"} for k, s in summary["metrics"].items()},
                     "points": summary["points"], "runs": summary["runs"], "failures": summary["failures"],
                     "alternatives": summary["alternatives"],
                     "roll_gradient_model": summary["roll_gradient_model"],
                     "frequency_response_model": summary["frequency_response_model"]}))
    else:
        print(report.correlation_markdown(rows, summary))
    if summary["failures"]:
        print(f"{summary['failures']} of {summary['runs']} runs failed (listed in correlation.md)", file=sys.stderr)
    return 0
