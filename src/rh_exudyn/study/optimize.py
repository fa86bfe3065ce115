"""Deprecated spelling of :mod:`rh_exudyn.study.optimise` (the project writes British
English: optimise, centre); importing it still works, with a DeprecationWarning, for one
release."""

from __future__ import annotations

import importlib
import warnings

warnings.warn("rh_exudyn.study.optimize is now rh_exudyn.study.optimise; the old name goes in the next release",
              DeprecationWarning, stacklevel=2)

_target = importlib.import_module("rh_exudyn.study.optimise")
globals().update({k: v for k, v in vars(_target).items() if not k.startswith("__")})
