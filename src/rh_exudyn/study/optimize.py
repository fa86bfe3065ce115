"""Deprecated spelling of :mod:`rh_exudyn.study.optimise` (the project writes British
English: optimise, centre); importing it still works, with a DeprecationWarning, for one
release."""

from __future__ import annotations

import importlib
import sys
import warnings

warnings.warn("rh_exudyn.study.optimize is now rh_exudyn.study.optimise; the old name goes in the next release",
              DeprecationWarning, stacklevel=2)

# the old name is the module itself, not a copy of its names: a monkeypatch through it reaches the code
sys.modules[__name__] = importlib.import_module("rh_exudyn.study.optimise")
