"""Helpers shared by the command modules: JSON output, atomic output folders."""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import shutil
import sys
import warnings
from pathlib import Path

from rh_exudyn.errors import InputWarning, SpecError, quote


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


def output_file(value, option: str = "--out", inputs=()) -> Path:
    """The path given to an output *file* option, checked before anything is computed: not
    empty, not one of the ``inputs`` the command reads (the same file by any path), and,
    when it exists, a regular file (a FIFO would block, a device swallow or refuse the
    output)."""
    path = output_path(value, option)
    for src in inputs:
        if src is None:
            continue
        try:
            same = path.exists() and Path(src).exists() and os.path.samefile(path, src)
        except OSError:
            same = False
        if same or path.resolve() == Path(src).resolve():
            raise SpecError(f"expected an output other than the input {src} the command reads", str(path), option)
    if (path.exists() or path.is_symlink()) and not path.is_file():
        raise SpecError("expected a regular file or a new path for the output, found "
                        f"{'a folder' if path.is_dir() else 'a special file (FIFO, device or broken link)'}",
                        str(path), option)
    return path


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


#: in every subfolder an output folder commits: the files that run wrote there, so the
#: next run removes those it does not write again and nothing a user put beside them
WRITTEN = ".rh-exudyn-written"


def _files_under(folder: Path) -> list[str]:
    """Relative paths of the files (and links) below ``folder``, sorted."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() or p.is_symlink())


def _record_written(tmp: Path, top: bool = False) -> None:
    """Write :data:`WRITTEN` into every subfolder of ``tmp`` (and, with ``top``, into ``tmp``
    itself: a command with ``owned`` top-level names): the files below it."""
    subs = sorted((p for p in tmp.rglob("*") if p.is_dir() and not p.is_symlink()), reverse=True)
    for folder in [*subs, *([tmp] if top else [])]:
        names = [n for n in _files_under(folder) if Path(n).name != WRITTEN]
        (folder / WRITTEN).write_text("".join(f"{n}\n" for n in names), encoding="utf-8")


def _earlier_run(folder: Path) -> list[str] | None:
    """The files an earlier run recorded in ``folder`` (None: no record)."""
    try:
        text = (folder / WRITTEN).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    return [line for line in text.splitlines() if line and not line.startswith("/") and ".." not in Path(line).parts]


def _remove_files(folder: Path, names) -> None:
    """Remove the files ``names`` (relative) below ``folder``, then the folders left empty."""
    for name in names:
        path = folder / name
        if path.is_symlink() or path.is_file():
            path.unlink()
    for sub in sorted((p for p in folder.rglob("*") if p.is_dir() and not p.is_symlink()), reverse=True):
        with contextlib.suppress(OSError):
            sub.rmdir()  # only if empty
    with contextlib.suppress(OSError):
        folder.rmdir()


def _remove_stale_folder(folder: Path) -> None:
    """An owned folder this run does not write: remove what the earlier run recorded in
    it.  A folder without a record is not known to be ours (the user's, another
    command's or study's of the same name): it stays as it is."""
    recorded = _earlier_run(folder)
    if recorded is None:
        warnings.warn(InputWarning("a folder of the name this command writes, without its record of an earlier "
                                   "run: left as it is (not this run's outputs; move it if it is stale)",
                                   str(folder)), stacklevel=2)
        return
    _remove_files(folder, [*recorded, WRITTEN])
    if folder.is_dir():  # the user's files keep it: an empty record says none of them is ours
        (folder / WRITTEN).write_text("", encoding="utf-8")


def _clashes(tmp: Path, target: Path) -> str | None:
    """The first path where the new outputs and the existing folder disagree on file
    against folder (nothing is replaced then)."""
    for item in sorted(tmp.rglob("*")):
        dest = target / item.relative_to(tmp)
        if not (dest.exists() or dest.is_symlink()):
            continue
        new_dir = item.is_dir() and not item.is_symlink()
        old_dir = dest.is_dir() and not dest.is_symlink()
        if new_dir != old_dir:
            return (f"{dest} exists as a {'folder' if old_dir else 'file'} where the command writes a "
                    f"{'folder' if new_dir else 'file'}; move it away")
    return None


def _merge(tmp: Path, target: Path) -> None:
    """Move the new outputs into the existing folder ``target``: files replace files of
    the same name; a subfolder is merged into the existing one, whose files the earlier
    run recorded and this run does not write again are removed; anything else stays."""
    for item in sorted(tmp.iterdir()):
        dest = target / item.name
        if item.is_dir() and not item.is_symlink() and dest.is_dir() and not dest.is_symlink():
            recorded = _earlier_run(dest)
            if recorded:
                fresh = set(_files_under(item))
                _remove_files_keep_folder(dest, [n for n in recorded if n not in fresh])
            _merge(item, dest)
        else:
            os.replace(item, dest)


def _drop_emptied(target: Path) -> None:
    """Remove the subfolders of ``target`` that hold nothing but a record (their files,
    all the command's, were removed as stale)."""
    for folder in sorted((p for p in target.rglob("*") if p.is_dir() and not p.is_symlink()), reverse=True):
        with contextlib.suppress(OSError):
            if [p.name for p in folder.iterdir()] == [WRITTEN]:
                (folder / WRITTEN).unlink()
                folder.rmdir()


def _remove_files_keep_folder(folder: Path, names) -> None:
    for name in names:
        path = folder / name
        if path.is_symlink() or path.is_file():
            path.unlink()


_SIGTERM_NOTE = "SIGTERM"


@contextlib.contextmanager
def _sigterm_raises():
    """While an output folder is written, SIGTERM raises ``KeyboardInterrupt`` (as Ctrl-C
    does) so that the temporary folder is removed on the way out; the default action
    would kill the process and leave it behind.  Only in the main thread, and only when
    nobody else handles SIGTERM (the batch installs its own)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def handler(signum, frame):
        # as Ctrl-C: the current SIGINT handler decides (a solver running with its own
        # handler stops at its next step and then raises KeyboardInterrupt)
        current = signal.getsignal(signal.SIGINT)
        if callable(current) and current is not handler:
            current(signal.SIGINT, frame)
            return
        raise KeyboardInterrupt(_SIGTERM_NOTE)

    signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _make_parents(folder: Path) -> list[Path]:
    """``mkdir -p folder``; returns the folders it created, outermost first."""
    missing = []
    p = folder
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    folder.mkdir(parents=True, exist_ok=True)
    return missing[::-1]


def _remove_parents(created: list[Path]) -> None:
    for folder in reversed(created):
        with contextlib.suppress(OSError):
            folder.rmdir()  # only if still empty


@contextlib.contextmanager
def atomic_output_dir(target: str | os.PathLike, option: str = "--out", owned: tuple[str, ...] = ()):
    """Yield a temporary folder that replaces ``target`` only if the block succeeds.

    Nothing partial is left behind on failure, SIGTERM included: the temporary folder
    and any parent folder made for it are removed and an existing ``target`` is
    untouched.  An empty ``target`` is a :class:`SpecError` naming ``option``; errors name
    ``target``, never the temporary folder.

    Into an existing folder the new outputs are merged: files replace the files of the
    same name, subfolders are merged, and a command removes only what it wrote: the
    files an earlier run recorded in a subfolder (:data:`WRITTEN`) and this run does not
    write again, and ``owned`` (the names the command writes at the top) that this run
    did not write.  A user's own files stay, also inside the command's subfolders.  A
    file where the outputs need a folder (or the reverse) is refused before anything
    moves.
    """
    target = output_path(target, option)
    if (target.exists() or target.is_symlink()) and not target.is_dir():  # before the command's work, not after
        raise SpecError("the output path exists and is not a folder", file=str(target))
    with _sigterm_raises():
        try:
            created = _make_parents(target.parent)
            tmp = _fresh_dir(target)
        except OSError as exc:
            raise _as_target(exc, target, None) from None
        try:
            try:
                yield tmp
            except BaseException as exc:
                shutil.rmtree(tmp, ignore_errors=True)
                _remove_parents(created)
                if isinstance(exc, OSError):
                    raise _as_target(exc, target, tmp) from None
                raise
            try:
                _record_written(tmp, top=bool(owned))
                if target.exists() or target.is_symlink():
                    if not target.is_dir():
                        raise SpecError("the output path exists and is not a folder", file=str(target))
                    clash = _clashes(tmp, target)
                    if clash:
                        raise SpecError(f"expected the outputs to fit the existing folder: {clash}", key=option)
                    ours = set(_earlier_run(target) or ())  # the files an earlier run recorded at the top
                    for name in owned:
                        stale = target / name
                        if (tmp / name).exists() or not (stale.exists() or stale.is_symlink()):
                            continue
                        if stale.is_dir() and not stale.is_symlink():
                            _remove_stale_folder(stale)
                        elif name in ours:  # a file no record names is not known to be ours: it stays
                            stale.unlink()
                    _merge(tmp, target)
                    shutil.rmtree(tmp, ignore_errors=True)
                    _drop_emptied(target)
                else:
                    os.replace(tmp, target)
            except BaseException as exc:
                shutil.rmtree(tmp, ignore_errors=True)
                _remove_parents(created)
                if isinstance(exc, OSError):
                    raise _as_target(exc, target, tmp) from None
                raise
        finally:
            shutil.rmtree(tmp, ignore_errors=True) if tmp.exists() else None


def robust_streams() -> None:
    """Make stdout and stderr print any text: a character the terminal's encoding cannot
    show (a vehicle named ``Voiture élégante`` under ``LC_ALL=C``) is written as a
    backslash escape (``\\xe9``) instead of raising ``UnicodeEncodeError`` mid-output."""
    import sys

    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None and getattr(stream, "errors", None) in ("strict", None):
            with contextlib.suppress(Exception):  # a stream that cannot be reconfigured keeps its settings
                reconfigure(errors="backslashreplace")


def renamed_option(args, old: str, new: str, default):
    """The value of the option ``--new``, or of its deprecated name ``--old`` (a warning; both
    given: a SpecError on ``--old``), or ``default``; both options default to None."""
    from rh_exudyn.deprecation import take_renamed

    given = {name: getattr(args, name) for name in (old, new) if getattr(args, name) is not None}
    given = take_renamed(given, old, new, old_name=f"--{old.replace('_', '-')}",
                         new_name=f"--{new.replace('_', '-')}", stacklevel=2)
    return given.get(new, default)
