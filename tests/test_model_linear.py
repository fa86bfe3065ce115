"""The Exudyn 7-DOF model against the analytic linear oracle :mod:`rh_exudyn.sim.linear`.

``linear`` builds M, K and C by hand from the ResolvedVehicle's parameters with the
exact rigid-body kinematics of Exudyn's ``NodeRigidBodyRxyz`` (yaw locked) linearised
about the static state; Exudyn linearises numerically.  Agreement measured while
writing these tests (exudyn 1.13.6): eigenfrequencies 4e-8 (kerb_2front), 7e-9 (gvm),
2e-8 (driver only) relative; mass matrices identical; stiffness matrices 3e-8 of their
largest entry (Exudyn's finite differences).  The small-angle description of
``resolve`` differs from Exudyn by 5e-6 (kerb_2front) and 6e-4 (gvm, static pitch
-0.021 rad) in frequency - physics (finite static pitch), not an error.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rh_exudyn.sim import linear
from rh_exudyn.sim import ride_model
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.files.spec import Ballast, Curve, PointMass

import reference_model as ref

VEHICLE_FILE = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"
FREE = [2, 3, 4, 6, 7, 8, 9]  # Exudyn ODE2 coordinates left free: body z, roll, pitch; four wheels


@lru_cache(maxsize=None)
def vehicle():
    """The bundled car plus two test ballasts: 'driver_only' (asymmetric: J_xy != 0,
    static roll != 0) and 'kerb' (no masses: the car must sit at its design position)."""
    veh = load_vehicle(VEHICLE_FILE)
    ballasts = dict(veh.ballasts)
    ballasts["driver_only"] = Ballast("driver_only", (PointMass("driver", 75.0, -1.05, 0.37, 0.50),))
    ballasts["kerb"] = Ballast("kerb", ())
    return dataclasses.replace(veh, ballasts=ballasts)


@lru_cache(maxsize=None)
def rv_of(ballast: str):
    return resolve(vehicle(), ballast)


def exudyn_linearized(rv):
    """Exudyn's M, K, D at the static state, reduced to the 7 free coordinates.

    Calls ``ComputeLinearizedSystem`` on the model's own system directly, because
    ``ride_model.linearized_matrices`` is broken (see test_model_linearized_matrices_api).
    """
    m = ride_model._Model(rv, with_sensors=False)
    M, K, D = (np.asarray(a) for a in m.mbs.ComputeLinearizedSystem())
    ix = np.ix_(FREE, FREE)
    return M[ix], K[ix], D[ix]


def linear_damper_variant(rv, damper_slope="mean"):
    """``rv`` with each damper replaced by a linear one of the oracle's rate (exactly
    linear model, so Exudyn's response must equal the oracle's frequency response)."""
    rates = linear.damper_rates(rv, damper_slope)
    corners = tuple(dataclasses.replace(c, damper_curve=Curve((-1.0, 0.0, 1.0), (-r, 0.0, r)))
                    for c, r in zip(rv.corners, rates))
    return dataclasses.replace(rv, corners=corners)


# ------------------------------------------------------------------ eigenfrequencies
@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm", "driver_only"])
def test_natural_frequencies_match_exudyn(ballast):
    rv = rv_of(ballast)
    f_exu = ride_model.natural_frequencies(rv)
    f_lin = linear.natural_frequencies(rv)
    print(f"\n{ballast}: f = {np.round(f_lin, 4)} Hz, max rel. error {np.max(np.abs(f_lin / f_exu - 1)):.2e}")
    assert f_exu.shape == (7,)
    # brief: 1e-6 relative; measured 7e-9 .. 4e-8 (Exudyn's numerical Jacobian)
    assert_allclose(f_lin, f_exu, rtol=1e-6, atol=0.0)


@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm"])
def test_small_angle_kinematics_is_close_but_not_exact(ballast):
    """The small-angle linearisation (resolve's docstring) is what the static pitch
    changes: it must still be within 1e-3 (measured 5e-6 / 6.4e-4 for kerb_2front / gvm;
    the static-pitch terms are of order pitch_static^2 = 4.2e-4 at gvm)."""
    rv = rv_of(ballast)
    f_exu = ride_model.natural_frequencies(rv)
    assert_allclose(linear.natural_frequencies(rv, kinematics="small_angle"), f_exu, rtol=1e-3, atol=0.0)


@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm", "driver_only"])
def test_linearized_matrices_match_exudyn(ballast):
    rv = rv_of(ballast)
    M_exu, K_exu, _ = exudyn_linearized(rv)
    M_lin, K_lin = linear.mass_matrix(rv), linear.stiffness_matrix(rv)
    # mass matrix: same closed form G^T J G in both (measured difference 0.0); 1e-9 kg m^2
    assert_allclose(M_lin, M_exu, rtol=0.0, atol=1e-9 * np.abs(M_lin).max())
    # stiffness: Exudyn differentiates numerically (asymmetry and error ~3e-8 of max|K|);
    # 1e-6 of the largest entry (215 kN/m) is 0.2 N/m
    assert_allclose(K_lin, K_exu, rtol=0.0, atol=1e-6 * np.abs(K_lin).max())


@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm"])
def test_damped_modes_match_exudyn_with_linear_dampers(ballast):
    """With linear dampers (the oracle's 'mean' slope) the damped eigenvalues must agree;
    measured 2e-8 in frequency, 8e-8 in damping ratio."""
    rv = linear_damper_variant(rv_of(ballast))
    m = ride_model._Model(rv, with_sensors=False)
    lam, _ = m.mbs.ComputeODE2Eigenvalues(computeComplexEigenvalues=True, useAbsoluteValues=False)
    lam = np.asarray(lam)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    f_lin, zeta_lin = linear.damped_modes(rv)
    assert f_lin.shape == (7,)  # every mode of this car is underdamped
    assert_allclose(f_lin, np.abs(lam) / (2 * math.pi), rtol=1e-6, atol=0.0)
    assert_allclose(zeta_lin, -lam.real / np.abs(lam), rtol=0.0, atol=1e-6)


def test_model_linearized_matrices_api():
    """ride_model.linearized_matrices is documented 'for tests'; it must run and return the
    full 10x10 matrices (it passed useSparseSolver=, which exudyn 1.13's
    ComputeLinearizedSystem does not accept)."""
    rv = rv_of("kerb_2front")
    M, K, D = ride_model.linearized_matrices(rv)
    assert M.shape == K.shape == D.shape == (10, 10)
    # reduced M equals the oracle's to rounding (see test_linearized_matrices_match_exudyn)
    assert_allclose(M[np.ix_(FREE, FREE)], linear.mass_matrix(rv), rtol=0.0, atol=1e-9 * rv.sprung_mass)


# ------------------------------------------------------------------ modes and matrices
@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm"])
def test_mode_shapes_are_mass_normalised_and_symmetric_matrices(ballast):
    rv = rv_of(ballast)
    f, v = linear.modes(rv)
    M, K = linear.mass_matrix(rv), linear.stiffness_matrix(rv)
    # K is a Hessian of the potential energy: symmetric to rounding
    assert_allclose(K, K.T, rtol=0.0, atol=1e-9 * np.abs(K).max())
    # eigh normalisation v^T M v = I and v^T K v = diag(w^2), to rounding (1e-9)
    assert_allclose(v.T @ M @ v, np.eye(7), rtol=0.0, atol=1e-9)
    assert_allclose(v.T @ K @ v, np.diag((2 * math.pi * f) ** 2), rtol=0.0, atol=1e-9 * (2 * math.pi * f[-1]) ** 2)
    # the bundled car is symmetric: the roll modes have no heave/pitch content (rounding)
    body_roll_dominant = np.abs(v[1]) > 1e-6
    assert np.all(np.abs(v[0][body_roll_dominant]) < 1e-9) and np.all(np.abs(v[2][body_roll_dominant]) < 1e-9)


# ------------------------------------------------------------------ static state
@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm", "driver_only"])
def test_static_equilibrium_independent(ballast):
    """resolve's static equilibrium against the oracle's own laws: its exact (Rxyz)
    residual vanishes, and it is within the small-angle error of a one-step linear solve
    (no stop is engaged at static for the bundled car)."""
    rv = rv_of(ballast)
    f = linear.static_link_forces(rv, kinematics="small_angle")
    assert not np.any(f["bumper"]) and not np.any(f["rebound"])  # premise of the linear solve
    # exact kinematics (what Exudyn simulates): resolve solves to 1e-6 N, measured ~1e-9 N
    assert_allclose(linear.static_residual(rv, rv.q_static, kinematics="rxyz"), 0.0, rtol=0.0, atol=1e-6)
    # the small-angle solve differs by second-order angle terms: static pitch 0.02 rad at
    # GVM moves corners by x (theta - sin theta) ~ 1e-6 m, so 1e-5 m / rad bounds it
    assert_allclose(linear.linear_static_equilibrium(rv), rv.q_static, rtol=0.0, atol=1e-5)


def test_kerb_sits_at_design_position():
    """With no ballast the springs' preloads are the kerb corner loads, so the car sits
    at its design position: q_static = 0 (resolve's module docstring)."""
    rv = rv_of("kerb")
    # the design position is exact up to rounding of the preloads (~1e-12 m)
    assert_allclose(rv.q_static, 0.0, rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm", "driver_only"])
def test_inertia_tensor_by_parallel_axis(ballast):
    """The mass matrix rests on rv.inertia_tensor; recompute it from the vehicle file."""
    veh = vehicle()
    rv = rv_of(ballast)
    pts = [(veh.sprung_mass, np.array(veh.cg))] + [(p.mass, np.array([p.x, p.y, p.z]))
                                                    for p in veh.ballasts[ballast].masses]
    m = sum(mi for mi, _ in pts)
    cg = sum(mi * ri for mi, ri in pts) / m
    J = np.diag(veh.inertia).astype(float)
    for mi, ri in pts:
        d = ri - cg
        J += mi * (d @ d * np.eye(3) - np.outer(d, d))
    # rounding only (1e-9 kg, 1e-12 m, 1e-9 kg m^2)
    assert_allclose(rv.sprung_mass, m, rtol=0.0, atol=1e-9)
    assert_allclose(rv.cg, cg, rtol=0.0, atol=1e-12)
    assert_allclose(rv.inertia_tensor, J, rtol=0.0, atol=1e-9)


# ------------------------------------------------------------------ frequency response
def test_frequency_response_static_limit():
    """At f -> 0 the car follows the road: a unit heave input lifts every coordinate by
    1 m with no dynamic tyre force left; a roll input (left +1/2, right -1/2) gives
    antisymmetric travel and no seat acceleration; the rear delay is a phase lag."""
    rv = rv_of("kerb_2front")
    f = [1e-6]
    q = linear.frequency_response(rv, f, "heave", "q")[0]
    # quasi-static: exact to O((2 pi f)^2) ~ 4e-11
    assert_allclose(q, [1, 0, 0, 1, 1, 1, 1], rtol=0.0, atol=1e-8)
    assert_allclose(linear.frequency_response(rv, f, "heave", "tyre_force")[0], 0.0, rtol=0.0, atol=1e-5)
    assert_allclose(linear.frequency_response(rv, f, "roll", "seat_az"), 0.0, rtol=0.0, atol=1e-9)
    # symmetric car: left and right travel equal and opposite (rounding, 1e-9 relative)
    tr = linear.frequency_response(rv, f, "roll", "travel")[0]
    assert_allclose(tr[0], -tr[1], rtol=1e-9, atol=0.0)
    assert_allclose(tr[2], -tr[3], rtol=1e-9, atol=0.0)
    # the rear delay is a pure phase lag exp(-i w L/V) on the rear weights
    w = linear.input_weights(rv, "left", [2.0], speed=20.0)[0]
    assert_allclose(w, [1, 0, np.exp(-2j * math.pi * 2.0 * rv.wheelbase / 20.0), 0], rtol=0.0, atol=1e-15)


@pytest.mark.parametrize("f_hz", [1.2, 3.0, 10.0])
def test_frequency_response_matches_exudyn_steady_state(f_hz):
    """Left-track sine (rear delayed by L/V at 20 m/s) on the gvm car with linear dampers:
    Exudyn's steady state (least-squares fit over 3-5 s) against the oracle's complex
    response.  Measured 1e-5 .. 7e-4 (the largest at 10 Hz, generalized-alpha period
    error (w h)^2/12 = 3e-4 at 1 ms); tolerance 3e-3."""
    rv = linear_damper_variant(rv_of("gvm"))
    dt, T, V, A = 1e-3, 5.0, 20.0, 0.003
    t = np.arange(int(round(T / dt)) + 1) * dt
    w = 2 * math.pi * f_hz
    W = linear.input_weights(rv, "left", [f_hz], speed=V)[0]
    s, ds = ref.smooth_step(t / 1.0)  # 1 s fade-in, starts at rest
    ph = np.exp(1j * w * t)[:, None] * W[None, :]
    z = A * s[:, None] * ph.real
    zd = A * (s[:, None] * (1j * w * ph).real + ds[:, None] * ph.real)
    th = ride_model.simulate(rv, z, zd, dt)
    assert not np.any(th.corner("liftoff")) and not np.any(th.corner("bumper_force"))  # linear range
    sel = t >= 3.0
    X = np.column_stack([np.cos(w * t[sel]), np.sin(w * t[sel])])

    def amplitude(y):
        c = np.linalg.lstsq(X, y[sel] - y[0], rcond=None)[0]
        return (c[0] - 1j * c[1]) / A

    seat = linear.frequency_response(rv, [f_hz], W, "seat_az")[0]
    q = linear.frequency_response(rv, [f_hz], W, "q")[0]
    tyre = linear.frequency_response(rv, [f_hz], W, "tyre_force")[0]
    assert_allclose(amplitude(th["seat_az"]), seat, rtol=3e-3)
    assert_allclose(amplitude(th["body_roll"]), q[1], rtol=3e-3)
    assert_allclose(amplitude(th["tyre_force_FL"]), tyre[0], rtol=3e-3)
    assert_allclose(amplitude(th["tyre_force_RL"]), tyre[2], rtol=3e-3)


# ------------------------------------------------------------------------- unstable modes
# A mode whose eigenvalue w^2 is negative diverges: it has no frequency.  sqrt(|w^2|) would
# report a positive one and size the time-step guard with it.

def test_oracle_reports_a_divergent_mode_as_nan_not_as_a_frequency(monkeypatch):
    # planted diagonal system: w_j^2 = k_j / m_j in closed form, one k negative
    m = np.array([900.0, 400.0, 1300.0, 38.0, 38.0, 32.0, 32.0])
    k = np.array([3.0e4, -2.0e4, 5.0e4, 2.1e5, 2.2e5, 2.3e5, 2.4e5])
    monkeypatch.setattr(linear, "mass_matrix", lambda rv, kinematics="rxyz": np.diag(m))
    monkeypatch.setattr(linear, "stiffness_matrix", lambda rv, kinematics="rxyz": np.diag(k))
    f_hz, shapes = linear.modes(None)
    assert math.isnan(f_hz[0])  # the negative eigenvalue sorts first
    stable = np.sort(k[k > 0] / m[k > 0])
    assert_allclose(f_hz[1:], np.sqrt(stable) / (2 * math.pi), rtol=1e-12)  # closed form
    assert np.argmax(np.abs(shapes[:, 0])) == 1  # the roll coordinate is the divergent one
    assert math.isnan(linear.natural_frequencies(None)[0])


def test_exudyn_frequencies_report_a_divergent_mode_as_nan(monkeypatch):
    # Exudyn's eigenvalues planted: w^2 = (2 pi f)^2 with f = 1, 2, ... Hz, one negative
    planted = [(2 * math.pi * f) ** 2 for f in (1.0, 2.0, 12.0, 12.5, 13.0, 13.5)] + [-(2 * math.pi * 3.0) ** 2]

    class FakeModel:
        def __init__(self, rv, with_sensors=True):
            self.mbs = type("Mbs", (), {"ComputeODE2Eigenvalues": staticmethod(lambda: (planted, None))})()

        def close(self):
            pass

    monkeypatch.setattr(ride_model, "_Model", FakeModel)
    f = ride_model.natural_frequencies(None)
    assert math.isnan(f[0])
    assert_allclose(f[1:], [1.0, 2.0, 12.0, 12.5, 13.0, 13.5], rtol=1e-12)


def test_a_car_with_a_divergent_mode_is_refused_not_simulated(monkeypatch):
    from rh_exudyn.errors import SpecError
    from rh_exudyn.sim import simulation

    rv = resolve(vehicle(), "kerb_2front")
    f_hz, shapes = linear.modes(rv)
    f_bad = f_hz.copy()
    f_bad[0] = np.nan  # as modes() reports a divergent mode
    monkeypatch.setattr(linear, "modes", lambda rv, kinematics="rxyz": (f_bad, shapes))
    with pytest.raises(SpecError, match="divergent mode"):
        simulation.check_time_step(rv, 1e-3)
