"""Tests of rh_exudyn.study.doe: fractional factorials, their checks, crossing, randomising."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rh_exudyn.study import doe
from rh_exudyn.errors import SpecError


def brute_force_resolution(X):
    """Shortest set of columns whose product is constant: an independent oracle."""
    k = X.shape[1]
    for r in range(1, k + 1):
        for cols in itertools.combinations(range(k), r):
            p = np.prod(X[:, cols], axis=1)
            if np.all(p == p[0]):
                return r
    return k + 1


# (factors, generators p, resolution) of the sizes the study uses or may use
SIZES = [(5, 1, 5), (7, 3, 4), (8, 2, 5), (8, 4, 4)]


@pytest.mark.parametrize("k, p, res", SIZES)
def test_design_properties(k, p, res):
    d = doe.fractional_factorial([f"x{i}" for i in range(1, k + 1)], resolution=res)
    assert d.coded.shape == (2 ** (k - p), k)
    assert set(np.unique(d.coded)) == {-1.0, 1.0}
    assert d.resolution == res
    # the resolution read off the matrix by brute force agrees (exact integer)
    assert brute_force_resolution(d.coded) == res
    assert len(d.defining_relation) == 2 ** p - 1
    assert min(len(w) for w in d.defining_relation) == res
    assert doe.is_orthogonal(d.coded, order=1)
    # 2FIs are clear of each other only at resolution V and higher
    assert doe.is_orthogonal(d.coded, order=2) == (res >= 5)
    # every run distinct (a regular fraction, no replicate)
    assert np.unique(d.coded, axis=0).shape[0] == d.n_runs


def test_default_is_montgomery_2_8_2_resolution_v():
    d = doe.fractional_factorial([f"x{i}" for i in range(1, 9)])
    # Montgomery (2012) Table 8.14: 2^(8-2)_V, G = ABCD, H = ABEF, 64 runs
    assert d.n_runs == 64 and d.resolution == 5
    assert d.generators == {"G": "ABCD", "H": "ABEF"}
    assert d.defining_relation == ["ABCDG", "ABEFH", "CDEFGH"]
    assert d.generators_named == {"x7": "x1:x2:x3:x4", "x8": "x1:x2:x5:x6"}
    np.testing.assert_array_equal(d.column("x7"), np.prod(d.coded[:, :4], axis=1))
    # standard (Yates) order: first factor changes fastest
    np.testing.assert_array_equal(d.coded[:4, :2], [[-1, -1], [1, -1], [-1, 1], [1, 1]])


def test_table_designs_have_their_stated_resolution():
    for (k, p), (res, gens) in doe._TABLE.items():
        d = doe.fractional_factorial(k, generators=gens, resolution=res)
        assert (d.n_runs, d.resolution) == (2 ** (k - p), res), (k, p)


def test_alias_chains_of_2_4_1():
    d = doe.fractional_factorial(list("ABCD"), generators={"D": "ABC"})
    # textbook 2^(4-1)_IV, I = ABCD (Montgomery 2012, Sec. 8.2)
    assert d.defining_relation == ["ABCD"]
    assert d.resolution == 4
    assert d.aliases["A"] == []  # A = BCD, beyond two-factor interactions
    assert doe.alias_chain(d, "A") == ["B:C:D"]
    assert d.aliases["A:B"] == ["C:D"]
    assert d.aliases["A:D"] == ["B:C"]
    assert doe.alias_chain(d, "A:B") == ["C:D"]


def test_negative_generator_and_factor_names():
    d = doe.fractional_factorial(["p", "q", "r", "s"], generators={"s": "-p*q*r"})
    assert d.defining_relation == ["-ABCD"]
    np.testing.assert_array_equal(d.column("s"), -d.column("p") * d.column("q") * d.column("r"))
    assert d.aliases["p:q"] == ["-r:s"]


def test_bad_generators_are_detected():
    names = [f"x{i}" for i in range(1, 9)]
    # G=ABCD, H=ABCE: GH = DEGH has length 4 -> resolution IV, not V
    with pytest.raises(SpecError, match=r"resolution IV .*DEGH.*resolution V was requested"):
        doe.fractional_factorial(names, generators={"G": "ABCD", "H": "ABCE"}, resolution=5)
    # without a requested resolution the lower resolution is reported, not hidden
    d = doe.fractional_factorial(names, generators="G=ABCD H=ABCE")
    assert d.resolution == 4 and "DEGH" in d.defining_relation
    with pytest.raises(SpecError, match="Unknown factor 'Z'"):
        doe.fractional_factorial(4, generators={"D": "ABZ"})
    with pytest.raises(SpecError, match="base factors only"):
        doe.fractional_factorial(5, generators={"D": "ABC", "E": "AD"})
    with pytest.raises(SpecError, match="unique"):
        doe.fractional_factorial(["a", "a", "b"])


def test_pydoe_fracfact_by_res_checked():
    import pydoe

    # pydoe's own search, analysed independently: it reached the resolution asked for
    for k, res in [(5, 5), (7, 4), (8, 5), (8, 4), (11, 5)]:
        a = doe.analyse(pydoe.fracfact_by_res(k, res))
        assert a["resolution"] >= res and a["regular"]
    # beyond the Montgomery table the wrapper falls back on pydoe and re-checks
    d = doe.fractional_factorial(11, resolution=5)
    assert d.n_runs == 128 and d.resolution == 5
    assert brute_force_resolution(d.coded) == 5


def test_cross_with_noise_doubles_runs_and_keeps_orthogonality():
    inner = doe.fractional_factorial([f"x{i}" for i in range(1, 9)])
    d = doe.cross(inner, "ballast")
    assert d.coded.shape == (128, 9)
    assert d.names[-1] == "ballast" and d.noise == ("ballast",)
    np.testing.assert_array_equal(d.coded[:64, :8], inner.coded)
    np.testing.assert_array_equal(d.coded[:64, 8], -1.0)
    np.testing.assert_array_equal(d.coded[64:, 8], 1.0)
    assert d.defining_relation == inner.defining_relation
    assert d.resolution == 5
    # every main effect, 2FI and control x noise interaction mutually orthogonal
    assert doe.is_orthogonal(d.coded, order=2)
    assert d.aliases["x6:ballast"] == []


def test_centre_points_and_face_centred_composite():
    d = doe.fractional_factorial(list("ABCDE"), n_centre=3)
    assert d.n_runs == 19 and d.n_centre == 3
    np.testing.assert_array_equal(d.coded[-3:], 0.0)
    assert d.resolution == 5  # centre runs do not enter the defining relation
    assert doe.is_orthogonal(d.coded, order=2)
    f = doe.face_centred_composite(list("ABCDE"), n_centre=2)
    # 16 factorial + 2 x 5 axial + 2 centre runs
    assert f.coded.shape == (28, 5) and f.kind == "face_centred_composite"
    axial = f.coded[16:26]
    np.testing.assert_array_equal(np.abs(axial).sum(axis=1), 1.0)
    assert doe.is_orthogonal(f.coded, order=1)
    with pytest.raises(SpecError, match="must have the factors"):
        doe.face_centred_composite(list("ABC"), base=doe.full_factorial(list("XYZ")))


def test_randomise_is_seeded_and_keeps_standard_order():
    d = doe.cross(doe.fractional_factorial(list("ABCDE")), "N")
    r1, r2, r3 = doe.randomise(d, 7), doe.randomise(d, 7), doe.randomise(d, 8)
    np.testing.assert_array_equal(r1.coded, r2.coded)
    assert not np.array_equal(r1.coded, r3.coded)
    order = np.argsort(r1.std_order)
    np.testing.assert_array_equal(r1.coded[order], d.coded)
    assert r1.seed == 7 and d.seed is None


def test_is_orthogonal_detects_non_orthogonal_columns():
    X = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [1, 1]], dtype=float)
    assert not doe.is_orthogonal(X)
    with pytest.raises(SpecError, match="'order'"):
        doe.is_orthogonal(X, order=3)


# ------------------------------------------------------------- size bound and `design` report


def test_a_design_above_the_size_bound_is_refused_with_its_size():
    names = [f"x{i}" for i in range(1, 21)]
    # before: a 2^20 full factorial (1048576 runs) was built and run
    with pytest.raises(SpecError, match=r"names: the design would have 1048576 runs \(2\^20\); expected at most "
                                        r"16384"):
        doe.full_factorial(names)
    with pytest.raises(SpecError, match=r"n_centre: the design would have 100000008 runs"):
        doe.full_factorial(3, n_centre=100_000_000)
    doe._check_size(doe.MAX_RUNS, "the bound itself", "names")  # allowed (building it takes minutes)


def _study(tmp_path, k, design):
    import yaml

    params = ["front.spring.rate", "front.anti_roll.diameter", "rear.spring.rate", "front.damper.scale",
              "rear.damper.scale", "front.tyre.pressure", "rear.tyre.pressure", "rear.anti_roll.added_wheel_rate"]
    factors = [{"name": f"x{i + 1}", "parameter": p, "mode": "relative", "low": "-10 %", "high": "10 %"}
               for i, p in enumerate(params[:k])]
    data = {"schema": "rh-exudyn/study", "version": 1, "name": "s", "vehicle": "compact_hatchback",
            "targets": "targets", "grading": "ride_grading",
            "events": ["belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch"],
            "factors": factors,
            "noise": {"name": "ballast", "levels": ["kerb_2front", "gvm"]}, "design": design}
    path = tmp_path / f"s{k}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_design_reports_the_resolution_the_matrix_has(tmp_path, cli):
    import json

    # 2 factors, resolution V asked: no fraction exists, the full factorial has no defining relation
    code, out, _ = cli("design", _study(tmp_path, 2, {"type": "fractional_factorial", "resolution": 5}))
    assert code == 0
    # before: "resolution: 3", below the V asked for, with no word of why
    assert "resolution:       none: no fraction of 2 factors reaches resolution V, so the full factorial " \
           "(4 runs) is used" in out
    code, out, _ = cli("design", _study(tmp_path, 8, {"type": "fractional_factorial", "resolution": 9}), "--json")
    rec = json.loads(out)["inner"]
    # before: silently a 256-run full factorial reported as resolution 9
    assert rec["kind"] == "full_factorial" and rec["n_runs"] == 256 and rec["resolution"] is None
    assert rec["requested_resolution"] == 9 and "reaches resolution IX" in rec["resolution_note"]
    code, out, _ = cli("design", _study(tmp_path, 8, {"type": "fractional_factorial"}))
    # the paper's 2^(8-2): shortest word ABCDG has 5 letters (Montgomery Table 8.14)
    assert "resolution:       V (shortest word of the defining relation" in out
