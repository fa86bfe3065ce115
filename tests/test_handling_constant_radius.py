"""The ISO 4138 constant-radius run (path-following driver, slow speed ramp) against
independent answers.

References: the linear bicycle model's understeer gradient ``m_f / C_F - m_r / C_R``
(closed form) on the limiting-case car of ``test_handling_sim`` (compliances off, stiff
springs and tyres, linear tyres, horizontal roll axis), the constant-speed ISO 4138 ramp
(another test method on the same car), and synthetic signals with known gradients for
the extraction.  Runs use a faster speed ramp and a 20 ms step than the defaults (the
tolerances still hold; docs/handling.md has the default settings' figures).
"""

from __future__ import annotations

import csv
import dataclasses as dc
import json
import math

import numpy as np
import pytest

from rh_exudyn.cli import main
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.study import virtual_handling as corr
from rh_exudyn.units import DEG, G

from test_handling_sim import C_FRONT, C_REAR, _oversteering, _ramp, bicycle, limiting_vehicle

FAST = corr.VirtualTestSettings(solver=hm.HandlingSolver(time_step=0.02), constant_radius_acceleration=0.5)


@pytest.fixture(scope="module")
def limiting_runs():
    veh = limiting_vehicle(spring_scale=30.0)
    rv = resolve(veh, "kerb_2front")
    cr = corr.simulate_constant_radius_metrics(veh, "kerb_2front", 100.0, rv=rv, settings=FAST)
    _, cs = _ramp(veh, rv)
    return veh, rv, cr, cs


def test_constant_radius_understeer_is_the_bicycle_models(limiting_runs):
    veh, rv, cr, _ = limiting_runs
    M, _, a, L = bicycle(veh, rv)
    b = L - a
    # bicycle model: K = m_f / C_F - m_r / C_R, axle stiffnesses 2 C per tyre (closed form)
    K = M * b / L / (2 * C_FRONT) - M * a / L / (2 * C_REAR)
    assert cr.fit.understeer_gradient == pytest.approx(K, rel=0.01)
    # the constant-radius steering sensitivity is a_y / delta_sw = 1 / (K r_dir)
    assert cr.metrics["steering_sensitivity_g_per_100deg"] == pytest.approx(
        100 * DEG / G / (K * veh.steering.ratio), rel=0.01)


def test_constant_radius_understeer_equals_the_constant_speed_ramps(limiting_runs):
    _, _, cr, cs = limiting_runs
    # two ISO 4138 methods on the same car: within 2 %
    assert cr.fit.understeer_gradient == pytest.approx(cs.understeer_gradient, rel=0.02)
    assert cr.fit.roll_gradient == pytest.approx(cs.roll_gradient, rel=0.02)


def test_driver_holds_the_radius(limiting_runs):
    _, _, cr, _ = limiting_runs
    h = cr.history
    fit = (h["t"] >= cr.test.settle) & (h["a_y"] <= 0.4 * G)
    # stated tolerance: the radial error stays within 0.25 % of R over the fit range
    # (the extraction refuses beyond 0.5 %), and the speed follows the ramp within 0.05 m/s
    assert np.max(np.abs(h["path_radius_error"][fit])) < 0.0025 * 100.0
    assert np.max(np.abs(h["speed"] - h["target_speed"])[h["t"] > 0.5]) < 0.05
    # the run covers the fit range: a_y = V^2 / R reaches 0.4 g (from the speed, independent of a_y)
    assert np.max(h["speed"]) ** 2 / 100.0 > 0.4 * G


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("radius", [0.0, -50.0, math.nan, 10.0])
def test_bad_radius_is_refused(radius):
    veh = load_vehicle("compact_hatchback")
    with pytest.raises(SpecError, match="constant_radius: expected a path radius"):
        corr.constant_radius_test(veh, radius)


def test_radius_too_small_for_the_cars_steering():
    # the path's Ackermann steering-wheel angle r_dir L / R must leave half of the lock:
    # with a 60 deg lock that needs R >= 2 r_dir L / 60 deg (closed form)
    veh = load_vehicle("compact_hatchback")
    rmin = 2 * veh.steering.ratio * veh.wheelbase / (60 * DEG)
    assert vt.check_path_radius(rmin * 1.01, veh.wheelbase, veh.steering.ratio, 60 * DEG) == rmin * 1.01
    with pytest.raises(SpecError, match=f"path radius >= {rmin:.1f} m for this car"):
        vt.check_path_radius(rmin * 0.99, veh.wheelbase, veh.steering.ratio, 60 * DEG)


@pytest.mark.parametrize("value", ["0", "-3", "12", "abc"])
def test_cli_bad_radius_exit_2_nothing_written(tmp_path, capsys, value):
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--constant-radius", value, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--constant-radius: expected a path radius" in err and err.count("\n") == 1
    assert not out.exists()


def test_cli_constant_radius_needs_simulate(capsys):
    assert main(["handling", "compact_hatchback", "--constant-radius", "100"]) == 2
    assert "only with --simulate" in capsys.readouterr().err


def _oversteering_file(tmp_path, speed_kph):
    text = open(load_vehicle("compact_hatchback").source).read()
    head, tail = text.rsplit("cornering_stiffness:", 1)  # the rear tyre's table is the last one
    for row in ("[560, 700, 770, 800]", "[550, 720, 820, 870]", "[540, 730, 860, 930]"):
        assert row in tail
        tail = tail.replace(row, "[" + ", ".join(str(int(0.3 * float(v))) for v in row[1:-1].split(",")) + "]", 1)
    text = (head + "cornering_stiffness:" + tail).replace("speed: 100 km/h", f"speed: {speed_kph} km/h")
    path = tmp_path / "oversteer.yaml"
    path.write_text(text)
    return path


def test_cli_car_that_cannot_reach_the_range_on_the_radius_exit_3(tmp_path, capsys):
    # K = -5.0 deg/g: critical speed sqrt(L / -K) = 59 km/h.  At 50 km/h the constant-speed
    # tests are possible, but 0.5 g on a 100 m circle needs 80 km/h: refused before any run
    path = _oversteering_file(tmp_path, 50)
    out = tmp_path / "out"
    assert main(["handling", str(path), "--simulate", "--ballast", "kerb_2front", "--constant-radius", "100",
                 "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "cannot reach the lateral acceleration range" in err and "critical speed" in err
    assert err.count("\n") == 1
    assert not out.exists()


def test_saturating_tyres_cannot_reach_the_range_on_the_circle():
    # mu = 0.3 caps a_y below 0.3 g (< the 0.4 g of the fit): the driver loses the circle
    # and the run says so (no analytic pre-check involved: the analytic model is linear)
    veh = load_vehicle("compact_hatchback")
    settings = dc.replace(FAST, options=hm.HandlingModelOptions(friction_coefficient=0.3),
                          constant_radius_acceleration=1.0)
    with pytest.raises(SimulationError, match="cannot reach"):
        corr.simulate_constant_radius_metrics(veh, "kerb_2front", 40.0, settings=settings)


def test_oversteering_car_above_critical_speed_on_the_radius():
    veh = _oversteering(load_vehicle("compact_hatchback"))
    with pytest.raises(SimulationError, match="critical speed"):
        corr.simulate_constant_radius_metrics(veh, "kerb_2front", 100.0)


# ------------------------------------------------------------------ extraction on synthetic signals
def _synthetic(K, roll_gradient, ratio=16.5, L=2.42, R=40.0, drift=0.0):
    test = vt.ConstantRadiusTest(radius=R, settle=2.0)
    t = np.arange(0.0, 60.0, 0.01)
    v = np.sqrt(test.start_lateral_acceleration * R) + 0.25 * np.clip(t - 2.0, 0, None)
    ay = v**2 / R
    delta = ratio * (L / R + K * ay)
    h = {"t": t, "steering_wheel_angle": delta, "a_y": ay, "roll": roll_gradient * ay, "speed": v,
         "path_radius_error": drift * ay / G}
    return test, h


@pytest.mark.parametrize("K", [0.006, 0.0, -0.003])
def test_constant_radius_extraction_recovers_known_gradients(K):
    test, h = _synthetic(K, 0.01)
    fit = vt.constant_radius_metrics(h, test, 16.5, 2.42, 27.0)
    # exact data delta_sw = r (L/R + K a_y): the fit returns the generating slopes to round-off;
    # understeer, neutral and oversteer are all legitimate at constant radius
    assert fit.understeer_gradient == pytest.approx(K, abs=1e-12)
    assert fit.roll_gradient == pytest.approx(0.01, rel=1e-9)
    m = fit.metrics()
    assert set(m) == set(corr.METRICS)
    assert math.isnan(m["lateral_accel_bandwidth_hz"])
    # constant-speed form at the test speed: 1 / ((L / V^2 + K) r)
    assert m["steering_sensitivity_constant_speed_g_per_100deg"] == pytest.approx(
        100 * DEG / G / ((2.42 / 27.0**2 + K) * 16.5), rel=1e-9)


def test_constant_radius_extraction_refuses_a_lost_path_and_a_short_run():
    test, h = _synthetic(0.006, 0.01, drift=1.0)  # 0.4 m off a 40 m circle at 0.4 g: beyond 0.5 %
    with pytest.raises(SimulationError, match="holds the 40 m circle only within"):
        vt.constant_radius_metrics(h, test, 16.5, 2.42, 27.0)
    test, h = _synthetic(0.006, 0.01)
    short = {k: v[:1500] for k, v in h.items()}  # stops near 0.1 g
    with pytest.raises(SimulationError, match="cannot reach"):
        vt.constant_radius_metrics(short, test, 16.5, 2.42, 27.0)


# ------------------------------------------------------------------ command line
@pytest.mark.slow
def test_cli_constant_radius_json_and_csv(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", "kerb_2front", "--json",
                 "--constant-radius", "--out", str(out), "--plot", str(tmp_path / "plots")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["constant_radius"]) == set(d["simulated"]) == set(corr.METRICS)
    assert d["constant_radius_test"]["radius"] == 40.0  # the vehicle file's test radius
    # the two ISO 4138 methods on the bundled car: within 2 % (docs/handling.md)
    for k in corr.CONSTANT_RADIUS_METRICS:
        assert d["constant_radius_agreement"][k] > 0.98
    with open(out / "constant_radius.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(corr.CONSTANT_RADIUS_COLUMNS)
    err = np.array([float(r[-1]) for r in rows[1:]])
    assert np.max(np.abs(err[np.array([float(r[0]) for r in rows[1:]]) > 2.0])) < 0.005 * 40.0
    assert (tmp_path / "plots" / "constant_radius_kerb_2front.png").stat().st_size > 0
