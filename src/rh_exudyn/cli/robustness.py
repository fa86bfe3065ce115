"""``rh-exudyn robustness``: production tolerances at the baseline and the optimum of a
study's results folder (surface Monte Carlo, a few simulated samples, the robust optimum).
Text and plot: :mod:`rh_exudyn.report.analyses`."""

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
from rh_exudyn.study.optimise import maximise


def register(sub) -> None:
    p = sub.add_parser("robustness", help="production tolerances at the baseline and the optimum of a results folder",
                       description="Monte Carlo of the study file's tolerances on the response surface of "
                                   "RESULTS_DIR/results.csv at the baseline and the optimum (the refined one of "
                                   "study.json when present), simulated samples as a check, and the robust "
                                   "optimum (mean - k std over ballast and tolerances).")
    add_folder_arguments(p, out_required=True, simulates=True)
    p.add_argument("--samples", type=int, default=4000, metavar="N", help="Monte Carlo samples (default 4000)")
    p.add_argument("--simulate", type=int, default=4, metavar="N",
                   help="scattered samples of each design to simulate as a check (default 4); the robust "
                        "optimum's nominal design is simulated as well")
    p.set_defaults(func=run)


@single_threaded_blas()
def run(args) -> int:
    if not 10 <= args.samples <= 1_000_000:
        raise SpecError(f"expected a number of samples in [10, 1000000], found {args.samples}", key="--samples")
    if args.simulate < 0:
        raise SpecError(f"expected --simulate >= 0, found {args.simulate}", key="--simulate")
    opts = run_options(args)
    study, sctx = analyses.load_folder(args.results_dir)
    if not study.tolerances:
        raise SpecError("expected a tolerances section (factor, value, distribution) in the study file, found none",
                        study.path, "tolerances")
    results = Path(args.results_dir) / "results.csv"
    surface = analyses.surfaces(study, results, responses=())[study.response]
    best = refined_optimum(args.results_dir)
    if best is None:
        best = maximise(surface, study.noise_name, criterion=study.criterion, k=study.k, seed=study.seed).coded
    if Path(args.out).resolve() == Path(args.results_dir).resolve():
        raise SpecError("expected an output folder other than the results folder it reads", key="--out")
    with atomic_output_dir(args.out, owned=("robustness", "baseline", "robustness.json", "robustness.md", html_report.PAGE, text.TOLERANCE_PLOT)) as tmp:
        reference = analyses.baseline_values(sctx, args.results_dir, tmp, opts)
        nominal = maximise(surface, study.noise_name, criterion=study.criterion, k=study.k, seed=study.seed).coded
        car = car_coded(sctx.vehicle, study.factors)  # the baseline is the car as given
        stage = analyses.robustness(sctx, surface, {"baseline": car, "optimum": best}, reference, tmp, opts,
                                    nominal_optimum=nominal, n=args.samples, n_simulated=args.simulate)
        plot = None if args.no_plots else text.tolerance_plot(tmp, study, stage)
        (tmp / "robustness.json").write_text(dumps(stage.record) + "\n")
        (tmp / "robustness.md").write_text("\n".join(text.robustness_section(study, stage.record, plot)))
        html_report.write_report(tmp, markdown_file="robustness.md", results_dir=args.results_dir,
                                 title=f"rh-exudyn robustness: {study.name}",
                                 loaded=(study, sctx))
    print(dumps(stage.record) if args.json else text.robustness_console(stage.record))
    return 0
