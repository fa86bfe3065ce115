"""The data files that travel with the package, and how a command-line name finds one.

The vehicles, scenarios (with the data files they name), the ride grading, the handling
targets and the studies live in ``rh_exudyn/data`` and are read through
:mod:`importlib.resources`, so an installed wheel finds them from any working folder.
The top-level ``vehicles/``, ``scenarios/`` and ``studies/`` folders of a checkout are
links to the same files (one source of truth).

A *bare name* (no ``/``, no ``.yaml``/``.yml`` suffix) addresses a bundled file by its
stem, e.g. ``compact_hatchback`` or ``potholes``; anything else is a user's path.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from rh_exudyn.errors import SpecError

#: file kinds, by the ``schema`` header each file carries
KINDS = {
    "rh-exudyn/vehicle": "vehicle",
    "rh-exudyn/scenario": "scenario",
    "rh-exudyn/ride-grading": "grading",
    "rh-exudyn/targets": "targets",
    "rh-exudyn/study": "study",
}
#: bundled defaults
DEFAULT_GRADING = "ride_grading"
DEFAULT_TARGETS = "targets"
DEFAULT_VEHICLE = "compact_hatchback"

_HEADER = re.compile(r"^(schema|description):\s*(.*?)\s*$")


@dataclass(frozen=True)
class BundledFile:
    """One bundled data file: its name (the stem), kind, one-line description and path."""

    name: str
    kind: str
    description: str
    path: Path


def data_dir() -> Path:
    """The package's data folder on the file system."""
    root = resources.files("rh_exudyn") / "data"
    path = Path(str(root))
    if not path.is_dir():  # pragma: no cover - only for zipped installs
        raise SpecError(f"the bundled data folder is not on the file system ({root}); install rh-exudyn unzipped")
    return path


def _header(path: Path) -> dict[str, str]:
    """``schema`` and ``description`` of a bundled file, read from its top-level lines."""
    found = {}
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            m = _HEADER.match(line)
            if m and m.group(1) not in found:
                found[m.group(1)] = m.group(2).strip("'\"")
    return found


@lru_cache(maxsize=1)
def catalogue() -> dict[str, BundledFile]:
    """Every bundled YAML file by name (names are unique across kinds)."""
    out: dict[str, BundledFile] = {}
    for path in sorted(data_dir().glob("*/*.yaml")):
        head = _header(path)
        kind = KINDS.get(head.get("schema", ""))
        if kind is None:  # pragma: no cover - guarded by the tests
            raise SpecError(f"{path}: bundled file without a known schema header")
        if path.stem in out:  # pragma: no cover - guarded by the tests
            raise SpecError(f"{path}: bundled name {path.stem!r} is used twice")
        out[path.stem] = BundledFile(path.stem, kind, head.get("description", ""), path)
    return out


def is_bare_name(arg: str | os.PathLike) -> bool:
    """True when ``arg`` names a bundled file rather than a path."""
    s = os.fspath(arg)
    return "/" not in s and os.sep not in s and not s.lower().endswith((".yaml", ".yml", ".csv", ".crg"))


def names(kind: str | None = None) -> list[str]:
    """Bundled names, of one kind or all."""
    return [n for n, f in catalogue().items() if kind is None or f.kind == kind]


def find(name: str, kind: str | None = None, *, key: str | None = None) -> Path:
    """The path of the bundled file ``name`` (of ``kind`` when given)."""
    entry = catalogue().get(name)
    if entry is None or (kind is not None and entry.kind != kind):
        choices = ", ".join(names(kind)) or "none"
        what = f"bundled {kind} file" if kind else "bundled file"
        hint = " (a path needs a '/' or a .yaml suffix)"
        raise SpecError(f"expected the name of a {what} ({choices}){hint}, got {name!r}", key=key)
    return entry.path


def locate(arg: str | os.PathLike, kind: str, *, key: str | None = None) -> Path:
    """A user's path as given, or the bundled file of ``kind`` that a bare name addresses."""
    if is_bare_name(arg):
        return find(os.fspath(arg), kind, key=key)
    return Path(arg)
