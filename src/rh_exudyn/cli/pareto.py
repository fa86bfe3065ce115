"""``rh-exudyn pareto``: the ride-handling trade-off front of a study's results folder.

Surfaces of f_ride and f_handling are fitted to RESULTS_DIR/results.csv, the front is
swept on them (:mod:`rh_exudyn.study.pareto`), some front points, the baseline and the
optimum are simulated, and DIR gets ``pareto.json``, ``pareto.md``, the plot and the
runs (``pareto/results.csv``).  Text and plot: :mod:`rh_exudyn.report.analyses`.
"""

from __future__ import annotations

from pathlib import Path

from rh_exudyn.cli._analysis import add_folder_arguments, refined_optimum, run_options
from rh_exudyn.cli._common import atomic_output_dir, dumps
from rh_exudyn.errors import SpecError
from rh_exudyn.report import analyses as text
from rh_exudyn.report import html as html_report
from rh_exudyn.study import analyses
from rh_exudyn.study.baseline import car_coded
from rh_exudyn.study.threads import single_threaded_blas


def register(sub) -> None:
    p = sub.add_parser("pareto", help="trade-off front of f_ride and f_handling on a results folder",
                       description="Fit f_ride and f_handling surfaces to RESULTS_DIR/results.csv, find the "
                                   "non-dominated designs by a sweep of eq. 13's weights, simulate some of them "
                                   "and write DIR/pareto.json, DIR/pareto.md and the plot.")
    add_folder_arguments(p, out_required=True, simulates=True)
    p.add_argument("--confirm", type=int, default=5, metavar="N",
                   help="front points to simulate, with the baseline and the optimum (default 5; 0: none)")
    p.set_defaults(func=run)


@single_threaded_blas()
def run(args) -> int:
    if args.confirm < 0:
        raise SpecError(f"expected --confirm >= 0, found {args.confirm}", key="--confirm")
    opts = run_options(args)
    study, sctx = analyses.load_folder(args.results_dir)
    results = Path(args.results_dir) / "results.csv"
    surfs = analyses.surfaces(study, results)
    best = refined_optimum(args.results_dir)
    if best is None:
        from rh_exudyn.study.optimise import maximise

        best = maximise(surfs[study.response], study.noise_name, criterion=study.criterion, k=study.k,
                        seed=study.seed).coded
    if Path(args.out).resolve() == Path(args.results_dir).resolve():
        raise SpecError("expected an output folder other than the results folder it reads", key="--out")
    with atomic_output_dir(args.out, owned=("pareto", "pareto.json", "pareto.md", html_report.PAGE,
                                            text.FRONT_PLOT)) as tmp:
        car = car_coded(sctx.vehicle, study.factors)  # the baseline is the car as given
        stage = analyses.pareto(sctx, surfs, tmp, opts, n_confirm=args.confirm, results_csv=results,
                                anchors={"baseline": car, "optimum": best},
                                known={"baseline": None if any(car.values()) else analyses.centre_means(results)})
        plot = None if args.no_plots else text.front_plot(tmp, study, stage.record, stage.designs,
                                                          stage.anchors.get("baseline"), stage.anchors.get("optimum"))
        (tmp / "pareto.json").write_text(dumps(stage.record) + "\n")
        (tmp / "pareto.md").write_text("\n".join(text.pareto_section(study, stage.record, plot)))
        html_report.write_report(tmp, markdown_file="pareto.md", results_dir=args.results_dir,
                                 title=f"rh-exudyn pareto: {study.name}", loaded=(study, sctx),
                                 front=stage.record["front"], anchors=stage.record["anchors"])
    print(dumps(stage.record) if args.json else text.pareto_console(stage.record))
    return 0
