"""Seat comfort on every axis of the 7-DOF body (ISO 2631-1 seat surface): the fore-aft
and lateral seat accelerations of the simulation, their weighting, the point vibration
total value, and what a stiffer front anti-roll bar now costs the absorption grade."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS, VEHICLE
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import comfort as cf
from rh_exudyn.metrics import ride
from rh_exudyn.sim import simulation
from rh_exudyn.sim.ride_model import column_names, seat_accelerations
from rh_exudyn.study.factors import _set_path

G = 9.81


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


# ------------------------------------------------------------------ body-frame reading
def test_planted_roll_closed_form():
    """A body rolling phi = P sin(w t) about its fixed CG; the seat h above it.  Its
    position (0, -h sin phi, h cos phi), differentiated by hand, is the global
    acceleration; an accelerometer on the body reads, along body y, -h phi'' + g sin phi
    (closed form of the rigid body: body-frame alpha x r plus gravity's share)."""
    h, P, w = 0.4, 0.05, 2 * math.pi * 1.5
    t = np.linspace(0.0, 2.0, 401)
    phi, phid, phidd = P * np.sin(w * t), P * w * np.cos(w * t), -P * w**2 * np.sin(w * t)
    acc = np.column_stack([np.zeros_like(t),
                           h * np.sin(phi) * phid**2 - h * np.cos(phi) * phidd,
                           -h * np.cos(phi) * phid**2 - h * np.sin(phi) * phidd])
    R = np.stack([_rx(p).ravel() for p in phi])
    out = seat_accelerations(acc, R, G)
    expected_y = -h * phidd + G * np.sin(phi)
    np.testing.assert_allclose(out[:, 1], expected_y - expected_y[0], atol=1e-12)  # exact to round-off
    np.testing.assert_allclose(out[:, 0], 0.0, atol=1e-12)  # pure roll: no fore-aft reading


def test_planted_pitch_closed_form():
    """Pitch theta = P sin(w t) (nose down positive, about y): seat position
    (h sin theta, 0, h cos theta); body x reads h theta'' - g sin theta."""
    h, P, w = -0.1, 0.03, 2 * math.pi * 2.0
    t = np.linspace(0.0, 1.0, 201)
    th, thd, thdd = P * np.sin(w * t), P * w * np.cos(w * t), -P * w**2 * np.sin(w * t)
    acc = np.column_stack([-h * np.sin(th) * thd**2 + h * np.cos(th) * thdd,
                           np.zeros_like(t),
                           -h * np.cos(th) * thd**2 - h * np.sin(th) * thdd])
    R = np.stack([_ry(p).ravel() for p in th])
    out = seat_accelerations(acc, R, G)
    expected_x = h * thdd - G * np.sin(th)
    np.testing.assert_allclose(out[:, 0], expected_x - expected_x[0], atol=1e-12)
    np.testing.assert_allclose(out[:, 1], 0.0, atol=1e-12)


@pytest.fixture(scope="module")
def cats_eyes_run():
    vehicle = load_vehicle(VEHICLE)
    return simulation.run(vehicle, load_scenario(SCENARIOS / "cats_eyes.yaml"), "kerb_2front", duration=1.5)


def test_exudyn_seat_axes_match_rigid_body_kinematics(cats_eyes_run):
    """The simulation's seat_ax / seat_ay (Exudyn body sensor at the seat surface and the
    body's rotation matrix) against an independent computation from the sensed heave,
    roll and pitch and their rates and accelerations: a = a_cg + alpha x r + w x (w x r)
    with the Tait-Bryan x-y rotation (yaw locked), read in the body frame with gravity.
    Both use the solver's own states, so they agree to round-off (1e-9 of the peak)."""
    h, rv = cats_eyes_run.history, cats_eyes_run.vehicle
    q, qd = h.extra["q"], h.extra["qd"]
    r = np.array([rv.seat[0], rv.seat[1], rv.seat_height])
    ex, ey = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    ref = np.empty((q.shape[0], 2))
    for k in range(q.shape[0]):
        phi, th = q[k, 1], q[k, 2]
        R = _rx(phi) @ _ry(th)
        ey_g = _rx(phi) @ ey  # the pitch axis after the roll
        omega = qd[k, 1] * ex + qd[k, 2] * ey_g
        alpha = h["body_roll_acc"][k] * ex + h["body_pitch_acc"][k] * ey_g + np.cross(qd[k, 1] * ex, qd[k, 2] * ey_g)
        rg = R @ r
        a = np.array([0.0, 0.0, h["body_z_acc"][k]]) + np.cross(alpha, rg) + np.cross(omega, np.cross(omega, rg))
        ref[k] = (R.T @ (a + np.array([0.0, 0.0, rv.gravity])))[:2]
    ref -= ref[0]
    for i, name in enumerate(("seat_ax", "seat_ay")):
        peak = np.max(np.abs(ref[:, i]))
        assert peak > 1e-3, name  # the one-sided studs do roll and pitch the body
        np.testing.assert_allclose(h[name], ref[:, i], rtol=0, atol=1e-9 * peak)
    # the seat surface is below the CG (bundled car: 0.45 m vs ~0.54 m)
    assert -0.15 < rv.seat_height < -0.03


def test_seat_height_is_the_seat_surface_above_the_ballasted_cg():
    # vehicle file seat.z = 0.45 m; resolve's ballasted sprung CG height
    rv = resolve(load_vehicle(VEHICLE), "gvm")
    assert rv.seat_height == pytest.approx(0.45 - rv.cg[2], abs=1e-12)


def test_new_columns_are_appended_last():
    assert column_names()[-2:] == ["seat_ax", "seat_ay"]


# ------------------------------------------------------------------ total value
def test_total_value_by_hand():
    # sqrt(0.3^2 + 0.4^2 + 1.2^2 + (0.63 * 1.0)^2 + (0.4 * 0.5)^2) = sqrt(2.1269), by hand
    a_w = {"x": 0.3, "y": 0.4, "z": 1.2, "rx": 1.0, "ry": 0.5}
    assert cf.vibration_total_value(a_w) == pytest.approx(math.sqrt(2.1269), rel=1e-12)
    # yaw (not in the 7-DOF model) counts with 0.2 m/rad when given: + (0.2 * 1)^2
    assert cf.vibration_total_value({**a_w, "rz": 1.0}) == pytest.approx(math.sqrt(2.1669), rel=1e-12)


def test_total_value_refuses_unknown_axis_and_negative():
    with pytest.raises(SpecError, match="axis"):
        cf.vibration_total_value({"q": 1.0})
    with pytest.raises(SpecError, match=">= 0"):
        cf.vibration_total_value({"x": -0.1})


def test_seat_weightings_and_factors_are_the_standards():
    # ISO 2631-1:1997 Table 1 / 8.2.2, seat surface, comfort
    assert dict(cf.SEAT_AXIS_WEIGHTINGS) == {"x": "Wd", "y": "Wd", "z": "Wk", "rx": "We", "ry": "We", "rz": "We"}
    assert dict(cf.SEAT_COMFORT_FACTORS) == {"x": 1.0, "y": 1.0, "z": 1.0, "rx": 0.63, "ry": 0.4, "rz": 0.2}


def _planted_history(duration, fs=1000.0, **signals):
    t = np.arange(int(round(duration * fs)) + 1) / fs
    cols = {name: np.zeros_like(t) for name in column_names()}
    cols["t"] = t
    for name, (amp, f) in signals.items():
        cols[name] = amp * np.sin(2 * math.pi * f * t)
    return cols


def test_ride_features_on_planted_sines():
    """Sines on every axis, 60 s: each a_w is |W(f)| A / sqrt(2) with |W| from the
    standard's one-third-octave tables (ISO 2631-1 Table 3: Wk 4 Hz 0.967, Wd 1 Hz 1.011;
    Table 4: We 1 Hz 0.880), within 1 % (3-figure tables, the filter's start transient);
    seat_av combines them with the comfort factors, by hand."""
    hist = _planted_history(60.0, seat_az=(1.0, 4.0), seat_ax=(0.3, 1.0), seat_ay=(0.4, 1.0),
                            body_roll_acc=(0.5, 1.0), body_pitch_acc=(0.8, 1.0))
    f = ride.features(hist, np.zeros(4))
    s2 = math.sqrt(2.0)
    expected = {"seat_aw": 0.967 * 1.0 / s2, "seat_ax_aw": 1.011 * 0.3 / s2, "seat_ay_aw": 1.011 * 0.4 / s2,
                "roll_acc_we_rms": 0.880 * 0.5 / s2, "pitch_acc_we_rms": 0.880 * 0.8 / s2}
    for key, value in expected.items():
        assert f[key] == pytest.approx(value, rel=0.01), key
    by_hand = math.sqrt(expected["seat_aw"]**2 + expected["seat_ax_aw"]**2 + expected["seat_ay_aw"]**2
                        + (0.63 * expected["roll_acc_we_rms"])**2 + (0.4 * expected["pitch_acc_we_rms"])**2)
    assert f["seat_av"] == pytest.approx(by_hand, rel=0.01)
    # VDV of a weighted sine of amplitude B over T: B (3 T / 8)^(1/4) (closed form)
    assert f["seat_ay_vdv"] == pytest.approx(1.011 * 0.4 * (3 * 60.0 / 8) ** 0.25, rel=0.01)
    assert f["roll_acc_vdv"] == pytest.approx(0.880 * 0.5 * (3 * 60.0 / 8) ** 0.25, rel=0.01)
    # head toss: the head 0.65 m above the seat on the body reads seat_ay - 0.65 roll_acc
    # (a_y = -h phi'' of a point h higher, the tilt's gravity share the same): in phase at
    # 1 Hz, 0.4 - 0.65 x 0.5 = 0.075 m/s^2 of amplitude, Wd(1 Hz) = 1.011 (Table 3)
    assert ride.HEAD_ABOVE_SEAT == 0.65
    assert f["head_ay_aw"] == pytest.approx(1.011 * 0.075 / s2, rel=0.01)
    assert set(ride.FEATURES) == set(f)


def test_head_toss_of_a_pure_roll_is_its_height_times_the_roll():
    """Roll alone (seat_ay 0), 2 Hz: head a_y amplitude 0.65 x 0.3 = 0.195 m/s^2; Wd(2 Hz) =
    0.890 (ISO 2631-1 Table 3), within 1 %."""
    f = ride.features(_planted_history(60.0, body_roll_acc=(0.3, 2.0)), np.zeros(4))
    assert f["head_ay_aw"] == pytest.approx(0.890 * 0.65 * 0.3 / math.sqrt(2.0), rel=0.01)


# ------------------------------------------------------------------ the bar costs ride
def _bar_features(diameter: float, event: str, ballast: str = "kerb_2front") -> dict:
    """Features of the bundled car with a front bar of ``diameter`` (m) over ``event``."""
    vehicle = _set_path(load_vehicle(VEHICLE), ["front", "anti_roll", "diameter"], diameter)
    return ride.event_features(simulation.run(vehicle, load_scenario(SCENARIOS / f"{event}.yaml"), ballast))


def test_stiffer_front_bar_costs_absorption_through_head_toss():
    """18 -> 22 mm front bar (the paper study's x4 range), kerb_2front.  On the cats' eyes the
    roll is above 8 Hz and the bar moves a_v by ~1 % (measured 1.144 -> 1.155 m/s^2); on the
    single-sided waves it rolls the body at 1.74 Hz and the head toss rises by ~23 %
    (measured 0.618 -> 0.758 m/s^2).  The default absorption grade (both events) must fall
    by more than 0.2 points (measured 0.27), the vertical-only grading's (cats' eyes alone,
    no head toss) by less than 0.1 (measured 0.07): the bar is no longer free in ride."""
    default, vertical = ride.load_grading(), ride.load_grading("ride_grading_vertical")
    feats = {d: {e: _bar_features(d, e) for e in ("cats_eyes", "single_sided_waves")} for d in (0.018, 0.022)}
    soft, stiff = feats[0.018], feats[0.022]
    assert stiff["single_sided_waves"]["head_ay_aw"] > 1.15 * soft["single_sided_waves"]["head_ay_aw"]
    assert stiff["cats_eyes"]["seat_av"] == pytest.approx(soft["cats_eyes"]["seat_av"], rel=0.03)
    d = [default.metrics["absorption"].grade(f["cats_eyes"], f) for f in (soft, stiff)]
    v = [vertical.metrics["absorption"].grade(f["cats_eyes"]) for f in (soft, stiff)]
    assert d[0] - d[1] > 0.2
    assert 0.0 < v[0] - v[1] < 0.1
