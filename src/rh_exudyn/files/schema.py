"""The declarative schema layer: every key of every input file, declared once.

A file kind (vehicle, scenario, ride grading, targets, study) is a tree of
*declarations*: :class:`Quantity` (a number with a physical dimension, read through
:func:`rh_exudyn.units.parse_quantity`, with its allowed range), :class:`Integer`,
:class:`Text`, :class:`Flag`, :class:`Number` (a plain number whose unit the key's name
implies), :class:`Obj` (a mapping with fixed keys), :class:`MapOf` (a mapping of
names), :class:`ListOf` and :class:`Tagged` (a mapping whose ``type`` key selects its
keys).  Each declaration carries its type, dimension, default, range and description,
and

* reads a raw YAML value into SI (``read``), raising :class:`~rh_exudyn.errors.SpecError`
  with ONE line ``file: key: expected ..., got ...`` and the key path as the user wrote
  it (``axles.front.tyre.pressure``, ``factors[3].low``);
* describes itself as JSON Schema (``json``), so ``rh-exudyn schema KIND`` prints what
  an editor needs to validate and complete a file.

An :class:`Obj` may *build* a frozen spec from its values (and check relations between
them); every file starts with the same header (:func:`header`): ``schema`` and
``version`` (an integer 1; ``true`` is refused).

Why not pydantic: the error contract (one line, the user's key path, our wording,
bounded quotes) would need a translation of every pydantic error type and of its
discriminated-union locations; the unit parser and range wording already exist; and
the JSON Schema comes from the same declarations in a few lines.  No extra runtime
dependency.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from rh_exudyn.lazy import LazyModule

np = LazyModule("numpy")

from rh_exudyn import units
from rh_exudyn.deprecation import take_renamed
from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files.yamlfile import RawKey, describe, load_yaml

#: the version of every file kind this tool reads
SUPPORTED_VERSION = 1
#: JSON Schema dialect of the printed schemas
JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


class _Missing:
    def __repr__(self):
        return "MISSING"

    def __reduce__(self):
        return (_Missing, ())


#: default of a required key
MISSING = _Missing()


# --------------------------------------------------------------------------------------
# where a value was read
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class At:
    """A place in a file: the file and the key path as the user wrote it."""

    file: str | None
    path: str = ""

    def child(self, name) -> "At":
        name = str(name)
        return At(self.file, f"{self.path}.{name}" if self.path else name)

    def item(self, index: int) -> "At":
        return At(self.file, f"{self.path}[{index}]")

    def error(self, message: str) -> SpecError:
        return SpecError(message, self.file, self.path or None)


# --------------------------------------------------------------------------------------
# declarations
# --------------------------------------------------------------------------------------
class Decl:
    """Base of every declaration: a description and a default (:data:`MISSING`: required)."""

    description: str = ""
    default: Any = MISSING

    @property
    def required(self) -> bool:
        return self.default is MISSING

    def read(self, raw, at: At):  # pragma: no cover - abstract
        raise NotImplementedError

    def json(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def _doc(self, out: dict) -> dict:
        if self.description:
            out["description"] = self.description
        if not self.required and self.default is not None and _jsonable(self.default):
            out["default"] = self.default
        return out


def _jsonable(value) -> bool:
    return isinstance(value, (str, int, float, bool)) and not (isinstance(value, float) and not math.isfinite(value))


def si_unit(dimension: str) -> str:
    """The SI unit of a dimension as written in files (``N/m``), or ``""``."""
    for unit, factor in units.UNITS[dimension].items():
        if factor == 1.0 and unit not in ("", "-"):
            return unit
    return ""


def in_range(number, lo, hi, lo_open: bool = False, hi_open: bool = False) -> bool:
    """True when ``number`` lies within ``lo``/``hi`` (``None``: unbounded; ``*_open``: strict)."""
    if lo is not None and (number < lo or (lo_open and number == lo)):
        return False
    if hi is not None and (number > hi or (hi_open and number == hi)):
        return False
    return True


def range_text(lo, hi, lo_open: bool = False, hi_open: bool = False, unit: str = "") -> str:
    """``"a value > 0 and <= 5000 m"`` for the bounds of :func:`in_range`, or ``"any value"``."""
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return f"a value {' and '.join(parts)}{(' ' + unit) if unit else ''}" if parts else "any value"


_REGEX_SPECIAL = set(".^$*+?()[]{}|\\")


def _regex_escape(text: str) -> str:
    return "".join("\\" + c if c in _REGEX_SPECIAL else c for c in text)


def quantity_pattern(dimension: str) -> str:
    """Regular expression (ECMA and Python) of ``"<number> <unit>"`` for a dimension."""
    names = sorted((u for u in units.UNITS[dimension] if u), key=len, reverse=True)
    alternatives = "|".join(_regex_escape(u) for u in names)
    unit = f"(?:{alternatives})?" if alternatives else ""
    return rf"^\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*{unit}\s*$"


class Quantity(Decl):
    """A physical quantity: a plain number (SI) or ``"<number> <unit>"`` of ``dimension``.

    ``lo``/``hi`` bound the SI value (``lo_open``/``hi_open``: strict bounds).
    """

    def __init__(self, dimension: str, description: str = "", *, default=MISSING, lo=None, hi=None,
                 lo_open=False, hi_open=False):
        if dimension not in units.UNITS:
            raise ValueError(f"unknown dimension {dimension!r}")
        self.dimension = dimension
        self.description = description
        self.default = default
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open

    @property
    def unit(self) -> str:
        return si_unit(self.dimension)

    def read(self, raw, at: At) -> float:
        number = units.parse_quantity(raw, self.dimension, file=at.file, key=at.path or None)
        self.check(number, raw, at)
        return number

    def allows(self, number: float) -> bool:
        """True when the SI value lies in the declared range."""
        return in_range(number, self.lo, self.hi, self.lo_open, self.hi_open)

    def range_text(self) -> str:
        """``"a value >= 1000 and <= 1e+07 N/m"``."""
        return range_text(self.lo, self.hi, self.lo_open, self.hi_open, self.unit)

    def check(self, number: float, raw, at: At) -> None:
        """Raise if ``number`` (SI, read from ``raw``) is outside the declared range."""
        if self.allows(number):
            return
        si = self.unit
        hint = ""
        if si and number > 0 and (isinstance(raw, (int, float)) or (
                isinstance(raw, str) and not raw.strip("0123456789.eE+- "))):
            hint = (f" (a number without a unit is read as {si}; write e.g. "
                    f"'{raw} {units._example(self.dimension)}')")
        raise at.error(f"expected {self.range_text()}, got {quote(raw)}{hint}")

    def json(self) -> dict:
        number: dict = {"type": "number"}
        for bound, key, open_key in ((self.lo, "minimum", "exclusiveMinimum"),
                                     (self.hi, "maximum", "exclusiveMaximum")):
            if bound is not None:
                number[open_key if (self.lo_open if key == "minimum" else self.hi_open) else key] = bound
        spelled = units.expected_units(self.dimension)
        unit_doc = f"{self.dimension.replace('_', ' ')}; a plain number is SI" + (
            f" ({self.unit})" if self.unit else "") + f"; units: {spelled}"
        if self.lo is not None or self.hi is not None:
            unit_doc += f"; {self.range_text()}"
        out = {"anyOf": [number, {"type": "string", "pattern": quantity_pattern(self.dimension)}],
               "x-dimension": self.dimension, "x-unit": self.unit}
        self._doc(out)
        out["description"] = f"{self.description} [{unit_doc}]" if self.description else f"[{unit_doc}]"
        return out


class Integer(Decl):
    """An integer (``true``/``false`` refused), optionally bounded."""

    def __init__(self, description: str = "", *, default=MISSING, lo=None, hi=None):
        self.description, self.default, self.lo, self.hi = description, default, lo, hi

    def read(self, raw, at: At) -> int:
        value = raw
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            value = int(value)  # JSON (and so the JSON Schema) does not tell 5.0 from 5
        if isinstance(value, bool) or not isinstance(value, int):
            raise at.error(f"expected an integer, got {describe(raw)}")
        if self.lo is not None and value < self.lo:
            bound = f" and <= {self.hi}" if self.hi is not None else ""
            raise at.error(f"expected an integer >= {self.lo}{bound}, got {value}")
        if self.hi is not None and value > self.hi:
            raise at.error(f"expected an integer {'>= ' + str(self.lo) + ' and ' if self.lo is not None else ''}"
                           f"<= {self.hi}, got {value}")
        return value

    def json(self) -> dict:
        out: dict = {"type": "integer"}
        if self.lo is not None:
            out["minimum"] = self.lo
        if self.hi is not None:
            out["maximum"] = self.hi
        return self._doc(out)


class Text(Decl):
    """A string, optionally one of ``choices``."""

    def __init__(self, description: str = "", *, default=MISSING, choices=None, pattern: str | None = None,
                 pattern_what: str = ""):
        self.description, self.default = description, default
        self.choices = None if choices is None else tuple(choices)
        self.pattern, self.pattern_what = pattern, pattern_what

    def read(self, raw, at: At) -> str:
        if not isinstance(raw, str):
            raise at.error(f"expected a string, got {describe(raw)}")
        try:
            raw.encode("utf-8")
        except UnicodeEncodeError:  # a lone surrogate ("\ud800"): no output could print it
            shown = raw.encode("utf-8", "backslashreplace").decode("utf-8")
            raise at.error(f"expected text that UTF-8 can encode, got {quote(shown)}") from None
        if self.choices is not None and raw not in self.choices:
            raise at.error(f"expected one of {list(self.choices)}, got {quote(raw)}")
        if self.pattern is not None and not re.fullmatch(self.pattern, raw):
            raise at.error(f"expected {self.pattern_what or 'a string matching ' + self.pattern}, got {quote(raw)}")
        return raw

    def json(self) -> dict:
        out: dict = {"type": "string"}
        if self.choices is not None:
            out["enum"] = list(self.choices)
        if self.pattern is not None:
            out["pattern"] = f"^{self.pattern}$"
        return self._doc(out)


class Flag(Decl):
    """``true`` or ``false``."""

    def __init__(self, description: str = "", *, default=MISSING):
        self.description, self.default = description, default

    def read(self, raw, at: At) -> bool:
        if not isinstance(raw, bool):
            raise at.error(f"expected true or false, got {describe(raw)}")
        return raw

    def json(self) -> dict:
        return self._doc({"type": "boolean"})


class Number(Decl):
    """A plain number whose unit the key's name implies (``deg/g``...); no unit strings.

    ``positive``: > 0; ``nonnegative``: >= 0; ``nullable``: ``null`` reads as None.
    """

    def __init__(self, description: str = "", *, unit: str = "", default=MISSING, positive=False,
                 nonnegative=False, nullable=False, lo=None, hi=None):
        self.description, self.unit, self.default = description, unit, default
        self.positive, self.nonnegative, self.nullable, self.lo, self.hi = positive, nonnegative, nullable, lo, hi

    def read(self, raw, at: At):
        if raw is None and self.nullable:
            return None
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise at.error(f"expected a plain number{(' in ' + self.unit) if self.unit else ''} (the unit is "
                           f"implied by the metric's name), got {quote(raw)}")
        try:
            value = float(raw)
        except OverflowError:
            raise at.error("expected a finite number, got an integer too large for a float") from None
        if not math.isfinite(value):
            raise at.error(f"expected a finite number, got {quote(raw)}")
        if self.positive and value <= 0:
            raise at.error(f"expected a value > 0, got {value:g}")
        if self.nonnegative and value < 0:
            raise at.error(f"expected a value >= 0, got {value:g}")
        if (self.hi is not None and value > self.hi) or (self.lo is not None and value < self.lo):
            low = (" > 0 and" if self.positive else (" >= 0 and" if self.nonnegative else
                   (f" >= {self.lo:g} and" if self.lo is not None else "")))
            raise at.error(f"expected a value{low} <= {self.hi:g}, got {value:g}")
        return value

    def json(self) -> dict:
        out: dict = {"type": "number"}
        if self.positive:
            out["exclusiveMinimum"] = 0
        if self.nonnegative:
            out["minimum"] = 0
        if self.hi is not None:
            out["maximum"] = self.hi
        if self.lo is not None and not (self.positive or self.nonnegative):
            out["minimum"] = self.lo
        if self.nullable:
            out = {"anyOf": [out, {"type": "null"}]}
        if self.unit:
            out["x-unit"] = self.unit
        self._doc(out)
        if self.unit:
            out["description"] = f"{self.description} [{self.unit}]".strip()
        return out


class Const(Decl):
    """A fixed value (the ``schema`` header)."""

    def __init__(self, value, description: str = ""):
        self.value, self.description = value, description

    def read(self, raw, at: At):
        if isinstance(raw, bool) != isinstance(self.value, bool) or raw != self.value:
            raise at.error(f"expected {self.value!r}, got {quote(raw)}")
        return raw

    def json(self) -> dict:
        return self._doc({"const": self.value})


class Version(Decl):
    """The ``version`` header: the integer this tool reads (``true`` is not 1)."""

    description = "version of the file format"

    def read(self, raw, at: At) -> int:
        # 1.0 is the JSON number 1 (the JSON Schema cannot tell them apart): accepted as 1
        if isinstance(raw, bool) or not isinstance(raw, (int, float)) or raw != SUPPORTED_VERSION:
            raise at.error(f"expected {SUPPORTED_VERSION} (the version this tool reads), got {quote(raw)}")
        return SUPPORTED_VERSION

    def json(self) -> dict:
        return self._doc({"type": "integer", "const": SUPPORTED_VERSION})


class Any_(Decl):
    """Any value, passed through (e.g. DOE generators, checked by the design layer)."""

    def __init__(self, description: str = "", *, default=MISSING, json_schema: dict | None = None):
        self.description, self.default, self.schema = description, default, json_schema or {}

    def read(self, raw, at: At):
        return raw

    def json(self) -> dict:
        return self._doc(dict(self.schema))


def _what(decl: Decl) -> str:
    """What a declaration expects, in a few words (for ``expected ..., got null``)."""
    if isinstance(decl, Quantity):
        return f"a {decl.dimension.replace('_', ' ')}"
    for cls, what in ((Integer, "an integer"), (Text, "a string"), (Flag, "true or false"), (Number, "a number"),
                      (ListOf, "a list"), (MapOf, "a mapping"), (Obj, "a mapping"), (Tagged, "a mapping")):
        if isinstance(decl, cls):
            return what
    return "a value"


def _missing(decl: Decl) -> str:
    """The message for a required key left out: a quantity names what it expects (its
    range and description), ``missing required key; expected a value >= 0.15 and <= 0.6 m
    (free (unloaded) tyre radius)``."""
    if isinstance(decl, Quantity):
        what = f" ({decl.description})" if decl.description else ""
        bounded = decl.lo is not None or decl.hi is not None
        return f"missing required key; expected {decl.range_text() if bounded else _what(decl)}{what}"
    return "missing required key"


def _key_name(key, at: At, what: str = "a name") -> str:
    if not isinstance(key, str):
        text = key.text if isinstance(key, RawKey) else str(key)  # the key as written in the file
        shown = quote(text)[1:-1]
        value = key.value if isinstance(key, RawKey) else key
        it = "a number" if isinstance(value, (int, float)) and not isinstance(value, bool) else "it"
        raise at.child(shown).error(f"expected {what} (text; quote {it}: '{shown}'), got {describe(key)}")
    return key


#: ``build(values, at)``: the spec built from an object's values (and its cross-checks)
Builder = Callable[[dict, At], Any]


class Obj(Decl):
    """A mapping with the declared keys only (an unknown key is an error).

    ``build(values, at)`` turns the read values (a dict, defaults filled) into the spec
    and checks relations between keys; without it the dict itself is the value.
    ``flatten`` names keys whose children map onto the parent spec (``body.sprung_mass``
    is ``Vehicle.sprung_mass``), for :func:`scalar_paths`; ``atomic`` objects (a position
    read into a tuple) hold no addressable parameters.
    """

    def __init__(self, fields: Mapping[str, Decl], description: str = "", *, build: Builder | None = None,
                 default=MISSING, flatten=(), atomic=False, title: str | None = None,
                 renamed: Mapping[str, str] | None = None):
        self.fields = dict(fields)
        self.description, self.build, self.default = description, build, default
        self.flatten, self.atomic, self.title = frozenset(flatten), atomic, title
        #: old key -> its new name: read as the new one for one release, with a warning that names
        #: the file and both keys (:func:`rh_exudyn.deprecation.take_renamed`); both given: an error
        self.renamed = dict(renamed or {})

    def read(self, raw, at: At):
        if not isinstance(raw, dict):
            raise SpecError(f"expected a mapping, got {describe(raw)}", at.file, at.path or "<top>")
        for key in raw:
            _key_name(key, at, "a key")
        written = {}  # new key -> the old name the file gave it under (its errors name that key)
        for old, new in self.renamed.items():
            if old in raw:
                raw = take_renamed(raw, old, new, file=at.file, old_name=at.child(old).path,
                                   new_name=at.child(new).path, stacklevel=2)
                written[new] = old
        values = {}
        for name, decl in self.fields.items():
            value = raw.get(name, None)
            where = at.child(written.get(name, name))
            if name not in raw:
                if decl.required:
                    raise where.error(_missing(decl))
                values[name] = decl.default
            elif value is None and not decl.required and not getattr(decl, "nullable", False):
                raise where.error(f"expected {_what(decl)} (leave the key out for its default), got null")
            else:
                values[name] = decl.read(value, where)
        unknown = [k for k in raw if k not in self.fields]
        if unknown:
            raise at.child(unknown[0]).error(f"unknown key; expected one of {sorted(self.fields)}")
        return self.build(values, at) if self.build is not None else values

    def json(self) -> dict:
        out: dict = {"type": "object", "properties": {k: d.json() for k, d in self.fields.items()},
                     "additionalProperties": False}
        required = [k for k, d in self.fields.items() if d.required]
        if required:
            out["required"] = required
        for old, new in self.renamed.items():
            alias = {k: v for k, v in self.fields[new].json().items() if k != "default"}
            out["properties"][old] = dict(alias, deprecated=True,
                                          description=f"deprecated name of {new} (goes in the next release)")
            out.setdefault("allOf", []).append({"not": {"required": [old, new]}})
        if self.title:
            out["title"] = self.title
        return self._doc(out)


class MapOf(Decl):
    """A mapping of names to values of one declaration.

    ``keys``: the allowed names (None: any name), ``unknown`` the message for another
    one; ``min_items``: fewest entries.
    """

    def __init__(self, value: Decl, description: str = "", *, keys=None, unknown: str | None = None,
                 key_what: str = "a name", min_items: int = 0, default=MISSING, build: Builder | None = None,
                 key_pattern: str | None = None, key_expected: str = "", required_keys=()):
        self.value, self.description, self.default = value, description, default
        self.keys = None if keys is None else tuple(keys)
        self.unknown, self.key_what, self.min_items, self.build = unknown, key_what, min_items, build
        #: ``key_pattern``: a regex every name must match in full (the JSON Schema's
        #: ``propertyNames``), ``key_expected`` what the error says it expected;
        #: ``required_keys``: names that must be present (JSON ``required``; the reader's
        #: ``build`` gives the message)
        self.key_pattern, self.key_expected = key_pattern, key_expected
        self.required_keys = tuple(required_keys)
        self.min_items = max(self.min_items, len(self.required_keys))

    def read(self, raw, at: At):
        if not isinstance(raw, dict):
            raise SpecError(f"expected a mapping, got {describe(raw)}", at.file, at.path or "<top>")
        out = {}
        for key, value in raw.items():
            name = _key_name(key, at, self.key_what)
            if self.keys is not None and name not in self.keys:
                raise at.child(name).error(self.unknown or f"unknown name; expected one of {list(self.keys)}")
            if self.key_pattern is not None and re.fullmatch(self.key_pattern, name) is None:
                raise at.child(quote(name)[1:-1]).error(
                    f"expected {self.key_expected or f'a name matching {self.key_pattern}'}, got {quote(name)}")
            out[name] = self.value.read(value, at.child(name))
        if self.build is None:
            for name in self.required_keys:
                if name not in out:
                    raise at.child(name).error("missing required key")
        if len(out) < self.min_items and not self.required_keys:
            raise at.error(f"expected at least {self.min_items} {'entry' if self.min_items == 1 else 'entries'}, "
                           f"got {len(out)}")
        return self.build(out, at) if self.build is not None else out

    def json(self) -> dict:
        out: dict = {"type": "object"}
        if self.keys is None:
            out["additionalProperties"] = self.value.json()
            out["propertyNames"] = {"type": "string"}
            if self.key_pattern is not None:
                out["propertyNames"]["pattern"] = f"^(?:{self.key_pattern})$"
        else:
            item = self.value.json()
            out["properties"] = {k: item for k in self.keys}
            out["additionalProperties"] = False
        if self.required_keys:
            out["required"] = list(self.required_keys)
        if self.min_items:
            out["minProperties"] = self.min_items
        return self._doc(out)


class ListOf(Decl):
    """A list of values of one declaration, ``min_items`` .. ``max_items`` long."""

    def __init__(self, item: Decl, description: str = "", *, min_items: int = 0, max_items: int | None = None,
                 default=MISSING, what: str = "items"):
        self.item, self.description, self.default = item, description, default
        self.min_items, self.max_items, self.what = min_items, max_items, what

    def read(self, raw, at: At) -> list:
        if not isinstance(raw, list):
            raise at.error(f"expected a list of {self.what}, got {describe(raw)}")
        if len(raw) < self.min_items:
            raise at.error(f"expected at least {self.min_items} {self.what}, got {describe(raw)}")
        if self.max_items is not None and len(raw) > self.max_items:
            raise at.error(f"expected at most {self.max_items} {self.what}, got {describe(raw)}")
        return [self.item.read(v, at.item(i)) for i, v in enumerate(raw)]

    def json(self) -> dict:
        out: dict = {"type": "array", "items": self.item.json()}
        if self.min_items:
            out["minItems"] = self.min_items
        if self.max_items is not None:
            out["maxItems"] = self.max_items
        return self._doc(out)


class Tagged(Decl):
    """A mapping whose ``tag`` key (``type``) selects the declaration of its other keys."""

    def __init__(self, variants: Mapping[str, Obj], description: str = "", *, tag: str = "type",
                 default=MISSING):
        self.variants, self.description, self.tag, self.default = dict(variants), description, tag, default

    def read(self, raw, at: At):
        if not isinstance(raw, dict):
            raise SpecError(f"expected a mapping, got {describe(raw)}", at.file, at.path or "<top>")
        if self.tag not in raw:
            raise at.child(self.tag).error("missing required key")
        kind = Text(choices=tuple(self.variants)).read(raw[self.tag], at.child(self.tag))
        return self.variants[kind].read(raw, at)

    def json(self) -> dict:
        out: dict = {"type": "object", "required": [self.tag],
                     "properties": {self.tag: {"enum": list(self.variants)}},
                     "allOf": [{"if": {"properties": {self.tag: {"const": k}}}, "then": v.json()}
                               for k, v in self.variants.items()]}
        return self._doc(out)


# --------------------------------------------------------------------------------------
# file kinds
# --------------------------------------------------------------------------------------
def header(schema_id: str) -> dict[str, Decl]:
    """The header every file starts with: ``schema`` (its kind) and ``version``."""
    return {"schema": Const(schema_id, "file kind"), "version": Version()}


@dataclass(frozen=True)
class FileKind:
    """One file kind: its ``schema`` header value, title and top-level declaration."""

    name: str
    schema_id: str
    title: str
    decl: Obj

    def read(self, path: str) -> Any:
        """Read and validate the file at ``path`` (already located) into its spec."""
        with np.errstate(all="ignore"):  # a reader's error is its one line, never a numpy warning
            return self.decl.read(load_yaml(path), At(str(path), ""))

    def json_schema(self) -> dict:
        """The kind's JSON Schema (draft 2020-12), with descriptions and units."""
        out = {"$schema": JSON_SCHEMA_DIALECT, "$id": f"https://rh-exudyn/schemas/{self.name}.json",
               "title": self.title}
        out.update(self.decl.json())
        return out


def scalar_paths(decl: Decl, prefix: str = "") -> dict[str, Quantity]:
    """Every scalar quantity of a declaration by its spec path (``front.spring.rate``).

    Keys of an :class:`Obj` are the spec attributes' names; ``flatten`` keys add no path
    segment; a :class:`Tagged` contributes the union of its variants' keys.  Header keys,
    atomic objects, maps and lists are skipped.
    """
    out: dict[str, Quantity] = {}
    if isinstance(decl, Quantity):
        out[prefix] = decl
    elif isinstance(decl, Obj) and not decl.atomic:
        for name, sub in decl.fields.items():
            if name in ("schema", "version"):
                continue
            path = prefix if name in decl.flatten else (f"{prefix}.{name}" if prefix else name)
            out.update(scalar_paths(sub, path))
    elif isinstance(decl, Tagged):
        for variant in decl.variants.values():
            for path, q in scalar_paths(variant, prefix).items():
                out.setdefault(path, q)
    return out
