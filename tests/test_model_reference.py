"""Time histories of the Exudyn 7-DOF model against the independent reference model.

``reference_model`` integrates the same force laws, written separately from the
ResolvedVehicle's parameters, with small-angle kinematics and a fine fixed-step RK4
(4 sub-steps per road sample).  Exudyn integrates with generalized-alpha at the road
sample step and exact rigid-body kinematics.

Measured while writing these tests (exudyn 1.13.6) - the basis of the tolerances:

* smooth random road (sum of sines 0.5-15 Hz, 4 mm RMS per track, 20 m/s, 1 ms): normalised
  RMS error <= 6.4e-4 for every output at kerb_2front; at gvm up to 3.4e-3 (pitch) and
  1.9e-3 (travel), almost all of it physics, not integration: the gvm car sits at
  -0.021 rad static pitch, where exact and small-angle kinematics differ by
  pitch_static^2 (its eigenfrequencies shift by 6.4e-4, the pitch response near
  resonance by a few 1e-3); halving Exudyn's step changes the error by < 2 %.
  Tolerance 1 % of the quantity's dynamic RMS.  Mutations given to Exudyn only
  (measured at kerb_2front): every preload +0.1 % -> 6.9 % travel, 5.8 % body-z error;
  no anti-roll -> 12-28 %; tyre damping doubled -> 2.5 % seat error; a sign error ~200 %.
* pothole (90 mm deep, 0.5 m long, quintic edges of 0.15 m, both tracks, 40 km/h, 0.5 ms):
  peak bumper force error 1.5 % (kerb_2front front, only 6 mm into the bumper), 0.1 %
  (gvm), lift-off durations equal to the sample, seat RMS error 4e-4; EXUDYN_NOTES
  quote 2 % max error for impacts at 0.5 ms.  Tolerances: peak bumper force 3 %, lift-off
  duration 1 ms (2 samples), seat RMS 0.5 %, whole seat history 2 % normalised RMS.
* deep hole under one track (120 mm, 1 m, 30 km/h): rebound stop, hard bumper hits, 2 deg
  roll; see its test.

The reference is converged far below these tolerances: 4 vs 8 RK4 sub-steps change its
seat acceleration by 4e-5 (normalised RMS) and its peak stop forces by < 0.05 %.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rh_exudyn.sim import ride_model
from rh_exudyn.sim import road
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve

import reference_model as ref

VEHICLE_FILE = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"
BALLASTS = ["kerb_2front", "gvm"]
OFFSET = np.array([1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0])  # a uniform vertical shift of the car


@lru_cache(maxsize=None)
def rv_of(ballast: str):
    return resolve(load_vehicle(VEHICLE_FILE), ballast)


def nrms(actual, expected, baseline=0.0) -> float:
    """RMS of (actual - expected) over the RMS of (expected - baseline)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    return float(np.sqrt(np.mean((actual - expected) ** 2)) / np.sqrt(np.mean((expected - baseline) ** 2)))


# ------------------------------------------------------------------ runs (cached)
RANDOM = dict(dt=1e-3, duration=3.0, speed=20.0, rms=0.004)
POTHOLE = dict(dt=5e-4, duration=1.5, speed=40.0 / 3.6, depth=0.09, length=0.5, edge=0.15)


@lru_cache(maxsize=None)
def random_runs(ballast: str):
    rv = rv_of(ballast)
    p = RANDOM
    t = np.arange(int(round(p["duration"] / p["dt"])) + 1) * p["dt"]
    z, zd = ref.sum_of_sines_road(t, p["speed"], rv.wheelbase, seed=1, rms=p["rms"])
    return rv, ride_model.simulate(rv, z, zd, p["dt"]), ref.simulate(rv, z, zd, p["dt"], substeps=4)


@lru_cache(maxsize=None)
def pothole_runs(ballast: str):
    rv = rv_of(ballast)
    p = POTHOLE
    t = np.arange(int(round(p["duration"] / p["dt"])) + 1) * p["dt"]
    z, zd = ref.pothole_road(t, p["speed"], rv.wheelbase, depth=p["depth"], length=p["length"], edge=p["edge"])
    return rv, ride_model.simulate(rv, z, zd, p["dt"]), ref.simulate(rv, z, zd, p["dt"], substeps=4)


# ------------------------------------------------------------------ (a) random road
# (exudyn column, reference key, corner index or None, baseline): baseline "static" means
# the quantity's static value (deviation RMS), 0 for accelerations and antiroll forces.
BODY = [("seat_az", "seat_az", None), ("body_z", "q", 0), ("body_roll", "q", 1), ("body_pitch", "q", 2),
        ("body_roll_acc", "qdd", 1), ("body_pitch_acc", "qdd", 2)]
CORNER = [("travel", "travel"), ("spring_force", "spring"), ("damper_force", "damper"),
          ("antiroll_force", "antiroll"), ("tyre_force", "tyre")]


@pytest.mark.parametrize("ballast", BALLASTS)
def test_random_road_matches_reference(ballast):
    rv, th, rf = random_runs(ballast)
    # the run must stay in the range the comparison is meant for: no stop, no lift-off
    for name, key in (("bumper_force", "bumper"), ("rebound_force", "rebound")):
        assert not np.any(th.corner(name)) and not np.any(rf[key])
    assert not np.any(th.corner("liftoff")) and not np.any(rf["liftoff"])
    errors = {}
    for col, key, j in BODY:
        exp = rf[key] if j is None else rf[key][:, j]
        base = rv.q_static[j] if key == "q" else 0.0
        errors[col] = nrms(th[col], exp, base)
    for col, key in CORNER:
        for i, c in enumerate(("FL", "FR", "RL", "RR")):
            # output travel is from the static position; the reference's from the design position
            shift = rv.static_travel[i] if col == "travel" else 0.0
            errors[f"{col}_{c}"] = nrms(th[f"{col}_{c}"] + shift, rf[key][:, i], rf[key][0, i])
    print(f"\nrandom road {ballast}: " + ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))
    # 1 % of the dynamic RMS (module docstring): measured <= 6.4e-4 (kerb_2front), <= 3.4e-3 (gvm)
    assert_allclose(np.array(list(errors.values())), 0.0, rtol=0.0, atol=0.01, err_msg=str(errors))


@pytest.mark.parametrize("ballast", BALLASTS)
def test_reference_starts_and_stays_in_equilibrium(ballast):
    """Both models start at rest in rv.q_static.  resolve solves the equilibrium with the
    exact (Rxyz) kinematics Exudyn simulates; the reference's small-angle laws leave only
    the second-order angle terms there: with static pitch <= 0.021 rad the moment arms
    change by x (1 - cos theta) ~ 3e-4 m, bounded by sum |F_i x_i| (1 - cos theta)
    ~ 4 * 4e3 N * 1.4 m * 2.2e-4 ~ 5 N m (measured 0.15 N m at GVM, 1e-5 of m g L)."""
    rv, th, rf = random_runs(ballast)
    res = ref.ReferenceModel(rv).generalized_forces(rv.q_static, np.zeros(7), np.zeros(4), np.zeros(4))
    assert_allclose(res, 0.0, rtol=0.0, atol=1.0)
    assert_allclose(th.extra["q"][0], rv.q_static, rtol=0.0, atol=1e-12)  # initial state, exact
    assert_allclose(rf["q"][0], rv.q_static, rtol=0.0, atol=0.0)


# ------------------------------------------------------------------ (b) pothole
@pytest.mark.parametrize("ballast", BALLASTS)
def test_pothole_matches_reference(ballast):
    rv, th, rf = pothole_runs(ballast)
    dt = POTHOLE["dt"]
    bump_exu, bump_ref = th.corner("bumper_force"), rf["bumper"]
    lift_exu, lift_ref = th.corner("liftoff").astype(bool), rf["liftoff"]
    # the event must do what it is for: every tyre lifts off and the front bumpers engage
    # in both models (kerb_2front: the rear keeps 71 mm of its 89 mm clearance)
    assert np.all(lift_exu.any(axis=0)) and np.all(lift_ref.any(axis=0))
    assert np.all(bump_exu[:, :2].max(axis=0) > 100.0) and np.all(bump_ref[:, :2].max(axis=0) > 100.0)
    engaged = bump_ref.max(axis=0) > 0.0
    assert np.array_equal(engaged, bump_exu.max(axis=0) > 0.0)
    print(f"\npothole {ballast}: peak bumper exu {bump_exu.max(0).round(1)} ref {bump_ref.max(0).round(1)} N; "
          f"lift-off exu {lift_exu.sum(0) * dt} ref {lift_ref.sum(0) * dt} s; "
          f"seat RMS exu {np.sqrt(np.mean(th['seat_az'] ** 2)):.4f} ref {np.sqrt(np.mean(rf['seat_az'] ** 2)):.4f}; "
          f"seat nRMS error {nrms(th['seat_az'], rf['seat_az']):.1e}")
    # peak bumper force: 3 % (measured 1.5 % kerb_2front front, 0.1 % gvm; notes: 2 % at 0.5 ms)
    assert_allclose(bump_exu.max(axis=0)[engaged], bump_ref.max(axis=0)[engaged], rtol=0.03)
    # lift-off duration per corner: 1 ms = 2 samples (measured: equal)
    assert_allclose(lift_exu.sum(axis=0) * dt, lift_ref.sum(axis=0) * dt, rtol=0.0, atol=1e-3 + 1e-12)
    # seat acceleration RMS: 0.5 % (measured 4e-4; notes: < 0.2 % at 1 ms)
    assert_allclose(np.sqrt(np.mean(th["seat_az"] ** 2)), np.sqrt(np.mean(rf["seat_az"] ** 2)), rtol=5e-3)
    # whole seat and tyre-force histories: 2 % normalised RMS error (measured <= 3e-3)
    assert nrms(th["seat_az"], rf["seat_az"]) < 0.02
    for i in range(4):
        assert nrms(th.corner("tyre_force")[:, i], rf["tyre"][:, i], rf["tyre"][0, i]) < 0.02


@pytest.mark.parametrize("ballast", BALLASTS)
def test_road_timing_has_no_offset(ballast):
    """The road is fed at the step's end time: Exudyn's seat acceleration must match the
    reference best at zero time shift.  Measured (kerb_2front): 3e-3 at 0, 4e-2 at +-1
    sample, 8e-2 at +-2; a one-sample offset in the road lookup would move the minimum."""
    _, th, rf = pothole_runs(ballast)
    a, b = th["seat_az"], rf["seat_az"]
    err = {s: nrms(a[2 + s:len(a) - 2 + s], b[2:-2]) for s in (-1, 0, 1)}
    assert err[0] < 0.5 * min(err[-1], err[1]), err


@pytest.mark.parametrize("ballast", BALLASTS)
def test_equal_tracks_give_zero_roll(ballast):
    """Both tracks see the same pothole and the car is symmetric (CG on the centre line,
    J_xy = J_yz = 0): roll stays zero.  1e-9 rad (brief); measured 7e-13 rad in Exudyn."""
    rv, th, rf = pothole_runs(ballast)
    assert rv.cg[1] == 0.0 and rv.inertia_tensor[0, 1] == 0.0 and rv.inertia_tensor[1, 2] == 0.0
    assert_allclose(th["body_roll"], 0.0, rtol=0.0, atol=1e-9)
    assert_allclose(rf["q"][:, 1], 0.0, rtol=0.0, atol=1e-9)
    # left and right corners identical (rounding of the symmetric laws)
    assert_allclose(th.corner("travel")[:, 0], th.corner("travel")[:, 1], rtol=0.0, atol=1e-9)


DEEP = dict(dt=5e-4, duration=1.2, speed=30.0 / 3.6, depth=0.12, length=1.0, edge=0.15, start=2.0)


@lru_cache(maxsize=None)
def deep_hole_runs(ballast: str):
    """A 120 mm deep, 1 m long hole under the left track only, 30 km/h."""
    rv = rv_of(ballast)
    p = DEEP
    t = np.arange(int(round(p["duration"] / p["dt"])) + 1) * p["dt"]
    z, zd = ref.pothole_road(t, p["speed"], rv.wheelbase, depth=p["depth"], length=p["length"], edge=p["edge"],
                             start=p["start"], tracks=(True, False))
    return rv, ride_model.simulate(rv, z, zd, p["dt"]), ref.simulate(rv, z, zd, p["dt"], substeps=4)


@pytest.mark.parametrize("ballast", BALLASTS)
def test_deep_single_track_hole_engages_rebound_stop(ballast):
    """The left wheels drop into a deep hole: the front-left rebound stop engages, the
    bumpers are hit hard (20-35 kN) and the body rolls ~2 deg - the nonlinear laws and
    the roll dynamics at large amplitude.  Measured: peak rebound force 0.2 % (kerb_2front,
    -1930 N) / 0.7 % (gvm, -207 N), peak bumper forces <= 0.4 %, normalised RMS errors of
    seat, roll, pitch, travel and tyre force <= 7.5e-3 (gvm FR travel); the reference is
    converged to 4e-5 (seat, 4 vs 8 RK4 sub-steps).  Tolerances: peaks 3 %, histories 2 %."""
    rv, th, rf = deep_hole_runs(ballast)
    dt = DEEP["dt"]
    reb_exu, reb_ref = -th.corner("rebound_force")[:, 0], -rf["rebound"][:, 0]
    assert reb_exu.max() > 100.0 and reb_ref.max() > 100.0  # engaged in both
    assert_allclose(reb_exu.max(), reb_ref.max(), rtol=0.03)
    engaged = rf["bumper"].max(axis=0) > 0.0
    assert np.array_equal(engaged, th.corner("bumper_force").max(axis=0) > 0.0)
    assert_allclose(th.corner("bumper_force").max(axis=0)[engaged], rf["bumper"].max(axis=0)[engaged], rtol=0.03)
    assert_allclose(th.corner("liftoff").sum(axis=0) * dt, rf["liftoff"].sum(axis=0) * dt, rtol=0.0, atol=1e-3 + 1e-12)
    errors = {"seat_az": nrms(th["seat_az"], rf["seat_az"]),
              "body_roll": nrms(th["body_roll"], rf["q"][:, 1], rv.q_static[1]),
              "body_pitch": nrms(th["body_pitch"], rf["q"][:, 2], rv.q_static[2])}
    for i, c in enumerate(("FL", "FR", "RL", "RR")):
        errors[f"travel_{c}"] = nrms(th.corner("travel")[:, i] + rv.static_travel[i], rf["travel"][:, i],
                                     rf["travel"][0, i])  # output travel is from the static position
        errors[f"tyre_force_{c}"] = nrms(th.corner("tyre_force")[:, i], rf["tyre"][:, i], rf["tyre"][0, i])
    print(f"\ndeep hole {ballast}: peak rebound exu {reb_exu.max():.1f} ref {reb_ref.max():.1f} N; "
          + ", ".join(f"{k} {v:.1e}" for k, v in errors.items()))
    assert_allclose(np.array(list(errors.values())), 0.0, rtol=0.0, atol=0.02, err_msg=str(errors))


# ------------------------------------------------------------------ limiting cases
@pytest.mark.parametrize("ballast", BALLASTS)
def test_flat_road_stays_static(ballast):
    """On a flat road the car stays at rv.q_static.  Exudyn's exact kinematics differ
    from resolve's small-angle equilibrium by x (theta - sin theta) ~ 2e-6 m at gvm,
    so it moves by that much (measured 1.7e-6 rad pitch at gvm, 3e-9 at kerb_2front);
    tolerance 1e-5 m / rad."""
    rv = rv_of(ballast)
    n = 500
    th = ride_model.simulate(rv, np.zeros((n + 1, 4)), np.zeros((n + 1, 4)), 1e-3)
    assert_allclose(th.extra["q"], np.broadcast_to(rv.q_static, (n + 1, 7)), rtol=0.0, atol=1e-5)


@pytest.mark.parametrize("ballast", BALLASTS)
def test_slow_road_ramp_shifts_the_car(ballast):
    """A 20 mm rise of all four contact patches, ramped smoothly over 1 s and held for
    2 s, lifts body and wheels by 20 mm with roll, pitch and every link force unchanged
    (a uniform vertical shift is an exact symmetry of the model).  Measured residual
    after settling: 1.7e-6 m (kerb_2front), 1.4e-5 (gvm; includes the 2e-6 kinematic
    drift above); forces within 0.04 N.  Tolerances 5e-5 m (0.25 % of the rise), 1 N."""
    rv = rv_of(ballast)
    dt, rise = 1e-3, 0.02
    t = np.arange(3001) * dt
    s, ds = ref.smooth_step(t / 1.0)
    th = ride_model.simulate(rv, rise * s[:, None] * np.ones(4), rise * ds[:, None] * np.ones(4), dt)
    last = slice(-500, None)  # the last 0.5 s
    assert_allclose(th.extra["q"][last], np.broadcast_to(rv.q_static + rise * OFFSET, (500, 7)), rtol=0.0, atol=5e-5)
    for col in ("spring_force", "tyre_force", "antiroll_force", "travel"):
        atol = 1.0 if col != "travel" else 5e-5
        assert_allclose(th.corner(col)[last], np.broadcast_to(th.corner(col)[0], (500, 4)), rtol=0.0, atol=atol)


@pytest.mark.parametrize("ballast", BALLASTS)
def test_constant_road_offset_from_start(ballast):
    """A road raised by 20 mm from t = 0: ride_model.simulate starts in the equilibrium on
    that road, which is rv.q_static shifted by 20 mm; the car then stays there (same
    1e-5 kinematic allowance as on the flat road)."""
    rv = rv_of(ballast)
    n, rise = 500, 0.02
    th = ride_model.simulate(rv, np.full((n + 1, 4), rise), np.zeros((n + 1, 4)), 1e-3)
    assert_allclose(th.extra["q"], np.broadcast_to(rv.q_static + rise * OFFSET, (n + 1, 7)), rtol=0.0, atol=1e-5)


def test_rear_input_is_front_delayed_and_response_is_causal():
    """road.corner_inputs feeds the rear wheels the front's road L/V later (exact when
    both axles use the same profile); with the rear inputs removed, the model's history is
    identical until the rear input begins (nothing anticipates the road), after which the
    rear tyre force departs at once.  Rear *travel* is not delayed in the same way - the
    body's pitch and heave move the rear wheels before the rear road does - so it is the
    input and the causality that are asserted."""
    rv = rv_of("kerb_2front")
    dt = 1e-3
    delay_steps = 200
    speed = rv.wheelbase / (delay_steps * dt)  # L/V = 0.2 s exactly
    prof = road.cross_ditch(depth=0.03, ditch_length=1.0, lead_in=1.0, run_out=5.0)
    t = np.arange(801) * dt
    z, zd = road.corner_inputs(prof, speed=speed, wheelbase=rv.wheelbase, t=t, enveloping="none")
    # rear = front delayed by L/V (positions rounded ~1e-15 m: 1e-12 m)
    assert_allclose(z[delay_steps:, 2:4], z[:-delay_steps, 0:2], rtol=0.0, atol=1e-12)
    assert_allclose(z[:delay_steps, 2:4], 0.0, rtol=0.0, atol=1e-12)
    k_rear = int(np.argmax(np.any(np.abs(z[:, 2:4]) > 0.0, axis=1)))  # first sample the rear road moves
    assert k_rear > delay_steps - 2
    full = ride_model.simulate(rv, z, zd, dt)
    z0, zd0 = z.copy(), zd.copy()
    z0[:, 2:4] = 0.0
    zd0[:, 2:4] = 0.0
    front_only = ride_model.simulate(rv, z0, zd0, dt)
    # before the rear input: bit-identical computations (0 difference; 1e-12 allowed)
    assert_allclose(full.extra["q"][:k_rear], front_only.extra["q"][:k_rear], rtol=0.0, atol=1e-12)
    # the rear input makes itself felt at once: the 1-cos ditch drops 4 mm in its first
    # 10 ms at 12.1 m/s (k_t = 190 N/mm); measured rear tyre-force difference 3 N at the
    # first sample, 727 N 9 ms later; asserted > 300 N within 10 ms
    d = np.abs(full.corner("tyre_force")[:, 2] - front_only.corner("tyre_force")[:, 2])
    assert d[k_rear:k_rear + 10].max() > 300.0


def test_gvm_uses_more_bump_clearance():
    """Bump clearance is defined at the kerb design position, so the heavier ballast
    sits lower on its springs: larger static travel, less clearance, at every corner."""
    kerb, gvm = rv_of("kerb_2front"), rv_of("gvm")
    assert np.all(gvm.static_travel > kerb.static_travel)
    assert np.all(gvm.bump_clearance < kerb.bump_clearance)
    # and the same from the reference model's own (small-angle) travel formula; resolve is
    # exact in the angles, the difference is second order (< 1e-5 m at 0.021 rad of pitch)
    for rv in (kerb, gvm):
        assert_allclose(ref.ReferenceModel(rv).travel(rv.q_static), rv.static_travel, rtol=0.0, atol=1e-5)
