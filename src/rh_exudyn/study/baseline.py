"""The car as given: each factor's value on the vehicle file, in natural and coded units.

The baseline of a study is the vehicle file as the user gave it, not the centre of the
factor box.  For a ``mode: set`` factor the car's natural value is the parameter the
factor sets, read from the vehicle (SI); for a ``mode: relative`` factor it is 0 (the
nominal curve, ``x (1 + 0)``).  Its coded value ``(natural - mid) / half_range`` may
lie outside [-1, 1]: the car sits outside the box, which the study warns about and
flags, and the surfaces are extrapolated there.
"""

from __future__ import annotations

from dataclasses import dataclass

from rh_exudyn.files.spec import Factor, Vehicle
from rh_exudyn.study.factors import get_parameter

#: |coded| above 1 + this is outside the box (round-off of natural -> coded -> natural is far smaller)
BOX_TOL = 1e-9


def car_natural(vehicle: Vehicle, factor: Factor) -> float:
    """The factor's natural (SI) value that reproduces the vehicle file."""
    if factor.mode == "relative":
        return 0.0
    return float(get_parameter(vehicle, factor.parameter))


def car_coded(vehicle: Vehicle, factors) -> dict[str, float]:
    """Factor name -> coded level of the vehicle file's own value (may lie outside [-1, 1])."""
    return {f.name: float(f.coded(car_natural(vehicle, f))) for f in factors}


@dataclass(frozen=True)
class OutsideBox:
    """A factor whose value on the vehicle file lies outside the study's range."""

    factor: str
    label: str
    unit: str
    value: float  # display unit
    low: float  # display unit
    high: float  # display unit
    coded: float

    def sentence(self) -> str:
        side = "above" if self.coded > 0 else "below"
        what = f"{self.factor} ({self.label})" if self.label else self.factor
        return (f"the car's {what} is {self.value:g} {self.unit}, {side} the study's range "
                f"{self.low:g} .. {self.high:g} {self.unit} (coded {self.coded:+.2f}): its baseline is "
                "simulated as given, but the surfaces are extrapolated there")

    def to_dict(self) -> dict:
        return {"factor": self.factor, "label": self.label, "unit": self.unit, "value": self.value,
                "low": self.low, "high": self.high, "coded": self.coded, "sentence": self.sentence()}


def outside_box(vehicle: Vehicle, factors) -> list[OutsideBox]:
    """The factors whose value on the vehicle file lies outside their [low, high] range."""
    out = []
    for f in factors:
        c = f.coded(car_natural(vehicle, f))
        if abs(c) > 1.0 + BOX_TOL:
            out.append(OutsideBox(factor=f.name, label=f.label, unit=f.unit, value=f.display(car_natural(vehicle, f)),
                                  low=f.display(f.low), high=f.display(f.high), coded=float(c)))
    return out
