"""The one frequency-response type and its searches (rh_exudyn.metrics.frequency_response)
against closed forms, analytic (with the system) and sampled (measured, interpolated).

References, each written next to its test:

* first-order lag ``1 / (1 + s / w)``: ``|H|^2 = 1 / (1 + (w_f / w)^2)``, so the gain is
  ``L`` at ``w_f = w sqrt(1 / L^2 - 1)``: exactly ``w`` at the half-power level
  ``L = 1/sqrt(2)`` (-3.0103 dB), ``0.99763 w`` at the project's ``10^(-3/20)``;
* second-order ``w_n^2 / (s^2 + 2 zeta w_n s + w_n^2)``: with ``u = w / w_n``,
  ``(1 - u^2)^2 + (2 zeta u)^2 = 1 / L^2`` gives
  ``u^2 = 1 - 2 zeta^2 + sqrt((1 - 2 zeta^2)^2 - 1 + 1 / L^2)``, at half power the textbook
  ``w_n sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2))`` (Ogata, Modern Control
  Engineering, 5th ed., eq. 7-15 ff.);
* pure delay ``exp(-s T)``: phase ``-360 f T`` deg, gain 1;
* notch ``(s^2 + 2 z_z w_z s + w_z^2) / (s^2 + 2 z_p w_z s + w_z^2)``, ``z_z < z_p``: with
  ``t = (1 - u^2)^2 / u^2 >= 0`` the squared gain is ``(t + 4 z_z^2) / (t + 4 z_p^2)``,
  increasing in ``t``, so its minimum is exactly at ``w_z`` with depth ``z_z / z_p``.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from rh_exudyn.metrics.frequency_response import (
    MINUS_3DB,
    SEARCH_GRID_HZ,
    FrequencyResponse,
    polynomial_response,
)

HALF_POWER_DB = -10.0 * math.log10(2.0)  # -3.0103 dB: |H| = 1/sqrt(2)


def second_order(f_n, zeta, frequency_hz=SEARCH_GRID_HZ):
    wn = 2 * math.pi * f_n
    return FrequencyResponse.from_polynomials([wn**2], [1.0, 2 * zeta * wn, wn**2], frequency_hz)


def sampled(resp: FrequencyResponse, frequency_hz) -> FrequencyResponse:
    """The same curve as a measurement: values on ``frequency_hz``, no system."""
    f = np.asarray(frequency_hz, dtype=float)
    return FrequencyResponse(f, resp.system(f), resp.steady_state, label="sampled")


def second_order_bandwidth(f_n, zeta, level):
    a = 1 - 2 * zeta**2
    return f_n * math.sqrt(a + math.sqrt(a * a - 1 + 1 / level**2))


# ------------------------------------------------------------------ bandwidth, closed forms
@pytest.mark.parametrize("f_c", [0.05, 0.8, 3.0, 12.0])
def test_first_order_lag_bandwidth_is_its_corner_at_half_power(f_c):
    r = FrequencyResponse.from_polynomials([1.0], [1.0 / (2 * math.pi * f_c), 1.0])
    # reference w / (2 pi) exactly; tolerance 1e-10 relative: Brent's xtol 1e-12 Hz
    assert r.bandwidth_hz(HALF_POWER_DB) == pytest.approx(f_c, rel=1e-10)
    # the project's -3 dB, 10^(-3/20): w sqrt(10^0.3 - 1) / (2 pi) = 0.99763 f_c, not f_c
    assert r.bandwidth_hz() == pytest.approx(f_c * math.sqrt(10**0.3 - 1), rel=1e-10)
    assert abs(r.bandwidth_hz() / f_c - 1) > 2e-3  # a search at 1/sqrt(2) instead would fail above


@pytest.mark.parametrize("zeta", [0.2, 0.5, 1 / math.sqrt(2), 0.9, 1.5])
def test_second_order_bandwidth_closed_form(zeta):
    f_n = 1.3
    r = second_order(f_n, zeta)
    # Ogata's half-power form; tolerance 1e-10 relative (root finder)
    ogata = f_n * math.sqrt(1 - 2 * zeta**2 + math.sqrt(4 * zeta**4 - 4 * zeta**2 + 2))
    assert r.bandwidth_hz(HALF_POWER_DB) == pytest.approx(ogata, rel=1e-10)
    assert r.bandwidth_hz() == pytest.approx(second_order_bandwidth(f_n, zeta, MINUS_3DB), rel=1e-10)
    if zeta == 1 / math.sqrt(2):  # Butterworth: the half-power point is w_n itself
        assert r.bandwidth_hz(HALF_POWER_DB) == pytest.approx(f_n, rel=1e-10)


def test_sampled_bandwidth_interpolates_linearly_between_bins():
    f_n, zeta = 1.3, 0.5
    exact = second_order_bandwidth(f_n, zeta, MINUS_3DB)
    bins = np.arange(0.1, 4.0, 0.03)  # a sweep's FFT bins
    m = sampled(second_order(f_n, zeta), bins)
    bw = m.bandwidth_hz()
    # the value of the documented rule: the straight line through the bracketing bins
    i = int(np.argmax(m.normalised_gain < MINUS_3DB))
    g0, g1 = m.normalised_gain[i - 1], m.normalised_gain[i]
    assert bw == pytest.approx(bins[i - 1] + (MINUS_3DB - g0) * 0.03 / (g1 - g0), rel=1e-14)
    # and close to the closed form: linear interpolation over 0.03 Hz of a gain curved
    # like this one is off by h^2 |g''| / (8 |g'|) ~ 1e-4 Hz; tolerance 5e-4 Hz
    assert bw == pytest.approx(exact, abs=5e-4)
    assert bins[i - 1] <= bw < bins[i]


# ------------------------------------------------------------------ bandwidth, edge rule
def test_a_gain_that_never_falls_to_minus_3db_has_no_bandwidth():
    # a lead-lag whose gain stays at or above 0.8 over the range: NaN, not the range's end
    r = FrequencyResponse.from_polynomials([1.0, 1.0], [1.25, 1.0])
    assert r.normalised_gain.min() >= 0.8
    value, reason = r.bandwidth()
    assert math.isnan(value) and "does not fall to -3 dB between 0.001 and 20 Hz" in reason
    flat = FrequencyResponse(np.linspace(0.1, 4.0, 50), np.full(50, 2.0 + 0j), 2.0)
    assert math.isnan(flat.bandwidth_hz())


def test_a_gain_already_below_minus_3db_at_the_lowest_frequency_has_no_bandwidth():
    # a lag with its corner at 0.1 mHz, below the 1 mHz grid: the crossing is below the
    # range, NaN with the reason, not the grid's first frequency
    r = FrequencyResponse.from_polynomials([1.0], [1.0 / (2 * math.pi * 1e-4), 1.0])
    assert r.normalised_gain[0] < MINUS_3DB
    value, reason = r.bandwidth()
    assert math.isnan(value) and "below the range" in reason
    # the same rule on a measured curve
    m = sampled(r, np.linspace(0.1, 4.0, 40))
    assert math.isnan(m.bandwidth_hz())


def test_bandwidth_needs_a_finite_non_zero_steady_state():
    hp = FrequencyResponse.from_polynomials([1.0, 0.0], [1.0, 1.0])  # s / (s + 1): 0 at 0 Hz
    value, reason = hp.bandwidth()
    assert math.isnan(value) and "0 Hz gain" in reason
    nan = FrequencyResponse(np.linspace(0.1, 4.0, 10), np.ones(10, complex), math.nan)
    assert math.isnan(nan.bandwidth_hz())


def test_a_gain_exactly_at_the_level_on_a_grid_point_is_that_point():
    f = np.array([0.5, 1.0, 1.5, 2.0])
    g = np.array([1.0, MINUS_3DB, 0.5, 0.4])
    assert FrequencyResponse(f, g.astype(complex), 1.0).bandwidth_hz() == pytest.approx(1.0, rel=1e-15)


# ------------------------------------------------------------------ phase
@pytest.mark.parametrize("delay", [0.01, 0.08, 0.3])
def test_phase_of_a_pure_delay(delay):
    system = functools.partial(lambda T, f: np.exp(-2j * np.pi * np.asarray(f, float) * T), delay)
    r = FrequencyResponse.from_system(system, label="delay")
    for f in (0.3, 1.0, 7.7):
        # reference -360 f T deg, unwrapped through every turn; tolerance 1e-9 deg (round-off)
        assert r.phase_deg_at(f) == pytest.approx(-360.0 * f * delay, abs=1e-9)
        assert r.normalised_gain_at(f) == pytest.approx(1.0, abs=1e-14)
    # measured on a linear grid: the phase is linear in f, so interpolation is exact too
    m = sampled(r, np.linspace(0.05, 5.0, 400))
    assert m.phase_deg_at(1.0) == pytest.approx(-360.0 * delay, abs=1e-9)
    assert math.isnan(m.phase_deg_at(6.0))  # outside the grid


def test_phase_and_gain_of_a_first_order_lag_between_grid_points():
    f_c = 0.7
    r = FrequencyResponse.from_polynomials([1.0], [1.0 / (2 * math.pi * f_c), 1.0])
    f = 1.0
    assert f not in SEARCH_GRID_HZ
    # references -atan(f / f_c) and 1 / sqrt(1 + (f / f_c)^2); tolerances round-off
    assert r.phase_deg_at(f) == pytest.approx(-math.degrees(math.atan(f / f_c)), abs=1e-10)
    assert r.normalised_gain_at(f) == pytest.approx(1 / math.sqrt(1 + (f / f_c) ** 2), rel=1e-13)


# ------------------------------------------------------------------ gain minimum
def notch(f_z, z_zero, z_pole, frequency_hz=SEARCH_GRID_HZ):
    wz = 2 * math.pi * f_z
    return FrequencyResponse.from_polynomials([1.0, 2 * z_zero * wz, wz**2], [1.0, 2 * z_pole * wz, wz**2],
                                              frequency_hz)


def test_gain_minimum_of_a_notch_is_its_zero_frequency():
    r = notch(1.7, 0.05, 0.6)
    f_min, j, reason = r.gain_minimum(0.5, 3.0)
    # reference 1.7 Hz exactly (see the module docstring); tolerance 1e-8 relative:
    # bounded Brent to 1e-10 Hz on a flat minimum
    assert reason == "" and f_min == pytest.approx(1.7, rel=1e-8)
    assert r.gain_at(f_min) == pytest.approx(0.05 / 0.6, rel=1e-9)
    assert abs(SEARCH_GRID_HZ[j] - 1.7) / 1.7 < 4e-3  # the bracketing grid point
    # measured on a sweep's bins: the log-log parabola's vertex, within 1 % (its
    # documented purpose: a broad minimum between bins)
    m = sampled(r, np.arange(0.15, 3.6, 0.03))
    assert m.gain_minimum_hz(0.5) == pytest.approx(1.7, rel=0.01)


def test_the_gain_minimum_is_the_first_true_one_not_the_deepest():
    # a shallow notch at 1.2 Hz (depth 1/3), a deep one at 3 Hz (depth 1/60): the first
    # true minimum is the shallow one (the yaw zero before a roll-coupled dip); the
    # second notch shifts it by < 2 %
    first, deeper = notch(1.2, 0.2, 0.6), notch(3.0, 0.01, 0.6)
    both = FrequencyResponse.from_system(lambda x: first.system(x) * deeper.system(x))
    assert both.gain_minimum_hz(0.5, 5.0) == pytest.approx(1.2, rel=0.02)
    assert both.gain_minimum_hz(2.0, 5.0) == pytest.approx(3.0, rel=0.02)
    band = (both.frequency_hz > 0.5) & (both.frequency_hz < 5.0)
    assert both.frequency_hz[band][np.argmin(both.gain[band])] > 2.5  # the global minimum is the later one


def test_a_minimum_at_the_band_edge_is_no_minimum():
    # a lag falls to the band's top: no minimum; a notch cut at its zero: none either
    lag_ = FrequencyResponse.from_polynomials([1.0], [1.0 / (2 * math.pi * 0.7), 1.0])
    value, j, reason = lag_.gain_minimum(0.1, 5.0)
    assert math.isnan(value) and j == -1 and "edge" in reason
    value, _, reason = notch(1.7, 0.05, 0.6).gain_minimum(1.7, 4.0)
    assert math.isnan(value) and "edge" in reason
    # a minimum shallower than the 5 % prominence does not count
    shallow = notch(1.7, 0.59, 0.6)
    assert shallow.gain.min() > 0.95
    assert math.isnan(shallow.gain_minimum_hz(0.5, 3.0))


def test_fewer_than_three_bins_give_no_minimum():
    r = FrequencyResponse(np.array([1.0, 2.0]), np.array([1.0, 0.5], complex), 1.0)
    value, j, reason = r.gain_minimum()
    assert math.isnan(value) and j == -1 and "fewer than 3" in reason


# ------------------------------------------------------------------ peak, construction
@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.6])
def test_second_order_peak(zeta):
    f_n = 1.1
    ratio, f_peak = second_order(f_n, zeta, np.logspace(-3, math.log10(50), 4001)).peak()
    # references 1 / (2 zeta sqrt(1 - zeta^2)) at f_n sqrt(1 - 2 zeta^2); tolerances as
    # the handling tests' (1e-9 on the ratio, 1e-5 on a flat peak's frequency)
    assert ratio == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-9)
    assert f_peak == pytest.approx(f_n * math.sqrt(1 - 2 * zeta**2), rel=1e-5)
    assert second_order(f_n, 0.8).peak() == (1.0, 0.0)  # zeta >= 1/sqrt(2): no peak


def test_resampling_keeps_the_system_and_a_measured_curve_cannot():
    r = second_order(1.0, 0.4)
    grid = np.linspace(0.1, 3.0, 7)
    s = r.resampled(grid)
    np.testing.assert_allclose(s.response, polynomial_response(*_coefficients(1.0, 0.4), grid), rtol=1e-14)
    assert s.steady_state == r.steady_state and s.bandwidth_hz() == pytest.approx(r.bandwidth_hz(), rel=1e-10)
    with pytest.raises(ValueError, match="measured response 'sampled' has no system"):
        sampled(r, grid).resampled(SEARCH_GRID_HZ)


def _coefficients(f_n, zeta):
    wn = 2 * math.pi * f_n
    return [wn**2], [1.0, 2 * zeta * wn, wn**2]


def test_the_analytic_and_the_sampled_side_share_the_rule():
    # the same curve, analytic and measured on a fine grid, gives the same figures
    r = second_order(0.9, 0.45)
    fine = np.linspace(0.01, 5.0, 50001)
    m = sampled(r, fine)
    # tolerances: linear interpolation over 1e-4 Hz, ~1e-9 Hz; phase interpolation ~1e-6 deg
    assert m.bandwidth_hz() == pytest.approx(r.bandwidth_hz(), abs=1e-8)
    assert m.phase_deg_at(1.0) == pytest.approx(r.phase_deg_at(1.0), abs=1e-5)
    assert m.normalised_gain_at(1.0) == pytest.approx(r.normalised_gain_at(1.0), rel=1e-8)


def test_the_sweep_record_hands_its_curves_over_as_the_shared_type():
    # a sweep of the second-order a_y/delta above and a first-order yaw rate, on FFT bins:
    # frequency_metrics' figures are the shared searches on SweepResponse's curves
    from rh_exudyn.metrics import virtual_tests as vt

    f = np.arange(0.12, 3.6, 0.03)
    ay = sampled(second_order(0.9, 0.45), f).response * 6.0
    yaw = sampled(FrequencyResponse.from_polynomials([1.0], [1.0 / (2 * math.pi * 2.2), 1.0]), f).response * 0.3
    resp = vt.SweepResponse(f=f, a_y=ay, roll=np.full(f.shape, 0.01 + 0j), coherence=np.ones(f.shape), yaw_rate=yaw)
    a, y = resp.lateral_accel, resp.yaw_rate_response
    assert isinstance(a, FrequencyResponse) and a.system is None
    assert a.steady_state == pytest.approx(np.mean(np.abs(ay[:3])), rel=1e-15)  # the three lowest coherent bins
    m = vt.frequency_metrics(resp)
    assert m["lateral_accel_bandwidth_hz"] == a.bandwidth_hz()
    assert m["yaw_rate_bandwidth_hz"] == y.bandwidth_hz()
    assert m["yaw_rate_phase_1hz_deg"] == y.phase_deg_at(1.0) and m["lateral_accel_phase_1hz_deg"] == a.phase_deg_at(1.0)
    # and the measured figures agree with the analytic ones: within the bins' interpolation
    # error (0.03 Hz bins; 2e-3 Hz) and the low bins' departure from the 0 Hz gain (0.5 %)
    assert m["yaw_rate_bandwidth_hz"] == pytest.approx(2.2 * math.sqrt(10**0.3 - 1), rel=0.01)
    assert m["lateral_accel_phase_1hz_deg"] == pytest.approx(second_order(0.9, 0.45).phase_deg_at(1.0), abs=0.05)
