"""study.explore (the surfaces as data, evaluated on natural values) and `rh-exudyn predict`,
on a results folder of planted responses (tests/explore_data.py; no simulation)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

import explore_data as planted
from rh_exudyn.study import analyses, explore, results
from rh_exudyn.study.rsm import fit


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return planted.results_folder(tmp_path_factory.mktemp("planted"))


@pytest.fixture(scope="module")
def ex(folder):
    return explore.from_folder(folder)


def _random_points(n, seed=5):
    rng = np.random.default_rng(seed)
    return [{f: float(rng.uniform(*planted.BOX[f])) for f in planted.NAMES} for _ in range(n)]


def test_every_grade_and_score_column_gets_a_surface(ex):
    assert list(ex.surfaces) == list(planted.RESPONSES)
    assert ex.skipped == {}
    assert [lv for lv, _ in ex.noise_levels] == list(planted.LEVELS)


def test_explorer_equals_the_fitted_surface(folder, ex):
    # reference: Surface.predict (rsm's model matrix) at the coded point the test computes from the
    # display box itself; the explorer evaluates its own term lists from natural values
    csv_path = folder / results.RESULTS_FILE
    study, _ = analyses.load_folder(folder)
    for r in planted.RESPONSES:
        surface = fit(results.read_table(csv_path, r), study.alpha)
        for point in _random_points(6):
            coded = {f: planted.coded_of(f, v) for f, v in point.items()}
            pred = ex.predict(point)
            for lv, b in zip(planted.LEVELS, (-1.0, 1.0)):
                want = surface.predict(dict(coded, ballast=b))
                assert pred.per_noise[lv][r] == pytest.approx(want, abs=1e-12)


def test_explorer_recovers_the_planted_polynomials(ex):
    # reference: the planted quadratic (closed form); the fit sees it with noise of sd 1e-3 on
    # 30 runs, so 1e-2 is many standard errors of a prediction
    for point in _random_points(8, seed=9):
        coded = {f: planted.coded_of(f, v) for f, v in point.items()}
        pred = ex.predict(point)
        for r in planted.RESPONSES:
            per = [planted.planted(r, coded, b) for b in (-1.0, 1.0)]
            assert pred.per_noise["kerb_2front"][r] == pytest.approx(per[0], abs=1e-2)
            assert pred.per_noise["gvm"][r] == pytest.approx(per[1], abs=1e-2)
            # the mini study's robust combination is the mean over the two levels
            assert pred.combined[r] == pytest.approx(np.mean(per), abs=1e-2)


def test_unset_factors_sit_at_the_car_clamped_into_the_fitted_range(ex):
    # the car's front spring is 20 N/mm (vehicle file), the box 21 .. 25 N/mm: coded -1.5, clamped to -1
    assert ex.baseline_coded["x2"] == pytest.approx(-1.5, abs=1e-12)
    pred = ex.predict({"x4": 21.0})
    assert pred.source == {"x2": "car", "x4": "set", "x7": "car"}
    assert pred.clamped == {"x2": pytest.approx(planted.CAR["x2"], abs=1e-9)}
    assert pred.display["x2"] == pytest.approx(planted.BOX["x2"][0], abs=1e-9)
    assert pred.display["x7"] == pytest.approx(planted.CAR["x7"], abs=1e-12)


def test_robust_combinations():
    # closed forms: mean, minimum, mean - k * population std of (4, 6) = 5 - 1.5 * 1
    assert explore.combine([4.0, 6.0], "mean", 1.0) == 5.0
    assert explore.combine([4.0, 6.0], "worst", 1.0) == 4.0
    assert explore.combine([4.0, 6.0], "mean-kstd", 1.5) == pytest.approx(3.5, abs=1e-12)


def test_predict_json_is_the_explorer(folder, ex, cli):
    code, out, err = cli("predict", folder, "--set", "x2=22.5", "--set", "x4=19", "--json")
    assert code == 0, err
    got = json.loads(out)
    want = ex.predict({"x2": 22.5, "x4": 19.0})
    assert got["point"]["x2"] == {"value": 22.5, "unit": "N/mm", "coded": pytest.approx(-0.25, abs=1e-12),
                                  "source": "set"}
    assert got["point"]["x7"]["source"] == "car"
    for lv in planted.LEVELS:
        for r in planted.RESPONSES:
            assert got["per_noise"][lv][r] == pytest.approx(want.per_noise[lv][r], rel=1e-15, abs=1e-15)
    assert got["combined"]["f_ride"] == pytest.approx(want.combined["f_ride"], rel=1e-15)
    assert got["criterion"] == got["robust"] == {"mode": "mean", "k": 1.0}
    # the car's x2 is clamped only when x2 is not set
    assert got["clamped"] == {}


def test_predict_one_noise_level_and_the_clamp_note(folder, ex, cli):
    code, out, err = cli("predict", folder, "--noise", "gvm", "--json")
    assert code == 0, err
    got = json.loads(out)
    assert list(got["per_noise"]) == ["gvm"] and got["combined"] is None
    assert got["per_noise"]["gvm"]["f_handling"] == pytest.approx(ex.predict({}, "gvm").per_noise["gvm"]["f_handling"],
                                                                  rel=1e-15)
    assert "x2" in got["clamped"] and "outside the fitted range 21 .. 25 N/mm" in err


def test_predict_text_lists_every_response_at_every_level(folder, cli):
    code, out, _ = cli("predict", folder, "--set", "x7=10")
    assert code == 0
    assert "mean over levels" in out and "kerb_2front" in out and "gvm" in out
    for r in planted.RESPONSES:
        assert r in out


@pytest.mark.parametrize("args, fragments", [
    (["--set", "x9=2"], ["--set", "x9", "x2", "x4", "x7"]),
    (["--set", "x2"], ["--set", "FACTOR=VALUE", "'x2'"]),
    (["--set", "x2=soft"], ["--set", "a number", "'soft'"]),
    (["--set", "x2=nan"], ["--set", "finite"]),
    (["--set", "x2=2_2"], ["--set", "a number", "'2_2'"]),  # Python digit grouping is not a value
    (["--set", "x2=22", "--set", "x2=23"], ["--set", "twice"]),
    (["--set", "x2=26"], ["--set", "x2", "21 .. 25 N/mm", "26"]),
    (["--noise", "heavy"], ["--noise", "kerb_2front", "gvm", "'heavy'"]),
])
def test_predict_bad_input_is_one_line_exit_2(folder, cli, args, fragments):
    code, out, err = cli("predict", folder, *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for frag in fragments:
        assert frag in err, (frag, err)


def test_predict_refuses_a_folder_that_is_not_a_results_folder(tmp_path, folder, cli):
    code, _, err = cli("predict", tmp_path / "nowhere")
    assert code == 2 and "results.csv" in err and len(err.strip().splitlines()) == 1
    bare = tmp_path / "bare"
    shutil.copytree(folder, bare)
    (bare / "manifest.json").unlink()
    code, _, err = cli("predict", bare)
    assert code == 2 and "manifest.json" in err and len(err.strip().splitlines()) == 1
    (bare / "results.csv").write_text("run_id,status\n1,ok\n")
    (bare / "manifest.json").write_text((folder / "manifest.json").read_text())
    code, _, err = cli("predict", bare)
    assert code == 2 and "results.csv" in err and len(err.strip().splitlines()) == 1


def test_export_round_trips_through_json(ex):
    data = json.loads(json.dumps(ex.to_dict(), allow_nan=False))
    assert data["schema"] == "rh-exudyn/explorer"
    f = {d["name"]: d for d in data["factors"]}
    # the x2 box in SI: 21 .. 25 N/mm -> mid 23000 N/m, half range 2000 N/m, display scale 1000
    assert (f["x2"]["mid"], f["x2"]["half_range"], f["x2"]["display_scale"]) == \
        pytest.approx((23000.0, 2000.0, 1000.0), rel=1e-12)
    assert (f["x2"]["low"], f["x2"]["high"]) == pytest.approx((21.0, 25.0), rel=1e-12)
    terms = data["surfaces"]["f_ride"]["terms"]
    assert {"factors": [], "powers": [], "coef": pytest.approx(5.0, abs=1e-2)} in terms
    assert any(t["powers"] == [2] for t in terms) and any(len(t["factors"]) == 2 for t in terms)


def test_a_damaged_study_json_is_said_on_stderr(folder, cli, tmp_path):
    # the car's values then come from the vehicle file; the user is told, not left guessing
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    (copy / "study.json").write_text("{ not json")
    code, out, err = cli("predict", str(copy), "--json")
    assert code == 0 and "study.json" in err and "not valid JSON" in err
