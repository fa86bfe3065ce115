"""A vehicle resolved for one ballast: the 7-DOF model exactly as simulated, in SI.

Resolution applies installation ratios (wheel rates, wheel-referred damper, bumper and
rebound curves), the anti-roll wheel rates of METHOD section 3, the tyre rates at the
axles' inflation pressures, the ballast point masses (mass, CG and inertia tensor by the
parallel-axis theorem) and the static equilibrium of the ballasted car.

Design position and preloads: the suspension's design position is the kerb condition.
Spring preloads are the kerb corner loads (axle loads from the longitudinal CG position,
each axle's left/right split from the lateral CG position), so the kerb car sits at its
design position with zero travel everywhere; bump and rebound clearances are defined
there.  A heavier ballast compresses the springs (static sag) and so eats into the bump
clearance.  The static equilibrium of a ballast is solved here with the full nonlinear
force laws (bumpers and rebound stops included) and is the initial state of every run.

Model coordinates (relative to the kerb design position): ``q = [z, roll, pitch,
zw_FL, zw_FR, zw_RL, zw_RR]`` (m, rad, rad, m...), roll positive left side up, pitch
positive nose down.  Suspension travel ``c`` is positive in compression:
``c_i = zw_i - (z + y_i roll - x_i pitch)`` with (x_i, y_i) the corner position from the
ballasted sprung CG.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files.spec import CORNERS, Curve, Vehicle
from rh_exudyn.units import G


@dataclass(frozen=True)
class Corner:
    """One corner of the resolved model (all SI, wheel-referred)."""

    name: str
    position: tuple[float, float]  # (x, y) from the ballasted sprung CG, m
    unsprung_mass: float  # kg
    wheel_rate: float  # N/m
    anti_roll_rate: float  # N/m, k_ar of the axle (METHOD section 3)
    preload: float  # N, spring force at the design position (kerb corner load)
    damper_curve: Curve  # x: extension velocity (m/s, > 0 rebound), y: force (N, > 0 tension)
    tyre_rate: float  # N/m
    tyre_damping: float  # N s/m
    tyre_deflection_design: float  # m, tyre compression at the design position (kerb)
    contact_length: float  # m
    tyre_free_radius: float  # m, free (unloaded) tyre radius: the ride's enveloping cams' half axes
    bump_clearance_design: float  # m of wheel travel, at the kerb design position
    bumper_curve: Curve  # force (N) vs compression beyond the clearance (m)
    rebound_clearance_design: float  # m of wheel travel in extension, at kerb design position
    rebound_curve: Curve  # force (N) vs extension beyond the rebound clearance (m)


@dataclass(frozen=True)
class ResolvedVehicle:
    """The 7-DOF model for one ballast; see the module docstring for conventions."""

    name: str
    ballast: str
    sprung_mass: float  # kg, kerb sprung mass + ballast
    inertia_tensor: np.ndarray  # 3x3, kg m^2, about the ballasted sprung CG
    cg: tuple[float, float, float]  # ballasted sprung CG in the vehicle frame, m
    wheelbase: float
    seat: tuple[float, float]  # (x, y) from the sprung CG, m
    corners: tuple[Corner, ...]
    q_static: np.ndarray  # static equilibrium coordinates (7,)
    #: m/s^2; always :data:`rh_exudyn.units.G`, the one gravity of the package (the analytic
    #: metrics use it too), so it is neither an argument nor replaceable
    gravity: float = field(default=G, init=False)
    #: seat-surface height above the sprung CG (the body's roll / pitch reference), m
    seat_height: float = 0.0

    @property
    def roll_inertia(self) -> float:
        return float(self.inertia_tensor[0, 0])

    @property
    def pitch_inertia(self) -> float:
        return float(self.inertia_tensor[1, 1])

    @property
    def yaw_inertia(self) -> float:
        return float(self.inertia_tensor[2, 2])

    @property
    def cg_to_front_axle(self) -> float:
        return -self.cg[0]

    @property
    def cg_height(self) -> float:
        return self.cg[2]

    @property
    def total_mass(self) -> float:
        return self.sprung_mass + sum(c.unsprung_mass for c in self.corners)

    @property
    def positions(self) -> np.ndarray:
        """Corner (x, y) from the sprung CG, shape (4, 2)."""
        return np.array([c.position for c in self.corners])

    def corner_kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vertical position of each body corner and its Jacobian, exact in the angles.

        The body rotates as Exudyn's Rxyz node does (``R = Rx(roll) Ry(pitch)``, yaw
        locked), so a corner at (x, y, 0) from the CG sits at
        ``z + y sin(roll) - x cos(roll) sin(pitch)``.  Returns ``corner_z`` (..., 4) and
        ``d corner_z / d [z, roll, pitch]`` (..., 4, 3).
        """
        q = np.asarray(q, dtype=float)
        xy = self.positions
        x, y = xy[:, 0], xy[:, 1]
        roll, pitch = q[..., 1:2], q[..., 2:3]
        sr, cr, sp, cp = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
        corner_z = q[..., 0:1] + y * sr - x * cr * sp
        jac = np.stack([np.ones_like(corner_z), y * cr + x * sr * sp, -x * cr * cp], axis=-1)
        return corner_z, jac

    def travel(self, q: np.ndarray) -> np.ndarray:
        """Suspension travel (m, compression positive) for coordinates ``q`` (..., 7)."""
        corner_z, _ = self.corner_kinematics(q)
        return np.asarray(q, dtype=float)[..., 3:7] - corner_z

    def travel_rate(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Suspension travel rate (m/s, compression positive)."""
        _, jac = self.corner_kinematics(q)
        qd = np.asarray(qd, dtype=float)
        return qd[..., 3:7] - np.einsum("...ij,...j->...i", jac, qd[..., 0:3])

    @property
    def static_travel(self) -> np.ndarray:
        """Static suspension travel at this ballast (m, compression positive), (4,)."""
        return self.travel(self.q_static)

    @property
    def static_spring_force(self) -> np.ndarray:
        """Static spring force per corner at this ballast (N, pushing the body up), (4,)."""
        return np.array([c.preload + c.wheel_rate * s for c, s in zip(self.corners, self.static_travel)])

    @property
    def bump_clearance(self) -> np.ndarray:
        """Bump clearance left at this ballast's static position, m of wheel travel (4,)."""
        return np.array([c.bump_clearance_design for c in self.corners]) - self.static_travel

    @property
    def rebound_clearance(self) -> np.ndarray:
        """Rebound clearance at this ballast's static position, m of wheel travel (4,)."""
        return np.array([c.rebound_clearance_design for c in self.corners]) + self.static_travel

    @property
    def static_tyre_load(self) -> np.ndarray:
        """Static tyre loads at this ballast, N (4,)."""
        f = corner_forces(self, self.q_static, np.zeros(7), np.zeros(4), np.zeros(4))
        return f["tyre"]


# --------------------------------------------------------------------------------------
# force laws (numpy); ride_model.py records the very same expressions symbolically
# --------------------------------------------------------------------------------------
def corner_forces(rv: ResolvedVehicle, q, qd, road_z, road_v) -> dict[str, np.ndarray]:
    """Every link force for coordinates ``q``, velocities ``qd`` and road inputs.

    Arrays broadcast over leading axes: ``q``, ``qd`` (..., 7); ``road_z``, ``road_v``
    (..., 4) road height (m) and its rate (m/s) under each contact patch (relative to
    the design ground level).  Returned forces are N, positive pushing the body up
    (tyre: pushing the wheel up), keys ``spring, damper, bumper, rebound, antiroll,
    tyre``, plus ``travel`` (m) and ``travel_rate`` (m/s), compression positive, and
    ``tyre_compression`` (m).
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    c = rv.travel(q)
    cd = rv.travel_rate(q, qd)
    out = {k: np.zeros(np.broadcast(c, road_z).shape) for k in
           ("spring", "damper", "bumper", "rebound", "antiroll", "tyre")}
    for i, cor in enumerate(rv.corners):
        ci, cdi = c[..., i], cd[..., i]
        out["spring"][..., i] = cor.preload + cor.wheel_rate * ci
        out["damper"][..., i] = -cor.damper_curve(-cdi)
        out["bumper"][..., i] = cor.bumper_curve(np.maximum(0.0, ci - cor.bump_clearance_design)) * (
            ci > cor.bump_clearance_design)
        out["rebound"][..., i] = -cor.rebound_curve(np.maximum(0.0, -ci - cor.rebound_clearance_design)) * (
            -ci > cor.rebound_clearance_design)
        comp = cor.tyre_deflection_design + road_z[..., i] - q[..., 3 + i]
        ft = cor.tyre_rate * comp + cor.tyre_damping * (road_v[..., i] - qd[..., 3 + i])
        out["tyre"][..., i] = np.where(comp > 0.0, np.maximum(0.0, ft), 0.0)
    for left, right in ((0, 1), (2, 3)):
        k = rv.corners[left].anti_roll_rate / 2.0
        f = k * (c[..., left] - c[..., right])
        out["antiroll"][..., left] = f
        out["antiroll"][..., right] = -f
    out["travel"] = c
    out["travel_rate"] = cd
    out["tyre_compression"] = np.stack(
        [rv.corners[i].tyre_deflection_design + road_z[..., i] - q[..., 3 + i] for i in range(4)], axis=-1)
    return out


def generalized_forces(rv: ResolvedVehicle, q, qd, road_z, road_v) -> np.ndarray:
    """Generalized forces on ``q`` (gravity included), shape (..., 7)."""
    f = corner_forces(rv, q, qd, road_z, road_v)
    susp = f["spring"] + f["damper"] + f["bumper"] + f["rebound"] + f["antiroll"]
    out = np.zeros(np.shape(susp)[:-1] + (7,))
    _, jac = rv.corner_kinematics(q)
    out[..., 0:3] = np.einsum("...i,...ij->...j", susp, jac)
    out[..., 0] -= rv.sprung_mass * rv.gravity
    mu = np.array([c.unsprung_mass for c in rv.corners])
    out[..., 3:7] = f["tyre"] - susp - mu * rv.gravity
    return out


# --------------------------------------------------------------------------------------
# resolution
# --------------------------------------------------------------------------------------
def _kerb_corner_loads(vehicle: Vehicle) -> np.ndarray:
    """Spring preloads (N): kerb sprung weight shared by the statically determinate rule
    (axle loads from x, each axle's left/right split from y)."""
    m, (x, y, _), L = vehicle.sprung_mass, vehicle.cg, vehicle.wheelbase
    a = -x
    w = m * G
    axle_load = {"front": w * (L - a) / L, "rear": w * a / L}
    loads = []
    for axle in (vehicle.front, vehicle.rear):
        t = axle.track
        fa = axle_load[axle.name]
        left = fa * (0.5 + y / t)
        loads += [left, fa - left]
    return np.array(loads)


def _mass_properties(vehicle: Vehicle, ballast_name: str):
    ballast = vehicle.ballast(ballast_name)
    m0 = vehicle.sprung_mass
    r0 = np.array(vehicle.cg, dtype=float)
    masses = [m0] + [p.mass for p in ballast.masses]
    points = [r0] + [np.array([p.x, p.y, p.z]) for p in ballast.masses]
    m = float(sum(masses))
    cg = sum(mi * ri for mi, ri in zip(masses, points)) / m
    J = np.diag(np.array(vehicle.inertia, dtype=float))
    for mi, ri in zip(masses, points):
        d = ri - cg
        J = J + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return m, cg, J


#: numerical failures that come from a vehicle's values (an overflow, a singular matrix)
NUMERICAL_ERRORS = (ArithmeticError, np.linalg.LinAlgError)


def resolve(vehicle: Vehicle, ballast: str) -> ResolvedVehicle:
    """Resolve ``vehicle`` at the named ``ballast`` into the simulated 7-DOF model.

    Raises
    ------
    SpecError
        Unknown ballast, or values for which the model or its static equilibrium cannot
        be computed (an overflow, a singular stiffness matrix...): the error names the
        vehicle file and the ballast, never a traceback.
    """
    vehicle.ballast(ballast)  # an unknown ballast: its own message
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"):
            return _resolve(vehicle, ballast)
    except NUMERICAL_ERRORS as exc:
        raise SpecError(f"the model cannot be resolved for ballast {ballast!r} ({type(exc).__name__}: "
                        f"{quote(str(exc))}); check the vehicle's values", file=vehicle.source or None,
                        key=f"ballasts.{ballast}") from None


def _resolve(vehicle: Vehicle, ballast: str) -> ResolvedVehicle:
    m, cg, J = _mass_properties(vehicle, ballast)
    preload = _kerb_corner_loads(vehicle)
    corners = []
    k = 0
    for axle in (vehicle.front, vehicle.rear):
        ar = axle.anti_roll_rate
        kt = axle.tyre.radial_rate
        for side, sign in (("L", 1.0), ("R", -1.0)):
            name = CORNERS[k]
            x = 0.0 if axle.name == "front" else -vehicle.wheelbase
            y = sign * axle.track / 2.0
            corners.append(Corner(
                name=name,
                position=(x - cg[0], y - cg[1]),
                unsprung_mass=axle.unsprung_mass,
                wheel_rate=axle.spring.wheel_rate,
                anti_roll_rate=ar,
                preload=float(preload[k]),
                damper_curve=axle.damper.wheel_curve(),
                tyre_rate=kt,
                tyre_damping=axle.tyre.damping,
                tyre_deflection_design=float((preload[k] + axle.unsprung_mass * G) / kt),
                contact_length=axle.tyre.contact_length,
                tyre_free_radius=axle.tyre.free_radius,
                bump_clearance_design=axle.bumper.wheel_clearance,
                bumper_curve=axle.bumper.wheel_curve(),
                rebound_clearance_design=axle.rebound_stop.wheel_clearance,
                rebound_curve=axle.rebound_stop.wheel_curve(),
            ))
            k += 1
    sx, sy, sz = vehicle.seat
    rv = ResolvedVehicle(name=vehicle.name, ballast=ballast, sprung_mass=m, inertia_tensor=J,
                         cg=tuple(float(v) for v in cg), wheelbase=vehicle.wheelbase,
                         seat=(sx - cg[0], sy - cg[1]), corners=tuple(corners), q_static=np.zeros(7),
                         seat_height=float(sz - cg[2]))
    q0 = static_equilibrium(rv, vehicle.source)
    return replace(rv, q_static=q0)


def _linear_guess(residual, q0: np.ndarray) -> np.ndarray:
    """One Newton step from ``q0`` with a central-difference Jacobian (nan if singular)."""
    K = np.zeros((7, 7))
    h = 1e-6
    r0 = residual(q0)
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        K[:, j] = (residual(q0 + dq) - residual(q0 - dq)) / (2 * h)
    try:
        step = np.linalg.solve(K, -r0)
    except np.linalg.LinAlgError:
        return np.full(7, np.nan)
    return q0 + step


def _solve(residual, guess: np.ndarray):
    """Root of ``residual`` from ``guess``; returns (q, max |residual|) (residual scaled)."""
    from scipy import optimize  # here, not at import: `rh-exudyn schema` needs no scipy

    if not np.all(np.isfinite(guess)):
        return guess, np.inf
    with np.errstate(all="ignore"):
        sol = optimize.root(residual, guess, method="hybr", options={"xtol": 1e-13})
        res = np.max(np.abs(residual(sol.x)))
    if not np.all(np.isfinite(sol.x)) or not np.isfinite(res):
        return sol.x, np.inf
    return sol.x, res


def _road_shift(rv: ResolvedVehicle, road: np.ndarray) -> np.ndarray:
    """Coordinate shift that carries the car rigidly onto the road plane under its wheels.

    The body heave, roll and pitch follow the least-squares plane through the four road
    heights (small angles), each wheel follows the road under it: the tyre compressions
    are those of the flat road and only the warp (the part of the road the plane does not
    fit) loads the suspension.
    """
    xy = rv.positions
    A = np.column_stack([np.ones(4), xy[:, 1], -xy[:, 0]])  # corner_z ~ z + y roll - x pitch
    body = np.linalg.lstsq(A, road, rcond=None)[0]
    return np.concatenate([body, road])


#: ``key`` of a static-equilibrium error caused by the road under the wheels at the start
#: (the caller that knows the road file re-raises it with that file)
ROAD_START_KEY = "road start"


def static_equilibrium(rv: ResolvedVehicle, source: str = "", road_z=None) -> np.ndarray:
    """Static equilibrium coordinates (nonlinear laws, bumpers included); see
    :func:`_static_equilibrium`.  A numerical failure (overflow, singular matrix) is a
    :class:`SpecError` naming the ballast."""
    try:
        with np.errstate(all="ignore"):
            return _static_equilibrium(rv, source, road_z)
    except NUMERICAL_ERRORS as exc:
        raise SpecError(f"no static equilibrium found for ballast {rv.ballast!r} ({type(exc).__name__}: "
                        f"{quote(str(exc))}); check springs, dampers, bumpers and ballast",
                        file=source or None, key=f"ballasts.{rv.ballast}") from None


def _static_equilibrium(rv: ResolvedVehicle, source: str = "", road_z=None) -> np.ndarray:
    """Static equilibrium coordinates (nonlinear laws, bumpers included).

    ``road_z`` (4,) are the road heights under the contact patches (m, default a flat
    road at the design ground level).  The flat-road equilibrium is found first (a
    linear first guess about the design position); on an uneven road the search starts
    from that equilibrium carried rigidly onto the road plane under the wheels (so a road
    below or above the design ground, a crossfall or a grade start at the right height),
    falling back to a continuation in the road height.  A failure on the flat road blames
    the ballast (key ``ballasts.NAME``); a failure only on the road blames the road (key
    :data:`ROAD_START_KEY`).
    """
    zeros4 = np.zeros(4)
    zeros7 = np.zeros(7)
    road = zeros4 if road_z is None else np.asarray(road_z, dtype=float)
    scale = rv.sprung_mass * rv.gravity
    tol = 1e-6 / scale  # force residual 1e-6 N

    def residual_on(rz):
        return lambda q: generalized_forces(rv, q, zeros7, rz, zeros4) / scale

    flat = residual_on(zeros4)
    q_flat, res = _solve(flat, _linear_guess(flat, zeros7))
    # judge by the force residual: hybr may stop "not making progress" at an exact root
    if res > tol:
        raise SpecError(f"no static equilibrium found for ballast {rv.ballast!r} (residual {res * scale:.3g} N); "
                        f"the suspension cannot carry this load (check springs, bumpers and ballast)",
                        file=source or None, key=f"ballasts.{rv.ballast}")
    where = f"ballast {rv.ballast!r}"
    q = q_flat
    if np.any(road):
        where = (f"ballast {rv.ballast!r} on the road under the wheels at the start "
                 f"(FL, FR, RL, RR heights {', '.join(f'{z * 1e3:.1f}' for z in road)} mm)")
        on_road = residual_on(road)
        q, res = _solve(on_road, q_flat + _road_shift(rv, road))
        if res > tol:
            # continuation: raise the warp in steps from the rigidly shifted flat equilibrium
            shift = _road_shift(rv, road)
            plane = shift[3:]
            q = q_flat + shift
            for s in np.linspace(0.0, 1.0, 21)[1:]:
                q, res = _solve(residual_on(plane + s * (road - plane)), q)
                if res > tol:
                    break
        if res > tol:
            raise SpecError(f"no static equilibrium found for {where} (residual {res * scale:.3g} N); "
                            f"the road warps the car more than its suspension can take (check the road start)",
                            file=source or None, key=ROAD_START_KEY)
    f = corner_forces(rv, q, zeros7, road, zeros4)
    if np.any(f["tyre_compression"] <= 0):
        wheel = CORNERS[int(np.argmin(f["tyre_compression"]))]
        raise SpecError(f"at static equilibrium the {wheel} tyre leaves the ground for {where}",
                        file=source or None, key=ROAD_START_KEY if np.any(road) else f"ballasts.{rv.ballast}")
    return q
