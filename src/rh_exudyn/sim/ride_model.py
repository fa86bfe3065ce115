"""The Exudyn 7-DOF ride model (on the scaffold of :mod:`rh_exudyn.sim.exudyn_model`).

The sprung body is an Exudyn rigid body (``NodeRigidBodyRxyz`` + ``ObjectRigidBody``)
with x, y and yaw locked by coordinate constraints, so it is free in heave, roll and
pitch.  Each wheel is an ``ObjectMass1D`` moving vertically.  Per corner a
``MarkerBodiesRelativeTranslationCoordinate`` measures the suspension extension
(body corner minus wheel) and one ``CoordinateSpringDamper`` on it carries the
suspension's compiled symbolic force law (spring with its preload, bilinear
piecewise-linear damper, jounce bumper and rebound stop beyond their clearances).  The
anti-roll coupling of an axle is a plain ``CoordinateSpringDamper`` between its left
and right extension markers.  Each tyre is a ``CoordinateSpringDamper`` from the ground
to the wheel coordinate with a compiled unilateral law (it lifts off and never pulls);
the road height and rate under each contact patch are fed once per step, at the step's
end time, through named symbolic parameters (the rate the caller supplies: the runs of
:mod:`rh_exudyn.sim.simulation` feed the secant over the step).

The seat has two body sensors: its vertical acceleration at CG height (``seat_az``) and
the acceleration of the seat surface, ``seat_height`` above the CG, which with the body's
rotation matrix gives the fore-aft and lateral readings of a seat-mounted accelerometer
(``seat_ax``, ``seat_ay``: :func:`seat_accelerations`).

Every run builds a fresh ``SystemContainer`` (safe in a process pool), writes no
solution files and stores sensors in memory at every time step.  Link forces in the
outputs are the same laws (``rh_exudyn.mechanics.resolve.corner_forces``) evaluated on the
sensed states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from rh_exudyn.errors import SimulationError
from rh_exudyn.mechanics.resolve import ResolvedVehicle, corner_forces, static_equilibrium
from rh_exudyn.files.spec import CORNERS, Curve
from rh_exudyn.sim.exudyn_model import (ExudynModel, check_finite, check_rows, console_reason, points_expr,
                                        real as _r, simulation_settings)
from rh_exudyn.sim.exudyn_model import exudyn_version, signals_stop  # noqa: F401 - this module's API too

_esym = exu.symbolic

#: per-corner output columns, in the order of the CSV contract
CORNER_COLUMNS = ("road_z", "travel", "spring_force", "damper_force", "bumper_force", "rebound_force",
                  "antiroll_force", "tyre_force", "liftoff")
BODY_COLUMNS = ("t", "seat_az", "body_z", "body_roll", "body_pitch", "body_roll_acc", "body_pitch_acc")
#: columns beyond the contract, appended after it; ``seat_ax`` / ``seat_ay``: fore-aft and
#: lateral acceleration a seat-surface accelerometer reads in the body frame (gravity's
#: share from the body's tilt included), minus its reading at rest (:func:`seat_accelerations`)
EXTRA_COLUMNS = ("body_z_acc", "body_z_rate", "body_roll_rate", "body_pitch_rate", "seat_ax", "seat_ay")


def column_names() -> list[str]:
    """The time-history columns, in order: the contract's body columns, then per corner
    FL, FR, RL, RR, then :data:`EXTRA_COLUMNS` (heave acceleration and body rates)."""
    return list(BODY_COLUMNS) + [f"{c}_{k}" for c in CORNER_COLUMNS for k in CORNERS] + list(EXTRA_COLUMNS)


@dataclass(frozen=True)
class SolverSettings:
    """Generalized-alpha settings.

    A Newton relative tolerance of 1e-3 against 1e-4 moves every ride feature of the
    four bundled events by at most 2e-3 relative and every grade by at most 6e-4
    points, and saves 10-20 % of the solve time (measured on the bundled car at GVM);
    seat acceleration stays within 0.5 % RMS of a run at 1/8 of the step
    (benchmarks/bench_ride.py).
    """

    newton_relative_tolerance: float = 1e-3
    spectral_radius: float = 0.9


@dataclass
class TimeHistory:
    """Named time histories of one run (SI; see ``column_names`` for the contract).

    Besides the CSV columns, ``extra`` carries the raw states: ``q`` and ``qd`` (n, 7),
    ``heave_acc`` (n,), ``road_v`` (n, 4), ``tyre_compression`` (n, 4),
    ``travel_rate`` (n, 4) and ``travel_design`` (n, 4), the travel from the kerb design
    position (the ``travel_C`` columns are from this ballast's static position).
    """

    columns: dict[str, np.ndarray]
    scenario: str = ""
    ballast: str = ""
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def corner(self, quantity: str) -> np.ndarray:
        """Per-corner quantity as an (n, 4) array, corners FL, FR, RL, RR."""
        return np.stack([self.columns[f"{quantity}_{c}"] for c in CORNERS], axis=1)

    def to_csv(self, path) -> None:
        """Write the contract columns with a header row (SI, full precision)."""
        names = column_names()
        data = np.column_stack([self.columns[n] for n in names])
        fmt = ["%.9g"] * len(names)
        for i, n in enumerate(names):
            if n.startswith("liftoff_"):
                fmt[i] = "%d"
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt=fmt)


# --------------------------------------------------------------------------------------
# symbolic force laws
# --------------------------------------------------------------------------------------
def _curve_expr(x, curve: Curve):
    """Symbolic ``curve(x)`` (piecewise linear, linear extension beyond both ends).  Equal
    to :meth:`Curve.__call__` to rounding."""
    return points_expr(x, curve.x, curve.y)


def _suspension_law(corner):
    pre, kw = _r(corner.preload), _r(corner.wheel_rate)
    bc, rc = _r(corner.bump_clearance_design), _r(corner.rebound_clearance_design)
    zero = _r(0.0)

    def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        c = -deltaL  # compression
        up = pre + kw * c
        # stops only past their clearances (their curves start at (0, 0))
        up = up + _esym.IfThenElse(c > bc, _curve_expr(c - bc, corner.bumper_curve), zero)
        up = up - _esym.IfThenElse(-c > rc, _curve_expr(-c - rc, corner.rebound_curve), zero)
        up = up - _curve_expr(deltaL_t, corner.damper_curve)
        return -up

    return law


def _tyre_law(corner, zr, vr):
    kt, ct, d0, zero = _r(corner.tyre_rate), _r(corner.tyre_damping), _r(corner.tyre_deflection_design), _r(0.0)

    def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        comp = d0 + zr - deltaL
        force = kt * comp + ct * (vr - deltaL_t)
        return -_esym.IfThenElse(comp > zero, _esym.max(zero, force), zero)

    return law


# --------------------------------------------------------------------------------------
# model assembly
# --------------------------------------------------------------------------------------
class _Model(ExudynModel):
    """One Exudyn system holding the 7-DOF vehicle (built fresh for every run)."""

    def __init__(self, rv: ResolvedVehicle, with_sensors: bool = True, q0=None):
        super().__init__()
        self.rv = rv
        mbs = self.mbs
        uid = self.uid
        g = rv.gravity
        q0 = rv.q_static if q0 is None else q0

        m_ground = self.ground_coordinate()

        J = rv.inertia_tensor
        body_node = mbs.AddNode(eii.NodeRigidBodyRxyz(
            name="body node", referenceCoordinates=[rv.cg[0], rv.cg[1], rv.cg[2], 0.0, 0.0, 0.0],
            initialCoordinates=[0.0, 0.0, q0[0], q0[1], q0[2], 0.0]))
        body = mbs.AddObject(eii.ObjectRigidBody(
            name="body", nodeNumber=body_node, mass=rv.sprung_mass,
            inertia=[J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]))
        for coord, what in ((0, "x"), (1, "y"), (5, "yaw")):  # lock x, y and yaw
            m = mbs.AddMarker(eii.MarkerNodeCoordinate(name=f"body {what}", nodeNumber=body_node, coordinate=coord))
            mbs.AddObject(eii.CoordinateConstraint(name=f"body {what} lock", markerNumbers=[m_ground, m]))
        m_body_mass = mbs.AddMarker(eii.MarkerBodyMass(name="body mass", bodyNumber=body))
        mbs.AddLoad(eii.LoadMassProportional(name="body gravity", markerNumber=m_body_mass, loadVector=[0.0, 0.0, -g]))

        self.road_z = []
        self.road_v = []
        self.wheel_nodes = []
        self.ext_markers = []
        for i, corner in enumerate(rv.corners):
            x, y = corner.position
            c = CORNERS[i]
            wheel_node = mbs.AddNode(eii.Node1D(name=f"wheel {c} node", referenceCoordinates=[0.0],
                                                initialCoordinates=[q0[3 + i]]))
            wheel = mbs.AddObject(eii.ObjectMass1D(
                name=f"wheel {c}", nodeNumber=wheel_node, mass=corner.unsprung_mass,
                referencePosition=[rv.cg[0] + x, rv.cg[1] + y, rv.cg[2]],
                referenceRotation=[[0, 0, -1], [0, 1, 0], [1, 0, 0]]))  # local x = global z
            m_wheel = mbs.AddMarker(eii.MarkerNodeCoordinate(name=f"wheel {c} z", nodeNumber=wheel_node, coordinate=0))
            mbs.AddLoad(eii.LoadCoordinate(name=f"wheel {c} gravity", markerNumber=m_wheel,
                                           load=-corner.unsprung_mass * g))
            m_ext = mbs.AddMarker(eii.MarkerBodiesRelativeTranslationCoordinate(
                name=f"suspension {c} travel", bodyNumbers=[wheel, body], localPosition0=[0.0, 0.0, 0.0],
                localPosition1=[x, y, 0.0],
                axis0=[1.0, 0.0, 0.0]))
            o_susp = mbs.AddObject(eii.CoordinateSpringDamper(name=f"suspension {c}", markerNumbers=[m_ground, m_ext]))
            self.set_symbolic(o_susp, _suspension_law(corner))

            zr = _esym.Real(f"road_z_{CORNERS[i]}_{uid}", 0.0)
            vr = _esym.Real(f"road_v_{CORNERS[i]}_{uid}", 0.0)
            self.road_z.append(zr)
            self.road_v.append(vr)
            o_tyre = mbs.AddObject(eii.CoordinateSpringDamper(name=f"tyre {c}", markerNumbers=[m_ground, m_wheel]))
            self.set_symbolic(o_tyre, _tyre_law(corner, zr, vr))
            self.wheel_nodes.append(wheel_node)
            self.ext_markers.append(m_ext)

        for left, right, axle in ((0, 1, "front"), (2, 3, "rear")):
            k = rv.corners[left].anti_roll_rate / 2.0
            if k > 0.0:
                mbs.AddObject(eii.CoordinateSpringDamper(
                    name=f"anti-roll {axle}", markerNumbers=[self.ext_markers[right], self.ext_markers[left]],
                    stiffness=k))

        self.body_node, self.body = body_node, body
        if with_sensors:
            self._add_sensors()
        mbs.Assemble()

    def _add_sensors(self):
        ovt = exu.OutputVariableType
        self.node_sensor("body_q", self.body_node, ovt.Coordinates)
        self.node_sensor("body_qd", self.body_node, ovt.Coordinates_t)
        self.node_sensor("body_qdd", self.body_node, ovt.Coordinates_tt)
        sx, sy = self.rv.seat
        self.body_sensor("seat", self.body, [sx, sy, 0.0], ovt.Acceleration)
        # the seat surface, seat_height above the CG: its acceleration (global frame) and
        # the body's orientation, for the body-frame accelerometer reading
        self.body_sensor("seat_surface", self.body, [sx, sy, self.rv.seat_height], ovt.Acceleration)
        self.node_sensor("body_R", self.body_node, ovt.RotationMatrix)
        for i, node in enumerate(self.wheel_nodes):
            self.node_sensor(f"w{i}", node, ovt.Coordinates)
            self.node_sensor(f"wd{i}", node, ovt.Coordinates_t)


def _settings(time_step: float, steps: int, solver: SolverSettings):
    return simulation_settings(time_step, steps, solver.newton_relative_tolerance, solver.spectral_radius)


def simulate(rv: ResolvedVehicle, road_z: np.ndarray, road_v: np.ndarray, time_step: float,
             scenario: str = "", solver: SolverSettings = SolverSettings()) -> TimeHistory:
    """Run the 7-DOF model over prescribed road inputs.

    Parameters
    ----------
    rv : ResolvedVehicle
        The vehicle at one ballast; the run starts in its static equilibrium.
    road_z, road_v : ndarray, shape (n + 1, 4)
        Road height (m, relative to the design ground) and its rate (m/s) under the
        contact patches FL, FR, RL, RR at times ``k * time_step``, k = 0..n.
    time_step : float
        Fixed step of the generalized-alpha integrator and of every output, s.
    scenario : str
        Name used in error messages.

    Returns
    -------
    TimeHistory
        Every output at every step (n + 1 rows, t = 0 included).

    Raises
    ------
    SimulationError
        If the solver fails or any state becomes non-finite.
    """
    road_z = np.ascontiguousarray(road_z, dtype=float)
    road_v = np.ascontiguousarray(road_v, dtype=float)
    if road_z.ndim != 2 or road_z.shape[1] != 4 or road_z.shape != road_v.shape or road_z.shape[0] < 2:
        raise SimulationError(f"road inputs must be two (n+1, 4) arrays, got {road_z.shape} and {road_v.shape}",
                              scenario)
    if not (np.all(np.isfinite(road_z)) and np.all(np.isfinite(road_v))):
        raise SimulationError("road inputs contain non-finite values", scenario)
    steps = road_z.shape[0] - 1
    # start in static equilibrium on the road under the wheels at t = 0
    q0 = rv.q_static if not np.any(road_z[0]) else static_equilibrium(rv, road_z=road_z[0])
    model = _Model(rv, q0=q0)
    set0, set1, set2, set3, set4, set5, set6, set7 = [r.SetValue for r in model.road_z + model.road_v]
    rows = np.hstack([road_z, road_v]).tolist()  # plain floats: cheapest to index per step
    inv_dt = 1.0 / time_step
    last = steps

    interrupted: list = []

    def pre_step(mbs, t):  # runs once per step at the step's end time
        if interrupted:  # SIGINT / SIGTERM (signals_stop): stop the solver, then re-raise outside it
            return False
        j = int(t * inv_dt + 0.5)
        r = rows[j if j < last else last]
        set0(r[0]); set1(r[1]); set2(r[2]); set3(r[3])  # noqa: E702
        set4(r[4]); set5(r[5]); set6(r[6]); set7(r[7])  # noqa: E702
        return True

    pre_step(model.mbs, 0.0)
    model.mbs.SetPreStepUserFunction(pre_step)
    settings = _settings(time_step, steps, solver)
    try:
        try:
            ok, console = model.solve(settings, scenario, interrupted)
            if ok is False:
                raise SimulationError(f"the solver did not converge{console_reason(console)}", scenario)
        except SimulationError as exc:
            exc.partial_history = _partial(model, road_z, road_v, time_step, scenario)
            raise
        return _collect(model, road_z, road_v, time_step, scenario)
    finally:
        model.close()


def _partial(model: _Model, road_z, road_v, time_step, scenario) -> TimeHistory | None:
    """The outputs of the steps a failed solve finished (for a diagnosis of why it failed:
    :func:`rh_exudyn.sim.simulation.run` looks for an unresolved stop contact in them), or
    None when there are too few or they cannot be read."""
    try:
        m = int(model.sensor("body_q").shape[0])
        if m < 2:
            return None
        return _collect(model, road_z[:m], road_v[:m], time_step, scenario)
    except Exception:  # noqa: BLE001 - a diagnosis only: the solver's own error stands
        return None


def seat_accelerations(acc: np.ndarray, rotation: np.ndarray, gravity: float) -> np.ndarray:
    """Fore-aft and lateral seat accelerations a body-mounted accelerometer reads.

    An accelerometer measures the specific force ``a - g_vec`` (``g_vec = (0, 0, -g)``,
    ISO 8855 z up) along its own axes: ``f = R^T (a + g e_z)``, R the body's rotation
    matrix (body -> global).  For small angles, roll ``phi`` (about x, left side up)
    and pitch ``theta`` (about y, nose down), ``f_x = a_x - g sin(theta)`` and
    ``f_y = a_y + g sin(phi)`` with ``a_x = h theta''``, ``a_y = -h phi''`` for a seat
    ``h`` above the CG.  The reading at rest (the first row: the run starts in static
    equilibrium, where the body's static tilt gives a constant reading) is removed, so
    both columns are 0 at rest, as ``seat_az`` is.

    Parameters
    ----------
    acc : ndarray, shape (n, 3)
        Acceleration of the seat point, global frame, m/s^2.
    rotation : ndarray, shape (n, 9)
        Body rotation matrix per row, row-major (Exudyn's ``RotationMatrix`` output).
    gravity : float
        g, m/s^2.

    Returns
    -------
    ndarray, shape (n, 2)
        (f_x, f_y) minus their first row, m/s^2.
    """
    acc = np.asarray(acc, dtype=float)
    R = np.asarray(rotation, dtype=float).reshape(-1, 3, 3)
    spec = acc + np.array([0.0, 0.0, gravity])
    body = np.einsum("nji,nj->ni", R, spec)  # R^T f per row
    xy = body[:, :2]
    return xy - xy[0]


def _collect(model: _Model, road_z, road_v, time_step, scenario) -> TimeHistory:
    rv = model.rv
    bq, bqd, bqdd = model.sensor("body_q"), model.sensor("body_qd"), model.sensor("body_qdd")
    n = road_z.shape[0]
    check_rows(bq.shape[0], n, scenario)
    t = bq[:, 0]
    q = np.empty((n, 7))
    qd = np.empty((n, 7))
    q[:, 0:3] = bq[:, 3:6]
    qd[:, 0:3] = bqd[:, 3:6]
    for i in range(4):
        q[:, 3 + i] = model.sensor(f"w{i}")[:, 1]
        qd[:, 3 + i] = model.sensor(f"wd{i}")[:, 1]
    seat = model.sensor("seat")[:, 3]
    seat_xy = seat_accelerations(model.sensor("seat_surface")[:, 1:4], model.sensor("body_R")[:, 1:10], rv.gravity)
    check_finite(t, (q, qd, seat, bqdd, seat_xy), scenario)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run is caught by the physical bounds
        f = corner_forces(rv, q, qd, road_z, road_v)
    cols = {"t": t, "seat_az": seat, "body_z": q[:, 0], "body_roll": q[:, 1], "body_pitch": q[:, 2],
            "body_roll_acc": bqdd[:, 4], "body_pitch_acc": bqdd[:, 5], "body_z_acc": bqdd[:, 3],
            "body_z_rate": qd[:, 0], "body_roll_rate": qd[:, 1], "body_pitch_rate": qd[:, 2],
            "seat_ax": seat_xy[:, 0], "seat_ay": seat_xy[:, 1]}
    # output travel is measured from this ballast's static position on a level road, the
    # origin of the resolved model's bump_clearance / rebound_clearance (the force laws
    # above work from the kerb design position)
    per = {"road_z": road_z, "travel": f["travel"] - rv.static_travel, "spring_force": f["spring"],
           "damper_force": f["damper"],
           "bumper_force": f["bumper"], "rebound_force": f["rebound"], "antiroll_force": f["antiroll"],
           "tyre_force": f["tyre"], "liftoff": (f["tyre"] <= 0.0).astype(np.int8)}
    for name in CORNER_COLUMNS:
        for i, c in enumerate(CORNERS):
            cols[f"{name}_{c}"] = per[name][:, i]
    extra = {"q": q, "qd": qd, "heave_acc": bqdd[:, 3], "road_v": road_v,
             "tyre_compression": f["tyre_compression"], "travel_rate": f["travel_rate"],
             "travel_design": f["travel"]}
    return TimeHistory(columns=cols, scenario=scenario, ballast=rv.ballast, extra=extra)


# --------------------------------------------------------------------------------------
# linear analysis
# --------------------------------------------------------------------------------------
def natural_frequencies(rv: ResolvedVehicle) -> np.ndarray:
    """The seven undamped natural frequencies (Hz, in ascending order of the eigenvalues
    ``w^2``) of the model linearised by Exudyn about the static equilibrium (constraints
    projected out).  An unstable mode (``w^2 < 0``) has no frequency: NaN, first."""
    model = _Model(rv, with_sensors=False)
    try:
        values = np.array(model.mbs.ComputeODE2Eigenvalues()[0], dtype=float)
    finally:
        model.close()
    values = np.sort(values)
    with np.errstate(invalid="ignore"):
        return np.where(values >= 0.0, np.sqrt(np.maximum(values, 0.0)), np.nan) / (2.0 * math.pi)


def linearized_matrices(rv: ResolvedVehicle) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (ODE2 coordinates, constrained ones
    included) linearised by Exudyn at the static equilibrium; for tests."""
    model = _Model(rv, with_sensors=False)
    try:
        return model.linearized_matrices()
    finally:
        model.close()
