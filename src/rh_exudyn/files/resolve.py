"""Deprecated location of :mod:`rh_exudyn.mechanics.resolve` (the vehicle's mechanics moved
out of the file layer); importing it still works, with a DeprecationWarning, for one
release."""

from __future__ import annotations

import importlib
import warnings

warnings.warn("rh_exudyn.files.resolve moved to rh_exudyn.mechanics.resolve; the old name goes in the next "
              "release", DeprecationWarning, stacklevel=2)

_target = importlib.import_module("rh_exudyn.mechanics.resolve")  # not an import statement: files stays below
globals().update({k: v for k, v in vars(_target).items() if not k.startswith("__")})
