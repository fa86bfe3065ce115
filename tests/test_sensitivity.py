"""Sobol indices against closed forms (no simulation)."""

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.report.analyses import sobol_checks
from rh_exudyn.study.rsm import fit_surface
from rh_exudyn.study.sensitivity import ranked, sobol_indices, surface_sobol


def test_linear_additive_model():
    # y = sum a_i x_i, x_i ~ U(-1, 1): V_i = a_i^2 / 3, no interactions, so S1_i = ST_i = a_i^2 / sum a_j^2
    a = np.array([3.0, 2.0, 1.0, 0.0])
    ind = sobol_indices(lambda X: X @ a, ["a", "b", "c", "d"], n=4096)
    expect = a ** 2 / np.sum(a ** 2)
    for f, e in zip(ind, expect):
        assert ind[f]["S1"] == pytest.approx(e, abs=0.03)
        assert ind[f]["ST"] == pytest.approx(e, abs=0.03)
    assert ranked(ind)[:3] == ["a", "b", "c"]


def test_polynomial_with_an_interaction():
    # y = x1 + x2 + x1 x2 on U(-1, 1)^3: V = 1/3 + 1/3 + 1/9 = 7/9;
    # S1_1 = S1_2 = (1/3) / (7/9) = 3/7, ST_1 = ST_2 = (1/3 + 1/9) / (7/9) = 4/7, x3 inert
    ind = sobol_indices(lambda X: X[:, 0] + X[:, 1] + X[:, 0] * X[:, 1], ["x1", "x2", "x3"], n=4096)
    for f in ("x1", "x2"):
        assert ind[f]["S1"] == pytest.approx(3 / 7, abs=0.03)
        assert ind[f]["ST"] == pytest.approx(4 / 7, abs=0.03)
        # the bootstrap interval covers the exact value
        lo, hi = ind[f]["ST_interval"]
        assert lo - 0.01 <= 4 / 7 <= hi + 0.01
    assert ind["x3"]["ST"] == pytest.approx(0.0, abs=1e-9)
    chk = sobol_checks(ind)
    assert chk["total_ge_first"] and chk["sum_S1_le_1"]
    assert chk["sum_S1"] == pytest.approx(6 / 7, abs=0.05)


def test_ishigami():
    # Ishigami (a = 7, b = 0.1) on U(-pi, pi)^3, closed form (Saltelli et al. 2008, Global Sensitivity
    # Analysis: The Primer, section 4.9): S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437
    def ish(X):
        return np.sin(X[:, 0]) + 7 * np.sin(X[:, 1]) ** 2 + 0.1 * X[:, 2] ** 4 * np.sin(X[:, 0])
    ind = sobol_indices(ish, ["x1", "x2", "x3"], bounds=[(-np.pi, np.pi)] * 3, n=8192)
    for f, s1, st in (("x1", 0.3139, 0.5576), ("x2", 0.4424, 0.4424), ("x3", 0.0, 0.2437)):
        assert ind[f]["S1"] == pytest.approx(s1, abs=0.04)
        assert ind[f]["ST"] == pytest.approx(st, abs=0.04)
        assert ind[f]["ST"] + ind[f]["ST_conf"] >= ind[f]["S1"] - ind[f]["S1_conf"]


def test_surface_indices_per_noise_level():
    # exact surface y = 2 u + v + n u (n the noise at +-1): at n = +1 y = 3u + v -> S1_u = 9/10;
    # at n = -1 y = u + v -> S1_u = 1/2; in the mean over n, y = 2u + v -> S1_u = 4/5
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (40, 3))
    X[:, 2] = np.sign(X[:, 2])
    y = 2 * X[:, 0] + X[:, 1] + X[:, 2] * X[:, 0]
    s = fit_surface((X, y), "y", ["u", "v", "ballast"])
    res = surface_sobol(s, "ballast", level_names=["kerb", "gvm"], n=4096)
    assert res["per_noise"]["gvm"]["u"]["S1"] == pytest.approx(0.9, abs=0.03)
    assert res["per_noise"]["kerb"]["u"]["S1"] == pytest.approx(0.5, abs=0.03)
    assert res["mean"]["u"]["S1"] == pytest.approx(0.8, abs=0.03)


def test_constant_response_and_bad_sample_size():
    ind = sobol_indices(lambda X: np.full(len(X), 3.0), ["a", "b"], n=256)
    assert all(v["S1"] == 0.0 and v["ST"] == 0.0 for v in ind.values())
    with pytest.raises(SpecError):
        sobol_indices(lambda X: X[:, 0], ["a", "b"], n=1000)


@pytest.mark.parametrize("seed", [0, 7])
def test_same_seed_same_intervals_bit_for_bit(seed):
    # the bootstrap intervals depend only on the seed, not on numpy's global random state
    # (SALib treats a falsy seed as "unseeded": seed 0 must still reproduce)
    def f(X):
        return X[:, 0] + 0.5 * X[:, 1] * X[:, 2]
    np.random.seed(1)
    a = sobol_indices(f, ["a", "b", "c"], n=256, seed=seed)
    np.random.seed(2)
    b = sobol_indices(f, ["a", "b", "c"], n=256, seed=seed)
    assert a == b
    c = sobol_indices(f, ["a", "b", "c"], n=256, seed=seed + 1)
    assert any(a[k]["ST_conf"] != c[k]["ST_conf"] for k in a)  # the seed does drive the bootstrap


def test_a_response_constant_at_one_noise_level_is_named_for_zero_indices_there():
    # a rear bumper that never touches at kerb (0 N in every kerb run) and varies at gvm: the
    # surface's indices at kerb would be its fit residuals' shares, so that level is named
    from rh_exudyn.study.sensitivity import constant_levels

    noise = np.array([-1.0] * 4 + [1.0] * 4)
    y = np.array([0.0] * 4 + [310.0, 295.0, 402.0, 388.0])
    assert constant_levels(y, noise, (-1.0, 1.0), ("kerb", "gvm")) == ["kerb"]
    assert constant_levels(y + np.r_[[1e-3] + [0.0] * 7], noise, (-1.0, 1.0), ("kerb", "gvm")) == []


def test_f_ride_from_the_grades_says_why_it_is_not_given():
    """A grade without a surface (constant over the runs) leaves f_ride_from_grades out with a
    reason, never silently (the study flags it, the command prints it)."""
    from types import SimpleNamespace

    from rh_exudyn.files.bundled import DEFAULT_TARGETS, locate
    from rh_exudyn.metrics.scoring import load_targets
    from rh_exudyn.study.analyses import _f_ride_from_grades

    study = SimpleNamespace(targets_path=str(locate(DEFAULT_TARGETS, "targets")))
    grades = list(load_targets(study.targets_path).ride_weights)
    surf = SimpleNamespace(factors=("x1", "ballast"), predict=lambda X: X[:, 0])
    composed, why = _f_ride_from_grades(study, {g: surf for g in grades[1:]})
    assert composed is None and why.startswith(f"the grade(s) {grades[0]} have no surface")
    other = SimpleNamespace(factors=("x2", "ballast"), predict=lambda X: X[:, 0])
    composed, why = _f_ride_from_grades(study, {**{g: surf for g in grades[1:]}, grades[0]: other})
    assert composed is None and why == "the grades' surfaces are over different factors"
    composed, why = _f_ride_from_grades(study, {g: surf for g in grades})
    assert why is None and composed.factors == ("x1", "ballast")
    composed, why = _f_ride_from_grades(SimpleNamespace(targets_path="/nonexistent/targets.yaml"), {})
    assert composed is None and why.startswith("the targets file cannot be read")
