"""The Exudyn full-vehicle handling model: the handling side of the simulation layer.

One ``ObjectKinematicTree`` on one ``NodeGenericODE2`` with 14 minimal coordinates and
no constraints:

=====  ===========================================================================
q      meaning
=====  ===========================================================================
0-2    x, y, z of the ballasted sprung CG (global, m; prismatic joints)
3-5    yaw, pitch, roll of the body (rad; joints about z, y', x'' in that order, so
       they are the ISO 8855 vehicle angles; roll positive left side up)
6-9    swing-arm angle FL, FR, RL, RR (rad, positive in jounce)
10-13  steer angle of each wheel carrier FL, FR, RL, RR (rad, positive to the left)
=====  ===========================================================================

Geometry.  Each corner's wheel carrier hangs on a swing arm hinged at the corner's
instant centre.  The instant centre lies on the line from the contact patch through the
axle's roll centre (so the roll centre sits at the file's height and lateral load
transfer and jacking come out of the geometry), at the lateral distance
``l = t / (2 (1 - gamma))`` from the wheel, which gives the file's roll camber
``gamma`` (camber to the ground per rad of roll).  The hinge axis is tilted in side view
by ``atan(eps / (1 - gamma))`` so that roll steers the wheels by the file's roll steer
``eps`` (out of the turn per rad of roll).  The steer joint of each carrier is a
torsional spring about a vertical kingpin ahead of the wheel centre: stiffness
``1 / (2 (tau + kappa))`` and mechanical trail ``lambda / (tau + kappa)`` reproduce the
file's aligning-torque (``tau``, plus the column's ``kappa`` at the front) and
lateral-force (``lambda``) compliance steer of the axle for a symmetric load (the
axle's compliances are per N m / N of the *axle*, so each wheel gets twice them).  The
front springs are wound up by the road-wheel angle ``delta_sw / r_dir``; the rear ones
hold zero.

Force laws, each a scalar connector with a compiled symbolic law (the tree's own force
function cannot be symbolic: symbolic vectors of 8 or more entries crash exudyn 1.13.6):

* suspension: a ``CoordinateSpringDamper`` on each arm angle carrying the ride model's
  law at the wheel (spring with its kerb preload, bilinear damper curve, jounce bumper,
  rebound stop; ``rh_exudyn.mechanics.resolve``), referred to the arm through its lever;
* anti-roll: a plain ``CoordinateSpringDamper`` between the left and right arm angles;
* steer joints: a ``CoordinateSpringDamper`` per carrier (spring to the commanded
  angle, small damper);
* tyres: an ``ObjectConnectorRigidBodySpringDamper`` from the wheel centre to the
  ground with a closed-form law: unilateral vertical spring and damper on the wheel
  centre's height, slip angle at the contact point, ``F_y = -C(F_z) alpha - C_g gamma``
  with ``C(F_z)`` the cornering-stiffness table at the axle's pressure (clamped like
  the table, falling to zero below a tenth of its first load), aligning moment ``A(F_z) alpha``,
  optional saturation ``F_y = F_lin mu F_z / sqrt((mu F_z)^2 + F_lin^2)``; forces act at
  the contact point (overturning moment about the wheel centre included);
* forward speed: a force ``-g_v M (u - V)`` along the body's x axis at the CG.

The steering-wheel angle is fed per step (at the step's end time) through a named
symbolic parameter.  Every run builds a fresh ``SystemContainer``, writes no files and
returns named time histories (SI) at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.mechanics.resolve import ResolvedVehicle
from rh_exudyn.files.spec import CORNERS, Vehicle
from rh_exudyn.sim.exudyn_model import (ExudynModel, check_finite, check_rows, console_reason,
                                        points_expr as _curve_expr, real as _r, simulation_settings)
from rh_exudyn.sim.exudyn_model import exudyn_version  # noqa: F401 - this module's API too

_esym = exu.symbolic

#: names of the 14 coordinates, in order
COORDINATES = ("x", "y", "z", "yaw", "pitch", "roll") + tuple(f"arm_{c}" for c in CORNERS) + tuple(
    f"steer_{c}" for c in CORNERS)
_CHASSIS = 5  # link index of the body (roll link)

#: smallest steer compliance (rad per N m per wheel) used for a carrier; a file with no
#: steer compliance gets this (a 1e5 N m/rad steer spring)
MIN_STEER_COMPLIANCE = 1.0 / (2.0 * 1e5)
#: smallest |1 - roll camber| the swing arm is built with: a roll camber of 1 (the wheel
#: stays parallel to the body, a trailing arm or equal parallel wishbones) puts the instant
#: centre at infinity, which a swing arm cannot have, and arms longer than t / 0.1 (14 m on
#: a 1.4 m track) make the run ill-conditioned (measured on the bundled car: roll camber
#: 0.99 and 0.995 gave roll gradients of 3.2 and 2.1 deg/g against 5.7 analytic, 1.0
#: stopped the solver; 0.95 agrees within 1 %).  A file's roll camber within 0.05 of 1 is
#: built as 1 -+ 0.05: the camber to the ground changes by at most 0.05 rad per rad of roll
#: (0.004 deg/g of understeer on the bundled car); the roll centre is kept exactly.
MIN_ONE_MINUS_ROLL_CAMBER = 0.05
#: sideslip (rad) of the sprung CG beyond the path's kinematic sideslip (``atan(b r / u)``,
#: b the CG-to-rear-axle distance: what the CG has on a slow turn with no tyre slip) at
#: which a run is a spin: 0.35 rad (20 deg) is a rear slip angle far past any passenger-car
#: tyre's peak (4-8 deg), so the car is spinning, not cornering.  The one spin threshold
#: of the handling tests (``metrics.virtual_tests`` is given it by ``study.correlate``).
MAX_SIDESLIP = 0.35


@dataclass(frozen=True)
class HandlingModelOptions:
    """Modelling choices of the handling model (SI).

    ``wheel_centre_height``: wheel-centre height at the kerb design position (m).
    ``None`` (the default): each corner's from its tyre, the file's ``free_radius``
    minus the tyre's deflection at the design position, so the tyre law's free radius is
    the file's ``free_radius`` (:func:`corner_heights`).  A number sets it for the four
    corners (each tyre's free radius is then that height plus its design deflection).
    ``friction_coefficient``: ``None`` for linear tyres (the default: the analytic
    metrics are linear), else the saturation law's ``mu``.
    ``speed_gain``: gain of the speed controller, 1/s (force ``-g_v M (u - V)``).
    ``steer_damping_ratio``: damping ratio of each carrier's steer mode.
    ``carrier_radius_of_gyration``: radius of gyration (m) of each wheel carrier about
    its three axes (wheel, tyre, hub, brake).
    ``camber_thrust``: include the tyres' camber thrust.
    """

    wheel_centre_height: float | None = None
    friction_coefficient: float | None = None
    speed_gain: float = 10.0
    steer_damping_ratio: float = 0.7
    carrier_radius_of_gyration: float = 0.12
    camber_thrust: bool = True


@dataclass(frozen=True)
class HandlingSolver:
    """Generalized-alpha settings of the handling runs (chosen by measured convergence,
    docs/handling.md)."""

    time_step: float = 0.01
    newton_relative_tolerance: float = 1e-4
    newton_absolute_tolerance: float = 1e-2  # N, N m: the residual of a quiet car
    spectral_radius: float = 0.8

    def to_dict(self) -> dict:
        return {"integrator": "generalized-alpha", "time_step": self.time_step,
                "newton_relative_tolerance": self.newton_relative_tolerance,
                "newton_absolute_tolerance": self.newton_absolute_tolerance,
                "spectral_radius": self.spectral_radius}


@dataclass(frozen=True)
class SpeedRamp:
    """A linear speed ramp of the speed controller: the target speed is the run's speed
    until ``start`` (s), then rises at ``acceleration`` (m/s^2) for ``duration`` (s) and
    holds; the controller adds the feed-forward force ``M acceleration`` while it rises."""

    acceleration: float
    start: float
    duration: float


@dataclass(frozen=True)
class PathDriver:
    """Path-following driver of the constant-radius run (ISO 4138, constant radius).

    Two loops, evaluated once per step from the body's state at the step's start and fed
    to the front carriers through the road-wheel-angle parameter (zero-order hold):

    * path loop: the curvature demand that makes the radial path error ``e`` (CG distance
      from the circle's centre minus R, positive outside) obey
      ``e'' + 2 zeta_p w_p e' + w_p^2 e = 0``:
      ``kappa_d = 1/rho + (w_p^2 e - 2 zeta_p w_p V sin(chi - theta)) / V^2``, with
      ``rho`` the CG's distance from the centre, ``chi`` the course angle of the CG's
      velocity, ``theta`` the path tangent's angle and ``V`` the CG's speed;
    * yaw-rate loop: road-wheel angle ``delta = L kappa_d + I`` (the Ackermann angle of
      the demanded curvature) with ``I' = w_i L (kappa_d - r / V)`` (``r`` the yaw rate):
      the integrator finds the understeer part ``K a_y`` without knowing the car.

    ``path_frequency`` ``w_p`` (rad/s), ``path_damping`` ``zeta_p``, ``yaw_rate_gain``
    ``w_i`` (1/s).  The steering-wheel angle is limited to ``max_steering_wheel_angle``
    (rad; the integrator holds while limited).
    """

    path_frequency: float = 1.0
    path_damping: float = 1.0
    yaw_rate_gain: float = 4.0
    max_steering_wheel_angle: float = 2.0 * math.pi

    def to_dict(self) -> dict:
        return {"law": "path loop to a curvature demand, integral yaw-rate loop on the road-wheel angle",
                "path_frequency_rad_per_s": self.path_frequency, "path_damping_ratio": self.path_damping,
                "yaw_rate_gain_per_s": self.yaw_rate_gain,
                "max_steering_wheel_angle": self.max_steering_wheel_angle}


@dataclass(frozen=True)
class CornerGeometry:
    """Geometry of one corner in the body frame (from the ballasted sprung CG, m)."""

    wheel_centre: tuple[float, float, float]
    instant_centre: tuple[float, float, float]
    arm_axis: tuple[float, float, float]  # unit vector of the hinge; rotation + = jounce
    lever: float  # m of vertical wheel travel per rad of arm angle
    steer_stiffness: float  # N m/rad
    steer_damping: float  # N m s/rad
    trail: float  # m, kingpin ahead of the wheel centre


def load_curve(table_row_loads, values) -> tuple[list[float], list[float]]:
    """Breakpoints of a tyre property over vertical load: the table's points, clamped
    beyond both ends as the table is, except that below a tenth of its first load the
    property falls linearly to zero (an unloaded tyre makes no force)."""
    loads = [float(v) for v in table_row_loads]
    vals = [float(v) for v in values]
    xs = [0.0, 0.1 * loads[0]] + loads + [loads[-1] + 1e5]
    ys = [0.0, vals[0]] + vals + [vals[-1]]
    if loads[0] <= 0.0:
        xs, ys = loads + [loads[-1] + 1e5], vals + [vals[-1]]
    return xs, ys


def tyre_load_curves(axle) -> tuple[tuple[list, list], tuple[list, list]]:
    """(cornering N/rad, aligning N m/rad) breakpoints over load at the axle's pressure."""
    tyre = axle.tyre
    cl = tyre.cornering_stiffness.y
    al = tyre.aligning_stiffness.y
    return (load_curve(cl, [tyre.cornering(f) for f in cl]),
            load_curve(al, [tyre.aligning(f) for f in al]))


def corner_heights(vehicle: Vehicle, rv: ResolvedVehicle, i: int,
                   options: HandlingModelOptions) -> tuple[float, float]:
    """``(wheel-centre height at the kerb design position, tyre free radius)`` of corner
    ``i``, m.  By default from the tyre: the free radius is the file's ``free_radius``
    and the wheel centre sits the design tyre deflection ``(preload + m_u g) / k_t``
    below it; ``options.wheel_centre_height`` sets the height instead (the free radius is
    then the height plus the deflection).  The tyre law's compression is
    ``free radius - wheel-centre height``, so it carries the design load at the design
    position either way."""
    axle = vehicle.front if i < 2 else vehicle.rear
    deflection = rv.corners[i].tyre_deflection_design
    if options.wheel_centre_height is not None:
        height = float(options.wheel_centre_height)
        return height, height + deflection
    radius = axle.tyre.free_radius
    height = radius - deflection
    if not height > 0.0:
        raise SpecError(f"the {axle.name} tyre's deflection at the design position, {deflection * 1e3:.4g} mm, "
                        f"is not less than its free radius, {radius * 1e3:.4g} mm (check the radial stiffness "
                        f"and the radius)", file=vehicle.source or None, key=f"axles.{axle.name}.tyre.free_radius")
    return height, radius


def corner_geometry(vehicle: Vehicle, rv: ResolvedVehicle, i: int,
                    options: HandlingModelOptions) -> CornerGeometry:
    """Swing-arm geometry, steer compliance and trail of corner ``i`` (see module doc)."""
    axle = vehicle.front if i < 2 else vehicle.rear
    side = 1.0 if i % 2 == 0 else -1.0  # left +1
    t = axle.track
    cg = rv.cg
    hw = corner_heights(vehicle, rv, i, options)[0]
    gamma = axle.compliance.roll_camber
    eps = axle.compliance.roll_steer
    one_minus = 1.0 - gamma
    if abs(one_minus) < MIN_ONE_MINUS_ROLL_CAMBER:
        one_minus = math.copysign(MIN_ONE_MINUS_ROLL_CAMBER, one_minus if one_minus != 0 else 1.0)
    length = t / (2.0 * one_minus)  # lateral distance wheel -> instant centre (negative: outboard)
    beta = math.atan(eps / one_minus)
    x_axle = 0.0 if i < 2 else -vehicle.wheelbase
    y_wheel = side * t / 2.0
    y_ic = y_wheel - side * length
    z_ic = axle.roll_centre_height * length / (t / 2.0)
    wc = (x_axle - cg[0], y_wheel - cg[1], hw - cg[2])
    ic = (x_axle - cg[0], y_ic - cg[1], z_ic - cg[2])
    axis = (side * math.cos(beta), 0.0, side * math.sin(beta))
    # lever: vertical wheel-centre motion per rad, (axis x r)_z = a_x r_y (a_y = 0), r = wheel - IC
    lever = axis[0] * (wc[1] - ic[1])
    tau = axle.compliance.aligning_torque_steer + (vehicle.steering.column_compliance if i < 2 else 0.0)
    lam = axle.compliance.lateral_force_steer
    per_wheel = max(2.0 * tau, 2.0 * MIN_STEER_COMPLIANCE)
    k = 1.0 / per_wheel
    trail = 2.0 * lam * k  # steer per N of wheel force = trail / k = 2 lambda
    inertia_z = axle.unsprung_mass * options.carrier_radius_of_gyration**2 * 2.0
    c = 2.0 * options.steer_damping_ratio * math.sqrt(k * (inertia_z + axle.unsprung_mass * trail**2))
    return CornerGeometry(wheel_centre=wc, instant_centre=ic, arm_axis=axis, lever=float(lever),
                          steer_stiffness=k, steer_damping=c, trail=trail)


def _rot_to(axis) -> np.ndarray:
    """A rotation matrix whose x column is ``axis`` (a unit vector in the x-z plane)."""
    ax, _, az = axis
    # R e_x = axis; y stays y
    return np.array([[ax, 0.0, -az], [0.0, 1.0, 0.0], [az, 0.0, ax]])


# --------------------------------------------------------------------------------------
# symbolic laws
# --------------------------------------------------------------------------------------
def _suspension_law(corner, lever: float):
    pre, kw = _r(corner.preload), _r(corner.wheel_rate)
    bc, rc = _r(corner.bump_clearance_design), _r(corner.rebound_clearance_design)
    lv = _r(lever)
    zero = _r(0.0)
    bx, by = corner.bumper_curve.x, corner.bumper_curve.y
    rx, ry = corner.rebound_curve.x, corner.rebound_curve.y
    dx, dy = corner.damper_curve.x, corner.damper_curve.y

    def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        c = lv * deltaL  # compression of the wheel, m
        cd = lv * deltaL_t
        up = pre + kw * c
        up = up + _esym.IfThenElse(c > bc, _curve_expr(c - bc, bx, by), zero)
        up = up - _esym.IfThenElse(-c > rc, _curve_expr(-c - rc, rx, ry), zero)
        up = up - _curve_expr(-cd, dx, dy)  # damper curve over extension velocity
        return lv * up  # generalized restoring moment on the arm

    return law


def _steer_law(k: float, c: float, command):
    kk, cc = _r(k), _r(c)

    def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        return kk * (deltaL - command) + cc * deltaL_t

    return law


def _tyre_law(corner, radius0: float, cornering, aligning, camber_stiffness: float, mu: float | None):
    kt, ct = _r(corner.tyre_rate), _r(corner.tyre_damping)
    r0 = _r(radius0)
    zero, one = _r(0.0), _r(1.0)
    umin = _r(0.5)
    cg = _r(camber_stiffness)
    cx, cy = cornering
    ax_, ay_ = aligning

    def law(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
            rotJ0, rotJ1, offset):
        d, v, w = displacement, velocity, angularVelocity
        s0, c0 = _esym.sin(rotation[0]), _esym.cos(rotation[0])
        s1, c1 = _esym.sin(rotation[1]), _esym.cos(rotation[1])
        n0, n1, n2 = s1, -s0 * c1, c0 * c1  # ground normal in the wheel frame
        h = -(n0 * d[0] + n1 * d[1] + n2 * d[2])  # wheel-centre height
        hdot = -(n0 * v[0] + n1 * v[1] + n2 * v[2])
        comp = r0 - h
        fz0 = kt * comp - ct * hdot
        fz = _esym.IfThenElse(comp > zero, _esym.max(zero, fz0), zero)
        # contact-point velocity in the wheel frame: -v + h (w x n)
        u = -v[0] + h * (w[1] * n2 - w[2] * n1)
        vl = -v[1] + h * (w[2] * n0 - w[0] * n2)
        alpha = vl / _esym.max(u, umin)
        flat = -(_curve_expr(fz, cx, cy) * alpha) - cg * n1
        if mu is not None:
            mfz = _r(mu) * fz
            flat = flat * mfz / _esym.sqrt(mfz * mfz + flat * flat + _r(1e-6))
        mz = _curve_expr(fz, ax_, ay_) * alpha
        # force on the wheel: fz n + flat (0, c0, s0); moment of the contact forces about
        # the wheel centre h flat (e_x - n0 n) / c1, plus the aligning moment about n
        q = h * flat / c1
        return [fz * n0, fz * n1 + flat * c0, fz * n2 + flat * s0,
                q * (one - n0 * n0) + mz * n0, -q * n0 * n1 + mz * n1, -q * n0 * n2 + mz * n2]

    return law


def _speed_law(gain_mass: float, speed: float, ramp: "SpeedRamp | None" = None, mass: float = 0.0):
    gm, vv = _r(gain_mass), _r(speed)
    zero = _r(0.0)
    if ramp is None or ramp.acceleration == 0.0:
        def law(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                rotJ0, rotJ1, offset):
            u = -velocity[0]
            return [-gm * (u - vv), zero, zero, zero, zero, zero]

        return law
    acc, t0, t1 = _r(ramp.acceleration), _r(ramp.start), _r(ramp.start + ramp.duration)
    span = _r(ramp.duration)
    feed = _r(mass * ramp.acceleration)

    def ramp_law(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                 rotJ0, rotJ1, offset):
        u = -velocity[0]
        target = vv + acc * _esym.min(span, _esym.max(zero, t - t0))  # V(t) of the ramp
        ff = _esym.IfThenElse(t < t0, zero, _esym.IfThenElse(t < t1, feed, zero))  # M dV/dt
        return [ff - gm * (u - target), zero, zero, zero, zero, zero]

    return ramp_law


# --------------------------------------------------------------------------------------
# the model
# --------------------------------------------------------------------------------------
class _Model(ExudynModel):
    def __init__(self, vehicle: Vehicle, rv: ResolvedVehicle, speed: float, options: HandlingModelOptions,
                 ramp: SpeedRamp | None = None, radius: float | None = None):
        super().__init__()
        mbs = self.mbs
        self.delta = _esym.Real(f"road_wheel_angle_{self.uid}", 0.0)
        geo = [corner_geometry(vehicle, rv, i, options) for i in range(4)]
        self.geometry = geo
        g = rv.gravity

        ground = mbs.AddObject(eii.ObjectGround(name="ground"))
        m_ground = mbs.AddMarker(eii.MarkerBodyRigid(name="ground frame", bodyNumber=ground,
                                                     localPosition=[0.0, 0.0, 0.0]))
        m_gc = self.ground_coordinate()

        # initial state: the ride model's static equilibrium, mapped onto the tree
        q_ride = rv.q_static
        travel = rv.static_travel
        q0 = np.zeros(14)
        q0[2] = rv.cg[2] + q_ride[0]
        q0[4] = q_ride[2]
        q0[5] = q_ride[1]
        for i in range(4):
            q0[6 + i] = float(travel[i]) / geo[i].lever
        qd0 = np.zeros(14)
        qd0[0] = speed
        if radius is not None:  # kinematic steady state on a left-hand circle of this radius
            qd0[3] = speed / radius
            qd0[1] = speed * (vehicle.wheelbase + rv.cg[0]) / radius  # the CG's velocity about the turn centre
        self.q0 = q0

        eye = np.eye(3)
        zero3 = [0.0, 0.0, 0.0]
        types = [exu.JointType.PrismaticX, exu.JointType.PrismaticY, exu.JointType.PrismaticZ,
                 exu.JointType.RevoluteZ, exu.JointType.RevoluteY, exu.JointType.RevoluteX]
        parents = [-1, 0, 1, 2, 3, 4]
        trans = [eye] * 6
        offsets = [zero3] * 6
        inertias = [np.zeros((3, 3))] * 5 + [np.asarray(rv.inertia_tensor, dtype=float)]
        coms = [zero3] * 6
        masses = [0.0] * 5 + [rv.sprung_mass]
        for i in range(4):  # swing arms (massless), parent: body
            gi = geo[i]
            types.append(exu.JointType.RevoluteX)
            parents.append(_CHASSIS)
            trans.append(_rot_to(gi.arm_axis))
            offsets.append(list(gi.instant_centre))
            inertias.append(np.zeros((3, 3)))
            coms.append(zero3)
            masses.append(0.0)
        for i in range(4):  # wheel carriers about vertical kingpins, parent: arm
            gi = geo[i]
            axle = vehicle.front if i < 2 else vehicle.rear
            R = _rot_to(gi.arm_axis)
            kingpin = np.array(gi.wheel_centre) + np.array([gi.trail, 0.0, 0.0])
            types.append(exu.JointType.RevoluteZ)
            parents.append(6 + i)
            trans.append(R.T)
            offsets.append(list(R.T @ (kingpin - np.array(gi.instant_centre))))
            m_u = axle.unsprung_mass
            j = m_u * options.carrier_radius_of_gyration**2
            inertias.append(np.diag([j, 2.0 * j, 2.0 * j]))
            coms.append([-gi.trail, 0.0, 0.0])
            masses.append(m_u)

        def m3list(ms):
            out = exu.Matrix3DList()
            for m in ms:
                out.Append(np.asarray(m, dtype=float))
            return out

        def v3list(vs):
            out = exu.Vector3DList()
            for v in vs:
                out.Append([float(a) for a in v])
            return out

        node = mbs.AddNode(eii.NodeGenericODE2(name="vehicle coordinates", referenceCoordinates=[0.0] * 14,
                                               initialCoordinates=list(q0),
                                               initialCoordinates_t=list(qd0), numberOfODE2Coordinates=14))
        tree = mbs.AddObject(eii.ObjectKinematicTree(
            name="vehicle", nodeNumber=node, gravity=[0.0, 0.0, -g], jointTypes=types, linkParents=parents,
            jointTransformations=m3list(trans), jointOffsets=v3list(offsets), linkInertiasCOM=m3list(inertias),
            linkCOMs=v3list(coms), linkMasses=masses, baseOffset=zero3))
        self.node, self.tree = node, tree

        def coord_marker(k):
            return mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=k))

        arm_markers = []
        for i, corner in enumerate(rv.corners):
            gi = geo[i]
            axle = vehicle.front if i < 2 else vehicle.rear
            m_arm = coord_marker(6 + i)
            arm_markers.append(m_arm)
            c = CORNERS[i]
            o = mbs.AddObject(eii.CoordinateSpringDamper(name=f"suspension {c}", markerNumbers=[m_gc, m_arm]))
            self.set_symbolic(o, _suspension_law(corner, gi.lever))
            m_steer = coord_marker(10 + i)
            command = self.delta if i < 2 else _r(0.0)
            o = mbs.AddObject(eii.CoordinateSpringDamper(name=f"steering {c}", markerNumbers=[m_gc, m_steer]))
            self.set_symbolic(o, _steer_law(gi.steer_stiffness, gi.steer_damping, command))
            m_wheel = mbs.AddMarker(eii.MarkerKinematicTreeRigid(objectNumber=tree, linkNumber=10 + i,
                                                                  localPosition=[-gi.trail, 0.0, 0.0]))
            corn, align = tyre_load_curves(axle)
            radius0 = corner_heights(vehicle, rv, i, options)[1]
            cam = axle.tyre.camber_stiffness if options.camber_thrust else 0.0
            o = mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(name=f"tyre {c}",
                                                                     markerNumbers=[m_wheel, m_ground]))
            self.set_symbolic(o, _tyre_law(corner, radius0, corn, align, cam, options.friction_coefficient),
                              "springForceTorqueUserFunction")
        for left, right, axle_name in ((0, 1, "front"), (2, 3, "rear")):
            lv = geo[left].lever
            k = rv.corners[left].anti_roll_rate * lv * lv / 2.0
            if k > 0.0:
                mbs.AddObject(eii.CoordinateSpringDamper(name=f"anti-roll {axle_name}",
                                                         markerNumbers=[arm_markers[right], arm_markers[left]],
                                                         stiffness=k))
        m_body = mbs.AddMarker(eii.MarkerKinematicTreeRigid(objectNumber=tree, linkNumber=_CHASSIS,
                                                             localPosition=zero3))
        total = rv.sprung_mass + sum(c.unsprung_mass for c in rv.corners)
        o = mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(name="speed control",
                                                                 markerNumbers=[m_body, m_ground]))
        self.set_symbolic(o, _speed_law(options.speed_gain * total, speed, ramp, total),
                          "springForceTorqueUserFunction")

        ovt = exu.OutputVariableType
        for name, v in (("q", ovt.Coordinates), ("qd", ovt.Coordinates_t), ("qdd", ovt.Coordinates_tt)):
            self.node_sensor(name, node, v)
        mbs.Assemble()


def _settings(solver: HandlingSolver, steps: int):
    s = simulation_settings(solver.time_step, steps, solver.newton_relative_tolerance, solver.spectral_radius)
    s.timeIntegration.newton.absoluteTolerance = solver.newton_absolute_tolerance
    s.timeIntegration.adaptiveStep = False  # a failing step is an error, not a slow crawl
    return s


def simulate_handling(vehicle: Vehicle, rv: ResolvedVehicle, steering_wheel_angle, speed: float, *,
                      solver: HandlingSolver = HandlingSolver(),
                      options: HandlingModelOptions = HandlingModelOptions(),
                      test: str = "handling", critical_speed: float | None = None) -> dict[str, np.ndarray]:
    """Drive the handling model at constant speed with a prescribed steering-wheel angle.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle file (geometry, tyres, compliances, steering).
    rv : ResolvedVehicle
        ``resolve(vehicle, ballast)``: masses, inertia, corners, static equilibrium.
    steering_wheel_angle : array_like, shape (n + 1,)
        Steering-wheel angle (rad, positive left) at ``k * solver.time_step``.
    speed : float
        Forward speed held by the controller, m/s (> 0); the run starts at it.
    solver, options
        See :class:`HandlingSolver`, :class:`HandlingModelOptions`.
    test : str
        Name used in error messages.
    critical_speed : float, optional
        Critical speed of an oversteering car (m/s), named in the message of a spin;
        an understeering car has none.

    Returns
    -------
    dict of str -> ndarray
        ``t`` (s), ``steering_wheel_angle`` (rad), ``road_wheel_angle_FL/FR/RL/RR`` (rad,
        positive left, as the carriers are), ``a_y`` (lateral acceleration of the sprung
        CG in the horizontal heading frame, m/s^2), ``a_x``, ``speed`` (forward, m/s),
        ``lateral_velocity`` (m/s), ``sideslip`` (rad), ``yaw``, ``yaw_rate``, ``yaw_acc``,
        ``roll``, ``roll_rate``, ``roll_acc``, ``pitch`` (rad, rad/s, rad/s^2), ``x``,
        ``y``, ``z`` (m), and ``q``, ``qd``, ``qdd`` (n + 1, 14).

    Raises
    ------
    SpecError
        For a speed that is not > 0 or a steering input that is not a finite 1-D array.
    SimulationError
        If the solver fails or a state becomes non-finite.
    KeyboardInterrupt
        On SIGINT during the run (the solver is stopped at the next step and the
        interrupt propagates; it is not a failed simulation).  Exudyn's console banners
        are kept off stdout.
    """
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0.0):
        raise SpecError(f"expected a test speed > 0 m/s, found {speed!r}", key="test_conditions.speed")
    delta = np.ascontiguousarray(steering_wheel_angle, dtype=float)
    if delta.ndim != 1 or delta.size < 2 or not np.all(np.isfinite(delta)):
        raise SpecError(f"expected a finite steering-wheel angle history, found shape {delta.shape}",
                        key="steering_wheel_angle")
    steps = delta.size - 1
    ratio = vehicle.steering.ratio
    model = _Model(vehicle, rv, float(speed), options)
    rows = (delta / ratio).tolist()
    set_delta = model.delta.SetValue
    inv_dt = 1.0 / solver.time_step

    node, ovt = model.node, exu.OutputVariableType
    spun = []
    interrupted = []
    b_cg = vehicle.wheelbase + float(rv.cg[0])

    def pre_step(mbs, t):
        if interrupted:
            return False
        j = int(t * inv_dt + 0.5)
        set_delta(rows[j if j < steps else steps])
        if j % 10 == 0:  # stop a spinning car early: sideslip beyond the path's by MAX_SIDESLIP
            qd = mbs.GetNodeOutput(node, ovt.Coordinates_t)
            q = mbs.GetNodeOutput(node, ovt.Coordinates)
            c, s_ = math.cos(q[3]), math.sin(q[3])
            u, v = c * qd[0] + s_ * qd[1], -s_ * qd[0] + c * qd[1]
            if abs(math.atan2(v, u) - math.atan2(b_cg * qd[3], u)) > MAX_SIDESLIP:
                spun.append(t)
                return False
        return True

    set_delta(rows[0])
    model.mbs.SetPreStepUserFunction(pre_step)
    try:
        ok, console = model.solve(_settings(solver, steps), test, interrupted)
        if spun:
            cause = (f"it is unstable at {speed * 3.6:.0f} km/h, above its critical speed "
                     f"{critical_speed * 3.6:.0f} km/h" if critical_speed is not None
                     and math.isfinite(critical_speed) and speed >= critical_speed
                     else "the steering input exceeds its grip or the car is unstable at "
                          f"{speed * 3.6:.0f} km/h")
            raise SimulationError(f"the car spins (sideslip {MAX_SIDESLIP:g} rad beyond the path's kinematic "
                                  f"sideslip at t = {spun[0]:.1f} s): "
                                  f"{cause}", test)
        if ok is False:
            raise SimulationError(f"the solver did not converge{console_reason(console)}", test)
        q, qd, qdd = model.sensor("q"), model.sensor("qd"), model.sensor("qdd")
    finally:
        model.close()
    t, q, qd, qdd = _checked_outputs(q, qd, qdd, steps, test)
    return histories(t, delta, q, qd, qdd)


def _checked_outputs(q, qd, qdd, steps: int, test: str):
    """Split the sensor arrays (time in column 0) into ``t, q, qd, qdd`` after checking
    that the solver wrote ``steps + 1`` rows, all finite; else :class:`SimulationError`."""
    check_rows(q.shape[0], steps + 1, test)
    t = q[:, 0]
    q, qd, qdd = q[:, 1:], qd[:, 1:], qdd[:, 1:]
    check_finite(t, (q, qd, qdd), test)
    return t, q, qd, qdd


#: radial path error (fraction of the radius) at which a constant-radius run is stopped
MAX_PATH_ERROR = 0.1


def simulate_constant_radius(vehicle: Vehicle, rv: ResolvedVehicle, radius: float, speed: float,
                             ramp: SpeedRamp, duration: float, *, driver: PathDriver = PathDriver(),
                             solver: HandlingSolver = HandlingSolver(),
                             options: HandlingModelOptions = HandlingModelOptions(),
                             test: str = "constant-radius run") -> dict[str, np.ndarray]:
    """Drive the handling model around a left-hand circle of ``radius`` with the
    path-following ``driver`` while the speed controller follows ``ramp``.

    The run starts at ``speed`` in the kinematic steady state of the circle (yaw rate
    ``V / R``, the CG's velocity about the rear axle's turn centre, road-wheel angle
    ``L / R``); the path is the circle through the CG tangent to its velocity.

    Parameters
    ----------
    vehicle, rv
        As for :func:`simulate_handling`.
    radius : float
        Path radius, m (> 0).
    speed : float
        Speed at the start, m/s (> 0).
    ramp : SpeedRamp
        The speed ramp (s, m/s^2).
    duration : float
        Length of the run, s.
    driver, solver, options, test
        See :class:`PathDriver`, :class:`HandlingSolver`, :class:`HandlingModelOptions`;
        ``test`` names the run in error messages.

    Returns
    -------
    dict of str -> ndarray
        The histories of :func:`simulate_handling` (``steering_wheel_angle`` is the
        driver's, rad) plus ``path_radius_error`` (CG distance from the centre minus the
        radius, m, positive outside) and ``target_speed`` (m/s).

    Raises
    ------
    SpecError
        For a radius, speed or duration that is not > 0.
    SimulationError
        If the driver loses the path (radial error beyond ``MAX_PATH_ERROR`` of the
        radius, or the car spins): the car cannot reach the lateral acceleration at this
        radius (grip, steering lock or critical speed); or the solver fails.
    KeyboardInterrupt
        On SIGINT, as :func:`simulate_handling`.
    """
    for key, v in (("radius", radius), ("test_conditions.speed", speed), ("duration", duration)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
            raise SpecError(f"expected a value > 0, found {v!r}", key=key)
    dt = solver.time_step
    steps = int(round(duration / dt))
    ratio, L = vehicle.steering.ratio, vehicle.wheelbase
    R = float(radius)
    model = _Model(vehicle, rv, float(speed), options, ramp=ramp, radius=R)
    chi0 = math.atan2(speed * (L + rv.cg[0]) / R, speed)
    xc, yc = -R * math.sin(chi0), R * math.cos(chi0)  # centre: the CG's start on the circle, tangent to its course
    wp2, c_e = driver.path_frequency ** 2, 2.0 * driver.path_damping * driver.path_frequency
    gi_dt = driver.yaw_rate_gain * L * dt
    limit = driver.max_steering_wheel_angle / ratio
    node, ovt = model.node, exu.OutputVariableType
    get = model.mbs.GetNodeOutput
    set_delta = model.delta.SetValue
    two_pi = 2.0 * math.pi
    # per output row k: the road-wheel angle acting in the step ending at t_k, the integrator
    delta = np.zeros(steps + 1)
    integ = np.zeros(steps + 1)
    delta[0] = L / R
    lost = []
    b_cg = L + float(rv.cg[0])

    interrupted = []

    def pre_step(mbs, t):  # at the step's end time t_j; the node holds the state at t_{j-1}
        if interrupted:
            return False
        j = int(t / dt + 0.5)
        if j > steps:
            j = steps
        q = get(node, ovt.Coordinates)
        qd = get(node, ovt.Coordinates_t)
        dx, dy = q[0] - xc, q[1] - yc
        rho = math.hypot(dx, dy)
        e = rho - R
        v = math.hypot(qd[0], qd[1])
        ec = (math.atan2(qd[1], qd[0]) - math.atan2(dy, dx) - 0.5 * math.pi + math.pi) % two_pi - math.pi
        c, s_ = math.cos(q[3]), math.sin(q[3])
        u_f = c * qd[0] + s_ * qd[1]
        beta = math.atan2(-s_ * qd[0] + c * qd[1], u_f)
        if abs(e) > MAX_PATH_ERROR * R or abs(beta - math.atan2(b_cg * qd[3], u_f)) > MAX_SIDESLIP:
            lost.append((t, e, beta))
            return False
        kd = 1.0 / rho + (wp2 * e - c_e * v * math.sin(ec)) / (v * v)
        i_prev = integ[j - 1]
        i_new = i_prev + gi_dt * (kd - qd[3] / v)
        d = L * kd + i_new
        if abs(d) > limit:  # steering lock: hold the integrator
            d = math.copysign(limit, d)
            i_new = i_prev
        integ[j] = i_new
        delta[j] = d
        set_delta(d)
        return True

    integ[0] = 0.0
    set_delta(delta[0])
    model.mbs.SetPreStepUserFunction(pre_step)
    try:
        ok, console = model.solve(_settings(solver, steps), test, interrupted)
        if lost:
            t_l, e_l, b_l = lost[0]
            v_l = float(speed) + ramp.acceleration * min(ramp.duration, max(0.0, t_l - ramp.start))
            raise SimulationError(f"the driver loses the {R:g} m circle at t = {t_l:.1f} s, {v_l * 3.6:.0f} km/h, "
                                  f"{v_l**2 / R / rv.gravity:.2f} g (radial error {e_l:+.2f} m, sideslip "
                                  f"{b_l:+.2f} rad): the car cannot reach this lateral acceleration at this "
                                  f"radius (grip, steering lock or critical speed)", test)
        if ok is False:
            raise SimulationError("the solver did not converge", test)
        q, qd, qdd = model.sensor("q"), model.sensor("qd"), model.sensor("qdd")
    finally:
        model.close()
    t, q, qd, qdd = _checked_outputs(q, qd, qdd, steps, test)
    out = histories(t, delta * ratio, q, qd, qdd)
    out["path_radius_error"] = np.hypot(q[:, 0] - xc, q[:, 1] - yc) - R
    out["target_speed"] = float(speed) + ramp.acceleration * np.clip(t - ramp.start, 0.0, ramp.duration)
    return out


def histories(t, delta, q, qd, qdd) -> dict[str, np.ndarray]:
    """Named time histories from the tree's coordinates (see :func:`simulate_handling`)."""
    psi = q[:, 3]
    cs, sn = np.cos(psi), np.sin(psi)
    u = cs * qd[:, 0] + sn * qd[:, 1]
    v = -sn * qd[:, 0] + cs * qd[:, 1]
    out = {
        "t": t, "steering_wheel_angle": delta,
        "a_x": cs * qdd[:, 0] + sn * qdd[:, 1],
        "a_y": -sn * qdd[:, 0] + cs * qdd[:, 1],
        "speed": u, "lateral_velocity": v, "sideslip": np.arctan2(v, u),
        "yaw": psi, "yaw_rate": qd[:, 3], "yaw_acc": qdd[:, 3],
        "roll": q[:, 5], "roll_rate": qd[:, 5], "roll_acc": qdd[:, 5], "pitch": q[:, 4],
        "x": q[:, 0], "y": q[:, 1], "z": q[:, 2], "q": q, "qd": qd, "qdd": qdd,
    }
    for i, c in enumerate(CORNERS):
        out[f"road_wheel_angle_{c}"] = q[:, 10 + i]
    return out


def linearized_system(vehicle: Vehicle, rv: ResolvedVehicle, speed: float,
                      options: HandlingModelOptions = HandlingModelOptions(),
                      steering_angle: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (14 x 14, :data:`COORDINATES` order, SI) of the
    handling model linearised by Exudyn (``mbs.ComputeLinearizedSystem``) about its initial
    state: straight running at ``speed`` from the ride model's static equilibrium, road-wheel
    angle ``steering_angle`` (rad).  ``M q'' + D q' + K q`` are the linearised forces; no time
    step is taken.  For tests: the lateral/yaw blocks are the bicycle model's."""
    model = _Model(vehicle, rv, float(speed), options)
    try:
        model.delta.SetValue(float(steering_angle))
        return model.linearized_matrices()
    finally:
        model.close()
