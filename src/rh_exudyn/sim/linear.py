"""The analytic linear 7-DOF ride model: the test oracle of the Exudyn model.

Everything here is built by hand from the parameters of a
:class:`~rh_exudyn.mechanics.resolve.ResolvedVehicle` (no Exudyn, and none of
:mod:`rh_exudyn.mechanics.resolve`'s force functions), so it can check the Exudyn model
independently.  All functions are pure; all quantities are SI.

Coordinates
-----------
``q = [z, roll, pitch, zw_FL, zw_FR, zw_RL, zw_RR]`` (m, rad, rad, m, m, m, m),
relative to the kerb design position, roll positive left side up, pitch positive nose
down; corner positions ``(x_i, y_i)`` from the ballasted sprung CG.  Suspension travel
(compression positive) is ``c_i = zw_i - h_i(q)`` with ``h_i`` the height of the body's
corner point.

Kinematics
----------
Two descriptions of ``h_i`` are offered (keyword ``kinematics``):

``"rxyz"`` (default)
    The exact rigid-body kinematics of the Exudyn model: the body is a
    ``NodeRigidBodyRxyz`` whose rotation matrix is ``A = Ax(roll) Ay(pitch) Az(yaw)``
    with yaw locked at 0, so ``h_i = z + y_i sin(roll) - x_i cos(roll) sin(pitch)`` and
    the body-frame angular velocity is
    ``omega = roll' [cos(pitch), 0, sin(pitch)] + pitch' [0, 1, 0]``.  Linearised about
    the static state ``rv.q_static`` this gives (i) a rotational mass matrix
    ``G^T J G`` that depends on the static pitch (``J_xx cos^2 + 2 J_xz sin cos +
    J_zz sin^2`` in roll; the roll-pitch term ``J_xy cos + J_yz sin``) and (ii) a
    geometric stiffness ``F_i d^2 c_i / dq^2`` from the static link forces ``F_i``
    (preloads of several kN acting through the corner's curved path).  Both are of
    order ``pitch_static^2`` or ``pitch_static`` (1e-5 .. 1e-3 relative for the bundled
    car); they are what makes this oracle agree with Exudyn's eigenvalues to ~1e-9.

``"small_angle"``
    The small-angle kinematics of :mod:`rh_exudyn.mechanics.resolve`:
    ``h_i = z + y_i roll - x_i pitch``; mass matrix ``diag(m, [[J_xx, J_xy],
    [J_xy, J_yy]], m_w)`` (the roll-pitch block of the tensor about the CG); no
    geometric stiffness.

With yaw locked, the products of inertia ``J_xz`` and ``J_yz`` act only through the
static pitch (``"rxyz"``); ``J_xy`` couples roll and pitch directly.  The tensor's
off-diagonal entries are used as stored (tensor entries, i.e. ``-sum m x y``).

Linearisation
-------------
About ``rv.q_static`` at rest on a flat road (road height 0).  The suspension rate of a
corner is its wheel rate plus the local slope of a jounce bumper or rebound stop that is
engaged at the static position (at a breakpoint of the curve, the mean of the two
neighbouring slopes).  Tyres are assumed in contact at static (checked).  Dampers are
linearised by a documented rule (see :func:`damping_matrix`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

KINEMATICS = ("rxyz", "small_angle")
DAMPER_SLOPES = ("mean", "rebound", "compression")

#: output names accepted by :func:`frequency_response`
OUTPUTS = ("seat_az", "q", "travel", "tyre_force")


# --------------------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------------------
def _check_kinematics(kinematics: str) -> str:
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    return kinematics


def _local_slope(curve, v: float) -> float:
    """Slope of ``curve`` at ``v``; at a breakpoint the mean of the two neighbouring slopes."""
    left, right = curve.slope_sides(v)
    return 0.5 * (left + right)


# --------------------------------------------------------------------------------------
# kinematics
# --------------------------------------------------------------------------------------
def _body_angles(q) -> tuple[float, float]:
    return float(q[1]), float(q[2])


def corner_heights(rv, q, kinematics: str = "rxyz") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body corner heights and their first and second derivatives.

    Parameters
    ----------
    rv : ResolvedVehicle
        Vehicle at one ballast.
    q : array_like, shape (7,)
        Coordinates (m, rad).
    kinematics : {"rxyz", "small_angle"}
        See the module docstring.

    Returns
    -------
    h : ndarray, shape (4,)
        Corner heights ``h_i`` (m) relative to the design position.
    dh : ndarray, shape (4, 3)
        ``d h_i / d(z, roll, pitch)`` (1, m/rad, m/rad).
    d2h : ndarray, shape (4, 3, 3)
        Second derivatives (m/rad^2).
    """
    _check_kinematics(kinematics)
    q = np.asarray(q, dtype=float)
    phi, th = _body_angles(q)
    h = np.zeros(4)
    dh = np.zeros((4, 3))
    d2h = np.zeros((4, 3, 3))
    for i, cor in enumerate(rv.corners):
        x, y = cor.position
        if kinematics == "rxyz":
            sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
            h[i] = q[0] + y * sp - x * cp * st
            dh[i] = (1.0, y * cp + x * sp * st, -x * cp * ct)
            d2h[i, 1, 1] = -y * sp + x * cp * st
            d2h[i, 1, 2] = d2h[i, 2, 1] = x * sp * ct
            d2h[i, 2, 2] = x * cp * st
        else:
            h[i] = q[0] + y * phi - x * th
            dh[i] = (1.0, y, -x)
    return h, dh, d2h


def travel_jacobian(rv, q=None, kinematics: str = "rxyz") -> np.ndarray:
    """Jacobian ``B = d c / d q`` of the suspension travel (compression positive).

    Parameters
    ----------
    rv : ResolvedVehicle
    q : array_like, shape (7,), optional
        Linearisation point; default ``rv.q_static``.
    kinematics : {"rxyz", "small_angle"}

    Returns
    -------
    ndarray, shape (4, 7)
        Travel per unit coordinate (1, m/rad).
    """
    q = rv.q_static if q is None else q
    _, dh, _ = corner_heights(rv, q, kinematics)
    B = np.zeros((4, 7))
    B[:, 0:3] = -dh
    B[:, 3:7] = np.eye(4)
    return B


def point_row(rv, point, q=None, kinematics: str = "rxyz") -> np.ndarray:
    """Row ``d h_P / d q`` (1, m/rad) of the height of a body point ``point = (x, y)`` from the CG."""
    q = rv.q_static if q is None else q
    _check_kinematics(kinematics)
    phi, th = _body_angles(q)
    x, y = point
    row = np.zeros(7)
    if kinematics == "rxyz":
        row[0:3] = (1.0, y * math.cos(phi) + x * math.sin(phi) * math.sin(th), -x * math.cos(phi) * math.cos(th))
    else:
        row[0:3] = (1.0, y, -x)
    return row


# --------------------------------------------------------------------------------------
# static state (own force laws)
# --------------------------------------------------------------------------------------
def static_link_forces(rv, q=None, kinematics: str = "rxyz") -> dict[str, np.ndarray]:
    """Link forces at rest on a flat road, from the vehicle's parameters.

    Parameters
    ----------
    rv : ResolvedVehicle
    q : array_like, shape (7,), optional
        Coordinates; default ``rv.q_static``.
    kinematics : {"rxyz", "small_angle"}

    Returns
    -------
    dict of ndarray, each shape (4,)
        ``travel`` (m, compression positive); ``spring``, ``bumper``, ``rebound``,
        ``antiroll`` (N, positive pushing the body up), ``suspension`` (their sum, N),
        ``rate`` (N/m, wheel rate plus engaged stop slopes), ``tyre_compression`` (m),
        ``tyre`` (N, pushing the wheel up).
    """
    q = np.asarray(rv.q_static if q is None else q, dtype=float)
    h, _, _ = corner_heights(rv, q, kinematics)
    c = q[3:7] - h
    out = {k: np.zeros(4) for k in ("spring", "bumper", "rebound", "antiroll", "rate", "tyre_compression", "tyre")}
    for i, cor in enumerate(rv.corners):
        out["spring"][i] = cor.preload + cor.wheel_rate * c[i]
        rate = cor.wheel_rate
        bx = c[i] - cor.bump_clearance_design
        if bx > 0.0:
            out["bumper"][i] = float(cor.bumper_curve(bx))
            rate += _local_slope(cor.bumper_curve, bx)
        elif bx == 0.0:  # exactly at contact: mean of 0 and the first slope
            rate += 0.5 * cor.bumper_curve.slope_sides(0.0)[1]
        rx = -c[i] - cor.rebound_clearance_design
        if rx > 0.0:
            out["rebound"][i] = -float(cor.rebound_curve(rx))
            rate += _local_slope(cor.rebound_curve, rx)
        elif rx == 0.0:
            rate += 0.5 * cor.rebound_curve.slope_sides(0.0)[1]
        out["rate"][i] = rate
        comp = cor.tyre_deflection_design - q[3 + i]
        out["tyre_compression"][i] = comp
        out["tyre"][i] = max(0.0, cor.tyre_rate * comp) if comp > 0.0 else 0.0
    for left, right in ((0, 1), (2, 3)):
        f = 0.5 * rv.corners[left].anti_roll_rate * (c[left] - c[right])
        out["antiroll"][left] = f
        out["antiroll"][right] = -f
    out["travel"] = c
    out["suspension"] = out["spring"] + out["bumper"] + out["rebound"] + out["antiroll"]
    return out


def static_residual(rv, q=None, kinematics: str = "small_angle") -> np.ndarray:
    """Generalized force (N, N m) at rest on a flat road; zero at a static equilibrium.

    Parameters
    ----------
    rv : ResolvedVehicle
    q : array_like, shape (7,), optional
        Coordinates; default ``rv.q_static``.
    kinematics : {"rxyz", "small_angle"}
        Default ``"small_angle"``, the description in which ``resolve`` solves the
        equilibrium.

    Returns
    -------
    ndarray, shape (7,)
    """
    q = np.asarray(rv.q_static if q is None else q, dtype=float)
    f = static_link_forces(rv, q, kinematics)
    _, dh, _ = corner_heights(rv, q, kinematics)
    g = rv.gravity
    Q = np.zeros(7)
    Q[0:3] = dh.T @ f["suspension"]
    Q[0] -= rv.sprung_mass * g
    Q[3:7] = f["tyre"] - f["suspension"] - np.array([c.unsprung_mass for c in rv.corners]) * g
    return Q


def linear_static_equilibrium(rv) -> np.ndarray:
    """Static equilibrium (m, rad) from the design position by one linear solve.

    Exact when no bumper or rebound stop is engaged at the static position and every
    tyre is in contact (all laws are then linear in ``q`` with small-angle kinematics).

    Returns
    -------
    ndarray, shape (7,)
    """
    zero = np.zeros(7)
    K = stiffness_matrix(rv, kinematics="small_angle", q=zero)
    return np.linalg.solve(K, static_residual(rv, zero, "small_angle"))


# --------------------------------------------------------------------------------------
# matrices
# --------------------------------------------------------------------------------------
def mass_matrix(rv, kinematics: str = "rxyz", q=None) -> np.ndarray:
    """Mass matrix of the 7 free coordinates, kg and kg m^2.

    Parameters
    ----------
    rv : ResolvedVehicle
        Its ``inertia_tensor`` (3x3, about the ballasted sprung CG, tensor entries).
    kinematics : {"rxyz", "small_angle"}
        ``"rxyz"``: ``G^T J G`` at the static pitch (module docstring);
        ``"small_angle"``: the roll-pitch block ``[[J_xx, J_xy], [J_xy, J_yy]]``.
    q : array_like, shape (7,), optional
        Linearisation point; default ``rv.q_static``.

    Returns
    -------
    ndarray, shape (7, 7)
    """
    _check_kinematics(kinematics)
    q = np.asarray(rv.q_static if q is None else q, dtype=float)
    J = np.asarray(rv.inertia_tensor, dtype=float)
    M = np.zeros((7, 7))
    M[0, 0] = rv.sprung_mass
    if kinematics == "rxyz":
        th = float(q[2])
        G = np.array([[math.cos(th), 0.0], [0.0, 1.0], [math.sin(th), 0.0]])  # omega_body = G [roll', pitch']
    else:
        G = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    M[1:3, 1:3] = G.T @ J @ G
    for i, cor in enumerate(rv.corners):
        M[3 + i, 3 + i] = cor.unsprung_mass
    return M


def stiffness_matrix(rv, kinematics: str = "rxyz", q=None) -> np.ndarray:
    """Stiffness matrix about the static state, N/m, N/rad, N m/rad.

    Springs (wheel rate, plus the local slope of any stop engaged at static), anti-roll
    couplings (force on the left corner ``(k_ar/2)(c_L - c_R)``, opposite on the right,
    METHOD section 3), tyres, and with ``"rxyz"`` the geometric stiffness of the static
    link forces.  It is the Hessian of the potential energy, hence symmetric.

    Parameters
    ----------
    rv : ResolvedVehicle
    kinematics : {"rxyz", "small_angle"}
    q : array_like, shape (7,), optional
        Linearisation point; default ``rv.q_static``.

    Returns
    -------
    ndarray, shape (7, 7)
    """
    q = np.asarray(rv.q_static if q is None else q, dtype=float)
    f = static_link_forces(rv, q, kinematics)
    if np.any(f["tyre_compression"] <= 0.0):
        raise ValueError("a tyre is out of contact at the linearisation point")
    _, _, d2h = corner_heights(rv, q, kinematics)
    B = travel_jacobian(rv, q, kinematics)
    K = B.T @ np.diag(f["rate"]) @ B
    # geometric stiffness: F_i d2c_i/dq2 with d2c_i = -d2h_i (body block)
    for i in range(4):
        K[0:3, 0:3] -= (f["spring"][i] + f["bumper"][i] + f["rebound"][i] + f["antiroll"][i]) * d2h[i]
    for left, right in ((0, 1), (2, 3)):
        b = B[left] - B[right]
        K += 0.5 * rv.corners[left].anti_roll_rate * np.outer(b, b)
    for i, cor in enumerate(rv.corners):
        K[3 + i, 3 + i] += cor.tyre_rate
    return 0.5 * (K + K.T)


def damper_rates(rv, damper_slope="mean") -> np.ndarray:
    """Linear damping coefficient of each corner's damper, N s/m of wheel travel.

    Parameters
    ----------
    rv : ResolvedVehicle
    damper_slope : {"mean", "rebound", "compression"} or float
        ``"mean"`` (default): the mean of the curve's slopes just on the compression and
        just on the rebound side of v = 0 (the first segment of each branch);
        ``"rebound"`` / ``"compression"``: that side's slope only; a float ``v > 0``
        (m/s): the secant ``(F(v) - F(-v)) / (2 v)``, an equivalent linearisation for
        a travel-velocity amplitude of about ``v``.

    Returns
    -------
    ndarray, shape (4,)
    """
    out = np.zeros(4)
    for i, cor in enumerate(rv.corners):
        curve = cor.damper_curve
        left, right = curve.slope_sides(0.0)  # left: compression side (x < 0), right: rebound
        if isinstance(damper_slope, str):
            if damper_slope == "mean":
                out[i] = 0.5 * (left + right)
            elif damper_slope == "rebound":
                out[i] = right
            elif damper_slope == "compression":
                out[i] = left
            else:
                raise ValueError(f"damper_slope must be one of {DAMPER_SLOPES} or a velocity, got {damper_slope!r}")
        else:
            v = float(damper_slope)
            if not v > 0.0:
                raise ValueError(f"a secant damper velocity must be > 0 m/s, got {v}")
            out[i] = float(curve(v) - curve(-v)) / (2.0 * v)
    return out


def damping_matrix(rv, damper_slope="mean", kinematics: str = "rxyz", q=None) -> np.ndarray:
    """Damping matrix about the static state, N s/m (dampers and tyre dampers).

    The damper force on the body, ``-curve(extension velocity)``, is linearised as
    ``d_i * travel_rate_i`` with ``d_i`` from :func:`damper_rates`.

    Parameters
    ----------
    rv : ResolvedVehicle
    damper_slope : {"mean", "rebound", "compression"} or float
        See :func:`damper_rates`.
    kinematics : {"rxyz", "small_angle"}
    q : array_like, shape (7,), optional
        Linearisation point; default ``rv.q_static``.

    Returns
    -------
    ndarray, shape (7, 7)
    """
    B = travel_jacobian(rv, q, kinematics)
    C = B.T @ np.diag(damper_rates(rv, damper_slope)) @ B
    for i, cor in enumerate(rv.corners):
        C[3 + i, 3 + i] += cor.tyre_damping
    return C


# --------------------------------------------------------------------------------------
# modal analysis
# --------------------------------------------------------------------------------------
def modes(rv, kinematics: str = "rxyz") -> tuple[np.ndarray, np.ndarray]:
    """Undamped natural frequencies and mass-normalised mode shapes.

    Solves ``K v = w^2 M v``.

    Parameters
    ----------
    rv : ResolvedVehicle
    kinematics : {"rxyz", "small_angle"}

    Returns
    -------
    f_hz : ndarray, shape (7,)
        Natural frequencies, Hz, in ascending order of ``w^2``.  A mode with ``w^2 < 0``
        (the static state is not a minimum of the potential: the mode diverges) has no
        frequency and is NaN; such modes come first.
    shapes : ndarray, shape (7, 7)
        Column ``j`` is the mode shape of ``f_hz[j]`` (``v^T M v = 1``).
    """
    M = mass_matrix(rv, kinematics)
    K = stiffness_matrix(rv, kinematics)
    w2, v = linalg.eigh(K, M)
    order = np.argsort(w2)
    return frequencies_hz(w2[order]), v[:, order]


def frequencies_hz(w2) -> np.ndarray:
    """``sqrt(w^2) / (2 pi)`` of eigenvalues ``w^2`` (rad^2/s^2), Hz; NaN where ``w^2 < 0``
    (an unstable mode has no frequency, and ``sqrt(|w^2|)`` would invent one)."""
    w2 = np.asarray(w2, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.where(w2 >= 0.0, np.sqrt(np.maximum(w2, 0.0)), np.nan) / (2.0 * math.pi)


def natural_frequencies(rv, kinematics: str = "rxyz") -> np.ndarray:
    """The seven undamped natural frequencies of the linearised model.

    Generalized eigenproblem ``K v = w^2 M v`` with :func:`mass_matrix` and
    :func:`stiffness_matrix` about ``rv.q_static``.

    Parameters
    ----------
    rv : ResolvedVehicle
    kinematics : {"rxyz", "small_angle"}
        ``"rxyz"`` (default) matches the Exudyn model's rigid-body kinematics.

    Returns
    -------
    ndarray, shape (7,)
        ``w / (2 pi)``, Hz, ascending; NaN (first) for an unstable mode, see :func:`modes`.
    """
    return modes(rv, kinematics)[0]


def damped_modes(rv, damper_slope="mean", kinematics: str = "rxyz") -> tuple[np.ndarray, np.ndarray]:
    """Damped modes of the linearised model: natural frequencies (Hz) and damping ratios.

    Eigenvalues ``lambda`` of the first-order form of ``M q'' + C q' + K q = 0``; each
    underdamped mode is one conjugate pair, reported by its member with
    ``Im(lambda) > 0``.  Overdamped modes (real pairs) are left out, so fewer than
    seven values can be returned.

    Parameters
    ----------
    rv : ResolvedVehicle
    damper_slope : see :func:`damper_rates`
    kinematics : {"rxyz", "small_angle"}

    Returns
    -------
    f_hz : ndarray, shape (<= 7,)
        Undamped natural frequency of each mode, ``|lambda| / (2 pi)``, Hz, ascending.
    zeta : ndarray, same shape
        Damping ratio ``-Re(lambda) / |lambda|``.
    """
    M = mass_matrix(rv, kinematics)
    K = stiffness_matrix(rv, kinematics)
    C = damping_matrix(rv, damper_slope, kinematics)
    n = 7
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    Minv = np.linalg.inv(M)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ C
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 1e-9 * np.abs(lam)]
    lam = lam[np.argsort(np.abs(lam))]
    wn = np.abs(lam)
    return wn / (2.0 * math.pi), -lam.real / wn


# --------------------------------------------------------------------------------------
# frequency response
# --------------------------------------------------------------------------------------
_CORNER_INDEX = {"FL": 0, "FR": 1, "RL": 2, "RR": 3}


def input_weights(rv, inputs, f_hz, speed=None) -> np.ndarray:
    """Complex road-height amplitudes at the four corners per unit input.

    Parameters
    ----------
    rv : ResolvedVehicle
    inputs : str or array_like of 4 complex
        ``"heave"`` (all corners +1), ``"roll"`` (left +1/2, right -1/2: unit height
        difference across the track), ``"left"`` / ``"right"`` (one track),
        ``"front"`` / ``"rear"`` (one axle), ``"FL"``, ``"FR"``, ``"RL"``, ``"RR"``
        (one corner), or explicit weights.
    f_hz : array_like, shape (nf,)
        Frequencies, Hz.
    speed : float, optional
        Forward speed (m/s).  If given, the rear corners' weights are multiplied by
        ``exp(-i w L / V)``: the rear wheels see the front wheels' road ``L / V`` later
        (use with ``heave``, ``roll``, ``left``, ``right``, where the front input
        defines the road).

    Returns
    -------
    ndarray, shape (nf, 4), complex
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if isinstance(inputs, str):
        table = {"heave": [1, 1, 1, 1], "roll": [0.5, -0.5, 0.5, -0.5], "left": [1, 0, 1, 0],
                 "right": [0, 1, 0, 1], "front": [1, 1, 0, 0], "rear": [0, 0, 1, 1]}
        if inputs in table:
            w = np.array(table[inputs], dtype=complex)
        elif inputs in _CORNER_INDEX:
            w = np.zeros(4, dtype=complex)
            w[_CORNER_INDEX[inputs]] = 1.0
        else:
            raise ValueError(f"unknown input {inputs!r}")
    else:
        w = np.asarray(inputs, dtype=complex).reshape(4)
    W = np.tile(w, (f.size, 1))
    if speed is not None:
        if not speed > 0.0:
            raise ValueError(f"speed must be > 0 m/s, got {speed}")
        delay = rv.wheelbase / float(speed)
        W[:, 2:4] *= np.exp(-2j * math.pi * f * delay)[:, None]
    return W


def frequency_response(rv, f_hz, inputs="heave", output: str = "seat_az", speed=None,
                       damper_slope="mean", kinematics: str = "rxyz") -> np.ndarray:
    """Steady-state response of the linearised model to sinusoidal road heights.

    ``M q'' + C q' + K q = E (k_t zr + c_t zr')``, ``zr = Re(W exp(i w t))`` with the
    corner weights ``W`` of :func:`input_weights`.

    Parameters
    ----------
    rv : ResolvedVehicle
    f_hz : array_like, shape (nf,)
        Frequencies, Hz (> 0).
    inputs : str or array_like
        See :func:`input_weights`.
    output : {"seat_az", "q", "travel", "tyre_force"}
        ``"seat_az"``: vertical acceleration at ``rv.seat`` per m of road height
        ((m/s^2)/m, shape (nf,)); ``"q"``: coordinates per m (shape (nf, 7));
        ``"travel"``: suspension travel per m (nf, 4); ``"tyre_force"``: dynamic tyre
        force per m (N/m, (nf, 4)).
    speed : float, optional
        Forward speed, m/s, for the rear wheels' delay ``L / V``.
    damper_slope : see :func:`damper_rates`
    kinematics : {"rxyz", "small_angle"}

    Returns
    -------
    ndarray, complex
    """
    if output not in OUTPUTS:
        raise ValueError(f"output must be one of {OUTPUTS}, got {output!r}")
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    M = mass_matrix(rv, kinematics)
    K = stiffness_matrix(rv, kinematics)
    C = damping_matrix(rv, damper_slope, kinematics)
    W = input_weights(rv, inputs, f, speed)
    kt = np.array([c.tyre_rate for c in rv.corners])
    ct = np.array([c.tyre_damping for c in rv.corners])
    Q = np.zeros((f.size, 7), dtype=complex)
    for j, fj in enumerate(f):
        w = 2.0 * math.pi * fj
        rhs = np.zeros(7, dtype=complex)
        rhs[3:7] = (kt + 1j * w * ct) * W[j]
        Q[j] = np.linalg.solve(K - w**2 * M + 1j * w * C, rhs)
    if output == "q":
        return Q
    if output == "seat_az":
        row = point_row(rv, rv.seat, None, kinematics)
        return -(2.0 * math.pi * f) ** 2 * (Q @ row)
    if output == "travel":
        return Q @ travel_jacobian(rv, None, kinematics).T
    w = 2.0 * math.pi * f[:, None]
    return (kt + 1j * w * ct) * (W - Q[:, 3:7])
