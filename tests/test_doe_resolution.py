"""Resolutions above the Montgomery table's, and the default resolution checked on pydoe's
designs beyond it (rh_exudyn.study.doe.fractional_factorial)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study import doe


def shortest_constant_product(X: np.ndarray) -> int:
    """Independent oracle: the fewest columns whose product is constant over the runs (the
    design's resolution), ``k + 1`` if none; exhaustive over all column subsets."""
    k = X.shape[1]
    for r in range(1, k + 1):
        for cols in itertools.combinations(range(k), r):
            p = np.prod(X[:, cols], axis=1)
            if np.all(p == p[0]):
                return r
    return k + 1


# (factors, requested resolution, runs of the smallest regular fraction reaching it, its
# resolution).  2^(k-1) with I = the product of all k factors has resolution k (Montgomery
# 2012, section 8.2); a 2^(k-2) reaches at most floor(2k/3) (two words w1, w2 and w1 w2 of
# total length <= 2k): VI for 9 and 10 factors, V for 8.
CASES = [(8, 6, 128, 8), (8, 7, 128, 8), (8, 8, 128, 8),
         (9, 7, 256, 9), (9, 9, 256, 9),
         (10, 6, 256, 6), (10, 7, 512, 10)]


@pytest.mark.parametrize("k, res, runs, got", CASES)
def test_a_fraction_is_used_where_one_reaches_the_resolution(k, res, runs, got):
    d = doe.fractional_factorial(k, resolution=res)
    assert d.kind == "fractional_factorial" and d.generators
    assert d.n_runs == runs  # not the 2^k full factorial
    assert shortest_constant_product(d.coded) == got
    assert d.resolution == got
    assert doe.full_factorial_note(d, res) is None
    # two levels, balanced, main effects orthogonal
    assert set(np.unique(d.coded)) == {-1.0, 1.0}
    assert np.array_equal(d.coded.T @ d.coded, runs * np.eye(k))


def test_a_resolution_no_fraction_reaches_still_gives_the_full_factorial():
    d = doe.fractional_factorial(8, resolution=9)
    assert d.n_runs == 256 and not d.generators
    assert "no fraction of 8 factors reaches resolution IX" in doe.full_factorial_note(d, 9)


def test_pydoes_design_beyond_the_table_is_checked_against_the_default_resolution(monkeypatch):
    import pydoe

    # plant a resolution-III construction for 11 factors (2^(11-7) = 16 runs, the
    # saturated design: F..L, M, N, O = products of pairs and triples of A..D)
    def low(k, res):
        return pydoe.fracfact("a b c d ab ac ad bc bd cd abc")

    monkeypatch.setattr(pydoe, "fracfact_by_res", low)
    assert shortest_constant_product(np.asarray(low(11, 5), dtype=float)) == 3
    with pytest.raises(SpecError, match=r"resolution III .*resolution V was expected"):
        doe.fractional_factorial(11)
    with pytest.raises(SpecError, match=r"resolution V was requested"):
        doe.fractional_factorial(11, resolution=5)


def test_pydoes_design_at_the_default_resolution_is_accepted():
    d = doe.fractional_factorial(11)  # pydoe's fracfact_by_res(11, 5)
    assert shortest_constant_product(d.coded) >= doe.DEFAULT_RESOLUTION
