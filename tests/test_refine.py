"""Sequential trust-region refinement on planted functions (no simulation)."""

import itertools

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study.refine import combine, local_design, refine, trust_region

NAMES = ["a", "b", "c"]
OPT = np.array([0.3, -0.5, 0.6])  # planted optimum inside the box


def quadratic(points, level):
    """6 - weighted distance to OPT, a ballast shift and a ballast x a interaction; the mean over
    the levels +-1 is maximal exactly at OPT (the interaction averages out)."""
    P = np.atleast_2d(points)
    return 6.0 - np.sum((P - OPT) ** 2 * np.array([1.0, 2.0, 0.5]), axis=1) + 0.3 * level + 0.1 * level * P[:, 0]


def simulator(func, calls=None):
    def sim(points, index, purpose):
        if calls is not None:
            calls.append((index, purpose, len(points)))
        return np.column_stack([func(points, -1.0), func(points, 1.0)])
    return sim


def test_local_design_is_a_composite_on_a_resolution_iv_fraction():
    d = local_design([f"x{i}" for i in range(1, 9)])
    # 2^(8-4) factorial runs + 16 axial + 1 centre (Montgomery Table 8.14: 2^(8-4)_IV is the smallest)
    assert d.shape == (33, 8)
    assert np.all(np.abs(d) <= 1.0)
    factorial = d[np.all(np.abs(d) == 1.0, axis=1)]
    axial = d[np.sum(d != 0.0, axis=1) == 1]
    centre = d[np.all(d == 0.0, axis=1)]
    assert len(factorial) == 16 and len(axial) == 16 and len(centre) == 1
    # factorial part: 16 distinct runs, balanced, main effects orthogonal
    assert len({tuple(r) for r in factorial}) == 16
    np.testing.assert_array_equal(factorial.T @ factorial, 16 * np.eye(8))
    # resolution IV from the design's words: the shortest product of columns that is
    # constant over the runs has four letters (exhaustive search) ...
    words = [cols for r in range(1, 9) for cols in itertools.combinations(range(8), r)
             if np.ptp(np.prod(factorial[:, cols], axis=1)) == 0]
    assert min(len(w) for w in words) == 4
    assert len(words) == 2 ** 4 - 1  # a 2^(8-4): 15 words in the defining relation
    # ... so no main effect is aliased with a two-factor interaction
    for i in range(8):
        for j, k in itertools.combinations([c for c in range(8) if c != i], 2):
            assert factorial[:, i] @ (factorial[:, j] * factorial[:, k]) == 0
    # axial points: each factor alone at -1 and at +1 (face-centred, alpha = 1)
    assert sorted(map(tuple, axial)) == sorted(tuple(s * e) for e in np.eye(8) for s in (-1.0, 1.0))


def test_trust_region_stays_inside_the_box_with_its_full_width():
    low, high = trust_region(np.array([1.0, -1.0, 0.0]), 0.25)
    np.testing.assert_allclose(low, [0.5, -1.0, -0.25])
    np.testing.assert_allclose(high, [1.0, -0.5, 0.25])


def test_refinement_reaches_the_planted_optimum_from_a_biased_start():
    start = OPT + np.array([0.4, 0.45, -0.35])  # a biased surface optimum, well off the truth
    conf = simulator(quadratic)(start[None, :], 0, "confirm")[0]
    calls = []
    res = refine(simulator(quadratic, calls), NAMES, start, 6.0, conf, 0.01)
    # the local quadratic is exact for a quadratic truth: one round lands on OPT
    np.testing.assert_allclose(res.best_point, OPT, atol=1e-6)
    assert res.best_confirmed == pytest.approx(6.0, abs=1e-9)
    assert res.stop == "confirmed"
    assert res.rounds[0].within_error and res.rounds[0].accepted
    # each round: the design (15 points for 3 factors: 2^3 + 6 axial + centre) and one confirmation,
    # every point at both noise levels
    assert calls[:2] == [(1, "design", 15), (1, "confirm", 1)]
    assert res.runs == 2 * (15 + 1) * len(res.rounds)


def test_refinement_improves_a_non_quadratic_function_over_rounds():
    def quartic(points, level):  # optimum at OPT, not quadratic: a local fit is only approximate
        P = np.atleast_2d(points)
        return 6.0 - np.sum(np.abs(P - OPT) ** 3, axis=1) - 0.5 * np.sum((P - OPT) ** 4, axis=1) + 0.2 * level
    start = np.array([-0.6, 0.4, -0.4])
    conf = simulator(quartic)(start[None, :], 0, "confirm")[0]
    res = refine(simulator(quartic), NAMES, start, 6.5, conf, 0.01, max_rounds=4, stall=1e-4)
    start_value = combine(conf)
    assert res.best_confirmed > start_value + 0.5  # start is 6 - 1.53 - 0.33 below the truth's 6.0
    assert np.linalg.norm(np.array(res.best_point) - OPT) < 0.25
    assert all(r.confirmed <= 6.0 + 1e-9 for r in res.rounds)  # nothing beats the planted maximum


def test_no_round_when_the_start_is_confirmed_within_the_surface_error():
    start = OPT.copy()
    conf = simulator(quadratic)(start[None, :], 0, "confirm")[0]
    res = refine(simulator(quadratic), NAMES, start, 6.05, conf, 0.1)  # shortfall 0.05 < error 0.1
    assert res.stop == "confirmed" and res.rounds == () and res.runs == 0


def test_worst_case_criterion_and_bad_options():
    assert combine([[7.0, 6.0]], "worst")[0] == 6.0
    assert combine([[7.0, 5.0]], "mean-kstd", 1.0)[0] == pytest.approx(5.0)  # 6 - 1 x std(ddof 0) = 1
    with pytest.raises(SpecError):
        refine(simulator(quadratic), NAMES, OPT, 6.0, [6.0, 6.0], 0.0, radius=0.0)
    with pytest.raises(SpecError):
        refine(simulator(quadratic), NAMES, OPT, 6.0, [6.0, 6.0], 0.0, shrink=1.0)
