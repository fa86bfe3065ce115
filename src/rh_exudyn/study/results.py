"""The results folder of a batch: ``results.csv``, ``manifest.json`` and the folder lock.

This module is the one owner of the ``results.csv`` format (format 2): the column names
and their units, how a row is written, how the file is checked before a resume, how it
is read back as a table for a fit (``rsm``, ``optimise``, ``study``), how a resume or a
confirmation checks the manifest, and the lock that keeps two batches out of one folder.

Names (one word per concept):

- *coded* value: a factor's level in the design, -1 at ``low``, +1 at ``high``;
- *natural* value: the same level in SI (:meth:`Factor.natural`);
- *display* value: the natural value in the unit the study file wrote its low and high
  in (``N/mm``, ``%``), :meth:`Factor.display`; its column carries that unit in its name
  (``x2_N_per_mm``, ``x7_percent``; ``x2_si`` when the study file gave plain SI numbers);
- *noise level*: the name of a level of the noise factor (``kerb_2front``, ``gvm``), in
  the column named after the noise factor (``ballast``); its coded value (-1, +1) is the
  column ``coded_<noise>``.

Columns, in order::

    run_id, std_order, <noise>, coded_<factor>..., coded_<noise>, <factor>_<unit>...,
    <responses>..., status, error, wall_time

Coded, natural and display values are converted by the :class:`Factor` objects only;
a table read back from a file rebuilds one display factor per ``<factor>_<unit>``
column from the values it finds at the coded levels.

Guarantees: a row is one ``write`` of one whole line followed by ``fsync`` (a kill leaves
at most a torn last line without its newline, dropped on resume); a resume reads the
file strictly and refuses anything else (no header, another header, a damaged or
duplicated row, a run id that is not a run of the study); a folder is locked with a
POSIX record lock (``fcntl.lockf``) on ``results.lock`` while a batch writes it.  The
kernel drops such a lock when its process dies, so a SIGKILLed batch leaves no stale
lock, and forked pool workers do not inherit it.
"""

from __future__ import annotations

import csv
import hashlib
import io as _io
import json
import math
import os
import re
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from rh_exudyn import units
from rh_exudyn.errors import SpecError
from rh_exudyn.study.factors import Factor

#: Version of the results.csv column layout written by this package.
RESULTS_FORMAT = 2
RESULTS_FILE = "results.csv"
MANIFEST_FILE = "manifest.json"
LOCK_FILE = "results.lock"

RUN_ID = "run_id"
STD_ORDER = "std_order"
STATUS = "status"
ERROR = "error"
WALL_TIME = "wall_time"
#: Prefix of coded columns (``coded_x2``, ``coded_ballast``).
CODED_PREFIX = "coded_"
#: Prefix of the display-value columns of format 1 (``natural_x2``, unit not recorded).
LEGACY_PREFIX = "natural_"
#: Default response: the concurrent ride and handling objective (0-10).
RESPONSE = "f_optimisation"
STATUS_OK = "ok"
STATUS_FAILED = "failed"
#: Display-column suffix of a factor given in plain SI numbers.
SI_SUFFIX = "si"

#: Columns every results.csv has whatever the study: bookkeeping and the three objectives.
#: A study's factor or noise name must not be one of these (nor start with ``coded_``).
RESERVED_COLUMNS = frozenset({RUN_ID, STD_ORDER, STATUS, ERROR, WALL_TIME,
                              "f_optimisation", "f_ride", "f_handling"})


# ------------------------------------------------------------------------------ columns


def unit_slug(unit: str) -> str:
    """A unit as a column-name suffix: ``N/mm`` -> ``N_per_mm``, ``%`` -> ``percent``.

    An empty unit (plain SI numbers in the study file) gives ``si``.
    """
    if unit in ("", "-"):
        return SI_SUFFIX
    s = unit.replace("%", "percent").replace("^", "").replace("(", "").replace(")", "")
    s = s.replace("/", "_per_").replace("*", "_").replace(" ", "_")
    return re.sub(r"_+", "_", s).strip("_")


def _slug_table() -> dict[str, tuple[str, float]]:
    """Column suffix -> (unit, SI scale) for every unit the unit parser knows."""
    table: dict[str, tuple[str, float]] = {SI_SUFFIX: ("", 1.0)}
    for dim_units in units.UNITS.values():
        for unit, scale in dim_units.items():
            if unit not in ("", "-"):
                table.setdefault(unit_slug(unit), (unit, scale))
    return table


def display_column(factor: Factor) -> str:
    """Name of the column of a factor's display values: ``x2_N_per_mm``."""
    return f"{factor.name}_{unit_slug(factor.unit)}"


def header(factors, noise_name: str, response_names) -> list[str]:
    """The columns of a results.csv, in order (see the module docstring)."""
    return ([RUN_ID, STD_ORDER, noise_name]
            + [CODED_PREFIX + f.name for f in factors] + [CODED_PREFIX + noise_name]
            + [display_column(f) for f in factors]
            + list(response_names) + [STATUS, ERROR, WALL_TIME])


def name_collisions(factors, noise_name: str, response_names=()) -> list[str]:
    """Factor or noise names that would give a results.csv two columns of one name.

    Returns a message per collision (empty when the names are fine).
    """
    out = []
    reserved = set(RESERVED_COLUMNS) | set(response_names)
    for name in [f.name for f in factors] + [noise_name]:
        if name in reserved:
            out.append(f"{name!r} is a results column")
        elif name.startswith(CODED_PREFIX):
            out.append(f"{name!r} starts with {CODED_PREFIX!r}")
    cols = header(factors, noise_name, response_names)
    dup = sorted({c for c in cols if cols.count(c) > 1})
    out += [f"column {c!r} would appear twice" for c in dup if not any(repr(c) in m for m in out)]
    return out


@dataclass(frozen=True)
class Layout:
    """The column layout of one study's results.csv and how a row fills it.

    Attributes
    ----------
    factors : tuple of Factor
        Control factors, in column order.
    noise_name : str
        Name of the noise factor (its column holds the noise level's name).
    response_names : tuple of str
        Response columns, in order.
    """

    factors: tuple
    noise_name: str
    response_names: tuple[str, ...]

    @property
    def columns(self) -> list[str]:
        return header(self.factors, self.noise_name, self.response_names)

    def line(self, row: dict) -> str:
        """One CSV line (with its newline) for a finished run.

        ``row``: ``run_id``, ``std_order``, ``noise_level`` (name), ``coded_noise``,
        ``coded`` (control factors), ``responses`` (name -> value; missing ones NaN),
        ``status``, ``error``, ``wall_time``.  Display values come from the factors.
        """
        coded = [float(c) for c in row["coded"]]
        values = [int(row["run_id"]), int(row["std_order"]), row["noise_level"]]
        values += [_fmt(c) for c in coded] + [_fmt(row["coded_noise"])]
        values += [_fmt(f.display(f.natural(c))) for f, c in zip(self.factors, coded)]
        values += [_fmt(row["responses"].get(n, math.nan)) for n in self.response_names]
        values += [row["status"], " ".join(str(row["error"]).split()), _fmt(row["wall_time"])]
        buf = _io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        return buf.getvalue()


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    v = float(v)
    return "nan" if not math.isfinite(v) else repr(v)


# ------------------------------------------------------------------------------ writing


def append_line(path: Path, text: str, *, create: bool = False) -> None:
    """Append ``text`` with one ``write`` and ``fsync`` (``create``: a new file, truncated)."""
    flags = os.O_WRONLY | os.O_CREAT | (os.O_TRUNC if create else os.O_APPEND)
    fd = os.open(path, flags, 0o644)
    try:
        data = text.encode("utf-8")
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    finally:
        os.close(fd)


# ----------------------------------------------------------------------- strict reading


@dataclass(frozen=True)
class Finished:
    """The rows a resume keeps: run id -> cells, and where a torn last line starts."""

    rows: dict[int, dict[str, str]]
    good_bytes: int  # length of the file up to the end of the last whole line
    torn: bool


#: Relative tolerance (of the factor's display range) of a display value on a resume.
DISPLAY_RTOL = 1e-9


def expected_cells(layout: Layout, task) -> dict[str, tuple]:
    """The design cells a finished row of ``task`` must hold: column -> (value, tolerance).

    ``task`` has ``std_order``, ``noise_level``, ``coded`` and ``coded_noise``; a string
    value is compared exactly, a number within its tolerance: 0 for a coded value and the
    standard order, :data:`DISPLAY_RTOL` of the factor's display range for a display value.
    """
    out: dict[str, tuple] = {STD_ORDER: (int(task.std_order), 0.0), layout.noise_name: (task.noise_level, 0.0)}
    for f, c in zip(layout.factors, task.coded):
        out[CODED_PREFIX + f.name] = (float(c), 0.0)
        span = abs(f.display(f.high) - f.display(f.low))
        out[display_column(f)] = (float(f.display(f.natural(float(c)))), DISPLAY_RTOL * span)
    out[CODED_PREFIX + layout.noise_name] = (float(task.coded_noise), 0.0)
    return out


def _check_design_cells(cells: dict[str, str], expected: dict[str, tuple], n: int, rid: int, file: str) -> None:
    for col, (want, tol) in expected.items():
        cell = cells[col]
        if isinstance(want, str):
            ok = cell == want
            shown = repr(want)
        else:
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            ok = math.isfinite(value) and abs(value - want) <= tol
            shown = repr(want) + (f" (within {tol:.3g})" if tol else "")
        if not ok:
            raise SpecError(f"line {n}: run {rid} of this study's design has {col} = {shown}, found {cell!r} "
                            "(a row of another design or an edited row); refusing to resume", file=file, key=col)


def read_finished(path: Path, columns: list[str], run_ids, expected: dict | None = None,
                  responses=()) -> Finished:
    """Check a results.csv before a resume and return its finished rows.

    Only one defect is repaired: a torn last line without its newline (what a kill in
    the middle of a write could leave) is reported in ``torn`` for the caller to cut.
    Anything else is refused with a SpecError naming the file and the line: an empty
    file, a missing or different header, a format-1 file, a line with the wrong number
    of cells, a run id that is not an integer, not a run of the study (``run_ids``) or
    seen twice, a status other than ``ok``/``failed``; with ``expected`` (run id ->
    :func:`expected_cells`), a design cell (standard order, noise level, coded or display
    value) that is not the design's for that run id; a cell of ``responses`` that is not a
    number in an ``ok`` row.
    """
    file = str(path)
    data = path.read_bytes()
    if not data:
        raise SpecError("the file is empty (0 bytes, no header row); it was not written by a batch that "
                        "started: remove it or choose another --out", file=file)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(f"not UTF-8 text (byte {exc.start}); refusing to resume", file=file) from None
    lines = text.split("\n")
    tail = lines.pop()  # "" when the file ends with a newline, else a torn last line
    if not lines:
        raise SpecError("no complete header row; refusing to resume (remove the file or choose another --out)",
                        file=file)
    found = next(csv.reader([lines[0]]), [])
    if found != columns:
        if any(c.startswith(LEGACY_PREFIX) for c in found):
            raise SpecError("written in results format 1 (natural_<factor> columns) by an earlier rh-exudyn; "
                            "it cannot be resumed: run the batch again into a new --out", file=file)
        missing = [c for c in columns if c not in found]
        extra = [c for c in found if c not in columns]
        what = (f"missing {missing[:3]}" if missing else "") + (", " if missing and extra else "") + \
            (f"unexpected {extra[:3]}" if extra else "")
        raise SpecError(f"line 1: the header is not this study's ({what or 'columns in another order'}); "
                        "refusing to resume", file=file)
    allowed = set(int(r) for r in run_ids)
    rows: dict[int, dict[str, str]] = {}
    where: dict[int, int] = {}
    si = columns.index(STATUS)
    for n, line in enumerate(lines[1:], start=2):
        cells = next(csv.reader([line]), [])
        if len(cells) != len(columns):
            raise SpecError(f"line {n}: expected {len(columns)} cells, found {len(cells)} (a damaged row); "
                            "refusing to resume: the rows after it could not be trusted", file=file)
        cell = cells[0]
        try:
            rid = int(cell)
        except ValueError:
            raise SpecError(f"line {n}: expected an integer run id, found {cell!r}; refusing to resume",
                            file=file, key=RUN_ID) from None
        if rid not in allowed:
            raise SpecError(f"line {n}: run {rid} is not a run of this study's design; refusing to resume",
                            file=file, key=RUN_ID)
        if rid in rows:
            raise SpecError(f"line {n}: run {rid} is already on line {where[rid]} (a duplicated run); "
                            "refusing to resume", file=file, key=RUN_ID)
        if cells[si] not in (STATUS_OK, STATUS_FAILED):
            raise SpecError(f"line {n}: expected status {STATUS_OK!r} or {STATUS_FAILED!r}, found {cells[si]!r}",
                            file=file, key=STATUS)
        row = dict(zip(columns, cells))
        if expected is not None and rid in expected:
            _check_design_cells(row, expected[rid], n, rid, file)
        if cells[si] == STATUS_OK:
            for col in responses:
                try:
                    float(row[col])
                except ValueError:
                    raise SpecError(f"line {n}: expected a number in an {STATUS_OK!r} row, found {row[col]!r}; "
                                    "refusing to resume", file=file, key=col) from None
        rows[rid] = row
        where[rid] = n
    return Finished(rows=rows, good_bytes=len(data) - len(tail.encode("utf-8")), torn=bool(tail))


# ---------------------------------------------------------------------- table reading


@dataclass(frozen=True)
class ResultsTable:
    """The columns of a results CSV needed for a fit.

    Attributes
    ----------
    file : str
        The CSV path.
    factors : tuple of str
        Factor names (column names without the ``coded_`` prefix).
    columns : tuple of str
        The coded columns read, same order.
    response : str
        Response column.
    X : numpy.ndarray
        Coded factor values, rows used x factors.
    y : numpy.ndarray
        Response values of the rows used.
    n_total, n_excluded : int
        Data rows in the file (of the runs asked for) and rows excluded by ``status != ok``.
    display : dict
        Factor name -> :class:`Factor` rebuilt from its display column (``x2_N_per_mm``;
        ``natural_x2`` in format 1, unit unknown): ``display[f].display(display[f].natural(c))``
        is the display value at coded ``c``.
    run_ids : numpy.ndarray or None
        Run id of each row used, when the file has a ``run_id`` column.
    """

    file: str
    factors: tuple[str, ...]
    columns: tuple[str, ...]
    response: str
    X: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    n_total: int
    n_excluded: int
    display: dict = field(default_factory=dict)
    run_ids: np.ndarray | None = field(default=None, repr=False)

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        """Factor -> (low, high) display values (coded -1, +1)."""
        return {n: (f.display(f.low), f.display(f.high)) for n, f in self.display.items()}

    @property
    def units(self) -> dict[str, str]:
        """Factor -> display unit (``""`` for SI or unknown)."""
        return {n: f.unit for n, f in self.display.items()}


def _read_csv(path: Path) -> tuple[list[str], pd.DataFrame, list[int]]:
    """Header, body as strings (a DataFrame) and the file line of each body row."""
    file = str(path)
    if not path.is_file():
        raise SpecError("file not found" if not path.exists() else "not a file", file=file)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise SpecError(f"cannot read the file: {exc}", file=file) from None
    if not rows or not any(c.strip() for c in rows[0]):
        raise SpecError("file is empty; expected a header row", file=file)
    head = [h.strip() for h in rows[0]]
    body, lines = [], []
    for i, r in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in r):
            continue
        if len(r) != len(head):
            raise SpecError(f"line {i} has {len(r)} cells; the header has {len(head)}", file=file)
        body.append([c.strip() for c in r])
        lines.append(i)
    return head, pd.DataFrame(body, columns=range(len(head)), dtype=object), lines


def read_table(path: Path, response: str = RESPONSE, factors: str | None = None, *,
               run_ids=None) -> ResultsTable:
    """Read the factor and response columns of a results CSV.

    Parameters
    ----------
    path : Path
        The CSV (any CSV with a header; a batch's results.csv of format 2 or 1).
    response : str
        Response column.
    factors : str, optional
        Comma-separated factor columns; a name ``x`` also finds ``coded_x``.  Default:
        every ``coded_<factor>`` column.
    run_ids : iterable of int, optional
        Keep only these runs (needs a ``run_id`` column).

    Raises
    ------
    SpecError
        Missing/unreadable file, missing or duplicate column, a row with the wrong
        number of cells, a non-numeric or non-finite value (with its line), no usable
        rows, display values that do not follow the coded levels; ``file`` is the path
        and ``key`` the column concerned.
    """
    file = str(path)
    head, body, lines = _read_csv(path)
    listing = ", ".join(repr(h) for h in head)
    if factors is not None:
        wanted = [f.strip() for f in factors.split(",") if f.strip()]
        if not wanted:
            raise SpecError(f"expected comma-separated factor columns, found {factors!r}", key="factors")
        columns = []
        for f in wanted:
            if f in head:
                columns.append(f)
            elif CODED_PREFIX + f in head:
                columns.append(CODED_PREFIX + f)
            else:
                raise SpecError(f"no factor column {f!r} (nor {CODED_PREFIX + f!r}); the columns are {listing}",
                                file=file, key=f)
    else:
        columns = [h for h in head if h.startswith(CODED_PREFIX) and len(h) > len(CODED_PREFIX)]
        if not columns:
            raise SpecError(f"no coded factor columns ('{CODED_PREFIX}<factor>'); pass --factors; the columns "
                            f"are {listing}", file=file, key="factors")
    names = [c[len(CODED_PREFIX):] if c.startswith(CODED_PREFIX) else c for c in columns]
    if len(set(names)) != len(names):
        raise SpecError(f"factor names {names} repeat", file=file, key="factors")
    if response not in head:
        raise SpecError(f"no response column; the columns are {listing}", file=file, key=response)
    if response in columns:
        raise SpecError("the response is also listed as a factor", file=file, key=response)
    for name in columns + [response]:
        if head.count(name) > 1:
            raise SpecError("column name appears more than once in the header", file=file, key=name)
    col = {h: j for j, h in reversed(list(enumerate(head)))}
    line_of = np.array(lines, dtype=int)
    if RUN_ID in col:  # two batches once wrote into one folder: never fit a run twice
        dup = body[col[RUN_ID]].duplicated(keep="first")
        if dup.any():
            i = int(np.argmax(dup.to_numpy()))
            rid = body[col[RUN_ID]].iloc[i]
            first = int(line_of[int(np.argmax((body[col[RUN_ID]] == rid).to_numpy()))])
            raise SpecError(f"run {rid} appears twice (lines {first} and {line_of[i]}); a results file must hold "
                            "each run once", file=file, key=RUN_ID)

    if run_ids is not None:
        if RUN_ID not in col:
            raise SpecError(f"no {RUN_ID} column to select runs by", file=file, key=RUN_ID)
        ids = _numeric(body, col[RUN_ID], line_of, file, RUN_ID)
        keep = np.isin(ids, np.asarray(list(run_ids), dtype=float))
        body, line_of = body[keep].reset_index(drop=True), line_of[keep]
    n_total = len(body)
    n_excluded = 0
    if STATUS in col:
        ok = body[col[STATUS]].str.lower() == STATUS_OK
        n_excluded = int((~ok).sum())
        body, line_of = body[ok].reset_index(drop=True), line_of[ok.to_numpy()]
    if body.empty:
        raise SpecError(f"no data rows to fit ({n_total} rows, {n_excluded} excluded by {STATUS} != ok)",
                        file=file)
    X = np.column_stack([_numeric(body, col[c], line_of, file, c) for c in columns])
    y = _numeric(body, col[response], line_of, file, response)
    display = {}
    slugs = _slug_table()
    for j, name in enumerate(names):
        found = [(h, slugs[h[len(name) + 1:]]) for h in head
                 if h.startswith(name + "_") and h[len(name) + 1:] in slugs]
        if not found and LEGACY_PREFIX + name in col:
            found = [(LEGACY_PREFIX + name, ("", 1.0))]
        if found:
            h, (unit, scale) = found[0]
            values = _numeric(body, col[h], line_of, file, h)
            factor = _display_factor(name, X[:, j], values, unit, scale, file, h)
            if factor is not None:
                display[name] = factor
    rid = _numeric(body, col[RUN_ID], line_of, file, RUN_ID).astype(int) if RUN_ID in col else None
    X.setflags(write=False)
    y.setflags(write=False)
    return ResultsTable(file=file, factors=tuple(names), columns=tuple(columns), response=response, X=X, y=y,
                        n_total=n_total, n_excluded=n_excluded, display=display, run_ids=rid)


def _numeric(body: pd.DataFrame, j: int, line_of: np.ndarray, file: str, name: str) -> np.ndarray:
    cells = body[j].astype(str)
    values = pd.to_numeric(cells, errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        i = int(np.argmax(bad))
        cell = cells.iloc[i]
        try:
            float(cell)
            kind, expected = "non-finite", "a finite number"
        except ValueError:
            kind, expected = "non-numeric", "a number"
        raise SpecError(f"{kind} value {cell!r} on line {line_of[i]}; expected {expected}", file=file, key=name)
    return values


def _display_factor(name, coded, values, unit, scale, file, column) -> Factor | None:
    """A Factor whose display values match ``values`` at ``coded`` (a straight line)."""
    if np.ptp(coded) == 0:
        return None
    A = np.column_stack([np.ones_like(coded), coded])
    (mid, half), *_ = np.linalg.lstsq(A, values, rcond=None)
    worst = float(np.max(np.abs(A @ [mid, half] - values)))
    if not half > 0 or worst > 1e-9 * max(1.0, float(np.max(np.abs(values)))):
        raise SpecError(f"the display values do not follow the coded levels of {name!r} (one value per level, "
                        "rising from coded -1 to +1)", file=file, key=column)
    return Factor(name=name, parameter="", low=(mid - half) * scale, high=(mid + half) * scale, unit=unit,
                  display_scale=scale)


# ------------------------------------------------------------------------------ manifest


def file_hash(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


def read_manifest(path: Path, purpose: str) -> dict:
    """The manifest of a results folder; a SpecError naming it if absent or not a JSON object."""
    file = str(path)
    if not path.is_file():
        raise SpecError(f"no {MANIFEST_FILE}: cannot tell which study wrote this folder, so {purpose} is "
                        "refused", file=file)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise SpecError(f"not UTF-8 text; {purpose} is refused", file=file) from None
    except json.JSONDecodeError as exc:
        raise SpecError(f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg}); {purpose} is "
                        "refused", file=file) from None
    if not isinstance(data, dict):
        raise SpecError(f"expected a JSON object, found {type(data).__name__}; {purpose} is refused", file=file)
    return data


def changed_inputs(old: dict, hashes: dict[str, str], file: str) -> list[str]:
    """Roles whose file hash differs from the manifest's (missing or added roles count)."""
    recorded = old.get("inputs")
    if not isinstance(recorded, dict):
        raise SpecError("expected an 'inputs' object with the input files' hashes", file=file, key="inputs")
    out = []
    for role in sorted(set(recorded) | set(hashes)):
        entry = recorded.get(role)
        sha = entry.get("sha256") if isinstance(entry, dict) else None
        if sha != hashes.get(role):
            out.append(role)
    return out


def check_same_study(old: dict, new: dict, file: str) -> None:
    """Refuse a resume unless ``old`` (the folder's manifest) describes the study ``new`` would write.

    Compared: the results format, every input file's hash, the package and Exudyn
    versions, the results columns and the design's runs (coded levels and standard
    order).  The error names the manifest and the first key that differs.
    """
    if old.get("results_format") != RESULTS_FORMAT:
        raise SpecError(f"written in results format {old.get('results_format', 1)!r} by an earlier rh-exudyn; "
                        f"this version writes format {RESULTS_FORMAT}: run the batch again into a new --out",
                        file=file, key="results_format")
    changed = changed_inputs(old, {k: v["sha256"] for k, v in new["inputs"].items()}, file)
    if changed:
        raise SpecError(f"input file(s) {changed} changed since the batch started; refusing to resume (any edit "
                        f"counts, a renamed key such as robust -> criterion too: resume with the files as they were)",
                        file=file, key=f"inputs.{changed[0]}.sha256")
    for key in ("version", "exudyn", "columns"):
        if old.get(key) != new.get(key):
            raise SpecError(f"expected {new.get(key)!r} as when the batch started, found {old.get(key)!r}; "
                            "refusing to resume", file=file, key=key)
    od, nd = old.get("design") or {}, new.get("design") or {}
    for key in ("runs", "std_order"):
        if od.get(key) != nd.get(key):
            raise SpecError("the design differs from the one the batch started with; refusing to resume",
                            file=file, key=f"design.{key}")


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as JSON atomically (a temporary file beside it, then rename)."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:  # name the file the user knows, not the temporary one
        tmp.unlink(missing_ok=True)
        raise SpecError(f"cannot write ({exc.strerror or exc})", file=str(path)) from None


# ---------------------------------------------------------------------------------- lock


class FolderLock:
    """Exclusive lock of a results folder while a batch or study writes it.

    A POSIX record lock (``fcntl.lockf``) on ``DIR/results.lock``: it is held by this
    process only (forked pool workers do not inherit it) and the kernel releases it when
    the process exits or is killed, so it never outlives its batch.  The file also holds
    the owner's pid, host and start time, for the refusal message; on release it is
    rewritten to say that no batch holds the folder (a finished folder's ``results.lock``
    reads ``free: ...``; it is safe to keep or delete).  The file itself is never removed
    by its owner: unlinking a lock file lets two processes lock two different files.  Use
    as a context manager; acquiring a folder another process holds raises a SpecError at once.
    """

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.path = self.folder / LOCK_FILE
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        import fcntl

        if self.folder.exists() and not self.folder.is_dir():
            raise SpecError("expected a folder for the results, found a file", file=str(self.folder))
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                owner = os.pread(fd, 200, 0).decode("utf-8", "replace").strip() or "another process"
            finally:
                os.close(fd)
            raise SpecError(f"the folder is in use by another batch ({owner}); wait for it to finish or choose "
                            "another --out", file=str(self.folder)) from None
        os.ftruncate(fd, 0)
        self._owner = f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%Y-%m-%dT%H:%M:%S')}"
        os.pwrite(fd, f"{self._owner}\n".encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            try:  # still holding the lock: nobody else reads or writes the file now
                os.ftruncate(self._fd, 0)
                os.pwrite(self._fd, f"free: no batch holds this folder (the last, {self._owner}, ended "
                                    f"{time.strftime('%Y-%m-%dT%H:%M:%S')}); safe to keep or delete\n".encode(), 0)
            except OSError:  # a full disk must not hide the batch's own outcome
                pass
            os.close(self._fd)  # closing releases the lock
            self._fd = None


def lock_holder(folder: str | os.PathLike) -> str | None:
    """Who holds ``folder``'s lock (``"pid N on host since ..."``), or None when no live batch does.

    Opens ``results.lock`` read-only and asks for a shared lock without waiting; never
    creates a file.  Must not be called by a process that holds the folder's lock itself
    (closing any descriptor of the file would release it: POSIX record locks).
    """
    import fcntl

    path = Path(folder) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        try:
            fcntl.lockf(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return os.pread(fd, 200, 0).decode("utf-8", "replace").strip() or "another process"
        return None
    finally:
        os.close(fd)


def check_readable(results_csv: str | os.PathLike) -> None:
    """Refuse to read a results CSV whose folder a running batch holds (SpecError naming the folder)."""
    folder = Path(results_csv).parent
    owner = lock_holder(folder)
    if owner is not None:
        raise SpecError(f"the folder is in use by a running batch ({owner}); its results.csv is still being "
                        "written: wait for the batch to finish", file=str(folder))


def missing_runs_warning(results_csv: str | os.PathLike, n_present: int) -> str | None:
    """A warning when the design in the manifest beside ``results_csv`` has more runs than the file.

    Returns None when there is no readable manifest with a design (any CSV may be fitted)
    or every run is present.
    """
    man = Path(results_csv).parent / MANIFEST_FILE
    try:
        design = json.loads(man.read_text(encoding="utf-8")).get("design") or {}
        n_design = len(design.get("runs") or []) + len(design.get("augmented_runs") or [])
    except (OSError, ValueError, AttributeError, TypeError):
        return None
    if n_present >= n_design:
        return None
    return (f"warning: {results_csv}: {n_present} of {n_design} runs of the design recorded in {man} are "
            "present (an incomplete batch: resume it to finish); the fit below uses a partial design")


def number(cell) -> float:
    """A results cell as a float; NaN for an empty or non-numeric cell."""
    try:
        return float(cell)
    except (TypeError, ValueError):
        return math.nan


def rows_by_id(path) -> dict[int, dict[str, str]]:
    """run id -> the row's cells (strings) of a results file."""
    with Path(path).open(newline="") as fh:
        return {int(r[RUN_ID]): r for r in csv.DictReader(fh) if r.get(RUN_ID, "").strip().isdigit()}


#: where ``set_failed_aside`` keeps the failed rows it takes out of a results file
FAILED_FILE = "results.failed.csv"


def _utf8(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(f"expected a UTF-8 text file, found bytes that are not ({exc.reason} at byte {exc.start})",
                        file=str(path)) from None


def set_failed_aside(folder: str | os.PathLike) -> int:
    """Take the failed runs out of every ``results.csv`` under ``folder`` (the folder and its
    stage folders), so that a resumed batch runs them again (``--resume --retry-failed``).

    Each file is rewritten atomically, under its folder's lock, with its header and its
    ``ok`` rows as they were; the failed rows go, with the header, to ``results.failed.csv``
    beside it (appended: nothing is lost, a second retry adds to it).  A torn last line (a
    batch killed while writing) is left for the resume to drop, as it would.  Returns how
    many rows were set aside.  A file without a ``status`` column is refused (SpecError),
    before any file is touched."""
    import csv

    top = Path(folder)
    # the folder's own file, and the stage folders' (a batch writes its manifest beside its results):
    # a copy the user keeps in a subfolder of its own is not a batch's
    files = sorted(p for p in top.rglob(RESULTS_FILE) if p.parent == top or (p.parent / MANIFEST_FILE).is_file())
    for path in files:  # every check first: a refusal touches nothing
        first = (_utf8(path).splitlines(keepends=True) or [""])[0]  # the whole file reads before any is rewritten
        aside_text = _utf8(path.parent / FAILED_FILE) if (path.parent / FAILED_FILE).is_file() else None
        if first and STATUS not in next(csv.reader([first])):
            raise SpecError(f"expected a '{STATUS}' column in the header", file=str(path))
        aside = path.parent / FAILED_FILE
        if aside_text is not None:
            text = aside_text
            if text and not text.endswith("\n"):
                raise SpecError("its last line is torn (no end of line: a kill or a full disk while it was "
                                "written); repair or move it, then retry", file=str(aside))
            if text and text.splitlines()[0] != first.rstrip("\r\n"):
                raise SpecError(f"expected the header of {path} (the rows set aside go under it); move it, then "
                                f"retry", file=str(aside))
    n = 0
    for path in files:
        with FolderLock(path.parent):  # a running batch holds it: refused, nothing touched
            lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
            if not lines:
                continue
            col = next(csv.reader([lines[0]])).index(STATUS)
            keep, failed = [lines[0]], []
            for line in lines[1:]:
                if not line.endswith("\n"):
                    keep.append(line)  # torn: the resume drops it
                    continue
                cells = next(csv.reader([line]))
                (failed if len(cells) > col and cells[col] == STATUS_FAILED else keep).append(line)
            if not failed:
                continue
            aside = path.parent / FAILED_FILE
            new_file = not aside.exists()
            append_line(aside, (lines[0] if new_file else "") + "".join(failed), create=new_file)
            tmp = path.with_name(f".{path.name}.retry.tmp")
            tmp.write_text("".join(keep), encoding="utf-8")
            os.replace(tmp, path)
        n += len(failed)
    return n
