"""The bundled road events at both ballasts, through ``simulation.run``: they run, give
finite and physically sensible outputs, excite what they are meant to excite, and
seeded random roads are reproducible bit for bit.  Also the static equilibrium."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from conftest import BALLASTS, SCENARIOS, VEHICLE
from rh_exudyn.files import io
from rh_exudyn.sim import ride_model
from rh_exudyn.sim import simulation
from rh_exudyn.sim.ride_model import column_names
from rh_exudyn.mechanics.resolve import resolve

CORNERS = ("FL", "FR", "RL", "RR")

#: event -> simulated time (s); None keeps the file's.  Shortened runs still hold the event:
#: cats' eyes: six studs from 3 m to 28.15 m at 50 km/h, rear axle past the last at 2.2 s;
#: random roads (blocks, ISO 8608) are statistically the same after 3 s;
#: potholes (4 s) and the cross ditch (4.2 s, decay to watch) keep their full length;
#: the measured-road example reaches its speed hump (x = 60 m at 60 km/h) at 3.6 s.
EVENTS = {"belgian_blocks": 3.0, "cats_eyes": 3.0, "potholes": None, "cross_ditch": None, "iso8608_class_c": 3.0,
          "measured_road": 5.0}


@pytest.fixture(scope="module")
def vehicle():
    return io.load_vehicle(VEHICLE)


@pytest.fixture(scope="module")
def resolved(vehicle):
    return {b: resolve(vehicle, b) for b in BALLASTS}


@pytest.fixture(scope="module")
def rides(resolved):
    """``rides(event, ballast)``: the run (computed once per module)."""
    cache = {}

    def get(event: str, ballast: str) -> simulation.RideRun:
        if (event, ballast) not in cache:
            scenario = io.load_scenario(SCENARIOS / f"{event}.yaml")
            cache[event, ballast] = simulation.run(resolved[ballast], scenario, duration=EVENTS[event])
        return cache[event, ballast]

    return get


CASES = [(e, b) for e in EVENTS for b in BALLASTS]


@pytest.mark.parametrize("event, ballast", CASES, ids=[f"{e}-{b}" for e, b in CASES])
def test_event_runs_with_sensible_outputs(rides, event, ballast):
    ride = rides(event, ballast)
    h, rv, sc = ride.history, ride.vehicle, ride.scenario
    assert sc.duration == (EVENTS[event] or io.load_scenario(SCENARIOS / f"{event}.yaml").duration)
    t = h.t
    assert len(t) == round(sc.duration / sc.time_step) + 1   # one row per step, t = 0 included
    assert t[0] == 0.0
    # uniform step; Exudyn accumulates t step by step (rounding measured 5e-13 s over 8000 steps)
    assert np.allclose(np.diff(t), sc.time_step, rtol=0, atol=1e-11)
    assert np.allclose(t, sc.time_step * np.arange(len(t)), rtol=0, atol=1e-11)
    for name in column_names():
        assert np.all(np.isfinite(h[name])), name

    # seat vertical acceleration of a car over proving-ground events: between a smooth
    # road (~0.3 m/s^2) and a harsh impact (a few g); brief: 0.3 .. 30 m/s^2
    peak = np.max(np.abs(h["seat_az"]))
    assert 0.3 < peak < 30.0

    tyre = h.corner("tyre_force")
    liftoff = h.corner("liftoff")
    assert np.all(tyre >= 0.0)                       # a tyre pushes, never pulls
    assert np.array_equal(liftoff == 1, tyre == 0.0)  # lift-off flag <=> zero tyre force
    assert set(np.unique(liftoff)) <= {0, 1}

    # travel stays inside the stops: bump clearance + the bumper's tabulated deflection in
    # compression, rebound clearance + the rebound stop's tabulated deflection in extension
    # (wheel-referred design values from resolve; the curves are extrapolated beyond that)
    # (output travel is measured from this ballast's static position, like bump_clearance)
    travel = h.corner("travel")
    for i, c in enumerate(rv.corners):
        assert travel[:, i].max() < rv.bump_clearance[i] + c.bumper_curve.x[-1], c.name
        assert -travel[:, i].min() < rv.rebound_clearance[i] + c.rebound_curve.x[-1], c.name
    # the event moves the suspension: peak travel away from static of at least 1 mm
    assert np.max(np.abs(travel)) > 1e-3


@pytest.mark.parametrize("event", ["cats_eyes", "potholes", "cross_ditch"])
def test_runs_hold_the_whole_event(rides, event):
    """The (shortened) duration lets the rear axle pass the last feature and settle 0.5 s."""
    ride = rides(event, "kerb_2front")
    p = ride.profile
    bumpy = np.flatnonzero((p.z_left != 0.0) | (p.z_right != 0.0))
    x_last = p.x[bumpy[-1]]
    t_rear_leaves = (x_last - p.x[0] + ride.vehicle.wheelbase) / ride.scenario.speed
    assert t_rear_leaves + 0.5 < ride.scenario.duration


@pytest.mark.parametrize("ballast", BALLASTS)
def test_cats_eyes_roll_the_car_potholes_on_both_tracks_do_not(rides, resolved, ballast):
    roll_static = resolved[ballast].q_static[1]
    cats = rides("cats_eyes", ballast).history
    holes = rides("potholes", ballast)
    # potholes.yaml: tracks: both -> identical left and right profiles
    assert np.array_equal(holes.profile.z_left, holes.profile.z_right)
    # studs on the left track only: roll of the order of milliradians (measured ~3-5 mrad)
    assert np.max(np.abs(cats["body_roll"] - roll_static)) > 1e-3
    assert np.max(np.abs(cats["body_roll_acc"])) > 1.0       # rad/s^2 (measured 3.7 / 9.7)
    # symmetric car on symmetric inputs: roll is rounding noise only (measured 5e-13 rad, 2e-8 rad/s^2)
    assert np.max(np.abs(holes.history["body_roll"] - roll_static)) < 1e-9
    assert np.max(np.abs(holes.history["body_roll_acc"])) < 1e-6
    # and the pothole run does pitch (the reference the roll is small against)
    assert np.max(np.abs(holes.history["body_pitch"] - resolved[ballast].q_static[2])) > 1e-3


@pytest.mark.parametrize("ballast", BALLASTS)
def test_cross_ditch_excites_pitch_that_decays(rides, resolved, ballast):
    ride = rides("cross_ditch", ballast)
    h = ride.history
    pitch_rate = ride.history.extra["qd"][:, 2]
    peak = np.max(np.abs(pitch_rate))
    # 80 mm deep ditch at 40 km/h: pitch of centiradians (measured 0.037-0.041 rad, 0.46-0.48 rad/s)
    assert np.max(np.abs(h["body_pitch"] - resolved[ballast].q_static[2])) > 0.01
    assert peak > 0.1
    # damped body modes (1.1-1.7 Hz, test_cli_ride): in the last second, ~2.5 s after the rear axle
    # left the ditch, the pitch rate is below 5 % of its peak (measured < 0.04 %)
    last = h.t > h.t[-1] - 1.0
    assert np.max(np.abs(pitch_rate[last])) < 0.05 * peak
    # and the car is back at its static attitude to within 1 mrad (measured 1e-5 rad)
    assert np.max(np.abs(h["body_pitch"][last] - resolved[ballast].q_static[2])) < 1e-3


@pytest.mark.parametrize("event", ["belgian_blocks", "iso8608_class_c", "potholes"])
def test_seeded_random_road_is_reproducible_bit_for_bit(vehicle, event):
    scenario = io.load_scenario(SCENARIOS / f"{event}.yaml")
    first = simulation.run(vehicle, scenario, "kerb_2front", duration=0.5)
    again = simulation.run(io.load_vehicle(VEHICLE), io.load_scenario(SCENARIOS / f"{event}.yaml"),
                           "kerb_2front", duration=0.5)
    assert first.profile == again.profile                    # RoadProfile equality: exact arrays
    for name in column_names():
        assert np.array_equal(first.history[name], again.history[name]), name
    # the seed matters: another seed gives another road
    other = simulation.build_profile(replace(scenario, road_params={**scenario.road_params,
                                                                     "seed": scenario.seed + 1}))
    assert not other == first.profile


@pytest.mark.parametrize("ballast", BALLASTS)
def test_static_equilibrium_on_a_flat_road(resolved, ballast):
    rv = resolved[ballast]
    steps = 1000  # 1 s at 1 ms
    zeros = np.zeros((steps + 1, 4))
    h = ride_model.simulate(rv, zeros, zeros, 1e-3, "flat")
    # contract: body accelerations below 1e-3 m/s^2 (rad/s^2) and the body does not move
    assert np.max(np.abs(h["seat_az"])) < 1e-3
    assert np.max(np.abs(h.extra["heave_acc"])) < 1e-3
    assert np.max(np.abs(h["body_roll_acc"])) < 1e-3
    assert np.max(np.abs(h["body_pitch_acc"])) < 1e-3
    assert np.max(np.abs(h["body_z"] - rv.q_static[0])) < 1e-6       # m
    assert np.max(np.abs(h["body_roll"] - rv.q_static[1])) < 1e-6    # rad
    # pitch and wheels too: resolve's equilibrium uses the exact Rxyz kinematics of the Exudyn body
    # (small-angle kinematics put the two x pitch^3 / 6 = 1.7e-6 m apart at GVM)
    assert np.max(np.abs(h["body_pitch"] - rv.q_static[2])) < 1e-6   # rad
    assert np.max(np.abs(h.extra["q"][:, 3:] - rv.q_static[3:])) < 1e-6  # m
    assert not h.corner("liftoff").any()
    # static tyre loads carry the whole car (mass from the file: sprung + ballast + 4 unsprung)
    assert rv.static_tyre_load.sum() == pytest.approx(rv.total_mass * rv.gravity, rel=1e-6)
    assert h.corner("tyre_force")[0] == pytest.approx(rv.static_tyre_load, rel=1e-6)


def test_gvm_sags_into_the_bump_clearance(resolved):
    kerb, gvm = resolved["kerb_2front"], resolved["gvm"]
    # 410 kg of payload (gvm) against 150 kg (kerb_2front): more static travel at every corner
    assert np.all(gvm.static_travel > kerb.static_travel)
    assert np.all(gvm.bump_clearance < kerb.bump_clearance)
    assert np.all(gvm.bump_clearance > 0)  # the bumpers are still clear at rest
