"""Resolved inputs of the handling metrics (METHOD section 4), one ballast at a time.

This module owns :class:`HandlingInputs`: every number the handling metrics use, read
from a :class:`~rh_exudyn.files.spec.Vehicle` and the
:class:`~rh_exudyn.mechanics.resolve.ResolvedVehicle` of one ballast (masses, CG, yaw
and roll inertia, roll axis and roll arm, per-axle roll stiffness and damping, static
tyre loads, steering ratio and test conditions), with the two inputs that need a
linearisation or a tyre law of their own: the energy-equivalent damping of a damper
curve (:func:`equivalent_damping`) and the unsprung CG heights
(:func:`unsprung_cg_heights`).  SI throughout; pure functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import Curve, Vehicle
from rh_exudyn.mechanics.resolve import ResolvedVehicle, resolve

__all__ = [
    "DAMPER_REFERENCE_VELOCITY",
    "HandlingInputs",
    "equivalent_damping",
    "handling_inputs",
    "unsprung_cg_heights",
]

#: Wheel-velocity amplitude (m/s) at which the damper curves are linearised for the roll
#: response (energy-equivalent viscous coefficient over one sinusoidal cycle, rebound
#: and compression halves).  0.1 m/s is the wheel velocity of a 1.2 deg roll oscillation
#: at 1.1 Hz on a 1.4 m track, the roll of a ~0.25 g test near the roll peak.
DAMPER_REFERENCE_VELOCITY = 0.1


def equivalent_damping(curve: Curve, velocity_amplitude: float = DAMPER_REFERENCE_VELOCITY) -> float:
    """Energy-equivalent viscous coefficient (N s/m) of a signed damper curve.

    For a sinusoidal velocity of amplitude ``V`` the linear damper ``c_eq`` dissipates
    the same energy per cycle as the curve: ``c_eq = [int_0^pi (F_reb(V sin t) +
    F_comp(V sin t)) sin t dt] / (pi V)`` with ``F_reb``, ``F_comp`` the force magnitudes
    of the extension and compression branches.  A linear curve ``F = c v`` gives ``c``.

    Parameters
    ----------
    curve : Curve
        x: extension velocity (m/s, > 0 rebound), y: force (N, > 0 tension), as
        :meth:`rh_exudyn.files.spec.Damper.wheel_curve` returns at the wheel.
    velocity_amplitude : float
        V (m/s), > 0.
    """
    if not velocity_amplitude > 0.0:
        raise SpecError(f"expected a damper reference velocity > 0 m/s, got {velocity_amplitude!r}",
                        key="damper_reference_velocity")
    theta = np.linspace(0.0, math.pi, 4001)
    v = velocity_amplitude * np.sin(theta)
    force = curve(v) - curve(-v)  # rebound magnitude + compression magnitude
    integrand = force * np.sin(theta)
    integral = float(np.sum((integrand[1:] + integrand[:-1]) * np.diff(theta)) / 2.0)
    return integral / (math.pi * velocity_amplitude)


@dataclass(frozen=True)
class HandlingInputs:
    """Everything the handling metrics use, resolved for one ballast (SI).

    Front/rear pairs are per axle unless the name says ``tyre``.  Geometry refers to the
    design position (the kerb condition of the vehicle file): roll centres are taken as
    fixed to the body, so static sag moves the CG and the roll axis together and leaves
    ``roll_arm`` unchanged.
    """

    ballast: str
    sprung_mass: float  # kg, kerb sprung mass + ballast (M of eqs. 4 and 10)
    total_mass: float  # kg, sprung + unsprung (M of eqs. 5 and 9)
    cg_to_front_axle: float  # m, a of the total-vehicle CG
    wheelbase: float  # m
    sprung_cg_to_front_axle: float  # m, a of the ballasted sprung CG
    sprung_cg_height: float  # m, ballasted sprung CG above the ground (design position)
    roll_axis_height_at_cg: float  # m, roll axis height below the sprung CG
    roll_arm: float  # m, H_r = sprung_cg_height - roll_axis_height_at_cg
    roll_stiffness_front: float  # N m/rad, (k_wheel + k_ar) t^2/2 (tyres in series if asked)
    roll_stiffness_rear: float  # N m/rad
    roll_damping_front: float  # N m s/rad, c t^2/2
    roll_damping_rear: float  # N m s/rad
    wheel_damping_front: float  # N s/m per corner, linearised wheel damper
    wheel_damping_rear: float  # N s/m
    roll_inertia_about_roll_axis: float  # kg m^2, J_x + M H_r^2 (sprung mass)
    yaw_inertia: float  # kg m^2, total vehicle (sprung + unsprung point masses) about the total CG
    tyre_load_front: float  # N, mean static load of a front tyre
    tyre_load_rear: float  # N
    axle_load_front: float  # N, static
    axle_load_rear: float  # N
    steering_ratio: float
    test_speed: float  # m/s
    test_radius: float  # m
    test_lateral_acceleration: float  # m/s^2
    tyres_in_roll_stiffness: bool = False
    damper_reference_velocity: float = DAMPER_REFERENCE_VELOCITY

    @property
    def roll_stiffness(self) -> float:
        """K_T, N m/rad."""
        return self.roll_stiffness_front + self.roll_stiffness_rear

    @property
    def roll_damping(self) -> float:
        """C_T, N m s/rad."""
        return self.roll_damping_front + self.roll_damping_rear

    @property
    def cg_to_rear_axle(self) -> float:
        """b of the total-vehicle CG, m."""
        return self.wheelbase - self.cg_to_front_axle


def _corner_vertical_rate(rv: ResolvedVehicle, i: int) -> float:
    """Tangent wheel rate (N/m) of corner ``i`` at its static position: spring, plus
    the jounce bumper or rebound stop when the static position already engages it."""
    cor = rv.corners[i]
    c = float(rv.static_travel[i])
    rate = cor.wheel_rate
    h = 1e-5
    if c > cor.bump_clearance_design:
        d = c - cor.bump_clearance_design
        rate += float(cor.bumper_curve(d + h) - cor.bumper_curve(max(d - h, 0.0))) / (d + h - max(d - h, 0.0))
    if -c > cor.rebound_clearance_design:
        d = -c - cor.rebound_clearance_design
        rate += float(cor.rebound_curve(d + h) - cor.rebound_curve(max(d - h, 0.0))) / (d + h - max(d - h, 0.0))
    return rate


def handling_inputs(vehicle: Vehicle, rv: ResolvedVehicle | None = None, *, ballast: str | None = None,
                    tyres_in_roll_stiffness: bool = False,
                    damper_reference_velocity: float = DAMPER_REFERENCE_VELOCITY) -> HandlingInputs:
    """Resolve the inputs of the handling metrics for one ballast.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle as read from its file.
    rv : ResolvedVehicle, optional
        ``resolve(vehicle, ballast)``; computed when not given.
    ballast : str, optional
        Ballast name, needed when ``rv`` is not given.
    tyres_in_roll_stiffness : bool
        If true, each axle's roll stiffness is the suspension's in series with the tyres'
        ``k_tyre t^2 / 2``; default false (springs and anti-roll only, METHOD 4.1).
    damper_reference_velocity : float
        Wheel-velocity amplitude (m/s) of the damper linearisation, see
        :func:`equivalent_damping`.
    """
    if rv is None:
        if ballast is None:
            raise SpecError("expected a resolved vehicle or a ballast name", key="ballast")
        rv = resolve(vehicle, ballast)
    L = rv.wheelbase
    m_s = rv.sprung_mass
    xs, ys, zs = rv.cg
    a_s = -xs

    # total vehicle: sprung mass + unsprung point masses at the wheel centres
    mu = np.array([c.unsprung_mass for c in rv.corners])
    wheel_xy = np.array([[c.position[0] + xs, c.position[1] + ys] for c in rv.corners])
    m_tot = m_s + float(mu.sum())
    x_tot = (m_s * xs + float(mu @ wheel_xy[:, 0])) / m_tot
    y_tot = (m_s * ys + float(mu @ wheel_xy[:, 1])) / m_tot
    yaw = (float(rv.inertia_tensor[2, 2]) + m_s * ((xs - x_tot) ** 2 + (ys - y_tot) ** 2)
           + float(mu @ ((wheel_xy[:, 0] - x_tot) ** 2 + (wheel_xy[:, 1] - y_tot) ** 2)))

    # roll axis: roll centres at the axles, interpolated at the sprung CG
    hf, hr = vehicle.front.roll_centre_height, vehicle.rear.roll_centre_height
    h_axis = hf + (hr - hf) * a_s / L
    roll_arm = zs - h_axis

    loads = np.asarray(rv.static_tyre_load, dtype=float)
    roll_k, roll_c, wheel_c = {}, {}, {}
    for k, axle in ((0, vehicle.front), (2, vehicle.rear)):
        t = axle.track
        k_wheel = 0.5 * (_corner_vertical_rate(rv, k) + _corner_vertical_rate(rv, k + 1))
        k_susp = (k_wheel + rv.corners[k].anti_roll_rate) * t * t / 2.0
        if tyres_in_roll_stiffness:
            k_tyre = rv.corners[k].tyre_rate * t * t / 2.0
            k_susp = k_susp * k_tyre / (k_susp + k_tyre)
        c_wheel = equivalent_damping(rv.corners[k].damper_curve, damper_reference_velocity)
        roll_k[axle.name] = k_susp
        wheel_c[axle.name] = c_wheel
        roll_c[axle.name] = c_wheel * t * t / 2.0

    tc = vehicle.test_conditions
    return HandlingInputs(
        ballast=rv.ballast, sprung_mass=m_s, total_mass=m_tot, cg_to_front_axle=-x_tot, wheelbase=L,
        sprung_cg_to_front_axle=a_s, sprung_cg_height=zs, roll_axis_height_at_cg=h_axis, roll_arm=roll_arm,
        roll_stiffness_front=roll_k["front"], roll_stiffness_rear=roll_k["rear"],
        roll_damping_front=roll_c["front"], roll_damping_rear=roll_c["rear"],
        wheel_damping_front=wheel_c["front"], wheel_damping_rear=wheel_c["rear"],
        roll_inertia_about_roll_axis=float(rv.inertia_tensor[0, 0]) + m_s * roll_arm**2,
        yaw_inertia=yaw,
        tyre_load_front=float(loads[0:2].mean()), tyre_load_rear=float(loads[2:4].mean()),
        axle_load_front=float(loads[0:2].sum()), axle_load_rear=float(loads[2:4].sum()),
        steering_ratio=vehicle.steering.ratio, test_speed=tc.speed, test_radius=tc.radius,
        test_lateral_acceleration=tc.lateral_acceleration,
        tyres_in_roll_stiffness=bool(tyres_in_roll_stiffness),
        damper_reference_velocity=float(damper_reference_velocity),
    )


def unsprung_cg_heights(vehicle: Vehicle, inputs: HandlingInputs,
                        unsprung_cg_height: float | None = None) -> tuple[float, float]:
    """Height (m) of the front and rear unsprung CGs above the ground: each axle's loaded
    tyre radius at its static load, ``free_radius - F_z / k_t`` (``F_z`` the mean static
    tyre load of the ballast, ``k_t`` the radial stiffness at the axle's pressure), or
    ``unsprung_cg_height`` (m) for both axles when given (an override).

    The unsprung mass is taken at the wheel centre (wheel, hub and brake dominate it)."""
    if unsprung_cg_height is not None:
        return float(unsprung_cg_height), float(unsprung_cg_height)
    return (vehicle.front.tyre.loaded_radius(inputs.tyre_load_front),
            vehicle.rear.tyre.loaded_radius(inputs.tyre_load_rear))


