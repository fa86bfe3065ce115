"""Wheel inputs: the road height and its rate at the four contact patches (FL, FR, RL,
RR) of a car at constant speed, as arrays (:func:`corner_inputs`) or a callable of time
(:func:`corner_input_function`), and the warnings a run's road deserves (a measured
section shorter than the run, point contact too coarse for the profile's features).
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.sim.enveloping import ENVELOPING_METHODS, envelop_profile
from rh_exudyn.sim.profile import RoadProfile, _as_1d
from rh_exudyn.sim.road_checks import _choice, _number, _positive

#: Corner order of :func:`corner_inputs` columns.
CORNERS = ("FL", "FR", "RL", "RR")


# --------------------------------------------------------------------------------------
# wheel inputs
# --------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class CornerInputs:
    """Road input at the four contact patches as a function of time (enveloping done once).

    Build it with :func:`corner_input_function`; call it with a time or an array of
    times (s, any order) to get ``(z, zdot)`` of shape ``(4,)`` or ``(nt, 4)``,
    columns FL, FR, RL, RR, in m and m/s.  Suited to solver user functions that ask
    for the input at arbitrary times.

    Parameters
    ----------
    front, rear : RoadProfile
        (Enveloped) profiles read by the front and rear tyres (the same object when
        both axles use the same contact length and tyre radius).
    speed : float
        Forward speed V, m/s.
    wheelbase : float
        Axle distance L, m.
    x0 : float
        Front-axle position at t = 0, m.
    """

    front: RoadProfile
    rear: RoadProfile
    speed: float
    wheelbase: float
    x0: float

    def positions(self, t):
        """Front and rear axle positions ``x_f = x0 + V t`` and ``x0 + V (t - L/V)``, m."""
        t = np.asarray(t, dtype=float)
        return self.x0 + self.speed * t, self.x0 + self.speed * (t - self.wheelbase / self.speed)

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        xf, xr = self.positions(t)
        z = np.empty(t.shape + (4,))
        zdot = np.empty(t.shape + (4,))
        z[..., 0], z[..., 1] = self.front.heights(xf)
        z[..., 2], z[..., 3] = self.rear.heights(xr)
        sl, sr = self.front.slopes(xf)
        zdot[..., 0], zdot[..., 1] = self.speed * sl, self.speed * sr
        sl, sr = self.rear.slopes(xr)
        zdot[..., 2], zdot[..., 3] = self.speed * sl, self.speed * sr
        return z, zdot


def _per_axle(name: str, value) -> tuple[float, float]:
    """``(front, rear)`` of a length given once for both axles or as a pair; each > 0."""
    if np.ndim(value) == 0:
        front = rear = value
    else:
        pair = list(value)
        if len(pair) != 2:
            raise SpecError(f"{name} must be one length or (front, rear), got {value!r}", key=name)
        front, rear = pair
    return _positive(name, front), _positive(name, rear)


def corner_input_function(profile: RoadProfile, *, speed: float, wheelbase: float, contact_length=None,
                          enveloping: str = "tandem", x0: float | None = None,
                          envelop_options: Mapping[str, Any] | None = None,
                          rear_profile: RoadProfile | None = None, tyre_radius=None) -> CornerInputs:
    """Prepare the wheel inputs of :func:`corner_inputs` once, for evaluation at any time.

    Parameters
    ----------
    profile, speed, wheelbase, contact_length, enveloping, x0, envelop_options, rear_profile, tyre_radius
        As in :func:`corner_inputs`.

    Returns
    -------
    CornerInputs
        Callable ``(t) -> (z, zdot)``.
    """
    if not isinstance(profile, RoadProfile):
        raise SpecError(f"profile must be a RoadProfile, got {type(profile).__name__}", key="profile")
    if rear_profile is not None and not isinstance(rear_profile, RoadProfile):
        raise SpecError(f"rear_profile must be a RoadProfile, got {type(rear_profile).__name__}", key="rear_profile")
    speed = _positive("speed", speed, "m/s")
    wheelbase = _positive("wheelbase", wheelbase, "m")
    enveloping = _choice("enveloping", enveloping, ENVELOPING_METHODS)
    x_start = float(profile.x[0]) if x0 is None else _number("x0", x0, "m")
    opts = dict(envelop_options or {})
    rear = profile if rear_profile is None else rear_profile
    if enveloping == "none":
        prof_f, prof_r = profile, rear
    else:
        if contact_length is None:
            raise SpecError(f"contact_length (m) is required with enveloping={enveloping!r}",
                            key="contact_length")
        cl_f, cl_r = _per_axle("contact_length", contact_length)
        opts_f, opts_r = opts, dict(opts)
        if tyre_radius is not None:
            both = [k for k in ("cam_half_length", "cam_height") if k in opts]
            if both:
                raise SpecError(f"tyre_radius sets the cams' half axes; give it or envelop_options {both}, "
                                f"not both", key="tyre_radius")
            r_f, r_r = _per_axle("tyre_radius", tyre_radius)
            opts_f = {**opts, "cam_half_length": r_f, "cam_height": r_f}
            opts_r = {**opts, "cam_half_length": r_r, "cam_height": r_r}
        prof_f = envelop_profile(profile, cl_f, enveloping, **opts_f)
        same = cl_r == cl_f and rear is profile and opts_r == opts_f
        prof_r = prof_f if same else envelop_profile(rear, cl_r, enveloping, **opts_r)
    return CornerInputs(front=prof_f, rear=prof_r, speed=speed, wheelbase=wheelbase, x0=x_start)


def corner_inputs(profile: RoadProfile, *, speed: float, wheelbase: float, t, contact_length=None,
                  enveloping: str = "tandem", x0: float | None = None,
                  envelop_options: Mapping[str, Any] | None = None, rear_profile: RoadProfile | None = None,
                  tyre_radius=None):
    """Road height and its rate under the four contact patches at times ``t``.

    Parameters
    ----------
    profile : RoadProfile
        The road; left wheels read ``z_left``, right wheels ``z_right``.
    speed : float
        Constant forward speed V, m/s (> 0).
    wheelbase : float
        Front-to-rear axle distance L, m (> 0).
    t : array_like of float, shape (nt,)
        Times, s, strictly increasing.
    contact_length : float or (float, float), optional
        Contact-patch length of the front and rear tyres, m (a single value for both).
        Required unless ``enveloping="none"``.
    enveloping : {"tandem", "moving_average", "none"}, default "tandem"
        Enveloping filter (see :func:`envelop`), applied per axle with its own contact
        length on a uniform grid (:func:`envelop_profile`).
    x0 : float, optional
        Front-axle position at t = 0, m; default ``profile.x[0]``.
    envelop_options : mapping, optional
        Extra keyword arguments for :func:`envelop_profile` (``cam_half_length``,
        ``cam_height``, ``cam_order``, ``shift``, ``dx``).
    rear_profile : RoadProfile, optional
        The road under the rear wheels when it is not ``profile`` (an OpenCRG surface
        read on the rear track, :mod:`rh_exudyn.sim.crg`); same x as ``profile``.
    tyre_radius : float or (float, float), optional
        Free radius of the front and rear tyres, m (a single value for both): each
        axle's tandem cams get it as both half axes (``cam_half_length = cam_height =
        r0``, Schmeitz's finding), so the rear road is enveloped with the rear tyre.
        Default: the cams of :func:`envelop` (0.30 m) or ``envelop_options``; giving
        both this and a cam size in ``envelop_options`` is refused.  The ride
        simulation passes the vehicle's tyres.

    Returns
    -------
    z : ndarray, shape (nt, 4)
        Effective road height at FL, FR, RL, RR, m.
    zdot : ndarray, shape (nt, 4)
        Its time derivative, m/s: ``V * dz/dx`` with dz/dx the slope of the linear
        segment of the (enveloped) profile under the patch (right-continuous, 0 on the
        flat extensions), i.e. the exact derivative of the piecewise-linear ``z``.

    Notes
    -----
    Front axle at ``x_f(t) = x0 + V t``, rear axle at ``x_f(t) - L``, computed as
    ``x0 + V (t - L/V)``.  Before the profile's first x the road is flat at the first
    row's heights, beyond the last x flat at the last row's.  When both axles use the
    same contact length and tyre radius they read the same (enveloped) profile, so the
    rear input at t is bit for bit the front input at ``t - L/V``.  For evaluation at arbitrary times
    inside a solver, use :func:`corner_input_function` (the enveloping is done once).
    """
    ta = _as_1d("t", t) if np.ndim(t) else np.array([float(t)])
    if ta.size == 0:
        raise SpecError("t must hold at least one time (s), got an empty array", key="t")
    if not np.all(np.isfinite(ta)):
        raise SpecError("t must be finite (s)", key="t")
    if np.any(np.diff(ta) <= 0):
        i = int(np.flatnonzero(np.diff(ta) <= 0)[0])
        raise SpecError(f"t must be strictly increasing (s), got t[{i}] = {float(ta[i])!r} followed by "
                        f"t[{i + 1}] = {float(ta[i + 1])!r}", key="t")
    fn = corner_input_function(profile, speed=speed, wheelbase=wheelbase, contact_length=contact_length,
                               enveloping=enveloping, x0=x0, envelop_options=envelop_options,
                               rear_profile=rear_profile, tyre_radius=tyre_radius)
    check_section_covers_run(profile, speed=fn.speed, wheelbase=fn.wheelbase, x0=fn.x0, end_time=float(ta[-1]),
                             time_step=float(ta[1] - ta[0]) if ta.size > 1 else 0.0)
    if fn.front is profile and ta.size > 1:  # point contact: the raw profile, sampled once a step
        texts = []
        for raw in [profile] if fn.rear is profile else [profile, fn.rear]:
            texts += point_contact_warnings(raw, speed=fn.speed, time_step=float(ta[1] - ta[0]), x0=fn.x0,
                                            x1=fn.x0 + fn.speed * float(ta[-1]))
        for text in texts[:1]:  # one warning: the worse of the axles is enough to act on
            warnings.warn(text, RoadWarning, stacklevel=2)
    return fn(ta)


class RoadWarning(UserWarning):
    """A road input the run can use but whose result the user must weigh (point contact
    too coarse for the profile's features); the ride command prints it and puts it in
    the summary's ``warnings``."""


#: seconds of flat road a measured surface may be driven past the rear axle's exit (the
#: settling time of the default duration of an OpenCRG run, ``simulation.CSV_SETTLE_TIME``)
SECTION_RUN_OUT_TIME = 1.0


def check_section_covers_run(profile: RoadProfile, *, speed: float, wheelbase: float, x0: float, end_time: float,
                             time_step: float = 0.0) -> None:
    """Refuse a run over a measured road (an OpenCRG section or a CSV profile) that lasts
    longer than the road.

    Beyond its last cross section a profile is flat: a 10 m section driven for 2.5 s at
    50 km/h would be 0.9 s of surface and 1.6 s of a flat road nobody measured.  A run
    may last until the rear axle has left the section plus :data:`SECTION_RUN_OUT_TIME`
    (the default duration), one time step of rounding allowed.  Other roads are not
    checked (a generated road's run-out is part of its definition).

    Raises
    ------
    SpecError
        (``key="duration"``) the section's length and laps, the distance the run needs
        at that speed and the longest duration that fits.
    """
    meta = profile.meta or {}
    if meta.get("kind") not in ("opencrg", "csv"):
        return
    end = float(profile.x[-1])
    limit = (end - x0 + wheelbase) / speed + SECTION_RUN_OUT_TIME
    if end_time <= limit + time_step + 1e-9 * max(1.0, limit):
        return
    laps = int(meta.get("repeat", 1))
    lap_text = f", {laps} laps" if laps > 1 else ""
    kph = speed * 3.6
    what = "OpenCRG section" if meta["kind"] == "opencrg" else "measured road (CSV)"
    raise SpecError(
        f"the {what} {os.path.basename(str(meta.get('file', profile.name)))} is {end - x0:.4g} m long "
        f"(u = {meta.get('u_start', x0):g} .. {meta.get('u_end', end):g} m{lap_text}); a {end_time:.4g} s run at "
        f"{kph:.4g} km/h needs {speed * end_time:.4g} m, {speed * end_time - (end - x0):.4g} m of it flat road past "
        f"the section: --duration {math.floor(limit * 1000) / 1000:g} s fits (the rear axle leaves the section "
        f"{wheelbase:g} m later, then {SECTION_RUN_OUT_TIME:g} s to settle), or drive more laps (--repeat)",
        key="duration")


#: the largest height point contact may miss between two steps before a warning, m
POINT_CONTACT_MISS = 1e-3


def point_contact_warnings(profile: RoadProfile, *, speed: float, time_step: float, x0: float,
                           x1: float) -> list[str]:
    """Warnings for a raw profile fed to point contact at steps ``V dt`` apart.

    Without enveloping the tyre reads the road at one point per step, ``V dt`` apart: a
    feature shorter than that (a 5 mm block chamfer at 50 km/h and 1 ms: 13.9 mm a
    step) is hit or missed depending on where the steps fall.  The rule: over the
    stretch the front axle drives, ``[x0 .. x1]`` (both tracks), the profile is compared with the
    road as the steps see it (linear between the step positions); where they differ by
    more than :data:`POINT_CONTACT_MISS` the step is too coarse for the profile, and the
    warning states ``V dt``, the largest miss and where, the shortest segment of the
    profile there and the time step that would resolve it (that length / V).
    """
    step = speed * time_step
    x = np.asarray(profile.x)
    lo, hi = max(x0, float(x[0])), min(x1, float(x[-1]))
    inside = (x >= lo) & (x <= hi)
    if step <= 0 or np.count_nonzero(inside) < 2:
        return []
    xs = x[inside]
    phase = np.arange(math.floor((lo - x0) / step), math.ceil((hi - x0) / step) + 1) * step + x0
    worst, where, track = 0.0, 0.0, "left"
    for name, z in (("left", profile.z_left), ("right", profile.z_right)):
        zs = np.asarray(z)[inside]
        seen = np.interp(xs, phase, np.interp(phase, x, z))
        miss = np.abs(zs - seen)
        k = int(np.argmax(miss))
        if miss[k] > worst:
            worst, where, track = float(miss[k]), float(xs[k]), name
    if worst <= POINT_CONTACT_MISS:
        return []
    seg = np.diff(x)
    near = (x[:-1] >= where - step) & (x[1:] <= where + step)
    shortest = float(np.min(seg[near])) if np.any(near) else float(np.min(seg))
    return [f"point contact (enveloping off) reads the road every {step * 1e3:.3g} mm (V dt at {speed * 3.6:.4g} "
            f"km/h and {time_step * 1e3:.3g} ms) but the profile has features of {shortest * 1e3:.3g} mm: between "
            f"steps it misses up to {worst * 1e3:.3g} mm of height ({track} track, x = {where:.4g} m), hit or "
            f"missed by the steps' phase; use enveloping or a time step <= {shortest / speed * 1e3:.3g} ms"]
