"""The Exudyn handling model against independent answers, and the virtual-test extraction
on synthetic signals.

Every reference below is independent of the model: the linear bicycle model (closed
form), the roll equilibrium ``M_s g H / (K_T - M_s g H)``, symmetry, and transfer
functions simulated by ``scipy.signal``.  Runs use short ramps and sweeps (the
tolerances still hold; the converged settings of docs/handling.md are the defaults).
"""

from __future__ import annotations

import dataclasses as dc
import json
import math

import numpy as np
import pytest
from scipy import signal

from rh_exudyn.cli import main
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.files.resolve import resolve
from rh_exudyn.files.spec import AxleCompliance, Table1D, Table2D
from rh_exudyn.metrics import handling as hd
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.study import correlate as corr
from rh_exudyn.units import DEG, G

C_FRONT, C_REAR = 600.0 / DEG, 900.0 / DEG  # N/rad per tyre, constant over load


def limiting_vehicle(*, tyre_scale=100.0, spring_scale=1.0, unsprung=2.0, roll_centre=0.1):
    """The bundled car with every compliance off, linear tyres (cornering stiffness
    constant over load, no aligning or camber stiffness), a horizontal roll axis, small
    unsprung masses and stiff tyres (and springs if asked)."""
    veh = load_vehicle("compact_hatchback")
    axles = {}
    for ax, c in ((veh.front, C_FRONT), (veh.rear, C_REAR)):
        t = ax.tyre
        tyre = dc.replace(
            t, radial_stiffness=Table1D(t.radial_stiffness.x, tuple(v * tyre_scale for v in t.radial_stiffness.y)),
            cornering_stiffness=Table2D(t.cornering_stiffness.x, t.cornering_stiffness.y,
                                        tuple(tuple(c for _ in row) for row in t.cornering_stiffness.values)),
            aligning_stiffness=Table2D(t.aligning_stiffness.x, t.aligning_stiffness.y,
                                       tuple(tuple(0.0 for _ in row) for row in t.aligning_stiffness.values)),
            camber_stiffness=0.0)
        axles[ax.name] = dc.replace(ax, tyre=tyre, unsprung_mass=unsprung, roll_centre_height=roll_centre,
                                    compliance=AxleCompliance(),
                                    spring=dc.replace(ax.spring, rate=ax.spring.rate * spring_scale))
    return dc.replace(veh, front=axles["front"], rear=axles["rear"],
                      steering=dc.replace(veh.steering, column_compliance=0.0))


def bicycle(veh, rv):
    """Total mass, yaw inertia and a of the resolved car (independent of the model)."""
    inp = hd.handling_inputs(veh, rv)
    return inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase


def _ramp(veh, rv, dt=0.02, rate=8 * DEG, duration=6.0):
    test = vt.RampTest(rate=rate, duration=duration)
    h = hm.simulate_handling(veh, rv, vt.ramp_input(test, dt), veh.test_conditions.speed,
                             solver=hm.HandlingSolver(time_step=dt))
    return h, vt.steady_state_metrics(h, veh.steering.ratio, veh.wheelbase)


def test_understeer_gradient_is_the_bicycle_models():
    veh = limiting_vehicle(spring_scale=30.0)
    rv = resolve(veh, "kerb_2front")
    M, Jz, a, L = bicycle(veh, rv)
    b = L - a
    # bicycle model: K = (m_f / C_F - m_r / C_R), axle stiffnesses 2 C per tyre
    K = M * b / L / (2 * C_FRONT) - M * a / L / (2 * C_REAR)
    _, ss = _ramp(veh, rv)
    assert ss.understeer_gradient == pytest.approx(K, rel=0.01)  # issue: within 1 %


def test_lateral_acceleration_frf_is_the_bicycle_models_up_to_3_hz():
    veh = limiting_vehicle(spring_scale=30.0)
    rv = resolve(veh, "kerb_2front")
    M, Jz, a, L = bicycle(veh, rv)
    dt = 0.01
    test = vt.SweepTest(amplitude=8 * DEG, f_start=0.2, f_end=3.5, duration=16.0, tail=2.0)
    h = hm.simulate_handling(veh, rv, vt.sweep_input(test, dt), veh.test_conditions.speed,
                             solver=hm.HandlingSolver(time_step=dt))
    resp = vt.frequency_response(h, test, dt)
    num, den = hd.bicycle_polynomials(M, Jz, a, L, C_FRONT, C_REAR, veh.test_conditions.speed)
    s = 2j * np.pi * resp.f
    ref = np.polyval(num, s) / np.polyval(den, s) / veh.steering.ratio  # per rad of steering wheel
    h0 = num[-1] / den[-1] / veh.steering.ratio
    band = resp.f <= 3.0
    # issue: within 2 % up to 3 Hz; the error is measured against the steady-state gain,
    # since the response has a near-zero at the null gain where relative errors blow up
    err = np.abs(resp.a_y[band] - ref[band]) / abs(h0)
    assert err.max() < 0.02


def test_roll_gradient_with_rigid_tyres_is_the_closed_form():
    veh = limiting_vehicle(tyre_scale=100.0)
    rv = resolve(veh, "kerb_2front")
    inp = hd.handling_inputs(veh, rv)
    _, ss = _ramp(veh, rv)
    mgh = inp.sprung_mass * G * inp.roll_arm
    # M_s g H / K_phi with K_phi the roll stiffness net of gravity's overturning moment
    # (the body-to-ground roll of a pendulum about the roll axis): within 1 %
    assert ss.roll_gradient * G == pytest.approx(mgh / (inp.roll_stiffness - mgh), rel=0.01)


def test_symmetric_car_without_steer_does_not_drift():
    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "gvm")
    dt = 0.02
    h = hm.simulate_handling(veh, rv, np.zeros(251), veh.test_conditions.speed, solver=hm.HandlingSolver(time_step=dt))
    # symmetric car and ballast: lateral motion, yaw and roll stay at round-off level
    assert np.max(np.abs(h["y"])) < 1e-6
    assert np.max(np.abs(h["yaw"])) < 1e-8
    assert np.max(np.abs(h["roll"])) < 1e-8
    # the speed controller holds the test speed within 0.03 m/s
    assert np.max(np.abs(h["speed"] - veh.test_conditions.speed)) < 0.03


# ------------------------------------------------------------------ bad input
def test_zero_speed_is_refused():
    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "kerb_2front")
    with pytest.raises(SpecError, match="test speed > 0"):
        hm.simulate_handling(veh, rv, np.zeros(10), 0.0)
    zero = dc.replace(veh, test_conditions=dc.replace(veh.test_conditions, speed=0.0))
    with pytest.raises(SpecError, match="test speed > 0"):
        corr.simulate_handling_metrics(zero, "kerb_2front")


def _oversteering(veh):
    rear = veh.rear
    t = rear.tyre
    weak = Table2D(t.cornering_stiffness.x, t.cornering_stiffness.y,
                   tuple(tuple(0.3 * v for v in row) for row in t.cornering_stiffness.values))
    return dc.replace(veh, rear=dc.replace(rear, tyre=dc.replace(t, cornering_stiffness=weak)))


def test_unstable_car_above_critical_speed_fails_clearly():
    veh = _oversteering(load_vehicle("compact_hatchback"))
    with pytest.raises(SimulationError, match="critical speed"):
        corr.simulate_handling_metrics(veh, "kerb_2front")


def test_unstable_ramp_is_detected_by_the_extraction():
    # independent of the analytic pre-check: the oversteering car driven through the ramp
    veh = _oversteering(load_vehicle("compact_hatchback"))
    rv = resolve(veh, "kerb_2front")
    with pytest.raises(SimulationError, match="unstable|spins|solver|non-finite"):
        _ramp(veh, rv, duration=4.0)


def test_car_that_cannot_reach_the_ramp_fails_clearly():
    veh = load_vehicle("compact_hatchback")
    settings = corr.VirtualTestSettings(max_steering_wheel_angle=20 * DEG, solver=hm.HandlingSolver(time_step=0.02))
    with pytest.raises(SimulationError, match="cannot reach"):
        corr.simulate_handling_metrics(veh, "kerb_2front", settings=settings)


def test_cli_unstable_car_exit_3_and_nothing_written(tmp_path, capsys):
    text = (load_vehicle("compact_hatchback").source and open(load_vehicle("compact_hatchback").source).read())
    text = text.replace("          - [560, 700, 770, 800]\n          - [550, 720, 820, 870]\n          - [540, 730, 860, 930]\n"
                        "      aligning_stiffness:\n        pressure: psi\n        load: N\n        value: N m/deg\n"
                        "        pressures: [26, 30, 34]\n        loads: [2000, 3000, 4000, 5000]\n        values:\n"
                        "          - [15, 26, 36, 44]\n          - [14, 24, 33, 40]\n          - [13, 22, 30, 36]\n"
                        "      camber_stiffness: 50 N/deg\n      damping: 100 N s/m\n      contact_length: 0.12 m",
                        "          - [170, 210, 230, 240]\n          - [165, 215, 245, 260]\n          - [160, 220, 260, 280]\n"
                        "      aligning_stiffness:\n        pressure: psi\n        load: N\n        value: N m/deg\n"
                        "        pressures: [26, 30, 34]\n        loads: [2000, 3000, 4000, 5000]\n        values:\n"
                        "          - [15, 26, 36, 44]\n          - [14, 24, 33, 40]\n          - [13, 22, 30, 36]\n"
                        "      camber_stiffness: 50 N/deg\n      damping: 100 N s/m\n      contact_length: 0.12 m")
    assert "[170, 210, 230, 240]" in text  # the rear tyre table was replaced
    path = tmp_path / "oversteer.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["handling", str(path), "--simulate", "--ballast", "kerb_2front", "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "critical speed" in err and err.count("\n") == 1
    assert not out.exists()


def test_cli_zero_speed_exit_2(tmp_path, capsys):
    text = open(load_vehicle("compact_hatchback").source).read().replace("speed: 100 km/h", "speed: 0 km/h")
    path = tmp_path / "v.yaml"
    path.write_text(text)
    assert main(["handling", str(path), "--simulate", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "speed" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------ extraction on synthetic signals
def test_steady_state_extraction_recovers_known_gradients():
    t = np.arange(0, 20, 0.01)
    delta = np.maximum(0.0, 0.05 * (t - 1.0))
    ay = delta / 0.15  # rad per m/s^2 steer gradient 0.15
    h = {"steering_wheel_angle": delta, "a_y": ay, "roll": 0.01 * ay, "speed": np.full_like(t, 27.0)}
    ss = vt.steady_state_metrics(h, 16.5, 2.42)
    # exact data: the fit returns the generating slopes to round-off
    assert ss.steer_gradient == pytest.approx(0.15, rel=1e-9)
    assert ss.roll_gradient == pytest.approx(0.01, rel=1e-9)
    assert ss.understeer_gradient == pytest.approx(0.15 / 16.5 - 2.42 / 27.0**2, rel=1e-9)


def test_frequency_response_and_roll_identification_on_known_systems():
    dt = 0.01
    test = vt.SweepTest(amplitude=0.1, f_start=0.2, f_end=4.0, duration=30.0, tail=3.0)
    delta = vt.sweep_input(test, dt)
    t = np.arange(delta.size) * dt
    # a_y/delta: a second-order low-pass with a zero (independent scipy simulation)
    num, den = [0.02, 0.0, 60.0], [1.0 / (2 * np.pi * 1.2) ** 2 * 10, 1.5, 10.0]
    _, ay, _ = signal.lsim((num, den), delta, t)
    # roll: oscillator driven by a_y and yaw acceleration (here the derivative of a_y)
    wn, zeta = 2 * np.pi * 1.6, 0.35
    yaw_acc = np.gradient(ay, dt)
    sys2 = signal.StateSpace([[0, 1], [-wn**2, -2 * zeta * wn]], [[0, 0], [0.002 * wn**2, 0.01]], [[1, 0]], [[0, 0]])
    _, roll, x = signal.lsim(sys2, np.column_stack([ay, yaw_acc]), t)
    h = {"t": t, "steering_wheel_angle": delta, "a_y": ay, "roll": roll, "roll_rate": x[:, 1],
         "roll_acc": -wn**2 * x[:, 0] - 2 * zeta * wn * x[:, 1] + 0.002 * wn**2 * ay + 0.01 * yaw_acc,
         "yaw_acc": yaw_acc}
    resp = vt.frequency_response(h, test, dt)
    s = 2j * np.pi * resp.f
    ref = np.polyval(num, s) / np.polyval(den, s)
    # full-record spectra of a linear, decayed response: within 1 % of the steady gain
    assert np.max(np.abs(resp.a_y - ref)) / abs(num[-1] / den[-1]) < 0.01
    f_r, z_r, b = vt.identify_roll_mode(h, test, dt)
    assert f_r == pytest.approx(1.6, rel=1e-3) and z_r == pytest.approx(zeta, rel=1e-3)
    assert vt.oscillator_peak_ratio(0.35) == pytest.approx(1 / (2 * 0.35 * math.sqrt(1 - 0.35**2)), rel=1e-12)


def test_design_points_baseline_axial_and_latin_hypercube():
    pts = corr.design_points(3, 10, seed=7)
    kinds = [k for k, _ in pts]
    assert kinds == ["baseline"] + ["axial"] * 6 + ["lhs"] * 10
    lhs = np.array([c for k, c in pts if k == "lhs"])
    # Latin hypercube: one point in each of the 10 strata of every factor
    for j in range(3):
        assert sorted(np.floor((lhs[:, j] + 1) / 2 * 10).astype(int)) == list(range(10))
    assert corr.design_points(3, 10, seed=7) == pts  # seeded


# ------------------------------------------------------------------ command line
@pytest.mark.slow
def test_cli_simulate_json_and_csv(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", "kerb_2front", "--json",
                 "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    keys = set(corr.METRICS)
    assert {"simulated", "analytic", "correlation_level", "wheelbase", "steering_ratio", "test_speed",
            "ballast", "solver"} <= set(d)
    for block in ("simulated", "analytic", "correlation_level"):
        assert set(d[block]) == keys
        assert all(v is not None for v in d[block].values())
    assert (out / "steady_state.csv").read_text().splitlines()[0] == "t,steering_wheel_angle,a_y,roll,yaw_rate,speed"
    assert (out / "frequency_response.csv").read_text().splitlines()[0] == "f,gain,phase,roll_gain,coherence"


# ------------------------------------------------------------------ model selection in the files
TARGETS = """\
schema: rh-exudyn/targets
version: 1
name: t
weights: {ride: 1, handling: 1}
handling:
  roll_gradient_deg_per_g: {shape: lower, target: 5.0, ceiling: 7.0}
  understeer_gradient_deg_per_g: {shape: nominal, target: 2.5, tolerance: 2.0}
  steering_sensitivity_g_per_100deg: {shape: nominal, target: 1.5, tolerance: 1.0}
  roll_peak_ratio: {shape: lower, target: 1.5, ceiling: 2.5}
  lateral_accel_bandwidth_hz: {shape: higher, target: 1.2, floor: 0.5}
ride_weights: {harshness: 1, absorption: 1, jounce_bumper: 1, ride_balance: 1}
"""


def test_targets_select_the_analytic_forms(tmp_path):
    from rh_exudyn.metrics.scoring import load_targets

    path = tmp_path / "t.yaml"
    path.write_text(TARGETS)
    t = load_targets(path)
    assert (t.roll_gradient_model, t.frequency_response_model) == (hd.DEFAULT_ROLL_GRADIENT_MODEL,
                                                                   hd.DEFAULT_FREQUENCY_RESPONSE_MODEL)
    path.write_text(TARGETS + "roll_gradient_model: paper\nfrequency_response_model: printed\n")
    t = load_targets(path)
    assert (t.roll_gradient_model, t.frequency_response_model) == ("paper", "printed")
    path.write_text(TARGETS + "frequency_response_model: exact\n")
    with pytest.raises(SpecError, match=r"frequency_response_model: expected one of"):
        load_targets(path)


def test_selected_forms_are_the_variants():
    veh = load_vehicle("compact_hatchback")
    for rg in hd.ROLL_GRADIENT_MODELS:
        for fr in hd.FREQUENCY_RESPONSE_MODELS:
            m = hd.handling_metrics(veh, "gvm", roll_gradient_model=rg, frequency_response_model=fr)
            assert m.roll_gradient_deg_per_g == m.variants[f"roll_gradient_{rg}_deg_per_g"]
            peak = "gravity" if rg == "compliant" else "eq10"
            assert m.roll_peak_ratio == m.variants[f"roll_peak_ratio_{peak}"]
            assert m.lateral_accel_bandwidth_hz == m.variants[f"lateral_accel_bandwidth_{fr}_hz"]
            null = fr if fr in ("bicycle", "yaw_roll") else "eq9"
            assert m.null_gain_frequency_hz == m.variants[f"null_gain_frequency_{null}_hz"]


def test_printed_eq9_coefficients():
    # the paper's printed left-hand side, written out here term by term (b -> a, c -> b)
    M, Jz, a, L, cf, cr, V = 1250.0, 1750.0, 1.0, 2.42, 40000.0, 38000.0, 27.0
    b = L - a
    meff = M + 2 / V**2 * (cf * a - cr * b)
    y = 2 * (cf + cr)
    num, den = hd.eq9_printed_polynomials(M, Jz, a, L, cf, cr, V)
    expected = [meff * Jz / y, Jz / V, 2 / V**2 * (a * a * cf + b * b * cr) - meff * 2 * (a * cf - b * cr) / y]
    np.testing.assert_allclose(den, expected, rtol=1e-13)
    # the right-hand side 2 C_f (a - (2 (a C_f - b C_r) + J_z w^2) / (2 (C_f + C_r))) at s = 0
    assert np.polyval(num, 0.0) == pytest.approx(2 * cf * (a - 2 * (a * cf - b * cr) / y), rel=1e-13)


def test_study_handling_key(tmp_path):
    from rh_exudyn.files.bundled import locate
    from rh_exudyn.study.pipeline import load_study

    assert load_study("paper_study").handling == "analytic"
    src = open(locate("paper_study", "study")).read()
    base = str(locate("paper_study", "study").parent)
    text = src.replace("../", base + "/../").replace("response: f_optimisation", "response: f_optimisation\nhandling: simulated")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    assert load_study(path).handling == "simulated"
    path.write_text(text.replace("handling: simulated", "handling: both"))
    with pytest.raises(SpecError, match=r"handling: expected one of"):
        load_study(path)


def test_yaw_roll_model_reduces_to_the_bicycle_model():
    # without roll arm and roll steer the yaw-roll model is the bicycle model exactly
    p = dict(total_mass=1250.0, yaw_inertia=1750.0, a=1.0, wheelbase=2.42, c_front=30000.0, c_rear=38000.0,
             speed=27.0)
    f = np.array([0.05, 0.5, 1.0, 2.0, 3.0])
    yr = hd.yaw_roll_response(**p, sprung_mass=1100.0, roll_arm=0.0, roll_inertia=500.0, roll_damping=4000.0,
                              roll_stiffness=50000.0, roll_steer_front=0.0, roll_steer_rear=0.0, frequency_hz=f)
    num, den = hd.bicycle_polynomials(**p)
    s = 2j * np.pi * f
    np.testing.assert_allclose(yr, np.polyval(num, s) / np.polyval(den, s), rtol=1e-10)
    # in steady state, roll steer eps phi adds (eps_f - eps_r) phi' to the understeer gradient
    h, K = 0.4, 52000.0
    phi = 1100.0 * h / (K - 1100.0 * G * h)
    yr0 = hd.yaw_roll_response(**p, sprung_mass=1100.0, roll_arm=h, roll_inertia=500.0, roll_damping=4000.0,
                               roll_stiffness=K, roll_steer_front=0.05, roll_steer_rear=-0.1,
                               frequency_hz=np.array([1e-5]))[0]
    M, a, L, V = 1250.0, 1.0, 2.42, 27.0
    k_us = M * (L - a) / L / (2 * 30000.0) - M * a / L / (2 * 38000.0) + (0.05 + 0.1) * phi
    assert abs(yr0) == pytest.approx(1.0 / (L / V**2 + k_us), rel=1e-6)


def test_compliant_budget_roll_steer_follows_each_axles_suspension_roll():
    veh = load_vehicle("compact_hatchback")
    m = hd.handling_metrics(veh, "kerb_2front")  # compliant (default)
    rv = resolve(veh, "kerb_2front")
    phi, ptf, ptr = hd.roll_gradient_compliant(*hd._compliant_roll_inputs(veh, rv, m.inputs, hd.UNSPRUNG_CG_HEIGHT),
                                               full=True)
    # the 3x3 balance of roll_gradient_compliant; body roll = suspension roll + tyre roll
    expected = veh.front.compliance.roll_steer * (phi - ptf) - veh.rear.compliance.roll_steer * (phi - ptr)
    assert m.understeer_budget_deg_per_g["roll_steer"] == pytest.approx(expected * G / DEG, rel=1e-12)
    assert m.roll_gradient_deg_per_g == pytest.approx(phi * G / DEG, rel=1e-12)


@pytest.mark.slow
def test_cli_correlate_files_and_json(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["correlate", "paper_study", "--out", str(out), "--points", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == 1 + 16 + 2
    for k in corr.METRICS:
        assert set(d["metrics"][k]) == {"mean_correlation", "min_correlation", "pearson_r", "spearman_rho",
                                        "mean_error"}
    lines = (out / "correlation.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * d["points"]  # one row per point and ballast
    assert "Table 1" in (out / "correlation.md").read_text()
    assert sorted(p.name for p in out.glob("scatter_*.png")) == sorted(f"scatter_{k}.png" for k in corr.METRICS)


def test_step_metrics_on_a_known_second_order_response():
    test = vt.StepTest(amplitude=0.3, settle=1.0, rise=0.0001, hold=6.0)
    dt = 0.001
    delta = vt.step_input(test, dt)
    t = np.arange(delta.size) * dt
    wn, zeta = 2 * np.pi * 1.0, 0.5
    _, r, _ = signal.lsim(([wn**2], [1.0, 2 * zeta * wn, wn**2]), delta, t)
    m = vt.step_metrics({"t": t, "yaw_rate": r}, test)
    # closed forms of a second-order step: overshoot exp(-pi zeta / sqrt(1 - zeta^2)),
    # peak time pi / (wn sqrt(1 - zeta^2))
    assert m["overshoot"] == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-3)
    assert m["peak_response_time_s"] == pytest.approx(math.pi / (wn * math.sqrt(1 - zeta**2)), abs=2e-3)
    assert 0 < m["response_time_s"] < m["peak_response_time_s"]


def test_compliant_budget_load_transfer_and_table_secant():
    veh = load_vehicle("compact_hatchback")
    m = hd.handling_metrics(veh, "gvm")  # compliant (default)
    rv = resolve(veh, "gvm")
    inp, b = m.inputs, m.budget
    phi, ptf, ptr = hd.roll_gradient_compliant(*hd._compliant_roll_inputs(veh, rv, inp, hd.UNSPRUNG_CG_HEIGHT),
                                               full=True)
    ay, L, a_s = inp.test_lateral_acceleration, inp.wheelbase, inp.sprung_cg_to_front_axle
    for axle, st, k_phi, share, ps in ((veh.front, b.front, inp.roll_stiffness_front, (L - a_s) / L, phi - ptf),
                                       (veh.rear, b.rear, inp.roll_stiffness_rear, a_s / L, phi - ptr)):
        # elastic part from the axle's suspension roll (gravity included), geometric, unsprung
        d = ay * (k_phi * ps + inp.sprung_mass * share * axle.roll_centre_height
                  + 2 * axle.unsprung_mass * hd.UNSPRUNG_CG_HEIGHT) / axle.track
        assert st.load_transfer == pytest.approx(d, rel=1e-12)
        # the loaded axle stiffness is the table at the outer and the inner load
        assert st.cornering_axle_loaded == pytest.approx(
            axle.tyre.cornering(st.static_load + d) + axle.tyre.cornering(st.static_load - d), rel=1e-12)


def test_saturating_tyres_limit_the_lateral_acceleration():
    # mu = 0.3: the car cannot reach the 0.4 g the gradients are fitted to (and the
    # saturation law keeps a_y below mu g, with a margin for load transfer and drag)
    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "kerb_2front")
    dt = 0.02
    h = hm.simulate_handling(veh, rv, vt.ramp_input(vt.RampTest(rate=8 * DEG, duration=8.0), dt),
                             veh.test_conditions.speed, solver=hm.HandlingSolver(time_step=dt),
                             options=hm.HandlingModelOptions(friction_coefficient=0.3))
    assert np.max(h["a_y"]) < 0.3 * G
    with pytest.raises(SimulationError, match="cannot reach"):
        vt.steady_state_metrics(h, veh.steering.ratio, veh.wheelbase)
