"""Arguments and loading shared by the analysis commands on a results folder
(``pareto``, ``sensitivity``, ``robustness``)."""

from __future__ import annotations

import json
from pathlib import Path

from rh_exudyn.study.batch import EXECUTORS


def add_folder_arguments(p, *, out_required: bool, simulates: bool) -> None:
    """RESULTS_DIR, --out, --json and (for commands that simulate) the batch options."""
    p.add_argument("results_dir", metavar="RESULTS_DIR",
                   help="a study's results folder (results.csv and manifest.json, from 'study' or 'doe')")
    p.add_argument("--out", metavar="DIR", required=out_required,
                   help="write the JSON, the markdown section and the plot here"
                        + ("" if out_required else " (default: print only)"))
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plot")
    if simulates:
        p.add_argument("--workers", type=int, default=None, help="parallel workers (default: all cores)")
        p.add_argument("--executor", choices=EXECUTORS, default="process", help="default: a local process pool")
        p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler (with --executor dask)")
        p.add_argument("--quiet", action="store_true", help="no progress bar")


def run_options(args):
    from rh_exudyn.errors import SpecError
    from rh_exudyn.study.analyses import RunOptions

    if args.workers is not None and args.workers < 1:
        raise SpecError(f"expected --workers >= 1, found {args.workers}", key="--workers")
    return RunOptions(workers=args.workers, executor=args.executor, scheduler=args.scheduler, quiet=args.quiet)


def refined_optimum(results_dir) -> dict | None:
    """The refined optimum (coded) that ``rh-exudyn study`` recorded in study.json, if any."""
    path = Path(results_dir) / "study.json"
    if not path.is_file():
        return None
    try:
        return dict(json.loads(path.read_text())["refinement"]["best"]["coded"])
    except (ValueError, KeyError, TypeError):
        return None
