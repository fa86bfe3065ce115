"""Tests of rh_exudyn.study.optimise and of the ``rh-exudyn rsm`` / ``optimise`` commands."""

from __future__ import annotations

import csv
import itertools
import json
import math

import numpy as np
import pytest

from rh_exudyn.study import doe
from rh_exudyn.study import optimise
from rh_exudyn.study import rsm
from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError
from rh_exudyn.study.factors import Factor


def surface(terms, factors):
    """A Surface with exactly the planted ``terms`` (no fit): the optimiser's oracle."""
    nan = math.nan
    return rsm.Surface(response="y", factors=tuple(factors), terms=dict(terms),
                       p_values={t: 0.0 for t in terms}, std_errors={t: nan for t in terms},
                       conf_int={t: (nan, nan) for t in terms}, r2=nan, r2_adj=nan,
                       r2_pred=nan, residual_df=0, accuracy={}, elimination_log=[],
                       curvature=None)


def test_bilinear_maximum_is_the_best_vertex():
    f = list("ABCD")
    terms = {"Intercept": 1.0, "A": 0.5, "B": -0.3, "C": 0.2, "D": -0.05, "A:B": 0.4,
             "B:C": -0.25, "C:D": 0.3}
    s = surface(terms, f)
    V = np.array(list(itertools.product((-1.0, 1.0), repeat=4)))
    vals = s.predict(V)
    best = V[np.argmax(vals)]
    assert np.sum(vals == vals.max()) == 1  # the planted maximum is a unique vertex
    opt = optimise.maximise(s)
    # reference: enumeration of the 16 vertices in this test; exact up to 1e-6
    np.testing.assert_allclose(opt.x, best, atol=1e-6)
    assert opt.objective == pytest.approx(vals.max(), abs=1e-12)
    # without vertex enumeration L-BFGS-B from the starts reaches it too
    opt2 = optimise.maximise(s, vertices=False, n_starts=20, seed=4)
    np.testing.assert_allclose(opt2.x, best, atol=1e-6)


def test_concave_quadratic_interior_maximum():
    # y = 5 - (A-a)^2 - 2 (B-b)^2 - (C-c)^2 + 0.5 (A-a)(B-b), a, b, c = 0.3, -0.2, 0.1,
    # expanded by hand: A: 2a - 0.5b, B: 4b - 0.5a, C: 2c, 1: 5 - a^2 - 2b^2 - c^2 + 0.5ab
    a, b, c = 0.3, -0.2, 0.1
    terms = {"Intercept": 5 - a * a - 2 * b * b - c * c + 0.5 * a * b, "A": 2 * a - 0.5 * b,
             "B": 4 * b - 0.5 * a, "C": 2 * c, "A:B": 0.5, "A^2": -1.0, "B^2": -2.0,
             "C^2": -1.0}
    s = surface(terms, list("ABC"))
    opt = optimise.maximise(s)
    # reference: the planted stationary point (Hessian [[-2, .5], [.5, -4]], -2: concave)
    np.testing.assert_allclose(opt.x, [0.3, -0.2, 0.1], atol=1e-6)
    assert opt.objective == pytest.approx(5.0, abs=1e-10)
    assert opt.source == "lbfgsb"


def test_concave_quadratic_fitted_from_a_composite_design():
    names = list("ABC")
    f = doe.face_centred_composite(names, doe.full_factorial(names), n_centre=3)
    Z = f.coded
    y = 5 - (Z[:, 0] - 0.3) ** 2 - 2 * (Z[:, 1] + 0.2) ** 2 - (Z[:, 2] - 0.1) ** 2 \
        + 0.5 * (Z[:, 0] - 0.3) * (Z[:, 1] + 0.2)
    opt = optimise.maximise(rsm.fit_surface((Z, y), "y", names))
    np.testing.assert_allclose(opt.x, [0.3, -0.2, 0.1], atol=1e-6)  # planted optimum


def test_robust_modes_on_a_control_by_noise_interaction():
    # y = 1 + 0.2 C - 0.5 N - 0.3 C N: at N=-1 y = 1.5 + 0.5 C, at N=+1 y = 0.5 - 0.1 C
    s = surface({"Intercept": 1.0, "C": 0.2, "N": -0.5, "C:N": -0.3}, ["C", "N"])
    mean = optimise.maximise(s, "N", criterion="mean")
    worst = optimise.maximise(s, "N", criterion="worst")
    kstd = optimise.maximise(s, "N", criterion="mean-kstd", k=1.0)
    half = optimise.maximise(s, "N", criterion="mean-kstd", k=0.5)
    # by hand: mean 1 + 0.2 C -> C = +1 (1.2); worst = 0.5 - 0.1 C -> C = -1 (0.6);
    # std = (1 + 0.6 C)/2, so k = 1: 0.5 - 0.1 C -> C = -1; k = 0.5: 0.75 + 0.05 C -> +1
    assert mean.coded["C"] == pytest.approx(1.0, abs=1e-9)
    assert mean.objective == pytest.approx(1.2, abs=1e-12)
    assert worst.coded["C"] == pytest.approx(-1.0, abs=1e-9)
    assert worst.objective == pytest.approx(0.6, abs=1e-12)
    assert kstd.coded["C"] == pytest.approx(-1.0, abs=1e-9)
    assert half.coded["C"] == pytest.approx(1.0, abs=1e-9)
    assert mean.per_noise == pytest.approx({"N=-1": 2.0, "N=1": 0.4}, abs=1e-12)


def test_worst_case_interior_crossing():
    # N=-1: 1.5 - 0.6 C, N=+1: 0.5 + 0.6 C; the worst case peaks where they cross,
    # C = 1 / 1.2 = 0.8333..., value 1.0 (hand computation)
    s = surface({"Intercept": 1.0, "N": -0.5, "C:N": 0.6, "C": 0.0}, ["C", "N"])
    opt = optimise.maximise(s, "N", criterion="worst")
    assert opt.objective == pytest.approx(1.0, abs=1e-6)
    assert opt.coded["C"] == pytest.approx(1 / 1.2, abs=1e-5)


def test_conversions_inactive_factors_and_table6():
    # x1 rear bar 0-10 N/mm, x2 front spring 18-22 N/mm (paper Table 2); SI inside, N/mm shown
    factors = {"x1": Factor("x1", "rear.anti_roll.added_wheel_rate", 0.0, 1e4, unit="N/mm", display_scale=1e3),
               "x2": Factor("x2", "front.spring.rate", 18e3, 22e3, unit="N/mm", display_scale=1e3)}
    assert factors["x1"].display(factors["x1"].natural(-1.0)) == pytest.approx(0.0, abs=1e-12)
    assert factors["x2"].display(factors["x2"].natural(0.5)) == pytest.approx(21.0, abs=1e-12)
    assert factors["x2"].coded(21e3) == pytest.approx(0.5)
    s = surface({"Intercept": 7.0, "x1": 0.1, "ballast": -0.5, "x1:ballast": 0.05},
                ["x1", "x2", "ballast"])
    opt = optimise.maximise(s, "ballast")
    assert opt.coded == {"x1": 1.0, "x2": 0.0} and opt.inactive == ("x2",)
    assert {f: factors[f].display(factors[f].natural(c)) for f, c in opt.coded.items()} == \
        pytest.approx({"x1": 10.0, "x2": 20.0})
    rows = optimise.noise_table(s, {"baseline": {}, "optimum": opt}, "ballast")
    # baseline: 7 -+ 0.5; optimum: 7.1 -+ 0.55 (hand computation)
    assert rows[0]["per_noise"] == pytest.approx({"ballast=-1": 7.5, "ballast=1": 6.5})
    assert rows[1]["per_noise"] == pytest.approx({"ballast=-1": 7.55, "ballast=1": 6.65})
    assert rows[1]["mean"] == pytest.approx(7.1) and rows[1]["worst"] == pytest.approx(6.65)
    assert "Table 6" in optimise.format_table6(rows)
    with pytest.raises(SpecError, match="'criterion'"):
        optimise.maximise(s, "ballast", criterion="best")
    with pytest.raises(SpecError, match="not a factor"):
        optimise.maximise(s, "load")


# ------------------------------------------------------------------------------- CLI

PLANT = {"Intercept": 7.0, "ballast": -0.5, "x1": 0.2, "x2": -0.15, "x3:ballast": 0.1,
         "x3": 0.0, "x1:x2": -0.08}


def write_results(path, bad=None, display=("x1_N_per_mm", "x2_N_per_mm")):
    """A results CSV of the crossed 2^(5-1)_V x ballast design with a planted response."""
    names = [f"x{i}" for i in range(1, 6)]
    d = doe.cross(doe.fractional_factorial(names, n_centre=2), "ballast")
    y = rsm.model_matrix(d.coded, d.names, list(PLANT)) @ np.array(list(PLANT.values()))
    y = y + np.random.default_rng(11).normal(0, 0.02, d.n_runs)
    header = ["run", "status"] + [f"coded_{n}" for n in d.names] + \
        list(display) + ["f_optimisation", "ride_score"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for i, row in enumerate(d.coded):
            status = "failed" if i == 4 else "ok"
            w.writerow([i + 1, status] + [f"{v:g}" for v in row]
                       + [5 + 5 * row[0], 20 + 2 * row[1], y[i], 1.0])
    if bad:
        text = path.read_text().splitlines()
        cells = text[3].split(",")
        cells[header.index(bad[0])] = bad[1]
        text[3] = ",".join(cells)
        path.write_text("\n".join(text) + "\n")
    return d


def test_cli_rsm_json_keys(tmp_path, capsys):
    path = tmp_path / "results.csv"
    write_results(path)
    assert main(["rsm", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("terms", "p_values", "r2", "r2_adj", "r2_pred", "accuracy", "elimination",
                "curvature", "residual_df"):
        assert key in out
    assert set(out["accuracy"]) == {"mean_abs", "max_pos", "max_neg"}
    assert "Intercept" in out["terms"] and "x3:ballast" in out["terms"]
    assert not any(t.startswith("coded_") for t in out["terms"])
    assert out["terms"]["x1"] == pytest.approx(0.2, abs=0.02)  # planted, noise sd 0.02
    assert out["rows"] == {"total": 36, "used": 35, "excluded": 1}
    assert out["curvature"]["n_centre"] == out["curvature"]["n_center"] == 4  # 2 centres at each ballast level
    assert main(["rsm", str(path)]) == 0
    text = capsys.readouterr().out
    assert "Table 4" in text and "Table 5" in text and "1 excluded" in text


def test_cli_optimise(tmp_path, capsys):
    path = tmp_path / "results.csv"
    write_results(path)
    assert main(["optimise", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["noise"] == ["ballast"] and out["criterion"] == out["robust"] == "mean"
    assert out["coded"]["x1"] == 1.0 and out["coded"]["x2"] == -1.0  # planted signs
    # display values planted as x1 = 5 + 5 c, x2 = 20 + 2 c (N/mm): at the optimum +1, -1
    assert out["display"]["x1"] == pytest.approx(10.0) and out["display"]["x2"] == pytest.approx(18.0)
    assert out["units"] == {"x1": "N/mm", "x2": "N/mm"}
    assert out["ranges"] == {"x1": pytest.approx([0.0, 10.0]), "x2": pytest.approx([18.0, 22.0])}
    # a results file of format 1 (natural_<factor> columns, no unit recorded) is read too
    legacy = tmp_path / "legacy.csv"
    write_results(legacy, display=("natural_x1", "natural_x2"))
    assert main(["optimise", str(legacy), "--json"]) == 0
    old = json.loads(capsys.readouterr().out)
    assert old["display"] == out["display"] and old["units"] == {"x1": "", "x2": ""}
    assert set(out["per_noise"]) == {"ballast=-1", "ballast=1"}
    assert out["gain"] == pytest.approx(out["objective"] - out["baseline"]["objective"])
    assert out["baseline"]["objective"] == pytest.approx(7.0, abs=0.02)
    assert main(["optimise", str(path), "--criterion", "worst", "--factors",
                 "x1,x2,x3,coded_ballast"]) == 0
    assert "Table 6" in capsys.readouterr().out


@pytest.mark.parametrize("bad, match", [
    (None, None),
    (("f_optimisation", "abc"), "f_optimisation: non-numeric value 'abc' on line 4"),
    (("coded_x2", "nan"), "coded_x2: non-finite value 'nan' on line 4"),
])
def test_cli_bad_csv(tmp_path, capsys, bad, match):
    path = tmp_path / "results.csv"
    write_results(path, bad)
    if bad is None:  # missing response column
        assert main(["rsm", str(path), "--response", "f_total"]) == 2
        match = "f_total: no response column"
    else:
        assert main(["rsm", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and match in err and err.count("\n") == 1


def test_cli_too_few_rows(tmp_path, capsys):
    path = tmp_path / "few.csv"
    path.write_text("coded_a,coded_b,coded_c,f_optimisation\n-1,-1,1,1\n1,-1,-1,2\n"
                    "-1,1,-1,3\n1,1,1,4\n")
    assert main(["rsm", str(path)]) == 2
    assert "too few rows" in capsys.readouterr().err
    path.write_text("a,b,y\n1,2,3\n")
    assert main(["rsm", str(path), "--response", "y"]) == 2
    assert "no coded factor columns" in capsys.readouterr().err


def test_direct_search_respects_budget_and_improves():
    # a smooth concave function with its maximum inside the box at (0.3, -0.5): the
    # closed-form optimum is the reference; the search must not exceed its budget
    from rh_exudyn.study.optimise import direct_search

    calls = []

    def f(x):
        calls.append(tuple(x))
        return 5.0 - (x[0] - 0.3) ** 2 - 2.0 * (x[1] + 0.5) ** 2

    res = direct_search(f, [0.0, 0.0], max_evaluations=60)
    assert res.evaluations <= 60 and len(set(calls)) == len(calls) == res.evaluations  # cached, capped
    assert res.value >= res.start_value
    np.testing.assert_allclose(res.x, [0.3, -0.5], atol=2e-2)  # Powell tolerance 1e-3 on x, loose
    capped = direct_search(f, [0.9, 0.9], max_evaluations=5)
    assert capped.evaluations == 5 and capped.value >= capped.start_value


def test_one_robust_combination_everywhere():
    """The optimiser, the refinement, the move past the box, the recommendation and the
    page's explorer share one combination (planted levels 4, 6: mean 5, worst 4,
    mean - 1 std = 4; ddof 0)."""
    from rh_exudyn.study import excursion, explore, recommend, refine
    from rh_exudyn.study import optimise

    assert refine.combine is optimise.combine and excursion.combine is optimise.combine
    assert recommend.combine is optimise.combine
    v = [4.0, 6.0]
    assert [float(optimise.combine(v, r, 1.0)) for r in ("mean", "worst", "mean-kstd")] == [5.0, 4.0, 4.0]
    assert explore.combine(v, "mean-kstd", 2.0) == 3.0
    with pytest.raises(SpecError, match=r"expected criterion in"):
        optimise.combine(v, "median")
