"""The one check every input file passes before it is read: a regular file of bounded size.

Every reader of the package (the YAML reader, the road CSV reader, the OpenCRG reader)
calls :func:`check_input_file` first, so a device (``/dev/zero``, an endless read), a
FIFO (a read that blocks until a writer comes), a socket or a folder is refused with
one line before anything opens it, and a file larger than its kind's limit is refused
by its size instead of filling the memory.  :func:`read_text` reads a checked file with
the same bound (a file that grows while it is read is cut at the limit and refused).
:func:`child_path` is the matching guard on the output side: a name from the inputs
(a ballast) becomes a file name inside an output folder, never a path out of it.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from rh_exudyn.errors import SpecError

#: the largest file each reader accepts, bytes
LIMITS = {
    "yaml": 32 * 2**20,    # a vehicle file is ~10 kB, a study ~5 kB
    "csv": 512 * 2**20,    # a measured road of 10 km at 1 mm spacing is ~300 MB
    "crg": 4 * 2**30,      # an OpenCRG surface of 100 km x 61 long sections, binary float32: ~2.4 GB
}

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _size_text(n: int) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB" if n >= 2**20 else f"{n} bytes"


def check_input_file(path: str | os.PathLike, kind: str, *, what: str = "file", key: str | None = None) -> int:
    """Refuse anything at ``path`` but a regular file of at most ``LIMITS[kind]`` bytes.

    Nothing is opened: the check is one ``os.stat`` (following links), so a FIFO or a
    device never blocks or streams.  Returns the file's size in bytes.

    Raises
    ------
    SpecError
        (``file`` = ``path``) not found, not a regular file (naming what it is), or
        larger than the limit (both sizes stated).
    """
    name = os.fspath(path)
    limit = LIMITS[kind]
    try:
        st = os.stat(name)
    except FileNotFoundError:
        raise SpecError(f"{what} not found", file=name, key=key) from None
    except (OSError, ValueError) as exc:  # permission, a name too long, a NUL byte in the name
        reason = getattr(exc, "strerror", None) or str(exc)
        raise SpecError(f"cannot read the {what}: {reason}", file=name, key=key) from None
    if not stat.S_ISREG(st.st_mode):
        found = next((text for test, text in _KINDS if test(st.st_mode)), "not a regular file")
        raise SpecError(f"expected a regular {what}, found {found}", file=name, key=key)
    if st.st_size > limit:
        raise SpecError(f"expected a {what} of at most {_size_text(limit)}, found {_size_text(st.st_size)}",
                        file=name, key=key)
    return int(st.st_size)


def read_text(path: str | os.PathLike, kind: str, *, what: str = "file", encoding: str = "utf-8-sig") -> str:
    """The text of a checked input file (:func:`check_input_file`), read at most to the
    limit of ``kind`` (a file that grew past it while being read is refused).

    Raises
    ------
    SpecError
        As :func:`check_input_file`; ``UnicodeDecodeError`` propagates for the reader's
        own message.
    """
    check_input_file(path, kind, what=what)
    limit = LIMITS[kind]
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise SpecError(f"cannot read the {what}: {exc.strerror or exc}", file=os.fspath(path)) from None
    if len(data) > limit:
        raise SpecError(f"expected a {what} of at most {_size_text(limit)}, found a larger one (it grew while "
                        f"being read)", file=os.fspath(path))
    return data.decode(encoding)


#: a name that may become one path component inside an output folder
_COMPONENT = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*")


def child_path(folder: str | os.PathLike, name: str, *, what: str = "name") -> Path:
    """``folder / name`` for a ``name`` made from the inputs (a ballast name in
    ``roll_<ballast>.png``, ``DIR/<ballast>/``), refusing anything that would leave
    ``folder``: a separator, ``..``, an absolute path, a leading ``.`` (hidden files,
    ``..``), a NUL or any character outside ASCII letters, digits, ``_``, ``-``, ``.``.

    The vehicle reader already refuses such ballast names; this is the second guard at
    the place where the path is made.

    Raises
    ------
    SpecError
        (``key`` = ``what``) the name and why it cannot be a file name.
    """
    text = str(name)
    if not _COMPONENT.fullmatch(text):
        raise SpecError(f"expected a {what} of ASCII letters, digits, '_', '-' and '.', not starting with '.', "
                        f"usable as a file name inside the output folder, got {text[:200]!r}", key=what)
    folder = Path(folder)
    path = folder / text
    if path.parent != folder:  # pragma: no cover - the pattern allows no separator
        raise SpecError(f"expected a {what} inside {folder}, got {text[:200]!r}", key=what)
    return path
