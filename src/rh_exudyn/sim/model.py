"""Deprecated location of :mod:`rh_exudyn.sim.ride_model` (the 7-DOF ride model, named
beside :mod:`rh_exudyn.sim.handling_model`); importing it still works, with a
DeprecationWarning, for one release."""

from __future__ import annotations

import importlib
import sys
import warnings

warnings.warn("rh_exudyn.sim.model moved to rh_exudyn.sim.ride_model; the old name goes in the next release",
              DeprecationWarning, stacklevel=2)

# the old name is the module itself, not a copy of its names: a monkeypatch through it reaches the code
sys.modules[__name__] = importlib.import_module("rh_exudyn.sim.ride_model")
