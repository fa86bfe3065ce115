"""ISO 7401 transient handling metrics: the step-steer extraction on planted responses,
the linear models' step responses and frequency figures against independent models,
and the bundled car analytic against simulated."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize, signal

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.metrics import handling as hd
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.units import DEG, G


def _lsim(num, den, test, dt=1e-3):
    delta = vt.step_input(test, dt)
    t = np.arange(delta.size) * dt
    _, y, _ = signal.lsim((num, den), delta, t)
    return t, delta, y


# ------------------------------------------------------------------ planted step responses
def test_first_order_step_response_time_and_no_overshoot():
    tau = 0.12
    test = vt.StepTest(amplitude=0.2, settle=1.0, rise=1e-4, hold=4.0)
    t, _, y = _lsim([1.0], [tau, 1.0], test)
    notes = {}
    m = vt.step_metrics({"t": t, "yaw_rate": y, "a_y": 5.0 * y}, test, notes)
    # closed form: 1 - exp(-t / tau) reaches 0.9 at tau ln 10 (step at t = settle; the
    # times count from 50 % of the 0.1 ms rise, 0.05 ms later); 1 ms samples, interpolated
    assert m["yaw_rate_response_time_s"] == pytest.approx(tau * math.log(10.0), abs=1e-3)
    assert m["lateral_accel_response_time_s"] == pytest.approx(tau * math.log(10.0), abs=1e-3)
    # a first-order response has no peak: overshoot 0, peak time NaN with its reason
    assert m["yaw_rate_overshoot_percent"] == 0.0
    assert math.isnan(m["yaw_rate_peak_response_time_s"])
    assert "no peak" in notes["yaw_rate_peak_response_time_s"]


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_second_order_step_response_time_peak_and_overshoot(zeta):
    wn = 2 * math.pi * 1.2
    test = vt.StepTest(amplitude=0.3, settle=1.0, rise=1e-4, hold=6.0)
    t, _, y = _lsim([wn**2], [1.0, 2 * zeta * wn, wn**2], test)
    m = vt.step_metrics({"t": t, "yaw_rate": y}, test)
    wd = wn * math.sqrt(1 - zeta**2)

    def unit(tt):  # closed-form unit step response of the oscillator
        return 1 - math.exp(-zeta * wn * tt) * (math.cos(wd * tt) + zeta / math.sqrt(1 - zeta**2) * math.sin(wd * tt))

    t90 = optimize.brentq(lambda tt: unit(tt) - 0.9, 1e-6, math.pi / wd)  # first crossing, before the peak
    assert m["yaw_rate_response_time_s"] == pytest.approx(t90, abs=1e-3)
    # closed forms: peak time pi / w_d, overshoot exp(-pi zeta / sqrt(1 - zeta^2))
    assert m["yaw_rate_peak_response_time_s"] == pytest.approx(math.pi / wd, abs=1e-3)
    assert m["yaw_rate_overshoot_percent"] == pytest.approx(
        100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), abs=0.05)


def test_an_unsettled_response_is_nan_with_a_reason_never_zero_seconds():
    # a yaw rate that oscillates undamped about a small mean: its "steady state" is no
    # steady state.  The earlier extraction normalised by the last second's mean and read
    # the first sample after the step (already "above 90 %") as a 0 s response time.
    test = vt.StepTest(amplitude=0.2, settle=1.0, rise=0.15, hold=4.0)
    t = np.arange(0, 5.15 + 1e-9, 0.01)
    r = np.where(t > 1.0, 0.01 + 0.1 * np.sin(2 * math.pi * (t - 1.0)), 0.0)
    notes = {}
    m = vt.step_metrics({"t": t, "yaw_rate": r, "a_y": 10 * r}, test, notes)
    for k in vt.STEP_METRICS:
        if k == "yaw_rate_overshoot_percent":
            continue
        assert math.isnan(m[k]), k
        assert "has not settled" in notes[k]
    # no response at all: NaN with the reason too, not an exception or 0 s
    notes = {}
    m = vt.step_metrics({"t": t, "yaw_rate": 0 * t}, test, notes)
    assert math.isnan(m["yaw_rate_response_time_s"]) and "no steady yaw rate" in notes["yaw_rate_response_time_s"]


def test_a_negative_step_is_measured_like_a_positive_one():
    tau = 0.1
    pos = vt.StepTest(amplitude=0.2, settle=1.0, rise=1e-4, hold=3.0)
    neg = vt.StepTest(amplitude=-0.2, settle=1.0, rise=1e-4, hold=3.0)
    t, _, y = _lsim([1.0], [tau, 1.0], pos)
    a = vt.step_metrics({"t": t, "yaw_rate": y}, pos)
    b = vt.step_metrics({"t": t, "yaw_rate": -y}, neg)
    assert b["yaw_rate_response_time_s"] == pytest.approx(a["yaw_rate_response_time_s"], abs=1e-12)


# ------------------------------------------------------------------ the linear models
BIKE = dict(total_mass=1250.0, yaw_inertia=1750.0, a=1.0, wheelbase=2.42, c_front=28000.0, c_rear=40000.0,
            speed=27.78)


def _rk4_bicycle(p, delta_of_t, t_end, dt):
    """An independent bicycle model: M (v' + V r) = F_f + F_r, J r' = a F_f - b F_r,
    F_f = C_F (delta - (v + a r)/V), F_r = C_R ((b r - v)/V), integrated by RK4."""
    M, J, a, L, V = p["total_mass"], p["yaw_inertia"], p["a"], p["wheelbase"], p["speed"]
    b, CF, CR = L - a, 2 * p["c_front"], 2 * p["c_rear"]

    def rhs(t, x):
        v, r = x
        ff = CF * (delta_of_t(t) - (v + a * r) / V)
        fr = CR * ((b * r - v) / V)
        return np.array([(ff + fr) / M - V * r, (a * ff - b * fr) / J])

    n = int(round(t_end / dt))
    x, out_r, out_ay = np.zeros(2), [], []
    for k in range(n + 1):
        t = k * dt
        v, r = x
        ff = CF * (delta_of_t(t) - (v + a * r) / V)
        fr = CR * ((b * r - v) / V)
        out_r.append(r)
        out_ay.append((ff + fr) / M)  # a_y = v' + V r = (F_f + F_r) / M
        k1 = rhs(t, x)
        k2 = rhs(t + dt / 2, x + dt / 2 * k1)
        k3 = rhs(t + dt / 2, x + dt / 2 * k2)
        k4 = rhs(t + dt, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.arange(n + 1) * dt, np.array(out_r), np.array(out_ay)


def test_bicycle_step_response_against_an_independent_time_stepped_model():
    ratio = 16.5
    ss = hd.yaw_roll_state_space(*BIKE.values())
    h = hd.linear_step_history(ss, ratio)
    test = hd.ANALYTIC_STEP
    t_end = test.settle + test.rise + test.hold

    def delta(t):
        return test.amplitude * min(max((t - test.settle) / test.rise, 0.0), 1.0) / ratio

    t, r, ay = _rk4_bicycle(BIKE, delta, t_end, 1e-3)
    assert t.size == h["t"].size
    # RK4 at 1 ms against the exact discretisation: agreement to 1e-4 of the steady state
    assert np.max(np.abs(h["yaw_rate"] - r)) < 1e-4 * abs(r[-1])
    assert np.max(np.abs(h["a_y"] - ay)) < 1e-4 * abs(ay[-1])
    # steady state, closed form: r / delta = V / (L + K V^2), K = M (b / C_F - a / C_R) / L
    M, a, L, V = BIKE["total_mass"], BIKE["a"], BIKE["wheelbase"], BIKE["speed"]
    K = M * ((L - a) / (2 * BIKE["c_front"]) - a / (2 * BIKE["c_rear"])) / L
    assert h["yaw_rate"][-1] == pytest.approx(V / (L + K * V**2) / ratio, rel=1e-6)
    m_ref = vt.step_metrics({"t": t, "yaw_rate": r, "a_y": ay}, test)
    m, _ = hd.linear_transient_metrics(ss, ratio)
    for k in vt.STEP_METRICS:
        assert m[k] == pytest.approx(m_ref[k], abs=1e-3), k


def test_bicycle_yaw_rate_frequency_figures_against_the_closed_form():
    ss = hd.yaw_roll_state_space(*BIKE.values())
    m, _ = hd.linear_transient_metrics(ss, 16.5)
    M, J, a, L, V = BIKE["total_mass"], BIKE["yaw_inertia"], BIKE["a"], BIKE["wheelbase"], BIKE["speed"]
    b, CF, CR = L - a, 2 * BIKE["c_front"], 2 * BIKE["c_rear"]
    # closed form: r/delta = C_F (a M V s + C_R L) / (V (M J s^2 + (M Q + J Y) s / V + C_F C_R L^2 / V^2 - M N))
    Y, N, Q = CF + CR, a * CF - b * CR, a * a * CF + b * b * CR

    def H(f):
        s = 2j * math.pi * f
        return CF * (a * M * V * s + CR * L) / (V * (M * J * s * s + (M * Q + J * Y) * s / V + CF * CR * L**2 / V**2
                                                     - M * N))

    assert m["yaw_rate_gain_1hz"] == pytest.approx(abs(H(1.0)) / abs(H(0.0)), rel=1e-9)
    assert m["yaw_rate_phase_1hz_deg"] == pytest.approx(math.degrees(np.angle(H(1.0))), abs=1e-6)
    bw = optimize.brentq(lambda f: abs(H(f)) / abs(H(0.0)) - 10 ** (-3 / 20), 1.0, 20.0)
    assert m["yaw_rate_bandwidth_hz"] == pytest.approx(bw, rel=1e-6)


def test_state_space_reproduces_the_yaw_roll_response():
    v = load_vehicle("compact_hatchback")
    m = hd.handling_metrics(v, "kerb_2front")
    # the a_y of the state space and of the frequency-domain yaw-roll model: two codings
    # of the same equations, to round-off
    np.testing.assert_allclose(m.transient_lateral_accel.response, m.lateral_accel_yaw_roll.response,
                               rtol=1e-9)
    assert m.transient_model == "yaw_roll"


def test_an_unstable_car_has_no_transient_figures_but_reasons(variants):
    # rear roll oversteer of 0.9 deg/deg: K = -2.0 deg/g at GVM, critical speed ~ 80 km/h,
    # below the 100 km/h test speed
    v = load_vehicle(variants.change("axles.rear.compliance.roll_steer", 0.9))
    m = hd.handling_metrics(v, "gvm")
    assert m.understeer_gradient_deg_per_g < -1.5
    for k in hd.TRANSIENT_METRICS:
        assert math.isnan(m.transient[k]) and "unstable" in m.notes[k], k
    # no steady state either: the constant-speed sensitivity is NaN with its reason, not negative
    assert math.isnan(m.steering_sensitivity_constant_speed_g_per_100deg)
    assert "critical speed" in m.notes["steering_sensitivity_constant_speed_g_per_100deg"]


# ------------------------------------------------------------------ bundled car: analytic against simulated
@pytest.mark.slow
def test_bundled_car_step_steer_analytic_against_simulated():
    from rh_exudyn.study.correlate import simulate_handling_metrics

    v = load_vehicle("compact_hatchback")
    an = hd.handling_metrics(v, "kerb_2front")
    sim = simulate_handling_metrics(v, "kerb_2front", analytic=an)
    # measured (docs/handling.md): 0.136 / 0.133 s, 0.320 / 0.327 s, 31.5 / 30.3 %,
    # 0.327 / 0.330 s; the linear yaw-roll model against the multibody model within 10 %
    for k in vt.STEP_METRICS:
        assert sim.metrics[k] == pytest.approx(an.transient[k], rel=0.10), k
    assert sim.metrics["yaw_rate_bandwidth_hz"] == pytest.approx(an.transient["yaw_rate_bandwidth_hz"], rel=0.10)
    assert sim.metrics["lateral_accel_phase_1hz_deg"] == pytest.approx(an.transient["lateral_accel_phase_1hz_deg"],
                                                                       abs=5.0)
    assert sim.step is not None and sim.step_test.amplitude > 0
    # the step is sized to ISO 7401's 4 m/s^2
    assert sim.metrics["steady_lateral_acceleration"] == pytest.approx(4.0, rel=0.05)
