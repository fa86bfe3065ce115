"""Design factors: the one place where a DOE touches vehicle parameters.

A factor (:class:`~rh_exudyn.files.spec.Factor`) has a name (``x1``), natural low/high
values in SI and the vehicle parameter it sets, given as the dotted spec path the vehicle
schema declares (``rear.anti_roll.added_wheel_rate``, ``front.tyre.pressure``...; see
:data:`rh_exudyn.files.vehicle.PARAMETERS`), whose range every value it sets must keep.
DOE, RSM and optimisation work in coded units ``c`` in [-1, 1]; the natural value
is ``mid + c * half_range`` and reaches the vehicle only through :func:`apply`.

``mode = "set"`` writes the natural value (SI) to the parameter; ``mode = "relative"``
multiplies the parameter's nominal value by ``1 + natural`` (a damping factor of
-20 % .. +20 % is ``low = -0.2``, ``high = 0.2`` on ``front.damper.scale``).  A
vehicle is never mutated: :func:`apply` returns a new one (``dataclasses.replace``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.spec import FACTOR_MODES, Factor, Vehicle
from rh_exudyn.files.vehicle import PARAMETERS

__all__ = ["MODES", "Factor", "apply", "check_parameter", "get_parameter"]

MODES = FACTOR_MODES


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
        declared = PARAMETERS.get(f.parameter)
        if declared is not None and not declared.allows(value):  # the vehicle file's range
            raise SpecError(f"factor {f.name!r} at coded level {float(c):g} sets {f.parameter} to {value:g} (SI); "
                            f"expected {declared.range_text()}", key=f.name)
        out = _set_path(out, f.parameter.split("."), value)
    return out

