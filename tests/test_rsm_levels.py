"""The surface at every noise level (``rh_exudyn.study.rsm.predict_at_levels``): one function
for the optimiser, the trade-off front, the tolerance Monte Carlo, the Sobol indices and the
recommendation, checked on a planted surface whose per-level predictions are closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study import optimise, pareto, recommend, robustness, rsm, sensitivity


def surface(terms, factors):
    """A Surface with exactly the planted ``terms`` (no fit)."""
    nan = math.nan
    return rsm.Surface(response="y", factors=tuple(factors), terms=dict(terms),
                       p_values={t: 0.0 for t in terms}, std_errors={t: nan for t in terms},
                       conf_int={t: (nan, nan) for t in terms}, r2=nan, r2_adj=nan, r2_pred=nan,
                       residual_df=0, accuracy={}, elimination_log=[], curvature=None)


#: y = 2 + 3 A - B + 0.5 N + 1.5 A N + 0.25 B^2, the noise N in the middle of the columns
PLANTED = surface({"Intercept": 2.0, "A": 3.0, "B": -1.0, "N": 0.5, "A:N": 1.5, "B^2": 0.25}, ["A", "N", "B"])


def at_level(A, B, N):
    """The planted surface by hand: at N = -1 it is 1.5 + 1.5 A - B + B^2/4, at N = +1 2.5 + 4.5 A - B + B^2/4."""
    return 2.0 + 3.0 * A - B + 0.5 * N + 1.5 * A * N + 0.25 * B ** 2


X = np.array([[0.0, 0.0], [1.0, -1.0], [-0.5, 0.4], [0.2, 1.0]])  # controls A, B


def test_each_level_is_its_closed_form():
    got = rsm.predict_at_levels(PLANTED, X, "N", (-1.0, 1.0))
    assert got.shape == (4, 2)
    A, B = X[:, 0], X[:, 1]
    np.testing.assert_allclose(got[:, 0], 1.5 + 1.5 * A - B + 0.25 * B ** 2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got[:, 1], 2.5 + 4.5 * A - B + 0.25 * B ** 2, rtol=0, atol=1e-14)
    three = rsm.predict_at_levels(PLANTED, X, "N", (-1.0, 0.0, 1.0))
    np.testing.assert_allclose(three, np.column_stack([at_level(A, B, n) for n in (-1.0, 0.0, 1.0)]),
                               rtol=0, atol=1e-14)


def test_one_point_as_a_row_or_as_a_dict_with_the_centre_for_what_is_left_out():
    np.testing.assert_allclose(rsm.predict_at_levels(PLANTED, [1.0, -1.0], "N"), [[4.25, 8.25]], atol=1e-14)
    np.testing.assert_allclose(rsm.predict_at_levels(PLANTED, {"A": 1.0}, "N"), [[3.0, 7.0]], atol=1e-14)
    pts = rsm.points_at_levels(PLANTED, {"B": 0.4}, "N", (-1.0, 1.0))
    assert pts.shape == (1, 2, 3)
    np.testing.assert_array_equal(pts[0], [[0.0, -1.0, 0.4], [0.0, 1.0, 0.4]])  # columns A, N, B


def test_without_noise_one_column_the_surface_itself():
    plain = surface({"Intercept": 1.0, "A": 2.0, "A:B": -0.5}, ["A", "B"])  # y = 1 + 2 A - A B / 2
    A, B = X[:, 0], X[:, 1]
    for noise in (None, "", ()):
        got = rsm.predict_at_levels(plain, X, noise, (-1.0, 1.0))
        assert got.shape == (4, 1)
        np.testing.assert_allclose(got[:, 0], 1.0 + 2.0 * A - 0.5 * A * B, rtol=0, atol=1e-14)
    assert rsm.noise_settings(None) == [()]


def test_a_surface_without_the_noise_factor_is_the_same_at_every_level():
    plain = surface({"Intercept": 1.0, "A": 2.0, "A:B": -0.5}, ["A", "B"])
    got = rsm.predict_at_levels(plain, X, "N", (-1.0, 1.0))
    expected = 1.0 + 2.0 * X[:, 0] - 0.5 * X[:, 0] * X[:, 1]
    np.testing.assert_allclose(got, np.column_stack([expected, expected]), rtol=0, atol=1e-14)


def test_two_noise_factors_every_combination_the_last_changing_fastest():
    assert rsm.noise_settings(("N", "M"), (-1, 1)) == [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
    got = rsm.predict_at_levels(PLANTED, X, ("N", "M"), (-1.0, 1.0))  # the surface has N, not M
    A, B = X[:, 0], X[:, 1]
    np.testing.assert_allclose(got, np.column_stack([at_level(A, B, n) for n in (-1.0, -1.0, 1.0, 1.0)]),
                               rtol=0, atol=1e-14)


def test_bad_points_are_refused_naming_the_controls():
    with pytest.raises(SpecError, match=r"shape \(n, 2\) \(controls \['A', 'B'\]\), got shape \(4, 3\)"):
        rsm.predict_at_levels(PLANTED, np.zeros((4, 3)), "N")
    with pytest.raises(SpecError, match=r"expected controls of the surface \['A', 'B'\], got \['N'\]"):
        rsm.predict_at_levels(PLANTED, {"N": 1.0}, "N")


def test_the_stages_predict_the_same_closed_forms():
    """The optimiser's per-noise values, the tolerance study's nominal values, the front's check,
    the recommendation's points and the Sobol analysis read the one function."""
    per = optimise.predict(PLANTED, {"A": 1.0, "B": -1.0}, "N").per_noise
    assert per == pytest.approx({"N=-1": 4.25, "N=1": 8.25}, abs=1e-14)
    from rh_exudyn.files.spec import Factor

    factors = [Factor(name=n, parameter="front.spring.rate", low=10e3, high=30e3) for n in ("A", "B")]
    dist = robustness.distribution(PLANTED, {"A": 1.0, "B": -1.0}, factors, [], noise="N", reference=0.0, n=4)
    assert list(dist.nominal_per_noise.values()) == pytest.approx([4.25, 8.25], abs=1e-14)
    pts = rsm.points_at_levels(PLANTED, {"A": 1.0, "B": -1.0}, "N")[0]
    slopes = recommend.bound_slopes(PLANTED, {"A": 1.0, "B": -1.0}, "N", (-1.0, 1.0))
    # d/dA of the mean over N = 3; d/dB at B = -1: -1 + 0.5 B = -1.5 (outward at the low bound: +0.3)
    assert slopes["A"]["slope_per_coded"] == pytest.approx(3.0) and np.allclose(pts[:, 0], 1.0)
    assert slopes["B"]["per_10_percent_outward"] == pytest.approx(0.3)
    for module in (optimise, pareto, robustness, sensitivity):
        assert module.predict_at_levels is rsm.predict_at_levels
    assert recommend.points_at_levels is rsm.points_at_levels
