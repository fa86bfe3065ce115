"""Steady-state roll gradient (METHOD 4.1, paper eq. (4)), per ballast.

This module owns the body's roll per unit lateral acceleration: eq. (4),
``M H_r / K_T`` (suspension only, :func:`roll_gradient`), its variant with gravity's
overturning moment (:func:`roll_gradient_with_gravity`), and the body-to-ground model
with the tyres' vertical compliance (:func:`roll_gradient_compliant`), whose inputs for
one ballast come from :func:`compliant_roll_inputs` (the roll centres migrating with the
static sag, :func:`compliant_roll_arm`).  Rad per (m/s^2) inside; pure functions.
"""

from __future__ import annotations

import math

import numpy as np

from rh_exudyn.files.spec import Vehicle
from rh_exudyn.mechanics.resolve import ResolvedVehicle
from rh_exudyn.metrics.handling_inputs import HandlingInputs, unsprung_cg_heights
from rh_exudyn.units import G

__all__ = [
    "compliant_roll_arm",
    "compliant_roll_inputs",
    "roll_gradient",
    "roll_gradient_compliant",
    "roll_gradient_with_gravity",
]


def roll_gradient(sprung_mass: float, roll_arm: float, roll_stiffness: float) -> float:
    """Roll gradient of eq. (4), ``M H_r / K_T`` in rad per (m/s^2).

    Parameters
    ----------
    sprung_mass : float
        Sprung mass M (kg).
    roll_arm : float
        CG height above the roll axis H_r (m).
    roll_stiffness : float
        Total roll stiffness K_T (N m/rad).

    Returns
    -------
    float
        Body roll (rad, out of the turn) per m/s^2 of lateral acceleration; times
        ``g`` it is the paper's ``M g H_r / K_T`` in rad/g.
    """
    return sprung_mass * roll_arm / roll_stiffness


def roll_gradient_with_gravity(sprung_mass: float, roll_arm: float, roll_stiffness: float,
                               gravity: float = G) -> float:
    """Roll gradient with gravity's overturning moment, ``M H_r / (K_T - M g H_r)``.

    Same units as :func:`roll_gradient`, signed (negative when the roll axis is above
    the CG: the body leans into the turn); NaN when the roll stiffness does not exceed
    ``M g H_r`` (no static roll equilibrium exists).
    """
    net = roll_stiffness - sprung_mass * gravity * roll_arm
    return math.nan if net <= 0.0 else sprung_mass * roll_arm / net


def roll_gradient_compliant(sprung_mass: float, roll_arm: float, roll_stiffness_axles, tyre_roll_stiffness_axles,
                            axle_moments, axle_weight_moments=(0.0, 0.0), gravity: float = G, full: bool = False):
    """Body-to-ground roll gradient with tyre vertical compliance and gravity (rad per m/s^2).

    The body rolls ``phi`` against the ground; each axle's tyres roll ``phi_t,i`` and its
    suspension ``phi - phi_t,i``.  Per unit ``a_y``:

    * body about the roll axis: ``sum K_i (phi - phi_t,i) = M_s H_r (1 + g phi)``;
    * tyres of axle i: ``K_t,i phi_t,i = K_i (phi - phi_t,i) + G_i + g W_i phi_t,i``,

    with ``K_i`` the suspension roll stiffness, ``K_t,i = k_t t^2 / 2`` the tyres' roll
    stiffness, ``G_i`` the axle's geometric and unsprung overturning moment per unit
    ``a_y`` (``M_s,i h_i + 2 m_u,i h_u,i``, ``h_u,i`` the axle's loaded tyre radius) and
    ``W_i`` (kg m) the sprung axle mass times its roll-centre height (gravity's moment as
    the axle rolls on its tyres).  The result is signed: a roll axis above the CG
    (``H_r < 0``) gives a negative gradient, the body leaning into the turn.  NaN (every
    entry with ``full``) when the system has no stable solution (its matrix is not
    positive definite: gravity's overturning moment exceeds the roll stiffness).  With
    ``full``, ``(phi, phi_t,f, phi_t,r)``.
    """
    kf, kr = roll_stiffness_axles
    tf, tr = tyre_roll_stiffness_axles
    gf, gr = axle_moments
    wf, wr = axle_weight_moments
    mh = sprung_mass * roll_arm
    A = np.array([[kf + kr - mh * gravity, -kf, -kr],
                  [-kf, tf + kf - gravity * wf, 0.0],
                  [-kr, 0.0, tr + kr - gravity * wr]])
    rhs = np.array([mh, gf, gr])
    unstable = (math.nan,) * 3 if full else math.nan
    try:
        sol = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return unstable
    # A is symmetric: a stable roll equilibrium needs it positive definite
    if not np.all(np.isfinite(sol)) or np.any(np.linalg.eigvalsh(A) <= 0.0):
        return unstable
    if full:
        return tuple(float(x) for x in sol)
    return float(sol[0])


def compliant_roll_arm(vehicle: Vehicle, rv: ResolvedVehicle, inp: HandlingInputs) -> float:
    """Roll arm (m) at the ballast's static position when each roll centre migrates like
    the swing arm that gives the axle's roll camber ``gamma``: an axle whose body drops
    ``d`` (static sag and tyre deflection) lowers its roll centre by ``(1 - gamma) d``
    while the CG drops with the body (``gamma = 1`` keeps the roll centre on the ground's
    scale, ``gamma = 0`` moves it with the body)."""
    corner_z, _ = rv.corner_kinematics(rv.q_static)
    L, a_s = inp.wheelbase, inp.sprung_cg_to_front_axle
    rc = []
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        drop = -0.5 * float(corner_z[k] + corner_z[k + 1])
        rc.append(axle.roll_centre_height - (1.0 - axle.compliance.roll_camber) * drop)
    h_axis = rc[0] + (rc[1] - rc[0]) * a_s / L
    return inp.sprung_cg_height + float(rv.q_static[0]) - h_axis


def compliant_roll_inputs(vehicle: Vehicle, rv: ResolvedVehicle, inp: HandlingInputs,
                          unsprung_cg_height: float | None = None):
    """Arguments of :func:`roll_gradient_compliant` for one ballast (per axle front, rear);
    ``unsprung_cg_height`` (m) overrides both axles' unsprung CG heights
    (:func:`~rh_exudyn.metrics.handling_inputs.unsprung_cg_heights`)."""
    L, a_s = inp.wheelbase, inp.sprung_cg_to_front_axle
    share = {"front": (L - a_s) / L, "rear": a_s / L}
    h_u = dict(zip(("front", "rear"), unsprung_cg_heights(vehicle, inp, unsprung_cg_height)))
    tyre_k, moments, weights = [], [], []
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        t = axle.track
        tyre_k.append(0.5 * (rv.corners[k].tyre_rate + rv.corners[k + 1].tyre_rate) * t * t / 2.0)
        ms_h = inp.sprung_mass * share[axle.name] * axle.roll_centre_height
        moments.append(ms_h + 2.0 * axle.unsprung_mass * h_u[axle.name])
        weights.append(ms_h)
    return (inp.sprung_mass, compliant_roll_arm(vehicle, rv, inp), (inp.roll_stiffness_front, inp.roll_stiffness_rear),
            tuple(tyre_k), tuple(moments), tuple(weights))
