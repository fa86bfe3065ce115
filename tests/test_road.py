"""Tests of rh_exudyn.sim.road: generators, ISO 8608 statistics, enveloping, wheel inputs, CSV."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from rh_exudyn.sim import road
from rh_exudyn.errors import SpecError
from rh_exudyn.sim.road import RoadProfile
from rh_exudyn.units import UNITS

V40 = 40 / 3.6   # m/s
V50 = 50 / 3.6   # m/s


def _all_tracks(p: RoadProfile):
    return np.concatenate([p.x, p.z_left, p.z_right])


# --------------------------------------------------------------------------------------
# RoadProfile
# --------------------------------------------------------------------------------------

def test_profile_validation():
    with pytest.raises(SpecError, match="same length"):
        RoadProfile(x=[0, 1, 2], z_left=[0, 0], z_right=[0, 0, 0])
    with pytest.raises(SpecError, match="at least 2 points"):
        RoadProfile(x=[0.0], z_left=[0.0], z_right=[0.0])
    with pytest.raises(SpecError, match="z_right: z_right must be finite"):
        RoadProfile(x=[0, 1], z_left=[0, 0], z_right=[0, np.nan])
    with pytest.raises(SpecError, match=r"x must be strictly increasing, got x\[1\] = 1.0 followed by x\[2\] = 1.0"):
        RoadProfile(x=[0, 1, 1], z_left=[0, 0, 0], z_right=[0, 0, 0])
    with pytest.raises(SpecError, match="1-D"):
        RoadProfile(x=[[0, 1]], z_left=[[0, 0]], z_right=[[0, 0]])


def test_profile_heights_flat_beyond_ends_and_read_only():
    p = RoadProfile(x=[1.0, 2.0, 3.0], z_left=[0.01, 0.03, 0.02], z_right=[-0.01, 0.0, 0.05])
    zl, zr = p.heights(np.array([-5.0, 1.0, 1.5, 3.0, 10.0]))
    # references: end rows (flat extension) and the midpoint of the first segment
    assert_allclose(zl, [0.01, 0.01, 0.02, 0.02, 0.02], rtol=0, atol=1e-15)
    assert_allclose(zr, [-0.01, -0.01, -0.005, 0.05, 0.05], rtol=0, atol=1e-15)
    sl, _ = p.slopes(np.array([0.5, 1.0, 1.5, 2.0, 3.0]))
    # segment slopes (0.03-0.01)/1 and (0.02-0.03)/1, right-continuous, 0 outside
    assert_allclose(sl, [0.0, 0.02, 0.02, -0.01, 0.0], rtol=0, atol=1e-15)
    with pytest.raises(ValueError):
        p.x[0] = 5.0


# --------------------------------------------------------------------------------------
# generators: common properties
# --------------------------------------------------------------------------------------

SMALL = {
    "belgian_blocks": dict(length=20.0, seed=3),
    "cats_eyes": dict(length=20.0),
    "potholes": dict(length=40.0, seed=3),
    "cross_ditch": dict(),
    "iso8608": dict(road_class="C", length=100.0, seed=3),
}


@pytest.mark.parametrize("kind", sorted(SMALL))
def test_generated_roads_fine_flat_lead_in_and_run_out(kind):
    p = road.generate(kind, **SMALL[kind])
    # sampling bound: <= 5 mm (1 kHz at 100 km/h moves 27.8 mm per step); 1e-9 for rounding
    assert np.diff(p.x).max() <= road.DEFAULT_DX + 1e-9
    assert p.x[0] == 0.0
    lead = p.x <= 2.0            # default lead_in = 2 m: exactly flat at z = 0
    assert np.all(p.z_left[lead] == 0.0) and np.all(p.z_right[lead] == 0.0)
    end_l, end_r = p.z_left[-1], p.z_right[-1]
    tail = p.x >= p.x[-1] - 2.0  # default run_out >= 2 m: flat at the end height
    assert np.all(p.z_left[tail] == end_l) and np.all(p.z_right[tail] == end_r)


@pytest.mark.parametrize("kind", ["belgian_blocks", "potholes", "iso8608"])
def test_seeded_roads_reproducible_bit_for_bit(kind):
    kw = dict(SMALL[kind])
    a = road.generate(kind, **kw)
    b = road.generate(kind, **kw)
    assert np.array_equal(_all_tracks(a), _all_tracks(b))
    kw["seed"] = 4
    c = road.generate(kind, **kw)
    assert a.x.size != c.x.size or not np.array_equal(_all_tracks(a), _all_tracks(c))


@pytest.mark.parametrize("kind", ["belgian_blocks", "iso8608"])
def test_correlated_tracks(kind):
    kw = dict(SMALL[kind])
    ind = road.generate(kind, **kw)
    cor = road.generate(kind, correlated=True, **kw)
    assert not np.array_equal(ind.z_left, ind.z_right)
    assert np.array_equal(cor.z_left, cor.z_right)
    assert np.array_equal(cor.z_left, ind.z_left)   # left track drawn first either way


@pytest.mark.parametrize("kind, kwargs, match", [
    ("belgian_blocks", dict(length=10, seed=1, height_sigma=-0.001),
     r"height_sigma: expected a value >= 0 and <= 0\.2 m, got -0\.001$"),
    ("belgian_blocks", dict(length=0, seed=1), r"length: expected a value > 0 and <= 5000 m, got 0$"),
    ("belgian_blocks", dict(length=10, seed=-1), r"seed: expected an integer >= 0, got -1$"),
    ("belgian_blocks", dict(length=10, seed=1.5), r"seed: expected an integer, got float 1\.5$"),
    ("belgian_blocks", dict(length=10, seed=1, chamfer=0.2),
     r"chamfer: expected a value < block_length \(0\.15 m\), got 0\.2 m$"),
    ("cats_eyes", dict(length=10, side="middle"), r"side: expected one of \['left', 'right'\], got 'middle'$"),
    ("cats_eyes", dict(length=10, height=-0.05), r"height: expected a value >= 0 and <= 0\.3 m, got -0\.05$"),
    ("cats_eyes", dict(length=10, spacing=0.1), r"spacing: expected a value > stud_length \(0\.15 m\), got 0\.1 m$"),
    ("potholes", dict(length=10, seed=1, depth=-0.06), r"depth: expected a value >= 0 and <= 0\.5 m, got -0\.06$"),
    ("potholes", dict(length=10, seed=1, mean_spacing=0.6),
     r"mean_spacing: expected mean_spacing \* \(1 - spacing_jitter\) > pothole_length \(0\.5 m\) so potholes do not "
     r"overlap, got 0\.6 \* \(1 - 0\.5\) = 0\.3 m$"),
    ("potholes", dict(length=10, seed=1, tracks="some"),
     r"tracks: expected one of \['both', 'independent', 'left', 'right'\], got 'some'$"),
    ("cross_ditch", dict(depth=-0.08), r"depth: expected a value >= 0 and <= 0\.5 m, got -0\.08$"),
    ("cross_ditch", dict(ditch_length=0.0), r"ditch_length: expected a value > 0 and <= 100 m, got 0\.0$"),
    ("cross_ditch", dict(dx=0.5), r"dx: expected a value >= 0\.0001 and <= 0\.05 m, got 0\.5$"),
    ("iso8608", dict(road_class="Z", length=10, seed=1),
     r"road_class: expected one of \['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'\], got 'Z'$"),
    ("iso8608", dict(road_class="c", length=10, seed=1), r"road_class: expected one of \[.*\], got 'c'$"),
    ("iso8608", dict(road_class="C", length=10, seed=1, n_max=0.01),
     r"n_max: expected a value > n_min \(0\.011 cycles/m\), got 0\.01 cycles/m$"),
])
def test_parameter_validation(kind, kwargs, match):
    with pytest.raises(SpecError, match=match) as info:
        road.GENERATORS[kind].func(**kwargs)
    assert info.value.key is not None and info.value.key in info.value.args[0]


# --------------------------------------------------------------------------------------
# ISO 8608
# --------------------------------------------------------------------------------------

def _rough(p):
    m = (p.x >= p.meta["rough_start"]) & (p.x <= p.meta["rough_end"])
    return p.x[m], p.z_left[m], p.z_right[m]


@pytest.mark.parametrize("road_class", ["B", "D"])
def test_iso8608_psd_matches_class(road_class):
    p = road.iso8608(road_class=road_class, length=2000.0, seed=11)
    _, zl, zr = _rough(p)
    h = p.meta["sample_spacing"]
    gd0 = road.ISO8608_GD_N0[road_class]
    for z in (zl, zr):
        # Welch, 100 m segments (0.01 cycles/m resolution), 39 averages
        f, psd = signal.welch(z, fs=1.0 / h, nperseg=int(round(100.0 / h)))
        band = (f >= 0.05) & (f <= 2.0)
        slope, icpt = np.polyfit(np.log10(f[band] / road.ISO8608_N0), np.log10(psd[band]), 1)
        # ISO 8608: Gd(n) = Gd(n0) (n/n0)^-2; tolerance: Welch scatter is a few % over
        # the fitted band (6 seeds tried: within 4 %), 15 % leaves margin; slope +-0.1
        assert slope == pytest.approx(-2.0, abs=0.1)
        assert 10 ** icpt == pytest.approx(gd0, rel=0.15)
        near = (f >= 0.08) & (f <= 0.125)        # the bins around n0 alone
        assert np.mean(psd[near] / (gd0 * (f[near] / 0.1) ** -2)) == pytest.approx(1.0, rel=0.15)


def test_iso8608_variance_is_sum_of_harmonics():
    p = road.iso8608(road_class="C", length=500.0, seed=2)
    _, zl, _ = _rough(p)
    period = zl[:-1]                 # the last point repeats the first (periodic sum)
    dn = p.meta["dn"]
    k = np.arange(math.ceil(0.011 / dn - 1e-9), math.floor(2.83 / dn + 1e-9) + 1)
    expected = np.sum(256e-6 * (k * dn / 0.1) ** -2.0 * dn)
    # Parseval: the variance over one period of a sum of harmonics is sum(A_k^2 / 2)
    assert np.var(period) == pytest.approx(expected, rel=1e-9)
    # ... and that sum approximates the integral of Gd over the band (Riemann sum, dn = 2 mm^-1)
    integral = 256e-6 * 0.1 ** 2 * (1 / 0.011 - 1 / 2.83)
    assert expected == pytest.approx(integral, rel=0.05)


def test_iso8608_class_ordering():
    # same seed: the classes differ only by Gd(n0), 4x per class -> amplitude 2x per class
    stds = [np.std(road.iso8608(road_class=c, length=100.0, seed=5).z_left) for c in "ABCDEFGH"]
    assert_allclose(np.array(stds[1:]) / np.array(stds[:-1]), 2.0, rtol=1e-9)
    assert road.ISO8608_GD_N0["A"] == 16e-6 and road.ISO8608_GD_N0["H"] == 262144e-6


# --------------------------------------------------------------------------------------
# events
# --------------------------------------------------------------------------------------

def test_cats_eyes_left_only_exact_height():
    p = road.cats_eyes(length=20.0)
    assert np.all(p.z_right == 0.0)
    starts = p.meta["stud_starts"]
    assert_allclose(starts, [2.0, 7.0, 12.0, 17.0], rtol=0, atol=1e-12)  # lead_in + k * 5 m
    # peak at each stud centre: height * cos(0) = 0.05 m exactly (centre is a sample)
    zl, _ = p.heights(starts + 0.075)
    assert_allclose(zl, 0.05, rtol=0, atol=1e-15)
    assert p.z_left.max() == pytest.approx(0.05, abs=1e-15)
    on = p.z_left > 0
    # each dome spans stud_length = 0.15 m: nonzero samples lie strictly inside a stud
    inside = np.zeros_like(on)
    for s in starts:
        inside |= (p.x > s) & (p.x < s + 0.15)
    assert np.array_equal(on, inside)
    right = road.cats_eyes(length=20.0, side="right")
    assert np.array_equal(right.z_right, p.z_left) and np.all(right.z_left == 0.0)


def test_single_sided_waves_closed_form():
    """z = h/2 (1 - cos(2 pi u / L)) on the left track from lead_in for `waves` wavelengths:
    crests of exactly h at lead_in + (k + 1/2) L, zero at each wave's start, flat right track."""
    p = road.single_sided_waves(wavelength=8.0, height=0.04, waves=4, lead_in=3.0, run_out=5.0)
    assert np.all(p.z_right == 0.0)
    crests = 3.0 + 8.0 * (np.arange(4) + 0.5)
    zl, _ = p.heights(crests)
    assert_allclose(zl, 0.04, rtol=0, atol=1e-15)
    zl, _ = p.heights(3.0 + 8.0 * np.arange(5))
    assert_allclose(zl, 0.0, rtol=0, atol=1e-15)
    x = np.linspace(3.0, 35.0, 1001)
    zl, _ = p.heights(x)
    assert_allclose(zl, 0.02 * (1 - np.cos(2 * np.pi * (x - 3.0) / 8.0)), rtol=0, atol=2e-6)  # linear between samples
    assert p.x[-1] == pytest.approx(3.0 + 32.0 + 5.0, abs=1e-12) and p.meta["waves"] == 4
    right = road.single_sided_waves(side="right")
    assert np.all(right.z_left == 0.0) and right.z_right.max() == pytest.approx(0.04, abs=1e-15)
    for bad, match in (({"waves": 0}, r"waves: expected an integer >= 1 and <= 100, got 0$"),
                       ({"wavelength": 0.0}, r"wavelength: expected a value > 0 and <= 100 m, got 0\.0$"),
                       ({"height": -0.01}, r"height: expected a value >= 0 and <= 0\.3 m, got -0\.01$"),
                       ({"side": "both"}, r"side: expected one of \['left', 'right'\], got 'both'$")):
        with pytest.raises(SpecError, match=match):
            road.single_sided_waves(**bad)


def test_cross_ditch_depth_and_length_exact():
    p = road.cross_ditch()
    assert np.array_equal(p.z_left, p.z_right)
    # 1-cos dip: minimum -depth at lead_in + ditch_length / 2 (an exact sample)
    assert p.z_left.min() == pytest.approx(-0.08, abs=1e-15)
    assert p.heights(2.0 + 1.25)[0] == pytest.approx(-0.08, abs=1e-15)
    inside = (p.x > 2.0) & (p.x < 4.5)
    assert np.all(p.z_left[inside] < 0.0)
    assert np.all(np.abs(p.z_left[~inside]) <= 1e-15)    # cos(2 pi) rounding only
    # >= 3 s of flat road after the ditch at 40 km/h (METHOD section 2)
    assert p.x[-1] - 4.5 >= 3.0 * V40


def test_potholes_depth_spacing_tracks():
    p = road.potholes(length=200.0, seed=7)
    assert np.array_equal(p.z_left, p.z_right)          # tracks="both"
    assert p.z_left.min() == pytest.approx(-0.06, abs=1e-15)
    starts = p.meta["starts_left"]
    gaps = np.diff(starts)
    # spacing 6 m * (1 +- 0.5): in [3, 9] m, and irregular
    assert gaps.min() >= 3.0 - 1e-12 and gaps.max() <= 9.0 + 1e-12 and np.std(gaps) > 0.3
    # flat bottom of length 0.5 - 2 * 0.05 = 0.4 m at exactly -depth in every pothole
    zl, _ = p.heights(starts[:, None] + np.linspace(0.05, 0.45, 9)[None, :])
    assert_allclose(zl, -0.06, rtol=0, atol=1e-15)
    zl, _ = p.heights(starts + 0.5 + 1e-9)
    assert_allclose(zl, 0.0, rtol=0, atol=1e-9)
    ind = road.potholes(length=200.0, seed=7, tracks="independent")
    assert not np.array_equal(ind.z_left, ind.z_right)
    left = road.potholes(length=200.0, seed=7, tracks="left")
    assert np.all(left.z_right == 0.0) and left.z_left.min() < -0.059


def test_belgian_block_statistics():
    p = road.belgian_blocks(length=300.0, seed=21)
    edges = p.meta["block_edges"]
    centres = 0.5 * (edges[:-1] + edges[1:])
    zl, zr = p.heights(centres)
    n = centres.size
    assert n == 2000                                          # 300 m / 0.15 m
    assert np.array_equal(zl, p.meta["block_heights_left"])  # flat block tops
    # sample std of n normal heights: standard error sigma / sqrt(2 n) = 1.6 %; 6 % allowed
    assert np.std(zl) == pytest.approx(0.005, rel=0.06)
    assert np.std(zr) == pytest.approx(0.005, rel=0.06)
    assert abs(np.mean(zl)) < 4 * 0.005 / math.sqrt(n)      # mean 0, 4 standard errors
    # independent tracks: correlation standard error 1/sqrt(n) = 0.022; 0.1 allowed
    assert abs(np.corrcoef(zl, zr)[0, 1]) < 0.1
    # edges: ramps of exactly chamfer = 5 mm centred on each edge
    e = edges[5]
    z_before, z_after = p.heights(e - 0.0025)[0], p.heights(e + 0.0025)[0]
    assert z_before == zl[4] and z_after == zl[5]


# --------------------------------------------------------------------------------------
# enveloping
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["tandem", "moving_average", "none"])
def test_envelop_keeps_constant_exactly(method):
    x = np.arange(0.0, 10.0, 0.005)
    z = np.full_like(x, 0.0123)
    assert np.array_equal(road.envelop(x, z, 0.15, method), z)


def test_envelop_long_sine():
    lc = 0.15
    lam = 20 * lc
    x = np.arange(0.0, 30.0, 0.005)
    z = 0.01 * np.sin(2 * np.pi * x / lam)
    mid = (x > 5.0) & (x < 25.0)
    for method in ("tandem", "moving_average"):
        ze = road.envelop(x, z, lc, method)
        amp = 0.5 * (ze[mid].max() - ze[mid].min())
        assert abs(amp / 0.01 - 1.0) < 0.01            # brief: < 1 % at lambda = 20 lc
    # analytic oracles: moving average of a sine scales it by sinc(lc / lambda) (exact
    # integral of the 5 mm interpolant: 1e-4); tandem crest = cos(pi l_s / lambda), l_s = 0.8 lc
    ma = road.envelop(x, z, lc, "moving_average")
    assert 0.5 * (ma[mid].max() - ma[mid].min()) == pytest.approx(0.01 * np.sinc(lc / lam), rel=1e-4)
    ta = road.envelop(x, z, lc, "tandem")
    assert ta[mid].max() == pytest.approx(0.01 * math.cos(math.pi * 0.8 * lc / lam), rel=1e-4)


@pytest.mark.parametrize("method", ["tandem", "moving_average"])
def test_envelop_smooths_stud(method):
    p = road.cats_eyes(length=1.0, height=0.05, stud_length=0.15)
    ze = road.envelop(p.x, p.z_left, 0.15, method)
    assert ze.max() < 0.05                          # lower peak than the 50 mm stud
    assert ze.max() > 0.02                          # ... but still clearly felt
    support = p.x[ze > 1e-6]
    assert support.max() - support.min() > 0.15 + 0.1   # longer than the stud
    assert np.all(ze >= -1e-15)                     # no undershoot on a bump
    if method == "moving_average":
        # a moving average preserves area: integral of the dome = 0.05 * 0.15 * 2/pi
        assert np.trapezoid(ze, p.x) == pytest.approx(np.trapezoid(p.z_left, p.x), rel=1e-6)


def test_envelop_nonuniform_input_matches_uniform():
    x = np.arange(0.0, 6.0, 0.005)
    z = np.where((x > 2) & (x < 2.15), 0.05, 0.0)
    ze = road.envelop(x, z, 0.15, "moving_average")
    xn = np.sort(np.concatenate([x, x[:-1] + 0.0017]))     # irregular sampling of the same road
    zn = np.interp(xn, x, z)
    zen = road.envelop(xn, zn, 0.15, "moving_average", dx=0.005)
    # resampled on the original 5 mm grid: same result up to rounding
    assert_allclose(np.interp(x, xn, zen), ze, rtol=0, atol=1e-12)


def test_envelop_validation():
    x = np.arange(0.0, 1.0, 0.01)
    with pytest.raises(SpecError, match="method must be one of 'tandem', 'moving_average', 'none'"):
        road.envelop(x, x, 0.15, "median")
    with pytest.raises(SpecError, match="contact_length must be > 0 m"):
        road.envelop(x, x, 0.0)


# --------------------------------------------------------------------------------------
# corner inputs
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("enveloping", ["tandem", "moving_average", "none"])
def test_rear_equals_front_delayed(enveloping):
    p = road.belgian_blocks(length=30.0, seed=9)
    wheelbase = 2.6
    t = np.arange(0.0, 3.0, 0.001)
    lag = wheelbase / V50
    z, zd = road.corner_inputs(p, speed=V50, wheelbase=wheelbase, t=t, contact_length=(0.15, 0.15),
                               enveloping=enveloping)
    zs, zds = road.corner_inputs(p, speed=V50, wheelbase=wheelbase, t=t - lag,
                                 contact_length=(0.15, 0.15), enveloping=enveloping)
    assert z.shape == (t.size, 4) and zd.shape == (t.size, 4)
    # rear at t == front at t - L/V bit for bit: the rear position is computed as
    # x0 + V (t - L/V), the very expression of the front position at t - L/V
    assert np.array_equal(z[:, 2:], zs[:, :2])
    assert np.array_equal(zd[:, 2:], zds[:, :2])
    assert np.any(z[:, 2:] != 0.0)


def test_corner_order_and_flat_before_first_x():
    p = road.cats_eyes(length=5.0, lead_in=0.5)
    t = np.linspace(0.0, 1.0, 2001)
    z, _ = road.corner_inputs(p, speed=10.0, wheelbase=2.5, t=t, contact_length=0.15)
    assert np.all(z[:, 1] == 0.0) and np.all(z[:, 3] == 0.0)   # FR, RR: smooth right track
    assert z[:, 0].max() > 0.02 and z[:, 2].max() > 0.02        # FL, RL: studs
    q = RoadProfile(x=[0.0, 1.0, 2.0], z_left=[0.01, 0.02, 0.03], z_right=[-0.01, -0.01, 0.0])
    z, zd = road.corner_inputs(q, speed=2.0, wheelbase=2.0, t=t, enveloping="none")
    before = t < 1.0                       # rear axle (x0 - L = -2 m) reaches x = 0 at t = 1 s
    assert np.all(z[before, 2] == 0.01) and np.all(z[before, 3] == -0.01)
    assert np.all(zd[before, 2:] == 0.0)
    # front on the first segment: slope 0.01 m/m at 2 m/s -> 0.02 m/s
    first = t < 0.5
    assert_allclose(zd[first, 0], 0.02, rtol=1e-12)
    assert_allclose(z[first, 0], 0.01 + 0.01 * 2.0 * t[first], rtol=0, atol=1e-15)
    z, zd = road.corner_inputs(q, speed=2.0, wheelbase=2.0, t=[5.0], enveloping="none", x0=0.0)
    assert_allclose(z, [[0.03, 0.0, 0.03, 0.0]], atol=1e-15)     # beyond the last x: last row
    assert np.all(zd == 0.0)


def test_corner_zdot_is_time_derivative():
    p = road.cross_ditch()
    t = np.arange(0.0, 1.0, 0.001)
    z, zd = road.corner_inputs(p, speed=V40, wheelbase=2.6, t=t, enveloping="none")
    u = V40 * t - 2.0
    inside = (u > 0) & (u < 2.5)
    exact = np.where(inside, -0.04 * (2 * np.pi / 2.5) * np.sin(2 * np.pi * u / 2.5) * V40, 0.0)
    # chord slope of the 5 mm interpolant vs exact derivative: |err| <= V h/2 max|z''| = 7e-3 m/s
    assert_allclose(zd[:, 0], exact, rtol=0, atol=0.01)


def test_corner_inputs_own_contact_length_per_axle():
    p = road.cats_eyes(length=1.0)
    t = np.arange(0.0, 1.5, 0.0005)
    z, _ = road.corner_inputs(p, speed=V50, wheelbase=2.6, t=t, contact_length=(0.12, 0.2),
                              enveloping="moving_average")
    assert z[:, 2].max() < z[:, 0].max()          # longer rear patch: lower peak


def test_corner_inputs_envelop_each_axle_with_its_tyre_radius():
    # a 40 mm step on both tracks; the tandem cams of each axle get its tyre's free radius
    # as both half axes: the enveloped road is envelop(..., cam_half_length=r, cam_height=r)
    x = np.arange(0.0, 6.0, 0.005)
    step = np.where(x >= 3.0, 0.04, 0.0)
    p = RoadProfile(x=x, z_left=step, z_right=step)
    radii, lengths = (0.25, 0.35), (0.14, 0.12)
    fn = road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=lengths, tyre_radius=radii)
    assert fn.rear is not fn.front
    for prof, cl, r in ((fn.front, lengths[0], radii[0]), (fn.rear, lengths[1], radii[1])):
        raw = p.heights(prof.x)[0]
        ref = road.envelop(prof.x, raw, cl, cam_half_length=r, cam_height=r)
        assert_allclose(prof.z_left, ref, rtol=0, atol=1e-15)
        assert_allclose(prof.z_right, ref, rtol=0, atol=1e-15)
        # and not the library's default 0.30 m cams: a smaller tyre rides up later, a bigger sooner
        default = road.envelop(prof.x, raw, cl)
        ahead = prof.x < 3.0
        assert np.max(np.abs(ref - default)) > 1e-3
        assert np.all(np.sign(ref - default)[ahead & (np.abs(ref - default) > 1e-9)] == (1 if r > 0.30 else -1))
    # one radius for both axles, same patch: one profile read by both (rear = front delayed)
    same = road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=0.14, tyre_radius=0.2916)
    assert same.rear is same.front
    assert same.front.meta["enveloping"]["cam_half_length"] == same.front.meta["enveloping"]["cam_height"] == 0.2916
    # without a radius the library default stays: 0.30 m cams
    plain = road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=0.14)
    assert plain.front.meta["enveloping"]["cam_half_length"] == plain.front.meta["enveloping"]["cam_height"] == 0.30
    # a radius and a cam size in envelop_options at once is ambiguous
    with pytest.raises(SpecError, match=r"tyre_radius sets the cams' half axes; give it or envelop_options "
                                        r"\['cam_height'\], not both"):
        road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=0.14, tyre_radius=0.29,
                                   envelop_options={"cam_height": 0.2})
    with pytest.raises(SpecError, match=r"tyre_radius must be > 0 m"):
        road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=0.14, tyre_radius=(0.29, 0.0))
    with pytest.raises(SpecError, match=r"tyre_radius must be one length or \(front, rear\)"):
        road.corner_input_function(p, speed=V50, wheelbase=2.5, contact_length=0.14, tyre_radius=(0.29, 0.3, 0.3))


def test_corner_inputs_validation():
    p = road.cross_ditch()
    t = np.linspace(0, 1, 11)
    with pytest.raises(SpecError, match="speed must be > 0 m/s, got 0"):
        road.corner_inputs(p, speed=0, wheelbase=2.6, t=t, contact_length=0.15)
    with pytest.raises(SpecError, match="wheelbase must be > 0 m, got -1"):
        road.corner_inputs(p, speed=10, wheelbase=-1, t=t, contact_length=0.15)
    with pytest.raises(SpecError, match="t must be strictly increasing"):
        road.corner_inputs(p, speed=10, wheelbase=2.6, t=t[::-1], contact_length=0.15)
    with pytest.raises(SpecError, match="contact_length .* is required"):
        road.corner_inputs(p, speed=10, wheelbase=2.6, t=t)


# --------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------

def test_csv_reads_spaces_comments_and_column_order(tmp_path):
    f = tmp_path / "measured.csv"
    f.write_text("# measured on track 3\nz_right, x, z_left\n0.0, 0.0, 0.001\n\n0.002, 0.5, 0.003\n"
                 "0.004,1.0,  0.005\n")
    p = road.from_csv(f)
    assert p.name == "measured"
    assert_allclose(p.x, [0.0, 0.5, 1.0], atol=0)
    assert_allclose(p.z_left, [0.001, 0.003, 0.005], atol=0)
    assert_allclose(p.z_right, [0.0, 0.002, 0.004], atol=0)
    assert road.generate("csv", path=str(f)) == p


@pytest.mark.parametrize("text, key, match", [
    ("x,z_left\n0,0\n1,0\n", "z_right", "missing column 'z_right'"),
    ("x,z_left,z_right,speed\n0,0,0,1\n1,0,0,1\n", "speed", "unknown column 'speed'"),
    ("x,z_left,z_right\n0,0,0\n1,abc,0\n", "row 3", "column 'z_left': expected a number .m., found 'abc'"),
    ("x,z_left,z_right\n0,0,0\n1,0,nan\n", "row 3", "column 'z_right': expected a finite number"),
    ("x,z_left,z_right\n0,0,0\n2,0,0\n1,0,0\n", "row 4", "strictly increasing"),
    ("x,z_left,z_right\n0,0,0\n0,0,0\n", "row 3", "strictly increasing"),
    ("x,z_left,z_right\n0,0,0\n", "x", "at least 2 data rows, found 1"),
    ("x,z_left,z_right\n0,0\n1,0,0\n", "row 2", "expected 3 cells, found 2"),
])
def test_csv_errors_name_file_and_key(tmp_path, text, key, match):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(SpecError, match=match) as info:
        road.from_csv(f)
    assert info.value.file == str(f) and info.value.key == key
    assert str(info.value).startswith(f"{f}: {key}: ")


def test_csv_missing_file(tmp_path):
    f = tmp_path / "nope.csv"
    with pytest.raises(SpecError, match="nope.csv: road profile CSV not found") as info:
        road.from_csv(f)
    assert info.value.file == str(f)


# --------------------------------------------------------------------------------------
# registry
# --------------------------------------------------------------------------------------

def test_registry_describes_every_generator():
    # each function's signature is its declared parameters: tests/test_road_arguments.py
    assert set(road.GENERATORS) == {"belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch",
                                    "iso8608", "csv", "opencrg"}
    for kind, gen in road.GENERATORS.items():
        for name, spec in gen.params.items():
            if spec.kind == "quantity":
                assert spec.dimension in UNITS
            assert spec.doc
        assert gen.has_seed == (kind in ("belgian_blocks", "potholes", "iso8608"))
        if gen.has_seed:
            assert gen.params["seed"].kind == "int"
    assert road.GENERATORS["csv"].params["path"].kind == "str"


def test_generate_converts_units_and_checks_keys():
    a = road.generate("cats_eyes", length="10 m", height="50 mm", spacing="500 cm")
    b = road.cats_eyes(length=10.0, height=0.05, spacing=5.0)
    assert a == b
    c = road.generate("potholes", length=20, seed=1, spacing_jitter="20 %")
    assert c == road.potholes(length=20, seed=1, spacing_jitter=0.2)
    with pytest.raises(SpecError, match="unknown road kind 'gravel'"):
        road.generate("gravel")
    with pytest.raises(SpecError, match="unknown parameter 'heigth' for road kind 'cats_eyes'"):
        road.generate("cats_eyes", length=10, heigth=0.05)
    with pytest.raises(SpecError, match="missing parameter.*seed"):
        road.generate("potholes", length=10)
    with pytest.raises(SpecError, match="unknown unit 'N'"):
        road.generate("cross_ditch", depth="80 N")
    with pytest.raises(SpecError, match=r"side: expected one of \['left', 'right'\], got 'centre'"):
        road.generate("cats_eyes", length=10, side="centre")
    with pytest.raises(SpecError, match="seed: expected an integer"):
        road.generate("potholes", length=10, seed="1")


def test_rear_equals_front_shifted_by_index():
    # L/V = 2.5 m / 10 m/s = 0.25 s = 250 steps of 1 ms: rear[k + 250] == front[k] up to the
    # rounding of t (~1e-16 s -> ~1e-15 m); z is continuous so 1e-12 m holds
    p = road.potholes(length=30.0, seed=2)
    t = np.arange(4000) * 1e-3
    z, _ = road.corner_inputs(p, speed=10.0, wheelbase=2.5, t=t, contact_length=0.16)
    assert_allclose(z[250:, 2:], z[:-250, :2], rtol=0, atol=1e-12)
    assert z[:, 0].min() < -0.03


def test_corner_input_function_matches_arrays():
    p = road.cats_eyes(length=10.0)
    t = np.linspace(0.0, 2.0, 401)
    fn = road.corner_input_function(p, speed=V50, wheelbase=2.6, contact_length=(0.14, 0.16))
    z, zd = road.corner_inputs(p, speed=V50, wheelbase=2.6, t=t, contact_length=(0.14, 0.16))
    z1, zd1 = fn(t[123])
    assert z1.shape == (4,) and np.array_equal(z1, z[123]) and np.array_equal(zd1, zd[123])
