"""One gravity: :data:`rh_exudyn.units.G` (standard gravity, 9.80665 m/s^2 by definition,
CGPM 1901), used by the resolved vehicle, both Exudyn models and the analytic metrics."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

import rh_exudyn
from rh_exudyn import units
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.files.spec import TestConditions

SRC = Path(rh_exudyn.__file__).resolve().parent
VEHICLE = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"


def test_standard_gravity_is_the_cgpm_value():
    assert units.G == pytest.approx(9.80665, abs=0.0)  # CGPM 1901, exact by definition


def test_no_module_but_units_spells_gravity_as_a_number():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        if path == SRC / "units.py":
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if re.search(r"(?<![\d.])9\.8(0665|1)?(?![\d])", code):
                found.append(f"{path.relative_to(SRC)}:{n}: {line.strip()}")
    assert not found, found


def test_the_resolved_vehicle_cannot_carry_another_gravity():
    rv = resolve(load_vehicle(VEHICLE), "kerb_2front")
    assert rv.gravity == units.G
    with pytest.raises((TypeError, ValueError)):
        dataclasses.replace(rv, gravity=9.81)


def test_handling_test_conditions_are_in_units_of_the_same_gravity():
    # 0.4 g, the default lateral acceleration of the constant-radius test
    assert TestConditions().lateral_acceleration == pytest.approx(0.4 * units.G, rel=1e-15)
