"""Proving-ground road profiles, the tyre enveloping filter and the wheel inputs.

This module owns everything between "which road" and "road height under each contact
patch as a function of time":

* :class:`RoadProfile` - a two-track road ``x, z_left, z_right`` (m), read-only;
* seeded generators for the ride events of METHOD section 2 - :func:`belgian_blocks`,
  :func:`cats_eyes`, :func:`potholes`, :func:`cross_ditch` - plus ISO 8608 random roads
  (:func:`iso8608`) and measured profiles (:func:`from_csv`);
* the registry :data:`GENERATORS`: each road type declared in
  :mod:`rh_exudyn.files.roads` (parameter names, dimensions, defaults) with its
  generator function, and :func:`generate`;
* the tyre enveloping filter :func:`envelop` / :func:`envelop_profile` (moving average,
  or the two-cam "tandem" basic-function model of Schmeitz and Pacejka);
* :func:`corner_inputs` - road height and its time derivative at the four contact
  patches (FL, FR, RL, RR) for a vehicle at constant speed (and
  :func:`corner_input_function`, the same as a callable of time for solver user
  functions).

Every generator's keyword arguments are its road type's parameters, declared once in
:data:`rh_exudyn.files.roads.ROAD_TYPES`: they are checked and converted by those
declarations (:func:`~rh_exudyn.files.roads.check_road_arguments`, the rule and the
message of the scenario file's key; a plain number is SI) and the road's size by
:func:`~rh_exudyn.files.roads.check_road_size`; a generator itself checks only the
relations between its arguments (``chamfer < block_length``, ``n_min < n_max``, ...).
The ranges in the docstrings below are those declarations.

Conventions: SI only (m, s, m/s); x is the distance along the road (forward), z is up.
Every generated road starts at x = 0 with a flat lead-in at z = 0 and ends with a flat
run-out; beyond both ends a road is flat at the end rows' heights.  Randomness comes
only from ``numpy.random.default_rng(seed)``: the same parameters and seed give the
same arrays bit for bit.  No YAML, no Exudyn, no global state.
"""

from __future__ import annotations

import csv
import functools
import inspect
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from rh_exudyn.errors import SpecError
from rh_exudyn.files.inputfile import read_text
from rh_exudyn.files.roads import DEFAULT_DX, REQUIRED, ROAD_TYPES, ParamSpec, check_road_arguments, check_road_size
from rh_exudyn.sim.crg import CrgRoad
from rh_exudyn.sim.enveloping import ENVELOPING_METHODS, envelop, envelop_profile
from rh_exudyn.sim.profile import RoadProfile, RoadSource
from rh_exudyn.sim.wheel_inputs import (CORNERS, POINT_CONTACT_MISS, SECTION_RUN_OUT_TIME, CornerInputs, RoadWarning,
                                        check_section_covers_run,
                                        corner_input_function, corner_inputs, point_contact_warnings)

__all__ = [
    "RoadProfile", "belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch", "iso8608",
    "from_csv", "opencrg", "envelop", "envelop_profile", "corner_inputs", "corner_input_function",
    "CornerInputs", "generate", "GENERATORS",
    "RoadGenerator", "ParamSpec", "REQUIRED", "ISO8608_GD_N0", "ISO8608_N0",
    "DEFAULT_DX", "ENVELOPING_METHODS", "CORNERS", "RoadSource", "RoadWarning", "check_section_covers_run",
    "point_contact_warnings",
]

#: ISO 8608 reference spatial frequency n0, cycles/m.
ISO8608_N0 = 0.1

#: ISO 8608 (Table 1 / Annex) displacement PSD Gd(n0) at n0 = 0.1 cycles/m, geometric
#: mean of each class, m^3 (= m^2 per cycle/m).  Each class is 4x the previous one.
ISO8608_GD_N0: dict[str, float] = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}


# --------------------------------------------------------------------------------------
# sampling helpers
# --------------------------------------------------------------------------------------

def _sample(breaks, dx: float) -> np.ndarray:
    """Points covering ``breaks`` (sorted) with every break included exactly and no
    spacing larger than ``dx``: each interval is divided into equal sub-steps."""
    b = np.asarray(breaks, dtype=float)
    b = np.unique(b)
    keep = np.concatenate([[True], np.diff(b) > 1e-12 * max(1.0, abs(b[-1]))])
    b = b[keep]
    d = np.diff(b)
    n = np.maximum(1, np.ceil(d / dx - 1e-9).astype(np.int64))
    seg = np.repeat(np.arange(d.size), n)
    k = np.arange(seg.size) - np.repeat(np.cumsum(n) - n, n)
    return np.append(b[seg] + d[seg] * k / n[seg], b[-1])


def _features(x: np.ndarray, starts: np.ndarray, length: float, shape: Callable) -> np.ndarray:
    """Height of non-overlapping features of extent ``length`` starting at ``starts``
    (sorted).  ``shape(u, v)`` gives the height from the distances ``u = x - start`` and
    ``v = end - x`` (``end = start + length``, the same float as the sampling break),
    so that shapes vanishing at both ends are exactly zero at the end samples."""
    z = np.zeros_like(x)
    if len(starts) == 0:
        return z
    k = np.searchsorted(starts, x, side="right") - 1
    kc = np.clip(k, 0, None)
    u = x - starts[kc]
    v = (starts[kc] + length) - x
    inside = (k >= 0) & (v >= 0.0)
    z[inside] = shape(np.maximum(u[inside], 0.0), np.maximum(v[inside], 0.0))
    return z


def _profile(x, zl, zr, name: str, meta: dict) -> RoadProfile:
    return RoadProfile(x=x, z_left=zl, z_right=zr, name=name, meta=meta)


def _declared(type_name: str):
    """Decorate the generator of road type ``type_name``: its arguments (defaults
    included) are checked and converted by their declarations in
    :data:`~rh_exudyn.files.roads.ROAD_TYPES` (:func:`~rh_exudyn.files.roads.check_road_arguments`,
    the scenario file's rule and message) and the road's size by
    :func:`~rh_exudyn.files.roads.check_road_size` before the generator runs; the
    generator checks only the relations between its arguments."""
    def decorate(func):
        signature = inspect.signature(func)

        @functools.wraps(func)
        def checked(*args, **kwargs):
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            values = check_road_arguments(type_name, bound.arguments)
            check_road_size(values)
            return func(**values)
        return checked
    return decorate


def _relation(ok: bool, key: str, expected: str, value: float, unit: str = "m") -> None:
    """Raise :class:`SpecError` (``key``) ``expected <expected>, got <value> <unit>`` unless ``ok``."""
    if not ok:
        raise SpecError(f"expected {expected}, got {value!r}{(' ' + unit) if unit else ''}", key=key)


# --------------------------------------------------------------------------------------
# generators
# --------------------------------------------------------------------------------------

@_declared("belgian_blocks")
def belgian_blocks(*, length: float, seed: int, block_length: float = 0.15,
                   height_sigma: float = 0.005, chamfer: float = 0.005, correlated: bool = False,
                   lead_in: float = 2.0, run_out: float = 2.0, dx: float = DEFAULT_DX) -> RoadProfile:
    """Belgian pave: a row of blocks of random height on each track (harshness event).

    Parameters
    ----------
    length : float
        Length of the paved section, m (> 0, <= 5000).  Rounded down to whole blocks (at least
        one block).
    seed : int
        Seed of ``numpy.random.default_rng`` (>= 0).
    block_length : float, default 0.15
        Length of one block along the road, m (> 0, <= 10).
    height_sigma : float, default 0.005
        Standard deviation of the block heights, m (0 .. 0.2).  Heights are drawn from
        N(0, height_sigma^2), one per block and track.
    chamfer : float, default 0.005
        Length of the linear ramp centred on every block edge, m (0 < chamfer <
        block_length, <= 5).  Edges are thus near-steps; the tyre enveloping filter smooths
        them.
    correlated : bool, default False
        False: left and right tracks have independent block heights.  True: identical
        tracks (the left track is the same as with ``correlated=False``).
    lead_in, run_out : float, default 2.0
        Flat road at z = 0 before the first edge ramp begins and after the last one
        ends, m (0 .. 1000).  The first block edge is at ``lead_in + chamfer / 2``.
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).  Block corners are exact samples.

    Returns
    -------
    RoadProfile
        ``x`` from 0 to ``lead_in + n_blocks * block_length + run_out``.
    """
    _relation(chamfer < block_length, "chamfer", f"a value < block_length ({block_length:g} m)", chamfer)
    n = max(1, int(math.floor(length / block_length + 1e-9)))
    rng = np.random.default_rng(seed)
    h_left = rng.normal(0.0, 1.0, n) * height_sigma
    h_right = h_left.copy() if correlated else rng.normal(0.0, 1.0, n) * height_sigma

    half = 0.5 * chamfer
    edges = lead_in + half + block_length * np.arange(n + 1)   # n+1 edges bound n blocks
    end = edges[-1] + half + run_out
    # each edge is a ramp [edge - c/2, edge + c/2] from the level before to the level after
    xb = np.concatenate([[0.0], np.column_stack([edges - half, edges + half]).ravel(), [end]])
    zb_parts = []
    for h in (h_left, h_right):
        levels = np.concatenate([[0.0], h, [0.0]])
        zb_parts.append(np.concatenate([[0.0], np.column_stack([levels[:-1], levels[1:]]).ravel(), [0.0]]))
    if run_out == 0.0:                               # last ramp end is the road's end
        xb, zb_parts = xb[:-1], [zb[:-1] for zb in zb_parts]
    if lead_in == 0.0:
        xb, zb_parts = xb[1:], [zb[1:] for zb in zb_parts]
    x = _sample(xb, dx)
    zl = np.interp(x, xb, zb_parts[0])
    zr = np.interp(x, xb, zb_parts[1])
    meta = dict(kind="belgian_blocks", seed=seed, n_blocks=n, block_length=block_length,
                height_sigma=height_sigma, chamfer=chamfer, correlated=correlated,
                block_start=float(edges[0]), block_edges=edges, block_heights_left=h_left, block_heights_right=h_right)
    return _profile(x, zl, zr, "belgian_blocks", meta)


@_declared("cats_eyes")
def cats_eyes(*, length: float, height: float = 0.05, stud_length: float = 0.15,
              spacing: float = 5.0, side: str = "left", lead_in: float = 2.0, run_out: float = 2.0,
              dx: float = DEFAULT_DX) -> RoadProfile:
    """Cats' eyes (road studs) on one track, smooth road on the other (absorption event).

    Each stud is a half-cosine dome ``z = height * cos(pi * u / stud_length)`` for
    ``|u| <= stud_length / 2`` about its centre (zero height, finite slope at its
    edges, peak exactly ``height`` at the centre).

    Parameters
    ----------
    length : float
        Length of the studded section, m (stud_length .. 5000).  The first stud starts at
        ``lead_in``; further studs follow every ``spacing`` while they fit.
    height : float, default 0.05
        Stud height, m (0 .. 0.3).
    stud_length : float, default 0.15
        Stud length along the road, m (> 0, <= 5).
    spacing : float, default 5.0
        Centre-to-centre distance of consecutive studs, m (> stud_length, <= 1000).
    side : {"left", "right"}, default "left"
        Track carrying the studs.
    lead_in, run_out : float, default 2.0
        Flat road before the first stud's start and after the section, m (0 .. 1000).
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).  Stud edges and peaks are exact samples.

    Returns
    -------
    RoadProfile
    """
    _relation(length >= stud_length, "length", f"a value >= stud_length ({stud_length:g} m)", length)
    _relation(spacing > stud_length, "spacing", f"a value > stud_length ({stud_length:g} m)", spacing)
    n = int(math.floor((length - stud_length) / spacing + 1e-9)) + 1
    starts = lead_in + spacing * np.arange(n)
    end = lead_in + length + run_out
    breaks = np.concatenate([[0.0, lead_in, end], starts, starts + 0.5 * stud_length, starts + stud_length])
    x = _sample(breaks, dx)
    studs = _features(x, starts, stud_length,
                      lambda u, v: height * np.sin(np.pi * np.minimum(u, v) / stud_length))
    flat = np.zeros_like(x)
    zl, zr = (studs, flat) if side == "left" else (flat, studs)
    meta = dict(kind="cats_eyes", n_studs=n, stud_starts=starts, height=height,
                stud_length=stud_length, spacing=spacing, side=side)
    return _profile(x, zl, zr, "cats_eyes", meta)


@_declared("single_sided_waves")
def single_sided_waves(*, wavelength: float = 8.0, height: float = 0.04, waves: int = 4, side: str = "left",
                       lead_in: float = 2.0, run_out: float = 2.0, dx: float = DEFAULT_DX) -> RoadProfile:
    """Consecutive 1-cos waves on one track, the other track flat (head-toss event).

    ``z = height / 2 * (1 - cos(2 pi u / wavelength))`` for ``u = x - lead_in`` in
    ``[0, waves * wavelength]`` on ``side``; zero elsewhere and on the other track.  Driven
    at ``V``, the waves twist the body at ``V / wavelength`` (1.74 Hz for 8 m at 50 km/h,
    near a car's roll frequency): the low-frequency single-sided input of a proving
    ground's head-toss road, where an anti-roll bar's stiffness reaches the occupant.

    Parameters
    ----------
    wavelength : float, default 8.0
        Length of one wave, m (> 0, <= 100).
    height : float, default 0.04
        Crest height, m (0 .. 0.3).
    waves : int, default 4
        Number of waves (1 .. 100).
    side : {"left", "right"}, default "left"
        Track carrying the waves.
    lead_in, run_out : float, default 2.0
        Flat road before the first wave and after the last, m (0 .. 1000).
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).  Wave starts and crests are exact samples.

    Returns
    -------
    RoadProfile
    """
    starts = lead_in + wavelength * np.arange(int(waves))
    end = lead_in + wavelength * int(waves) + run_out
    x = _sample(np.concatenate([[0.0, end], starts, starts + 0.5 * wavelength, [starts[-1] + wavelength]]), dx)
    wave = _features(x, starts, wavelength,
                     lambda u, v: 0.5 * height * (1.0 - np.cos(2.0 * np.pi * np.minimum(u, v) / wavelength)))
    flat = np.zeros_like(x)
    zl, zr = (wave, flat) if side == "left" else (flat, wave)
    meta = dict(kind="single_sided_waves", wavelength=wavelength, height=height, waves=int(waves), side=side,
                start=lead_in)
    return _profile(x, zl, zr, "single_sided_waves", meta)


@_declared("potholes")
def potholes(*, length: float, seed: int, depth: float = 0.06, pothole_length: float = 0.5,
             edge_length: float = 0.05, mean_spacing: float = 6.0, spacing_jitter: float = 0.5,
             tracks: str = "both", lead_in: float = 2.0, run_out: float = 2.0,
             dx: float = DEFAULT_DX) -> RoadProfile:
    """A series of potholes with rounded edges at irregular spacing (jounce-bumper event).

    One pothole, over local coordinate ``u`` in [0, pothole_length]: a half-cosine
    edge from 0 down to ``-depth`` over ``edge_length``, a flat bottom at ``-depth``,
    and the mirrored edge back up.

    Parameters
    ----------
    length : float
        Length of the section holding potholes, m (pothole_length .. 5000).
    seed : int
        Seed of ``numpy.random.default_rng`` (>= 0).
    depth : float, default 0.06
        Pothole depth, m (0 .. 0.5).
    pothole_length : float, default 0.5
        Length of a pothole at road level, edges included, m (> 0, <= 10).
    edge_length : float, default 0.05
        Length of each rounded edge, m (0 < edge_length <= pothole_length / 2).
    mean_spacing : float, default 6.0
        Mean start-to-start distance of consecutive potholes on a track, m (> 0, <= 1000).
    spacing_jitter : float, default 0.5
        Each distance is ``mean_spacing * (1 + spacing_jitter * U(-1, 1))``,
        dimensionless, in [0, 1); ``mean_spacing * (1 - spacing_jitter)`` must exceed
        ``pothole_length`` so potholes never overlap.
    tracks : {"both", "independent", "left", "right"}, default "both"
        "both": the same potholes on both tracks (both wheels of an axle drop together);
        "independent": each track has its own seeded sequence (the right one starting at
        a random offset in [0, mean_spacing)); "left"/"right": one track only.
    lead_in, run_out : float, default 2.0
        Flat road before the first pothole and after the section, m (0 .. 1000).
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).  Edge ends are exact samples.

    Returns
    -------
    RoadProfile
    """
    _relation(length >= pothole_length, "length", f"a value >= pothole_length ({pothole_length:g} m)", length)
    _relation(edge_length <= 0.5 * pothole_length, "edge_length",
              f"a value <= pothole_length / 2 ({0.5 * pothole_length:g} m)", edge_length)
    if mean_spacing * (1.0 - spacing_jitter) <= pothole_length:
        raise SpecError(f"expected mean_spacing * (1 - spacing_jitter) > pothole_length ({pothole_length:g} m) "
                        f"so potholes do not overlap, got {mean_spacing:g} * (1 - {spacing_jitter:g}) = "
                        f"{mean_spacing * (1.0 - spacing_jitter):g} m", key="mean_spacing")

    rng = np.random.default_rng(seed)
    last_start = lead_in + length - pothole_length

    def sequence(first: float) -> np.ndarray:
        starts = []
        s = first
        while s <= last_start + 1e-12:
            starts.append(s)
            s += mean_spacing * (1.0 + spacing_jitter * rng.uniform(-1.0, 1.0))
        return np.array(starts)

    left = sequence(lead_in)
    if tracks == "independent":
        right = sequence(lead_in + rng.uniform(0.0, mean_spacing))
    else:
        right = left
    e, lp = edge_length, pothole_length

    def shape(u, v):
        w = np.minimum(np.minimum(u, v), e)       # distance from the nearer rim, capped
        return -0.5 * depth * (1.0 - np.cos(np.pi * w / e))

    end = lead_in + length + run_out
    all_starts = np.concatenate([left, right])
    breaks = np.concatenate([[0.0, lead_in, end], all_starts, all_starts + e,
                             all_starts + lp - e, all_starts + lp])
    x = _sample(breaks, dx)
    zl = _features(x, left, lp, shape) if tracks in ("both", "independent", "left") else np.zeros_like(x)
    zr = _features(x, right, lp, shape) if tracks in ("both", "independent", "right") else np.zeros_like(x)
    meta = dict(kind="potholes", seed=seed, starts_left=left if tracks != "right" else np.array([]),
                starts_right=right if tracks != "left" else np.array([]), depth=depth,
                pothole_length=lp, edge_length=e, tracks=tracks)
    return _profile(x, zl, zr, "potholes", meta)


@_declared("cross_ditch")
def cross_ditch(*, depth: float = 0.08, ditch_length: float = 2.5, lead_in: float = 2.0,
                run_out: float = 35.0, dx: float = DEFAULT_DX) -> RoadProfile:
    """A 1-cos dip across both tracks, then a long flat road (ride-balance event).

    ``z = -depth / 2 * (1 - cos(2 pi u / ditch_length))`` for ``u = x - lead_in`` in
    [0, ditch_length]; the same on both tracks.

    Parameters
    ----------
    depth : float, default 0.08
        Depth at the ditch centre, m (0 .. 0.5).
    ditch_length : float, default 2.5
        Length of the dip, m (> 0, <= 100).
    lead_in : float, default 2.0
        Flat road before the dip, m (0 .. 1000).
    run_out : float, default 35.0
        Flat road after the dip, m (0 .. 1000); 35 m is 3.15 s at 40 km/h for the front axle
        (the road is flat beyond its end anyway, so longer simulations are fine).
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).  Ditch start, centre and end are
        exact samples.

    Returns
    -------
    RoadProfile
    """
    s = lead_in
    end = s + ditch_length + run_out
    x = _sample([0.0, s, s + 0.5 * ditch_length, s + ditch_length, end], dx)
    z = _features(x, np.array([s]), ditch_length,
                  lambda u, v: -0.5 * depth * (1.0 - np.cos(2.0 * np.pi * np.minimum(u, v) / ditch_length)))
    meta = dict(kind="cross_ditch", depth=depth, ditch_length=ditch_length, start=s)
    return _profile(x, z, z.copy(), "cross_ditch", meta)


@_declared("iso8608")
def iso8608(*, road_class: str, length: float, seed: int, correlated: bool = False,
            waviness: float = 2.0, n_min: float = 0.011, n_max: float = 2.83,
            lead_in: float = 2.0, run_out: float = 2.0, dx: float = DEFAULT_DX) -> RoadProfile:
    """ISO 8608 random road of class A..H (sum of harmonics evaluated by inverse FFT).

    The displacement PSD is ``Gd(n) = Gd(n0) * (n / n0) ** -waviness`` with
    ``n0 = 0.1`` cycles/m and ``Gd(n0)`` the class's geometric mean
    (:data:`ISO8608_GD_N0`).  The rough section of ``length`` is sampled at
    ``M + 1`` equally spaced points (spacing ``h = length / M <= dx``) and built as

    ``z(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k (x - lead_in) + phi_k)``

    over the harmonics ``n_k = k dn``, ``dn = 1 / length``, inside
    ``[n_min, n_max]``, with phases ``phi_k ~ U(0, 2 pi)`` from the seed.  The sum is
    evaluated exactly by ``numpy.fft.irfft``.  Each track is then shifted by a constant
    so it starts at z = 0 (continuous with the flat lead-in); the run-out continues
    flat at the section's last height (equal to the first, the sum being periodic over
    ``length``).  A constant shift changes no PSD value above n = 0.

    Parameters
    ----------
    road_class : {"A", "B", "C", "D", "E", "F", "G", "H"}
        ISO 8608 class.
    length : float
        Length of the rough section, m (> 0, <= 5000).  Harmonics below ``1 / length`` cannot be
        represented: use ``length >= 1 / n_min`` (91 m) for the full band.
    seed : int
        Seed of ``numpy.random.default_rng`` (>= 0).
    correlated : bool, default False
        False: independent phases on the two tracks (left drawn first).  True: both
        tracks identical to the left track.
    waviness : float, default 2.0
        PSD exponent w (dimensionless, 0.5 .. 4).
    n_min, n_max : float, default 0.011 and 2.83
        Spatial-frequency band, cycles/m (ISO 8608's band for class tables);
        ``0 < n_min < n_max < 1 / (2 h)``, ``n_min <= 100``, ``n_max <= 5000``.
    lead_in, run_out : float, default 2.0
        Flat road before and after the rough section, m (0 .. 1000).
    dx : float, default 0.005
        Largest sample spacing, m (1e-4 .. 0.05).

    Returns
    -------
    RoadProfile
        Uniformly sampled inside the rough section.
    """
    _relation(n_max > n_min, "n_max", f"a value > n_min ({n_min:g} cycles/m)", n_max, "cycles/m")
    m = max(2, int(math.ceil(length / dx - 1e-9)))
    if m % 2:
        m += 1                                    # even FFT length
    h = length / m
    _relation(n_max < 0.5 / h, "n_max", f"a value < the Nyquist frequency 1/(2 dx) = {0.5 / h:g} cycles/m",
              n_max, "cycles/m")
    dn = 1.0 / length
    k = np.arange(int(math.ceil(n_min / dn - 1e-9)), int(math.floor(n_max / dn + 1e-9)) + 1)
    k = k[(k >= 1) & (k < m // 2)]
    if k.size == 0:  # a flat "random" road would pass for a smooth one
        raise SpecError(f"expected a section long enough to hold a harmonic of the band [{n_min:g}, {n_max:g}] "
                        f"cycles/m (harmonics at multiples of 1/length; length >= {1.0 / n_max:g} m), got "
                        f"{length:g} m: the road would be flat", key="length")
    n_k = k * dn
    gd = ISO8608_GD_N0[road_class] * (n_k / ISO8608_N0) ** (-waviness)
    amp = np.sqrt(2.0 * gd * dn)

    rng = np.random.default_rng(seed)
    phi_left = rng.uniform(0.0, 2.0 * np.pi, k.size)
    phi_right = phi_left if correlated else rng.uniform(0.0, 2.0 * np.pi, k.size)

    def track(phi):
        spec = np.zeros(m // 2 + 1, dtype=complex)
        spec[k] = 0.5 * m * amp * np.exp(1j * phi)
        z = np.fft.irfft(spec, n=m)
        z = np.append(z, z[0])                     # periodic: closes at x = lead_in + length
        return z - z[0]

    z_rough_l = track(phi_left)
    z_rough_r = z_rough_l.copy() if correlated else track(phi_right)
    x_rough = lead_in + h * np.arange(m + 1)
    x_rough[-1] = lead_in + length
    pre = _sample([0.0, lead_in], dx)[:-1] if lead_in > 0 else np.array([])
    post = _sample([lead_in + length, lead_in + length + run_out], dx)[1:] if run_out > 0 else np.array([])
    x = np.concatenate([pre, x_rough, post])
    zl = np.concatenate([np.zeros(pre.size), z_rough_l, np.full(post.size, z_rough_l[-1])])
    zr = np.concatenate([np.zeros(pre.size), z_rough_r, np.full(post.size, z_rough_r[-1])])
    meta = dict(kind="iso8608", road_class=road_class, gd_n0=ISO8608_GD_N0[road_class], seed=seed,
                correlated=correlated, waviness=waviness, n_min=n_min, n_max=n_max,
                n_harmonics=int(k.size), dn=dn, rough_start=lead_in, rough_end=lead_in + length,
                sample_spacing=h)
    return _profile(x, zl, zr, f"iso8608_{road_class}", meta)


_CSV_COLUMNS = ("x", "z_left", "z_right")


@_declared("csv")
def from_csv(path) -> RoadProfile:
    """Read a measured two-track profile from CSV.

    Format: an optional block of comment lines starting with ``#``, then a header row
    naming exactly the columns ``x, z_left, z_right`` (any order, spaces around names
    and after commas allowed), then one row per sample, all in metres.  Blank lines and
    ``#`` lines are skipped.  Unknown columns are an error (a typo such as ``z_lft``
    must not be read as a missing track).  ``x`` must be strictly increasing.

    Parameters
    ----------
    path : str or path-like
        The CSV file (relative paths are relative to the working directory; the
        scenario loader resolves them against the scenario file).

    Returns
    -------
    RoadProfile
        Named after the file's stem; ``meta["file"]`` holds the path.

    Raises
    ------
    SpecError
        With ``file=path`` and ``key`` = the column name (missing/unknown column) or
        ``"row N"`` (N = line number in the file, 1-based) for a non-numeric,
        non-finite or out-of-order value; ``key="x"`` for fewer than 2 rows.
    """
    fname = str(path)
    p = Path(path)
    if not os.path.exists(fname):
        raise SpecError(f"road profile CSV not found (expected a file with columns "
                        f"{', '.join(_CSV_COLUMNS)})", file=fname)
    try:  # a regular file of bounded size (never a device or a FIFO), read whole
        text = read_text(fname, "csv", what="road profile CSV")
    except UnicodeDecodeError as exc:
        raise SpecError(f"cannot read road profile CSV: not UTF-8 text ({exc.reason} at byte {exc.start})",
                        file=fname) from None
    lines = list(enumerate(io.StringIO(text, newline=""), start=1))

    rows = [(ln, text) for ln, text in lines if text.strip() and not text.lstrip().startswith("#")]
    if not rows:
        raise SpecError(f"expected a header row {', '.join(_CSV_COLUMNS)}, found no data", file=fname)
    header_line, header_text = rows[0]
    header = [h.strip() for h in next(csv.reader([header_text], skipinitialspace=True))]
    for col in _CSV_COLUMNS:
        if col not in header:
            raise SpecError(f"missing column {col!r}; expected header {', '.join(_CSV_COLUMNS)}, "
                            f"found {', '.join(repr(h) for h in header)}", file=fname, key=col)
    for col in header:
        if col not in _CSV_COLUMNS:
            raise SpecError(f"unknown column {col!r}; expected exactly {', '.join(_CSV_COLUMNS)}",
                            file=fname, key=col)
    if len(set(header)) != len(header):
        raise SpecError(f"duplicate column in header {header}", file=fname, key=f"row {header_line}")
    idx = {col: header.index(col) for col in _CSV_COLUMNS}

    data = np.empty((len(rows) - 1, 3))
    for r, (ln, text) in enumerate(rows[1:]):
        cells = [c.strip() for c in next(csv.reader([text], skipinitialspace=True))]
        if len(cells) != len(header):
            raise SpecError(f"expected {len(header)} cells, found {len(cells)}: {text.strip()!r}",
                            file=fname, key=f"row {ln}")
        for j, col in enumerate(_CSV_COLUMNS):
            cell = cells[idx[col]]
            try:
                v = float(cell)
            except ValueError:
                raise SpecError(f"column {col!r}: expected a number (m), found {cell!r}",
                                file=fname, key=f"row {ln}") from None
            if not math.isfinite(v):
                raise SpecError(f"column {col!r}: expected a finite number (m), found {cell!r}",
                                file=fname, key=f"row {ln}")
            data[r, j] = v
        if r > 0 and data[r, 0] <= data[r - 1, 0]:
            raise SpecError(f"x must be strictly increasing (sorted, no duplicates), found "
                            f"x = {float(data[r, 0])!r} after x = {float(data[r - 1, 0])!r}", file=fname, key=f"row {ln}")
    if data.shape[0] < 2:
        raise SpecError(f"a road profile needs at least 2 data rows, found {data.shape[0]}",
                        file=fname, key="x")
    return _profile(data[:, 0], data[:, 1], data[:, 2], p.stem, dict(kind="csv", file=fname))


def opencrg(*, file: str, v_offset: float = 0.0, u_start: float | None = None, u_end: float | None = None,
            repeat: int = 1):
    """An OpenCRG surface (``.crg``, read by :mod:`rh_exudyn.sim.crg`).

    Unlike the other generators this returns a :class:`rh_exudyn.sim.crg.CrgRoad`, not a
    profile: the heights depend on the vehicle's tracks (each wheel runs on its own
    line), so :meth:`~rh_exudyn.sim.crg.CrgRoad.wheel_profiles` gives one profile per
    axle once the vehicle is known.  Parameters as in :class:`~rh_exudyn.sim.crg.CrgRoad`.
    """
    return CrgRoad(file=file, v_offset=v_offset, u_start=u_start, u_end=u_end, repeat=repeat)


# --------------------------------------------------------------------------------------
# registry
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RoadGenerator:
    """A road generator and the description of its keyword parameters.

    Parameters
    ----------
    func : callable
        Called as ``func(**kwargs)`` with SI values; returns a :class:`RoadProfile`.
    params : dict of str to ParamSpec
        Every keyword ``func`` accepts (the declarations of :mod:`rh_exudyn.files.roads`).
    doc : str
        One-line description.
    """

    func: Callable[..., RoadProfile]
    params: Mapping[str, ParamSpec]
    doc: str = ""

    @property
    def has_seed(self) -> bool:
        """True when the generator takes a ``seed`` (the loader supplies it)."""
        return "seed" in self.params


#: generator function of each road type declared in :data:`rh_exudyn.files.roads.ROAD_TYPES`
FUNCTIONS: dict[str, Callable[..., RoadSource]] = {
    "belgian_blocks": belgian_blocks, "cats_eyes": cats_eyes, "single_sided_waves": single_sided_waves,
    "potholes": potholes,
    "cross_ditch": cross_ditch, "iso8608": iso8608, "csv": from_csv, "opencrg": opencrg,
}

#: Generators by the ``type`` name used in scenario files, with their declared parameters.
GENERATORS: dict[str, RoadGenerator] = {
    kind: RoadGenerator(func, ROAD_TYPES[kind].params, ROAD_TYPES[kind].doc) for kind, func in FUNCTIONS.items()}


def generate(kind: str, **kwargs) -> RoadSource:
    """Build a road by generator name, checking and converting the keyword values.

    Parameters
    ----------
    kind : str
        A key of :data:`GENERATORS`.
    **kwargs
        Parameters of that generator.  Quantities may be SI numbers or strings with a
        unit (``"50 mm"``); they are converted with :func:`units.parse_quantity`.

    Returns
    -------
    RoadProfile

    Raises
    ------
    SpecError
        Unknown ``kind``, unknown or missing parameter, or a bad value.
    """
    if kind not in GENERATORS:
        raise SpecError(f"unknown road kind {kind!r}; expected one of {', '.join(sorted(GENERATORS))}",
                        key="kind")
    return GENERATORS[kind].func(**check_road_arguments(kind, kwargs))
