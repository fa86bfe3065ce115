"""Tests of rh_exudyn.metrics.handling (analytic handling metrics) and ``rh-exudyn handling``.

References: closed forms written out by hand in each test from the fixture's numbers;
the linear steady-state equations solved by ``numpy.linalg.solve``; the state-space
bicycle model evaluated by ``scipy.signal``; ``scipy.integrate.quad`` for the damper
linearisation.  Each assertion states its tolerance and why.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize, signal

from rh_exudyn.metrics import handling as hd
from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.files.spec import (
    Axle,
    AxleCompliance,
    Ballast,
    Curve,
    Damper,
    PointMass,
    Spring,
    Steering,
    Stop,
    Table1D,
    Table2D,
    TwistBeam,
    Tyre,
    Vehicle,
)
from rh_exudyn.units import DEG, G

BUNDLED = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"

JSON_KEYS = {
    "roll_gradient_deg_per_g", "roll_gradient_gravity_deg_per_g", "understeer_gradient_deg_per_g",
    "understeer_budget", "steering_sensitivity_g_per_100deg",
    "steering_sensitivity_constant_speed_g_per_100deg", "lateral_accel_bandwidth_hz",
    "null_gain_frequency_hz", "roll_peak_ratio", "sprung_mass", "total_mass", "roll_axis_height_at_cg",
    "roll_arm", "roll_stiffness_front", "roll_stiffness_rear", "roll_damping",
    "roll_inertia_about_roll_axis", "yaw_inertia", "cg_to_front_axle", "wheelbase",
    "cornering_stiffness_front", "cornering_stiffness_rear", "steering_ratio", "test_speed",
    "roll_gradient_model", "frequency_response_model", "variants",
    # ISO 7401 transient metrics, the model they come from, reasons for NaN, warnings
    "yaw_rate_response_time_s", "yaw_rate_peak_response_time_s", "yaw_rate_overshoot_percent",
    "lateral_accel_response_time_s", "yaw_rate_gain_1hz", "yaw_rate_phase_1hz_deg", "lateral_accel_phase_1hz_deg",
    "yaw_rate_bandwidth_hz", "transient_model", "notes", "warnings",
}


# ------------------------------------------------------------------ hand-built vehicle
def _linear(c):
    return Curve((0.0, 1.0), (0.0, c))


def _table(value, loads=(1000.0, 7000.0)):
    """Table over pressure (1, 3 bar) and load, constant ``value`` or a callable of load."""
    row = tuple(float(value(f)) if callable(value) else float(value) for f in loads)
    return Table2D((1e5, 3e5), tuple(loads), (row, row))


def _axle(name, *, track, rch, unsprung, k_spring, ir, c_damper, k_twist, corner, align=0.0,
          camber=0.0, compliance=AxleCompliance(), loads=(1000.0, 7000.0), free_radius=0.30):
    stop = Stop(clearance=0.3, installation_ratio=1.0, curve=_linear(1e5))
    tyre = Tyre(pressure=2e5, radial_stiffness=Table1D((1e5, 3e5), (2e5, 2e5)),
                cornering_stiffness=_table(corner, loads), aligning_stiffness=_table(align, loads),
                damping=0.0, contact_length=0.1, free_radius=free_radius, camber_stiffness=camber)
    return Axle(name=name, track=track, roll_centre_height=rch, unsprung_mass=unsprung,
                spring=Spring(k_spring, ir),
                damper=Damper(_linear(c_damper), _linear(c_damper), installation_ratio=ir),
                bumper=stop, rebound_stop=stop, anti_roll=TwistBeam(k_twist), tyre=tyre,
                compliance=compliance)


def hand_vehicle(front=None, rear=None, column=0.0):
    """A simple car: SI numbers chosen for hand arithmetic; no compliance, constant
    cornering stiffness over load (no load sensitivity), no aligning or camber stiffness."""
    f = dict(track=1.5, rch=0.05, unsprung=40.0, k_spring=25000.0, ir=1.0, c_damper=3000.0,
             k_twist=10000.0, corner=60000.0)
    r = dict(track=1.45, rch=0.20, unsprung=35.0, k_spring=22000.0, ir=1.0, c_damper=2500.0,
             k_twist=5000.0, corner=55000.0)
    f.update(front or {})
    r.update(rear or {})
    ballasts = {
        # a mass at the kerb CG: mass changes, CG and inertia do not (a ballast with no
        # masses leaves the car exactly at its design position)
        "empty": Ballast("empty", (PointMass("occupant", 100.0, -1.0, 0.0, 0.5),)),
        "loaded": Ballast("loaded", (PointMass("load", 200.0, -2.0, 0.0, 0.6),)),
    }
    return Vehicle(name="hand", sprung_mass=1000.0, cg=(-1.0, 0.0, 0.5), inertia=(400.0, 1500.0, 1600.0),
                   wheelbase=2.5, front=_axle("front", **f), rear=_axle("rear", **r), seat=(-1.0, 0.3, 0.5),
                   ballasts=ballasts, steering=Steering(ratio=16.0, column_compliance=column))


@pytest.fixture(scope="module")
def bundled():
    """The bundled car with the paper's eq. (4) and eq. (9) as re-derived (the closed forms
    these tests recompute); the default forms are tested separately."""
    vehicle = load_vehicle(BUNDLED)
    return vehicle, {b: hd.handling_metrics(vehicle, b, roll_gradient_model="paper", frequency_response_model="derived")
                     for b in ("kerb_2front", "gvm")}


# --------------------------------------------------------------- resolved inputs, eq. 4
def test_roll_inputs_and_gradient_closed_form():
    v = hand_vehicle()
    m = hd.handling_metrics(v, "empty", roll_gradient_model="paper")
    inp = m.inputs
    # hand arithmetic: K_axle = (k_wheel + 2 K_tb / t^2) t^2 / 2 = k_wheel t^2/2 + K_tb
    kf = 25000.0 * 1.5**2 / 2 + 10000.0
    kr = 22000.0 * 1.45**2 / 2 + 5000.0
    h_axis = 0.05 + (0.20 - 0.05) * 1.0 / 2.5
    h_r = 0.5 - h_axis
    # rtol 1e-12: the same arithmetic in another order (round-off only)
    np.testing.assert_allclose([inp.roll_stiffness_front, inp.roll_stiffness_rear], [kf, kr], rtol=1e-12)
    np.testing.assert_allclose([inp.roll_axis_height_at_cg, inp.roll_arm], [h_axis, h_r], rtol=1e-12)
    np.testing.assert_allclose(m.roll_gradient_deg_per_g, 1100.0 * G * h_r / (kf + kr) / DEG, rtol=1e-12)
    np.testing.assert_allclose(m.roll_gradient_gravity_deg_per_g,
                               1100.0 * G * h_r / (kf + kr - 1100.0 * G * h_r) / DEG, rtol=1e-12)
    # the compliant form with rigid tyres and no axle moments is the gravity form
    rigid = hd.roll_gradient_compliant(1100.0, h_r, (kf, kr), (1e15, 1e15), (0.0, 0.0))
    np.testing.assert_allclose(rigid, 1100.0 * h_r / (kf + kr - 1100.0 * G * h_r), rtol=1e-9)
    # J_x about the roll axis: parallel-axis term; C_T = c t^2/2 per axle (linear dampers)
    np.testing.assert_allclose(inp.roll_inertia_about_roll_axis, 400.0 + 1100.0 * h_r**2, rtol=1e-12)
    # rtol 1e-9: trapezoidal energy integral of a linear damper (exact up to round-off)
    np.testing.assert_allclose(inp.roll_damping, 3000.0 * 1.5**2 / 2 + 2500.0 * 1.45**2 / 2, rtol=1e-9)


def test_total_mass_cg_and_yaw_inertia():
    v = hand_vehicle()
    inp = hd.handling_inputs(v, ballast="loaded")
    ms, mu_f, mu_r = 1200.0, 80.0, 70.0
    xs = (1000.0 * -1.0 + 200.0 * -2.0) / 1200.0
    x = (ms * xs + mu_r * -2.5) / (ms + mu_f + mu_r)
    # sprung yaw inertia about the ballasted sprung CG (parallel axis), then about the total CG
    izz_s = 1600.0 + 1000.0 * (-1.0 - xs) ** 2 + 200.0 * (-2.0 - xs) ** 2
    jz = (izz_s + ms * (xs - x) ** 2 + mu_f * (x**2 + 0.75**2) + mu_r * ((-2.5 - x) ** 2 + 0.725**2))
    # rtol 1e-12: the same hand formulas, round-off only
    np.testing.assert_allclose([inp.total_mass, inp.cg_to_front_axle, inp.yaw_inertia],
                               [1350.0, -x, jz], rtol=1e-12)
    # the static axle loads agree with the total CG: W_f = M g b / L (the equilibrium solver's
    # residual is <= 1e-6 N, hence rtol 1e-9)
    np.testing.assert_allclose(inp.axle_load_front, 1350.0 * G * (2.5 + x) / 2.5, rtol=1e-9)


def test_tyres_in_series_option():
    v = hand_vehicle()
    inp = hd.handling_inputs(v, ballast="empty", tyres_in_roll_stiffness=True)
    ks = 25000.0 * 1.5**2 / 2 + 10000.0
    kt = 2e5 * 1.5**2 / 2
    np.testing.assert_allclose(inp.roll_stiffness_front, ks * kt / (ks + kt), rtol=1e-12)


# ------------------------------------------------------------------ understeer budget
def test_no_compliance_is_the_bicycle_model_exactly():
    v = hand_vehicle()
    rv = resolve(v, "loaded")
    m = hd.handling_metrics(v, "loaded", rv=rv, roll_gradient_model="paper")
    loads = rv.static_tyre_load
    wf, wr = loads[:2].sum(), loads[2:].sum()
    bicycle = wf / (2 * 60000.0) - wr / (2 * 55000.0)  # rad per g, W in N, C per axle
    # rtol 1e-9: W from the equilibrium solver (residual <= 1e-6 N) vs M g b / L in the budget
    np.testing.assert_allclose(m.understeer_gradient_deg_per_g, bicycle / DEG, rtol=1e-9)
    terms = m.understeer_budget_deg_per_g
    assert terms["tyre_cornering"] == pytest.approx(bicycle / DEG, rel=1e-9)
    for name in hd.BUDGET_TERMS[1:]:
        assert terms[name] == 0.0, name  # exactly zero, no compliance and no load sensitivity
    # the effective stiffnesses are then the tyres' (rtol 1e-12, round-off)
    np.testing.assert_allclose([m.budget.effective_cornering_front, m.budget.effective_cornering_rear],
                               [60000.0, 55000.0], rtol=1e-12)


def test_single_terms_closed_forms():
    lam_f, lam_r = 0.1 * DEG / 1e3, 0.05 * DEG / 1e3
    eps_f, eps_r = 0.06, -0.05
    v = hand_vehicle(front=dict(compliance=AxleCompliance(roll_steer=eps_f, lateral_force_steer=lam_f)),
                     rear=dict(compliance=AxleCompliance(roll_steer=eps_r, lateral_force_steer=lam_r)))
    m = hd.handling_metrics(v, "empty", roll_gradient_model="paper")
    inp = m.inputs
    M, L, a = inp.total_mass, inp.wheelbase, inp.cg_to_front_axle
    mf, mr = M * (L - a) / L, M * a / L
    phi = 1100.0 * inp.roll_arm / inp.roll_stiffness  # rad per m/s^2
    t = m.understeer_budget_deg_per_g
    # rtol 1e-12: hand formulas, round-off only
    assert t["roll_steer"] == pytest.approx((eps_f - eps_r) * phi * G / DEG, rel=1e-12)
    assert t["lateral_force_steer"] == pytest.approx((lam_f * mf - lam_r * mr) * G / DEG, rel=1e-12)
    assert t["tyre_cornering"] == pytest.approx((mf / 120000.0 - mr / 110000.0) * G / DEG, rel=1e-12)


def test_camber_term_closed_form():
    cg_f, cg_r = 900.0, 800.0  # N/rad per tyre
    v = hand_vehicle(front=dict(camber=cg_f, compliance=AxleCompliance(roll_camber=0.8)),
                     rear=dict(camber=cg_r, compliance=AxleCompliance(roll_camber=0.5)))
    m = hd.handling_metrics(v, "empty", roll_gradient_model="paper")
    inp = m.inputs
    phi = 1100.0 * inp.roll_arm / inp.roll_stiffness
    expected = (2 * cg_f * 0.8 * phi / 120000.0 - 2 * cg_r * 0.5 * phi / 110000.0) * G / DEG
    assert m.understeer_budget_deg_per_g["roll_camber"] == pytest.approx(expected, rel=1e-12)


def test_load_transfer_term_closed_form():
    def c_of_fz(fz):  # N/rad per tyre: a parabola, so the quadratic fit is exact
        return 20000.0 + 20.0 * fz - 1.5e-3 * fz**2

    loads = (1000.0, 3000.0, 5000.0, 7000.0)
    v = hand_vehicle(front=dict(corner=c_of_fz, loads=loads), rear=dict(corner=c_of_fz, loads=loads))
    m = hd.handling_metrics(v, "empty", roll_gradient_model="paper")
    inp, b = m.inputs, m.budget
    # rtol 1e-8: least-squares fit of exact parabola values (conditioning of polyfit)
    assert b.front.cornering_curvature == pytest.approx(-3e-3, rel=1e-8)
    ay = v.test_conditions.lateral_acceleration
    ms, hr, kt = 1100.0, inp.roll_arm, inp.roll_stiffness
    a_s, L = 1.0, 2.5
    # unsprung CG at the loaded tyre radius: free radius 0.30 m minus the static deflection
    # (tyre rate 200 N/mm); 2 m_u = 80 kg front, 70 kg rear
    hf, hr_u = 0.30 - inp.tyre_load_front / 2e5, 0.30 - inp.tyre_load_rear / 2e5
    dff = ay / 1.5 * (ms * hr * inp.roll_stiffness_front / kt + ms * (L - a_s) / L * 0.05 + 80.0 * hf)
    dfr = ay / 1.45 * (ms * hr * inp.roll_stiffness_rear / kt + ms * a_s / L * 0.20 + 70.0 * hr_u)
    np.testing.assert_allclose([b.front.load_transfer, b.rear.load_transfer], [dff, dfr], rtol=1e-12)
    cf0 = 2 * v.front.tyre.cornering(inp.tyre_load_front)
    cr0 = 2 * v.rear.tyre.cornering(inp.tyre_load_rear)
    cf, cr = cf0 - 3e-3 * dff**2, cr0 - 3e-3 * dfr**2
    M, a = inp.total_mass, inp.cg_to_front_axle
    mf, mr = M * (L - a) / L, M * a / L
    expected = ((mf / cf - mr / cr) - (mf / cf0 - mr / cr0)) * G / DEG
    # rtol 1e-7: the fitted curvature carries the polyfit round-off (1e-8) into a difference
    assert m.understeer_budget_deg_per_g["lateral_load_transfer"] == pytest.approx(expected, rel=1e-7)
    # load transfer reduces both axles' stiffness; with the rear's larger transfer the term is oversteer
    assert cf < cf0 and cr < cr0


def test_unsprung_load_transfer_follows_the_loaded_tyre_radius():
    # the unsprung part of the lateral load transfer is 2 m_u h_u a_y / t with h_u the
    # axle's loaded radius, free_radius - F_z / k_t; the paper's roll model keeps the
    # elastic part independent of h_u, so +0.05 m of free radius moves the transfer by
    # exactly 2 m_u 0.05 a_y / t (the radius changes nothing else of the planted car)
    base = hand_vehicle()
    bigger = hand_vehicle(front=dict(free_radius=0.35), rear=dict(free_radius=0.35))
    m0 = hd.handling_metrics(base, "empty", roll_gradient_model="paper")
    m1 = hd.handling_metrics(bigger, "empty", roll_gradient_model="paper")
    inp = m0.inputs
    assert m1.inputs == inp
    ay = base.test_conditions.lateral_acceleration
    assert m0.budget.front.unsprung_cg_height == pytest.approx(0.30 - inp.tyre_load_front / 2e5, rel=1e-15)
    assert m0.budget.rear.unsprung_cg_height == pytest.approx(0.30 - inp.tyre_load_rear / 2e5, rel=1e-15)
    assert hd.unsprung_cg_heights(base, inp) == (m0.budget.front.unsprung_cg_height,
                                                 m0.budget.rear.unsprung_cg_height)
    d_front = m1.budget.front.load_transfer - m0.budget.front.load_transfer
    d_rear = m1.budget.rear.load_transfer - m0.budget.rear.load_transfer
    assert d_front == pytest.approx(2 * 40.0 * 0.05 * ay / 1.5, rel=1e-9)
    assert d_rear == pytest.approx(2 * 35.0 * 0.05 * ay / 1.45, rel=1e-9)
    # the override sets both axles' height and ignores the tyre
    o0 = hd.handling_metrics(base, "empty", roll_gradient_model="paper", unsprung_cg_height=0.28)
    o1 = hd.handling_metrics(bigger, "empty", roll_gradient_model="paper", unsprung_cg_height=0.28)
    assert o0.budget == o1.budget and o0.budget.front.unsprung_cg_height == o0.budget.rear.unsprung_cg_height == 0.28
    # the compliant roll model's overturning moments carry the same heights
    args = hd._compliant_roll_inputs(bigger, resolve(bigger, "empty"), m1.inputs, None)
    moments, weights = args[4], args[5]
    np.testing.assert_allclose(np.subtract(moments, weights),
                               [80.0 * m1.budget.front.unsprung_cg_height, 70.0 * m1.budget.rear.unsprung_cg_height],
                               rtol=1e-15)


def test_the_fixed_unsprung_cg_height_is_deprecated():
    with pytest.warns(DeprecationWarning, match="UNSPRUNG_CG_HEIGHT is deprecated"):
        assert hd.UNSPRUNG_CG_HEIGHT == 0.28
    with pytest.raises(AttributeError):
        hd.NO_SUCH_NAME  # noqa: B018


def test_full_budget_against_linear_solve():
    """Everything on at once; the reference solves the steady-state equations directly."""
    comp_f = AxleCompliance(roll_steer=0.05, lateral_force_steer=0.08 * DEG / 1e3, roll_camber=0.8,
                            aligning_torque_steer=0.001 * DEG)
    comp_r = AxleCompliance(roll_steer=-0.04, lateral_force_steer=0.03 * DEG / 1e3, roll_camber=0.5,
                            aligning_torque_steer=0.0005 * DEG)
    loads = (1000.0, 3000.0, 5000.0, 7000.0)
    v = hand_vehicle(front=dict(corner=lambda f: 20000 + 20 * f - 1.5e-3 * f**2, loads=loads,
                                align=lambda f: 0.4 * f, camber=2800.0, compliance=comp_f),
                     rear=dict(corner=lambda f: 20000 + 20 * f - 1.5e-3 * f**2, loads=loads,
                               align=lambda f: 0.35 * f, camber=2800.0, compliance=comp_r),
                     column=0.003 * DEG)
    m = hd.handling_metrics(v, "loaded", roll_gradient_model="paper")
    inp, b = m.inputs, m.budget
    M, L, a = inp.total_mass, inp.wheelbase, inp.cg_to_front_axle
    phi = inp.sprung_mass * inp.roll_arm / inp.roll_stiffness
    cf, cr = b.front.cornering_axle_loaded, b.rear.cornering_axle_loaded
    af, ar = 2 * v.front.tyre.aligning(inp.tyre_load_front), 2 * v.rear.tyre.aligning(inp.tyre_load_rear)
    gf, gr = 2 * 2800.0 * 0.8 * phi, 2 * 2800.0 * 0.5 * phi
    # unknowns [F_f, F_r, alpha_f, alpha_r] per m/s^2: force, yaw (with aligning moments), tyre laws
    A = np.array([[1.0, 1.0, 0.0, 0.0],
                  [a, -(L - a), -af, -ar],
                  [1.0, 0.0, -cf, 0.0],
                  [0.0, 1.0, 0.0, -cr]])
    ff, fr, al_f, al_r = np.linalg.solve(A, [M, 0.0, -gf, -gr])
    s_f = 0.05 * phi + comp_f.lateral_force_steer * ff + (comp_f.aligning_torque_steer + 0.003 * DEG) * af * al_f
    s_r = -0.04 * phi + comp_r.lateral_force_steer * fr + comp_r.aligning_torque_steer * ar * al_r
    K = al_f - al_r + s_f - s_r
    # rtol 1e-10: two independent solutions of the same 4x4 linear system
    assert m.understeer_gradient_deg_per_g == pytest.approx(K * G / DEG, rel=1e-10)
    assert sum(m.understeer_budget_deg_per_g.values()) == pytest.approx(K * G / DEG, rel=1e-10)
    # the effective stiffnesses reproduce K in the bicycle formula (eqs. 5-7)
    mf, mr = M * (L - a) / L, M * a / L
    k_eff = mf / (2 * b.effective_cornering_front) - mr / (2 * b.effective_cornering_rear)
    assert k_eff == pytest.approx(K, rel=1e-10)
    # the aligning-moment term is close to Gillespie's first-order form M p (1/C_f + 1/C_r)/L
    # (p = A/C pneumatic trail); 10 % covers the neglected second-order terms
    p = 0.5 * (af / cf + ar / cr)
    gillespie = M * p / L * (1 / cf + 1 / cr) * G / DEG
    assert m.understeer_budget_deg_per_g["aligning_moment"] == pytest.approx(gillespie, rel=0.1)


# -------------------------------------------------------------- steering sensitivity
def test_steering_sensitivity_units():
    v = hand_vehicle()
    m = hd.handling_metrics(v, "loaded", roll_gradient_model="paper")
    K = m.understeer_gradient_deg_per_g  # deg/g of road-wheel angle
    # constant radius: a_y / delta_SW = 1 / (K r) g per deg -> x 100 per 100 deg
    assert m.steering_sensitivity_g_per_100deg == pytest.approx(100.0 / (K * 16.0), rel=1e-12)
    V, L = v.test_conditions.speed, 2.5
    ackermann = L / V**2 * G / DEG  # deg/g
    assert m.steering_sensitivity_constant_speed_g_per_100deg == pytest.approx(
        100.0 / ((ackermann + K) * 16.0), rel=1e-12)
    assert math.isinf(hd.steering_sensitivity_constant_radius(0.0, 16.0))


# --------------------------------------------------------- lateral acceleration, eq. 9
BIKE = dict(total_mass=1250.0, yaw_inertia=1750.0, a=1.0, wheelbase=2.45, c_front=45000.0,
            c_rear=40000.0, speed=27.0)


def _state_space(total_mass, yaw_inertia, a, wheelbase, c_front, c_rear, speed):
    """States [v, r]; input road-wheel angle; output a_y = v' + V r (independent build)."""
    cf, cr, b, V = 2 * c_front, 2 * c_rear, wheelbase - a, speed
    A = np.array([[-(cf + cr) / (total_mass * V), -(a * cf - b * cr) / (total_mass * V) - V],
                  [-(a * cf - b * cr) / (yaw_inertia * V), -(a * a * cf + b * b * cr) / (yaw_inertia * V)]])
    B = np.array([[cf / total_mass], [a * cf / yaw_inertia]])
    C = A[0:1, :] + np.array([[0.0, V]])
    D = B[0:1, :]
    return A, B, C, D


def test_bicycle_polynomials_match_state_space():
    f = np.logspace(-2, 1, 300)
    w = 2 * np.pi * f
    _, h_ss = signal.freqresp(signal.StateSpace(*_state_space(**BIKE)), w)
    num, den = hd.bicycle_polynomials(**BIKE)
    _, h_poly = signal.freqs(num, den, worN=w)
    # rtol 1e-9: two exact evaluations of one rational function (round-off only)
    np.testing.assert_allclose(h_poly, h_ss, rtol=1e-9)
    r = hd.lateral_accel_response(**BIKE, model="bicycle", frequency_hz=f)
    np.testing.assert_allclose(r.response, h_ss, rtol=1e-9)


def test_eq9_is_the_papers_right_hand_side_over_the_bicycle_denominator():
    p = BIKE
    a, b, L = p["a"], p["wheelbase"] - p["a"], p["wheelbase"]
    Cf, Cr, Jz, M, V = p["c_front"], p["c_rear"], p["yaw_inertia"], p["total_mass"], p["speed"]
    f = np.logspace(-2, 1, 200)
    w = 2 * np.pi * f
    # paper eq. (9) RHS, symbols translated (paper b -> a front, c -> b rear), per tyre C
    rhs = 2 * Cf * (a - (2 * (a * Cf - b * Cr) + Jz * w**2) / (2 * (Cf + Cr)))
    # paper eq. (9) coefficient of a_L (the one printed coefficient that survives intact)
    k0 = (2 / V**2 * (a * a * Cf + b * b * Cr)
          - (M + 2 / V**2 * (Cf * a - Cr * b)) * (2 * (a * Cf - b * Cr)) / (2 * (Cf + Cr)))
    num, den = hd.eq9_polynomials(**p)
    assert den[-1] == pytest.approx(k0, rel=1e-12)
    A, *_ = _state_space(**p)
    # denominator independently: M J_z det(sI - A) / (2(C_f + C_r))
    den_ss = M * Jz * np.polyval(np.poly(A), 1j * w) / (2 * (Cf + Cr))
    r = hd.lateral_accel_response(**p, model="eq9", frequency_hz=f)
    # rtol 1e-9 (atol for the zero at the null-gain frequency): round-off only
    np.testing.assert_allclose(r.response, rhs / den_ss, rtol=1e-9, atol=1e-9 * abs(r.steady_state))
    # same steady state as the bicycle model: V^2 / (L + K V^2)
    K = M * b / L / (2 * Cf) - M * a / L / (2 * Cr)
    assert r.steady_state == pytest.approx(V**2 / (L + K * V**2), rel=1e-12)


def test_null_gain_and_bandwidth():
    p = BIKE
    f_null = hd.null_gain_frequency_hz(p["c_rear"], p["wheelbase"], p["yaw_inertia"])
    assert f_null == pytest.approx(math.sqrt(2 * 40000.0 * 2.45 / 1750.0) / (2 * math.pi), rel=1e-15)
    num, den = hd.eq9_polynomials(**p)
    h0 = abs(num[-1] / den[-1])
    h_null = abs(np.polyval(num, 2j * np.pi * f_null) / np.polyval(den, 2j * np.pi * f_null))
    assert h_null / h0 < 1e-12  # a true zero of eq. (9), round-off only
    # the bicycle model keeps its s-term there: a minimum near (within 15 %), not a zero
    bnum, bden = hd.bicycle_polynomials(**p)
    res = optimize.minimize_scalar(lambda f: abs(np.polyval(bnum, 2j * np.pi * f) / np.polyval(bden, 2j * np.pi * f)),
                                   bounds=(0.5 * f_null, 1.5 * f_null), method="bounded")
    assert res.x == pytest.approx(f_null, rel=0.15)
    assert abs(np.polyval(bnum, 2j * np.pi * res.x) / np.polyval(bden, 2j * np.pi * res.x)) / h0 > 0.01
    # bandwidth: gain 3 dB down there (1e-9, the root finder's tolerance) and above below it
    for n, d in ((num, den), (bnum, bden)):
        fb = hd.bandwidth_hz(n, d)
        g = lambda f: abs(np.polyval(n, 2j * np.pi * f) / np.polyval(d, 2j * np.pi * f)) / h0  # noqa: E731
        assert g(fb) == pytest.approx(10 ** (-3 / 20), rel=1e-9)
        assert all(g(f) > 10 ** (-3 / 20) for f in np.linspace(1e-3, fb * (1 - 1e-6), 500))


def test_bandwidth_nan_when_unstable():
    p = dict(BIKE, c_front=80000.0, c_rear=20000.0, speed=60.0)  # oversteer above critical speed
    num, den = hd.eq9_polynomials(**p)
    assert den[-1] < 0
    assert math.isnan(hd.bandwidth_hz(num, den))


# ---------------------------------------------------------------------- roll, eq. 10
@pytest.mark.parametrize("zeta", [0.1, 0.23, 0.4, 0.6])
def test_roll_peak_ratio_pure_second_order(zeta):
    J, K = 600.0, 55000.0
    C = 2 * zeta * math.sqrt(K * J)
    num, den = hd.roll_polynomials(J, C, K, 1100.0, 0.4)
    ratio, f_peak = hd.peak_ratio(num, den)
    # reference: 1 / (2 zeta sqrt(1 - zeta^2)) at w_n sqrt(1 - 2 zeta^2); 1e-6 as asked
    assert ratio == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), abs=1e-6)
    assert f_peak == pytest.approx(math.sqrt(K / J) * math.sqrt(1 - 2 * zeta**2) / (2 * math.pi), rel=1e-4)


def test_roll_no_peak_above_critical_ratio():
    J, K = 600.0, 55000.0
    num, den = hd.roll_polynomials(J, 2 * 0.75 * math.sqrt(K * J), K, 1100.0, 0.4)
    assert hd.peak_ratio(num, den) == (1.0, 0.0)


def test_roll_response_steady_state_is_the_roll_gradient():
    r = hd.roll_response(600.0, 5000.0, 55000.0, 1100.0, 0.4, frequency_hz=[0.0, 1.0])
    assert r.response[0].real == pytest.approx(1100.0 * 0.4 / 55000.0, rel=1e-15)
    assert r.steady_state == pytest.approx(hd.roll_gradient(1100.0, 0.4, 55000.0), rel=1e-15)


def test_equivalent_damping_against_quad():
    curve = Damper(Curve((0, 0.05, 0.1, 0.3), (0, 220, 380, 800)),
                   Curve((0, 0.05, 0.1, 0.3), (0, 110, 190, 400)), installation_ratio=0.95).wheel_curve()
    V = 0.1
    e, _ = integrate.quad(lambda t: (curve(V * math.sin(t)) - curve(-V * math.sin(t))) * math.sin(t),
                          0, math.pi, points=[math.asin(min(1, x / V)) for x in curve.x if 0 < x < V]
                          + [math.pi - math.asin(min(1, x / V)) for x in curve.x if 0 < x < V], limit=200)
    # rtol 1e-6: 4001-point trapezoid vs adaptive quadrature of a piecewise-smooth integrand
    assert hd.equivalent_damping(curve, V) == pytest.approx(e / (math.pi * V), rel=1e-6)
    # linear damper: its own coefficient (round-off only)
    assert hd.equivalent_damping(_linear(2500.0), 0.1) == pytest.approx(2500.0, rel=1e-12)
    with pytest.raises(SpecError, match="reference velocity"):
        hd.equivalent_damping(curve, 0.0)


# --------------------------------------------------------------- bundled vehicle, ballast
def test_ballast_directions_on_bundled_vehicle(bundled):
    """GVM vs kerb + 2 front: the directions a vehicle-dynamics engineer expects.

    * roll gradient up: M H_r grows (410 kg payload) at the same springs and bars;
    * understeer down: the payload sits behind the CG, the rear tyres' cornering
      stiffness grows less than their load (load sensitivity), so rear slip grows;
    * steering sensitivity (both forms) up: it is ~1/K;
    * bandwidth down: more mass and yaw inertia per unit cornering stiffness slows the yaw
      response (the null-gain frequency ~ sqrt(C_r/J_z) has no robust direction: rear load
      raises C_r and J_z together, so it is not asserted);
    * roll peak ratio up: more roll inertia at the same roll stiffness and damping lowers
      the damping ratio;
    * masses, inertias and CG-to-front distance up (the payload is behind the CG).
    """
    _, res = bundled
    k, g = res["kerb_2front"].to_dict(), res["gvm"].to_dict()
    up = ["roll_gradient_deg_per_g", "roll_gradient_gravity_deg_per_g", "steering_sensitivity_g_per_100deg",
          "steering_sensitivity_constant_speed_g_per_100deg", "roll_peak_ratio", "sprung_mass", "total_mass",
          "roll_inertia_about_roll_axis", "yaw_inertia", "cg_to_front_axle"]
    down = ["understeer_gradient_deg_per_g", "lateral_accel_bandwidth_hz"]
    for key in up:
        assert g[key] > k[key], key
    for key in down:
        assert g[key] < k[key], key
    # springs, bars and dampers are ballast-independent while no bumper is touched statically
    assert g["roll_stiffness_front"] == k["roll_stiffness_front"]
    assert g["roll_damping"] == k["roll_damping"]


def test_bundled_vehicle_is_in_a_plausible_range(bundled):
    """Loose ranges for a B-segment hatchback (not a regression pin): roll gradient
    3-7 deg/g, understeer 1-5 deg/g, roll peak ratio 1-3, frequencies 0.3-3 Hz."""
    _, res = bundled
    for m in res.values():
        assert 3.0 < m.roll_gradient_deg_per_g < 7.0
        assert 1.0 < m.understeer_gradient_deg_per_g < 5.0
        assert 1.0 < m.roll_peak_ratio < 3.0
        assert 0.3 < m.lateral_accel_bandwidth_hz < m.null_gain_frequency_hz < 3.0
        assert m.roll_gradient_gravity_deg_per_g > m.roll_gradient_deg_per_g


def test_metrics_recomputed_from_printed_inputs(bundled):
    """What the external check does: every metric from the JSON inputs alone."""
    for m in bundled[1].values():
        d = json.loads(json.dumps(m.to_dict()))
        K_T = d["roll_stiffness_front"] + d["roll_stiffness_rear"]
        # eq. 4 and its gravity variant (rtol 1e-12, round-off)
        rg = d["sprung_mass"] * G * d["roll_arm"] / K_T / DEG
        assert d["roll_gradient_deg_per_g"] == pytest.approx(rg, rel=1e-12)
        mgh = d["sprung_mass"] * G * d["roll_arm"]
        assert d["roll_gradient_gravity_deg_per_g"] == pytest.approx(mgh / (K_T - mgh) / DEG, rel=1e-12)
        # eqs. 5-7 through the effective stiffnesses, eq. 8 both forms
        M, a, L, V = d["total_mass"], d["cg_to_front_axle"], d["wheelbase"], d["test_speed"]
        cf, cr = d["cornering_stiffness_front"], d["cornering_stiffness_rear"]
        K = (M * (L - a) / L / (2 * cf) - M * a / L / (2 * cr)) * G / DEG
        assert d["understeer_gradient_deg_per_g"] == pytest.approx(K, rel=1e-10)
        assert sum(d["understeer_budget"].values()) == pytest.approx(K, rel=1e-10)
        assert d["steering_sensitivity_g_per_100deg"] == pytest.approx(100 / (K * d["steering_ratio"]), rel=1e-10)
        ack = L / V**2 * G / DEG
        assert d["steering_sensitivity_constant_speed_g_per_100deg"] == pytest.approx(
            100 / ((ack + K) * d["steering_ratio"]), rel=1e-10)
        # eq. 9: null gain closed form; bandwidth from the state space (bicycle denominator,
        # numerator without its s term), root found here independently
        Jz = d["yaw_inertia"]
        assert d["null_gain_frequency_hz"] == pytest.approx(math.sqrt(2 * cr * L / Jz) / (2 * math.pi), rel=1e-12)
        A, *_ = _state_space(M, Jz, a, L, cf, cr, V)
        charpoly = np.poly(A)

        def gain(f):
            s = 2j * np.pi * f
            return abs((L * 2 * cr + Jz * s**2) / (L * 2 * cr) * np.polyval(charpoly, 0) / np.polyval(charpoly, s))

        fb = optimize.brentq(lambda f: gain(f) - 10 ** (-3 / 20), 0.01, d["null_gain_frequency_hz"])
        assert d["lateral_accel_bandwidth_hz"] == pytest.approx(fb, rel=1e-8)
        # eq. 10: peak ratio from the damping ratio (rtol 1e-6, the scalar search)
        zeta = d["roll_damping"] / (2 * math.sqrt(K_T * d["roll_inertia_about_roll_axis"]))
        ratio = 1 / (2 * zeta * math.sqrt(1 - zeta**2)) if zeta < 1 / math.sqrt(2) else 1.0
        assert d["roll_peak_ratio"] == pytest.approx(ratio, rel=1e-6)


def test_bumper_engaged_statically_stiffens_roll():
    v = hand_vehicle()
    soft = Stop(clearance=0.001, installation_ratio=1.0, curve=_linear(30000.0))
    v2 = replace(v, rear=replace(v.rear, bumper=soft))
    rv = resolve(v2, "loaded")
    assert np.all(rv.static_travel[2:] > 0.001)  # the rear sits on its bumpers
    inp = hd.handling_inputs(v2, rv)
    base = hd.handling_inputs(v, ballast="loaded")
    # tangent rate 22000 + 30000 N/m at the rear (rtol 1e-9, finite-difference slope of a line)
    np.testing.assert_allclose(inp.roll_stiffness_rear - base.roll_stiffness_rear, 30000.0 * 1.45**2 / 2,
                               rtol=1e-9)


# ----------------------------------------------------------------------------- CLI
def test_cli_json_single_ballast(capsys):
    assert main(["handling", str(BUNDLED), "--ballast", "gvm", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == JSON_KEYS
    assert set(d["understeer_budget"]) == set(hd.BUDGET_TERMS)


def test_cli_json_all_ballasts(capsys):
    assert main(["handling", str(BUNDLED), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == {"by_ballast"}
    assert set(d["by_ballast"]) == {"kerb_2front", "gvm"}
    for rec in d["by_ballast"].values():
        assert set(rec) == JSON_KEYS


def test_cli_table_and_plots(capsys, tmp_path):
    out_dir = tmp_path / "plots"
    assert main(["handling", str(BUNDLED), "--plot", str(out_dir)]) == 0
    text = capsys.readouterr().out
    for unit in ("deg/g", "g/100 deg SWA", "Hz", "kg m^2", "N/deg", "km/h"):
        assert unit in text
    assert "kerb_2front" in text and "gvm" in text
    names = sorted(p.name for p in out_dir.iterdir())
    assert names == ["lateral_accel_gvm.png", "lateral_accel_kerb_2front.png", "roll_gvm.png",
                     "roll_kerb_2front.png", "step_steer_gvm.png", "step_steer_kerb_2front.png"]
    assert all((out_dir / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)


def test_cli_errors(capsys, tmp_path):
    assert main(["handling", str(BUNDLED), "--ballast", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown ballast 'nope'" in err and err.count("\n") == 1
    assert main(["handling", str(tmp_path / "missing.yaml")]) == 2
    assert "file not found" in capsys.readouterr().err
