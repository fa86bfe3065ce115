"""Frozen dataclasses for every input: vehicles, axles, components, ballasts, scenarios.

All values are SI (m, kg, s, N, rad, Pa).  Positions are in the *vehicle frame*:
origin on the ground below the centre of the front axle, x forward, y left, z up
(ISO 8855), so the rear axle stands at ``x = -wheelbase`` and the kerb CG at
``x = -cg_to_front_axle``.  Objects are built by :mod:`rh_exudyn.files.io` (which validates
them) or directly in code; variants come from :func:`dataclasses.replace`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pathlib import Path
from types import MappingProxyType

from rh_exudyn.lazy import LazyModule

np = LazyModule("numpy")

from rh_exudyn.deprecation import fields as renamed_fields
from rh_exudyn.errors import SpecError
from rh_exudyn.units import G, PSI

CORNERS = ("FL", "FR", "RL", "RR")
#: the four ride metrics of the method, one proving-ground event each
RIDE_METRICS = ("harshness", "absorption", "jounce_bumper", "ride_balance")

#: The five handling metrics of eq. (12), keyed as :mod:`rh_exudyn.metrics.handling` reports
#: them, with their reporting unit (the keys of a targets file's ``handling`` section).
HANDLING_METRICS = MappingProxyType({
    "roll_gradient_deg_per_g": "deg/g",
    "understeer_gradient_deg_per_g": "deg/g",
    "steering_sensitivity_g_per_100deg": "g/100 deg SWA",
    "roll_peak_ratio": "-",
    "lateral_accel_bandwidth_hz": "Hz",
})

#: Ride features a grading file may weight: name -> (unit, description); computed by
#: :func:`rh_exudyn.metrics.ride.features`.
RIDE_FEATURES: dict[str, tuple[str, str]] = {
    "seat_aw": ("m/s^2", "ISO 2631-1 Wk-weighted RMS vertical seat acceleration"),
    "seat_vdv": ("m/s^1.75", "vibration dose value of the Wk-weighted seat acceleration"),
    "seat_mtvv": ("m/s^2", "maximum transient vibration value (1 s running RMS, Wk); NaN for a run under 1 s"),
    "seat_peak": ("m/s^2", "peak |vertical seat acceleration| (unweighted)"),
    "seat_rms": ("m/s^2", "RMS vertical seat acceleration (unweighted)"),
    "seat_jerk_peak": ("m/s^3", "peak |seat jerk|, acceleration low-passed at 30 Hz before differentiating"),
    "pitch_acc_we_rms": ("rad/s^2", "We-weighted RMS body pitch acceleration"),
    "pitch_acc_peak": ("rad/s^2", "peak |body pitch acceleration|"),
    "roll_acc_we_rms": ("rad/s^2", "We-weighted RMS body roll acceleration"),
    "roll_acc_peak": ("rad/s^2", "peak |body roll acceleration|"),
    "seat_ax_aw": ("m/s^2", "ISO 2631-1 Wd-weighted RMS fore-aft seat acceleration (body x, tilt's gravity "
                            "share included)"),
    "seat_ay_aw": ("m/s^2", "ISO 2631-1 Wd-weighted RMS lateral seat acceleration (body y, tilt's gravity "
                            "share included)"),
    "seat_ax_vdv": ("m/s^1.75", "vibration dose value of the Wd-weighted fore-aft seat acceleration"),
    "seat_ay_vdv": ("m/s^1.75", "vibration dose value of the Wd-weighted lateral seat acceleration"),
    "pitch_acc_vdv": ("rad/s^1.75", "vibration dose value of the We-weighted body pitch acceleration"),
    "roll_acc_vdv": ("rad/s^1.75", "vibration dose value of the We-weighted body roll acceleration"),
    "head_ay_aw": ("m/s^2", "ISO 2631-1 Wd-weighted RMS lateral acceleration at the occupant's head, 0.65 m "
                            "above the seat surface on the body (tilt's gravity share included): head toss"),
    "seat_av": ("m/s^2", "ISO 2631-1 point vibration total value at the seat surface, comfort factors: "
                         "sqrt(ax^2 + ay^2 + az^2 + (0.63 roll)^2 + (0.4 pitch)^2) of the weighted RMS"),
}
for _axle in ("front", "rear"):
    RIDE_FEATURES.update({
        f"spring_force_peak_{_axle}": ("N", f"peak |dynamic spring force| (static removed), {_axle} corners"),
        f"spring_force_rms_{_axle}": ("N", f"RMS dynamic spring force, worse {_axle} corner"),
        f"damper_force_peak_{_axle}": ("N", f"peak |damper force|, {_axle} corners"),
        f"damper_force_rms_{_axle}": ("N", f"RMS damper force, worse {_axle} corner"),
        f"bumper_force_peak_{_axle}": ("N", f"peak jounce-bumper force, {_axle} corners"),
        f"bumper_force_rms_{_axle}": ("N", f"RMS jounce-bumper force, worse {_axle} corner"),
        f"bumper_energy_{_axle}": ("J", f"energy put into the jounce bumper (compression work), worse {_axle} corner"),
        f"tyre_load_cov_{_axle}": ("-", f"coefficient of variation of the tyre load, worse {_axle} corner"),
        f"liftoff_time_{_axle}": ("s", f"time with the tyre off the ground, worse {_axle} corner"),
    })
del _axle
RIDE_FEATURES.update({
    "pitch_rate_peak_after": ("rad/s", "peak |pitch rate| once the rear axle has left the obstacle"),
    "pitch_overshoots_after": ("-", "number of pitch overshoots (zero crossings beyond 10 % of the first "
                                    "deviation) after the obstacle"),
    "pitch_settling_time": ("s", "time after the obstacle until |pitch - final| stays within 10 % of its peak"),
    "front_rear_phase_deg": ("deg", "lag of rear travel behind front travel at the dominant frequency "
                                    "after the obstacle, (-180, 180]: positive = rear lags, negative = rear "
                                    "leads, 0 = in phase"),
})


def segment_index(x, value, side: str = "right"):
    """Index of the segment of the breakpoints ``x`` that holds ``value`` (clipped to the
    first and last segments beyond the ends).

    ``side="right"``: at a breakpoint, the segment ahead of it (right-continuous);
    ``side="left"``: the segment behind it.  ``value`` may be an array.
    """
    idx = np.searchsorted(np.asarray(x, dtype=float), value, side=side) - 1
    return np.clip(idx, 0, len(x) - 2)


@dataclass(frozen=True)
class Curve:
    """A piecewise-linear curve ``y(x)`` through points with strictly increasing ``x``.

    Beyond its ends the curve is extended linearly with the slope of its end segment.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]

    def __post_init__(self):
        if len(self.x) != len(self.y) or len(self.x) < 2:
            raise SpecError(f"a curve needs at least two points with x and y, got {len(self.x)}")
        if np.any(np.diff(self.x) <= 0):
            raise SpecError(f"curve x values must be strictly increasing, got {list(self.x)}")

    @property
    def slopes(self) -> np.ndarray:
        """Slope of each segment."""
        return np.diff(self.y) / np.diff(self.x)

    def hinge_form(self) -> tuple[float, float, float, list[tuple[float, float]]]:
        """Return ``(x0, y0, s0, [(x_i, ds_i), ...])`` with

        ``y(x) = y0 + s0 (x - x0) + sum_i ds_i max(0, x - x_i)``,

        which is exact for the curve and its linear extension on both sides.
        """
        s = self.slopes
        hinges = [(float(self.x[i]), float(s[i] - s[i - 1])) for i in range(1, len(s))]
        return float(self.x[0]), float(self.y[0]), float(s[0]), hinges

    def __call__(self, value):
        """Evaluate the curve (with linear extension) at ``value`` (scalar or array)."""
        x0, y0, s0, hinges = self.hinge_form()
        v = np.asarray(value, dtype=float)
        out = y0 + s0 * (v - x0)
        for xi, dsi in hinges:
            out = out + dsi * np.maximum(0.0, v - xi)
        return out

    def slope_sides(self, value: float) -> tuple[float, float]:
        """Slopes just left and right of ``value`` (the end slopes beyond the ends)."""
        s = self.slopes
        left = segment_index(self.x, value, side="left")
        right = segment_index(self.x, value, side="right")
        return float(s[left]), float(s[right])

    def scaled(self, fx: float = 1.0, fy: float = 1.0) -> "Curve":
        """The curve with x multiplied by ``fx`` and y by ``fy`` (``fx > 0``)."""
        return Curve(tuple(fx * v for v in self.x), tuple(fy * v for v in self.y))


@dataclass(frozen=True)
class Table1D:
    """A quantity tabulated over one variable (linear interpolation, clamped at the ends)."""

    x: tuple[float, ...]
    y: tuple[float, ...]

    def __call__(self, value: float) -> float:
        return float(np.interp(value, self.x, self.y))


@dataclass(frozen=True)
class Table2D:
    """A quantity tabulated over two variables (bilinear interpolation, clamped)."""

    x: tuple[float, ...]  # first variable (rows)
    y: tuple[float, ...]  # second variable (columns)
    values: tuple[tuple[float, ...], ...]

    def __call__(self, xv: float, yv: float) -> float:
        rows = [float(np.interp(yv, self.y, row)) for row in self.values]
        return float(np.interp(xv, self.x, rows))


@dataclass(frozen=True)
class Spring:
    """Coil spring: rate at the spring (N/m) and installation ratio (spring / wheel travel)."""

    rate: float
    installation_ratio: float

    @property
    def wheel_rate(self) -> float:
        """Vertical rate at the wheel, N/m: ``rate * installation_ratio**2``."""
        return self.rate * self.installation_ratio**2


@dataclass(frozen=True)
class Damper:
    """Damper force/velocity curves at the damper and installation ratio.

    ``rebound`` and ``compression`` hold magnitudes (velocity >= 0 m/s, force >= 0 N),
    both starting at (0, 0).  ``scale`` multiplies the forces (design factor, 1 = nominal).
    """

    rebound: Curve
    compression: Curve
    installation_ratio: float
    scale: float = 1.0

    def wheel_curve(self) -> Curve:
        """Signed curve at the wheel: x = extension velocity (m/s, > 0 rebound),
        y = force (N, > 0 tension), installation ratio and scale applied."""
        ir = self.installation_ratio
        xs = [-v / ir for v in reversed(self.compression.x[1:])] + [v / ir for v in self.rebound.x]
        ys = [-f * ir * self.scale for f in reversed(self.compression.y[1:])] + [
            f * ir * self.scale for f in self.rebound.y]
        return Curve(tuple(xs), tuple(ys))


@dataclass(frozen=True)
class Stop:
    """Jounce bumper or rebound stop: clearance (m, at the component, kerb design position),
    installation ratio (component / wheel travel) and force/deflection curve at the
    component (deflection beyond the clearance >= 0, force >= 0, starting at (0, 0))."""

    clearance: float
    installation_ratio: float
    curve: Curve

    @property
    def wheel_clearance(self) -> float:
        """Clearance in wheel travel, m."""
        return self.clearance / self.installation_ratio

    def wheel_curve(self) -> Curve:
        """Force at the wheel (N) against wheel travel beyond the clearance (m)."""
        ir = self.installation_ratio
        return self.curve.scaled(fx=1.0 / ir, fy=ir)


@dataclass(frozen=True)
class AntiRollBar:
    """Torsion anti-roll bar given by its geometry.

    ``diameter`` (m), ``active_length`` (m, the twisting length), ``lever_arm`` (m),
    ``shear_modulus`` (Pa), ``installation_ratio`` (bar-end / wheel travel).
    """

    diameter: float
    active_length: float
    lever_arm: float
    shear_modulus: float
    installation_ratio: float

    @property
    def torsional_rate(self) -> float:
        """Torsional rate of the bar, N m/rad: ``G pi d^4 / (32 l)``."""
        return self.shear_modulus * np.pi * self.diameter**4 / (32.0 * self.active_length)

    def wheel_rate(self, track: float) -> float:
        """Anti-roll wheel rate k_ar (N/m): force at one wheel per unit of its own travel
        with left and right moving equal and opposite: ``2 k_t IR^2 / r^2``."""
        del track
        return 2.0 * self.torsional_rate * self.installation_ratio**2 / self.lever_arm**2


@dataclass(frozen=True)
class TwistBeam:
    """Twist-beam rear axle: its own torsional (roll) stiffness ``torsional_stiffness``
    (N m/rad of axle roll) plus an ``added_wheel_rate`` (N/m, e.g. an integrated bar)."""

    torsional_stiffness: float
    added_wheel_rate: float = 0.0

    def wheel_rate(self, track: float) -> float:
        """Anti-roll wheel rate k_ar (N/m): ``2 K_tb / t^2 + added_wheel_rate``."""
        return 2.0 * self.torsional_stiffness / track**2 + self.added_wheel_rate


@dataclass(frozen=True)
class Tyre:
    """Tyre of an axle.

    ``pressure`` (Pa) is the inflation pressure used; ``radial_stiffness`` (N/m) is
    tabulated over pressure; ``cornering_stiffness`` (N/rad per tyre) and
    ``aligning_stiffness`` (N m/rad per tyre) over pressure (rows) and vertical load
    (columns, N); ``damping`` (N s/m); ``contact_length`` (m) for the enveloping filter;
    ``free_radius`` (m) the free (unloaded) radius: the loaded radius at a load is
    ``free_radius - load / radial_rate`` (:meth:`loaded_radius`), and the enveloping cams
    of the ride's road input are tyre-sized (half axes = the free radius).
    """

    pressure: float
    radial_stiffness: Table1D
    cornering_stiffness: Table2D
    aligning_stiffness: Table2D
    damping: float
    contact_length: float
    free_radius: float  # m, free (unloaded) tyre radius
    camber_stiffness: float = 0.0  # N/rad per tyre (camber thrust)

    def __post_init__(self):
        problem = self.pressure_problem(self.pressure)
        if problem:
            raise SpecError(problem, key="tyre.pressure")

    def pressure_problem(self, pressure: float) -> str:
        """Why an inflation ``pressure`` (Pa) cannot be used with this tyre's tables, or ``""``.

        The one tyre-pressure range check: the vehicle file, a study's factor levels and
        every variant built in code go through it (tyre data are not extrapolated).
        """
        for name, table in (("radial_stiffness", self.radial_stiffness.x), ("cornering_stiffness",
                            self.cornering_stiffness.x), ("aligning_stiffness", self.aligning_stiffness.x)):
            if len(table) > 1 and not min(table) * (1 - 1e-12) <= pressure <= max(table) * (1 + 1e-12):
                return (f"inflation pressure {pressure / PSI:.4g} psi lies outside the {name} table "
                        f"({min(table) / PSI:.4g} .. {max(table) / PSI:.4g} psi); extend the table, the tool "
                        f"does not extrapolate tyre data")
        return ""

    @property
    def radial_rate(self) -> float:
        """Radial stiffness at the inflation pressure, N/m."""
        return self.radial_stiffness(self.pressure)

    def loaded_radius(self, load: float) -> float:
        """Loaded radius (m) at a vertical ``load`` (N): the free radius minus the static
        deflection ``load / radial_rate`` (linear radial spring at the inflation pressure)."""
        return self.free_radius - load / self.radial_rate

    def cornering(self, load: float) -> float:
        """Cornering stiffness (N/rad) at the inflation pressure and vertical load ``load`` (N)."""
        return self.cornering_stiffness(self.pressure, load)

    def aligning(self, load: float) -> float:
        """Aligning-moment stiffness (N m/rad) at the inflation pressure and ``load`` (N)."""
        return self.aligning_stiffness(self.pressure, load)


@dataclass(frozen=True)
class AxleCompliance:
    """Handling kinematics and compliance of an axle (used by the handling metrics).

    Sign convention: a positive steer angle is a steer of the axle's wheels *out of the
    turn* (toward the outside), so positive values add understeer on the front axle and
    oversteer on the rear axle.

    ``roll_steer``: rad of steer per rad of body roll; ``lateral_force_steer``: rad of steer
    per N of the axle's lateral force; ``roll_camber``: rad of camber change toward the
    outside of the turn (camber that reduces the camber thrust toward the centre) per rad
    of body roll; ``aligning_torque_steer``: rad of steer per N m of the axle's total
    aligning moment (suspension compliance, steering column excluded).
    """

    roll_steer: float = 0.0
    lateral_force_steer: float = 0.0
    roll_camber: float = 0.0
    aligning_torque_steer: float = 0.0


@dataclass(frozen=True)
class Axle:
    """One axle; every quantity per corner unless said otherwise."""

    name: str
    track: float
    roll_centre_height: float
    unsprung_mass: float
    spring: Spring
    damper: Damper
    bumper: Stop
    rebound_stop: Stop
    anti_roll: AntiRollBar | TwistBeam
    tyre: Tyre
    compliance: AxleCompliance = field(default_factory=AxleCompliance)

    @property
    def anti_roll_rate(self) -> float:
        """Anti-roll wheel rate k_ar of the axle, N/m (METHOD section 3)."""
        return self.anti_roll.wheel_rate(self.track)


@dataclass(frozen=True)
class PointMass:
    """A ballast point mass (kg) at (x, y, z) in the vehicle frame (m)."""

    name: str
    mass: float
    x: float
    y: float
    z: float


@dataclass(frozen=True)
class Ballast:
    """A named load condition: point masses added to the kerb body."""

    name: str
    masses: tuple[PointMass, ...]
    description: str = ""

    @property
    def mass(self) -> float:
        return float(sum(p.mass for p in self.masses))


@dataclass(frozen=True)
class Steering:
    """Steering system: overall ratio (steering-wheel angle / road-wheel angle) and the
    steering column's torsional compliance referred to the road wheels (rad per N m
    of total front aligning moment)."""

    ratio: float
    column_compliance: float = 0.0


@dataclass(frozen=True)
class TestConditions:
    """Handling test conditions: speed for the frequency responses (m/s) and the radius
    of the constant-radius tests (m)."""

    __test__ = False  # not a pytest class

    speed: float = 100.0 / 3.6
    radius: float = 40.0
    lateral_acceleration: float = 0.4 * G


@dataclass(frozen=True)
class Vehicle:
    """A vehicle as described by its file (kerb condition, before any ballast).

    ``sprung_mass`` (kg) at ``cg`` = (x, y, z) in the vehicle frame; ``inertia`` =
    (roll, pitch, yaw) moments of inertia of the sprung mass about its CG (kg m^2);
    ``seat``: driver's seat-surface point (x, y, z) on the body, where ISO 2631-1
    measures; its height above the sprung CG (the body's roll / pitch reference in the
    ride model) sets the fore-aft and lateral seat accelerations of pitch and roll.
    """

    name: str
    sprung_mass: float
    cg: tuple[float, float, float]
    inertia: tuple[float, float, float]
    wheelbase: float
    front: Axle
    rear: Axle
    seat: tuple[float, float, float]
    ballasts: dict[str, Ballast]
    steering: Steering
    test_conditions: TestConditions = field(default_factory=TestConditions)
    source: str = ""

    @property
    def cg_to_front_axle(self) -> float:
        """Kerb sprung CG to front axle, m (``a``)."""
        return -self.cg[0]

    def axle(self, name: str) -> Axle:
        return self.front if name == "front" else self.rear

    def ballast(self, name: str) -> Ballast:
        """The named ballast, or a SpecError listing the known ones."""
        try:
            return self.ballasts[name]
        except KeyError:
            raise SpecError(f"unknown ballast {name!r}; expected one of {sorted(self.ballasts)}",
                            file=self.source or None, key="ballast") from None


@dataclass(frozen=True)
class Scenario:
    """A road event: what the car drives over, how fast, for how long, at which step.

    ``speed`` (m/s), ``duration`` (s, simulated time), ``time_step`` (s), ``seed``;
    ``road_kind`` and ``road_params`` (SI, as accepted by ``rh_exudyn.sim.road.generate``);
    ``enveloping``: tyre enveloping method (``"tandem"``, ``"moving_average"``, ``"none"``);
    ``ride_metric``: which ride grade this event feeds (``harshness`` ...), or ``""``.
    """

    name: str
    speed: float
    duration: float
    time_step: float
    seed: int
    road_kind: str
    road_params: dict
    enveloping: str = "tandem"
    ride_metric: str = ""
    description: str = ""
    source: str = ""


# --------------------------------------------------------------------------------------
# study
# --------------------------------------------------------------------------------------
FACTOR_MODES = ("set", "relative")


@dataclass(frozen=True)
class Factor:
    """A two-level design factor (natural values SI; ``unit`` only for display).

    ``parameter`` is a dotted vehicle path as the vehicle schema declares it
    (``front.spring.rate``); ``mode = "set"`` writes the natural value, ``"relative"``
    multiplies the nominal value by ``1 + natural``.
    """

    name: str
    parameter: str
    low: float
    high: float
    label: str = ""
    unit: str = ""  # display unit of the natural value, e.g. "N/mm"
    display_scale: float = 1.0  # SI value / display_scale = value in ``unit``
    mode: str = "set"
    #: hard engineering limits (natural, SI; relative: a fraction), at or beyond low/high; None: the box
    limit_low: float | None = None
    limit_high: float | None = None

    def __post_init__(self):
        if self.mode not in FACTOR_MODES:
            raise SpecError(f"factor {self.name!r}: mode must be one of {FACTOR_MODES}, got {self.mode!r}")
        if not self.high > self.low:
            raise SpecError(f"factor {self.name!r}: high ({self.high:g}) must exceed low ({self.low:g})")

    @property
    def mid(self) -> float:
        return 0.5 * (self.low + self.high)

    @property
    def half_range(self) -> float:
        return 0.5 * (self.high - self.low)

    def natural(self, coded: float) -> float:
        """Natural (SI) value at a coded level."""
        return self.mid + coded * self.half_range

    def coded(self, natural: float) -> float:
        """Coded level of a natural (SI) value."""
        return (natural - self.mid) / self.half_range

    def display(self, natural: float) -> float:
        """Natural value in the factor's display unit."""
        return natural / self.display_scale

    @property
    def has_limits(self) -> bool:
        """The study may leave the box for this factor (a limit beyond low or high)."""
        return ((self.limit_low is not None and self.limit_low < self.low)
                or (self.limit_high is not None and self.limit_high > self.high))

    @property
    def coded_limits(self) -> tuple[float, float]:
        """(low, high) engineering limits in coded units (-1, 1 without limits)."""
        lo = -1.0 if self.limit_low is None else min(-1.0, self.coded(self.limit_low))
        hi = 1.0 if self.limit_high is None else max(1.0, self.coded(self.limit_high))
        return lo, hi


TOLERANCE_DISTRIBUTIONS = ("normal", "uniform")


@dataclass(frozen=True)
class Tolerance:
    """Manufacturing tolerance of a factor: ``value`` in the factor's natural SI units
    (for a ``relative`` factor: a fraction); ``normal``: ``value`` is the standard
    deviation; ``uniform``: ``value`` is the half width (+- value)."""

    factor: str
    value: float
    distribution: str = "normal"


@renamed_fields(robust="criterion", center_points="centre_points")
@dataclass(frozen=True)
class Study:
    """A parsed study file (paths resolved, values SI).

    Paths are absolute, relative to the study file, or bare names of bundled files.
    ``criterion``: how the response is combined over the noise levels (``mean``,
    ``worst`` or ``mean-kstd`` with ``k``; the study file's ``optimisation.criterion``);
    ``handling``: how handling metrics are obtained (``analytic`` or ``simulated``);
    ``tolerances``: per-factor manufacturing tolerances (may be empty).  The old names
    ``robust`` and ``center_points`` read (and build) ``criterion`` and ``centre_points``
    for one release, with a DeprecationWarning.
    """

    name: str
    path: str
    vehicle_path: str
    targets_path: str
    grading_path: str
    event_paths: tuple[str, ...]
    factors: tuple[Factor, ...]
    noise_name: str
    noise_levels: tuple[str, ...]
    design_type: str
    resolution: int | None
    generators: object
    centre_points: int
    seed: int
    augment: bool
    response: str
    alpha: float
    criterion: str
    k: float
    handling: str = "analytic"
    tolerances: tuple[Tolerance, ...] = ()
    description: str = ""
    #: most simulations the study may spend beyond the box (factors with limits only)
    excursion_budget: int = 0

    def inputs(self) -> dict[str, str]:
        """Every input file by role (for the manifest's hashes)."""
        out = {"study": self.path, "vehicle": self.vehicle_path, "targets": self.targets_path,
               "grading": self.grading_path}
        out.update({f"event:{Path(p).stem}": p for p in self.event_paths})
        return out
