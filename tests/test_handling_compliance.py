"""The Exudyn handling model with one compliance at a time against the analytic
understeer-budget term it should produce (metrics.handling.understeer_budget, derived in
docs/handling.md).

Each case simulates the ISO 4138 slow ramp twice, with the compliance off and on, all
else equal, on the limiting car of tests/test_handling_sim.py (linear tyres, constant
cornering stiffness, stiff tyres, every other compliance off), and compares the change of
the simulated understeer gradient with the budget's term for the same car.  The budget is
an independent steady-state derivation (force and yaw balance, compliance laws), the
model a 14-coordinate multibody tree; tolerances are stated per case with the agreement
measured with exudyn 1.13.6.
"""

from __future__ import annotations

import dataclasses as dc
from functools import lru_cache

import pytest

from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.files.spec import Table2D
from rh_exudyn.metrics import handling as hd
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.units import DEG, G

from test_handling_sim import limiting_vehicle

DT = 0.02


def _front(veh, **kw):
    return dc.replace(veh, front=dc.replace(veh.front, compliance=dc.replace(veh.front.compliance, **kw)))


def _tyres(veh, aligning=None, camber=None):
    """Both axles' tyres with a constant aligning stiffness (N m/rad) and/or a camber stiffness (N/rad)."""
    out = {}
    for ax in (veh.front, veh.rear):
        t = ax.tyre
        if aligning is not None:
            t = dc.replace(t, aligning_stiffness=Table2D(t.aligning_stiffness.x, t.aligning_stiffness.y, tuple(
                tuple(aligning for _ in row) for row in t.aligning_stiffness.values)))
        if camber is not None:
            t = dc.replace(t, camber_stiffness=camber)
        out[ax.name] = dc.replace(ax, tyre=t)
    return dc.replace(veh, front=out["front"], rear=out["rear"])


def _column(veh, compliance):
    return dc.replace(veh, steering=dc.replace(veh.steering, column_compliance=compliance))


@lru_cache(maxsize=None)
def _base():
    return limiting_vehicle(tyre_scale=100.0)


def _understeer(veh, camber_thrust=True) -> float:
    """Simulated understeer gradient (rad per m/s^2) of the slow ramp."""
    rv = resolve(veh, "kerb_2front")
    test = vt.RampTest(rate=8 * DEG, duration=6.0)
    h = hm.simulate_handling(veh, rv, vt.ramp_input(test, DT), veh.test_conditions.speed,
                             solver=hm.HandlingSolver(time_step=DT),
                             options=hm.HandlingModelOptions(camber_thrust=camber_thrust))
    return vt.steady_state_metrics(h, veh.steering.ratio, veh.wheelbase).understeer_gradient


def _term(veh, name: str) -> float:
    """The budget's term (rad per m/s^2) for ``veh``."""
    return hd.handling_metrics(veh, "kerb_2front").understeer_budget_deg_per_g[name] * DEG / G


def test_the_limiting_car_has_no_compliance_term():
    # the reference cases below start from zero: every compliance term of the base car is 0
    for name in ("roll_steer", "lateral_force_steer", "steering_compliance", "roll_camber"):
        assert abs(_term(_base(), name)) < 1e-12 * abs(_term(_base(), "tyre_cornering"))


def test_roll_steer_alone_adds_the_budgets_roll_steer_term():
    off = _base()
    on = _front(off, roll_steer=0.2)  # 0.2 rad of front steer out of the turn per rad of roll
    term = _term(on, "roll_steer")
    assert term > 0.1 * _term(off, "tyre_cornering")  # a sizeable effect, not noise
    # measured: 1.908e-3 simulated against 1.950e-3 (2.2 %; the budget takes eq. 4's roll
    # gradient, the model its own roll)
    assert _understeer(on) - _understeer(off) == pytest.approx(term, rel=0.05)


@pytest.mark.slow
def test_roll_camber_alone_adds_the_budgets_roll_camber_term():
    off = _tyres(_base(), camber=50.0 / DEG)  # camber thrust 50 N/deg per tyre, no roll camber
    on = _front(off, roll_camber=0.6)
    term = _term(on, "roll_camber") - _term(off, "roll_camber")
    # measured: 4.796e-4 simulated against 4.777e-4 (0.4 %)
    assert _understeer(on) - _understeer(off) == pytest.approx(term, rel=0.03)


@pytest.mark.slow
def test_camber_thrust_alone_adds_the_budgets_roll_camber_term():
    car = _front(_tyres(_base(), camber=50.0 / DEG), roll_camber=0.6)
    term = _term(car, "roll_camber")  # the camber thrust lost to roll camber
    # measured: 4.764e-4 simulated (camber thrust on minus off) against 4.785e-4 (0.4 %)
    assert _understeer(car, camber_thrust=True) - _understeer(car, camber_thrust=False) == pytest.approx(
        term, rel=0.03)


@pytest.mark.slow
def test_lateral_force_steer_alone_adds_the_budgets_term():
    # the steer joint needs a compliance to carry the mechanical trail of lateral-force
    # steer (trail = lambda / (tau + kappa)): the column's, with an aligning stiffness
    off = _column(_tyres(_base(), aligning=30.0 / DEG), 0.003 * DEG)  # 0.003 deg/N m
    on = _front(off, lateral_force_steer=0.12 * DEG / 1000.0)  # 0.12 deg/kN
    term = _term(on, "lateral_force_steer")
    # measured: 1.395e-3 simulated against 1.433e-3 (2.7 %)
    assert _understeer(on) - _understeer(off) == pytest.approx(term, rel=0.05)


@pytest.mark.slow
def test_aligning_torque_steer_alone_adds_the_budgets_steering_compliance_term():
    off = _tyres(_base(), aligning=30.0 / DEG)
    on = _front(off, aligning_torque_steer=0.005 * DEG)  # 0.005 deg/N m
    term = _term(on, "steering_compliance")
    # measured: 2.776e-3 simulated against 2.986e-3 (7 %; the aligning moment's own term
    # differs more, 5.9e-4 simulated against 4.9e-4, and shifts the slip angles it acts on)
    assert _understeer(on) - _understeer(off) == pytest.approx(term, rel=0.10)
