"""The recommendation of a real (small) study: the car as the baseline, its flags, the run counts.

One module-scoped study of two factors (8 design runs, the car, the confirmation, the
trade-off front and the tolerance samples: about 40 simulations, tens of seconds) whose
car sits off the box centre on one factor and outside the box on the other, with a
tolerance that drives the front bar diameter below zero at the car (runs that fail).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from pathlib import Path

import pytest
import yaml

from rh_exudyn.cli import main
from rh_exudyn.files.bundled import locate

DATA = Path(__file__).parent / "data" / "mini"


def _variant(tmp: Path) -> Path:
    """The bundled car with a 2 mm front bar, and a study whose x4 range (10 .. 30 mm) excludes
    it and whose x2 range (19 .. 27 N/mm) holds its 20 N/mm off the centre; the x4 tolerance of
    +-9.9 mm (uniform) scatters the car's bar over -7.9 .. 11.9 mm, below zero for 40 % of the samples."""
    text = Path(locate("compact_hatchback", "vehicle")).read_text(encoding="utf-8")
    assert text.count("diameter: 20 mm") == 1
    (tmp / "car.yaml").write_text(text.replace("diameter: 20 mm", "diameter: 2 mm"), encoding="utf-8")
    raw = yaml.safe_load((DATA / "study.yaml").read_text())
    raw.update(name="off_centre", vehicle="car.yaml", events=[str((DATA / e).resolve()) for e in raw["events"]])
    raw["factors"] = [
        {"name": "x2", "parameter": "front.spring.rate", "low": "19 N/mm", "high": "27 N/mm", "label": "front spring"},
        {"name": "x4", "parameter": "front.anti_roll.diameter", "low": "10 mm", "high": "30 mm", "label": "front bar"}]
    raw["tolerances"] = [{"factor": "x4", "value": "9.9 mm", "distribution": "uniform"}]
    path = tmp / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def off_centre(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("off_centre")
    study, out = _variant(tmp), tmp / "out"
    err, txt = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(txt):
        code = main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet", "--refine", "0",
                     "--no-plots"])
    assert code == 0, err.getvalue()
    return {"study": study, "out": out, "stderr": err.getvalue(), "stdout": txt.getvalue(),
            "json": json.loads((out / "study.json").read_text()), "report": (out / "report.md").read_text()}


def test_the_baseline_is_the_car_as_evaluate_gives_it(off_centre):
    from rh_exudyn.study.evaluate import evaluate_ballast
    from rh_exudyn.study.pipeline import load_context, load_study

    s = off_centre["json"]
    base = s["baseline"]
    assert base["source"] == "vehicle file"
    # coded = (natural - mid) / half range: x2 (20 - 23) / 4 = -0.75, x4 (2 - 20) / 10 = -1.8
    assert base["coded"]["x2"] == pytest.approx(-0.75, abs=1e-12)
    assert base["coded"]["x4"] == pytest.approx(-1.8, abs=1e-12)
    assert base["natural"] == pytest.approx({"x2": 20.0, "x4": 2.0}, abs=1e-9)
    ctx = load_context(load_study(off_centre["study"]))
    for level in ctx.study.noise_levels:  # the unchanged vehicle file, evaluated as `rh-exudyn evaluate` does
        ev = evaluate_ballast(ctx.vehicle, level, ctx.events, ctx.grading, ctx.targets)
        # the same deterministic solver on the same vehicle: equal to solver precision (1e-9 on a 0-10 scale)
        assert base["simulated"][level] == pytest.approx(ev.f_optimisation, abs=1e-9)
        metrics = {m["name"]: m["per_noise"][level]["baseline"] for m in s["recommendation"]["metrics"]}
        assert metrics["understeer_gradient_deg_per_g"] == pytest.approx(ev.metrics["understeer_gradient_deg_per_g"],
                                                                         abs=1e-9)
        assert metrics["harshness_seat_aw"] == pytest.approx(ev.features["harshness"]["seat_aw"], rel=1e-9)
    # its runs are recorded like any stage's
    rows = list(csv.DictReader((off_centre["out"] / "baseline" / "results.csv").open()))
    assert len(rows) == 2 and all(r["status"] == "ok" for r in rows)


def test_a_car_outside_the_box_is_warned_about_and_flagged(off_centre):
    err = off_centre["stderr"]
    assert "warning:" in err and "factors.x4" in err and "2 mm" in err and "10 .. 30 mm" in err
    flags = [f for f in off_centre["json"]["flags"] if f["kind"] == "nominal_outside_box"]
    assert [f["factors"] for f in flags] == [["x4"]]
    assert flags[0]["figures"]["coded"] == pytest.approx(-1.8, abs=1e-12)
    assert "nominal_outside_box" in off_centre["report"] and "FLAG nominal_outside_box" in off_centre["stdout"]


def test_the_box_centre_stays_a_named_design(off_centre):
    table6 = off_centre["report"].split("## Table 6")[1].split("##")[0]
    assert "| box centre |" in table6 and "| baseline (the car) |" in table6


def test_failed_tolerance_runs_are_counted_in_the_report_and_the_json(off_centre):
    s = off_centre["json"]
    rows = list(csv.DictReader((off_centre["out"] / "robustness" / "results.csv").open()))
    failed = sum(1 for r in rows if r["status"] != "ok")
    assert failed >= 1  # the car's bar scattered below 0 mm is refused by the vehicle file's range
    assert s["runs_per_stage"]["robustness"] == {"runs": len(rows), "failed": failed}
    flag = next(f for f in s["flags"] if f["kind"] == "failed_runs")
    assert flag["figures"]["per_stage"]["robustness"]["failed"] == failed
    assert f"robustness {failed} of {len(rows)}" in off_centre["report"]
    total = sum(v["failed"] for v in s["runs_per_stage"].values())
    assert f"({total} failed: " in off_centre["report"] and "none failed" not in off_centre["report"]
    # the analysis that lost samples says how many it used
    check = s["robustness"]["simulated_check"]["baseline"]
    assert check["n"] + check["failed"] == 4 and "samples at the baseline" in flag["sentence"]


def test_tolerance_samples_outside_the_box_are_flagged(off_centre):
    flags = {f["figures"]["design"]: f for f in off_centre["json"]["flags"] if f["kind"] == "tolerance_outside_box"}
    # at the car, coded x4 = -1.8 + 0.99 U(-1, 1): outside [-1, 1] below -1, a share of 1.79 / 1.98 = 0.904
    # (closed form; 4000 samples: 3 standard errors ~ 0.014)
    assert flags["baseline"]["figures"]["share"] == pytest.approx(1.79 / 1.98, abs=0.015)


def test_the_recommendation_has_every_key_the_page_reads(off_centre):
    rec = off_centre["json"]["recommendation"]
    assert rec["stage"] in ("surface optimum", "refined", "robust", "direct", "baseline")
    assert set(rec) >= {"stage", "why", "coded", "natural", "settings", "objective", "metrics", "gives_up",
                        "candidates"}
    levels = ("kerb_2front", "gvm")
    for st in rec["settings"]:
        assert set(st) >= {"factor", "label", "unit", "value", "baseline", "change", "change_percent", "at_bound"}
        assert st["change"] == pytest.approx(st["value"] - st["baseline"], abs=1e-9)
    obj = rec["objective"]
    assert set(obj) >= {"response", "criterion", "baseline", "recommendation", "gain", "gain_percent",
                        "predicted_gain", "interval", "sentence"}
    assert obj["gain"] == pytest.approx(obj["recommendation"]["value"] - obj["baseline"]["value"], abs=1e-12)
    assert obj["baseline"]["value"] == pytest.approx(off_centre["json"]["baseline"]["simulated_value"], abs=1e-12)
    names = {m["name"] for m in rec["metrics"]}
    assert {"understeer_gradient_deg_per_g", "roll_gradient_deg_per_g", "harshness_seat_aw",
            "jounce_bumper_bumper_force_peak_front", "ride_balance_pitch_rate_peak_after",
            "ride_balance_liftoff_time_front", "grade_harshness", "f_optimisation"} <= names
    for m in rec["metrics"]:
        assert set(m["per_noise"]) == set(levels)
    chosen = [c for c in rec["candidates"] if c["chosen"]]
    assert len(chosen) == (0 if rec["stage"] == "baseline" else 1)
    for c in rec["candidates"]:
        assert c["chosen"] or c["why_not"]
        assert not c["chosen"] or math.isclose(c["simulated"]["value"], obj["recommendation"]["value"])
    assert off_centre["report"].index("## Recommendation") < off_centre["report"].index("## Factors")


def test_the_shown_bundled_study_works_from_any_folder(tmp_path, capsys, monkeypatch):
    assert main(["show", "paper_study"]) == 0
    text = capsys.readouterr().out
    folder = tmp_path / "elsewhere"
    folder.mkdir()
    (folder / "my_study.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["design", str(folder / "my_study.yaml")]) == 0
    assert "132 runs" in capsys.readouterr().out  # 2^(8-2) + 2 centre points, x 2 ballasts


@pytest.mark.slow
def test_the_whole_mini_study_recommends_its_best_simulated_candidate(tmp_path):
    """End to end with refinement, the analyses and the direct search (minutes)."""
    raw = yaml.safe_load((DATA / "study.yaml").read_text())
    raw["events"] = [str((DATA / e).resolve()) for e in raw["events"]]
    raw["tolerances"] = [{"factor": "x2", "value": "5 %", "distribution": "uniform"}]
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump(raw, sort_keys=False))
    out = tmp_path / "out"
    assert main(["study", str(study), "--out", str(out), "--executor", "serial", "--quiet", "--no-plots",
                 "--direct", "2"]) == 0
    s = json.loads((out / "study.json").read_text())
    rec = s["recommendation"]
    values = {c["stage"]: c["simulated"]["value"] for c in rec["candidates"]}
    assert {"surface optimum", "robust", "direct"} <= set(values)
    car = s["baseline"]["simulated_value"]
    if rec["stage"] == "baseline":
        assert max(values.values()) <= car + 1e-9
    else:  # the chosen one is the best simulated candidate and beats the car
        assert rec["objective"]["recommendation"]["value"] == pytest.approx(max(values.values()), abs=1e-12)
        assert rec["objective"]["recommendation"]["value"] > car
    # every recorded run of every stage is counted once: rows of all results.csv files, plus the
    # direct search's evaluations (run in process, 2 ballasts each)
    rows = sum(len(list(csv.DictReader(p.open()))) for p in out.rglob("results.csv"))
    direct = s["confirmation"]["direct"]["evaluations"] * 2
    assert sum(v["runs"] for v in s["runs_per_stage"].values()) == rows + direct
    assert "refinement_unconfirmed" in {f["kind"] for f in s["flags"]} or s["refinement"]["stop"] == "confirmed"
