"""OpenCRG road surfaces: the lines a vehicle's wheels run on, read from a ``.crg`` file.

This module owns everything between an ASAM OpenCRG file and the two-track
:class:`~rh_exudyn.sim.profile.RoadProfile` of each axle:

* :class:`CrgRoad` - which file, which part of it (``u_start`` .. ``u_end``), where the
  vehicle runs across it (``v_offset``) and how often the section is driven end to end
  (``repeat``);
* :meth:`CrgRoad.wheel_profiles` - the surface height along the four wheel lines
  (left and right wheels at ``v_offset +- track/2`` of the reference line, each axle with
  its own track) as two profiles, front and rear, read by the OpenCRG C library;
* :func:`surface_info` - the u and v ranges of a file (to size a run).

Files are read and evaluated only through ``pycrg`` (bindings of the ASAM OpenCRG C
API), so every data format the standard defines loads: text (``LRFI``, ``LDFI``) and
binary (``KRBI``, ``KDBI``).  The file's own modifiers (``$ROAD_CRG_MODS``) are applied,
OpenCRG's defaults when it has none (they put the start of the reference line at
x = y = z = 0), except that NaN cells are never filled in: a hole under a wheel line is
an error, not a guess.  Heights are the surface as OpenCRG evaluates it (bilinear in u
and v between the grid nodes, reference-line elevation, slope and banking included).

Conventions: SI (m); u is the distance along the reference line, v is across it,
positive to the left (the same sense as ISO 8855 y).  No YAML, no Exudyn, no global
state.
"""

from __future__ import annotations

import contextlib
import logging
import math
import numbers
import os
import re
from dataclasses import dataclass, fields

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.inputfile import check_input_file
from rh_exudyn.files.roads import ROAD_TYPES, check_road_arguments
from rh_exudyn.sim.profile import RoadProfile

__all__ = ["CrgRoad", "SurfaceInfo", "surface_info", "MAX_REPEAT", "LAP_BLEND_LENGTH", "MAX_LAP_STEP"]

#: most laps of a section accepted with ``repeat`` (beyond it a run is a typing mistake);
#: the scenario file's bound (:data:`rh_exudyn.files.roads.ROAD_TYPES`)
MAX_REPEAT = int(ROAD_TYPES["opencrg"].params["repeat"].hi)


@dataclass(frozen=True)
class SurfaceInfo:
    """Extent of an OpenCRG surface after its modifiers.

    Attributes
    ----------
    u_min, u_max : float
        First and last cross section along the reference line, m.
    v_min, v_max : float
        Rightmost and leftmost long section, m (v positive to the left).
    u_increment : float
        Spacing of the cross sections, m.
    data_format : str
        ``LRFI``, ``LDFI``, ``KRBI`` or ``KDBI``.
    """

    u_min: float
    u_max: float
    v_min: float
    v_max: float
    u_increment: float
    data_format: str


def _open(path: str):
    """Load ``path`` with pycrg: the file's modifiers (or OpenCRG's defaults) applied,
    NaN cells left as NaN unless the file itself asks for a NaN treatment."""
    import pycrg

    check_input_file(path, "crg", what="OpenCRG file")  # a regular file of bounded size: never a FIFO or a device
    try:
        header = pycrg.read_header(path)
        with _library_messages() as records:
            dataset = pycrg.DataSet.open(path, apply_modifiers=False)
    except (pycrg.OpenCRGError, OSError, ValueError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read the OpenCRG file: {_reason(exc)}", file=path) from None
    try:
        _check_modifier_lines(records, header, path)
    except SpecError:
        dataset.close()
        raise
    try:
        _check_against_header(dataset, header, path)
        _check_modifier_values(dataset, header, path)
    except SpecError:
        dataset.close()
        raise
    try:
        mods = header.modifiers or {}
        if "grid_nan_mode" not in mods:
            dataset.modifier_set_int(pycrg.MOD_GRID_NAN_MODE, pycrg.GRID_NAN_KEEP)
        dataset.modifiers_apply()
    except pycrg.OpenCRGError as exc:
        dataset.close()
        raise SpecError(f"cannot apply the OpenCRG file's modifiers: {_reason(exc)}", file=path) from None
    return dataset, header


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record):
        self.records.append(record)


@contextlib.contextmanager
def _library_messages():
    """The OpenCRG C library's messages while loading (the ``pycrg`` logger's records),
    collected instead of printed: :func:`_check_modifier_lines` turns those about the
    modifiers into an error or passes them all on to the logger."""
    logger = logging.getLogger("pycrg")
    handler, propagate = _Collect(), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.records
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


#: the C loader's note for a header line it cannot parse (``parseFileHeader: ignoring line 13: <...>.``)
_IGNORED_LINE = re.compile(r"(?:ignoring line (\d+): <(.*?)\s*>|Error parsing line (\d+)())", re.S)


def _modifier_lines(path: str) -> set[int]:
    """Line numbers (1-based) of the entries of the file's ``$ROAD_CRG_MODS`` section(s),
    read as the C loader reads sections (a ``$`` line opens or closes one; the data start
    at ``$$$$``)."""
    lines, inside = set(), False
    with open(path, "rb") as fh:
        for number, raw in enumerate(fh, start=1):
            text = raw.decode("latin-1").strip()
            if text.startswith("$$$$"):
                break
            if text.startswith("$"):
                inside = not inside and text.upper().startswith("$ROAD_CRG_MODS")
                continue
            if inside:
                lines.add(number)
    return lines


def _line(path: str, number: int) -> str:
    """Line ``number`` (1-based) of the file's header, as text."""
    with open(path, "rb") as fh:
        for k, raw in enumerate(fh, start=1):
            if k == number:
                return raw.decode("latin-1").strip()
    return ""  # pragma: no cover - the library named a line of the file


#: reference-point modifiers that must lie on the surface: (key, axis, fraction?)
_REFERENCE_POINT = (("refpoint_u_fraction", "u", True), ("refpoint_u", "u", False),
                    ("refpoint_v_fraction", "v", True), ("refpoint_v", "v", False))


def _check_modifier_values(dataset, header, path: str) -> None:
    """Refuse modifiers OpenCRG would apply without complaint but that make no surface
    the file describes: a value that is not finite (``SCALE_Z_GRID = 1e400`` turns every
    height into NaN, reported as holes under every wheel) and a reference point outside
    the surface (OpenCRG clamps it to the border, moving every height by the height
    there).  Checked on the grid as stored, before the modifiers."""
    mods = header.modifiers or {}
    for key, value in mods.items():
        if isinstance(value, str):  # every OpenCRG modifier is a number; C's atof would read this as 0
            raise SpecError(f"$ROAD_CRG_MODS: expected a number for {key.upper()}, found {_printable(value)[:80]!r}",
                            file=path)
        if isinstance(value, float) and not math.isfinite(value):
            raise SpecError(f"$ROAD_CRG_MODS: expected a finite number for {key.upper()}, found {value!r}", file=path)
    ranges = {"u": tuple(float(a) for a in dataset.u_range()), "v": tuple(float(a) for a in dataset.v_range())}
    for key, axis, fraction in _REFERENCE_POINT:
        value = mods.get(key)
        if not isinstance(value, float):
            continue
        lo, hi = (0.0, 1.0) if fraction else ranges[axis]
        if not lo - 1e-9 <= value <= hi + 1e-9:
            unit = "" if fraction else " m"
            raise SpecError(f"$ROAD_CRG_MODS: expected {key.upper()} inside the surface ({lo:g} .. {hi:g}{unit}), "
                            f"found {value:g}{unit} (OpenCRG would clamp it to the border)", file=path)


def _check_modifier_lines(records: list[logging.LogRecord], header, path: str) -> None:
    """Refuse a file whose ``$ROAD_CRG_MODS`` holds a line the C loader ignored or could
    not parse (an unknown modifier name, a value that is not a number or not one of the
    modifier's choices): the surface would be evaluated without that modifier, so a
    misspelt ``REFLINE_OFFSET_Z`` would move nothing and the run would exit 0.  Without
    such a line, the library's messages are passed on to the ``pycrg`` logger."""
    if header.modifiers is not None:
        mods = None
        for record in records:
            match = _IGNORED_LINE.search(record.getMessage())
            if not match:
                continue
            number = int(match.group(1) or match.group(3))
            mods = _modifier_lines(path) if mods is None else mods
            if number in mods:
                text = (match.group(2) or "").strip() or _line(path, number)
                raise SpecError(f"$ROAD_CRG_MODS: line {number}: expected a modifier OpenCRG knows, as "
                                f"'NAME = number', found {_printable(text)[:120]!r} (OpenCRG ignores the line: the "
                                f"surface would be evaluated without it)", file=path)
    logger = logging.getLogger("pycrg")
    for record in records:
        logger.handle(record)


#: header keys (``$ROAD_CRG``) checked against the grid the library loaded
_HEADER_RANGES = (
    ("reference_line_start_u", "REFERENCE_LINE_START_U", "u", 0),
    ("reference_line_end_u", "REFERENCE_LINE_END_U", "u", 1),
    ("long_section_v_right", "LONG_SECTION_V_RIGHT", "v", 0),
    ("long_section_v_left", "LONG_SECTION_V_LEFT", "v", 1),
)


def _check_against_header(dataset, header, path: str) -> None:
    """Refuse a file whose loaded grid contradicts its own header.

    The C loader accepts a data section shorter than the header's u range (a truncated
    file) and derives the v range from ``LONG_SECTION_V_INCREMENT`` times the number of
    long sections, ignoring ``LONG_SECTION_V_LEFT``; either way it would evaluate a
    different surface from the one the header describes.  The grid's first and last
    cross and long sections (before the modifiers) must match every range key the header
    states, to 1 % of the grid increment.

    Raises
    ------
    SpecError
        (``file`` = ``path``) naming the header key, its value and what the data
        holds.
    """
    road = getattr(header, "road", None) or {}
    loaded = {"u": tuple(float(a) for a in dataset.u_range()), "v": tuple(float(a) for a in dataset.v_range())}
    du, dv = (float(a) for a in dataset.increments())
    inc = {"u": du, "v": dv}
    for key, name, axis, end in _HEADER_RANGES:
        stated = road.get(key)
        if stated is None:
            continue
        found = loaded[axis][end]
        if abs(float(stated) - found) > 0.01 * inc[axis] + 1e-9 * max(1.0, abs(found)):
            if axis == "u":
                why = (f"the data section ends at u = {found:g} m (truncated or short data?)" if end
                       else f"the data section starts at u = {found:g} m")
            else:
                nls = getattr(header, "long_section_count", None)
                count = f"{nls} long sections" if nls else "the long sections"
                why = (f"{count} at LONG_SECTION_V_INCREMENT = {dv:g} m span v = {loaded['v'][0]:g} .. "
                       f"{loaded['v'][1]:g} m (the increment contradicts V_RIGHT / V_LEFT)")
            raise SpecError(f"$ROAD_CRG: expected the grid the header states, found {name} = {float(stated):g} m "
                            f"but {why}", file=path)


def _printable(text: str) -> str:
    """``text`` on one printable ASCII line: every other character escaped (``\\x12``,
    ``\\u0399``), so raw bytes from a corrupt file cannot garble the terminal."""
    return "".join(c if " " <= c <= "~" else (f"\\x{ord(c):02x}" if ord(c) < 256 else f"\\u{ord(c):04x}")
                   for c in text)


def _reason(exc: BaseException) -> str:
    """The library's reasons on one printable line, without the path pycrg repeats.

    pycrg joins the C loader's messages with ``"; "``, the last being the final reason
    (what made the load fail); an earlier message quoting a corrupt line is shortened so
    that the final reason always shows.
    """
    text = str(exc).strip() or type(exc).__name__
    match = re.fullmatch(r"[^(]*?: '.*?' \((.*)\)", text, flags=re.S)
    parts = [_printable(p.strip()) for p in (match.group(1) if match else text).split("; ") if p.strip()]
    if not parts:
        return type(exc).__name__
    final = parts[-1][:300]
    head = "; ".join(parts[:-1])
    if len(head) > 160:
        head = head[:160] + "..."
    return f"{head}; {final}" if head else final


def _untouched_cells(cp, z: np.ndarray, u: np.ndarray, v: float, ends: tuple[float, float], du: float,
                     dv: float, v_min: float) -> np.ndarray:
    """Re-evaluate NaN heights that come only from cells the wheel line does not drive.

    OpenCRG interpolates bilinearly in the cell it locates, so a point exactly on a grid
    line reads a neighbouring cell with weight 0 and returns NaN if that cell holds a
    hole: a wheel line exactly on a long section beside a NaN column, or a section that
    ends (``u_start`` / ``u_end``) on a cross section just before a hole.  The height
    there is that of the grid line, a finite limit from the driven side: such points are
    evaluated again 1e-7 of an increment inside (v to either side of the long section; u
    inwards at the section's ends), which moves the height by at most 1e-7 of one cell's
    height difference.  A NaN that remains is a hole in a cell the line drives.
    """
    bad = ~np.isfinite(z)
    if not np.any(bad):
        return z
    k = (v - v_min) / dv
    on_long_section = abs(k - round(k)) < 1e-6
    uu = u[bad].copy()
    tol = 1e-9 * max(1.0, abs(ends[0]), abs(ends[1]))
    at_start, at_end = np.abs(uu - ends[0]) <= tol, np.abs(uu - ends[1]) <= tol
    if not (on_long_section or np.any(at_start | at_end)):
        return z
    uu[at_start] = ends[0] + 1e-7 * du
    uu[at_end] = ends[1] - 1e-7 * du
    best = np.full(uu.size, np.nan)
    for vv in ((v, v + 1e-7 * dv, v - 1e-7 * dv) if on_long_section else (v,)):
        trial = cp.uv_to_z_many(uu, np.full_like(uu, vv))
        take = ~np.isfinite(best) & np.isfinite(trial)
        best[take] = trial[take]
    out = z.copy()
    out[np.flatnonzero(bad)] = best
    return out


def _hole_message(dataset, corner: str, v: float, vc: float, u: np.ndarray, z: np.ndarray,
                  ends: tuple[float, float]) -> str:
    """What is missing under one wheel line: the NaN nodes of the (one or two) long
    sections the line runs between, inside the section driven, and their u range; the
    cross sections without a height are counted among those of the section driven."""
    bad = np.flatnonzero(~np.isfinite(z))
    where = f"u = {u[bad[0]]:g} .. {u[bad[-1]]:g} m ({bad.size} of the {u.size} cross sections of the section driven)"
    try:
        grid = dataset.grid()
        gu, gv, gz = np.asarray(grid.u, float), np.asarray(grid.v, float), np.asarray(grid.z, float)
    except Exception:  # noqa: BLE001 - the message falls back on the cross sections
        return f"the surface has no height (NaN) under the {corner} wheel line at v = {v:g} m for {where}"
    j = int(np.clip(np.searchsorted(gv, vc, side="right") - 1, 0, gv.size - 1))
    cols = sorted({j, min(j + 1, gv.size - 1)}) if not np.isclose(gv[j], vc, rtol=0, atol=1e-9) else [j]
    tol = 1e-9 * max(1.0, abs(ends[0]), abs(ends[1]))
    du = float(gu[1] - gu[0]) if gu.size > 1 else 0.0
    rows = np.flatnonzero((gu >= ends[0] - du - tol) & (gu <= ends[1] + du + tol))
    nodes = ~np.isfinite(gz[np.ix_(rows, cols)])
    if not nodes.any():
        return f"the surface has no height (NaN) under the {corner} wheel line at v = {v:g} m for {where}"
    hit = rows[np.flatnonzero(nodes.any(axis=1))]
    sections = " and ".join(f"{gv[c]:g}" for c in cols)
    return (f"the surface has no height (NaN) under the {corner} wheel line at v = {v:g} m: "
            f"{int(nodes.sum())} NaN node(s) of the long section(s) at v = {sections} m beside the line, at "
            f"u = {gu[hit[0]]:g} .. {gu[hit[-1]]:g} m; no height for {where}")


#: length over which one lap of a section is blended into the next (raised cosine), m
LAP_BLEND_LENGTH = 1.0
#: largest height difference between a section's end and its start that the blend closes, m
MAX_LAP_STEP = 0.05


def _laps(u: np.ndarray, heights: dict[str, np.ndarray], repeat: int, file: str):
    """``repeat`` laps of the section ``u`` end to end, each joint blended.

    Where a lap ends at a height other than the next lap's start, the last
    ``min(LAP_BLEND_LENGTH, half the section)`` of the lap gains a raised-cosine ramp
    ``dz (1 - cos(pi s / B)) / 2`` (s from 0 to B), so the surface meets the next start
    with no step and no kink at either end of the ramp; the ramp is sampled every B/32.
    A joint higher than :data:`MAX_LAP_STEP` on any wheel line is refused: no blend
    over a metre makes a road of it (a sloped reference line, a section cut mid-feature).
    """
    u0, u1 = float(u[0]), float(u[-1])
    span = u1 - u0
    blend = min(LAP_BLEND_LENGTH, span / 2.0)
    for corner, z in heights.items():
        step = float(z[0] - z[-1])
        if abs(step) > MAX_LAP_STEP:
            raise SpecError(f"{repeat} laps: the section ends {abs(step) * 1e3:.1f} mm {'below' if step > 0 else 'above'} "
                            f"its start on the {corner} wheel line (u = {u1:g} against {u0:g} m); laps are blended over "
                            f"{blend:g} m only up to {MAX_LAP_STEP * 1e3:g} mm: choose u_start / u_end where the "
                            f"surface has the same height", file=file)
    ramp_x = np.linspace(u1 - blend, u1, 33)
    lap_x = np.union1d(u, ramp_x)
    s = np.clip(lap_x - (u1 - blend), 0.0, None)
    weight = np.where(lap_x > u1 - blend, 0.5 * (1.0 - np.cos(np.pi * s / blend)), 0.0)
    x = np.concatenate([lap_x[:-1] + k * span for k in range(repeat - 1)] + [u + (repeat - 1) * span])
    out = {}
    for corner, z in heights.items():
        lap = np.interp(lap_x, u, z) + (z[0] - z[-1]) * weight  # ends at z[0]: the next lap's start
        out[corner] = np.concatenate([lap[:-1]] * (repeat - 1) + [z])
    return x, out


def surface_info(path: str | os.PathLike) -> SurfaceInfo:
    """u and v ranges of an OpenCRG file (after its modifiers).

    Parameters
    ----------
    path : str or path-like
        The ``.crg`` file.

    Returns
    -------
    SurfaceInfo

    Raises
    ------
    SpecError
        The file is missing or OpenCRG cannot read it (``file`` = the path).
    """
    path = os.fspath(path)
    dataset, header = _open(path)
    try:
        u0, u1 = dataset.u_range()
        v0, v1 = dataset.v_range()
        du, _ = dataset.increments()
        return SurfaceInfo(float(u0), float(u1), float(v0), float(v1), float(du), str(header.data_format))
    finally:
        dataset.close()


def _finite(name: str, value, unit: str = "m") -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise SpecError(f"expected a finite number ({unit}), got {value!r}", key=name)
    return float(value)


@dataclass(frozen=True)
class CrgRoad:
    """A vehicle's run over an OpenCRG surface.

    Parameters
    ----------
    file : str or path-like
        The ``.crg`` file.
    v_offset : float, default 0
        Lateral position of the vehicle's centre line on the surface, m (v, positive
        to the left of the reference line; -100 .. 100).
    u_start, u_end : float, optional
        Section driven, m along the reference line (-1e6 .. 1e6); default the file's
        first and last cross section.  The front axle stands at ``u_start`` at t = 0.
    repeat : int, default 1
        Number of times the section is driven end to end (1 .. :data:`MAX_REPEAT`).

    Raises
    ------
    SpecError
        (``key`` = the parameter) a value its declaration in
        :data:`rh_exudyn.files.roads.ROAD_TYPES` refuses (the scenario file's rule and
        message), an empty path, or ``u_end <= u_start``.
    """

    file: str
    v_offset: float = 0.0
    u_start: float | None = None
    u_end: float | None = None
    repeat: int = 1

    def __post_init__(self):
        values = check_road_arguments("opencrg", {f.name: getattr(self, f.name) for f in fields(self)})
        for name, value in values.items():
            object.__setattr__(self, name, value)
        if not self.file:
            raise SpecError(f"expected the path of a .crg file, got {self.file!r}", key="file")
        if self.u_start is not None and self.u_end is not None and not self.u_end > self.u_start:
            raise SpecError(f"expected u_end > u_start ({self.u_start:g} m), got {self.u_end:g} m", key="u_end")

    def section(self, info: SurfaceInfo | None = None) -> tuple[float, float]:
        """The driven section ``(u_start, u_end)``, m, checked against the file's u range.

        Raises
        ------
        SpecError
            The section is not inside the file's u range (``file`` = the file).
        """
        info = surface_info(self.file) if info is None else info
        u0 = info.u_min if self.u_start is None else self.u_start
        u1 = info.u_max if self.u_end is None else self.u_end
        tol = 1e-9 * max(1.0, abs(info.u_min), abs(info.u_max))
        for name, value in (("u_start", u0), ("u_end", u1)):
            if not info.u_min - tol <= value <= info.u_max + tol:
                raise SpecError(f"{name} = {value:g} m is outside the surface's u range "
                                f"[{info.u_min:g}, {info.u_max:g}] m", file=self.file)
        if not u1 > u0:
            raise SpecError(f"u_end ({u1:g} m) must be beyond u_start ({u0:g} m)", file=self.file)
        return u0, u1

    def length(self, info: SurfaceInfo | None = None) -> float:
        """Distance driven over the surface, ``repeat * (u_end - u_start)``, m."""
        u0, u1 = self.section(info)
        return self.repeat * (u1 - u0)

    def wheel_lines(self, front_track: float, rear_track: float) -> dict[str, float]:
        """v of each wheel's line, m: ``{"FL": v_offset + front_track / 2, "FR": ...}``."""
        return {"FL": self.v_offset + front_track / 2.0, "FR": self.v_offset - front_track / 2.0,
                "RL": self.v_offset + rear_track / 2.0, "RR": self.v_offset - rear_track / 2.0}

    def wheel_profiles(self, front_track: float, rear_track: float) -> tuple[RoadProfile, RoadProfile]:
        """The surface under the front and the rear wheels as two two-track profiles.

        Parameters
        ----------
        front_track, rear_track : float
            Track of each axle, m (> 0): the left wheel runs at ``v_offset + track/2``,
            the right one at ``v_offset - track/2``.

        Returns
        -------
        front, rear : RoadProfile
            ``x`` is u (m): the cross sections of the file inside ``[u_start, u_end]``
            plus both ends, then the same u shifted by one section length per further
            lap (``repeat``); ``z_left`` / ``z_right`` are OpenCRG's heights on the left
            and right wheel lines of that axle.  OpenCRG interpolates bilinearly, so a
            fixed-v line is linear in u between cross sections and the profile's
            linear interpolation reproduces the surface exactly.  Where a lap meets the
            next, the last ``min(LAP_BLEND_LENGTH, half the section)`` of the lap is
            blended into the next lap's first height by a raised cosine (sampled every
            1/32 of it); a joint higher than :data:`MAX_LAP_STEP` is refused.

        Raises
        ------
        SpecError
            (``file`` = the .crg file) the file cannot be read, the section is outside
            the u range, a wheel line lies outside the surface's v range, or the surface
            has a hole (NaN) under a wheel line, or with laps the section's ends differ
            by more than :data:`MAX_LAP_STEP` on a wheel line.
        """
        for name, value in (("front_track", front_track), ("rear_track", rear_track)):
            if not (_finite(name, value) > 0):
                raise SpecError(f"expected a track > 0 m, got {value!r}", key=name)
        dataset, header = _open(self.file)
        try:
            u_min, u_max = dataset.u_range()
            v_min, v_max = dataset.v_range()
            du, _ = dataset.increments()
            info = SurfaceInfo(float(u_min), float(u_max), float(v_min), float(v_max), float(du),
                               str(header.data_format))
            u0, u1 = self.section(info)
            lines = self.wheel_lines(front_track, rear_track)
            tol = 1e-9 * max(1.0, abs(v_min), abs(v_max))
            for corner, v in lines.items():
                if not v_min - tol <= v <= v_max + tol:
                    raise SpecError(
                        f"the {corner} wheel line at v = {v:g} m (v_offset {self.v_offset:g} m +- track/2) is "
                        f"outside the surface's v range [{v_min:g}, {v_max:g}] m", file=self.file)
            # cross sections at u_min + k du (the grid's own definition, without copying the grid)
            u_grid = u_min + du * np.arange(int(round((u_max - u_min) / du)) + 1)
            inner = u_grid[(u_grid > u0 + 1e-9 * max(1.0, abs(u0))) & (u_grid < u1 - 1e-9 * max(1.0, abs(u1)))]
            u = np.concatenate([[u0], inner, [u1]])
            cp = dataset.create_contact_point()
            _, dv = dataset.increments()
            heights = {}
            for corner, v in lines.items():
                vc = min(max(v, v_min), v_max)
                z = cp.uv_to_z_many(u, np.full_like(u, vc))
                z = _untouched_cells(cp, z, u, vc, (u0, u1), float(du), float(dv), float(v_min))
                if not np.all(np.isfinite(z)):
                    raise SpecError(_hole_message(dataset, corner, v, vc, u, z, (u0, u1)), file=self.file)
                heights[corner] = z
        finally:
            dataset.close()
        x = u
        if self.repeat > 1:
            x, heights = _laps(u, heights, self.repeat, self.file)
        meta_blend = dict(lap_blend_length=min(LAP_BLEND_LENGTH, (u1 - u0) / 2.0)) if self.repeat > 1 else {}
        name = os.path.basename(self.file)
        meta = dict(kind="opencrg", file=self.file, v_offset=self.v_offset, u_start=u0, u_end=u1,
                    repeat=self.repeat, lines=lines, data_format=info.data_format, **meta_blend)
        front = RoadProfile(x=x, z_left=heights["FL"], z_right=heights["FR"], name=name, meta=meta)
        rear = RoadProfile(x=x, z_left=heights["RL"], z_right=heights["RR"], name=name, meta=meta)
        return front, rear
