"""Small OpenCRG files written from scratch for the tests (no pycrg involved).

The layout follows the ASAM OpenCRG file format (OpenCRG user manual; the handmade
example files of the OpenCRG distribution): a ``$CT`` comment block, a ``$ROAD_CRG``
block with the reference line's u range and increment and the long sections' v range and
increment, optionally ``$ROAD_CRG_MODS``, a ``$KD_DEFINITION`` block naming the data
format (``#:LRFI`` text, 10 characters per value, 8 values per 80-byte record, each row
starting a new record; ``#:KRBI`` binary, IEEE big-endian float32, 20 values per
80-byte record filled sequentially and the last record padded with NaN) and one
``D:long section i,m`` channel per long section (right to left, v ascending), then a
``$$$$`` separator line and the data, one row per cross section.  NaN is written as
``*missing*`` in text and as a NaN in binary.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def _header(u0: float, u1: float, du: float, v_right: float, v_left: float, dv: float, nv: int, fmt: str,
            mods: list[str] | None) -> list[str]:
    lines = ["$CT", "test surface written by tests/crg_files.py", "$",
             "$ROAD_CRG",
             f"REFERENCE_LINE_START_U   = {u0!r}",
             f"REFERENCE_LINE_END_U     = {u1!r}",
             f"REFERENCE_LINE_INCREMENT = {du!r}",
             f"LONG_SECTION_V_RIGHT     = {v_right!r}",
             f"LONG_SECTION_V_LEFT      = {v_left!r}",
             f"LONG_SECTION_V_INCREMENT = {dv!r}",
             "$"]
    if mods is not None:
        lines += ["$ROAD_CRG_MODS", *mods, "$"]
    lines += ["$KD_DEFINITION", f"#:{fmt}"]
    lines += [f"D:long section {i + 1},m" for i in range(nv)]
    lines += ["$", "$" * 80]
    return lines


def write_crg(path: Path, z: np.ndarray, *, u0: float = 0.0, du: float = 1.0, v_right: float = -1.0,
              dv: float = 0.5, fmt: str = "LRFI", mods: list[str] | None = None) -> Path:
    """Write the grid ``z[i, j]`` (cross section i at u0 + i du, long section j at
    v_right + j dv) as a CRG file in ``fmt`` (``LRFI`` or ``KRBI``)."""
    z = np.asarray(z, dtype=float)
    nu, nv = z.shape
    u1 = u0 + (nu - 1) * du
    v_left = v_right + (nv - 1) * dv
    head = "\n".join(_header(u0, u1, du, v_right, v_left, dv, nv, fmt, mods)) + "\n"
    if fmt == "LRFI":
        records = []
        for row in z:
            cells = ["*missing*".rjust(10) if math.isnan(v) else f"{v:10.7f}" for v in row]
            for k in range(0, len(cells), 8):
                records.append("".join(cells[k:k + 8]))
        Path(path).write_text(head + "\n".join(records) + "\n", encoding="ascii")
    elif fmt == "KRBI":
        flat = z.reshape(-1)
        padded = np.full(-(-flat.size // 20) * 20, np.nan, dtype=">f4")
        padded[:flat.size] = flat
        Path(path).write_bytes(head.encode("ascii") + padded.tobytes())
    else:
        raise ValueError(fmt)
    return Path(path)


def ramp_grid(nu: int = 21, nv: int = 9, *, a: float = 0.001, b: float = 0.002) -> np.ndarray:
    """z = a * i + b * j (m): a surface whose heights identify the cross section i and
    the long section j, linear in u and v so bilinear interpolation is exact anywhere.
    Binary-exact in float32 up to rounding of a and b (OpenCRG stores float32)."""
    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    return a * i + b * j
