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
from rh_exudyn.mechanics.resolve import resolve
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


def _free_radius(veh, front: float, rear: float):
    axles = {ax.name: dc.replace(ax, tyre=dc.replace(ax.tyre, free_radius=r))
             for ax, r in ((veh.front, front), (veh.rear, rear))}
    return dc.replace(veh, front=axles["front"], rear=axles["rear"])


def test_wheel_centre_height_follows_the_tyre_free_radius():
    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "kerb_2front")
    opts = hm.HandlingModelOptions()
    assert opts.wheel_centre_height is None  # from the tyres
    bigger = _free_radius(veh, veh.front.tyre.free_radius + 0.05, veh.rear.tyre.free_radius)
    rv_big = resolve(bigger, "kerb_2front")
    for i, corner in enumerate(rv.corners):
        tyre = (veh.front if i < 2 else veh.rear).tyre
        # the tyre law's free radius is the file's, exactly; the wheel centre sits the
        # design deflection (preload + m_u g) / k_t below it
        height, radius = hm.corner_heights(veh, rv, i, opts)
        assert radius == tyre.free_radius
        assert height == pytest.approx(tyre.free_radius - corner.tyre_deflection_design, abs=1e-15)
        geo = hm.corner_geometry(veh, rv, i, opts)
        assert geo.wheel_centre[2] + rv.cg[2] == pytest.approx(height, abs=1e-15)
        # +0.05 m of front free radius lifts the front wheel centres by 0.05 m, not the rear
        up = hm.corner_geometry(bigger, rv_big, i, opts).wheel_centre[2] - geo.wheel_centre[2]
        assert up == pytest.approx(0.05 if i < 2 else 0.0, abs=1e-12)
        assert hm.corner_heights(bigger, rv_big, i, opts)[1] == (0.05 if i < 2 else 0.0) + tyre.free_radius
        # a given height overrides the tyre for all four corners (the former fixed 0.28 m)
        fixed = hm.HandlingModelOptions(wheel_centre_height=0.28)
        assert hm.corner_heights(veh, rv, i, fixed) == (0.28, 0.28 + corner.tyre_deflection_design)
    # the built car carries its static tyre loads at the start with the taller front tyres:
    # driving straight for 1 s it moves as the bundled car does (the speed controller's
    # start, 0.5 mm of heave and 1.5 mrad of pitch, is in both; measured apart by 21 um and
    # 26 urad, from the contact forces' lever).  A tyre law whose free radius missed the
    # wheel-centre height by the 0.05 m would start 50 mm off its static deflection.
    solver = hm.HandlingSolver(time_step=0.02)
    base = hm.simulate_handling(veh, rv, np.zeros(51), veh.test_conditions.speed, solver=solver)
    tall = hm.simulate_handling(bigger, rv_big, np.zeros(51), veh.test_conditions.speed, solver=solver)
    assert np.max(np.abs(tall["z"] - base["z"])) < 1e-4
    assert np.max(np.abs(tall["pitch"] - base["pitch"])) < 1e-4


def test_a_tyre_deflected_beyond_its_free_radius_is_refused():
    veh = _free_radius(load_vehicle("compact_hatchback"), 0.15, 0.2916)
    soft = Table1D(veh.front.tyre.radial_stiffness.x, (2e4, 2e4, 2e4))  # 20 N/mm: ~0.18 m of deflection
    veh = dc.replace(veh, front=dc.replace(veh.front, tyre=dc.replace(veh.front.tyre, radial_stiffness=soft)))
    rv = resolve(veh, "kerb_2front")
    with pytest.raises(SpecError, match=r"front tyre's deflection at the design position, .* is not less than its "
                                        r"free radius, 150 mm") as info:
        hm.corner_geometry(veh, rv, 0, hm.HandlingModelOptions())
    assert info.value.key == "axles.front.tyre.free_radius"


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
    # the model's own guard stops the run when the car spins (not any solver failure)
    with pytest.raises(SimulationError, match=r"the car spins \(sideslip 0\.35 rad beyond the path's kinematic sideslip at t = 3\.\d s\)"):
        _ramp(veh, rv, duration=4.0)
    # the extraction, on the history cut before the spin (t < 3.0 s), finds no steady
    # rise of a_y with the steering wheel: it refuses the gradients instead of fitting them
    test = vt.RampTest(rate=8 * DEG, duration=4.0)
    delta = vt.ramp_input(test, 0.02)[:150]
    h = hm.simulate_handling(veh, rv, delta, veh.test_conditions.speed, solver=hm.HandlingSolver(time_step=0.02))
    with pytest.raises(SimulationError, match=r"a_y does not rise steadily with the steering wheel .*not a steady turn"):
        vt.steady_state_metrics(h, veh.steering.ratio, veh.wheelbase)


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
def _check_simulate_output(d: dict, out, veh, ballast: str):
    """Values of ``rh-exudyn handling --simulate --json --out``, not only its keys."""
    keys = set(corr.METRICS)
    assert {"simulated", "analytic", "correlation_level", "wheelbase", "steering_ratio", "test_speed",
            "ballast", "solver"} <= set(d)
    for block in ("simulated", "analytic", "correlation_level"):
        assert set(d[block]) == keys
        assert all(v is not None for v in d[block].values())
    # the analytic block is the library's metrics of the same car and ballast
    m = hd.handling_metrics(veh, ballast)
    for k in keys:
        ref = getattr(m, k) if hasattr(m, k) else m.transient[k]  # the transient figures live in .transient
        assert d["analytic"][k] == pytest.approx(ref, rel=1e-9, nan_ok=True), k
    # eq. (11): min / max of the two values
    for k in keys:
        a, s_ = abs(d["analytic"][k]), abs(d["simulated"][k])
        assert d["correlation_level"][k] == pytest.approx(min(a, s_) / max(a, s_), rel=1e-9), k
    # the steady-state CSV reproduces the simulated gradients by a least-squares fit over
    # 0.05-0.4 g (ISO 4138): d(delta_sw / ratio)/d(a_y) - L/V^2 and d(roll)/d(a_y)
    lines = (out / "steady_state.csv").read_text().splitlines()
    assert lines[0] == "t,steering_wheel_angle,a_y,roll,yaw_rate,speed"
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    ay = data[:, 2]
    band = (ay >= 0.05 * G) & (ay <= 0.4 * G)
    assert band.sum() > 20
    delta = data[band, 1] / d["steering_ratio"]
    k_us = np.polyfit(ay[band], delta, 1)[0] - d["wheelbase"] / d["test_speed"] ** 2
    assert k_us * G / DEG == pytest.approx(d["simulated"]["understeer_gradient_deg_per_g"], rel=0.02)
    k_roll = np.polyfit(ay[band], data[band, 3], 1)[0]
    assert k_roll * G / DEG == pytest.approx(d["simulated"]["roll_gradient_deg_per_g"], rel=0.02)
    fr = (out / "frequency_response.csv").read_text().splitlines()
    assert fr[0] == "f,gain,phase,roll_gain,coherence"
    assert len(fr) > 10


@pytest.mark.slow
def test_cli_simulate_json_and_csv(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", "kerb_2front", "--json",
                 "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    _check_simulate_output(d, out, load_vehicle("compact_hatchback"), "kerb_2front")
    # the bundled car's simulated understeer is close to its analytic one (94-98 %, docs/handling.md)
    assert d["correlation_level"]["understeer_gradient_deg_per_g"] > 0.9


def test_cli_simulate_values_with_short_tests(tmp_path, capsys, monkeypatch):
    # the same checks on short virtual tests (20 ms steps, a fast ramp, a 12 s sweep)
    fast = corr.VirtualTestSettings(solver=hm.HandlingSolver(time_step=0.02), ramp_rate=8 * DEG,
                                    sweep=vt.SweepTest(f_start=0.2, f_end=3.0, duration=12.0, tail=2.0))
    monkeypatch.setitem(corr.handling_record.__kwdefaults__, "settings", fast)
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", "gvm", "--json",
                 "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    _check_simulate_output(d, out, load_vehicle("compact_hatchback"), "gvm")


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


def _bicycle_oracle(total_mass, yaw_inertia, a, wheelbase, c_axle_f, c_axle_r, speed, f):
    """a_y / delta of the bicycle model solved from its two balances at each frequency
    (``M (v' + V r) = F_f + F_r``, ``J r' = a F_f - b F_r``, ``F_i = C_i alpha_i``), not
    from a polynomial."""
    b = wheelbase - a
    out = []
    for sk in 2j * np.pi * np.asarray(f):
        A = np.array([[total_mass * sk + (c_axle_f + c_axle_r) / speed,
                       total_mass * speed + (a * c_axle_f - b * c_axle_r) / speed],
                      [(a * c_axle_f - b * c_axle_r) / speed, yaw_inertia * sk + (a * a * c_axle_f + b * b * c_axle_r) / speed]])
        v, r = np.linalg.solve(A, [c_axle_f, a * c_axle_f])
        out.append(sk * v + speed * r)
    return np.array(out)


def test_selected_roll_gradient_forms_are_their_closed_forms():
    # planted car: linear tyres, no compliance, tyres 1000 x stiffer (their roll negligible)
    veh = limiting_vehicle(tyre_scale=1000.0)
    inp = hd.handling_inputs(veh, resolve(veh, "gvm"))
    ms_h, k_t = inp.sprung_mass * inp.roll_arm, inp.roll_stiffness
    closed = {"paper": ms_h / k_t,  # eq. (4): M_s H / K_T
              "compliant": ms_h / (k_t - ms_h * G)}  # with gravity's overturning moment M_s g H phi
    assert closed["compliant"] > 1.05 * closed["paper"]  # the two forms are told apart
    for rg, phi in closed.items():
        m = hd.handling_metrics(veh, "gvm", roll_gradient_model=rg)
        assert m.roll_gradient_deg_per_g * DEG / G == pytest.approx(phi, rel=2e-3)  # tyre roll ~1e-3


@pytest.mark.parametrize("fr", ["bicycle", "yaw_roll"])
def test_selected_frequency_forms_are_the_bicycle_models_on_a_car_without_roll_arm(fr):
    # roll axis through the sprung CG (no roll arm): the yaw-roll model has no roll input
    # and both forms are the bicycle model, whose -3 dB bandwidth and gain minimum are found
    # here by a fine grid search on the response solved from its balances
    veh = limiting_vehicle(tyre_scale=1000.0)
    rv = resolve(veh, "kerb_2front")
    inp0 = hd.handling_inputs(veh, rv)
    veh = limiting_vehicle(tyre_scale=1000.0, roll_centre=inp0.sprung_cg_height)
    inp = hd.handling_inputs(veh, resolve(veh, "kerb_2front"))
    assert abs(inp.roll_arm) < 1e-9
    m = hd.handling_metrics(veh, "kerb_2front", frequency_response_model=fr)
    f = np.logspace(-2, math.log10(20.0), 20001)
    g = np.abs(_bicycle_oracle(inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase,
                               2 * C_FRONT, 2 * C_REAR, inp.test_speed, f))
    g0 = abs(_bicycle_oracle(inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase,
                             2 * C_FRONT, 2 * C_REAR, inp.test_speed, [1e-5])[0])
    i = int(np.argmax(g / g0 < 10 ** (-3 / 20)))
    assert i > 0
    assert m.lateral_accel_bandwidth_hz == pytest.approx(f[i], rel=2e-3)
    j = int(np.argmin(g[f < 10.0]))
    assert m.null_gain_frequency_hz == pytest.approx(f[j], rel=2e-3)


def test_printed_eq9_coefficients():
    # eq. (9) as printed, evaluated by hand for two planted cars (per-tyre C_f, C_r;
    # Y = 2(C_f + C_r), N = 2(a C_f - b C_r), Q = 2(a^2 C_f + b^2 C_r), m = M + N/V^2):
    # den = [m J_z / Y, J_z / V, Q/V^2 - m N / Y], num = C_F [J_z, 0, L C_R] / Y.
    # Neutral car M = 1000, J_z = 1500, a = b = 1, C_f = C_r = 10000, V = 20:
    #   Y = 40000, N = 0, Q = 40000, m = 1000: den = [37.5, 75, 100], num = [750, 0, 20000]
    num, den = hd.eq9_printed_polynomials(1000.0, 1500.0, 1.0, 2.0, 10000.0, 10000.0, 20.0)
    np.testing.assert_allclose(den, [37.5, 75.0, 100.0], rtol=1e-13)
    np.testing.assert_allclose(num, [750.0, 0.0, 20000.0], rtol=1e-13, atol=1e-9)
    # C_r = 15000: Y = 50000, N = -10000, Q = 50000, m = 975:
    #   den = [29.25, 75, 125 + 195 = 320], num = 20000 [1500, 0, 60000] / 50000 = [600, 0, 24000]
    num, den = hd.eq9_printed_polynomials(1000.0, 1500.0, 1.0, 2.0, 10000.0, 15000.0, 20.0)
    np.testing.assert_allclose(den, [29.25, 75.0, 320.0], rtol=1e-13)
    np.testing.assert_allclose(num, [600.0, 0.0, 24000.0], rtol=1e-13, atol=1e-9)
    # the constant coefficients are the bicycle model's divided by Y (same steady-state gain)
    numb, denb = hd.bicycle_polynomials(1000.0, 1500.0, 1.0, 2.0, 10000.0, 15000.0, 20.0)
    assert den[-1] * 50000.0 == pytest.approx(denb[-1], rel=1e-13)
    assert num[-1] * 50000.0 == pytest.approx(numb[-1], rel=1e-13)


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
    # planted car, tyres 1000 x stiffer: each axle's suspension roll is the body roll
    # M_s H / (K_T - M_s g H) (closed form), so roll steer eps_f phi - eps_r phi
    base = limiting_vehicle(tyre_scale=1000.0)
    veh = dc.replace(base, front=dc.replace(base.front, compliance=AxleCompliance(roll_steer=0.08)),
                     rear=dc.replace(base.rear, compliance=AxleCompliance(roll_steer=-0.05)))
    inp = hd.handling_inputs(veh, resolve(veh, "kerb_2front"))
    ms_h = inp.sprung_mass * inp.roll_arm
    phi = ms_h / (inp.roll_stiffness - ms_h * G)
    m = hd.handling_metrics(veh, "kerb_2front")  # compliant (default)
    assert m.understeer_budget_deg_per_g["roll_steer"] * DEG / G == pytest.approx((0.08 + 0.05) * phi, rel=2e-3)
    # soft tyres roll the axles too: the suspension roll, and so the roll steer, is less than
    # the body roll would give
    soft = dc.replace(veh, front=dc.replace(veh.front, tyre=load_vehicle("compact_hatchback").front.tyre))
    m_soft = hd.handling_metrics(soft, "kerb_2front")
    phi_soft = m_soft.roll_gradient_deg_per_g * DEG / G
    assert m_soft.understeer_budget_deg_per_g["roll_steer"] * DEG / G < (0.08 + 0.05) * phi_soft * 0.999


def _ranks(x):
    """Ranks with ties averaged (Spearman's definition: the analytic steady-state metrics tie
    where only the dampers change), computed by hand: the mean position of each value."""
    x = np.asarray(x, dtype=float)
    order = np.argsort(x, kind="stable")
    ranks = np.empty(x.size)
    ranks[order] = np.arange(x.size, dtype=float)
    for v in np.unique(x):
        tie = x == v
        ranks[tie] = ranks[tie].mean()
    return ranks


def _check_correlate_output(d: dict, out, n_points: int):
    """Values of ``rh-exudyn correlate --json``: each metric's statistics recomputed from
    correlation.csv (eq. 11 per row, Pearson, Spearman by ranks, mean error)."""
    assert d["points"] == n_points
    text = (out / "correlation.csv").read_text().splitlines()
    header = text[0].split(",")
    rows = [line.split(",") for line in text[1:]]
    assert len(rows) == 2 * d["points"]  # one row per point and ballast
    col = {name: i for i, name in enumerate(header)}
    for k in corr.METRICS:
        a = np.array([float(r[col[f"analytic_{k}"]]) for r in rows])
        s_ = np.array([float(r[col[f"simulated_{k}"]]) for r in rows])
        lv = np.array([float(r[col[f"correlation_{k}"]]) for r in rows])
        ok = np.isfinite(a) & np.isfinite(s_)
        a, s_, lv = a[ok], s_[ok], lv[ok]
        np.testing.assert_allclose(lv, np.minimum(abs(a), abs(s_)) / np.maximum(abs(a), abs(s_)), rtol=1e-5)
        st = d["metrics"][k]
        assert st["mean_correlation"] == pytest.approx(lv.mean(), rel=1e-5)
        assert st["min_correlation"] == pytest.approx(lv.min(), rel=1e-5)
        assert st["mean_error"] == pytest.approx(np.mean(a - s_), rel=1e-4, abs=1e-9)
        if a.size >= 3 and np.ptp(a) > 0 and np.ptp(s_) > 0:
            assert st["pearson_r"] == pytest.approx(np.corrcoef(a, s_)[0, 1], rel=1e-4, abs=1e-6)
            assert st["spearman_rho"] == pytest.approx(np.corrcoef(_ranks(a), _ranks(s_))[0, 1], rel=1e-4, abs=1e-6)


@pytest.mark.slow
def test_cli_correlate_files_and_json(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["correlate", "paper_study", "--out", str(out), "--points", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    _check_correlate_output(d, out, 1 + 16 + 2)
    for k in corr.METRICS:
        assert set(d["metrics"][k]) >= {"mean_correlation", "min_correlation", "pearson_r", "spearman_rho",
                                        "mean_error"}
    assert "Table 1" in (out / "correlation.md").read_text()
    assert sorted(p.name for p in out.glob("scatter_*.png")) == sorted(f"scatter_{k}.png" for k in corr.METRICS)
    # the understeer gradient correlates well over the design space (docs/handling.md: > 0.9)
    assert d["metrics"]["understeer_gradient_deg_per_g"]["mean_correlation"] > 0.9


ONE_FACTOR_STUDY = """\
schema: rh-exudyn/study
version: 1
name: one_factor
vehicle: compact_hatchback
targets: targets
grading: ride_grading
events: [belgian_blocks, cats_eyes, single_sided_waves, potholes, cross_ditch]
factors:
  - {name: x2, parameter: front.spring.rate, low: 18 N/mm, high: 22 N/mm}
noise: {name: ballast, levels: [kerb_2front, gvm]}
design: {type: full_factorial, seed: 3}
response: f_optimisation
"""


def test_cli_correlate_values_on_a_one_factor_study(tmp_path, capsys, monkeypatch):
    # baseline + 2 axial + 1 Latin-hypercube point; the virtual tests planted (no time
    # stepping): simulated = 0.9 analytic + 0.001, so eq. (11) is known per row and the
    # Pearson and Spearman coefficients are 1 (an increasing affine map)
    class Planted:
        def __init__(self, analytic):
            ad = analytic.to_dict()
            self.metrics = {k: 0.9 * ad[k] + 0.001 for k in corr.METRICS}
            self.notes, self.wall_time = {}, 0.0

    from rh_exudyn.study import virtual_handling

    monkeypatch.setattr(virtual_handling, "simulate_handling_metrics", lambda vehicle, ballast, *, rv, settings, analytic:
                        Planted(analytic))
    study = tmp_path / "study.yaml"
    study.write_text(ONE_FACTOR_STUDY)
    out = tmp_path / "c"
    assert main(["correlate", str(study), "--out", str(out), "--points", "1", "--json", "--workers", "1"]) == 0
    d = json.loads(capsys.readouterr().out)
    _check_correlate_output(d, out, 1 + 2 + 1)
    for k in corr.METRICS:
        st = d["metrics"][k]
        if st["pearson_r"] is not None:
            assert st["pearson_r"] == pytest.approx(1.0, abs=1e-9)
            assert st["spearman_rho"] == pytest.approx(1.0, abs=1e-9)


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


def _tent_tyres(veh, spread=1500.0):
    """Cornering stiffness over load a tent at each axle's static load F_s: 500, 800, 600
    N/deg at F_s - spread, F_s, F_s + spread (per tyre), any pressure."""
    inp = hd.handling_inputs(veh, resolve(veh, "gvm"))
    out = {}
    for ax, fs in ((veh.front, inp.tyre_load_front), (veh.rear, inp.tyre_load_rear)):
        t = ax.tyre
        table = Table2D(t.cornering_stiffness.x, (fs - spread, fs, fs + spread),
                        tuple((500.0 / DEG, 800.0 / DEG, 600.0 / DEG) for _ in t.cornering_stiffness.x))
        out[ax.name] = dc.replace(ax, tyre=dc.replace(t, cornering_stiffness=table))
    return dc.replace(veh, front=out["front"], rear=out["rear"]), spread


def test_compliant_budget_load_transfer_and_table_secant():
    veh, spread = _tent_tyres(limiting_vehicle(tyre_scale=1000.0))
    m = hd.handling_metrics(veh, "gvm")  # compliant (default)
    inp, b = m.inputs, m.budget
    ay, L, a_s = inp.test_lateral_acceleration, inp.wheelbase, inp.sprung_cg_to_front_axle
    ms_h = inp.sprung_mass * inp.roll_arm
    phi = ms_h / (inp.roll_stiffness - ms_h * G)  # rigid tyres: closed-form body roll per m/s^2
    moment = 0.0
    h_u = hd.unsprung_cg_heights(veh, inp)  # the loaded tyre radii (rigid tyres: the free radii)
    for axle, st, k_phi, share, h in ((veh.front, b.front, inp.roll_stiffness_front, (L - a_s) / L, h_u[0]),
                                      (veh.rear, b.rear, inp.roll_stiffness_rear, a_s / L, h_u[1])):
        # lateral load transfer (Milliken ch. 18): elastic K_phi,i phi a_y, geometric
        # M_s,i h_rc,i a_y and unsprung 2 m_u h_u a_y, over the track
        d = ay * (k_phi * phi + inp.sprung_mass * share * axle.roll_centre_height
                  + 2 * axle.unsprung_mass * h) / axle.track
        assert st.load_transfer == pytest.approx(d, rel=2e-3)
        moment += st.load_transfer * axle.track
        # the tent: C(F_s + d) + C(F_s - d) = 2 C(F_s) + (C_hi - 2 C_mid + C_lo) d / spread
        assert 0 < d < spread
        secant = (2 * 800.0 + (600.0 - 1600.0 + 500.0) * st.load_transfer / spread) / DEG
        assert st.cornering_axle_loaded == pytest.approx(secant, rel=1e-9)
    # moment balance of the whole car: the load transfer times the track is the lateral
    # inertia force at the CG heights plus gravity's moment of the sprung CG's roll shift
    ref = ay * (inp.sprung_mass * (inp.roll_axis_height_at_cg + inp.roll_arm) + inp.sprung_mass * G * inp.roll_arm * phi
                + 2 * (veh.front.unsprung_mass * h_u[0] + veh.rear.unsprung_mass * h_u[1]))
    assert moment == pytest.approx(ref, rel=5e-3)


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


def test_correlate_refuses_a_bad_out_and_absurd_points_before_any_run(tmp_path, capsys, monkeypatch):
    """A bad --out used to be refused only after the whole run (11-13 s); --points 1e9 used
    to allocate 7.45 GiB: both refused at once now, with the option named."""
    from rh_exudyn.study import virtual_handling

    def no_run(*a, **k):
        raise AssertionError("a run started")

    monkeypatch.setattr(virtual_handling, "simulate_handling_metrics", no_run)
    study = tmp_path / "study.yaml"
    study.write_text(ONE_FACTOR_STUDY)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["correlate", str(study), "--out", str(blocker / "sub"), "--points", "1", "--workers", "1"]) == 2
    assert str(blocker) in capsys.readouterr().err
    assert main(["correlate", str(study), "--out", str(tmp_path / "c"), "--points", "1000000000"]) == 2
    assert "expected --points >= 0 and <= 4096" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_correlate_runs_through_the_batch_pool_with_capped_workers(monkeypatch):
    """Never more workers than the cores or the points (41 processes for 6 runs before)."""
    from rh_exudyn.study import batch

    seen = {}

    def fake_map(ctx, function, items, on_result, workers):
        seen["workers"], seen["function"] = workers, function
        for item in items:
            on_result({"point": item.point, "ballast": item.ballast})

    monkeypatch.setattr(corr, "map_in_pool", fake_map)
    monkeypatch.setattr(batch.os, "cpu_count", lambda: 2)
    pts = [corr.Point(point=i, kind="lhs", coded=(0.0,), ballast="kerb_2front") for i in range(6)]
    rows = corr.run_points(None, pts, workers=40)
    assert seen == {"workers": 2, "function": corr.run_point} and len(rows) == 6
