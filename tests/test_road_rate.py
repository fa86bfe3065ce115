"""The road rate fed per step is the secant over the step: a point-contact step's peak
tyre force does not depend on where the edge falls between step instants."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.sim import simulation

VEHICLE_FILE = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"


def _peak_tyre_force(write_csv, edge: float) -> float:
    path = write_csv(f"step{edge}.csv", [(0, 0, 0), (edge, 0, 0), (edge + 0.001, 0.01, 0.01), (30, 0.01, 0.01)])
    sc = simulation.csv_scenario(str(path), 100 / 3.6, duration=0.5, enveloping="none")
    ride = simulation.run(resolve(load_vehicle(VEHICLE_FILE), "kerb_2front"), sc)
    return float(ride.history["tyre_force_FL"].max())


def test_point_contact_step_peak_does_not_depend_on_a_2mm_edge_shift(write_csv):
    """At 100 km/h and 0.5 ms a step instant falls every 13.9 mm, exactly on x = 10.000 m:
    the 1 mm ramp of an edge at 10.000 m was sampled as V dz/dx = 278 m/s (peak 31.4 kN)
    and one at 10.002 m not at all (5.5 kN).  Both edges give the same heights at every
    step instant, so with the secant rate the runs must agree (to the solver's 1e-3)."""
    a, b = _peak_tyre_force(write_csv, 10.000), _peak_tyre_force(write_csv, 10.002)
    assert_allclose(a, b, rtol=1e-3)


def test_secant_rate_is_the_slope_on_a_constant_grade():
    """On z = s V t the secant equals V dz/dx exactly (to rounding)."""
    t = np.arange(11) * 5e-4
    z = np.outer(0.02 * 10.0 * t, np.ones(4))
    zd = np.full_like(z, 0.2)
    assert_allclose(simulation.step_rates(z, zd, 5e-4), zd, rtol=1e-9)
