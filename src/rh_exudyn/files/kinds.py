"""The five file kinds by name (``vehicle``, ``scenario``, ``grading``, ``targets``, ``study``)."""

from __future__ import annotations

from rh_exudyn.errors import SpecError
from rh_exudyn.files import grading, scenario, study, targets, vehicle
from rh_exudyn.files.schema import FileKind

KINDS: dict[str, FileKind] = {k.name: k for k in (vehicle.KIND, scenario.KIND, grading.KIND, targets.KIND,
                                                   study.KIND)}


def kind(name: str) -> FileKind:
    """The file kind called ``name``."""
    try:
        return KINDS[name]
    except KeyError:
        raise SpecError(f"expected a file kind ({', '.join(KINDS)}), got {name!r}", key="KIND") from None


def json_schema(name: str) -> dict:
    """The JSON Schema of the file kind ``name``."""
    return kind(name).json_schema()
