"""The understeer gradient as a budget (METHOD 4.2, paper eqs. (5)-(8)), per ballast.

This module owns the steady-state cornering balance of the handling metrics: the tyre
state of each axle at its static load and lateral load transfer
(:class:`AxleTyreState`), the understeer gradient term by term with the effective
cornering stiffnesses that reproduce it (:func:`understeer_budget`,
:class:`UndersteerBudget`, the terms named in :data:`BUDGET_TERMS`) and the steering
sensitivities that follow from the gradient, eq. (8) (constant radius and constant
speed).  Rad per (m/s^2) inside; pure functions.  Derivation and sign conventions:
``docs/handling.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import Axle, Vehicle
from rh_exudyn.metrics.handling_inputs import HandlingInputs, unsprung_cg_heights
from rh_exudyn.metrics.roll_gradient import roll_gradient

__all__ = [
    "AxleTyreState",
    "BUDGET_TERMS",
    "UndersteerBudget",
    "steering_sensitivity_constant_radius",
    "steering_sensitivity_constant_speed",
    "understeer_budget",
]

#: Names of the understeer budget terms, in the order they are built (docs/handling.md).
BUDGET_TERMS = (
    "tyre_cornering",
    "lateral_load_transfer",
    "aligning_moment",
    "roll_camber",
    "roll_steer",
    "lateral_force_steer",
    "steering_compliance",
)


def steering_sensitivity_constant_radius(understeer: float, steering_ratio: float) -> float:
    """Eq. (8), constant-radius test: ``1 / (K r_dir)`` in (m/s^2) per rad of SWA.

    ``understeer`` is K in rad per (m/s^2).  ``inf`` for a neutral car; negative for an
    oversteering one (the constant-radius form then has no physical meaning).
    """
    return math.inf if understeer == 0.0 else 1.0 / (understeer * steering_ratio)


def steering_sensitivity_constant_speed(understeer: float, steering_ratio: float, wheelbase: float,
                                        speed: float) -> float:
    """Constant-speed steering sensitivity ``1 / ((L / V^2 + K) r_dir)`` in (m/s^2)/rad.

    ``understeer`` K in rad per (m/s^2), ``wheelbase`` L (m), ``speed`` V (m/s).  Finite
    for every car below its critical speed, neutral included (no pole at K = 0); NaN at
    or above an oversteering car's critical speed ``sqrt(L / -K)`` (no steady state).
    """
    den = (wheelbase / speed**2 + understeer) * steering_ratio
    return math.nan if den <= 0.0 else 1.0 / den


@dataclass(frozen=True)
class AxleTyreState:
    """Tyre quantities of one axle at the static load of a ballast (SI, per tyre unless
    ``axle``)."""

    static_load: float  # N per tyre
    load_transfer: float  # N, load moved from the inner to the outer tyre at the test a_y
    cornering_static: float  # N/rad, table value at the static load and the axle's pressure
    cornering_curvature: float  # N/rad per N^2, d^2C/dFz^2 of a quadratic fit of the table row
    cornering_axle_loaded: float  # N/rad, 2 C(Fz) + C'' dFz^2 at the test lateral acceleration
    aligning_static: float  # N m/rad per tyre at the static load
    camber_stiffness: float  # N/rad per tyre
    unsprung_cg_height: float  # m, height of the unsprung CG used in the load transfer


@dataclass(frozen=True)
class UndersteerBudget:
    """The understeer gradient term by term (rad per m/s^2; see :data:`BUDGET_TERMS`).

    ``effective_cornering_front/rear`` (N/rad per tyre) are the stiffnesses C' of
    eqs. (6)-(7): the bicycle model with them has exactly this understeer gradient, and
    eq. (9) uses them.  ``front_force``, ``rear_force`` (N per m/s^2) are the axle lateral
    forces, ``front_slip``, ``rear_slip`` (rad per m/s^2) the slip angles, ``front_steer``,
    ``rear_steer`` (rad per m/s^2, out of the turn) the compliance/kinematic steers.
    """

    terms: Mapping[str, float]
    effective_cornering_front: float
    effective_cornering_rear: float
    front: AxleTyreState
    rear: AxleTyreState
    front_force: float
    rear_force: float
    front_slip: float
    rear_slip: float
    front_steer: float
    rear_steer: float
    roll_gradient: float  # rad per m/s^2 used for roll steer and roll camber

    @property
    def total(self) -> float:
        """Understeer gradient K, rad per (m/s^2)."""
        return float(sum(self.terms.values()))


def _curvature(axle: Axle) -> float:
    """d^2 C / dFz^2 (N/rad per N^2) of a least-squares quadratic through the cornering
    table at the axle's pressure (0 with fewer than three load points)."""
    table = axle.tyre.cornering_stiffness
    loads = np.asarray(table.y, dtype=float)
    if loads.size < 3:
        return 0.0
    values = np.array([axle.tyre.cornering(float(fz)) for fz in loads])
    scale = float(loads.mean())
    c2 = np.polyfit(loads / scale, values, 2)[0]
    return float(2.0 * c2 / scale**2)


def _load_transfer(inp: HandlingInputs, vehicle: Vehicle, axle: Axle, a_y: float,
                   unsprung_cg_height: float, suspension_roll: float | None = None) -> float:
    """Lateral load transfer of one axle (N): elastic (roll moment shared in proportion
    to the roll stiffnesses, or ``K_phi,i phi_s,i`` for a given suspension roll per unit
    ``a_y``, which carries gravity's overturning moment), geometric (sprung axle load at
    the roll centre) and unsprung parts (``unsprung_cg_height``: this axle's, m)."""
    L = inp.wheelbase
    a_s = inp.sprung_cg_to_front_axle
    share = a_s / L if axle.name == "rear" else (L - a_s) / L
    k_axle = inp.roll_stiffness_front if axle.name == "front" else inp.roll_stiffness_rear
    if suspension_roll is None:
        elastic = inp.sprung_mass * inp.roll_arm * k_axle / inp.roll_stiffness
    else:
        elastic = k_axle * suspension_roll
    geometric = inp.sprung_mass * share * axle.roll_centre_height
    unsprung = 2.0 * axle.unsprung_mass * unsprung_cg_height
    return a_y * (elastic + geometric + unsprung) / axle.track


def _axle_state(inp, vehicle, axle, a_y, unsprung_cg_height, load_sensitivity, suspension_roll=None,
                table_secant=False) -> AxleTyreState:
    fz = inp.tyre_load_front if axle.name == "front" else inp.tyre_load_rear
    dfz = _load_transfer(inp, vehicle, axle, a_y, unsprung_cg_height, suspension_roll)
    c0 = axle.tyre.cornering(fz)
    c2 = _curvature(axle) if load_sensitivity else 0.0
    loaded = 2.0 * c0 + c2 * dfz * dfz
    if load_sensitivity and table_secant:  # the table itself at the two loads (clamped like it)
        loaded = axle.tyre.cornering(fz + dfz) + axle.tyre.cornering(fz - dfz)
    if loaded <= 0.0:
        raise SpecError(f"the {axle.name} axle's cornering stiffness vanishes with {dfz:.0f} N of lateral load "
                        f"transfer at the test lateral acceleration; check the tyre table's curvature",
                        file=vehicle.source or None, key=f"axles.{axle.name}.tyre.cornering_stiffness")
    return AxleTyreState(static_load=fz, load_transfer=dfz, cornering_static=c0, cornering_curvature=c2,
                         cornering_axle_loaded=loaded, aligning_static=axle.tyre.aligning(fz),
                         camber_stiffness=axle.tyre.camber_stiffness, unsprung_cg_height=unsprung_cg_height)


def understeer_budget(vehicle: Vehicle, inputs: HandlingInputs, *,
                      unsprung_cg_height: float | None = None,
                      load_sensitivity: bool = True, roll_axles=None) -> UndersteerBudget:
    """Understeer gradient as a budget (METHOD 4.2), per unit lateral acceleration.

    Steady state, linear in ``a_y`` (all quantities per m/s^2):

    * axle forces from the force balance and the yaw balance with the tyres' aligning
      moments, ``F_f + F_r = M`` and ``a F_f - b F_r - A_f alpha_f - A_r alpha_r = 0``;
    * tyre law ``F_i = C_i alpha_i - Cg_i gamma_i phi'`` (camber thrust lost to roll
      camber ``gamma_i``), ``C_i`` the axle stiffness at the static loads reduced by the
      lateral load transfer at the test lateral acceleration (secant stiffness);
    * steer out of the turn ``s_i = eps_i phi' + lambda_i F_i + tau_i A_i alpha_i``
      (front: ``tau_f`` plus the steering column's compliance);
    * ``K = alpha_f - alpha_r + s_f - s_r``.

    Parameters
    ----------
    vehicle : Vehicle
        For the tyre tables, compliances and steering.
    inputs : HandlingInputs
        From :func:`handling_inputs` for the same vehicle.
    unsprung_cg_height : float, optional
        Unsprung CG height (m) of both axles for the load transfer, an override; default
        each axle's loaded tyre radius at its static load (:func:`unsprung_cg_heights`).
    load_sensitivity : bool
        If false, the lateral load transfer term is omitted (``C_i`` at the static loads).
    roll_axles : tuple, optional
        ``(phi_s,f, phi_s,r, phi_t,f, phi_t,r)``: suspension and tyre roll per axle (rad
        per m/s^2) of the compliant roll model; roll steer then follows each axle's
        suspension roll and roll camber ``gamma phi_s + phi_t`` (camber to the ground), the
        elastic load transfer is ``K_phi,i phi_s,i`` (gravity's moment included) and the
        loaded axle stiffness is the table at the two wheel loads, ``C(F + dF) + C(F - dF)``
        (clamped like the table), instead of the quadratic fit's secant.
        Default: eq. (4)'s roll gradient for both, no tyre roll, the quadratic secant.
    """
    a_y = inputs.test_lateral_acceleration
    sus = (None, None) if roll_axles is None else roll_axles[:2]
    h_u = dict(zip(("front", "rear"), unsprung_cg_heights(vehicle, inputs, unsprung_cg_height)))
    fr = _axle_state(inputs, vehicle, vehicle.front, a_y, h_u["front"], load_sensitivity, sus[0],
                     table_secant=roll_axles is not None)
    rr = _axle_state(inputs, vehicle, vehicle.rear, a_y, h_u["rear"], load_sensitivity, sus[1],
                     table_secant=roll_axles is not None)
    M, L = inputs.total_mass, inputs.wheelbase
    a, b = inputs.cg_to_front_axle, inputs.cg_to_rear_axle
    phi = roll_gradient(inputs.sprung_mass, inputs.roll_arm, inputs.roll_stiffness)
    psf, psr, ptf, ptr = (phi, phi, 0.0, 0.0) if roll_axles is None else roll_axles
    cf0, cr0 = 2.0 * fr.cornering_static, 2.0 * rr.cornering_static
    cf, cr = fr.cornering_axle_loaded, rr.cornering_axle_loaded
    af, ar = 2.0 * fr.aligning_static, 2.0 * rr.aligning_static
    cpf, cpr = vehicle.front.compliance, vehicle.rear.compliance
    gf = 2.0 * fr.camber_stiffness * (cpf.roll_camber * psf + ptf)
    gr = 2.0 * rr.camber_stiffness * (cpr.roll_camber * psr + ptr)
    pf, pr = af / cf, ar / cr  # pneumatic trails, m

    mf, mr = M * b / L, M * a / L
    k_tyre = mf / cf0 - mr / cr0
    k_loaded = mf / cf - mr / cr
    ff_p = M * (b + pr) / (L - pf + pr)
    k_align = ff_p / cf - (M - ff_p) / cr
    ff = (M * (b + pr) + pf * gf + pr * gr) / (L - pf + pr)
    fr_force = M - ff
    alpha_f, alpha_r = (ff + gf) / cf, (fr_force + gr) / cr
    col = vehicle.steering.column_compliance
    roll_steer = cpf.roll_steer * psf - cpr.roll_steer * psr
    force_steer = cpf.lateral_force_steer * ff - cpr.lateral_force_steer * fr_force
    steer_comp = (cpf.aligning_torque_steer + col) * af * alpha_f - cpr.aligning_torque_steer * ar * alpha_r
    terms = {
        "tyre_cornering": k_tyre,
        "lateral_load_transfer": k_loaded - k_tyre,
        "aligning_moment": k_align - k_loaded,
        "roll_camber": (alpha_f - alpha_r) - k_align,
        "roll_steer": roll_steer,
        "lateral_force_steer": force_steer,
        "steering_compliance": steer_comp,
    }
    s_f = cpf.roll_steer * psf + cpf.lateral_force_steer * ff + (cpf.aligning_torque_steer + col) * af * alpha_f
    s_r = cpr.roll_steer * psr + cpr.lateral_force_steer * fr_force + cpr.aligning_torque_steer * ar * alpha_r
    k_front, k_rear = alpha_f + s_f, alpha_r + s_r
    for name, k_axle in (("front", k_front), ("rear", k_rear)):
        if k_axle <= 0.0:
            raise SpecError(f"the {name} axle's compliances cancel its slip (net {k_axle:.3g} rad per m/s^2); "
                            f"no positive effective cornering stiffness exists", file=vehicle.source or None,
                            key=f"axles.{name}.compliance")
    return UndersteerBudget(
        terms=terms,
        effective_cornering_front=mf / k_front / 2.0, effective_cornering_rear=mr / k_rear / 2.0,
        front=fr, rear=rr, front_force=ff, rear_force=fr_force, front_slip=alpha_f, rear_slip=alpha_r,
        front_steer=s_f, rear_steer=s_r, roll_gradient=phi)


