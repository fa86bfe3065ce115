"""Tests of rh_exudyn.study.rsm: planted surfaces, elimination, Lenth, PRESS, curvature."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from rh_exudyn.study import doe
from rh_exudyn.study import rsm
from rh_exudyn.errors import SpecError


def planted(X, names, coefs):
    """Response of the planted polynomial ``coefs`` (term name -> coefficient)."""
    M = rsm.model_matrix(X, names, list(coefs))
    return M @ np.array(list(coefs.values()))


NAMES6 = list("ABCDEF")
TRUE6 = {"Intercept": 7.0, "A": 0.5, "B": -0.3, "C": 0.0, "D": 0.1, "C:D": 0.2, "A:E": -0.15}


def test_noise_free_recovery_is_exact():
    d = doe.fractional_factorial(NAMES6, resolution=6)  # 2^(6-1)_VI, 32 runs
    y = planted(d.coded, NAMES6, TRUE6)
    s = rsm.fit_surface({**{n: d.column(n) for n in NAMES6}, "y": y}, "y", NAMES6)
    # reference: the planted coefficients; only round-off separates them (1e-10)
    for term, value in TRUE6.items():
        if value != 0.0:
            assert s.terms[term] == pytest.approx(value, abs=1e-10)
    for term, value in s.terms.items():
        assert value == pytest.approx(TRUE6.get(term, 0.0), abs=1e-10)
    assert "C" in s.terms  # hierarchy: C stays while C:D stays
    assert s.r2 == pytest.approx(1.0, abs=1e-12)
    assert s.accuracy["mean_abs"] < 1e-10


def paper_like(seed=1, sd=0.05):
    names = [f"x{i}" for i in range(1, 9)]
    d = doe.cross(doe.fractional_factorial(names), "ballast")
    # Table 4 of the paper (coded units), planted on the crossed 2^(8-2)_V x 2 design
    true = {"Intercept": 7.068, "ballast": -0.501, "x7": -0.365, "x4": 0.171, "x5": -0.152,
            "x6:ballast": 0.107, "x1": 0.094, "x4:ballast": 0.085, "x1:x4": -0.076,
            "x7:ballast": 0.066, "x1:ballast": 0.046, "x3": 0.041, "x3:x4": -0.040,
            "x6": 0.0}
    y = planted(d.coded, d.names, true) + np.random.default_rng(seed).normal(0, sd, d.n_runs)
    return d, true, y


def test_noisy_recovery_confidence_intervals_and_elimination():
    d, true, y = paper_like()
    s = rsm.fit_surface((d.coded, y), "f_optimisation", d.names)
    nonzero = [t for t, v in true.items() if v != 0.0]
    assert all(t in s.terms for t in nonzero)  # every planted term kept
    covered = [s.conf_int[t][0] <= true.get(t, 0.0) <= s.conf_int[t][1] for t in s.terms]
    # 95 % intervals: most (here >= 80 %) must contain the planted value
    assert np.mean(covered) >= 0.8
    zero_candidates = [t for t in rsm.candidate_terms(d.names) if true.get(t, 0.0) == 0.0]
    survivors = [t for t in s.terms if t in zero_candidates and t != "x6"]
    # false positives at alpha = 0.05: a few of the ~33 zero terms at most
    assert len(survivors) <= 3
    assert "x6" in s.terms  # hierarchy: x6 stays with x6:ballast
    assert s.residual_df == d.n_runs - len(s.terms)
    assert [e["method"] for e in s.elimination_log] == ["ols"] * len(s.elimination_log)
    # Table 5 quantities follow their definitions
    diff = s.predict(d.coded) - y
    assert s.accuracy["mean_abs"] == pytest.approx(np.mean(np.abs(diff)), rel=1e-12)
    assert s.accuracy["max_pos"] == pytest.approx(diff.max(), rel=1e-12)
    assert s.accuracy["max_neg"] == pytest.approx(diff.min(), rel=1e-12)


def test_hierarchy_keeps_main_effect_of_interaction():
    d = doe.fractional_factorial(list("ABCDE"), resolution=5)
    d2 = doe.cross(d, "N")  # 32 runs, residual df for the 2FI model
    names = list(d2.names)
    true = {"Intercept": 1.0, "A:B": 0.3, "B": 0.2, "C": -0.4}  # A's main effect is zero
    y = planted(d2.coded, names, true) + np.random.default_rng(3).normal(0, 0.02, d2.n_runs)
    s = rsm.fit_surface((d2.coded, y), "y", names)
    assert "A:B" in s.terms and "A" in s.terms
    assert s.p_values["A"] > 0.05  # kept by hierarchy only
    flat = rsm.fit_surface((d2.coded, y), "y", names, hierarchy=False)
    assert "A:B" in flat.terms and "A" not in flat.terms


def test_r2_pred_matches_brute_force_leave_one_out():
    d, _, y = paper_like(seed=5, sd=0.1)
    s = rsm.fit_surface((d.coded, y), "y", d.names)
    M = rsm.model_matrix(d.coded, d.names, list(s.terms))
    press = 0.0
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        beta = np.linalg.lstsq(M[keep], y[keep], rcond=None)[0]
        press += (y[i] - M[i] @ beta) ** 2
    # reference: n separate least-squares fits; agreement to round-off
    assert s.r2_pred == pytest.approx(1.0 - press / np.sum((y - y.mean()) ** 2), abs=1e-10)
    assert s.r2_pred < s.r2


def test_lenth_pse_hand_computation():
    # Effects of Montgomery (2012) Example 6.2 (filtration rate, 2^4).  By hand:
    # median |c| of 15 = 2.625 -> s0 = 3.9375; 2.5 s0 = 9.84375 keeps the 10 smallest,
    # whose median is (1.625 + 1.875) / 2 = 1.75 -> PSE = 1.5 * 1.75 = 2.625.
    effects = [21.625, 3.125, 9.875, 14.625, 0.125, -18.125, 16.625, 2.375, -0.375,
               -1.125, 1.875, 4.125, -1.625, -2.625, 1.375]
    assert rsm.lenth_pse(effects) == pytest.approx(2.625, abs=1e-12)
    lt = rsm.lenth_test(effects, alpha=0.05)
    # ME = t(0.975, 15/3 = 5) * PSE = 2.5706 * 2.625 = 6.748 (Montgomery: 6.75)
    assert lt.me == pytest.approx(stats.t.ppf(0.975, 5) * 2.625, rel=1e-12)
    assert lt.me == pytest.approx(6.75, abs=5e-3)
    significant = {i for i, p in enumerate(lt.p_values) if p < 0.05}
    assert significant == {0, 2, 3, 5, 6}  # A, C, D, AC, AD as in the textbook


def test_saturated_design_uses_lenth():
    d = doe.fractional_factorial(list("ABCDE"), resolution=5)  # 16 runs, 16 terms
    true = {"Intercept": 5.0, "A": 1.0, "C": -0.8, "A:C": 0.6, "D:E": 0.5}
    y = planted(d.coded, list("ABCDE"), true) + np.random.default_rng(0).normal(0, 0.01, 16)
    s = rsm.fit_surface((d.coded, y), "y", list("ABCDE"))
    assert s.elimination_log and s.elimination_log[0]["method"] == "lenth"
    for t in ("A", "C", "A:C", "D:E", "D", "E"):
        assert t in s.terms
    assert s.residual_df > 0
    for t, v in true.items():
        assert s.terms[t] == pytest.approx(v, abs=0.02)  # 0.02 = several times sd/sqrt(16)


def test_aliased_terms_are_reported():
    d = doe.fractional_factorial(list("ABCD"), generators={"D": "ABC"}, n_centre=0)
    rep = doe.cross(d, "N")
    y = planted(rep.coded, list(rep.names), {"Intercept": 1.0, "A": 0.5, "A:B": 0.3})
    y = y + np.random.default_rng(2).normal(0, 0.01, rep.n_runs)
    s = rsm.fit_surface((rep.coded, y), "y", list(rep.names))
    assert s.aliased["C:D"] == ["A:B"]  # D = ABC makes CD the same column as AB
    assert s.terms["A:B"] == pytest.approx(0.3, abs=0.02)


def test_curvature_from_centre_points():
    d = doe.full_factorial(list("ABC"), n_centre=4)
    X = d.coded
    y = 2.0 + 0.5 * X[:, 0] + 0.5 * X[:, 0] ** 2 + 0.5 * X[:, 1] ** 2
    s = rsm.fit_surface((X, y), "y", list("ABC"))
    # mean(factorial) - mean(centre) = 0.5 + 0.5 (sum of pure quadratics), exactly
    assert s.curvature.estimate == pytest.approx(1.0, abs=1e-12)
    assert s.curvature.significant and s.curvature.n_centre == 4
    none = rsm.fit_surface((doe.full_factorial(list("ABC")).coded, y[:8]), "y", list("ABC"))
    assert none.curvature is None


def test_face_centred_composite_quadratic_recovery():
    names = list("ABC")
    f = doe.face_centred_composite(names, doe.full_factorial(names), n_centre=3)
    true = {"Intercept": 4.0, "A": 0.7, "B": -0.9, "C": 0.2, "A:B": 0.5, "A^2": -1.0,
            "B^2": -2.0, "C^2": -0.6}
    y = planted(f.coded, names, true)
    s = rsm.fit_surface((f.coded, y), "y", names)
    for t, v in true.items():  # noise-free: round-off only
        assert s.terms[t] == pytest.approx(v, abs=1e-10)
    assert s.curvature is None
    # with centre points only the quadratics are not separately estimable: dropped
    ff = doe.full_factorial(names, n_centre=3).coded
    c = rsm.fit_surface((ff, planted(ff, names, true)), "y", names)
    assert not any(t.endswith("^2") for t in c.terms)


def test_predict_by_dict_and_array_and_tables():
    d, _, y = paper_like()
    s = rsm.fit_surface((d.coded, y), "y", d.names)
    point = dict(zip(d.names, d.coded[3]))
    assert s.predict(point) == pytest.approx(s.predict(d.coded[3]), rel=1e-14)
    np.testing.assert_allclose(s.predict(d.coded), s.fitted, rtol=1e-13)
    rows = rsm.table4(s)
    assert rows[0][0] == "Intercept"
    mags = [abs(c) for _, c, _ in rows[1:]]
    assert mags == sorted(mags, reverse=True)
    assert "Table 4" in rsm.format_table4(s) and "Maximum positive" in rsm.format_table5(s)
    eps = 1e-6
    g = s.gradient(d.coded[3])
    e0 = np.eye(len(d.names))[0] * eps
    # central difference of a polynomial of degree 2: exact up to round-off
    assert g[0] == pytest.approx((s.predict(d.coded[3] + e0) - s.predict(d.coded[3] - e0))
                                 / (2 * eps), abs=1e-7)


def test_bad_inputs():
    d = doe.fractional_factorial(list("ABCD"))
    y = np.ones(d.n_runs)
    y[3] = np.nan
    with pytest.raises(SpecError, match="non-finite"):
        rsm.fit_surface((d.coded, y), "y", list("ABCD"))
    with pytest.raises(SpecError, match="too few rows"):
        rsm.fit_surface((d.coded[[0, 7, 9, 14, 15]], np.arange(5.0)), "y", list("ABCD"))
    with pytest.raises(SpecError, match=r"too few rows.*\['C'\] are not estimable"):
        rows = [0, 7, 9, 14, 15, 6]  # B and C equal in every one of these runs
        rsm.fit_surface((d.coded[rows], np.arange(6.0)), "y", list("ABCD"))
    with pytest.raises(SpecError, match="constant"):
        rsm.fit_surface((np.column_stack([d.coded[:, :3], np.ones(16)]), np.arange(16.0)),
                        "y", list("ABCD"))
    with pytest.raises(SpecError, match="alpha"):
        rsm.fit_surface((d.coded, np.arange(16.0)), "y", list("ABCD"), alpha=2)
    with pytest.raises(SpecError, match="no column 'z'"):
        rsm.fit_surface({"A": [1, -1]}, "z", ["A"])
