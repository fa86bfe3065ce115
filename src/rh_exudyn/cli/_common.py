"""Helpers shared by the command modules: JSON output, atomic output folders."""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import shutil
import sys
from pathlib import Path

from rh_exudyn.errors import SpecError, quote


def to_jsonable(obj):
    """Convert numpy scalars/arrays and tuples into plain JSON types; NaN/inf -> None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    np = sys.modules.get("numpy")  # no numpy object exists unless numpy is loaded (`list` needs none)
    if np is not None and isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, bool) or (np is not None and isinstance(obj, np.bool_)):
        return bool(obj)
    if np is not None and isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, float) or (np is not None and isinstance(obj, np.floating)):
        value = float(obj)
        return value if math.isfinite(value) else None
    return obj


def dumps(obj) -> str:
    """JSON text of ``obj`` (numpy-aware, indented, no NaN)."""
    return json.dumps(to_jsonable(obj), indent=2, allow_nan=False)


def output_path(value, option: str = "--out") -> Path:
    """The path given to an output option; an empty value is an error (``Path("")`` is the
    current folder, which nobody means)."""
    if value is None or not str(value).strip():
        raise SpecError(f"expected a path, got {quote(value)}", key=option)
    return Path(value)


def _fresh_dir(target: Path) -> Path:
    """A new empty folder beside ``target`` with the permissions of a normal ``mkdir``
    (0777 less the umask; ``tempfile.mkdtemp`` would make it 0700, private to its owner)."""
    for _ in range(100):
        tmp = target.parent / f".{target.name}.{secrets.token_hex(6)}"
        try:
            os.mkdir(tmp)
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"cannot create a temporary folder beside {target}")  # pragma: no cover


def _as_target(exc: OSError, target: Path, tmp: Path | None) -> OSError:
    """``exc`` naming the user's ``target`` instead of the temporary folder beside it."""
    name = exc.filename
    if name is not None and tmp is not None and str(name).startswith(str(tmp)):
        name = str(target) + str(name)[len(str(tmp)):]
    elif name is not None and tmp is None:
        name = str(target)
    else:
        return exc
    return OSError(exc.errno, exc.strerror or str(exc), name)


@contextlib.contextmanager
def atomic_output_dir(target: str | os.PathLike, option: str = "--out", owned: tuple[str, ...] = ()):
    """Yield a temporary folder that replaces ``target`` only if the block succeeds.

    Nothing partial is left behind on failure: the temporary folder is removed and an
    existing ``target`` is untouched.  An empty ``target`` is a :class:`SpecError` naming
    ``option``; errors name ``target``, never the temporary folder.  ``owned``: the names
    the command writes; those an earlier run left in ``target`` and this run did not write
    are removed, so an existing folder never mixes two runs' outputs.
    """
    target = output_path(target, option)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = _fresh_dir(target)
    except OSError as exc:
        raise _as_target(exc, target, None) from None
    try:
        yield tmp
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise _as_target(exc, target, tmp) from None
        raise
    try:
        if target.exists():
            if target.is_dir():
                for name in owned:
                    stale = target / name
                    if not (tmp / name).exists() and (stale.exists() or stale.is_symlink()):
                        shutil.rmtree(stale) if stale.is_dir() and not stale.is_symlink() else stale.unlink()
                for item in tmp.iterdir():
                    dest = target / item.name
                    if dest.is_dir():
                        shutil.rmtree(dest)
                    os.replace(item, dest)
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                shutil.rmtree(tmp, ignore_errors=True)
                raise SpecError("the output path exists and is not a folder", file=str(target))
        else:
            os.replace(tmp, target)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise _as_target(exc, target, tmp) from None
