"""Renamed modules: the vehicle mechanics in their own layer (rh_exudyn.mechanics), the
optimiser spelt optimise, the ride model named beside the handling model (rh_exudyn.sim.ride_model);
the old paths keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import sys

import pytest


def test_old_resolve_path_warns_and_gives_the_same_objects():
    from rh_exudyn.mechanics import resolve as new

    sys.modules.pop("rh_exudyn.files.resolve", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.files\.resolve moved to rh_exudyn\.mechanics\.resolve"):
        old = importlib.import_module("rh_exudyn.files.resolve")
    assert old.resolve is new.resolve and old.ResolvedVehicle is new.ResolvedVehicle
    assert old.static_equilibrium is new.static_equilibrium


def test_the_file_layer_imports_no_mechanics():
    """files is below mechanics: no module of it imports rh_exudyn.mechanics (the shim uses
    importlib, outside the import graph)."""
    from test_import_cycles import import_graph

    graph = import_graph()
    assert not [m for m, deps in graph.items() if m.startswith("rh_exudyn.files")
                and any(d.startswith("rh_exudyn.mechanics") for d in deps)]


def test_old_optimize_spelling_warns_and_gives_the_same_objects():
    from rh_exudyn.study import optimise as new

    sys.modules.pop("rh_exudyn.study.optimize", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.study\.optimize is now rh_exudyn\.study\.optimise"):
        old = importlib.import_module("rh_exudyn.study.optimize")
    assert old is new  # the module itself: a monkeypatch through the old name reaches the code


def test_old_resolve_path_is_the_module_itself():
    """Not a copy of its names: a monkeypatch or a setting made through the old path reaches
    the code that runs (before, patching ``rh_exudyn.files.resolve._solve`` changed nothing)."""
    from rh_exudyn.mechanics import resolve as new

    sys.modules.pop("rh_exudyn.files.resolve", None)
    with pytest.warns(DeprecationWarning):
        old = importlib.import_module("rh_exudyn.files.resolve")
    assert old is new


def test_old_ride_model_path_warns_and_gives_the_same_objects():
    from rh_exudyn.sim import ride_model as new

    sys.modules.pop("rh_exudyn.sim.model", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.sim\.model moved to rh_exudyn\.sim\.ride_model"):
        old = importlib.import_module("rh_exudyn.sim.model")
    assert old is new  # the module itself: a monkeypatch through the old name reaches the code
    sys.modules.pop("rh_exudyn.sim.model", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.sim\.ride_model"):
        from rh_exudyn.sim.model import TimeHistory, natural_frequencies, simulate
    assert (simulate, TimeHistory, natural_frequencies) == (new.simulate, new.TimeHistory, new.natural_frequencies)
