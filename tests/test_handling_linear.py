"""The Exudyn handling model linearised by Exudyn (``handling_model.linearized_system``,
``mbs.ComputeLinearizedSystem``) against the bicycle model, without time stepping.

Reference: the linear bicycle model written in the model's own coordinates (global y of
the sprung CG and yaw psi, small angles, straight running at V).  The slip angles at the
axles are ``alpha_f = (y' - V psi + a_s psi') / V`` and ``alpha_r = (y' - V psi - b_s psi') / V``
(``a_s``, ``b_s``: sprung CG to the axles), the axle forces ``-2 C alpha``, so

    D = [[2 (C_f + C_r) / V,        2 (a_s C_f - b_s C_r) / V],
         [2 (a_s C_f - b_s C_r) / V, 2 (a_s^2 C_f + b_s^2 C_r) / V]]
    K = [[0, -2 (C_f + C_r)], [0, -2 (a_s C_f - b_s C_r)]]

(the lateral position is ignorable: a zero column).  The characteristic polynomial of the
2 x 2 blocks, divided by s^2 (y and psi are both ignorable), must have the roots of the
denominator of :func:`rh_exudyn.metrics.handling.bicycle_polynomials` (total mass, yaw
inertia about the total CG).  Agreement measured with exudyn 1.13.6: D and K blocks within
4.1e-4 (the contact points sit at the loaded tyre radius below the wheel centres and the
static pitch tilts the axles), the mode roots within 3e-4.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import handling as hd
from rh_exudyn.sim import handling_model as hm

from test_handling_sim import C_FRONT, C_REAR, limiting_vehicle

Y, YAW = hm.COORDINATES.index("y"), hm.COORDINATES.index("yaw")
SPEEDS = (15.0, 27.0)


@lru_cache(maxsize=None)
def _case(speed: float):
    veh = limiting_vehicle()
    rv = resolve(veh, "kerb_2front")
    return veh, rv, hd.handling_inputs(veh, rv), hm.linearized_system(veh, rv, speed)


def _blocks(M, K, D):
    idx = np.ix_([Y, YAW], [Y, YAW])
    return M[idx], K[idx], D[idx]


@pytest.mark.parametrize("speed", SPEEDS)
def test_lateral_and_yaw_blocks_are_the_bicycle_models(speed):
    veh, rv, inp, (M, K, D) = _case(speed)
    a_s = inp.sprung_cg_to_front_axle
    b_s = inp.wheelbase - a_s
    cf, cr = C_FRONT, C_REAR
    y_ = 2 * (cf + cr)
    n_ = 2 * (a_s * cf - b_s * cr)
    q_ = 2 * (a_s**2 * cf + b_s**2 * cr)
    M2, K2, D2 = _blocks(M, K, D)
    scale_d = q_ / speed
    assert_allclose(D2, np.array([[y_, n_], [n_, q_]]) / speed, rtol=0.0, atol=1e-3 * scale_d)
    assert_allclose(K2, [[0.0, -y_], [0.0, -n_]], rtol=0.0, atol=1e-3 * y_)
    # the lateral position is ignorable in every row of the full system (measured: 1.5 N/m
    # of finite-difference noise against 1.7e5)
    assert np.max(np.abs(K[:, Y])) < 2e-5 * y_
    # mass: the total mass in translation; about the sprung CG, the total yaw inertia moved
    # by the parallel-axis term (carrier inertias add 4 x 2 m_u (0.12 m)^2 = 0.23 kg m^2)
    d = inp.cg_to_front_axle - a_s
    assert M2[0, 0] == pytest.approx(inp.total_mass, rel=1e-9)
    assert M2[1, 1] == pytest.approx(inp.yaw_inertia + inp.total_mass * d * d, rel=5e-4)


@pytest.mark.parametrize("speed", SPEEDS)
def test_lateral_yaw_modes_are_the_bicycle_models(speed):
    veh, rv, inp, (M, K, D) = _case(speed)
    M2, K2, D2 = _blocks(M, K, D)
    # det(M2 s^2 + D2 s + K2) as a polynomial in s (degree 4), from its values on a circle
    s = np.exp(2j * np.pi * np.arange(8) / 8) * 10.0
    vals = [np.linalg.det(M2 * sk**2 + D2 * sk + K2) for sk in s]
    coef = np.polyfit(s, vals, 4)
    all_roots = np.roots(coef)
    by_size = all_roots[np.argsort(np.abs(all_roots))]
    _, den = hd.bicycle_polynomials(inp.total_mass, inp.yaw_inertia, inp.cg_to_front_axle, inp.wheelbase,
                                    C_FRONT, C_REAR, speed)
    ref = np.roots(den)
    ref = ref[np.argsort(ref.imag)]
    assert np.all(ref.real < 0)  # the understeering car is stable
    # two roots at s = 0 (y and psi ignorable; numerically within 1e-4 of the modes' size)
    assert np.max(np.abs(by_size[:2])) < 1e-4 * np.min(np.abs(ref))
    modes = by_size[2:][np.argsort(by_size[2:].imag)]
    assert_allclose(modes, ref, rtol=2e-3)


def test_the_linearisation_sees_the_cornering_stiffness():
    # a planted change: the rear axle's cornering stiffness doubled doubles its D and K terms
    import dataclasses as dc

    from rh_exudyn.files.spec import Table2D

    veh, rv, inp, (M, K, D) = _case(27.0)
    t = veh.rear.tyre
    stiff = Table2D(t.cornering_stiffness.x, t.cornering_stiffness.y,
                    tuple(tuple(2 * v for v in row) for row in t.cornering_stiffness.values))
    veh2 = dc.replace(veh, rear=dc.replace(veh.rear, tyre=dc.replace(t, cornering_stiffness=stiff)))
    M2, K2, D2 = hm.linearized_system(veh2, resolve(veh2, "kerb_2front"), 27.0)
    # K_y,psi = -2 (C_f + C_r): the change is -2 C_r
    assert K2[Y, YAW] - K[Y, YAW] == pytest.approx(-2 * C_REAR, rel=2e-3)
    assert math.isclose(M2[Y, Y], M[Y, Y], rel_tol=1e-12)
