"""Deprecated location of :mod:`rh_exudyn.mechanics.resolve` (the vehicle's mechanics moved
out of the file layer); importing it still works, with a DeprecationWarning, for one
release."""

from __future__ import annotations

import importlib
import sys
import warnings

warnings.warn("rh_exudyn.files.resolve moved to rh_exudyn.mechanics.resolve; the old name goes in the next "
              "release", DeprecationWarning, stacklevel=2)

# the old name is the module itself, not a copy of its names: a monkeypatch through it reaches the code
sys.modules[__name__] = importlib.import_module("rh_exudyn.mechanics.resolve")  # not an import statement:
# files stays below mechanics in the import graph
