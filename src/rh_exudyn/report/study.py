"""Study report: the text of ``rh-exudyn study`` (console summary, ``report.md``) and its plots.

This module owns what the study command prints and writes besides the raw results: the
JSON summary (``study.json``), the markdown report with the paper's Tables 4-6 and the
confirmation runs, and the PNG plots of :mod:`rh_exudyn.report.plots`.  It reads a
:class:`rh_exudyn.study.pipeline.StudyResult`; it runs nothing.
"""

from __future__ import annotations

from pathlib import Path

from rh_exudyn.errors import SpecError
from rh_exudyn.report import analyses as sections
from rh_exudyn.report import beyond_box as beyond_text
from rh_exudyn.report import plots
from rh_exudyn.report import recommendation as rec_text
from rh_exudyn.report.plots import markdown_table
from rh_exudyn.study.optimise import format_table6
from rh_exudyn.study.pipeline import inner_design
from rh_exudyn.study.rsm import format_table4, format_table5, table4

PLOT_FILES = {"pareto": "pareto.png", "fit": "predicted_vs_simulated.png", "main": "main_effects.png",
              "noise": "noise_interactions.png"}


def factor_labels(study) -> dict[str, str]:
    """Factor name -> label, the noise factor with its two levels."""
    labels = {f.name: f.label for f in study.factors}
    noise = study.noise_name
    labels[noise] = f"{noise} (noise: {study.noise_levels[0]} -1, {study.noise_levels[1]} +1)"
    return labels


def summary(res, surface_record: dict) -> dict:
    """The ``study.json`` object of a study result (``surface_record``: the surface's JSON object)."""
    study, opt, base, curv = res.study, res.optimum, res.baseline, res.first_curvature
    natural = {f.name: f.display(f.natural(opt.coded.get(f.name, 0.0))) for f in study.factors}
    return {
        "study": study.name, "response": study.response, "runs": res.batch["runs"],
        "failures": res.batch["failures"], "augmented_with_axial_points": res.augmented,
        "curvature": None if curv is None else {"estimate": curv.estimate, "std_error": curv.std_error,
                                                "t": curv.t, "p_value": curv.p_value,
                                                "significant": curv.significant},
        "batch_wall_time": res.times["batch"], "confirmation_wall_time": res.times["confirmation"],
        "total_wall_time": res.times["total"], "stage_wall_time": dict(res.times),
        "surface": surface_record,
        "optimum": {"coded": opt.coded, "natural": natural, "criterion": opt.criterion,
                    "robust": opt.criterion,  # the old key, beside the new one
                    "predicted": opt.objective,
                    "predicted_per_noise": dict(zip(study.noise_levels, opt.per_noise.values()))},
        "baseline": dict(res.baseline_record or {}, predicted=base.objective,
                         predicted_per_noise=dict(zip(study.noise_levels, base.per_noise.values()))),
        "recommendation": res.recommendation,
        "flags": res.flags or [],
        "runs_per_stage": res.runs_per_stage or {},
        "confirmation": res.confirmation,
        "refinement": None if res.refinement is None else res.refinement.record,
        "pareto": None if res.pareto is None else res.pareto.record,
        "sensitivity": res.sensitivity,
        "robustness": None if res.robustness is None else res.robustness.record,
        "beyond_box": None if res.beyond_box is None else res.beyond_box.record,
    }


def _held_at(study) -> tuple[dict[str, float], str]:
    """Where the main-effects plot holds the other factors: the car's own values (coded, clipped
    to the box) when its vehicle file reads, else the box centre; and the words for the title."""
    try:
        from rh_exudyn.files.vehicle import load_vehicle
        from rh_exudyn.study.baseline import car_coded

        coded = car_coded(load_vehicle(study.vehicle_path), study.factors)
    except (SpecError, OSError, KeyError, ValueError, AttributeError):  # no vehicle at hand: the box centre
        return {}, "the other factors at the box centre"
    clipped = {k: float(min(1.0, max(-1.0, v))) for k, v in coded.items()}
    outside = any(abs(v - clipped[k]) > 1e-9 for k, v in coded.items())
    return clipped, ("the other factors at the car's values" + (" (clipped to the box)" if outside else ""))


def write_plots(out: Path, res) -> dict[str, str]:
    """The surface plots of a study into ``out``; returns plot key -> file name."""
    surface, table, study = res.surface, res.table, res.study
    factors = list(study.factors)
    noise, levels = study.noise_name, tuple(study.noise_levels)
    names = list(table.factors)
    plots.pareto_plot(surface, out / PLOT_FILES["pareto"], factors, noise)
    noise_col = table.X[:, names.index(noise)] if noise in names else None
    plots.predicted_vs_simulated_plot(table.y, surface.predict(table.X), out / PLOT_FILES["fit"], surface.response,
                                      noise_col, levels)
    at, at_text = _held_at(study)
    plots.main_effects_plot(surface, factors, noise, levels, out / PLOT_FILES["main"], at=at, at_text=at_text,
                            X=table.X, y=table.y)
    files = dict(PLOT_FILES)
    if noise in names:  # (a study always has its noise factor in the table)
        plots.noise_interactions_plot(table.X, table.y, names, factors, noise, levels, surface.response,
                                      out / PLOT_FILES["noise"])
    if res.pareto is not None:
        files["front"] = sections.front_plot(out, study, res.pareto.record, res.pareto.designs,
                                             res.pareto.anchors.get("baseline"), res.pareto.anchors.get("optimum"))
    if res.sensitivity is not None:
        files["sobol"] = sections.sobol_plot(out, res.sensitivity, study)
    if res.robustness is not None:
        files["tolerance"] = sections.tolerance_plot(out, study, res.robustness)
    if res.beyond_box is not None:
        path = beyond_text.path_plot(out, res.study, res.beyond_box.record)
        if path:
            files["beyond_box"] = path
    return files


def console_text(res, summ: dict, out: Path) -> str:
    """What ``rh-exudyn study`` prints."""
    study, surface, opt, conf, curv = res.study, res.surface, res.optimum, res.confirmation, res.first_curvature
    labels = factor_labels(study)
    natural = summ["optimum"]["natural"]
    pred_levels = list(opt.per_noise.values())
    lines = []
    if summ.get("recommendation"):
        lines += rec_text.console_lines(summ, study) + [""]
    lines += [format_table4(surface, labels), format_table5(surface), format_table6(res.table6, study.response)]
    if curv is not None:
        lines.append(f"curvature check (centre points): factorial - centre mean {curv.estimate:+.3f} "
                     f"(p = {curv.p_value:.3g}): {'significant' if curv.significant else 'not significant'}"
                     + ("; axial points added (face-centred composite) and quadratic terms fitted"
                        if res.augmented else ""))
    lines.append("")
    lines.append(f"surface optimum ({opt.criterion} over {study.noise_name}): " + ", ".join(
        f"{f.name} = {opt.coded.get(f.name, 0.0):+.2f} ({natural[f.name]:.4g} {f.unit})" for f in study.factors))
    lines.append(f"confirmation (simulated {study.response}):")
    for i, level in enumerate(study.noise_levels):
        lines.append(f"  {level:12s} car {conf['baseline'][level]:.3f}   surface optimum {conf['optimum'][level]:.3f} "
                     f"(surface predicted {pred_levels[i]:.3f})")
    lines.append(f"  mean         car {conf['baseline_mean']:.3f}   surface optimum {conf['optimum_mean']:.3f}   "
                 f"gain {conf['gain']:+.3f}{_percent(conf['gain_percent'])}")
    if res.direct is not None:
        d = conf["direct"]
        lines.append(f"direct search on the simulation ({d['evaluations']} evaluations from the surface optimum): "
                     f"best simulated mean {d['simulated_mean']:.3f}, gain {d['gain_over_baseline']:+.3f} over the "
                     "baseline; " + ", ".join(f"{k} = {v:+.2f}" for k, v in d["coded"].items()))
    if res.refinement is not None:
        ref = res.refinement.record
        lines.append(f"refinement: {len(ref['rounds'])} rounds, {ref['runs']} runs, stop: {ref['stop']}; refined "
                     f"optimum simulated {ref['best']['confirmed']:.3f} (predicted {ref['best']['predicted']:.3f}); "
                     f"confirmed gain {ref['gain']:+.3f} in the {_criterion(study)}, "
                     + ", ".join(f"{lv} {g:+.3f}" for lv, g in ref["gain_per_noise"].items()))
        if ref["worse_than_baseline"]:
            lines.append("WARNING: the optimum is worse than the baseline at " + ", ".join(ref["worse_than_baseline"]))
    if res.beyond_box is not None:
        lines.append(beyond_text.console(res.beyond_box.record))
    if res.pareto is not None:
        lines.append(sections.pareto_console(res.pareto.record))
    if res.sensitivity is not None:
        lines.append(sections.sensitivity_console(res.sensitivity))
    if res.robustness is not None:
        lines.append(sections.robustness_console(res.robustness.record))
    lines.append(f"{_runs_words(res, summ)}, batch {res.times['batch']:.1f} s, "
                 f"total {res.times['total']:.1f} s wall; report: {out / 'report.md'}")
    return "\n".join(lines)


#: the stages of ``stage_wall_time`` in the order they run, with what each one is
STAGE_WORDS = (("batch", "batch (the design's runs, axial points included)"),
               ("confirmation", "confirmation runs"), ("refinement", "refinement rounds"),
               ("pareto", "trade-off front"), ("sensitivity", "Sobol indices"), ("robustness", "tolerances"))


def stage_times(summ: dict) -> list[str]:
    """The wall time of each stage of this run (``study.json`` ``stage_wall_time``), as a sentence."""
    times = summ.get("stage_wall_time") or {}
    parts = [f"{words} {times[key]:.1f} s" for key, words in STAGE_WORDS if times.get(key) is not None]
    if not parts:
        return []
    total = times.get("total")
    return ["Wall time by stage: " + ", ".join(parts) + (f"; total {total:.1f} s" if total is not None else "")
            + " (this run's own time: a resumed study counts only what it ran again).", ""]


def report_markdown(res, summ: dict, plot_files: dict[str, str]) -> str:
    """The text of ``report.md``."""
    study, design, batch, surface, opt, t6 = res.study, res.design, res.batch, res.surface, res.optimum, res.table6
    labels = factor_labels(study)
    inner = inner_design(study)
    lines = [f"# {study.name}: ride and handling study", ""]
    if summ.get("recommendation"):
        lines += rec_text.markdown(summ, study)
    lines += [f"Study file `{study.path}`; response `{study.response}`; {_runs_words(res, summ)}; "
              f"batch {summ['batch_wall_time']:.1f} s, total {summ['total_wall_time']:.1f} s wall.", ""]
    handling = getattr(study, "handling", "analytic")
    how = ("the analytic metrics of the paper's section 2.2" if handling == "analytic" else
           "the multibody virtual tests (ISO 4138 ramp, ISO 7401 sweep) of every evaluated design")
    per_run = summ["batch_wall_time"] / batch["runs"] if batch["runs"] else float("nan")
    lines += [f"Handling: `{handling}`, {how}; the batch took {per_run:.2f} s of wall time per evaluation.", ""]
    lines += stage_times(summ)
    lines += ["## Factors", ""]
    lines.append(markdown_table(["factor", "description", "low", "high", "unit", "vehicle parameter"], [
        [f.name, f.label, f"{f.display(f.low):g}", f"{f.display(f.high):g}", f.unit, f"`{f.parameter}`"]
        for f in study.factors]))
    lines += ["", f"Noise factor `{study.noise_name}`: {study.noise_levels[0]} (coded -1), "
                  f"{study.noise_levels[1]} (coded +1).", "", "## Design", "",
              f"{inner.kind.replace('_', ' ')}, {inner.n_runs} runs, crossed with the noise factor: "
              f"{design.n_runs} runs. Resolution {inner.resolution} (verified from the design matrix)."
              + (f" Augmented with the {2 * len(study.factors)} axial points at each ballast "
                 f"({batch['runs'] - design.n_runs} runs, a face-centred composite) after the curvature check."
                 if res.augmented else "")]
    if inner.generators:
        lines.append("Generators: " + ", ".join(f"{g} = {w}" for g, w in inner.generators_named.items()) + ". ")
        lines.append("Defining relation: I = " + " = ".join(inner.word_names(w) for w in inner.defining_relation)
                     + ".")
    lines += ["", "## Table 4: response-surface terms (coded units, largest first)", ""]
    rows = [[("Intercept" if t == "Intercept" else f"`{t}`"), _describe(t, labels), c, p]
            for t, c, p in table4(surface)]
    lines.append(markdown_table(["term", "meaning", "coefficient", "p-value"], rows))
    acc = surface.accuracy
    lines += ["", f"R^2 = {surface.r2:.4f}, adjusted R^2 = {surface.r2_adj:.4f}, predicted R^2 (PRESS) = "
                  f"{surface.r2_pred:.4f}; {surface.residual_df} residual degrees of freedom; significance by "
                  f"{surface.significance}, alpha = {study.alpha:g}.", "",
              "## Table 5: accuracy of the surface against the simulated runs", "",
              markdown_table(["check", "value"], [
                  ["mean absolute difference", acc["mean_abs"]],
                  ["largest positive difference (surface > simulation)", acc["max_pos"]],
                  ["largest negative difference (surface < simulation)", acc["max_neg"]]]),
              ""]
    curv = res.first_curvature
    if curv is not None:
        if curv.significant and res.augmented:
            verdict = ("significant: a bilinear surface cannot place the optimum, so the 2k axial points were "
                       "run at every ballast (the design became a face-centred composite) and the surface below "
                       "includes the estimable pure quadratic terms")
        elif curv.significant:
            verdict = ("significant: the bilinear surface misses curvature and its optimum is a first guess; "
                       "set design.augment (or use the face-centred composite design) for quadratic terms")
        else:
            verdict = "not significant at this alpha: the bilinear surface is adequate at the centre"
        lines += ["## Curvature check (centre points)", "",
                  f"Mean of the factorial runs minus mean of the {curv.n_centre} centre runs: {curv.estimate:+.4f} "
                  f"(standard error {curv.std_error:.4f}, t = {curv.t:.2f}, p = {curv.p_value:.3g}, "
                  f"{curv.df} df): {verdict}.", ""]
    lines += ["## Table 6: predicted response at each ballast", ""]
    levels = list(t6[0]["per_noise"])
    lines.append(markdown_table(["design"] + [f"{study.noise_levels[i]} ({lv})" for i, lv in enumerate(levels)]
                                + ["mean", "worst"],
                                [[r["design"]] + [r["per_noise"][lv] for lv in levels] + [r["mean"], r["worst"]]
                                 for r in t6]))
    lines += ["", f"## Surface optimum ({opt.criterion} over {study.noise_name}, found at a {opt.source})", ""]
    lines.append(markdown_table(["factor", "coded", "natural", "unit"], [
        [f.name, opt.coded.get(f.name, 0.0), summ["optimum"]["natural"][f.name], f.unit] for f in study.factors]))
    conf = summ["confirmation"]
    lines += ["", "## Confirmation runs (simulated) against the surface", ""]
    crow = []
    for level in study.noise_levels:
        crow.append([level, summ["baseline"]["predicted_per_noise"][level], conf["baseline"][level],
                     summ["optimum"]["predicted_per_noise"][level], conf["optimum"][level]])
    crow.append(["mean", summ["baseline"]["predicted"] if opt.criterion == "mean" else float("nan"),
                 conf["baseline_mean"], opt.objective if opt.criterion == "mean" else float("nan"),
                 conf["optimum_mean"]])
    lines.append(markdown_table(["ballast", "car predicted", "car simulated", "surface optimum predicted",
                                 "surface optimum simulated"], crow))
    lines += ["", f"Gain of the surface optimum over the car (simulated, mean over ballasts): {conf['gain']:+.3f}"
                  f"{_percent(conf['gain_percent'])}. The paper gained about 0.6 on 7.3 (+8 %).", ""]
    if "direct" in conf:
        d = conf["direct"]
        lines += ["## Direct search on the simulation", "",
                  f"A bounded Powell search on the simulated mean over the ballasts, started at the surface's "
                  f"optimum, used {d['evaluations']} evaluations ({d['wall_time']:.0f} s): best simulated mean "
                  f"{d['simulated_mean']:.3f}, a gain of {d['gain_over_baseline']:+.3f} over the baseline, at "
                  + ", ".join(f"{k} = {v:+.2f}" for k, v in d["coded"].items()) + " (coded).", ""]
    if res.refinement is not None:
        lines += sections.refinement_section(study, res.refinement.record)
    if res.beyond_box is not None:
        lines += beyond_text.section(study, res.beyond_box.record, plot_files.get("beyond_box"))
    if res.pareto is not None:
        lines += sections.pareto_section(study, res.pareto.record, plot_files.get("front"))
    if res.sensitivity is not None:
        lines += sections.sensitivity_section(study, res.sensitivity, plot_files.get("sobol"))
    if res.robustness is not None:
        best = res.refinement.record["best"]["confirmed"] if res.refinement is not None else None
        lines += sections.robustness_section(study, res.robustness.record, plot_files.get("tolerance"), best)
    if plot_files:
        lines += ["## Plots", ""]
        for title, key in (("Pareto of coefficients", "pareto"), ("Surface vs simulation", "fit"),
                           ("Main effects", "main"), ("Ballast interactions", "noise")):
            lines.append(f"![{title}]({plot_files[key]})")
            lines.append("")
    lines += ["Files: `results.csv` (one row per run), `manifest.json` (versions, input hashes, design), "
              "`study.json` (these numbers)."]
    return "\n".join(lines) + "\n"


def _percent(value: float | None) -> str:
    """`` (+19.4 %)`` of a gain in percent (:func:`rh_exudyn.study.optimise.gain_percent`); nothing
    when it is undefined (a baseline of 0)."""
    return "" if value is None else f" ({value:+.1f} %)"


def _criterion(study) -> str:
    """The study's criterion over the noise levels, in words (the refinement's gain is in it)."""
    return {"mean": "mean", "worst": "worst level",
            "mean-kstd": f"mean - {study.k:g} std"}.get(study.criterion, study.criterion) + " over the noise levels"


def _runs_words(res, summ: dict) -> str:
    """The run count over every stage, failures per stage (never "0 failed" when a stage failed)."""
    stages = summ.get("runs_per_stage") or {}
    if not stages:
        return f"{res.batch['runs']} runs ({res.batch['failures']} failed)"
    return rec_text.run_count(stages)[2]


def _describe(term: str, labels: dict[str, str]) -> str:
    if term == "Intercept":
        return "mean response"
    parts = term.split(":")
    if len(parts) == 1 and parts[0].endswith("^2"):
        return f"curvature of {labels.get(parts[0][:-2], parts[0][:-2])}"
    return " x ".join(labels.get(p, p) for p in parts)
