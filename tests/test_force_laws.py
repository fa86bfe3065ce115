"""The numpy force laws (``rh_exudyn.mechanics.resolve.corner_forces``) are the symbolic laws
that both Exudyn models compile, on random states.

Each model is built, its coordinates and velocities are set to a random state
(``mbs.systemData.SetODE2Coordinates``), and every connector's force is read back
(``GetObjectOutput(..., Force)``, which evaluates the compiled user function); no time
step is taken.  States reach past the jounce bumpers and rebound stops and lift tyres off.
Reference: corner_forces at the same state (ride model) or at a ride state with the same
travel and travel rate (handling model: the suspension law referred to each swing arm by
its lever, ``M = lever F``).  Agreement is to rounding (1e-9 of the force scale).
"""

from __future__ import annotations

import numpy as np
import pytest

import exudyn as exu

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import corner_forces, resolve
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.sim import ride_model as rm

CURRENT = exu.ConfigurationType.Current
N_STATES = 12


def _spring_dampers(mbs) -> list[int]:
    """The CoordinateSpringDamper objects, in creation order."""
    return [i for i in range(mbs.systemData.NumberOfObjects())
            if mbs.GetObject(i)["objectType"] == "ConnectorCoordinateSpringDamper"]


def _forces_at(mbs, objects, q, qd) -> np.ndarray:
    mbs.systemData.SetODE2Coordinates(list(map(float, q)), configuration=CURRENT)
    mbs.systemData.SetODE2Coordinates_t(list(map(float, qd)), configuration=CURRENT)
    return np.array([mbs.GetObjectOutput(o, exu.OutputVariableType.Force, configuration=CURRENT) for o in objects])


@pytest.fixture(scope="module")
def car():
    veh = load_vehicle("compact_hatchback")
    return veh, resolve(veh, "kerb_2front")


def test_ride_model_connectors_are_corner_forces_on_random_states(car):
    _, rv = car
    model = rm._Model(rv, with_sensors=False)
    try:
        objs = _spring_dampers(model.mbs)
        # per corner: suspension, tyre; then the two anti-roll couplings
        assert len(objs) == 10
        rng = np.random.default_rng(20261218)
        scale = np.array([0.03, 0.03, 0.03, 0.06, 0.06, 0.06, 0.06])
        engaged = {"bumper": 0, "rebound": 0, "liftoff": 0}
        for _ in range(N_STATES):
            q = rv.q_static + rng.uniform(-1, 1, 7) * scale
            qd = rng.uniform(-0.8, 0.8, 7)
            zr, vr = rng.uniform(-0.03, 0.03, 4), rng.uniform(-0.8, 0.8, 4)
            for i in range(4):
                model.road_z[i].SetValue(float(zr[i]))
                model.road_v[i].SetValue(float(vr[i]))
            # Exudyn coordinates: body x, y, z, roll, pitch, yaw (x, y, yaw locked), then the wheels
            qe, qde = np.zeros(10), np.zeros(10)
            qe[2:5], qe[6:] = q[:3], q[3:]
            qde[2:5], qde[6:] = qd[:3], qd[3:]
            F = _forces_at(model.mbs, objs, qe, qde)
            f = corner_forces(rv, q, qd, zr, vr)
            susp = f["spring"] + f["damper"] + f["bumper"] + f["rebound"]
            tol = 1e-9 * max(1.0, np.max(np.abs(susp)), np.max(np.abs(f["tyre"])))
            # the connectors' forces are minus the force pushing the body (the wheel) up
            np.testing.assert_allclose(F[0:8:2], -susp, rtol=0, atol=tol)
            np.testing.assert_allclose(F[1:8:2], -f["tyre"], rtol=0, atol=tol)
            np.testing.assert_allclose(F[8:], -f["antiroll"][[0, 2]], rtol=0, atol=tol)
            engaged["bumper"] += int(np.any(f["bumper"] != 0))
            engaged["rebound"] += int(np.any(f["rebound"] != 0))
            engaged["liftoff"] += int(np.any(f["tyre"] == 0))
        assert all(v > 0 for v in engaged.values()), engaged  # every branch of the laws was visited
    finally:
        model.close()


def _ride_state_with_travel(rv, travel, rate):
    """Ride coordinates and velocities (body at rest at zero) whose travel and travel rate
    are ``travel`` and ``rate``: both are affine in the wheel coordinates."""
    def solve(target, fn):
        base = fn(np.zeros(4))
        return (target - base) / (fn(np.ones(4)) - base)

    w = solve(travel, lambda w: rv.travel(np.r_[0.0, 0.0, 0.0, w]))
    q = np.r_[0.0, 0.0, 0.0, w]
    wd = solve(rate, lambda w: rv.travel_rate(q, np.r_[0.0, 0.0, 0.0, w]))
    qd = np.r_[0.0, 0.0, 0.0, wd]
    np.testing.assert_allclose(rv.travel(q), travel, rtol=0, atol=1e-12)
    return q, qd


def test_handling_model_suspension_laws_are_corner_forces_on_random_states(car):
    veh, rv = car
    model = hm._Model(veh, rv, 20.0, hm.HandlingModelOptions())
    try:
        objs = _spring_dampers(model.mbs)
        # per corner: suspension (on the arm angle), steer joint; then the two anti-roll couplings
        assert len(objs) == 10
        lever = np.array([g.lever for g in model.geometry])
        rng = np.random.default_rng(7)
        engaged = {"bumper": 0, "rebound": 0}
        for _ in range(N_STATES):
            travel = rv.static_travel + rng.uniform(-0.11, 0.08, 4)
            rate = rng.uniform(-0.8, 0.8, 4)
            q = np.array(model.q0)
            qd = np.zeros(14)
            qd[0] = 20.0
            q[6:10], qd[6:10] = travel / lever, rate / lever  # arm angle = wheel travel / lever
            F = _forces_at(model.mbs, objs, q, qd)
            qr, qdr = _ride_state_with_travel(rv, travel, rate)
            f = corner_forces(rv, qr, qdr, np.zeros(4), np.zeros(4))
            susp = f["spring"] + f["damper"] + f["bumper"] + f["rebound"]
            tol = 1e-9 * max(1.0, np.max(np.abs(lever * susp)))
            np.testing.assert_allclose(F[0:8:2], lever * susp, rtol=0, atol=tol)
            np.testing.assert_allclose(F[8:], (lever * f["antiroll"])[[0, 2]], rtol=0, atol=tol)
            engaged["bumper"] += int(np.any(f["bumper"] != 0))
            engaged["rebound"] += int(np.any(f["rebound"] != 0))
        assert all(v > 0 for v in engaged.values()), engaged
    finally:
        model.close()
