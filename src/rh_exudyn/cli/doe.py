"""``rh-exudyn doe``: run the study's design in batch (all cores, serial or Dask).

Exit status: 0 when the batch finished (some runs may have failed: their rows say why),
2 on bad input or a folder that cannot be resumed or is locked by another batch, 3 when
every run failed or a pool worker died, 130 when interrupted (finished rows are kept).
"""

from __future__ import annotations

import sys

from rh_exudyn.cli._common import output_path
from rh_exudyn.errors import SpecError
from rh_exudyn.study.batch import EXECUTORS
from rh_exudyn.study.pipeline import execute, load_study


def register(sub) -> None:
    p = sub.add_parser("doe", help="run the study's design in batch, writing results.csv as runs finish",
                       description="Evaluate every run of the study's design (the ride events the grading needs "
                                   "+ handling at the run's ballast) and append each finished run to "
                                   "DIR/results.csv.")
    add_batch_arguments(p)
    p.set_defaults(func=run)


def add_batch_arguments(p) -> None:
    """STUDY, --out and the execution options shared by ``doe`` and ``study``."""
    p.add_argument("study", metavar="STUDY")
    p.add_argument("--out", metavar="DIR", required=True)
    p.add_argument("--workers", type=int, default=None, help="parallel workers (default: all cores; never more "
                   "than the cores or the runs left)")
    p.add_argument("--executor", choices=EXECUTORS, default="process", help="default: a local process pool")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler (with --executor dask); "
                   "without it a LocalCluster is started")
    p.add_argument("--resume", action="store_true", help="continue exactly this study's batch in DIR, running "
                   "only the runs not yet in DIR/results.csv (refused if the manifest, the inputs or the file "
                   "do not allow it)")
    p.add_argument("--retry-failed", action="store_true",
                   help="with --resume: run the failed runs again (their rows move to results.failed.csv beside "
                        "each results.csv; a run that failed for a cause since removed, such as a killed worker "
                        "or a full disk, then completes)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def retry_failed(args, out, command: str) -> None:
    """``--retry-failed``: check it goes with ``--resume`` and set the failed rows aside."""
    if not getattr(args, "retry_failed", False):
        return
    if not args.resume:
        raise SpecError("expected --retry-failed with --resume (it runs a folder's failed runs again)",
                        key="--retry-failed")
    from rh_exudyn.study.results import FAILED_FILE, set_failed_aside

    n = set_failed_aside(out)
    print(f"rh-exudyn {command}: {n} failed run(s) set aside in {FAILED_FILE} beside their results.csv; they run "
          f"again", file=sys.stderr)


def run(args) -> int:
    study = load_study(args.study)
    retry_failed(args, output_path(args.out), "doe")
    _, _, s = execute(study, output_path(args.out), workers=args.workers, executor=args.executor, scheduler=args.scheduler,
                      resume=args.resume, quiet=args.quiet)
    print(f"{s['runs']} runs: {s['run_now']} run now, {s['skipped']} already done, {s['failures']} failed; "
          f"{s['wall_time']:.1f} s wall on {s['workers']} worker(s)", file=sys.stdout)
    print(f"results: {s['results']}\nmanifest: {s['manifest']}")
    return 0
