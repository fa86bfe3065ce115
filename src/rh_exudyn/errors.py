"""Exception hierarchy of rh_exudyn.

``SpecError`` is raised for every bad input (files, keys, values, command-line
arguments); it subclasses ``ValueError`` so callers may catch either.
``SimulationError`` is raised when a simulation fails or produces non-finite states.
"""

from __future__ import annotations

import reprlib

#: the longest value an error message quotes (characters); longer ones are cut with "..."
QUOTE_LIMIT = 200
#: the longest error message (characters)
MESSAGE_LIMIT = 2000

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 8
_REPR.maxstring = _REPR.maxother = QUOTE_LIMIT


def quote(value) -> str:
    """``repr(value)`` bounded to :data:`QUOTE_LIMIT` characters, whatever the value's size
    (a YAML alias bomb is never expanded into a message)."""
    text = _REPR.repr(value)
    return text if len(text) <= QUOTE_LIMIT else text[:QUOTE_LIMIT - 3] + "..."


def shorten(text, limit: int = QUOTE_LIMIT) -> str:
    """``text`` (a path, a key path) cut to ``limit`` characters, keeping its start and
    its end (the file name) around ``...``."""
    text = str(text)
    if len(text) <= limit:
        return text
    head = limit // 3
    return text[:head] + "..." + text[-(limit - head - 3):]


class SpecError(ValueError):
    """Bad input: names the file, the key path, the expectation and what was found.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    file : str, optional
        File in which the problem was found.
    key : str, optional
        Dotted key path inside that file (``axles.front.spring.rate``).
    """

    def __init__(self, message: str, file: str | None = None, key: str | None = None):
        self.file = None if file is None else str(file)
        self.key = key
        if len(message) > MESSAGE_LIMIT:
            message = message[:MESSAGE_LIMIT - 3] + "..."
        self.detail = message
        where = ""
        file, key = (shorten(self.file) if self.file else self.file), (shorten(key) if key else key)
        if file and key:
            where = f"{file}: {key}: "
        elif file:
            where = f"{file}: "
        elif key:
            where = f"{key}: "
        super().__init__(f"{where}{message}")


class SimulationError(RuntimeError):
    """A simulation failed (solver did not converge, non-finite state, ...)."""

    def __init__(self, message: str, scenario: str | None = None):
        self.scenario = scenario
        prefix = f"simulation of scenario '{scenario}' failed: " if scenario else "simulation failed: "
        super().__init__(prefix + message)


class InputWarning(UserWarning):
    """An input the tool can use but whose meaning the user should check (a file, a key
    and what was expected, like a :class:`SpecError`); the command line prints it as
    ``rh-exudyn COMMAND: warning: ...``."""

    def __init__(self, message: str, file: str | None = None, key: str | None = None):
        self.file, self.key = file, key
        where = ": ".join(shorten(p) for p in (file, key) if p)
        super().__init__(f"{where}: {message}" if where else message)
