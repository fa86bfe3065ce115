"""Argument checks of the tyre enveloping filter and the wheel inputs: SI numbers in their
ranges and choices, each failure a :class:`SpecError` naming the argument.

These are the arguments no road type declares (contact length, cam sizes, speed,
wheelbase, ...).  A road generator's arguments are its road type's parameters and are
checked by their declarations (:func:`rh_exudyn.files.roads.check_road_arguments`), the
scenario file's rule.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from rh_exudyn.errors import SpecError

# --------------------------------------------------------------------------------------
# parameter validation helpers
# --------------------------------------------------------------------------------------

def _show(value) -> str:
    """repr of a user value, numpy scalars shown as plain Python numbers."""
    if isinstance(value, (np.floating, np.integer)):
        return repr(value.item())
    return repr(value)


def _number(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise SpecError(f"{name} must be a number ({unit}), got {type(value).__name__} {_show(value)}", key=name)
    v = float(value)
    if not math.isfinite(v):
        raise SpecError(f"{name} must be finite ({unit}), got {_show(value)}", key=name)
    return v


def _positive(name: str, value, unit: str = "m") -> float:
    v = _number(name, value, unit)
    if v <= 0.0:
        raise SpecError(f"{name} must be > 0 {unit}, got {_show(value)}", key=name)
    return v


def _in_range(name: str, value, lo: float, hi: float, unit: str, *, lo_open=False, hi_open=False) -> float:
    v = _number(name, value, unit)
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    if not (ok_lo and ok_hi):
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        raise SpecError(f"{name} must be in the range {rng} {unit}, got {_show(value)}", key=name)
    return v


def _choice(name: str, value, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise SpecError(f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}", key=name)
    return value

