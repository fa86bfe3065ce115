"""The two-track road profile every road source gives the wheels: :class:`RoadProfile`
(``x, z_left, z_right``, m, read-only), and :class:`RoadSource`, the one interface of
the registry's generators (a profile, or an OpenCRG surface read per axle).

SI only; x forward along the road, z up; beyond both ends a profile is flat at its end
rows' heights.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import segment_index


# --------------------------------------------------------------------------------------
# RoadProfile
# --------------------------------------------------------------------------------------

def _as_1d(name: str, value) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SpecError(f"{name} must be a 1-D array of numbers (m), got {type(value).__name__}: {exc}",
                        key=name) from None
    if arr.ndim != 1:
        raise SpecError(f"{name} must be a 1-D array (m), got an array of shape {arr.shape}", key=name)
    return arr


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """A two-track road profile, linear between samples, flat beyond both ends.

    Parameters
    ----------
    x : array_like of float, shape (n,)
        Distance along the road, m; strictly increasing, n >= 2.
    z_left, z_right : array_like of float, shape (n,)
        Height of the left and right wheel tracks at ``x``, m (z up).
    name : str, optional
        Label used in reports and error messages.
    meta : mapping, optional
        Free provenance (generator name, parameters, seed); not compared.

    Raises
    ------
    SpecError
        If the arrays are not 1-D, differ in length, hold fewer than 2 points or
        non-finite values, or ``x`` is not strictly increasing.

    Notes
    -----
    The arrays are copied and made read-only.  Two profiles compare equal when their
    names and arrays are identical (``np.array_equal``).
    """

    x: np.ndarray
    z_left: np.ndarray
    z_right: np.ndarray
    name: str = "road"
    meta: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self):
        x = _as_1d("x", self.x)
        zl = _as_1d("z_left", self.z_left)
        zr = _as_1d("z_right", self.z_right)
        if not (len(x) == len(zl) == len(zr)):
            raise SpecError(f"x, z_left and z_right must have the same length, got {len(x)}, "
                            f"{len(zl)} and {len(zr)}", key="x")
        if len(x) < 2:
            raise SpecError(f"a road profile needs at least 2 points, got {len(x)}", key="x")
        for key, arr in (("x", x), ("z_left", zl), ("z_right", zr)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise SpecError(f"{key} must be finite (m), got {float(arr[bad[0]])!r} at index {bad[0]}", key=key)
        dx = np.diff(x)
        bad = np.flatnonzero(dx <= 0.0)
        if bad.size:
            i = bad[0]
            raise SpecError(f"x must be strictly increasing, got x[{i}] = {float(x[i])!r} followed by "
                            f"x[{i + 1}] = {float(x[i + 1])!r}", key="x")
        for arr in (x, zl, zr):
            arr.flags.writeable = False
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z_left", zl)
        object.__setattr__(self, "z_right", zr)
        object.__setattr__(self, "name", str(self.name))
        object.__setattr__(self, "meta", dict(self.meta))

    def __eq__(self, other):
        if not isinstance(other, RoadProfile):
            return NotImplemented
        return (self.name == other.name and np.array_equal(self.x, other.x)
                and np.array_equal(self.z_left, other.z_left)
                and np.array_equal(self.z_right, other.z_right))

    __hash__ = None  # arrays: not hashable

    @property
    def length(self) -> float:
        """Length covered by the samples, ``x[-1] - x[0]``, m."""
        return float(self.x[-1] - self.x[0])

    def heights(self, xq):
        """Left and right track heights at ``xq`` by linear interpolation.

        Parameters
        ----------
        xq : float or array_like of float
            Query positions along the road, m (any order).

        Returns
        -------
        zl, zr : ndarray (or float for a scalar query)
            Heights of the left and right tracks, m.  Before ``x[0]`` and after
            ``x[-1]`` the road is flat at the first / last row's heights.
        """
        return (np.interp(xq, self.x, self.z_left), np.interp(xq, self.x, self.z_right))

    def slopes(self, xq):
        """Left and right track slopes dz/dx at ``xq``, consistent with :meth:`heights`.

        Parameters
        ----------
        xq : float or array_like of float
            Query positions along the road, m.

        Returns
        -------
        sl, sr : ndarray
            Slope of the linear segment containing ``xq``, m/m (dimensionless).  At a
            sample point the segment *ahead* (towards +x) is used, i.e. the slope is
            right-continuous.  Outside ``[x[0], x[-1])`` the slope is 0 (flat road).
        """
        xq = np.asarray(xq, dtype=float)
        inside = (xq >= self.x[0]) & (xq < self.x[-1])
        idx_c = segment_index(self.x, xq, side="right")
        dx = np.diff(self.x)
        out = []
        for z in (self.z_left, self.z_right):
            seg = np.diff(z) / dx
            out.append(np.where(inside, seg[idx_c], 0.0))
        return out[0], out[1]

    def wheel_profiles(self, front_track: float, rear_track: float) -> tuple[RoadProfile, None]:
        """The :class:`RoadSource` interface: this profile under the front wheels and, as
        ``None``, the same profile under the rear ones (read one wheelbase later)."""
        return self, None


class RoadSource(Protocol):
    """What every road generator returns: the road under each axle once the car's tracks
    are known.  A :class:`RoadProfile` is the same road under both axles (the rear reads
    it one wheelbase later: ``rear`` is None); an OpenCRG surface
    (:class:`rh_exudyn.sim.crg.CrgRoad`) gives each axle its own wheel lines."""

    def wheel_profiles(self, front_track: float, rear_track: float) -> tuple["RoadProfile", "RoadProfile | None"]:
        ...
