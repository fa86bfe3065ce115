"""Plausibility warnings, the scored steering sensitivity without a pole, the targets
file's scope, and the wrong answers the handling commands gave (each test fails on the
code before the fix)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import yaml

from rh_exudyn.cli import main
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.metrics import handling as hd
from rh_exudyn.metrics import plausibility
from rh_exudyn.metrics import scoring as sc
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.units import DEG, G


def _kinds(warnings):
    return {w["kind"] for w in warnings}


# ------------------------------------------------------------------ steering sensitivity's pole
def test_a_near_neutral_car_is_scored_on_a_finite_figure_and_warned(variants):
    # rear roll oversteer 0.5 deg/deg: K = 0.09 deg/g at GVM, where 1/(K r) reads 66 g/100 deg
    v = load_vehicle(variants.change("axles.rear.compliance.roll_steer", 0.5))
    m = hd.handling_metrics(v, "gvm")
    assert abs(m.understeer_gradient_deg_per_g) < 0.2
    assert m.steering_sensitivity_g_per_100deg > 30  # the paper's form, reported, near its pole
    # the scored form: 1/((L/V^2 + K) r), closed form from the printed K, finite
    L, V, r = v.wheelbase, v.test_conditions.speed, v.steering.ratio
    K = m.understeer_gradient_deg_per_g * DEG / G
    expected = 100 * DEG / G / ((L / V**2 + K) * r)
    assert m.steering_sensitivity_constant_speed_g_per_100deg == pytest.approx(expected, rel=1e-9)
    targets = sc.load_targets()
    scores = sc.handling_scores(m.metrics(), targets)
    assert "steering_sensitivity_g_per_100deg" not in scores
    assert math.isfinite(m.metrics()["steering_sensitivity_constant_speed_g_per_100deg"])
    w = plausibility.check(m.to_dict(), wheelbase=L)
    near = [x for x in w if x["kind"] == "near_neutral_steer"]
    assert len(near) == 1 and near[0]["figures"]["bound_deg_per_g"] == plausibility.NEAR_NEUTRAL_UNDERSTEER
    assert "not reliable" in near[0]["sentence"]


def test_the_bundled_targets_score_the_bundled_car_neither_all_0_nor_all_10():
    t = sc.load_targets()
    v = load_vehicle("compact_hatchback")
    for b in v.ballasts:
        s = sc.handling_scores(hd.handling_metrics(v, b).metrics(), t)
        assert 0.0 < s["steering_sensitivity_constant_speed_g_per_100deg"] < 10.0, (b, s)
        assert any(x < 10 for x in s.values()) and any(x > 0 for x in s.values())


def test_cli_json_carries_the_warnings(variants, capsys):
    path = variants.change("axles.rear.compliance.roll_steer", 0.5)
    assert main(["handling", str(path), "--ballast", "gvm", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert "near_neutral_steer" in _kinds(d["warnings"])
    for w in d["warnings"]:
        assert set(w) == {"kind", "metric", "sentence", "figures"}
    assert main(["handling", str(path), "--ballast", "gvm"]) == 0
    assert "warning (gvm): near-neutral steer" in capsys.readouterr().out


# ------------------------------------------------------------------ plausibility, pure
def test_analytic_and_simulated_of_opposite_sign_or_far_apart():
    a = {"understeer_gradient_deg_per_g": 1.2, "roll_gradient_deg_per_g": 5.0, "lateral_accel_bandwidth_hz": 1.0}
    s = {"understeer_gradient_deg_per_g": -0.4, "roll_gradient_deg_per_g": 5.1, "lateral_accel_bandwidth_hz": 0.5}
    w = plausibility.check(a, simulated=s)
    by = {(x["kind"], x["metric"]) for x in w}
    assert ("sign_disagreement", "understeer_gradient_deg_per_g") in by
    assert ("disagreement", "lateral_accel_bandwidth_hz") in by  # level 0.5 < 0.75
    assert not any(m == "roll_gradient_deg_per_g" for _, m in by)  # 98 %: agrees
    # the simulated oversteer is outside the plausible understeer bounds too
    assert ("implausible_understeer", "understeer_gradient_deg_per_g") in by


@pytest.mark.parametrize("phi, expect", [(5.0, False), (-1.06, True), (0.5, True), (12.0, True)])
def test_roll_gradient_bounds(phi, expect):
    w = plausibility.check({"roll_gradient_deg_per_g": phi, "understeer_gradient_deg_per_g": 2.0})
    assert ("implausible_roll_gradient" in _kinds(w)) is expect


def test_targets_scope_declared_in_the_schema_and_checked(tmp_path, capsys):
    assert main(["schema", "targets"]) == 0
    assert "applies_to" in capsys.readouterr().out
    data = yaml.safe_load(bundled.find("targets").read_text())
    data["applies_to"] = {"vehicle_class": "b_segment", "mass": [900, 1300], "wheelbase": [2.3, 2.6]}
    path = tmp_path / "targets.yaml"
    path.write_text(yaml.safe_dump(data))
    t = sc.load_targets(path)
    v = load_vehicle("compact_hatchback")
    m = hd.handling_metrics(v, "gvm")  # 1510 kg
    w = plausibility.check(m.to_dict(), targets=t, total_mass=m.inputs.total_mass, wheelbase=v.wheelbase)
    scope = [x for x in w if x["kind"] == "outside_targets_scope"]
    assert len(scope) == 1 and "zero points may not suit it" in scope[0]["sentence"]
    assert scope[0]["figures"]["mass_kg"] == pytest.approx(1510.0)
    # the bundled targets are for this car: no scope warning at either ballast
    tb = sc.load_targets()
    for b in v.ballasts:
        mb = hd.handling_metrics(v, b)
        assert "outside_targets_scope" not in _kinds(
            plausibility.check(mb.to_dict(), targets=tb, total_mass=mb.inputs.total_mass, wheelbase=v.wheelbase))
    data["applies_to"] = {"mass": [1300, 900]}
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SpecError, match=r"applies_to\.mass: expected \[lowest, highest\]"):
        sc.load_targets(path)


def test_a_targets_file_may_score_a_transient_metric_and_needs_the_papers_five(tmp_path):
    data = yaml.safe_load(bundled.find("targets").read_text())
    data["handling"]["yaw_rate_response_time_s"] = {"shape": "lower", "target": 0.12, "ceiling": 0.25}
    path = tmp_path / "targets.yaml"
    path.write_text(yaml.safe_dump(data))
    t = sc.load_targets(path)
    m = hd.handling_metrics(load_vehicle("compact_hatchback"), "kerb_2front")
    s = sc.handling_scores(m.metrics(), t)
    # lower-the-better, linear: 10 (0.25 - x) / (0.25 - 0.12) from the metric itself
    x = m.transient["yaw_rate_response_time_s"]
    assert s["yaw_rate_response_time_s"] == pytest.approx(10 * (0.25 - x) / 0.13, rel=1e-9)
    del data["handling"]["steering_sensitivity_constant_speed_g_per_100deg"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SpecError, match=r"handling\.steering_sensitivity_constant_speed_g_per_100deg: missing "
                                        r"handling metric"):
        sc.load_targets(path)


# ------------------------------------------------------------------ wrong answers
def test_a_body_leaning_into_the_turn_gets_a_signed_roll_gradient(variants):
    # both roll centres at 0.7 m, above the sprung CG: the body leans into the turn.  The
    # compliant form used to return inf (None in the JSON) and score 0 without a word.
    path = variants.change("axles.front.roll_centre_height", 0.7)
    data = yaml.safe_load(path.read_text())
    data["axles"]["rear"]["roll_centre_height"] = 0.7
    path.write_text(yaml.safe_dump(data))
    v = load_vehicle(path)
    m = hd.handling_metrics(v, "kerb_2front")
    assert m.inputs.roll_arm < 0
    assert math.isfinite(m.roll_gradient_deg_per_g) and m.roll_gradient_deg_per_g < 0
    # eq. (4) with gravity, closed form from the printed inputs, has the same sign
    i = m.inputs
    assert m.roll_gradient_gravity_deg_per_g == pytest.approx(
        i.sprung_mass * i.roll_arm / (i.roll_stiffness - i.sprung_mass * G * i.roll_arm) * G / DEG, rel=1e-9)
    assert m.roll_gradient_gravity_deg_per_g < 0
    w = plausibility.check(m.to_dict())
    assert any(x["kind"] == "implausible_roll_gradient" and "leans into the turn" in x["sentence"] for x in w)


def test_no_roll_equilibrium_is_nan_with_a_reason():
    # gravity's overturning moment beyond the roll stiffness: no solution, NaN (not inf)
    assert math.isnan(hd.roll_gradient_with_gravity(1000.0, 0.5, 1000.0 * G * 0.5 * 0.99))
    phi = hd.roll_gradient_compliant(1000.0, 0.5, (2000.0, 2000.0), (1e6, 1e6), (0.0, 0.0))
    assert math.isnan(phi)


def test_a_roll_peak_ratio_outside_its_physical_range_is_refused():
    # identified damping ratio -0.0044 gave the reported ratio 1/(2 zeta sqrt(1 - zeta^2)) = -113.6
    assert math.isnan(vt.oscillator_peak_ratio(-0.0044))
    f = np.linspace(0.15, 3.6, 100)
    resp = vt.SweepResponse(f=f, a_y=np.full(f.size, 5.0 + 0j), roll=np.full(f.size, 0.01 + 0j),
                            coherence=np.ones(f.size))
    notes = {}
    out = vt.frequency_metrics(resp, 5.0, 0.01, roll_mode=(1.2, -0.0044, 0.01), notes=notes)
    assert math.isnan(out["roll_peak_ratio"])
    assert "-0.0044" in notes["roll_peak_ratio"] and ">= 1" in notes["roll_peak_ratio"]
    # a physical one is kept: zeta 0.3 -> 1 / (2 0.3 sqrt(0.91)) = 1.747 (closed form)
    out = vt.frequency_metrics(resp, 5.0, 0.01, roll_mode=(1.2, 0.3, 0.01))
    assert out["roll_peak_ratio"] == pytest.approx(1 / (2 * 0.3 * math.sqrt(1 - 0.09)), rel=1e-12)


def _tight_slow_ramp(extra_slip):
    """A steady-state ramp at 18 km/h: a_y up to 0.5 g on a turn whose kinematic sideslip at
    the CG (b = 1.7 m ahead of the rear axle) reaches atan(b r / u) = 0.33 rad."""
    t = np.arange(0, 21, 0.01)
    u = 5.0
    delta = np.maximum(0.0, 0.05 * (t - 1.0))
    ay = 4.9 * delta / delta.max()
    r = ay / u
    beta = np.arctan2(1.7 * r, u) - extra_slip * ay / ay.max()
    return {"steering_wheel_angle": delta, "a_y": ay, "roll": 0.01 * ay, "speed": np.full_like(t, u),
            "yaw_rate": r, "sideslip": beta}


def test_the_spin_check_compares_with_the_paths_kinematic_sideslip():
    from rh_exudyn.sim.handling_model import MAX_SIDESLIP

    h = _tight_slow_ramp(0.02)
    assert np.max(np.abs(h["sideslip"])) > 0.3  # the figure "the car spins" used to be said of
    ss = vt.steady_state_metrics(h, 16.5, 2.42, max_sideslip=MAX_SIDESLIP, rear_distance=1.7)
    assert ss.r_squared > 0.99
    with pytest.raises(SimulationError, match="spins"):  # a real spin still is one
        vt.steady_state_metrics(_tight_slow_ramp(0.5), 16.5, 2.42, max_sideslip=MAX_SIDESLIP, rear_distance=1.7)


def test_a_constant_radius_run_beyond_300_km_h_is_refused(cli):
    veh = load_vehicle("compact_hatchback")
    # 0.5 g on a 2000 m circle needs sqrt(0.5 g 2000) = 99 m/s = 357 km/h
    with pytest.raises(SpecError, match=r"km/h"):
        vt.check_path_radius(2000.0, veh.wheelbase, veh.steering.ratio, 360 * DEG)
    r_max = vt.MAX_TEST_SPEED**2 / (0.5 * G)
    assert vt.check_path_radius(0.99 * r_max, veh.wheelbase, veh.steering.ratio, 360 * DEG) == 0.99 * r_max
    code, out, err = cli("handling", "compact_hatchback", "--simulate", "--constant-radius", "2000")
    assert code == 2 and "300 km/h" in err and len(err.strip().splitlines()) == 1


def test_a_roll_camber_near_1_builds_a_bounded_swing_arm():
    # roll camber 1 (the wheel parallel to the body) puts the instant centre at infinity;
    # the earlier 1e-3 clamp built a 690 m arm (the solver stopped; 0.99 gave a roll
    # gradient of 3.2 deg/g against 5.7 analytic).  Now the arm is at most t / (2 * 0.05).
    from rh_exudyn.mechanics.resolve import resolve
    from rh_exudyn.sim import handling_model as hm

    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "kerb_2front")
    front = dataclasses.replace(veh.front, compliance=dataclasses.replace(veh.front.compliance, roll_camber=1.0))
    v1 = dataclasses.replace(veh, front=front)
    g = hm.corner_geometry(v1, rv, 0, hm.HandlingModelOptions())
    arm = abs(g.wheel_centre[1] - g.instant_centre[1])
    assert arm == pytest.approx(veh.front.track / (2 * hm.MIN_ONE_MINUS_ROLL_CAMBER), rel=1e-12)
    # the instant centre stays on the line from the contact patch through the roll centre
    t2 = veh.front.track / 2
    assert (g.instant_centre[2] + rv.cg[2]) / arm == pytest.approx(veh.front.roll_centre_height / t2, rel=1e-12)


@pytest.mark.slow
def test_a_roll_camber_of_1_simulates_and_agrees(variants):
    from rh_exudyn.study.correlate import handling_record

    v = load_vehicle(variants.change("axles.front.compliance.roll_camber", 1.0))
    rec, _, _ = handling_record(v, "kerb_2front")
    # measured: roll gradient 5.643 / 5.672 deg/g, understeer 3.913 / 3.929 deg/g
    for k in ("roll_gradient_deg_per_g", "understeer_gradient_deg_per_g", "roll_peak_ratio"):
        assert rec["simulated"][k] == pytest.approx(rec["analytic"][k], rel=0.03), k


@pytest.mark.parametrize("model", ["compliant", "paper"])
def test_the_roll_response_and_its_peak_come_from_the_tables_form(model):
    # the plot draws m.roll and marks (roll_peak_frequency_hz, steady * roll_peak_ratio); with
    # the compliant form the ratio counts gravity's moment, and so must the curve (it used
    # to be eq. 10 without it, the marker off the curve)
    m = hd.handling_metrics(load_vehicle("compact_hatchback"), "gvm", roll_gradient_model=model)
    g = m.roll.normalised_gain
    assert float(np.max(g)) == pytest.approx(m.roll_peak_ratio, rel=2e-3)  # 601-point grid
    f_peak = m.roll.frequency_hz[int(np.argmax(g))]
    assert f_peak == pytest.approx(m.roll_peak_frequency_hz, rel=0.02)  # grid spacing 1.2 %


def test_evaluate_prints_the_warnings_text_and_json(variants, capsys, monkeypatch):
    # the ride events are stubbed (their grades are not the subject); the handling record
    # is the real one of a near-neutral car
    from rh_exudyn.cli import evaluate as cli_evaluate
    from rh_exudyn.study.evaluate import BallastEvaluation

    path = variants.change("axles.rear.compliance.roll_steer", 0.5)

    def fake(vehicle, events, grading, targets, ballasts):
        hm = hd.handling_metrics(vehicle, "gvm")
        metrics = {k: v for k, v in hm.metrics().items() if k in targets.handling}
        ev = BallastEvaluation(ballast="gvm", grades={"harshness": 5.0}, features={}, metrics=metrics,
                               scores=sc.handling_scores(metrics, targets), f_ride=5.0,
                               f_handling=targets.f_handling(metrics), f_optimisation=5.0, handling=hm.to_dict())
        return {"by_ballast": {"gvm": ev}, "f_optimisation_mean": 5.0}

    monkeypatch.setattr(cli_evaluate, "evaluate", fake)
    monkeypatch.setattr(cli_evaluate, "load_events", lambda folder, grading=None: [])
    assert main(["evaluate", str(path), "--ballast", "gvm", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert "near_neutral_steer" in _kinds(d["by_ballast"]["gvm"]["warnings"])
    assert main(["evaluate", str(path), "--ballast", "gvm"]) == 0
    out = capsys.readouterr().out
    assert "warning (gvm): near-neutral steer" in out
    assert "steering_sensitivity_g_per_100deg (not scored)" in out
