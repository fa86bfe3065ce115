"""An independent nonlinear implementation of the 7-DOF ride model, for tests.

Written from the parameters of a :class:`~rh_exudyn.mechanics.resolve.ResolvedVehicle` only: it
uses neither Exudyn nor :func:`rh_exudyn.mechanics.resolve.corner_forces` /
``generalized_forces`` nor :mod:`rh_exudyn.sim.linear`, so it checks all of them.

Equations
---------
``q = [z, roll, pitch, zw_FL, zw_FR, zw_RL, zw_RR]`` (m, rad, rad, m...), relative to
the kerb design position; ``M q'' = Q(q, q', t)`` with the constant mass matrix
``diag(m_s, [[J_xx, J_xy], [J_xy, J_yy]], m_w...)`` (roll-pitch block of the tensor
about the ballasted CG) and small-angle kinematics: suspension travel (compression
positive) ``c_i = zw_i - (z + y_i roll - x_i pitch)``.  Per corner, forces positive
pushing the body up (and the wheel down):

- spring ``preload + wheel_rate * c``;
- damper ``-D(-c')`` with ``D`` the signed wheel-referred damper curve (x: extension
  velocity, y: tension), ``np.interp`` inside its points and linear extrapolation
  with the end slopes outside;
- jounce bumper ``B(c - bump_clearance_design)`` when ``c`` exceeds the clearance
  (``B`` likewise interpolated/extrapolated), else 0;
- rebound stop ``-R(-c - rebound_clearance_design)`` when the extension exceeds its
  clearance, else 0;
- anti-roll ``(k_ar / 2)(c_L - c_R)`` on the left corner, opposite on the right;

and the tyre pushes the wheel up with
``max(0, k_t (d_t + zr - zw) + c_t (zr' - zw'))`` while its compression
``d_t + zr - zw > 0``, else 0 (unilateral: it lifts off, never pulls).
Gravity acts on every mass.  Generalized forces: ``Q_z = sum F_i - m_s g``,
``Q_roll = sum y_i F_i``, ``Q_pitch = -sum x_i F_i``, ``Q_wi = F_tyre,i - F_i - m_wi g``.

Integrator
----------
Classical fixed-step Runge-Kutta 4 with ``substeps`` sub-steps per road sample (default
8).  Road heights and rates are interpolated linearly between the samples, so within a
sub-step the input is smooth (its kinks fall on sample boundaries).  Outputs are
reported at the samples ``k * time_step``; accelerations are the right-hand side
evaluated there.  The step is small against every period of the model (wheel hop
~13 Hz: ``w h`` ~ 0.01 at 1 ms / 8), so the smooth-phase error is ~1e-8 relative; the
error at the kinks of the force laws (bumper contact, lift-off, the damper's v = 0) is
first order in the sub-step and is bounded by halving the sub-step in the tests.
"""

from __future__ import annotations

import math

import numpy as np


def _curve_eval(xs: np.ndarray, ys: np.ndarray, v: float) -> float:
    """Piecewise-linear curve with linear extrapolation by the end slopes."""
    if v < xs[0]:
        return ys[0] + (ys[1] - ys[0]) / (xs[1] - xs[0]) * (v - xs[0])
    if v > xs[-1]:
        return ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (v - xs[-1])
    return float(np.interp(v, xs, ys))


class ReferenceModel:
    """Right-hand side and link forces of the 7-DOF model (see the module docstring).

    Parameters
    ----------
    rv : ResolvedVehicle
        The vehicle at one ballast.
    """

    def __init__(self, rv):
        self.rv = rv
        cs = rv.corners
        self.x = np.array([c.position[0] for c in cs], dtype=float)
        self.y = np.array([c.position[1] for c in cs], dtype=float)
        self.preload = [float(c.preload) for c in cs]
        self.k = [float(c.wheel_rate) for c in cs]
        self.damper = [(np.array(c.damper_curve.x, float), np.array(c.damper_curve.y, float)) for c in cs]
        self.bump_clr = [float(c.bump_clearance_design) for c in cs]
        self.bumper = [(np.array(c.bumper_curve.x, float), np.array(c.bumper_curve.y, float)) for c in cs]
        self.reb_clr = [float(c.rebound_clearance_design) for c in cs]
        self.rebound = [(np.array(c.rebound_curve.x, float), np.array(c.rebound_curve.y, float)) for c in cs]
        self.k_ar = [float(cs[0].anti_roll_rate), float(cs[2].anti_roll_rate)]
        self.kt = [float(c.tyre_rate) for c in cs]
        self.ct = [float(c.tyre_damping) for c in cs]
        self.dt0 = [float(c.tyre_deflection_design) for c in cs]
        self.mw = np.array([c.unsprung_mass for c in cs], dtype=float)
        J = np.asarray(rv.inertia_tensor, dtype=float)
        M = np.zeros((7, 7))
        M[0, 0] = rv.sprung_mass
        M[1, 1], M[1, 2], M[2, 1], M[2, 2] = J[0, 0], J[0, 1], J[1, 0], J[1, 1]
        M[3:7, 3:7] = np.diag(self.mw)
        self.M = M
        self.Minv = np.linalg.inv(M)
        self.g = float(rv.gravity)
        self.ms = float(rv.sprung_mass)

    # ------------------------------------------------------------------ forces
    def travel(self, q):
        """Suspension travel (m, compression positive), shape (4,)."""
        return q[3:7] - (q[0] + self.y * q[1] - self.x * q[2])

    def link_forces(self, q, qd, zr, vr) -> dict[str, np.ndarray]:
        """Every link force (N, positive pushing the body up; tyre: the wheel up), (4,) each."""
        c = self.travel(q)
        cd = self.travel(qd)
        spring = np.empty(4)
        damper = np.empty(4)
        bumper = np.zeros(4)
        rebound = np.zeros(4)
        tyre = np.zeros(4)
        comp = np.empty(4)
        for i in range(4):
            spring[i] = self.preload[i] + self.k[i] * c[i]
            damper[i] = -_curve_eval(*self.damper[i], -cd[i])
            b = c[i] - self.bump_clr[i]
            if b > 0.0:
                bumper[i] = _curve_eval(*self.bumper[i], b)
            r = -c[i] - self.reb_clr[i]
            if r > 0.0:
                rebound[i] = -_curve_eval(*self.rebound[i], r)
            comp[i] = self.dt0[i] + zr[i] - q[3 + i]
            if comp[i] > 0.0:
                tyre[i] = max(0.0, self.kt[i] * comp[i] + self.ct[i] * (vr[i] - qd[3 + i]))
        fa = 0.5 * self.k_ar[0] * (c[0] - c[1])
        ra = 0.5 * self.k_ar[1] * (c[2] - c[3])
        antiroll = np.array([fa, -fa, ra, -ra])
        return {"travel": c, "travel_rate": cd, "spring": spring, "damper": damper, "bumper": bumper,
                "rebound": rebound, "antiroll": antiroll, "tyre": tyre, "tyre_compression": comp}

    def generalized_forces(self, q, qd, zr, vr) -> np.ndarray:
        """Generalized forces Q (N, N m), gravity included, shape (7,)."""
        f = self.link_forces(q, qd, zr, vr)
        s = f["spring"] + f["damper"] + f["bumper"] + f["rebound"] + f["antiroll"]
        Q = np.empty(7)
        Q[0] = s.sum() - self.ms * self.g
        Q[1] = (self.y * s).sum()
        Q[2] = -(self.x * s).sum()
        Q[3:7] = f["tyre"] - s - self.mw * self.g
        return Q

    def acceleration(self, q, qd, zr, vr) -> np.ndarray:
        """q'' = M^-1 Q, shape (7,)."""
        return self.Minv @ self.generalized_forces(q, qd, zr, vr)

    def seat_acceleration(self, qdd) -> float:
        """Vertical acceleration of the seat point: z'' + y roll'' - x pitch'' (m/s^2)."""
        sx, sy = self.rv.seat
        return qdd[0] + sy * qdd[1] - sx * qdd[2]


def simulate(rv, road_z, road_v, time_step: float, substeps: int = 8, q0=None) -> dict[str, np.ndarray]:
    """Integrate the reference model over sampled road inputs.

    Parameters
    ----------
    rv : ResolvedVehicle
        Vehicle; the run starts at rest in ``q0`` (default ``rv.q_static``).
    road_z, road_v : ndarray, shape (n + 1, 4)
        Road height (m) and rate (m/s) under FL, FR, RL, RR at ``t = k * time_step``,
        interpolated linearly in between.
    time_step : float
        Sample interval of inputs and outputs, s.
    substeps : int
        RK4 steps per sample interval.
    q0 : array_like, shape (7,), optional
        Initial coordinates.

    Returns
    -------
    dict of ndarray
        ``t`` (n+1,); ``q``, ``qd``, ``qdd`` (n+1, 7); ``seat_az`` (n+1,); per corner
        (n+1, 4): ``travel``, ``spring``, ``damper``, ``bumper``, ``rebound``,
        ``antiroll``, ``tyre``, ``tyre_compression``, ``liftoff`` (bool, tyre force <= 0).
    """
    road_z = np.asarray(road_z, dtype=float)
    road_v = np.asarray(road_v, dtype=float)
    n = road_z.shape[0] - 1
    ref = ReferenceModel(rv)
    h = time_step / substeps
    q = np.array(rv.q_static if q0 is None else q0, dtype=float)
    qd = np.zeros(7)
    acc = ref.acceleration
    out_q = np.empty((n + 1, 7))
    out_qd = np.empty((n + 1, 7))
    out_q[0], out_qd[0] = q, qd
    for k in range(n):
        z0, z1 = road_z[k], road_z[k + 1]
        v0, v1 = road_v[k], road_v[k + 1]
        dz, dv = z1 - z0, v1 - v0
        for s in range(substeps):
            a0 = s / substeps
            am = (s + 0.5) / substeps
            a1 = (s + 1.0) / substeps
            zm, vm = z0 + am * dz, v0 + am * dv
            k1v = acc(q, qd, z0 + a0 * dz, v0 + a0 * dv)
            k1x = qd
            k2x = qd + 0.5 * h * k1v
            k2v = acc(q + 0.5 * h * k1x, k2x, zm, vm)
            k3x = qd + 0.5 * h * k2v
            k3v = acc(q + 0.5 * h * k2x, k3x, zm, vm)
            k4x = qd + h * k3v
            k4v = acc(q + h * k3x, k4x, z0 + a1 * dz, v0 + a1 * dv)
            q = q + (h / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            qd = qd + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        out_q[k + 1], out_qd[k + 1] = q, qd
    keys = ("travel", "spring", "damper", "bumper", "rebound", "antiroll", "tyre", "tyre_compression")
    res = {key: np.empty((n + 1, 4)) for key in keys}
    qdd = np.empty((n + 1, 7))
    seat = np.empty(n + 1)
    for k in range(n + 1):
        f = ref.link_forces(out_q[k], out_qd[k], road_z[k], road_v[k])
        for key in keys:
            res[key][k] = f[key]
        qdd[k] = acc(out_q[k], out_qd[k], road_z[k], road_v[k])
        seat[k] = ref.seat_acceleration(qdd[k])
    res.update(t=np.arange(n + 1) * time_step, q=out_q, qd=out_qd, qdd=qdd, seat_az=seat,
               liftoff=res["tyre"] <= 0.0)
    return res


def smooth_step(s):
    """C2 smooth step 0 -> 1 on s in [0, 1] (quintic ``10 s^3 - 15 s^4 + 6 s^5``) and its derivative."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2), 30.0 * s**2 * (1.0 - s) ** 2


def sum_of_sines_road(t, speed, wheelbase, seed=1, f_lo=0.5, f_hi=15.0, n_sines=24, rms=0.004,
                      fade_in=4.0):
    """A smooth, band-limited random road: independent left/right tracks, rear = front delayed.

    Each track is a sum of ``n_sines`` sines in distance with temporal frequencies
    (at ``speed``) log-spaced in [f_lo, f_hi] Hz, amplitudes proportional to 1/f (a
    road-like displacement spectrum), random phases from ``seed``, scaled to ``rms``
    (m) per track and faded in over the first ``fade_in`` m with :func:`smooth_step`
    (the road is exactly flat before x = 0, where the front axle is at t = 0).

    Returns
    -------
    z, zdot : ndarray, shape (len(t), 4)
        Road height (m) and its exact time derivative (m/s) at FL, FR, RL, RR.
    """
    rng = np.random.default_rng(seed)
    f = np.geomspace(f_lo, f_hi, n_sines)
    n = f / speed  # spatial frequency, cycles/m
    amp0 = 1.0 / f
    amp0 = amp0 * rms / math.sqrt(0.5 * np.sum(amp0**2))
    tracks = []
    for _ in range(2):
        tracks.append((amp0, rng.uniform(0.0, 2.0 * math.pi, n_sines)))

    def track(x, amp, ph):
        arg = 2.0 * math.pi * np.outer(x, n) + ph
        zz = np.sin(arg) @ amp
        dz = (np.cos(arg) * (2.0 * math.pi * n)) @ amp  # dz/dx
        w, dw = smooth_step(x / fade_in)
        return w * zz, w * dz + dw / fade_in * zz

    t = np.asarray(t, dtype=float)
    z = np.zeros((t.size, 4))
    zd = np.zeros((t.size, 4))
    for axle, offset in ((0, 0.0), (1, wheelbase)):
        x = speed * t - offset
        for side in range(2):
            zz, dz = track(x, *tracks[side])
            z[:, 2 * axle + side] = zz
            zd[:, 2 * axle + side] = speed * dz
    return z, zd


def pothole_road(t, speed, wheelbase, depth=0.09, length=0.5, edge=0.15, start=3.0, tracks=(True, True)):
    """Height under each corner of a pothole with smoothed (quintic) edges.

    The hole begins ``start`` m ahead of the front axle's position at t = 0, is
    ``length`` m long at the surface, ``depth`` m deep, and each edge descends/rises
    over ``edge`` m (a stand-in for the tyre's enveloping over its contact length).

    Returns
    -------
    z, zdot : ndarray, shape (len(t), 4)
    """
    t = np.asarray(t, dtype=float)
    z = np.zeros((t.size, 4))
    zd = np.zeros((t.size, 4))
    for axle, offset in ((0, 0.0), (1, wheelbase)):
        x = speed * t - offset - start
        down, ddown = smooth_step(x / edge)
        up, dup = smooth_step((x - (length - edge)) / edge)
        zz = -depth * (down - up)
        dz = -depth * (ddown - dup) / edge * speed
        for side in range(2):
            if tracks[side]:
                z[:, 2 * axle + side] = zz
                zd[:, 2 * axle + side] = dz
    return z, zd
