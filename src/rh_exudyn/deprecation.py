"""Renamed names: the old spelling keeps working for one release, with a warning.

This module owns what a rename says and how the old name is still accepted, so that a
keyword of a public function, an attribute of a frozen spec, a module constant, a key of
an input file and an option of the command line all say the same: the old name, where
it was used, the new name, and that the old one goes in the next release.

- :func:`take_renamed`: the core; moves the value given under the old name to the new
  one with a warning, and refuses the two given together.
- :func:`keywords`: a decorator; ``f(robust="worst")`` calls ``f(criterion="worst")``.
- :func:`fields`: a class decorator for frozen dataclasses; the old field name is a
  read-only alias property and a keyword of the constructor (and so of
  ``dataclasses.replace``).
- :func:`module_attributes`: a module ``__getattr__`` for renamed constants.

A renamed key of a file or option of the command line warns with
:class:`RenamedKeyWarning`, an :class:`~rh_exudyn.errors.InputWarning` as well: it is meant
for whoever wrote the file or typed the command, names the file and the old key like a
``SpecError`` (``FILE: optimisation.robust: deprecated name of optimisation.criterion
...``), and the command line prints it on stderr (:func:`rh_exudyn.cli.main`).  Everything
else warns with a plain ``DeprecationWarning``, for the programmer.  Nothing here imports
numpy: the file layer and the command line's start-up use it.
"""

from __future__ import annotations

import dataclasses
import functools
import sys
import warnings
from collections.abc import Callable, Mapping

from rh_exudyn.errors import InputWarning, SpecError

#: what every warning says after the names
GOES = "is deprecated and goes in the next release"
#: ``dataclasses.replace`` gives every field to the constructor, the renamed one too
_REPLACE = dataclasses.replace.__code__


class RenamedKeyWarning(FutureWarning, InputWarning):
    """A renamed key of an input file or option of the command line: ``file`` and ``key`` (the
    old key) as an :class:`~rh_exudyn.errors.InputWarning`'s, so the command line shows it.
    A FutureWarning (Python's category for deprecations meant for end users, shown by the
    default filters), not a DeprecationWarning: whoever wrote the file reads it, from a
    script too."""

    def __init__(self, message: str, file: str | None = None, key: str | None = None):
        InputWarning.__init__(self, message, file, key)  # "FILE: KEY: message", not DeprecationWarning's


def message(old: str, new: str, where: str = "") -> str:
    """What a programmer's rename says: ``"maximise(robust=) is deprecated and goes in the next
    release; use criterion="`` (``where``, if given, before it)."""
    return f"{where}: {old} {GOES}; use {new}" if where else f"{old} {GOES}; use {new}"


def take_renamed(given: Mapping, old: str, new: str, *, file: str | None = None, old_name: str | None = None,
                 new_name: str | None = None, category: type[Warning] = RenamedKeyWarning,
                 stacklevel: int = 2) -> dict:
    """``given`` (a mapping of keys, keywords or options) with the value of ``old`` under ``new``.

    Without ``old`` it is returned as it is (a copy).  With ``old`` alone its value moves
    to ``new``, in ``old``'s place, and a ``category`` warning names ``file`` (if any),
    ``old_name`` and ``new_name`` (default ``old`` and ``new``: give the key paths a user
    wrote, ``optimisation.robust``); an :class:`~rh_exudyn.errors.InputWarning` category
    says it as ``FILE: OLD: deprecated name of NEW ...``.  With both a
    :class:`~rh_exudyn.errors.SpecError` names ``file`` and ``old_name``.  ``stacklevel`` is
    ``warnings.warn``'s, counted from the function that calls this one.
    """
    old_name, new_name = old_name or old, new_name or new
    if old not in given:
        return dict(given)
    if new in given:
        raise SpecError(f"{new_name} and its deprecated name {old_name} are both given; keep {new_name} only",
                        file, old_name)
    if issubclass(category, InputWarning):
        warning = category(f"deprecated name of {new_name} (read as it until the next release)", file, old_name)
    else:
        warning = category(message(old_name, new_name, file or ""))
    warnings.warn(warning, stacklevel=stacklevel + 1)
    return {(new if k == old else k): v for k, v in given.items()}


def keywords(**renames: str) -> Callable:
    """Decorator: each keyword ``old=`` of ``renames`` (``robust="criterion"``) is passed on as
    its new name, with a DeprecationWarning naming the function; both given: TypeError."""

    def decorate(func):
        where = func.__qualname__

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{where}() got {new}= and its deprecated name {old}=; pass {new}= only")
                    kwargs = take_renamed(kwargs, old, new, old_name=f"{where}({old}=)", new_name=f"{new}=",
                                          category=DeprecationWarning, stacklevel=2)
            return func(*args, **kwargs)

        wrapper.renamed_keywords = dict(renames)
        return wrapper

    return decorate


def _alias(cls_name: str, old: str, new: str) -> property:
    def get(self):
        warnings.warn(message(f"{cls_name}.{old}", f"{cls_name}.{new}"), DeprecationWarning, stacklevel=2)
        return getattr(self, new)

    return property(get, doc=f"Deprecated name of ``{new}`` (goes in the next release).")


def fields(**renames: str) -> Callable:
    """Class decorator for a (frozen) dataclass whose fields ``renames`` maps from their old
    names (``robust="criterion"``): reading ``obj.robust`` and ``Cls(robust=...)`` (so also
    ``dataclasses.replace(obj, robust=...)``) still work, with a DeprecationWarning."""

    def decorate(cls):
        for old, new in renames.items():
            setattr(cls, old, _alias(cls.__name__, old, new))
        init = cls.__init__

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            for old, new in renames.items():
                if old in kwargs:
                    replacing = sys._getframe(1).f_code is _REPLACE  # noqa: SLF001
                    if replacing:  # replace(obj, old=...) passes obj's own value of new beside it
                        kwargs.pop(new, None)
                    if new in kwargs:
                        raise TypeError(f"{cls.__name__}() got {new}= and its deprecated name {old}=; pass {new}= "
                                        "only")
                    kwargs = take_renamed(kwargs, old, new, old_name=f"{cls.__name__}({old}=)", new_name=f"{new}=",
                                          category=DeprecationWarning, stacklevel=3 if replacing else 2)
            init(self, *args, **kwargs)

        cls.__init__ = __init__
        return cls

    return decorate


def module_attributes(module: str, renames: Mapping[str, str], namespace: Mapping) -> Callable[[str], object]:
    """A module ``__getattr__``: ``module.OLD`` is ``module.NEW`` (``renames`` old -> new, looked
    up in the module's ``namespace``, its ``globals()``), with a DeprecationWarning."""

    def __getattr__(name: str):
        if name in renames:
            warnings.warn(message(f"{module}.{name}", f"{module}.{renames[name]}"), DeprecationWarning,
                          stacklevel=2)
            return namespace[renames[name]]
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__
