"""Independent hand-written implementations of the 7-DOF ride equations.

These are yardsticks for ``benchmarks/bench_ride.py``: the same equations as the Exudyn
model of ``rh_exudyn.sim.ride_model`` (METHOD section 1, conventions of ``rh_exudyn.mechanics.resolve``),
written again from the parameters of a :class:`~rh_exudyn.mechanics.resolve.ResolvedVehicle`
without calling ``resolve.corner_forces`` / ``generalized_forces`` or Exudyn.

Coordinates ``q = [z, roll, pitch, zw_FL, zw_FR, zw_RL, zw_RR]`` (m, rad, rad, m...),
relative to the kerb design position; roll positive left side up, pitch positive nose
down.  Per corner i at (x_i, y_i) from the sprung CG:

* suspension travel (compression positive) ``c_i = zw_i - (z + y_i roll - x_i pitch)``;
* link forces, positive pushing the body up:
  spring ``P_i + k_i c_i``; damper ``-D_i(-dc_i/dt)`` with ``D_i`` the piecewise-linear
  force/extension-velocity curve extended linearly beyond its end points; jounce bumper
  ``B_i(c_i - b_i)`` for ``c_i > b_i`` (else 0); rebound stop ``-R_i(-c_i - r_i)`` for
  ``-c_i > r_i`` (else 0); anti-roll ``(k_ar/2)(c_L - c_R)`` on the left corner of an
  axle and its opposite on the right;
* tyre (pushing the wheel up): with ``d_i = d0_i + z_road,i - zw_i``,
  ``F_t = max(0, kt d_i + ct (v_road,i - dzw_i/dt))`` if ``d_i > 0`` else 0;
* equations of motion (small angles): ``m z'' = sum S_i - m g``,
  ``[[Jxx, Jxy], [Jxy, Jyy]] [roll'', pitch''] = [sum S_i y_i, -sum S_i x_i]``,
  ``m_i zw_i'' = F_t,i - S_i - m_i g`` with ``S_i`` the sum of the suspension links;
* seat acceleration ``z'' + y_s roll'' - x_s pitch''``.

Two implementations:

* :func:`solve_ivp_run` - a numpy right-hand side (vectorised over the corners) for
  ``scipy.integrate.solve_ivp``; road inputs linearly interpolated in time between the
  samples of the ``(n + 1, 4)`` input arrays.
* :func:`numba_run` - a compiled (numba ``@njit``) fixed-step classical RK4 loop at the
  step of the input arrays (the mid-step road is the mean of the two samples, i.e. the
  same linear interpolation), writing every output at every step (coordinates,
  velocities, accelerations, seat acceleration and all link forces).  Curves are
  evaluated by segment search here and by the hinge decomposition in the numpy
  version, so the two hand models also check each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import integrate, optimize

try:  # numba is optional (the ``bench`` extra)
    import numba
    from numba import njit
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without the extra
    numba = None
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

#: link force order of the outputs
FORCE_NAMES = ("spring", "damper", "bumper", "rebound", "antiroll", "tyre")

# corner parameter columns
_X, _Y, _MU, _K, _PRE, _KAR, _BC, _RC, _KT, _CT, _D0 = range(11)
# curve rows: damper, bumper, rebound
_DAMPER, _BUMPER, _REBOUND = range(3)


@dataclass(frozen=True)
class HandParams:
    """Plain arrays of the model's parameters (SI)."""

    corner: np.ndarray  # (4, 11) columns _X .. _D0
    curve_x: np.ndarray  # (4, 3, nmax) padded curve abscissae (damper, bumper, rebound)
    curve_y: np.ndarray  # (4, 3, nmax)
    curve_n: np.ndarray  # (4, 3) int, number of points of each curve
    body: np.ndarray  # (6,) sprung mass, gravity, seat x, seat y, Jxx, Jyy
    body_minv: np.ndarray  # (3, 3) inverse of the [z, roll, pitch] mass block
    hinge: tuple  # numpy hinge form per curve: (x0, y0, s0, X (4, nh), dS (4, nh)) x 3
    q_static: np.ndarray  # (7,) static equilibrium (flat road), from rv (checked by `equilibrium`)


def params(rv) -> HandParams:
    """Extract the hand models' parameter arrays from a ResolvedVehicle."""
    cs = rv.corners
    corner = np.zeros((4, 11))
    for i, c in enumerate(cs):
        corner[i, _X], corner[i, _Y] = c.position
        corner[i, _MU] = c.unsprung_mass
        corner[i, _K] = c.wheel_rate
        corner[i, _PRE] = c.preload
        corner[i, _KAR] = c.anti_roll_rate
        corner[i, _BC] = c.bump_clearance_design
        corner[i, _RC] = c.rebound_clearance_design
        corner[i, _KT] = c.tyre_rate
        corner[i, _CT] = c.tyre_damping
        corner[i, _D0] = c.tyre_deflection_design
    curves = [[c.damper_curve, c.bumper_curve, c.rebound_curve] for c in cs]
    nmax = max(len(cv.x) for row in curves for cv in row)
    cx = np.zeros((4, 3, nmax))
    cy = np.zeros((4, 3, nmax))
    cn = np.zeros((4, 3), dtype=np.int64)
    for i, row in enumerate(curves):
        for j, cv in enumerate(row):
            n = len(cv.x)
            cx[i, j, :n] = cv.x
            cy[i, j, :n] = cv.y
            cx[i, j, n:] = cv.x[-1]
            cy[i, j, n:] = cv.y[-1]
            cn[i, j] = n
    hinge = tuple(_hinges(cx[:, j], cy[:, j], cn[:, j]) for j in range(3))
    J = np.asarray(rv.inertia_tensor, dtype=float)
    m = float(rv.sprung_mass)
    Mb = np.array([[m, 0.0, 0.0], [0.0, J[0, 0], J[0, 1]], [0.0, J[1, 0], J[1, 1]]])
    body = np.array([m, float(rv.gravity), float(rv.seat[0]), float(rv.seat[1]), J[0, 0], J[1, 1]])
    return HandParams(corner=corner, curve_x=cx, curve_y=cy, curve_n=cn, body=body,
                      body_minv=np.linalg.inv(Mb), hinge=hinge, q_static=np.array(rv.q_static, dtype=float))


def _hinges(cx, cy, cn):
    """Hinge form of four padded curves: y = y0 + s0 (v - x0) + sum dS max(0, v - X)."""
    nh = int(cn.max()) - 2
    x0 = cx[:, 0].copy()
    y0 = cy[:, 0].copy()
    s0 = (cy[:, 1] - cy[:, 0]) / (cx[:, 1] - cx[:, 0])
    X = np.zeros((4, max(nh, 1)))
    dS = np.zeros((4, max(nh, 1)))
    for i in range(4):
        n = int(cn[i])
        s = np.diff(cy[i, :n]) / np.diff(cx[i, :n])
        for k in range(1, n - 1):
            X[i, k - 1] = cx[i, k]
            dS[i, k - 1] = s[k] - s[k - 1]
    return x0, y0, s0, X, dS


def _curve_np(h, v):
    """Evaluate four hinge-form curves at ``v`` (..., 4)."""
    x0, y0, s0, X, dS = h
    out = y0 + s0 * (v - x0)
    return out + np.sum(dS * np.maximum(0.0, v[..., None] - X), axis=-1)


# --------------------------------------------------------------------------------------
# numpy right-hand side (broadcasts over leading axes)
# --------------------------------------------------------------------------------------
def forces_np(p: HandParams, q, qd, rz, rzd):
    """Link forces (6, ..., 4) in FORCE_NAMES order and the generalized force (..., 7)."""
    cp = p.corner
    x, y = cp[:, _X], cp[:, _Y]
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    zc = q[..., 0:1] + q[..., 1:2] * y - q[..., 2:3] * x
    zcd = qd[..., 0:1] + qd[..., 1:2] * y - qd[..., 2:3] * x
    c = q[..., 3:7] - zc
    cd = qd[..., 3:7] - zcd
    spring = cp[:, _PRE] + cp[:, _K] * c
    damper = -_curve_np(p.hinge[_DAMPER], -cd)
    db = c - cp[:, _BC]
    bumper = np.where(db > 0.0, _curve_np(p.hinge[_BUMPER], np.maximum(db, 0.0)), 0.0)
    dr = -c - cp[:, _RC]
    rebound = np.where(dr > 0.0, -_curve_np(p.hinge[_REBOUND], np.maximum(dr, 0.0)), 0.0)
    far = np.zeros_like(c)
    for left, right in ((0, 1), (2, 3)):
        f = 0.5 * cp[left, _KAR] * (c[..., left] - c[..., right])
        far[..., left] = f
        far[..., right] = -f
    comp = cp[:, _D0] + rz - q[..., 3:7]
    ft = cp[:, _KT] * comp + cp[:, _CT] * (rzd - qd[..., 3:7])
    tyre = np.where(comp > 0.0, np.maximum(ft, 0.0), 0.0)
    s = spring + damper + bumper + rebound + far
    m, g = p.body[0], p.body[1]
    gen = np.empty(np.shape(s)[:-1] + (7,))
    gen[..., 0] = s.sum(-1) - m * g
    gen[..., 1] = (s * y).sum(-1)
    gen[..., 2] = -(s * x).sum(-1)
    gen[..., 3:7] = tyre - s - cp[:, _MU] * g
    return (spring, damper, bumper, rebound, far, tyre), gen


def accelerations_np(p: HandParams, q, qd, rz, rzd):
    """Generalized accelerations (..., 7)."""
    _, gen = forces_np(p, q, qd, rz, rzd)
    acc = np.empty_like(gen)
    acc[..., 0:3] = gen[..., 0:3] @ p.body_minv.T
    acc[..., 3:7] = gen[..., 3:7] / p.corner[:, _MU]
    return acc


def seat_np(p: HandParams, qdd):
    return qdd[..., 0] + p.body[3] * qdd[..., 1] - p.body[2] * qdd[..., 2]


def equilibrium(p: HandParams, road_z0=None) -> np.ndarray:
    """Static equilibrium (nonlinear laws) on a road at heights ``road_z0`` (4,)."""
    rz = np.zeros(4) if road_z0 is None else np.asarray(road_z0, dtype=float)
    scale = p.body[0] * p.body[1]
    z7, z4 = np.zeros(7), np.zeros(4)
    sol = optimize.root(lambda q: forces_np(p, q, z7, rz, z4)[1] / scale, p.q_static, method="hybr",
                        options={"xtol": 1e-13})
    if not sol.success:
        raise RuntimeError("hand model: no static equilibrium")
    return sol.x


def solve_ivp_run(p: HandParams, road_z, road_v, time_step, *, t_end=None, rtol=1e-6, atol=None,
                  method="RK45"):
    """Integrate with ``scipy.integrate.solve_ivp`` over the road samples.

    ``t_end`` caps the simulated time (default: the whole input).  Returns
    ``(t, q, qd, qdd, seat, nfev)`` at the sample times up to ``t_end``; the outputs
    (accelerations, seat acceleration) are computed from the dense solution.
    Default ``atol``: 1e-9 m (rad) on positions, 1e-7 m/s (rad/s) on velocities.
    """
    road_z = np.ascontiguousarray(road_z, dtype=float)
    road_v = np.ascontiguousarray(road_v, dtype=float)
    n = road_z.shape[0] - 1
    steps = n if t_end is None else min(n, int(round(t_end / time_step)))
    t_end = steps * time_step
    inv = 1.0 / time_step
    if atol is None:
        atol = np.r_[np.full(7, 1e-9), np.full(7, 1e-7)]
    dz = np.diff(road_z, axis=0)
    dv = np.diff(road_v, axis=0)
    minv, mu = p.body_minv, p.corner[:, _MU]

    def road(t):
        s = t * inv
        k = min(max(int(s), 0), n - 1)
        f = s - k
        return road_z[k] + f * dz[k], road_v[k] + f * dv[k]

    def rhs(t, y):
        rz, rzd = road(t)
        _, gen = forces_np(p, y[:7], y[7:], rz, rzd)
        out = np.empty(14)
        out[:7] = y[7:]
        out[7:10] = minv @ gen[0:3]
        out[10:14] = gen[3:7] / mu
        return out

    q0 = equilibrium(p, road_z[0]) if np.any(road_z[0]) else p.q_static
    t_eval = np.arange(steps + 1) * time_step
    t_eval[-1] = min(t_eval[-1], t_end)
    sol = integrate.solve_ivp(rhs, (0.0, t_end), np.r_[q0, np.zeros(7)], method=method, rtol=rtol, atol=atol,
                              t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    q, qd = sol.y[:7].T, sol.y[7:].T
    qdd = accelerations_np(p, q, qd, road_z[:steps + 1], road_v[:steps + 1])
    return sol.t, q, qd, qdd, seat_np(p, qdd), sol.nfev


# --------------------------------------------------------------------------------------
# numba fixed-step RK4
# --------------------------------------------------------------------------------------
@njit(cache=True, fastmath=False, inline="always")
def _pwl(xs, ys, n, v):
    """Piecewise-linear curve through n points, extended linearly at both ends."""
    if v <= xs[1]:
        k = 0
    elif v >= xs[n - 2]:
        k = n - 2
    else:
        k = 1
        while v > xs[k + 1]:
            k += 1
    return ys[k] + (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k]) * (v - xs[k])


@njit(cache=True, fastmath=False)
def _eval(cp, cx, cy, cn, body, minv, q, qd, rz, rzd, acc, frc):
    """Accelerations into ``acc`` (7,) and link forces into ``frc`` (6, 4)."""
    m = body[0]
    g = body[1]
    c = np.empty(4)
    s = np.empty(4)
    for i in range(4):
        x = cp[i, 0]
        y = cp[i, 1]
        ci = q[3 + i] - (q[0] + y * q[1] - x * q[2])
        cdi = qd[3 + i] - (qd[0] + y * qd[1] - x * qd[2])
        c[i] = ci
        fs = cp[i, 4] + cp[i, 3] * ci
        fd = -_pwl(cx[i, 0], cy[i, 0], cn[i, 0], -cdi)
        fb = 0.0
        d = ci - cp[i, 6]
        if d > 0.0:
            fb = _pwl(cx[i, 1], cy[i, 1], cn[i, 1], d)
        fr = 0.0
        d = -ci - cp[i, 7]
        if d > 0.0:
            fr = -_pwl(cx[i, 2], cy[i, 2], cn[i, 2], d)
        comp = cp[i, 10] + rz[i] - q[3 + i]
        ft = 0.0
        if comp > 0.0:
            ft = cp[i, 8] * comp + cp[i, 9] * (rzd[i] - qd[3 + i])
            if ft < 0.0:
                ft = 0.0
        frc[0, i] = fs
        frc[1, i] = fd
        frc[2, i] = fb
        frc[3, i] = fr
        frc[5, i] = ft
        s[i] = fs + fd + fb + fr
    for left in (0, 2):
        f = 0.5 * cp[left, 5] * (c[left] - c[left + 1])
        frc[4, left] = f
        frc[4, left + 1] = -f
        s[left] += f
        s[left + 1] -= f
    fz = -m * g
    fr_ = 0.0
    fp = 0.0
    for i in range(4):
        fz += s[i]
        fr_ += s[i] * cp[i, 1]
        fp -= s[i] * cp[i, 0]
        acc[3 + i] = (frc[5, i] - s[i]) / cp[i, 2] - g
    for r in range(3):
        acc[r] = minv[r, 0] * fz + minv[r, 1] * fr_ + minv[r, 2] * fp


@njit(cache=True, fastmath=False)
def _rk4_loop(cp, cx, cy, cn, body, minv, q0, road_z, road_v, dt, Q, QD, QDD, SEAT, F):
    n = road_z.shape[0] - 1
    q = q0.copy()
    qd = np.zeros(7)
    k1 = np.empty(7)
    k2 = np.empty(7)
    k3 = np.empty(7)
    k4 = np.empty(7)
    qa = np.empty(7)
    qda = np.empty(7)
    frc = np.empty((6, 4))
    rzm = np.empty(4)
    rvm = np.empty(4)
    xs = body[2]
    ys = body[3]
    # k1 of every step is the output evaluation at its start
    _eval(cp, cx, cy, cn, body, minv, q, qd, road_z[0], road_v[0], k1, frc)
    for step in range(n + 1):
        Q[step] = q
        QD[step] = qd
        QDD[step] = k1
        SEAT[step] = k1[0] + ys * k1[1] - xs * k1[2]
        F[step] = frc
        if step == n:
            break
        for i in range(4):
            rzm[i] = 0.5 * (road_z[step, i] + road_z[step + 1, i])
            rvm[i] = 0.5 * (road_v[step, i] + road_v[step + 1, i])
        h2 = 0.5 * dt
        for j in range(7):
            qa[j] = q[j] + h2 * qd[j]
            qda[j] = qd[j] + h2 * k1[j]
        _eval(cp, cx, cy, cn, body, minv, qa, qda, rzm, rvm, k2, frc)
        v2 = qda.copy()
        for j in range(7):
            qa[j] = q[j] + h2 * v2[j]
            qda[j] = qd[j] + h2 * k2[j]
        _eval(cp, cx, cy, cn, body, minv, qa, qda, rzm, rvm, k3, frc)
        v3 = qda.copy()
        for j in range(7):
            qa[j] = q[j] + dt * v3[j]
            qda[j] = qd[j] + dt * k3[j]
        _eval(cp, cx, cy, cn, body, minv, qa, qda, road_z[step + 1], road_v[step + 1], k4, frc)
        v4 = qda
        for j in range(7):
            q[j] = q[j] + dt / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j])
            qd[j] = qd[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        _eval(cp, cx, cy, cn, body, minv, q, qd, road_z[step + 1], road_v[step + 1], k1, frc)


def numba_run(p: HandParams, road_z, road_v, time_step, q0=None):
    """Fixed-step RK4 over the whole input.  Returns a dict of outputs at every step:
    ``q, qd, qdd`` (n + 1, 7), ``seat`` (n + 1,), ``forces`` (n + 1, 6, 4) in
    FORCE_NAMES order."""
    road_z = np.ascontiguousarray(road_z, dtype=float)
    road_v = np.ascontiguousarray(road_v, dtype=float)
    n1 = road_z.shape[0]
    if q0 is None:
        q0 = equilibrium(p, road_z[0]) if np.any(road_z[0]) else p.q_static
    Q = np.empty((n1, 7))
    QD = np.empty((n1, 7))
    QDD = np.empty((n1, 7))
    SEAT = np.empty(n1)
    F = np.empty((n1, 6, 4))
    _rk4_loop(p.corner, p.curve_x, p.curve_y, p.curve_n, p.body, p.body_minv, np.asarray(q0, dtype=float),
              road_z, road_v, float(time_step), Q, QD, QDD, SEAT, F)
    return {"q": Q, "qd": QD, "qdd": QDD, "seat": SEAT, "forces": F}


def warm_up(p: HandParams) -> float:
    """Compile the numba loop (or load it from the cache); returns the seconds taken."""
    import time
    t0 = time.perf_counter()
    z = np.zeros((3, 4))
    numba_run(p, z, z, 1e-3)
    return time.perf_counter() - t0
