"""The printed JSON Schema (``rh-exudyn schema KIND``) and the readers agree on emptiness:
a mapping or list the reader requires to hold entries is declared with ``minProperties``
/ ``minItems`` (and the names it requires with ``required``), so an editor flags what the
tool refuses."""

from __future__ import annotations

import json

import jsonschema
import pytest
import yaml

from conftest import set_key
from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled, grading, io, targets


_PRINTED: dict[str, dict] = {}


def _printed_schema(cli, kind: str) -> dict:
    if kind in _PRINTED:
        return _PRINTED[kind]
    code, out, _ = cli("schema", kind)
    assert code == 0
    schema = json.loads(out)
    jsonschema.Draft202012Validator.check_schema(schema)
    _PRINTED[kind] = schema
    return schema


_LOADERS = {"vehicle": io.load_vehicle, "grading": grading.KIND.read, "targets": targets.KIND.read}


@pytest.mark.parametrize("kind, source, key, value, accepted", [
    ("vehicle", "compact_hatchback", "ballasts", {}, False),
    ("vehicle", "compact_hatchback", "ballasts", {"kerb_2front": {"masses": []}}, False),  # gvm missing
    ("vehicle", "compact_hatchback", "ballasts.gvm.masses", [], True),  # an empty ballast is the kerb car
    ("vehicle", "compact_hatchback", "ballasts", {"../escape": {"masses": []}, "kerb_2front": {"masses": []},
                                                  "gvm": {"masses": []}}, False),
    ("grading", "ride_grading", "metrics", {}, False),
    ("grading", "ride_grading", "metrics.harshness.weights", {}, False),
    ("targets", "targets", "ride_weights", {}, False),
])
def test_the_printed_schema_and_the_reader_agree(cli, tmp_path, kind, source, key, value, accepted):
    data = yaml.safe_load(bundled.find(source).read_text(encoding="utf-8"))
    set_key(data, key, value)
    schema = _printed_schema(cli, kind)
    valid = jsonschema.Draft202012Validator(schema).is_valid(data)
    path = tmp_path / f"{source}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    try:
        _LOADERS[kind](str(path))
        loaded = True
    except SpecError:
        loaded = False
    assert (valid, loaded) == (accepted, accepted)


def test_the_bundled_files_still_validate(cli):
    for kind, source in (("vehicle", "compact_hatchback"), ("grading", "ride_grading"), ("targets", "targets")):
        data = yaml.safe_load(bundled.find(source).read_text(encoding="utf-8"))
        jsonschema.validate(data, _printed_schema(cli, kind))
