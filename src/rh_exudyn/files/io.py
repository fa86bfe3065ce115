"""Entry points for reading the input files: one call per file kind.

The keys, types, dimensions, ranges and defaults of every file kind are declared once
in the schema layer (:mod:`rh_exudyn.files.schema` and the per-kind modules
:mod:`~rh_exudyn.files.vehicle`, :mod:`~rh_exudyn.files.scenario`,
:mod:`~rh_exudyn.files.grading`, :mod:`~rh_exudyn.files.targets`,
:mod:`~rh_exudyn.files.study`); YAML text is read by :mod:`rh_exudyn.files.yamlfile`.
Every bad input raises :class:`~rh_exudyn.errors.SpecError` naming the file, the key
path, the expectation and the value found.  A bare name addresses a bundled file.
"""

from __future__ import annotations

from rh_exudyn.files.scenario import ENVELOPING, MIN_STEPS, load_scenario
from rh_exudyn.files.scenario import SCHEMA_ID as SCENARIO_SCHEMA
from rh_exudyn.files.schema import SUPPORTED_VERSION
from rh_exudyn.files.vehicle import SCHEMA_ID as VEHICLE_SCHEMA
from rh_exudyn.files.vehicle import load_vehicle
from rh_exudyn.files.yamlfile import describe, dump_yaml, load_yaml

__all__ = ["ENVELOPING", "MIN_STEPS", "SCENARIO_SCHEMA", "SUPPORTED_VERSION", "VEHICLE_SCHEMA", "describe",
           "dump_yaml", "load_scenario", "load_vehicle", "load_yaml"]
