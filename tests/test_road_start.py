"""Static equilibrium on the road under the wheels at the start of a run: a road below
the design ground, a crossfall and a single low wheel have an equilibrium, found from the
flat-road one carried onto the road plane."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import corner_forces, generalized_forces, resolve, static_equilibrium

VEHICLE_FILE = Path(__file__).resolve().parents[1] / "vehicles" / "compact_hatchback.yaml"


@pytest.fixture(scope="module")
def rv():
    return resolve(load_vehicle(VEHICLE_FILE), "kerb_2front")


@pytest.mark.parametrize("dz", [-0.015, -0.03, -1.0, 0.05])
def test_uniformly_lowered_road_is_a_pure_translation(rv, dz):
    """A road shifted by dz everywhere moves the whole car by dz (every force depends only
    on differences of heights): heave and the four wheels by dz, angles unchanged.  Before,
    more than one tyre deflection (~17 mm) below the design ground had no equilibrium."""
    q = static_equilibrium(rv, road_z=np.full(4, dz))
    expected = rv.q_static + np.array([dz, 0, 0, dz, dz, dz, dz])
    # solved to a 1e-6 N force residual; rates ~1e5 N/m -> 1e-9 m, so 1e-7 m is ample
    assert_allclose(q, expected, rtol=0.0, atol=1e-7)


@pytest.mark.parametrize("road", [[0.0, -0.03, 0.0, 0.0], [0.025, -0.025, 0.025, -0.025]])
def test_warped_or_banked_start_has_a_ground_contact_equilibrium(rv, road):
    """A single wheel 30 mm low and a 2.5 % crossfall: the equilibrium has a vanishing
    force residual and all four tyres in contact (before: 'FL tyre leaves the ground' and
    'no static equilibrium for the ballast')."""
    road = np.array(road)
    q = static_equilibrium(rv, road_z=road)
    res = generalized_forces(rv, q, np.zeros(7), road, np.zeros(4))
    assert np.max(np.abs(res)) < 1e-6  # N, the solver's tolerance
    assert np.all(corner_forces(rv, q, np.zeros(7), road, np.zeros(4))["tyre_compression"] > 0)


def test_road_that_cannot_be_stood_on_names_the_road(rv):
    """One wheel 0.5 m above the others: the flat-road equilibrium exists, so the message
    must name the road start, not only the ballast."""
    with pytest.raises(SpecError, match="road under the wheels"):
        static_equilibrium(rv, road_z=np.array([0.5, 0.0, 0.0, 0.0]))


def test_cli_ride_on_a_lowered_csv_road(cli, write_csv):
    """The tester's reproduction: a CSV 15 mm below the design ground (exit 2 before)."""
    path = write_csv("low.csv", [(0, -0.015, -0.015), (50, -0.015, -0.015)])
    code, out, err = cli("ride", "compact_hatchback", "--road-csv", path, "--speed", 50, "--duration", 0.3)
    assert code == 0, err


def test_road_start_failure_names_the_road_file(write_csv, monkeypatch, rv):
    """A static-equilibrium failure caused by the road reaches the user with the road's
    file (the model does not know it): simulation.run re-raises it naming the CSV."""
    from rh_exudyn.mechanics.resolve import ROAD_START_KEY
    from rh_exudyn.sim import ride_model, simulation

    def fail(*args, **kwargs):
        static_equilibrium(rv, road_z=np.array([0.5, 0.0, 0.0, 0.0]))  # raises: lifts RL
        raise AssertionError("expected a SpecError")

    monkeypatch.setattr(ride_model, "simulate", fail)
    path = write_csv("road.csv", [(0, 0, 0), (50, 0, 0)])
    with pytest.raises(SpecError) as exc:
        simulation.run(rv, simulation.csv_scenario(str(path), 10.0, duration=0.3))
    assert exc.value.file == str(path) and exc.value.key == ROAD_START_KEY
    assert "road under the wheels" in str(exc.value)
