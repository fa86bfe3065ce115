"""Units at the edges: parse ``"20 N/mm"``-style strings into SI floats.

Every input quantity has a *dimension* (``"stiffness"``, ``"length"``, ...).  A value is
either a plain number, already in SI, or a string ``"<number> <unit>"`` whose unit must
belong to that dimension.  Strings that are only a number (``"2.2e5"``, which YAML 1.1
reads as a string) are accepted as SI numbers.  Nothing inside the package works in
anything but SI.
"""

from __future__ import annotations

import math
import re

from rh_exudyn.errors import SpecError, quote

G = 9.80665  # m/s^2, standard gravity
PSI = 6894.757293168361  # Pa per psi
DEG = math.pi / 180.0

#: dimension -> {unit spelling: factor to SI}
UNITS: dict[str, dict[str, float]] = {
    "dimensionless": {"": 1.0, "-": 1.0, "%": 0.01},
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3},
    "mass": {"kg": 1.0, "t": 1e3, "g": 1e-3},
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "speed": {"m/s": 1.0, "km/h": 1 / 3.6, "kph": 1 / 3.6, "mph": 0.44704, "mm/s": 1e-3},
    "force": {"N": 1.0, "kN": 1e3},
    "stiffness": {"N/m": 1.0, "N/mm": 1e3, "kN/m": 1e3, "N/cm": 1e2, "kN/mm": 1e6},
    "damping": {"N s/m": 1.0, "Ns/m": 1.0, "N/(m/s)": 1.0, "N s/mm": 1e3, "kN s/m": 1e3},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "bar": 1e5, "psi": PSI,
                 "N/mm^2": 1e6, "N/m^2": 1.0},
    "angle": {"rad": 1.0, "deg": DEG},
    "inertia": {"kg m^2": 1.0, "kg*m^2": 1.0, "kgm^2": 1.0, "kg m2": 1.0},
    "torsional_stiffness": {"N m/rad": 1.0, "Nm/rad": 1.0, "N m/deg": 1 / DEG, "Nm/deg": 1 / DEG,
                            "kN m/rad": 1e3},
    "cornering_stiffness": {"N/rad": 1.0, "N/deg": 1 / DEG, "kN/rad": 1e3},
    "steer_compliance": {"rad/N": 1.0, "deg/N": DEG, "deg/kN": DEG / 1e3, "rad/kN": 1e-3},
    "steer_torque_compliance": {"rad/(N m)": 1.0, "rad/Nm": 1.0, "deg/(N m)": DEG,
                                "deg/Nm": DEG, "deg/kNm": DEG / 1e3},
    "angle_per_angle": {"rad/rad": 1.0, "deg/deg": 1.0, "": 1.0, "-": 1.0},
    "frequency": {"Hz": 1.0},
    "acceleration": {"m/s^2": 1.0, "g": G},
}

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_VALUE_RE = re.compile(rf"^\s*({_NUMBER})\s*(.*?)\s*$")


def expected_units(dimension: str) -> str:
    """Human-readable list of the units accepted for ``dimension``."""
    names = [u for u in UNITS[dimension] if u not in ("", "-")]
    return ", ".join(repr(u) for u in names) or "a plain number"


def parse_quantity(value, dimension: str, *, file: str | None = None, key: str | None = None) -> float:
    """Return ``value`` in SI for the given ``dimension``.

    Parameters
    ----------
    value : float, int or str
        A number (already SI) or a string ``"<number> <unit>"``.
    dimension : str
        One of the keys of :data:`UNITS`.
    file, key : str, optional
        Where the value was read, for the error message.

    Raises
    ------
    SpecError
        If the value is not a finite number, or its unit does not belong to ``dimension``.
    """
    table = UNITS[dimension]
    if isinstance(value, bool):
        raise SpecError(f"expected a {dimension.replace('_', ' ')} (number or string with unit "
                        f"{expected_units(dimension)}), got {value!r}", file, key)
    if isinstance(value, (int, float)):
        try:
            number = float(value)
        except OverflowError:  # an integer too large for a float
            raise SpecError(f"expected a finite number, got an integer of {value.bit_length()} bits "
                            f"(too large for a float)", file, key) from None
        factor = 1.0
    elif isinstance(value, str):
        match = _VALUE_RE.match(value)
        if not match:
            raise SpecError(f"expected a {dimension.replace('_', ' ')} such as '20 {_example(dimension)}', "
                            f"got {quote(value)}", file, key)
        number = float(match.group(1))
        unit = match.group(2)
        if unit == "":
            factor = 1.0
        elif unit in table:
            factor = table[unit]
        else:
            raise SpecError(f"unknown unit {unit!r} for a {dimension.replace('_', ' ')}; expected one of "
                            f"{expected_units(dimension)}, got {quote(value)}", file, key)
    else:
        raise SpecError(f"expected a {dimension.replace('_', ' ')} (number or string with unit "
                        f"{expected_units(dimension)}), got {type(value).__name__} {quote(value)}", file, key)
    if not math.isfinite(number):
        raise SpecError(f"expected a finite number, got {value!r}", file, key)
    si = number * factor
    if not math.isfinite(si):  # finite in its unit, overflows in SI ("1e308 kN")
        raise SpecError(f"expected a finite number, got {value!r} (overflows when converted to SI)", file, key)
    return si


def _example(dimension: str) -> str:
    units = [u for u in UNITS[dimension] if u not in ("", "-")]
    return units[min(1, len(units) - 1)] if units else ""
