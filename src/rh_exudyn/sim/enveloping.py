"""Tyre enveloping: the road a tyre's contact patch feels (moving average, or the two-cam
"tandem" basic-function model of Schmeitz and Pacejka), on raw heights or a whole
:class:`~rh_exudyn.sim.profile.RoadProfile`.  SI only.
"""

from __future__ import annotations

import math

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.roads import DEFAULT_DX
from rh_exudyn.sim.profile import RoadProfile, _as_1d
from rh_exudyn.sim.road_checks import _choice, _in_range, _positive

#: Names accepted by :func:`envelop` ``method``.
ENVELOPING_METHODS = ("tandem", "moving_average", "none")


# --------------------------------------------------------------------------------------
# tyre enveloping
# --------------------------------------------------------------------------------------

def _is_uniform(x: np.ndarray) -> bool:
    d = np.diff(x)
    return bool(np.all(np.abs(d - d[0]) <= 1e-9 * d[0]))


def _cumint(z: np.ndarray, h: float) -> np.ndarray:
    """Cumulative integral of a piecewise-linear signal on a uniform grid (trapezoid)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * h * (z[1:] + z[:-1]))])


def _integral_at(xq, x0: float, h: float, z: np.ndarray, cum: np.ndarray) -> np.ndarray:
    """Exact integral from the first grid point to ``xq`` of the linear interpolant."""
    s = (np.asarray(xq) - x0) / h
    i = np.clip(np.floor(s).astype(int), 0, len(z) - 2)
    u = (s - i) * h
    slope = (z[i + 1] - z[i]) / h
    return cum[i] + z[i] * u + 0.5 * slope * u * u


def _check_method(method) -> str:
    return _choice("method", method, ENVELOPING_METHODS)


def _cam_params(contact_length, cam_half_length, cam_height, cam_order, shift):
    a_e = _positive("cam_half_length", cam_half_length)
    b_e = _positive("cam_height", cam_height)
    c_e = _in_range("cam_order", cam_order, 1.0, 10.0, "(dimensionless)")
    shift = _in_range("shift", shift, 0.0, 2.0, "(dimensionless, times contact_length)")
    return a_e, b_e, c_e, shift * contact_length


def _filter_uniform(x0: float, h: float, z: np.ndarray, contact_length: float, method: str,
                    a_e: float, b_e: float, c_e: float, l_s: float) -> np.ndarray:
    """Enveloped heights at the grid points x0 + i h of a uniformly sampled z, the road
    being flat beyond both ends."""
    n = z.size
    if method == "moving_average":
        half = 0.5 * contact_length
        pad = int(math.ceil(half / h)) + 2
        ref = z[0]
        zp = np.concatenate([np.zeros(pad), z - ref, np.full(pad, z[-1] - ref)])
        xp0 = x0 - pad * h
        cum = _cumint(zp, h)
        xg = x0 + h * np.arange(n)
        ma = (_integral_at(xg + half, xp0, h, zp, cum) - _integral_at(xg - half, xp0, h, zp, cum)) / contact_length
        return ref + ma
    # tandem: cam bottom height Z(X) = max_xi [ z(X + xi) - s(xi) ], |xi| <= a_e
    j_max = int(math.floor(a_e / h + 1e-9))
    pad_s = int(math.ceil(0.5 * l_s / h)) + 2
    pad = j_max + pad_s
    zp = np.concatenate([np.full(pad, z[0]), z, np.full(pad, z[-1])])
    m = zp.size
    lo, hi = j_max, m - j_max                     # Z valid on zp indices [lo, hi)
    cam_z = zp[lo:hi].copy()                      # xi = 0: s(0) = 0
    for j in range(1, j_max + 1):
        r = min(1.0, j * h / a_e)
        s = b_e * (1.0 - (1.0 - r ** c_e) ** (1.0 / c_e))
        np.maximum(cam_z, zp[lo + j:hi + j] - s, out=cam_z)
        np.maximum(cam_z, zp[lo - j:hi - j] - s, out=cam_z)
    xc = x0 + h * (np.arange(lo, hi) - pad)       # positions of cam_z
    xg = x0 + h * np.arange(n)
    if l_s == 0.0:
        return cam_z[pad_s:pad_s + n]
    front = np.interp(xg + 0.5 * l_s, xc, cam_z)
    rear = np.interp(xg - 0.5 * l_s, xc, cam_z)
    return 0.5 * (front + rear)


def _filter_reach(method: str, contact_length: float, a_e: float, l_s: float) -> float:
    if method == "moving_average":
        return 0.5 * contact_length
    if method == "tandem":
        return a_e + 0.5 * l_s
    return 0.0


def envelop(x, z, contact_length: float, method: str = "tandem", *, cam_half_length: float = 0.30,
            cam_height: float = 0.30, cam_order: float = 1.8, shift: float = 0.8,
            dx: float | None = None) -> np.ndarray:
    """Effective road height felt by a tyre (enveloping filter), at the points ``x``.

    Parameters
    ----------
    x : array_like of float, shape (n,)
        Road positions, m, strictly increasing.
    z : array_like of float, shape (n,)
        Road height at ``x``, m (linear between samples, flat beyond both ends).
    contact_length : float
        Tyre contact-patch length 2a, m (> 0; ignored for ``method="none"``).
    method : {"tandem", "moving_average", "none"}, default "tandem"
        ``"moving_average"``: mean road height over ``[X - a, X + a]`` (exact integral
        of the linear interpolant).  ``"tandem"``: the two-cam basic-function model
        (Schmeitz 2004; Pacejka, *Tire and Vehicle Dynamics*, ch. 10): a cam with the
        super-elliptical contour ``(xi/a_e)^c_e + (zeta/b_e)^c_e = 1`` rests on the road
        at each position X, its bottom height being ``max_xi [z(X + xi) - s(xi)]``
        (``s`` = contour height above its bottom); two such cams ride at
        ``X +- l_s/2`` and the effective height is their mean.  ``"none"``: ``z``.
    cam_half_length : float, default 0.30
        Cam semi-axis a_e along the road, m.  Schmeitz found a_e close to the tyre's
        free radius r0; 0.30 m is a typical passenger-car value.
    cam_height : float, default 0.30
        Cam semi-axis b_e, m (of the order of r0).
    cam_order : float, default 1.8
        Super-ellipse exponent c_e (2 = ellipse; 1.8 is the MF-Swift default
        ``ELLIPS_ORDER``).
    shift : float, default 0.8
        Tandem base length as a fraction of the contact length, ``l_s = shift *
        contact_length`` (MF-Swift ``ELLIPS_SHIFT`` default 0.8).
    dx : float, optional
        Step of the internal uniform grid, m.  A uniformly sampled input is used as
        is; otherwise the profile is resampled by linear interpolation on a grid of
        step ``dx`` (default: the smaller of 5 mm and the median input spacing),
        filtered, and the result interpolated back onto ``x``.

    Returns
    -------
    ndarray, shape (n,)
        Effective height at ``x``, m.  A constant road is returned exactly; a long wave
        is kept nearly unchanged (moving average: factor ``sinc(2a/lambda)``; tandem:
        about ``cos(pi l_s / lambda)`` at the crests); a short obstacle becomes a
        longer bump of lower or equal peak.
    """
    method = _check_method(method)
    xa = _as_1d("x", x)
    za = _as_1d("z", z)
    if xa.size != za.size or xa.size < 2:
        raise SpecError(f"x and z must have the same length >= 2, got {xa.size} and {za.size}", key="x")
    if not (np.all(np.isfinite(xa)) and np.all(np.isfinite(za))):
        raise SpecError("x and z must be finite (m)", key="x")
    if np.any(np.diff(xa) <= 0):
        raise SpecError("x must be strictly increasing", key="x")
    if method == "none":
        return za.copy()
    contact_length = _positive("contact_length", contact_length)
    a_e, b_e, c_e, l_s = _cam_params(contact_length, cam_half_length, cam_height, cam_order, shift)
    if _is_uniform(xa) and dx is None:
        return _filter_uniform(xa[0], float(xa[1] - xa[0]), za, contact_length, method, a_e, b_e, c_e, l_s)
    h = _grid_step(xa, dx)
    xu, zu = _resample(xa, za, h)
    zf = _filter_uniform(xu[0], h, zu, contact_length, method, a_e, b_e, c_e, l_s)
    return np.interp(xa, xu, zf)


def _grid_step(x: np.ndarray, dx) -> float:
    if dx is None:
        return float(min(DEFAULT_DX, np.median(np.diff(x))))
    return _in_range("dx", dx, 1e-5, 0.05, "m")


def _resample(x: np.ndarray, z: np.ndarray, h: float, extend: float = 0.0):
    n = int(math.ceil((x[-1] - x[0] + 2.0 * extend) / h - 1e-9))
    xu = (x[0] - extend) + h * np.arange(n + 1)
    return xu, np.interp(xu, x, z)


def envelop_profile(profile: RoadProfile, contact_length: float, method: str = "tandem", *,
                    cam_half_length: float = 0.30, cam_height: float = 0.30, cam_order: float = 1.8,
                    shift: float = 0.8, dx: float | None = None) -> RoadProfile:
    """Enveloped copy of a profile on a uniform grid (both tracks).

    Parameters
    ----------
    profile : RoadProfile
        Raw road.
    contact_length, method, cam_half_length, cam_height, cam_order, shift
        As in :func:`envelop`.
    dx : float, optional
        Grid step, m; default the smaller of 5 mm and the median spacing of ``profile``.

    Returns
    -------
    RoadProfile
        Sampled uniformly from ``x[0] - reach`` to ``x[-1] + reach`` (reach = how far
        ahead/behind the filter looks: ``a_e + l_s/2`` for the tandem, ``a`` for the
        moving average), so the enveloped response to features near the ends is kept
        whole; beyond its ends it is flat at the raw end heights, as the raw road.
        ``method="none"`` returns ``profile`` itself.
    """
    method = _check_method(method)
    if not isinstance(profile, RoadProfile):
        raise SpecError(f"profile must be a RoadProfile, got {type(profile).__name__}", key="profile")
    if method == "none":
        return profile
    contact_length = _positive("contact_length", contact_length)
    a_e, b_e, c_e, l_s = _cam_params(contact_length, cam_half_length, cam_height, cam_order, shift)
    h = _grid_step(profile.x, dx)
    reach = _filter_reach(method, contact_length, a_e, l_s)
    out = []
    for z in (profile.z_left, profile.z_right):
        xu, zu = _resample(profile.x, z, h, extend=reach + h)
        out.append(_filter_uniform(xu[0], h, zu, contact_length, method, a_e, b_e, c_e, l_s))
    meta = dict(profile.meta)
    meta["enveloping"] = dict(method=method, contact_length=contact_length, cam_half_length=a_e,
                              cam_height=b_e, cam_order=c_e, l_s=l_s, dx=h)
    return RoadProfile(x=xu, z_left=out[0], z_right=out[1], name=profile.name, meta=meta)
