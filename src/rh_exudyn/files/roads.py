"""Declarations of the road types a scenario file names (``road: {type: ..., ...}``).

Owns, for every road type, its keys with dimension, default, range and description
(:class:`ParamSpec`), in :data:`ROAD_TYPES`: the one declaration of each road
parameter.  The scenario schema reads road sections through these declarations
(:meth:`ParamSpec.decl`); :mod:`rh_exudyn.sim.road` registers its generator functions
under the same names with the same parameters and checks their arguments through them
too (:func:`check_road_arguments`), so a file's key and a library call's argument are
refused by the same rule with the same message; :func:`check_road_size` is the size
limit both apply (the files layer knows no simulation).  Values are SI; ``relative``
parameters are file paths, resolved against the scenario file's folder by the scenario
reader.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from typing import Any, Mapping

from rh_exudyn.lazy import LazyModule

np = LazyModule("numpy")

from rh_exudyn.errors import SpecError
from rh_exudyn.files import schema
from rh_exudyn.units import UNITS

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
    lo, hi : float, optional
        Smallest and largest value (SI) of a ``"quantity"`` or ``"int"`` parameter.
    lo_open, hi_open : bool
        Strict bounds.
    """

    dimension: str | None = None
    default: Any = REQUIRED
    kind: str = "quantity"
    choices: tuple | None = None
    doc: str = ""
    relative: bool = False
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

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

    def allows(self, number) -> bool:
        """True when ``number`` (SI) lies in the declared range."""
        return schema.in_range(number, self.lo, self.hi, self.lo_open, self.hi_open)

    def range_text(self) -> str:
        """``"a value > 0 and <= 5000 m"`` (SI)."""
        unit = {"length": "m"}.get(self.dimension or "", "")
        return schema.range_text(self.lo, self.hi, self.lo_open, self.hi_open, unit)

    def decl(self) -> schema.Decl:
        """The schema declaration that reads this parameter (from a scenario file or a call)."""
        default = schema.MISSING if self.default is REQUIRED else self.default
        if self.kind == "quantity":
            return schema.Quantity(self.dimension, self.doc, default=default, lo=self.lo, hi=self.hi,
                                   lo_open=self.lo_open, hi_open=self.hi_open)
        if self.kind == "int":
            return schema.Integer(self.doc, default=default, lo=self.lo, hi=self.hi)
        if self.kind == "bool":
            return schema.Flag(self.doc, default=default)
        return schema.Text(self.doc, default=default, choices=self.choices)

    def convert(self, value, *, name: str = "", file: str | None = None, key: str | None = None):
        """Check and convert a value (SI number, unit string, ...) as a scenario file's key is read.

        The rule and the message are the file's (:meth:`decl`); besides, a numpy scalar
        is read as the Python value it holds, a path-like as its path (``relative``
        parameters), and ``None`` is kept where it is the default.

        Raises
        ------
        SpecError
            Wrong type, unknown unit, value out of the declared range or not among ``choices``.
        """
        if value is None and self.default is None:
            return None
        if isinstance(value, np.generic):
            value = value.item()
        if self.relative and isinstance(value, os.PathLike):
            value = os.fspath(value)
        try:
            return self.decl().read(value, schema.At(file, key or name or None))
        except SpecError as exc:
            if isinstance(value, str) or not UNIT_HINT.search(exc.detail):
                raise
            # a number from a call or a command-line option is SI already; the file's "write e.g.
            # '101 mm'" does not apply (an option takes a plain number)
            raise SpecError(UNIT_HINT.sub("", exc.detail), exc.file, exc.key) from None


@dataclass(frozen=True)
class RoadType:
    """A road type: its parameters (every keyword its generator takes) and a description."""

    params: Mapping[str, ParamSpec]
    doc: str = ""

    @property
    def has_seed(self) -> bool:
        """True when the road takes a ``seed`` (the scenario supplies it)."""
        return "seed" in self.params


#: longest road section (``length``) a scenario may generate, m
MAX_SECTION_LENGTH = 5000.0
#: longest flat lead-in or run-out, m
MAX_FLAT_LENGTH = 1000.0
#: most samples a generated road may hold ((lead_in + length + run_out) / dx), so a
#: typo (``length: 1e6 m``) is an input error, not gigabytes of road
MAX_ROAD_SAMPLES = 2_000_000


def _L(default=REQUIRED, doc="", lo=0.0, hi=None, lo_open=False, hi_open=False):
    """A length parameter with its range (m); the range is appended to ``doc``."""
    bare = ParamSpec("length", default, "quantity", None, doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)
    return ParamSpec("length", default, "quantity", None, f"{doc} ({bare.range_text()[len('a value '):]})",
                     lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)


def _D(default, doc, lo, hi, *, lo_open=False, hi_open=False):
    """A dimensionless parameter with its range."""
    return ParamSpec("dimensionless", default, "quantity", None, f"{doc} ({'>' if lo_open else '>='} {lo:g}, "
                     f"{'<' if hi_open else '<='} {hi:g})", lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)


def _LENGTH(doc):
    return _L(doc=doc, lo=0.0, lo_open=True, hi=MAX_SECTION_LENGTH)


_LEAD = _L(2.0, "flat road before the event, m", hi=MAX_FLAT_LENGTH)
_RUN = _L(2.0, "flat road after the event, m", hi=MAX_FLAT_LENGTH)
_DX = _L(DEFAULT_DX, "largest sample spacing, m", lo=1e-4, hi=0.05)
_SEED = ParamSpec(None, REQUIRED, "int", None, "random seed (>= 0); default: the scenario's seed", lo=0)

#: Road types by the ``type`` name used in scenario files.
ROAD_TYPES: dict[str, RoadType] = {
    "belgian_blocks": RoadType({
        "length": _LENGTH("length of the paved section, m"),
        "seed": _SEED,
        "block_length": _L(0.15, "block length along the road, m", lo_open=True, hi=10.0),
        "height_sigma": _L(0.005, "standard deviation of block heights, m", hi=0.2),
        "chamfer": _L(0.005, "ramp length at each block edge, m (< block_length)", lo_open=True, hi=5.0),
        "correlated": ParamSpec(None, False, "bool", None, "identical left and right tracks"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "Belgian pave of random-height blocks (harshness)"),
    "cats_eyes": RoadType({
        "length": _LENGTH("length of the studded section, m (>= stud_length)"),
        "height": _L(0.05, "stud height, m", hi=0.3),
        "stud_length": _L(0.15, "stud length along the road, m", lo_open=True, hi=5.0),
        "spacing": _L(5.0, "centre-to-centre stud spacing, m (> stud_length)", lo_open=True, hi=MAX_FLAT_LENGTH),
        "side": ParamSpec(None, "left", "str", ("left", "right"), "track carrying the studs"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "half-cosine road studs on one track (absorption)"),
    "single_sided_waves": RoadType({
        "wavelength": _L(8.0, "length of one wave, m", lo_open=True, hi=100.0),
        "height": _L(0.04, "crest height of each wave above the flat track, m", hi=0.3),
        "waves": ParamSpec(None, 4, "int", None, "number of consecutive waves (1 .. 100)", lo=1, hi=100),
        "side": ParamSpec(None, "left", "str", ("left", "right"), "track carrying the waves"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "1-cos waves on one track, the other flat: the body rolls at its own frequency (head toss)"),
    "potholes": RoadType({
        "length": _LENGTH("length of the section holding potholes, m (>= pothole_length)"),
        "seed": _SEED,
        "depth": _L(0.06, "pothole depth, m", hi=0.5),
        "pothole_length": _L(0.5, "pothole length at road level, m", lo_open=True, hi=10.0),
        "edge_length": _L(0.05, "length of each rounded edge, m (<= pothole_length / 2)", lo_open=True, hi=5.0),
        "mean_spacing": _L(6.0, "mean start-to-start spacing, m", lo_open=True, hi=MAX_FLAT_LENGTH),
        "spacing_jitter": _D(0.5, "relative spacing jitter, uniform +-", 0.0, 1.0, hi_open=True),
        "tracks": ParamSpec(None, "both", "str", ("both", "independent", "left", "right"),
                            "which tracks carry potholes"),
        "lead_in": _LEAD, "run_out": _RUN, "dx": _DX,
    }, "rounded potholes at irregular spacing (jounce bumper)"),
    "cross_ditch": RoadType({
        "depth": _L(0.08, "ditch depth, m", hi=0.5),
        "ditch_length": _L(2.5, "ditch length, m", lo_open=True, hi=100.0),
        "lead_in": _LEAD,
        "run_out": _L(35.0, "flat road after the ditch, m", hi=MAX_FLAT_LENGTH),
        "dx": _DX,
    }, "1-cos cross ditch on both tracks, then flat (ride balance)"),
    "iso8608": RoadType({
        "road_class": ParamSpec(None, REQUIRED, "str", ISO8608_CLASSES, "ISO 8608 class A..H"),
        "length": _LENGTH("length of the rough section, m"),
        "seed": _SEED,
        "correlated": ParamSpec(None, False, "bool", None, "identical left and right tracks"),
        "waviness": _D(2.0, "PSD exponent w", 0.5, 4.0),
        "n_min": _D(0.011, "lowest spatial frequency, cycles/m", 0.0, 100.0, lo_open=True),
        "n_max": _D(2.83, "highest spatial frequency, cycles/m (> n_min, < 1/(2 dx))", 0.0, 5000.0,
                    lo_open=True),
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
                            "(v positive to the left)", lo=-100.0, hi=100.0),
        "u_start": _L(None, "where the front axle starts along the reference line, m (default: the file's "
                            "first u)", lo=-1e6, hi=1e6),
        "u_end": _L(None, "where the surface section ends, m (default: the file's last u)", lo=-1e6, hi=1e6),
        "repeat": ParamSpec(None, 1, "int", None, "how many times the section is driven end to end (1 .. 1000)",
                            lo=1, hi=1000),
    }, "measured road surface from an ASAM OpenCRG file"),
}


def check_road_arguments(type_name: str, values: Mapping[str, Any]) -> dict:
    """The arguments of a road type's generator, each checked and converted by its declaration.

    The same rule and message as the key in a scenario file (:meth:`ParamSpec.convert`):
    a plain number is SI, a string may carry a unit (``"50 mm"``).

    Parameters
    ----------
    type_name : str
        A key of :data:`ROAD_TYPES`.
    values : mapping of str to object
        Argument values by parameter name; defaults are not filled in.

    Returns
    -------
    dict
        The SI/Python values by parameter name, in the order of ``values``.

    Raises
    ------
    SpecError
        ``key`` = the argument: not a parameter of the road type, a required one missing,
        or its value refused by its declaration.
    """
    params = ROAD_TYPES[type_name].params
    for name in values:
        if name not in params:
            raise SpecError(f"unknown parameter {name!r} for road kind {type_name!r}; expected one of "
                            f"{', '.join(params)}", key=name)
    missing = [n for n, p in params.items() if p.required and n not in values]
    if missing:
        raise SpecError(f"missing parameter(s) {', '.join(missing)} for road kind {type_name!r}", key=missing[0])
    return {name: params[name].convert(value, key=name) for name, value in values.items()}


#: the unit hint a file's out-of-range number gets (``schema.Quantity.check``)
UNIT_HINT = re.compile(r" \(a number without a unit is read as [^;]*; write e\.g\. '[^']*'\)")

#: the events' own samples: a parameter that sets how many events a section holds (length / it)
#: -> the samples each event adds beside the sampling at dx (its edges and ramps)
EVENT_SAMPLES = {"block_length": 4, "mean_spacing": 8, "spacing": 4}


def check_road_size(values: Mapping[str, Any]) -> None:
    """Refuse a generated road of more than :data:`MAX_ROAD_SAMPLES` samples.

    ``values`` are a road type's SI parameters; a road without ``dx`` (measured) passes.
    The length counted is ``lead_in + section + run_out``, the section being ``length``,
    ``ditch_length`` or ``waves * wavelength``.

    Raises
    ------
    SpecError
        ``key`` = the section's length parameter (``length``, ``waves`` or ``run_out``).
    """
    if values.get("dx") is None:
        return
    road_length = sum(values.get(k) or 0.0 for k in ("lead_in", "length", "run_out", "ditch_length"))
    section, key = "length", "length" if "length" in values else "run_out"
    if "wavelength" in values:  # single-sided waves: the section is waves x wavelength
        road_length += values["wavelength"] * values["waves"]
        section, key = "waves x wavelength", "waves"
    if road_length / values["dx"] > MAX_ROAD_SAMPLES:
        raise SpecError(f"expected a road of at most {MAX_ROAD_SAMPLES} samples ((lead_in + {section} + run_out) / dx; "
                        f"{MAX_ROAD_SAMPLES * values['dx']:g} m at dx = {values['dx']:g} m), got {road_length:g} m",
                        key=key)
    for pitch, per_event in EVENT_SAMPLES.items():  # every block edge or pothole is exact samples of its own
        if values.get(pitch) and values.get("length"):
            events = values["length"] / values[pitch]
            if road_length / values["dx"] + per_event * events > MAX_ROAD_SAMPLES:
                raise SpecError(f"expected a road of at most {MAX_ROAD_SAMPLES} samples; {values['length']:g} m of "
                                f"{pitch} {values[pitch]:g} m is {events:.3g} events of {per_event} samples each "
                                f"besides (lead_in + {section} + run_out) / dx", key=pitch)
