"""The analysis commands on a results folder, and bad input (no simulation: synthetic results)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError
from rh_exudyn.study import results

DATA = Path(__file__).resolve().parent / "data" / "mini"
NAMES = ["x2", "x4", "x7"]


def study_file(tmp_path, tolerances=None) -> Path:
    """The mini study (bundled files by name, its events by absolute path), with optional
    tolerances, in tmp_path."""
    raw = yaml.safe_load((DATA / "study.yaml").read_text())
    raw["events"] = [str((DATA / e).resolve()) for e in raw["events"]]
    if tolerances is not None:
        raw["tolerances"] = tolerances
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def results_folder(tmp_path, study: Path) -> Path:
    """A results folder of planted responses on a 3^3 grid x 2 ballasts:
    f_ride = 6 - (x7 - 0.5)^2 - 0.2 x2 - 0.3 b, f_handling = 7 - (x7 + 0.5)^2 + 0.4 x4 - 0.1 b,
    f_optimisation their mean (eq. 13 with equal weights)."""
    folder = tmp_path / "results"
    folder.mkdir()
    from rh_exudyn.study.pipeline import load_study

    factors = load_study(DATA / "study.yaml").factors  # the same factors, whatever the study's tolerances
    header = results.header(factors, "ballast", ["f_optimisation", "f_ride", "f_handling"])
    display = {f.name: results.display_column(f) for f in factors}
    rows, rid = [], 1
    for b, name in ((-1.0, "kerb_2front"), (1.0, "gvm")):
        for x2 in (-1.0, 0.0, 1.0):
            for x4 in (-1.0, 0.0, 1.0):
                for x7 in (-1.0, 0.0, 1.0):
                    r = 6 - (x7 - 0.5) ** 2 - 0.2 * x2 - 0.3 * b
                    h = 7 - (x7 + 0.5) ** 2 + 0.4 * x4 - 0.1 * b
                    row = {"run_id": rid, "std_order": rid, "ballast": name, "coded_x2": x2, "coded_x4": x4,
                           "coded_x7": x7, "coded_ballast": b, display["x2"]: 20 + 2 * x2,
                           display["x4"]: 20 + 2 * x4, display["x7"]: 20 * x7,
                           "f_optimisation": (r + h) / 2, "f_ride": r, "f_handling": h,
                           "status": "ok", "error": "", "wall_time": 0.0}
                    rows.append(row)
                    rid += 1
    with open(folder / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header)
        w.writeheader()
        w.writerows(rows)
    from rh_exudyn.study.batch import input_hashes
    from rh_exudyn.study.pipeline import load_study

    try:
        inputs = input_hashes(load_study(study).inputs())
    except SpecError:  # a bad study file: the command must refuse it when it loads the study
        inputs = {"study": {"path": str(study)}}
    (folder / "manifest.json").write_text(json.dumps({"inputs": inputs}))
    (folder / "study.json").write_text(json.dumps({"confirmation": {"baseline": {"kerb_2front": 6.6, "gvm": 6.1}}}))
    return folder


def test_sensitivity_command_json(tmp_path, capsys):
    folder = results_folder(tmp_path, study_file(tmp_path))
    assert main(["sensitivity", str(folder), "--json", "--samples", "1024", "--out", str(tmp_path / "s")]) == 0
    sens = json.loads(capsys.readouterr().out)["sensitivity"]
    # f_handling = -(x7 + 0.5)^2 + 0.4 x4 (+ ballast): additive, so S1 = ST; on U(-1, 1):
    # V[x7^2 + x7] = V[x7^2] + V[x7] = 4/45 + 1/3, V[0.4 x4] = 0.16/3 -> S1_x4 = 0.0533 / 0.4756 = 0.112
    h = sens["f_handling"]
    assert h["x4"]["S1"] == pytest.approx(0.16 / 3 / (4 / 45 + 1 / 3 + 0.16 / 3), abs=0.03)
    assert h["x2"]["ST"] == pytest.approx(0.0, abs=1e-6)
    for resp in ("f_optimisation", "f_ride", "f_handling"):
        for f in NAMES:
            entry = sens[resp][f]
            assert {"S1", "ST", "S1_conf", "ST_conf", "S1_interval", "ST_interval", "per_noise"} <= set(entry)
            assert entry["ST"] + entry["ST_conf"] >= entry["S1"] - entry["S1_conf"]
    assert (tmp_path / "s" / "sensitivity.json").is_file() and (tmp_path / "s" / "sobol_indices.png").is_file()


def test_pareto_command_front_json(tmp_path, capsys):
    folder = results_folder(tmp_path, study_file(tmp_path))
    out = tmp_path / "p"
    assert main(["pareto", str(folder), "--out", str(out), "--confirm", "0", "--json", "--no-plots"]) == 0
    front = json.loads(capsys.readouterr().out)["front"]
    assert len(front) >= 5
    for p in front:
        assert set(NAMES) == set(p["coded"]) == set(p["natural"])
        assert "confirmed" not in p  # nothing simulated with --confirm 0
        # planted truth: x2 = -1 and x4 = +1 are best for both objectives; x7 trades them off in [-0.5, 0.5]
        assert p["coded"]["x2"] == pytest.approx(-1.0, abs=1e-6)
        assert p["coded"]["x4"] == pytest.approx(1.0, abs=1e-6)
        assert -0.5 - 1e-6 <= p["coded"]["x7"] <= 0.5 + 1e-6
        assert p["natural"]["x2"] == pytest.approx(18.0, abs=1e-6)  # N/mm
    assert (out / "pareto.json").is_file() and (out / "pareto.md").is_file()


@pytest.mark.parametrize("tolerance, words", [
    ({"factor": "x9", "value": "1 %"}, "tolerances[0].factor: expected the name of a factor"),
    ({"factor": "x2", "value": "-1 N/mm", "distribution": "normal"},
     "tolerances[0].value: expected a standard deviation >= 0"),
    # +-3 mm on a bar of 18-22 mm: wider than the range
    ({"factor": "x4", "value": "3 mm", "distribution": "uniform"}, "tolerances[0].value: expected a tolerance within"),
])
def test_bad_tolerances_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, tolerance, words):
    study = study_file(tmp_path, [tolerance])
    folder = results_folder(tmp_path, study)
    out = tmp_path / "r"
    assert main(["robustness", str(folder), "--out", str(out), "--simulate", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1
    assert not out.exists()
    assert main(["design", str(study)]) == 2  # every loader of the study refuses it


def test_robustness_command_without_tolerances_is_bad_input(tmp_path, capsys):
    folder = results_folder(tmp_path, study_file(tmp_path))
    assert main(["robustness", str(folder), "--out", str(tmp_path / "r")]) == 2
    assert "expected a tolerances section" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_robustness_command_on_the_surface(tmp_path, capsys):
    study = study_file(tmp_path, [{"factor": "x7", "value": "10 %", "distribution": "uniform"}])
    folder = results_folder(tmp_path, study)
    out = tmp_path / "r"
    assert main(["robustness", str(folder), "--out", str(out), "--simulate", "0", "--json", "--samples", "2000"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["reference"] == pytest.approx(6.35)  # the baseline's simulated mean in study.json
    base = rec["designs"]["baseline"]["mean_over_noise"]
    # f_optimisation = (13 - (x7 - .5)^2 - (x7 + .5)^2 - .2 x2 + .4 x4 - .4 b) / 2 = 6.25 - x7^2 + ... at the
    # centre; x7 (a relative factor) scatters +-10 % of the nominal damping = +-0.1 natural = +-0.5 coded
    # (half range 0.2) -> mean 6.25 - E[d^2] = 6.25 - 0.25/3
    assert base["mean"] == pytest.approx(6.25 - 0.25 / 3, abs=0.005)
    assert rec["robust_optimum"]["gives_up"] >= -1e-6
    assert (out / "robustness.json").is_file() and (out / "tolerance_histogram.png").is_file()


def _check_study_values(s: dict, out: Path):
    """Values of study.json against the runs the study wrote and the analyses' own laws."""
    # every confirmed front point is the mean over the ballasts of its simulated rows in
    # pareto/results.csv (matched by coded values)
    with open(out / "pareto" / "results.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "ok"]
    front = s["pareto"]["front"]
    confirmed = [p for p in front if "confirmed" in p]
    assert len(confirmed) == s["pareto"]["confirmed_points"]
    for p in confirmed:
        mine = [r for r in rows if all(abs(float(r[f"coded_{n}"]) - v) < 1e-6 for n, v in p["coded"].items())]
        by_ballast = {}
        for r in mine:  # one run per ballast (twice if the point is also an anchor: the same values)
            by_ballast.setdefault(r["ballast"], []).append(r)
        assert len(by_ballast) == 2, p["coded"]
        for key in ("f_ride", "f_handling"):
            per = [float(runs[0][key]) for runs in by_ballast.values()]
            for runs in by_ballast.values():
                assert all(float(r[key]) == pytest.approx(float(runs[0][key]), rel=1e-9) for r in runs)
            assert p["confirmed"][key] == pytest.approx(np.mean(per), rel=1e-9)
    # the front is non-dominated on the surfaces
    for p in front:
        for q in front:
            assert not (q["f_ride"] > p["f_ride"] + 1e-9 and q["f_handling"] > p["f_handling"] + 1e-9)
    # Sobol indices: 0 <= S1 <= ST (within their intervals) and sum S1 <= 1
    for resp, by_factor in s["sensitivity"].items():
        total = 0.0
        for f, e in by_factor.items():
            assert e["ST"] + e["ST_conf"] >= e["S1"] - e["S1_conf"], (resp, f)
            total += e["S1"]
        assert total <= 1.0 + 0.1, resp
    # the refinement's best point is no worse than its start, by the confirmed values it lists
    ref = s["refinement"]
    seen = [ref["start"]["confirmed"]] + [r["confirmed"] for r in ref["rounds"]]
    assert ref["best"]["confirmed"] == pytest.approx(max(v for v in seen if v is not None and np.isfinite(v)),
                                                     rel=1e-12)
    assert ref["best"]["confirmed"] == pytest.approx(np.mean(list(ref["best"]["confirmed_per_noise"].values())),
                                                     rel=1e-12)


@pytest.mark.slow
def test_study_carries_every_analysis(tmp_path, capsys):
    # the mini study end to end (simulated): study.json and report.md carry every analysis
    study = study_file(tmp_path, [{"factor": "x2", "value": "5 %", "distribution": "uniform"}])
    out = tmp_path / "study"
    assert main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet"]) == 0
    s = json.loads((out / "study.json").read_text())
    ref = s["refinement"]
    assert ref["best"]["confirmed"] >= ref["start"]["confirmed"]  # refinement never returns a worse point
    assert ref["gain"] == pytest.approx(ref["best"]["confirmed"] - ref["baseline_confirmed_value"])
    assert s["pareto"]["confirmed_points"] == min(5, len(s["pareto"]["front"]))
    assert list(s["sensitivity"])[:3] == ["f_optimisation", "f_ride", "f_handling"]
    assert {"grade_harshness", "harshness_seat_aw", "jounce_bumper_bumper_force_peak_rear"} <= set(s["sensitivity"])
    assert s["robustness"]["simulated_check"]["optimum"]["n"] == 4
    _check_study_values(s, out)
    text = (out / "report.md").read_text()
    for title in ("Recommendation", "Sequential refinement", "Trade-off front", "Sobol indices", "production tolerances"):
        assert title in text, title
    for png in ("tradeoff_front.png", "sobol_indices.png", "tolerance_histogram.png"):
        assert (out / png).is_file(), png


class _PlantedEvaluation:
    """What evaluate_ballast returns, for the planted responses of results_folder:
    f_ride = 6 - (x7 - 0.5)^2 - 0.2 x2 - 0.3 b, f_handling = 7 - (x7 + 0.5)^2 + 0.4 x4 - 0.1 b,
    f_optimisation their mean; x2, x4, x7 read back from the car (tests/data/mini/study.yaml:
    front spring 20 +- 2 N/mm, front bar 20 +- 2 mm, front damping +-20 %)."""

    def __init__(self, vehicle, ballast, targets):
        from rh_exudyn.study.evaluate import response_names

        x2 = (vehicle.front.spring.rate - 20e3) / 2e3
        x4 = (vehicle.front.anti_roll.diameter - 0.020) / 0.002
        x7 = (vehicle.front.damper.scale - 1.0) / 0.2
        b = 1.0 if ballast == "gvm" else -1.0
        r = 6 - (x7 - 0.5) ** 2 - 0.2 * x2 - 0.3 * b
        h = 7 - (x7 + 0.5) ** 2 + 0.4 * x4 - 0.1 * b
        from rh_exudyn.metrics.ride import load_grading

        self.values = {name: 5.0 for name in response_names(targets, load_grading())}
        self.values.update(f_ride=r, f_handling=h, f_optimisation=(r + h) / 2)

    def responses(self):
        return dict(self.values)


def test_study_carries_every_analysis_on_planted_evaluations(tmp_path, capsys, monkeypatch):
    # the whole study command (design, batch, surface, optimum, refinement, front,
    # tolerances, Sobol indices, report) with the simulation planted: no Exudyn run
    from rh_exudyn.study import evaluate as evaluate_mod
    from rh_exudyn.study import pipeline

    def planted(vehicle, ballast, events, grading, targets, handling_mode="analytic"):
        return _PlantedEvaluation(vehicle, ballast, targets)

    monkeypatch.setattr(evaluate_mod, "evaluate_ballast", planted)
    monkeypatch.setattr(pipeline, "evaluate_ballast", planted)
    study = study_file(tmp_path, [{"factor": "x2", "value": "5 %", "distribution": "uniform"}])
    out = tmp_path / "study"
    assert main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet", "--no-plots"]) == 0
    s = json.loads((out / "study.json").read_text())
    _check_study_values(s, out)
    ref = s["refinement"]
    # closed forms of the planted objective: 6.25 at the centre (b averages out), at most
    # (13 - 0.5 + 0.2 + 0.4) / 2 = 6.55 at x2 = -1, x4 = +1, x7 = 0
    assert ref["baseline_confirmed_value"] == pytest.approx(6.25, abs=1e-9)
    assert ref["start"]["confirmed"] - 1e-9 <= ref["best"]["confirmed"] <= 6.55 + 1e-9
    assert ref["gain"] == pytest.approx(ref["best"]["confirmed"] - 6.25, abs=1e-9)
    for p in s["pareto"]["front"]:  # x2 = -1 and x4 = +1 are best for both objectives
        assert p["coded"]["x2"] == pytest.approx(-1.0, abs=1e-6) and p["coded"]["x4"] == pytest.approx(1.0, abs=1e-6)
    # f_ride does not depend on x4 nor f_handling on x2: their total Sobol indices vanish
    assert s["sensitivity"]["f_ride"]["x4"]["ST"] == pytest.approx(0.0, abs=0.02)
    assert s["sensitivity"]["f_handling"]["x2"]["ST"] == pytest.approx(0.0, abs=0.02)
    text = (out / "report.md").read_text()
    for title in ("Recommendation", "Sequential refinement", "Trade-off front", "Sobol indices", "production tolerances"):
        assert title in text, title


def test_sample_counts_outside_their_bounds_are_refused(tmp_path, capsys):
    """Found by a hostile test: 2**30 Sobol samples allocated 48 GiB (a traceback); 2 or 4 gave
    ST < S1 and sum S1 > 1 with exit 0; 1e9 Monte Carlo samples allocated 7.5 GiB."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    for n in ("4", str(2**30)):
        assert main(["sensitivity", str(folder), "--samples", n]) == 2
        assert "--samples: expected a power of 2 in [64, 65536]" in capsys.readouterr().err
    assert main(["robustness", str(folder), "--out", str(tmp_path / "q"), "--samples", "1000000000"]) == 2
    assert "--samples: expected a number of samples in [10, 1000000]" in capsys.readouterr().err
    assert not (tmp_path / "q").exists()


def test_a_study_edited_after_the_batch_is_refused(tmp_path, capsys):
    """Found by a hostile test: a factor range edited after the batch gave a front in the new
    units (x2 = 30 N/mm, never simulated) with exit 0."""
    study = study_file(tmp_path)
    folder = results_folder(tmp_path, study)
    study.write_text(study.read_text() + "\n# edited\n")
    assert main(["pareto", str(folder), "--out", str(tmp_path / "p"), "--confirm", "0"]) == 2
    err = capsys.readouterr().err
    assert "changed since the batch ran" in err and err.count("\n") == 1
    assert not (tmp_path / "p").exists()


def test_a_manifest_that_is_not_json_says_so(tmp_path, capsys):
    folder = results_folder(tmp_path, study_file(tmp_path))
    (folder / "manifest.json").write_text("{broken")
    assert main(["sensitivity", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "manifest.json" in err and "JSON" in err and err.count("\n") == 1


def test_an_existing_output_folder_never_mixes_two_runs(tmp_path, capsys):
    """Found by a hostile test: a re-run with --confirm 0 left the earlier run's simulated
    pareto/ folder beside a pareto.json saying no point was confirmed; --out equal to the
    results folder wrote into the input."""
    folder = results_folder(tmp_path, study_file(tmp_path))
    out = tmp_path / "p"
    (out / "pareto").mkdir(parents=True)
    (out / "pareto" / "results.csv").write_text("stale\n")
    (out / "notes.txt").write_text("the user's own file\n")
    assert main(["pareto", str(folder), "--out", str(out), "--confirm", "0", "--no-plots"]) == 0
    # a pareto/ without this command's record is not known to be ours: kept, and the user is told
    assert (out / "pareto" / "results.csv").read_text() == "stale\n" and (out / "pareto.json").is_file()
    assert "warning:" in capsys.readouterr().err
    assert (out / "notes.txt").read_text() == "the user's own file\n"
    # a pareto/ this command wrote (its record) and a re-run does not write again is removed
    assert main(["pareto", str(folder), "--out", str(tmp_path / "q"), "--confirm", "1", "--no-plots"]) == 0
    assert (tmp_path / "q" / "pareto").is_dir()
    assert main(["pareto", str(folder), "--out", str(tmp_path / "q"), "--confirm", "0", "--no-plots"]) == 0
    assert not (tmp_path / "q" / "pareto").exists()
    capsys.readouterr()
    assert main(["pareto", str(folder), "--out", str(folder), "--confirm", "0"]) == 2
    assert "--out: expected an output folder other than the results folder" in capsys.readouterr().err
