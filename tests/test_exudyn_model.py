"""The scaffold both Exudyn models build on (rh_exudyn.sim.exudyn_model): one system per
run, sensors in memory only, and output checks that name the run and the time."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import VEHICLE
from rh_exudyn.errors import SimulationError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.sim import ride_model as rm
from rh_exudyn.sim.exudyn_model import ExudynModel, check_finite, check_rows


def _models():
    vehicle = load_vehicle(VEHICLE)
    rv = resolve(vehicle, "kerb_2front")
    return rm._Model(rv), hm._Model(vehicle, rv, 20.0, hm.HandlingModelOptions())


def test_both_models_are_scaffold_systems_with_sensors_in_memory_only():
    models = _models()
    try:
        for m in models:
            assert isinstance(m, ExudynModel)
            assert m.sensors
            for number in m.sensors.values():
                sensor = m.mbs.GetSensor(number)
                assert sensor["storeInternal"] and not sensor["writeToFile"]
        assert models[0].uid != models[1].uid  # their symbolic parameters' names stay apart
    finally:
        for m in models:
            m.close()


def test_check_rows_names_what_the_solver_wrote():
    check_rows(11, 11, "run")
    with pytest.raises(SimulationError, match=r"'pothole'.*expected 11 output rows, the solver produced 7"):
        check_rows(7, 11, "pothole")


def test_check_finite_names_the_first_non_finite_row_of_any_array():
    t = np.arange(5) * 0.1
    q, acc = np.zeros((5, 3)), np.zeros(5)
    check_finite(t, (q, acc), "run")
    acc[3] = np.inf  # only in the last array
    q[4, 1] = np.nan
    with pytest.raises(SimulationError, match=r"'bump'.*non-finite state at t = 0\.3 s"):
        check_finite(t, (q, acc), "bump")
