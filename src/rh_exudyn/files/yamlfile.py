"""The only YAML reader of the package: safe loader, duplicate keys refused, one-line errors.

Owns reading and writing YAML text.  Only the safe loader is used; a duplicate key, a
key that is a list or a mapping, nesting deeper than a reader can follow and bytes that
are not UTF-8 raise :class:`~rh_exudyn.errors.SpecError` naming the file (and the line
where YAML knows it).  A UTF-8 byte-order mark is accepted.  The file must be a regular
file of at most 32 MiB (:mod:`rh_exudyn.files.inputfile`): a FIFO or a device is refused
before it is opened.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import yaml

from rh_exudyn.errors import SpecError, quote
from rh_exudyn.files.inputfile import read_text


def describe(value) -> str:
    """A short, bounded description of a raw value for an error message."""
    if isinstance(value, RawKey):
        value = value.value
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if value is None:
        return "nothing (null)"
    return f"{type(value).__name__} {quote(value)}"


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (the last one would silently win) and keys
    that are lists or mappings; merge keys (``<<: *anchor``) work as in ``yaml.safe_load``."""


@dataclass(frozen=True)
class RawKey:
    """A mapping key YAML reads as something else than text (``yes:`` is True, ``~:``
    None, ``1:`` an int): its value and its source text, so errors quote the key as
    written (``ballasts.yes``, not ``ballasts.True``)."""

    value: object
    text: str

    def __str__(self):
        return self.text


_MERGE_TAG = "tag:yaml.org,2002:merge"


def _mapping_no_duplicates(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        mark = key_node.start_mark
        if not isinstance(key_node, yaml.ScalarNode):
            raise yaml.constructor.ConstructorError(
                None, None, f"a key must be a plain name, found a {'list' if isinstance(key_node, yaml.SequenceNode) else 'mapping'} "
                f"(line {mark.line + 1})", mark)
        if key_node.tag == _MERGE_TAG:  # merged keys: the mapping's own keys override them
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # pragma: no cover - scalar keys are hashable
            duplicate = False
        if duplicate:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {quote(key_node.value)} (line {mark.line + 1})", mark)
        seen.add(key)
    loader.flatten_mapping(node)  # resolves `<<: *anchor` (and `<<: [*a, *b]`) as safe_load does
    out = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str):
            key = RawKey(key, key_node.value)
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


def _int_or_error(loader, node):
    try:
        return yaml.constructor.SafeConstructor.construct_yaml_int(loader, node)
    except ValueError:  # more than sys.get_int_max_str_digits() digits
        mark = node.start_mark
        raise yaml.constructor.ConstructorError(
            None, None, f"an integer of {len(node.value)} characters, too long to be read as a number "
            f"(line {mark.line + 1})", mark) from None


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_no_duplicates)
_StrictLoader.add_constructor("tag:yaml.org,2002:int", _int_or_error)


def load_yaml(path: str | os.PathLike) -> dict:
    """Read a YAML file with the safe loader (errors name the file and the line).

    Returns the top-level mapping; anything else at the top level is an error.
    """
    path = Path(path)
    try:
        text = read_text(path, "yaml")  # a regular file of bounded size, or one line; -sig: a BOM is no content
        loader = _StrictLoader(text)  # yaml.safe_load's loader, refusing duplicate keys
        try:
            data = loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SpecError(f"not valid YAML{where}: {problem}", str(path)) from None
    except RecursionError:
        raise SpecError("not valid YAML: nested too deeply for a data file", str(path)) from None
    except UnicodeDecodeError:
        raise SpecError("not a UTF-8 text file", str(path)) from None
    except SpecError:  # the input-file check's own message (a SpecError is a ValueError)
        raise
    except ValueError as exc:  # a scalar Python cannot convert: an integer of more than 4300 digits...
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if "digits" in text:
            text = "an integer with too many digits for a number"
        raise SpecError(f"not valid YAML: {quote(text)[1:-1]}", str(path)) from None
    if not isinstance(data, dict):
        raise SpecError(f"expected a mapping at the top level, got {describe(data)}", str(path))
    return data


def dump_yaml(data: dict, path: str | os.PathLike, header: str = "") -> None:
    """Write ``data`` as YAML (plain types only), with an optional comment header."""
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    with open(path, "w", encoding="utf-8") as fh:
        if header:
            fh.write("".join(f"# {line}\n" if line else "#\n" for line in header.splitlines()))
        fh.write(text)
