"""Declarations of the road types a scenario file names (``road: {type: ..., ...}``).

Owns, for every road type, its keys with dimension, default and description
(:class:`ParamSpec`), in :data:`ROAD_TYPES`.  The scenario schema reads road sections
from these declarations and :mod:`rh_exudyn.sim.road` registers its generator functions
under the same names with the same parameters (the files layer knows no simulation).
Values are SI; ``relative`` parameters are file paths, resolved against the scenario
file's folder by the scenario reader.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from rh_exudyn.errors import SpecError, quote
from rh_exudyn.units import UNITS, parse_quantity

#: Default largest sample spacing of generated roads, m.  1 kHz at 100 km/h advances
#: 27.8 mm per step; 5 mm keeps every step within a few samples of the truth.
DEFAULT_DX = 0.005
#: ISO 8608 road classes
ISO8608_CLASSES = ("A", "B", "C", "D", "E", "F", "G", "H")


class _Required:
    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self):
        return "REQUIRED"

    def __reduce__(self):
        return (_Required, ())


#: Sentinel default of a parameter that has no default.
REQUIRED = _Required()

_KINDS = ("quantity", "int", "str", "bool")


@dataclass(frozen=True)
class ParamSpec:
    """How one road parameter is written in a scenario file.

    Parameters
    ----------
    dimension : str, optional
        Key of :data:`rh_exudyn.units.UNITS` (required for ``kind="quantity"``, None
        otherwise); the value is converted with :func:`rh_exudyn.units.parse_quantity`.
    default : object, default REQUIRED
        SI default value, or :data:`REQUIRED`.
    kind : {"quantity", "int", "str", "bool"}, default "quantity"
        Value type.
    choices : tuple of str, optional
        Allowed values of a ``"str"`` parameter.
    doc : str
        One-line description with unit.
    relative : bool
        A file path, resolved against the scenario file's folder.
    lo : int, optional
        Smallest value of an ``"int"`` parameter.
    """

    dimension: str | None = None
    default: Any = REQUIRED
    kind: str = "quantity"
    choices: tuple | None = None
    doc: str = ""
    relative: bool = False
    lo: int | None = None

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"ParamSpec.kind must be one of {_KINDS}, got {self.kind!r}")
        if self.kind == "quantity" and self.dimension not in UNITS:
            raise ValueError(f"ParamSpec.dimension must be a key of units.UNITS, got {self.dimension!r}")
        if self.choices is not None:
            object.__setattr__(self, "choices", tuple(self.choices))

    @property
    def required(self) -> bool:
        """True when the parameter has no default."""
        return self.default is REQUIRED

    def convert(self, value, *, name: str = "", file: str | None = None, key: str | None = None):
        """Check and convert a raw value (number, unit string, ...) to its SI/Python value.

        Raises
        ------
        SpecError
            Wrong type, unknown unit, value below ``lo`` or not among ``choices``.
        """
        key = key or name
        if self.kind == "quantity":
            if value is None and self.default is None:
                return None
            return parse_quantity(value, self.dimension, file=file, key=key)
        if self.kind == "int":
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
                raise SpecError(f"expected an integer, got {type(value).__name__} {quote(value)}", file, key)
            if self.lo is not None and value < self.lo:
                raise SpecError(f"expected an integer >= {self.lo}, got {value}", file, key)
            return int(value)
        if self.kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise SpecError(f"expected true or false, got {type(value).__name__} {quote(value)}", file, key)
            return bool(value)
        if not isinstance(value, str):
            raise SpecError(f"expected a string, got {type(value).__name__} {quote(value)}", file, key)
        if self.choices is not None and value not in self.choices:
            raise SpecError(f"expected one of {', '.join(repr(c) for c in self.choices)}, got {quote(value)}",
                            file, key)
        return value


@dataclass(frozen=True)
class RoadType:
    """A road type: its parameters (every keyword its generator takes) and a description."""

    params: Mapping[str, ParamSpec]
    doc: str = ""

    @property
    def has_seed(self) -> bool:
        """True when the road takes a ``seed`` (the scenario supplies it)."""
        return "seed" in self.params


def _L(default=REQUIRED, doc=""):
    return ParamSpec("length", default, "quantity", None, doc)


_LEAD = _L(2.0, "flat road before the event, m")
_RUN = _L(2.0, "flat road after the event, m")
_DX = _L(DEFAULT_DX, "largest sample spacing, m (1e-4 .. 0.05)")
_SEED = ParamSpec(None, REQUIRED, "int", None, "random seed (>= 0); default: the scenario's seed", lo=0)

#: Road types by the ``type`` name used in scenario files.
ROAD_TYPES: dict[str, RoadType] = {
    "belgian_blocks": RoadType({
        "length": _L(doc="length of the paved section, m"),
        "seed": _SEED,
        "block_length": _L(0.15, "block length along the road, m"),
        "height_sigma": _L(0.005, "standard deviation of block heights, m"),
        "chamfer": _L(0.005, "ramp length at each block edge, m"),
        "correlated": ParamSpec(None, False, "bool", None, "identical left and right tracks"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "Belgian pave of random-height blocks (harshness)"),
    "cats_eyes": RoadType({
        "length": _L(doc="length of the studded section, m"),
        "height": _L(0.05, "stud height, m"),
        "stud_length": _L(0.15, "stud length along the road, m"),
        "spacing": _L(5.0, "centre-to-centre stud spacing, m"),
        "side": ParamSpec(None, "left", "str", ("left", "right"), "track carrying the studs"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "half-cosine road studs on one track (absorption)"),
    "potholes": RoadType({
        "length": _L(doc="length of the section holding potholes, m"),
        "seed": _SEED,
        "depth": _L(0.06, "pothole depth, m"),
        "pothole_length": _L(0.5, "pothole length at road level, m"),
        "edge_length": _L(0.05, "length of each rounded edge, m"),
        "mean_spacing": _L(6.0, "mean start-to-start spacing, m"),
        "spacing_jitter": ParamSpec("dimensionless", 0.5, "quantity", None,
                                    "relative spacing jitter, uniform +-, in [0, 1)"),
        "tracks": ParamSpec(None, "both", "str", ("both", "independent", "left", "right"),
                            "which tracks carry potholes"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "rounded potholes at irregular spacing (jounce bumper)"),
    "cross_ditch": RoadType({
        "depth": _L(0.08, "ditch depth, m"),
        "ditch_length": _L(2.5, "ditch length, m"),
        "lead_in": _LEAD,
        "run_out": _L(35.0, "flat road after the ditch, m"),
        "dx": _DX,
    }, "1-cos cross ditch on both tracks, then flat (ride balance)"),
    "iso8608": RoadType({
        "road_class": ParamSpec(None, REQUIRED, "str", ISO8608_CLASSES, "ISO 8608 class A..H"),
        "length": _L(doc="length of the rough section, m"),
        "seed": _SEED,
        "correlated": ParamSpec(None, False, "bool", None, "identical left and right tracks"),
        "waviness": ParamSpec("dimensionless", 2.0, "quantity", None, "PSD exponent w"),
        "n_min": ParamSpec("dimensionless", 0.011, "quantity", None, "lowest spatial frequency, cycles/m"),
        "n_max": ParamSpec("dimensionless", 2.83, "quantity", None, "highest spatial frequency, cycles/m"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "ISO 8608 random road"),
    "csv": RoadType({
        "path": ParamSpec(None, REQUIRED, "str", None, "CSV file with columns x, z_left, z_right (m), "
                          "relative to the scenario file", relative=True),
    }, "measured profile from CSV"),
    "opencrg": RoadType({
        "file": ParamSpec(None, REQUIRED, "str", None, "ASAM OpenCRG road surface (.crg, ASCII or binary), "
                          "relative to the scenario file", relative=True),
        "v_offset": _L(0.0, "lateral offset of the vehicle's centre line from the reference line, m "
                            "(v positive to the left)"),
        "u_start": _L(None, "where the front axle starts along the reference line, m (default: the file's "
                            "first u)"),
        "u_end": _L(None, "where the surface section ends, m (default: the file's last u)"),
        "repeat": ParamSpec(None, 1, "int", None, "how many times the section is driven end to end (>= 1)",
                            lo=1),
    }, "measured road surface from an ASAM OpenCRG file"),
}
