"""Design factors: the one place where a DOE touches vehicle parameters.

A factor has a name (``x1``), natural low/high values in SI and the vehicle
parameter it sets, given as a dotted path into the :class:`~rh_exudyn.files.spec.Vehicle`
dataclasses (``rear.anti_roll.added_wheel_rate``, ``front.tyre.pressure``...).
DOE, RSM and optimisation work in coded units ``c`` in [-1, 1]; the natural value
is ``mid + c * half_range`` and reaches the vehicle only through :func:`apply`.

``mode = "set"`` writes the natural value (SI) to the parameter; ``mode = "relative"``
multiplies the parameter's nominal value by ``1 + natural`` (a damping factor of
-20 % .. +20 % is ``low = -0.2``, ``high = 0.2`` on ``front.damper.scale``).  A
vehicle is never mutated: :func:`apply` returns a new one (``dataclasses.replace``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import Vehicle

MODES = ("set", "relative")
#: parameters that may be zero (others must stay > 0) and those that may be negative
MAY_BE_ZERO = {"added_wheel_rate", "torsional_stiffness", "clearance", "damping", "column_compliance"}
MAY_BE_NEGATIVE = {"roll_centre_height"}


@dataclass(frozen=True)
class Factor:
    """A two-level design factor (natural values SI; ``unit`` only for display)."""

    name: str
    parameter: str
    low: float
    high: float
    label: str = ""
    unit: str = ""  # display unit of the natural value, e.g. "N/mm"
    display_scale: float = 1.0  # SI value / display_scale = value in ``unit``
    mode: str = "set"

    def __post_init__(self):
        if self.mode not in MODES:
            raise SpecError(f"factor {self.name!r}: mode must be one of {MODES}, got {self.mode!r}")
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


def get_parameter(vehicle: Vehicle, path: str):
    """Read a dotted parameter path of a vehicle (``front.spring.rate``)."""
    obj = vehicle
    for part in path.split("."):
        if not dataclasses.is_dataclass(obj) or not hasattr(obj, part):
            raise SpecError(f"unknown vehicle parameter path {path!r} (no {part!r})", key="parameter")
        obj = getattr(obj, part)
    return obj


def _set_path(obj, parts: list[str], value):
    head = parts[0]
    if not dataclasses.is_dataclass(obj) or not hasattr(obj, head):
        raise SpecError(f"unknown vehicle parameter {head!r}", key="parameter")
    if len(parts) == 1:
        current = getattr(obj, head)
        if not isinstance(current, (int, float)):
            raise SpecError(f"vehicle parameter {head!r} is not a number ({type(current).__name__})", key="parameter")
        return dataclasses.replace(obj, **{head: float(value)})
    return dataclasses.replace(obj, **{head: _set_path(getattr(obj, head), parts[1:], value)})


def check_parameter(vehicle: Vehicle, factor: Factor) -> None:
    """Raise a SpecError if the factor's parameter does not exist or is not a number."""
    value = get_parameter(vehicle, factor.parameter)
    if not isinstance(value, (int, float)):
        raise SpecError(f"factor {factor.name!r}: vehicle parameter {factor.parameter!r} is not a number",
                        key="parameter")


def apply(vehicle: Vehicle, factors: list[Factor] | tuple[Factor, ...], coded) -> Vehicle:
    """A new vehicle with every factor set to its coded level (sequence or name->level)."""
    if isinstance(coded, dict):
        levels = [coded[f.name] for f in factors]
    else:
        levels = list(np.asarray(coded, dtype=float).ravel())
        if len(levels) != len(factors):
            raise SpecError(f"expected {len(factors)} coded levels, got {len(levels)}")
    out = vehicle
    for f, c in zip(factors, levels):
        value = f.natural(float(c))
        if f.mode == "relative":
            value = get_parameter(vehicle, f.parameter) * (1.0 + value)
        leaf = f.parameter.rsplit(".", 1)[-1]
        if leaf not in MAY_BE_NEGATIVE and (value < 0 or (value == 0 and leaf not in MAY_BE_ZERO)):
            raise SpecError(f"factor {f.name!r} at coded level {float(c):g} sets {f.parameter} to {value:g} (SI); "
                            f"expected a value {'>=' if leaf in MAY_BE_ZERO else '>'} 0", key=f.name)
        out = _set_path(out, f.parameter.split("."), value)
    return out

