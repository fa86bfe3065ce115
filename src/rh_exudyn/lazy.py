"""A module imported on first use, for the command-line start-up.

The file layer needs numpy only when it evaluates a curve or checks a value, never to
describe a file kind: ``rh-exudyn schema`` and ``list`` would pay numpy's import (about
0.15 s of CPU, a third of their start-up) for nothing.  ``np = LazyModule("numpy")``
imports numpy at the first attribute looked up on ``np`` and is the module from then on.
"""

from __future__ import annotations

import importlib
from types import ModuleType


class LazyModule:
    """Stands for the module ``name``; imports it when one of its attributes is first read."""

    __slots__ = ("_name", "_module")

    def __init__(self, name: str):
        self._name = name
        self._module: ModuleType | None = None

    def __getattr__(self, attr: str):
        if attr in LazyModule.__slots__:  # a copy or an unpickled object before its slots are set
            raise AttributeError(attr)
        module = self._module
        if module is None:
            module = self._module = importlib.import_module(self._name)
        return getattr(module, attr)

    def __reduce__(self):
        """Copied or pickled as the name it stands for (the module itself is never pickled)."""
        return (LazyModule, (self._name,))

    def __repr__(self) -> str:
        return f"<lazy module {self._name!r}{'' if self._module is None else ' (imported)'}>"
