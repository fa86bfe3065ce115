"""``rh-exudyn comfort``: ISO 2631-1 comfort metrics of one column of a CSV file."""

from __future__ import annotations

import csv
import dataclasses
import sys
import warnings
from pathlib import Path

import numpy as np

from rh_exudyn.metrics.comfort import (REST_RTOL, WEIGHTINGS, ComfortResult, comfort_metrics, sample_rate_warning,
                                       settling_time, starts_at_rest)
from rh_exudyn.errors import SpecError
from rh_exudyn.cli._common import dumps

TIME_COLUMN = "t"
#: Column preferred when --column is not given: the model's seat vertical acceleration.
DEFAULT_COLUMN = "seat_az"


def register(subparsers) -> None:
    """Add the ``comfort`` command to the top-level sub-parsers."""
    parser = subparsers.add_parser(
        "comfort",
        help="ISO 2631-1 comfort metrics (a_w, MTVV, VDV) of an acceleration column",
        description=(
            "Frequency-weight one acceleration column (m/s^2) of a CSV file with a "
            f"header row and a uniform time column '{TIME_COLUMN}' (s), and report the "
            "ISO 2631-1 weighted r.m.s. a_w, MTVV (1 s linear running r.m.s.), VDV, "
            "crest factor and Annex C comfort label.  A record that does not start at rest "
            "(a measurement cut from a longer run) makes the weighting filter ring: by default "
            "the filter's settling time (2.59 s) is dropped from the assessment then."
        ),
    )
    parser.add_argument("file", metavar="FILE.csv", help="CSV file with a header row")
    parser.add_argument(
        "--column",
        metavar="NAME",
        help=f"acceleration column (default: '{DEFAULT_COLUMN}' if present, else the only "
        f"column other than '{TIME_COLUMN}')",
    )
    parser.add_argument(
        "--weighting",
        choices=list(WEIGHTINGS),
        default="Wk",
        help="frequency weighting: Wk vertical (default), Wd horizontal, We rotational",
    )
    parser.add_argument(
        "--settle",
        metavar="S",
        default="auto",
        help="seconds dropped from the start before the assessment (weighting filter settling); "
        "'auto' (default): the filter's settling time to 1 %% (2.59 s for Wk/Wd/We) when the "
        "record does not start at rest (r.m.s. of its first 0.05 s above 1 %% of the whole "
        "record's), else 0; a ride --out timeseries.csv (from static equilibrium) is assessed whole",
    )
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON")
    parser.set_defaults(func=run)


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    path = Path(args.file)
    settle = _settle(args.settle)
    if args.column == TIME_COLUMN:
        raise SpecError(f"expected an acceleration column, got the time column {TIME_COLUMN!r}", key="--column")
    t, a, column = read_columns(path, args.column)
    ride_run = is_ride_output(path, t, a, column)
    try:
        at_rest = ride_run or (starts_at_rest(a, 1.0 / (t[1] - t[0])) if t.size > 1 else True)
        if settle == "auto" and ride_run:
            settle = 0.0  # ride's own run: from static equilibrium, assessed whole as ride does
        result = comfort_metrics(t, a, weighting=args.weighting, settle=settle)
    except SpecError as exc:
        key = {"t": TIME_COLUMN, "settle": "--settle"}.get(exc.key, column)
        raise SpecError(exc.detail, file=None if key == "--settle" else str(path), key=key) from None
    warning = sample_rate_warning(float((t.size - 1) / (t[-1] - t[0])), args.weighting)
    if warning:
        print(f"rh-exudyn comfort: warning: {path}: {warning}", file=sys.stderr)
    if args.json:
        print(dumps({**dataclasses.asdict(result), "starts_at_rest": at_rest}))
    else:
        print(format_table(result, column, at_rest, ride_run))
    return 0


def is_ride_output(path: Path, t: np.ndarray, a: np.ndarray, column: str) -> bool:
    """Whether ``path`` is a ``ride --out`` time series assessed from its first row.

    ``ride`` starts every run from static equilibrium, the state the weighting filter
    starts from too, and assesses its seat acceleration whole; its ``timeseries.csv``
    is recognised by its documented header (exactly the columns of
    :func:`rh_exudyn.sim.ride_model.column_names`, in order), a first row at t = 0 and, in
    the column assessed, a first value at rest (at most ``REST_RTOL`` of the record's
    r.m.s.: the equilibrium's zero acceleration).  A file cut from a run (first row
    later than 0 or not at rest) is judged like any measured record.
    """
    if t.size < 2 or t[0] != 0.0:
        return False
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            header = [h.strip() for h in next(csv.reader(handle), [])]
    except (OSError, UnicodeDecodeError):
        return False
    if not header or header[0] != "t":
        return False
    from rh_exudyn.sim.ride_model import column_names  # loads Exudyn: only for a file that may be ride's

    if header != column_names() or column not in header:
        return False
    rms = float(np.sqrt(np.mean(a * a)))
    return abs(float(a[0])) <= REST_RTOL * rms


def _settle(text: str):
    """``--settle``: 'auto' or a time >= 0 s."""
    if text == "auto":
        return "auto"
    try:
        value = float(text)
    except ValueError:
        raise SpecError(f"expected a time >= 0 s or 'auto', found {text!r}", key="--settle") from None
    if not (np.isfinite(value) and value >= 0):
        raise SpecError(f"expected a time >= 0 s or 'auto', found {text!r}", key="--settle")
    return value


def format_table(result: ComfortResult, column: str, at_rest: bool | None = None, ride_run: bool = False) -> str:
    """Readable multi-line summary of ``result`` with units."""
    crest = "n/a" if np.isnan(result.crest_factor) else f"{result.crest_factor:.3f}"
    if result.settle > 0:
        why = "" if at_rest is None else (" (the record does not start at rest)" if not at_rest else "")
        dropped = f"; first {result.settle:.3f} s dropped: weighting filter settling{why}"
    elif ride_run:
        dropped = "; whole record (a ride run, from static equilibrium)"
    else:
        dropped = "; whole record" + (" (starts at rest)" if at_rest else "")
    rows = [
        ("column", column, ""),
        ("weighting", result.weighting, ""),
        ("assessed", f"t = {result.assessed_from:.3f} .. {result.assessed_to:.3f} s{dropped}", ""),
        ("duration", f"{result.duration:.3f}", "s"),
        ("a_w (weighted r.m.s.)", f"{result.a_w:.4g}", "m/s^2"),
        ("MTVV (1 s running r.m.s.)", f"{result.mtvv:.4g}", "m/s^2"),
        ("VDV", f"{result.vdv:.4g}", "m/s^1.75"),
        ("crest factor", crest, "-"),
        ("comfort (ISO 2631-1 C)", result.comfort_label, ""),
    ]
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{name:<{width}}  {value} {unit}".rstrip() for name, value, unit in rows)


def read_columns(path: Path, column: str | None) -> tuple[np.ndarray, np.ndarray, str]:
    """Read the time column and one acceleration column of a CSV file.

    Parameters
    ----------
    path : pathlib.Path
        CSV file: a header row, comma separated, then numeric rows.
    column : str or None
        Acceleration column; ``None`` chooses ``seat_az`` if present, else the only
        column other than ``t``.

    Returns
    -------
    t, a : numpy.ndarray
        Time (s) and acceleration (m/s^2).
    column : str
        The column actually read.

    Raises
    ------
    SpecError
        Missing or unreadable file, missing/ambiguous/duplicate column, no data rows,
        a non-numeric cell (with its line number) or a short row; ``file`` is the path
        and ``key`` the column concerned.
    """
    file = str(path)
    if not path.is_file():
        raise SpecError("file not found" if not path.exists() else "not a file", file=file)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            header = next(csv.reader(handle), None)
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read the file: {exc}", file=file) from None
    if not header:
        raise SpecError("file is empty; expected a header row", file=file)
    names = [h.strip() for h in header]
    listing = ", ".join(repr(n) for n in names)

    if TIME_COLUMN not in names:
        raise SpecError(
            f"no time column '{TIME_COLUMN}'; the columns are {listing}", file=file,
            key=TIME_COLUMN,
        )
    if column is None:
        others = [n for n in names if n != TIME_COLUMN]
        if DEFAULT_COLUMN in names:
            column = DEFAULT_COLUMN
        elif len(others) == 1:
            column = others[0]
        else:
            raise SpecError(
                f"cannot choose the acceleration column (no '{DEFAULT_COLUMN}' and "
                f"{len(others)} candidates); pass --column, one of "
                + (", ".join(repr(n) for n in others) or "(none)"),
                file=file,
            )
    if column not in names:
        raise SpecError(f"no such column; the columns are {listing}", file=file, key=column)
    for name in (TIME_COLUMN, column):
        if names.count(name) > 1:
            raise SpecError("column name appears more than once in the header", file=file,
                            key=name)
    cols = (names.index(TIME_COLUMN), names.index(column))

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
            data = np.loadtxt(
                path, delimiter=",", skiprows=1, usecols=cols, ndmin=2, comments=None,
                quotechar='"', encoding="utf-8-sig",
            )
    except ValueError:
        _locate_bad_cell(path, cols, (TIME_COLUMN, column))
        raise SpecError("cannot parse the numeric rows", file=file, key=column) from None
    if data.shape[0] == 0:
        raise SpecError("no data rows after the header", file=file, key=column)
    t, a = data[:, 0], data[:, 1]
    for values, name in ((t, TIME_COLUMN), (a, column)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise SpecError(
                f"{bad.size} non-finite value(s) (NaN/inf), first on line "
                f"{_line_of_data_row(path, int(bad[0]))}",
                file=file, key=name,
            )
    return t, a, column


def _locate_bad_cell(path: Path, cols: tuple[int, int], names: tuple[str, str]) -> None:
    """Raise a SpecError naming the first line whose wanted cells are not numbers."""
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.reader(handle)
        next(reader, None)
        for row in reader:
            if not row:
                continue
            line = reader.line_num
            for col, name in zip(cols, names):
                if col >= len(row):
                    raise SpecError(
                        f"line {line} has {len(row)} cell(s), no value for this column",
                        file=str(path), key=name,
                    )
                try:
                    float(row[col])
                except ValueError:
                    raise SpecError(
                        f"line {line}: {row[col].strip()!r} is not a number",
                        file=str(path), key=name,
                    ) from None


def _line_of_data_row(path: Path, index: int) -> int:
    """File line number (header = 1) of the 0-based data row ``index``; blank lines skipped."""
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.reader(handle)
        next(reader, None)
        count = -1
        for row in reader:
            if row:
                count += 1
                if count == index:
                    return reader.line_num
    return index + 2  # pragma: no cover - the row was read once already
