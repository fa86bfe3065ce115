"""Two-level designs of experiments in coded units, with their properties checked.

This module owns the design matrices of the study (METHOD section 6): regular two-level
fractional factorials coded in [-1, +1] with factor names, centre points, face-centred
composite designs, crossing with a noise factor (the ballast), seeded run-order
randomisation, and the checks that make a design trustworthy.  It is pure: no
simulation, no files, no global state.

Nothing that pydoe returns is trusted.  Every design built here is re-analysed from its
own matrix: the defining relation (every word: every product of factor columns that is
constant over the factorial runs), the resolution (the length of the shortest word) and
the alias chains up to two-factor interactions (by comparing contrast columns) are
computed from the numbers, and a design whose resolution is lower than the one asked
for raises :class:`~rh_exudyn.errors.SpecError`.

Letters.  Factor ``i`` (0-based, in the order of ``names``) is written with letter
``LETTERS[i]``: ``A B C D E F G H J K ...`` - the letter ``I`` is skipped, as in
Montgomery's tables, because ``I`` is the identity column.  Generators and words of the
defining relation are written with these letters (``{"G": "ABCD"}``, ``"ABCDG"``);
effect names in alias chains use factor names joined with ``":"`` (``"x1:x2"``), the
same names as the response-surface terms of :mod:`rh_exudyn.study.rsm`.

The results-CSV columns of a batch belong to :mod:`rh_exudyn.study.results`.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from rh_exudyn import deprecation
from rh_exudyn.errors import SpecError

#: Letters of factors 0, 1, 2, ... (``I`` is skipped: it denotes the identity).
LETTERS = "ABCDEFGHJKLMNOPQRSTUVWXYZ"
#: Name of the noise factor of the study (two levels: kerb + 2 front passengers, GVM).
NOISE_FACTOR = "ballast"
#: Default resolution when neither generators nor a resolution are given.
DEFAULT_RESOLUTION = 5
#: Largest design built (runs, centre points included; after crossing with the noise
#: factor): 2^14 runs is about 45 minutes of the paper's study on 2 cores, and checking a
#: larger matrix's aliases alone takes minutes.
MAX_RUNS = 2 ** 14

# Minimum-aberration generators of regular 2^(k-p) designs, keyed by (k, p), with the
# resolution the table states.  Source: Montgomery, D. C. (2012) Design and Analysis of
# Experiments, 8th ed., Table 8.14 (same designs as NIST/SEMATECH e-Handbook 5.3.3.4.7).
# The half fractions 2^(k-1) (generator: the product of all other factors, one word of
# length k, resolution k; Montgomery section 8.2) and the 2^(10-2) of resolution VI (words
# ABCDEJ, ABCFGK, DEFGJK; found by an exhaustive search over the two generators) complete
# the table for resolutions above those it lists.
# The stated resolution is re-checked from the matrix every time a design is built.
_TABLE: dict[tuple[int, int], tuple[int, dict[str, str]]] = {
    (3, 1): (3, {"C": "AB"}),
    (4, 1): (4, {"D": "ABC"}),
    (5, 1): (5, {"E": "ABCD"}),
    (5, 2): (3, {"D": "AB", "E": "AC"}),
    (6, 1): (6, {"F": "ABCDE"}),
    (6, 2): (4, {"E": "ABC", "F": "BCD"}),
    (6, 3): (3, {"D": "AB", "E": "AC", "F": "BC"}),
    (7, 1): (7, {"G": "ABCDEF"}),
    (7, 2): (4, {"F": "ABCD", "G": "ABDE"}),
    (7, 3): (4, {"E": "ABC", "F": "BCD", "G": "ACD"}),
    (7, 4): (3, {"D": "AB", "E": "AC", "F": "BC", "G": "ABC"}),
    (8, 1): (8, {"H": "ABCDEFG"}),
    (8, 2): (5, {"G": "ABCD", "H": "ABEF"}),
    (8, 3): (4, {"F": "ABC", "G": "ABD", "H": "BCDE"}),
    (8, 4): (4, {"E": "BCD", "F": "ACD", "G": "ABC", "H": "ABD"}),
    (9, 1): (9, {"J": "ABCDEFGH"}),
    (9, 2): (6, {"H": "ACDFG", "J": "BCEFG"}),
    (9, 3): (4, {"G": "ABCD", "H": "ACEF", "J": "CDEF"}),
    (9, 4): (4, {"F": "BCDE", "G": "ACDE", "H": "ABDE", "J": "ABCE"}),
    (9, 5): (3, {"E": "ABC", "F": "BCD", "G": "ACD", "H": "ABD", "J": "ABCD"}),
    (10, 1): (10, {"K": "ABCDEFGHJ"}),
    (10, 2): (6, {"J": "ABCDE", "K": "ABCFG"}),
    (10, 3): (5, {"H": "ABCG", "J": "BCDE", "K": "ACDF"}),
    (10, 4): (4, {"G": "BCDF", "H": "ACDF", "J": "ABDE", "K": "ABCE"}),
    (10, 5): (4, {"F": "ABCD", "G": "ABCE", "H": "ABDE", "J": "ACDE", "K": "BCDE"}),
    (10, 6): (3, {"E": "ABC", "F": "BCD", "G": "ACD", "H": "ABD", "J": "ABCD", "K": "AB"}),
}


# ----------------------------------------------------------------------------- design


@deprecation.fields(n_center="n_centre")
@dataclass(frozen=True)
class Design:
    """A design matrix in coded units with its checked properties.

    Parameters
    ----------
    names : tuple of str
        Factor names, in column order.
    coded : numpy.ndarray
        Runs x factors, coded levels (-1, +1 for factorial runs, 0 at centre points,
        axial points of a face-centred composite at +-1 on one factor).  Read-only.
    generators : dict
        Generated factor letter -> word of base-factor letters, with a leading ``-``
        when the column is the negative product (``{"G": "ABCD", "H": "ABEF"}``).
        Empty for a full factorial.
    defining_relation : list of str
        Every word of the defining relation ``I = w1 = w2 = ...`` (letters, ``-`` for a
        negative word), shortest first; computed from the matrix, not the generators.
    resolution : int
        Length of the shortest word.  A full factorial has no word; it is reported as
        ``len(names) + 1``, more than any fraction of that many factors can reach, and
        it satisfies every requested resolution.
    aliases : dict
        Effect -> list of effects of order <= 2 with the same contrast column (``-``
        prefix: opposite sign), for every main effect and two-factor interaction.
        Effects are factor names joined with ``":"``; ``"I"`` denotes the intercept.
    kind : str
        ``"full_factorial"``, ``"fractional_factorial"``, ``"face_centred_composite"``
        or ``"crossed"``.
    std_order : numpy.ndarray
        1-based standard-order index of each row (Yates order for the factorial part:
        first factor changing fastest); unchanged by :func:`randomise`.
    n_centre : int
        Number of centre-point rows (``n_center`` is its deprecated name).
    noise : tuple of str
        Factors added by :func:`cross` (not controlled in an optimisation).
    seed : int or None
        Seed of the run-order randomisation, ``None`` if in standard order.

    Notes
    -----
    The properties refer to the factorial runs (all levels +-1); centre and axial rows
    do not enter the defining relation.
    """

    names: tuple[str, ...]
    coded: np.ndarray = field(repr=False)
    generators: dict[str, str]
    defining_relation: list[str]
    resolution: int
    aliases: dict[str, list[str]] = field(repr=False)
    kind: str
    std_order: np.ndarray = field(repr=False)
    n_centre: int = 0
    noise: tuple[str, ...] = ()
    seed: int | None = None

    @property
    def n_runs(self) -> int:
        """Number of runs (rows)."""
        return int(self.coded.shape[0])

    @property
    def n_factors(self) -> int:
        """Number of factors (columns)."""
        return len(self.names)

    @property
    def letters(self) -> dict[str, str]:
        """Letter -> factor name."""
        return {LETTERS[i]: n for i, n in enumerate(self.names)}

    def column(self, name: str) -> np.ndarray:
        """Coded column of factor ``name``."""
        return self.coded[:, _index(self.names, name, "name")]

    def word_names(self, word: str) -> str:
        """A letter word (``"ABCDG"``) in factor names (``"x1:x2:x3:x4:x7"``)."""
        sign = "-" if word.startswith("-") else ""
        letters = self.letters
        return sign + ":".join(letters[c] for c in word.lstrip("-"))

    @property
    def generators_named(self) -> dict[str, str]:
        """Generators in factor names: ``{"x7": "x1:x2:x3:x4"}``."""
        letters = self.letters
        return {letters[g]: self.word_names(w) for g, w in self.generators.items()}


@deprecation.keywords(n_center="n_centre")
def fractional_factorial(
    names: Sequence[str] | int,
    generators: Mapping[str, str] | str | None = None,
    resolution: int | None = None,
    *,
    n_centre: int = 0,
) -> Design:
    """Regular two-level fractional factorial design, coded in [-1, +1].

    Parameters
    ----------
    names : sequence of str or int
        Factor names (unique, without ``:`` or ``^``), or a count ``k`` for the names
        ``A, B, C, ...``.
    generators : dict or str, optional
        Generated factor -> word of base factors, e.g. ``{"G": "ABCD", "H": "ABEF"}``
        (letters), ``{"x7": "x1*x2*x3*x4"}`` (factor names joined by ``*`` or ``:``),
        or the string ``"G=ABCD H=ABEF"``.  A leading ``-`` negates the column.  Base
        factors are the factors that are not generated.  Default: the
        minimum-aberration design with the fewest runs that has ``resolution`` (the
        table of Montgomery 2012, Table 8.14, for 3-10 factors; pydoe's
        ``fracfact_by_res`` search beyond it), a full factorial if no fraction does.
    resolution : int, optional
        Required resolution (>= 3).  With ``generators``, a design of lower resolution
        raises; without, the default is 5 (all main effects and two-factor
        interactions clear of each other).
    n_centre : int, optional
        Centre points (all factors at 0) appended after the factorial runs (``n_center=``
        is its deprecated name).

    Returns
    -------
    Design
        Rows in standard (Yates) order, first factor changing fastest.

    Raises
    ------
    SpecError
        Bad names or generators, a resolution below the requested one.

    Examples
    --------
    >>> d = fractional_factorial([f"x{i}" for i in range(1, 9)])
    >>> d.n_runs, d.resolution, d.generators
    (64, 5, {'G': 'ABCD', 'H': 'ABEF'})
    """
    names = _check_names(names)
    k = len(names)
    if resolution is not None and (isinstance(resolution, bool) or not isinstance(
            resolution, (int, np.integer)) or resolution < 3):
        raise SpecError(f"The 'resolution' of a fractional factorial must be an int >= 3. "
                        f"Got {resolution!r} instead.", key="resolution")
    n_centre = _check_count(n_centre, "n_centre")
    if generators is None:
        wanted = DEFAULT_RESOLUTION if resolution is None else int(resolution)
        gens = _default_generators(k, wanted)
    else:
        gens = _parse_generators(generators, names)
    n_base = k - len(gens)
    _check_size(2 ** n_base + n_centre, f"2^{n_base}" + (f" + {n_centre} centre points" if n_centre else ""),
                "n_centre" if 2 ** n_base <= MAX_RUNS else "names")
    coded = _build_factorial(k, gens)
    analysis = analyse(coded, names)
    # never trust a construction: each generated column must be its declared product
    for g, word in gens.items():
        gi = LETTERS.index(g)
        sign = -1.0 if word.startswith("-") else 1.0
        product = sign * np.prod(coded[:, [LETTERS.index(c) for c in word.lstrip("-")]], axis=1)
        if not np.array_equal(coded[:, gi], product):  # pragma: no cover - defensive
            raise SpecError(f"generated column {g} is not {word} in the constructed matrix",
                            key="generators")
    # the resolution asked for, or the default one a design without generators is built for
    # (pydoe's search beyond the table is checked like everything else)
    required = resolution if resolution is not None else (DEFAULT_RESOLUTION if generators is None else None)
    if required is not None and analysis["words"] and analysis["resolution"] < required:
        short = [w for w in analysis["words"] if len(w.lstrip("-")) == analysis["resolution"]]
        raise SpecError(
            f"The generators {_gen_text(gens)} give a design of resolution "
            f"{roman(analysis['resolution'])} (shortest words: {', '.join(short)}); "
            f"resolution {roman(required)} was {'requested' if resolution is not None else 'expected (the default)'}.",
            key="generators" if generators is not None else "resolution")
    kind = "full_factorial" if not gens else "fractional_factorial"
    if n_centre:
        coded = np.vstack([coded, np.zeros((n_centre, k))])
    return _make(names, coded, gens, analysis, kind, n_centre=n_centre)


@deprecation.keywords(n_center="n_centre")
def full_factorial(names: Sequence[str] | int, *, n_centre: int = 0) -> Design:
    """Two-level full factorial (``2^k`` runs, standard order), optional centre points."""
    return fractional_factorial(names, generators={}, n_centre=n_centre)


@deprecation.keywords(n_center="n_centre")
def face_centred_composite(
    names: Sequence[str] | int,
    base: Design | None = None,
    *,
    n_centre: int = 1,
) -> Design:
    """Face-centred composite design: factorial runs, 2k axial runs at +-1, centres.

    Parameters
    ----------
    names : sequence of str or int
        Factor names (must equal ``base.names`` when ``base`` is given).
    base : Design, optional
        Factorial portion; default ``fractional_factorial(names, resolution=5)`` (a
        resolution-V fraction keeps every 2FI estimable; with the axial and centre runs
        every pure quadratic term becomes estimable too).  Its centre points are kept.
    n_centre : int, optional
        Centre points added (in addition to those of ``base``); default 1.

    Returns
    -------
    Design
        ``kind == "face_centred_composite"``; defining relation, resolution and aliases
        are those of the factorial portion.
    """
    names = _check_names(names)
    if base is None:
        base = fractional_factorial(names, resolution=DEFAULT_RESOLUTION)
    if tuple(base.names) != tuple(names):
        raise SpecError(f"The 'base' design of face_centred_composite must have the factors "
                        f"{list(names)}. Got {list(base.names)} instead.", key="base")
    if base.noise:
        raise SpecError("face_centred_composite needs an uncrossed base design; cross the "
                        "composite design with the noise factor instead.", key="base")
    n_centre = _check_count(n_centre, "n_centre")
    k = len(names)
    _check_size(base.n_runs + 2 * k + n_centre, "a face-centred composite", "n_centre")
    order = np.argsort(base.std_order, kind="stable")
    rows = base.coded[order]
    factorial = rows[np.all(np.abs(rows) == 1.0, axis=1)]
    axial = axial_points(k)
    centres = np.zeros((base.n_centre + n_centre, k))
    coded = np.vstack([factorial, axial, centres])
    analysis = analyse(coded, names)
    return _make(names, coded, dict(base.generators), analysis, "face_centred_composite",
                 n_centre=centres.shape[0])


def axial_points(k: int, alpha: float = 1.0) -> np.ndarray:
    """The ``2k`` axial points of a composite design, coded: factor ``i`` at ``-alpha`` then
    ``+alpha`` (rows ``2i`` and ``2i + 1``), every other factor at 0.

    ``alpha = 1`` puts them on the faces of the cube (face-centred composite); added to
    a two-level design with centre points they make the pure quadratic terms estimable.
    """
    k = _check_count(k, "k")
    axial = np.zeros((2 * k, k))
    for i in range(k):
        axial[2 * i, i] = -float(alpha)
        axial[2 * i + 1, i] = float(alpha)
    return axial


def cross(design: Design, noise_name: str = NOISE_FACTOR,
          levels: Sequence[float] = (-1.0, 1.0)) -> Design:
    """Cross an inner (control) array with a noise factor.

    Parameters
    ----------
    design : Design
        Inner array; it is repeated once at each noise level.
    noise_name : str
        Name of the noise factor (a new last column); default ``"ballast"``.
    levels : sequence of float
        Coded noise levels, default ``(-1, +1)``.

    Returns
    -------
    Design
        ``n_runs * len(levels)`` runs x ``(factors + 1)``, the inner array in its own
        row order at the first level, then at the second, ...; standard order numbers
        continue level by level; ``kind == "crossed"``, ``noise`` extended.  With two
        levels the noise factor is a new base factor: the defining relation is the
        inner one, and every control x noise interaction is estimable when the inner
        array is of resolution V.
    """
    if not isinstance(design, Design):
        raise SpecError(f"cross needs a Design. Got {type(design).__name__} instead.",
                        key="design")
    names = _check_names(list(design.names) + [noise_name])
    levels = np.asarray(levels, dtype=float)
    if levels.ndim != 1 or levels.size < 2 or not np.all(np.isfinite(levels)) or \
            len(set(levels.tolist())) != levels.size:
        raise SpecError(f"The noise 'levels' must be at least 2 distinct finite numbers. "
                        f"Got {levels.tolist()} instead.", key="levels")
    n = design.n_runs
    _check_size(n * levels.size, f"{n} runs x {levels.size} noise levels", "levels")
    blocks, std = [], []
    for i, level in enumerate(levels):
        blocks.append(np.column_stack([design.coded, np.full(n, level)]))
        std.append(design.std_order + i * n)
    coded = np.vstack(blocks)
    analysis = analyse(coded, names)
    n_centre_rows = int(np.sum(np.all(coded == 0.0, axis=1)))
    return _make(names, coded, dict(design.generators), analysis, "crossed",
                 n_centre=n_centre_rows, noise=tuple(design.noise) + (noise_name,),
                 std_order=np.concatenate(std), seed=design.seed)


def randomise(design: Design, seed: int) -> Design:
    """Return ``design`` with its rows in a seeded random run order.

    Parameters
    ----------
    design : Design
        Design to shuffle (not modified).
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same order.

    Returns
    -------
    Design
        Same runs, permuted; ``std_order`` is permuted with them (so the standard
        order of every run is kept) and ``seed`` is recorded.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise SpecError(f"The 'seed' of randomise must be an int. Got {seed!r} instead.",
                        key="seed")
    perm = np.random.default_rng(int(seed)).permutation(design.n_runs)
    coded = design.coded[perm].copy()
    coded.setflags(write=False)
    std = design.std_order[perm].copy()
    std.setflags(write=False)
    return dataclasses.replace(design, coded=coded, std_order=std, seed=int(seed))


def analyse(coded: np.ndarray, names: Sequence[str] | None = None) -> dict:
    """Defining relation, resolution and aliases of a two-level design, from its matrix.

    Parameters
    ----------
    coded : array_like
        Runs x factors.  Only the factorial runs (every level +-1) are analysed.
    names : sequence of str, optional
        Factor names (default ``A, B, C, ...``).

    Returns
    -------
    dict
        ``words`` (defining relation, letters, ``-`` prefix for a word whose product is
        -1, shortest first), ``resolution`` (shortest word length, ``k + 1`` if none),
        ``aliases`` (effect -> aliased effects of order <= 2), ``rank`` (number of
        independent factorial columns, i.e. the base factors) and ``regular`` (the
        factorial runs are replicates of a regular fraction: ``2^rank`` distinct rows,
        equally replicated).

    Notes
    -----
    A column of +-1 levels is ``(-1)^b`` for a 0/1 vector ``b`` over the runs, and a
    product of columns is ``(-1)^(sum of b mod 2)``.  A product is constant iff that sum
    is 0 or all ones, so after normalising each ``b`` to be 0 in the first run the
    words are exactly the kernel of the GF(2) matrix of the normalised columns; it is
    found by Gaussian elimination and enumerated (``2^p - 1`` words for ``p``
    generators).  Aliases up to two-factor interactions compare the contrast columns
    themselves.
    """
    coded = np.asarray(coded, dtype=float)
    if coded.ndim != 2:
        raise SpecError(f"A design matrix must be 2-D (runs x factors). Got shape "
                        f"{coded.shape} instead.", key="coded")
    k = coded.shape[1]
    names = list(_check_names(names if names is not None else k))
    if len(names) != k:
        raise SpecError(f"{len(names)} names for a design with {k} columns.", key="names")
    fact = coded[np.all(np.abs(np.abs(coded) - 1.0) < 1e-12, axis=1)]
    if fact.shape[0] < 2:
        raise SpecError("The design has fewer than 2 factorial runs (all levels +-1); its "
                        "defining relation cannot be computed.", key="coded")
    fact = np.sign(fact)
    reduced = _gf2_reduce(fact)
    kernel = [combo for _, vec, combo in reduced if vec == 0]
    rank = k - len(kernel)
    masks = set()
    for r in range(1, len(kernel) + 1):
        for subset in itertools.combinations(kernel, r):
            m = 0
            for s in subset:
                m ^= s
            masks.add(m)
    masks.discard(0)
    first = fact[0]
    words = []
    for m in masks:
        idx = [j for j in range(k) if m >> j & 1]
        sign = "-" if np.prod(first[idx]) < 0 else ""
        words.append((len(idx), idx, sign + "".join(LETTERS[j] for j in idx)))
    words.sort(key=lambda w: (w[0], w[1]))
    word_list = [w[2] for w in words]
    resolution = words[0][0] if words else k + 1

    uniq, counts = np.unique(fact, axis=0, return_counts=True)
    regular = uniq.shape[0] == 2 ** rank and bool(np.all(counts == counts[0]))

    effects = [(n,) for n in range(k)] + list(itertools.combinations(range(k), 2))
    labels = [":".join(names[j] for j in e) for e in effects]
    cols = np.column_stack([np.prod(fact[:, list(e)], axis=1) for e in effects])
    aliases: dict[str, list[str]] = {lab: [] for lab in labels}
    for a in range(len(effects)):
        ca = cols[:, a]
        if np.all(ca == ca[0]):
            aliases[labels[a]].append("I" if ca[0] > 0 else "-I")
        for b in range(len(effects)):
            if a == b:
                continue
            if np.array_equal(ca, cols[:, b]):
                aliases[labels[a]].append(labels[b])
            elif np.array_equal(ca, -cols[:, b]):
                aliases[labels[a]].append("-" + labels[b])
    return {"words": word_list, "resolution": int(resolution), "aliases": aliases,
            "rank": rank, "regular": bool(regular)}


def alias_chain(design: Design, effect: str, max_order: int | None = None) -> list[str]:
    """Every effect aliased with ``effect`` (``"x1:x2"``), from the defining relation.

    Parameters
    ----------
    design : Design
        The design.
    effect : str
        Factor names joined with ``":"``.
    max_order : int, optional
        Keep only aliases with at most this many factors.

    Returns
    -------
    list of str
        ``effect * word`` for every word, factor names joined with ``":"`` (``-``
        prefix for a negative alias), shortest first.
    """
    parts = [p for p in effect.split(":") if p]
    idx = {_index(design.names, p, "effect") for p in parts}
    if len(idx) != len(parts):
        raise SpecError(f"The effect {effect!r} repeats a factor.", key="effect")
    out = []
    for word in design.defining_relation:
        sign = -1 if word.startswith("-") else 1
        widx = {LETTERS.index(c) for c in word.lstrip("-")}
        alias = sorted(idx ^ widx)
        if not alias or (max_order is not None and len(alias) > max_order):
            continue
        out.append((len(alias), alias, ("-" if sign < 0 else "")
                    + ":".join(design.names[j] for j in alias)))
    out.sort(key=lambda a: (a[0], a[1]))
    return [a[2] for a in out]


def is_orthogonal(X: np.ndarray, order: int = 1, tol: float = 1e-9) -> bool:
    """Whether the effect columns of a design are mutually orthogonal.

    Parameters
    ----------
    X : array_like
        Runs x factors, coded.
    order : {1, 2}
        1: the intercept and the main-effect columns; 2: the intercept, main effects
        and all two-factor-interaction columns (true for resolution V and higher).
    tol : float
        Largest allowed ``|x_i . x_j| / n_runs`` for ``i != j``.

    Returns
    -------
    bool
        ``True`` if every pair of distinct columns has zero inner product (so main
        effects are also balanced: orthogonal to the intercept).
    """
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] < 2:
        raise SpecError(f"is_orthogonal needs a 2-D matrix with >= 2 runs. Got shape "
                        f"{X.shape} instead.", key="X")
    if order not in (1, 2):
        raise SpecError(f"The 'order' of is_orthogonal must be 1 or 2. Got {order!r} "
                        "instead.", key="order")
    cols = [np.ones(X.shape[0])] + [X[:, j] for j in range(X.shape[1])]
    if order == 2:
        cols += [X[:, a] * X[:, b] for a, b in itertools.combinations(range(X.shape[1]), 2)]
    M = np.column_stack(cols)
    G = M.T @ M / X.shape[0]
    off = G - np.diag(np.diag(G))
    return bool(np.max(np.abs(off)) <= tol)


# ------------------------------------------------------------------------- internals


def _make(names, coded, gens, analysis, kind, *, n_centre, noise=(), std_order=None,
          seed=None) -> Design:
    coded = np.array(coded, dtype=float)
    coded.setflags(write=False)
    if std_order is None:
        std_order = np.arange(1, coded.shape[0] + 1)
    std_order = np.array(std_order, dtype=int)
    std_order.setflags(write=False)
    return Design(names=tuple(names), coded=coded, generators=dict(gens),
                  defining_relation=list(analysis["words"]),
                  resolution=int(analysis["resolution"]), aliases=analysis["aliases"],
                  kind=kind, std_order=std_order, n_centre=int(n_centre),
                  noise=tuple(noise), seed=seed)


def _check_names(names) -> tuple[str, ...]:
    if isinstance(names, (int, np.integer)) and not isinstance(names, bool):
        if not 1 <= names <= len(LETTERS):
            raise SpecError(f"The number of factors must be in [1, {len(LETTERS)}]. Got "
                            f"{names} instead.", key="names")
        return tuple(LETTERS[:names])
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise SpecError(f"Factor 'names' must be a sequence of str or an int. Got "
                        f"{names!r} instead.", key="names")
    names = tuple(names)
    if not 1 <= len(names) <= len(LETTERS):
        raise SpecError(f"The number of factors must be in [1, {len(LETTERS)}]. Got "
                        f"{len(names)} instead.", key="names")
    for n in names:
        if not isinstance(n, str) or not n or any(c in n for c in ":^*=, ") \
                or n in ("I", "Intercept"):
            raise SpecError(f"Factor names must be non-empty str without ':', '^', '*', "
                            f"'=', ',' or spaces, and not 'I'/'Intercept'. Got {n!r} "
                            "instead.", key="names")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise SpecError(f"Factor names must be unique. Got duplicates {dup}.", key="names")
    return names


def _check_count(value, key) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise SpecError(f"The '{key}' parameter must be an int >= 0. Got {value!r} instead.",
                        key=key)
    return int(value)


def _check_size(n_runs: int, what: str, key: str) -> None:
    """Refuse a design of more than MAX_RUNS runs, naming its size."""
    if n_runs > MAX_RUNS:
        raise SpecError(f"the design would have {n_runs} runs ({what}); expected at most {MAX_RUNS} "
                        f"(2^{MAX_RUNS.bit_length() - 1})", key=key)


def full_factorial_note(design: Design, requested: int | None) -> str | None:
    """Why a fractional request gave a full factorial, or ``None`` if it did not.

    A full factorial has no defining relation: every effect is estimable, and the
    ``resolution`` attribute (``k + 1``) is only a convention.
    """
    if design.generators:
        return None
    k = design.n_factors
    if requested is None:
        return f"a full factorial of {k} factors has no defining relation: every effect is estimable"
    return (f"no fraction of {k} factors reaches resolution {roman(requested)}, so the full factorial "
            f"({2 ** k} runs) is used: it has no defining relation and every effect is estimable")


def _index(names, name, key) -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise SpecError(f"Unknown factor {name!r}; the factors are {list(names)}.",
                        key=key) from None


def _default_generators(k: int, resolution: int) -> dict[str, str]:
    """Generators of the smallest design with the requested resolution."""
    best_p = 0
    for (kk, p), (res, _) in _TABLE.items():
        if kk == k and res >= resolution and p > best_p:
            best_p = p
    if best_p:
        return dict(_TABLE[(k, best_p)][1])
    if k <= 10:
        return {}  # no fraction of the table reaches it: full factorial
    import pydoe

    try:
        matrix = pydoe.fracfact_by_res(k, resolution)
    except ValueError as exc:
        raise SpecError(f"pydoe could not construct a design of {k} factors at "
                        f"resolution {resolution}: {exc}", key="resolution") from None
    return _generators_from_matrix(np.asarray(matrix, dtype=float))


def _gf2_reduce(fact: np.ndarray) -> list[tuple[int, int, int]]:
    """Gaussian elimination over GF(2) of the columns of a +-1 matrix.

    Each column becomes a bit vector (row i set where the column differs in sign from
    row 0); columns are reduced in order against the pivots found so far, keyed by
    leading bit, tracking the column combination (a bit mask over factors) each reduced
    vector stands for.  Returns ``(column, reduced vector, combination)`` per column:
    a zero vector means the column is the product of the combination's other columns.
    """
    bits = fact < 0
    bits = bits ^ bits[0:1, :]
    vectors = [int("".join("1" if b else "0" for b in bits[:, j]) or "0", 2) for j in range(fact.shape[1])]
    pivots: dict[int, tuple[int, int]] = {}
    out = []
    for j, vec in enumerate(vectors):
        combo = 1 << j
        while vec:
            lead = vec.bit_length() - 1
            if lead not in pivots:
                pivots[lead] = (vec, combo)
                break
            pvec, pcombo = pivots[lead]
            vec ^= pvec
            combo ^= pcombo
        out.append((j, vec, combo))
    return out


def _generators_from_matrix(fact: np.ndarray) -> dict[str, str]:
    """Base factors and generators of a regular fraction, read off its matrix.

    The factors are renumbered so that the base factors are found greedily in column
    order; the generated columns must be products of earlier base columns (true of
    pydoe's constructions).  The result is re-built and re-checked by the caller.
    """
    k = fact.shape[1]
    gens: dict[str, str] = {}
    for j, vec, combo in _gf2_reduce(fact):
        if not vec:
            idx = [i for i in range(k) if combo >> i & 1 and i != j]
            sign = np.prod(fact[0, idx]) * fact[0, j]
            gens[LETTERS[j]] = ("-" if sign < 0 else "") + "".join(LETTERS[i] for i in idx)
    return gens


def _parse_generators(generators, names) -> dict[str, str]:
    k = len(names)
    if isinstance(generators, str):
        items = {}
        for token in re.split(r"[\s,;]+", generators.strip()):
            if not token:
                continue
            if token.count("=") != 1:
                raise SpecError(f"Generator tokens must look like 'G=ABCD'. Got {token!r} "
                                "instead.", key="generators")
            lhs, rhs = token.split("=")
            items[lhs] = rhs
        generators = items
    if not isinstance(generators, Mapping):
        raise SpecError(f"The 'generators' must be a dict or a str like 'G=ABCD H=ABEF'. "
                        f"Got {generators!r} instead.", key="generators")
    letters = {LETTERS[i]: i for i in range(k)}
    by_name = {n: i for i, n in enumerate(names)}

    def factor(token: str) -> int:
        if token in by_name:
            return by_name[token]
        if token in letters:
            return letters[token]
        raise SpecError(f"Unknown factor {token!r} in the generators; the factors are "
                        f"{list(names)} (letters {''.join(LETTERS[:k])}).", key="generators")

    parsed: dict[int, tuple[int, list[int]]] = {}
    for lhs, rhs in generators.items():
        if not isinstance(lhs, str) or not isinstance(rhs, str):
            raise SpecError(f"Generator entries must be str -> str. Got {lhs!r}: {rhs!r}.",
                            key="generators")
        g = factor(lhs.strip())
        word = rhs.strip()
        sign = 1
        if word and word[0] in "+-":
            sign = -1 if word[0] == "-" else 1
            word = word[1:].strip()
        if any(c in word for c in "*:"):
            tokens = [t.strip() for t in re.split(r"[*:]", word) if t.strip()]
        elif word in by_name:
            tokens = [word]
        else:
            tokens = list(word)
        idx = [factor(t) for t in tokens]
        if len(set(idx)) != len(idx) or len(idx) < 2:
            raise SpecError(f"The generator {lhs}={rhs} must be a product of at least two "
                            "distinct base factors.", key="generators")
        if g in parsed:
            raise SpecError(f"Factor {lhs!r} is generated twice.", key="generators")
        parsed[g] = (sign, sorted(idx))
    for g, (_, idx) in parsed.items():
        bad = [names[i] for i in idx if i in parsed]
        if bad:
            raise SpecError(f"The generator of {names[g]!r} uses generated factor(s) {bad}; "
                            "words must use base factors only.", key="generators")
    return {LETTERS[g]: ("-" if s < 0 else "") + "".join(LETTERS[i] for i in idx)
            for g, (s, idx) in sorted(parsed.items())}


def _build_factorial(k: int, gens: dict[str, str]) -> np.ndarray:
    """Factorial runs of ``gens`` via pydoe.fracfact, re-ordered to Yates order."""
    import pydoe

    generated = {LETTERS.index(g) for g in gens}
    base = [j for j in range(k) if j not in generated]
    # pydoe wants its main factors to be the letters a, b, c, ... in order
    plet = {j: "abcdefghijklmnopqrstuvwxyz"[i] for i, j in enumerate(base)}
    tokens = []
    for j in range(k):
        if j in plet:
            tokens.append(plet[j])
        else:
            word = gens[LETTERS[j]]
            sign = "-" if word.startswith("-") else ""
            tokens.append(sign + "".join(plet[LETTERS.index(c)] for c in word.lstrip("-")))
    matrix = np.asarray(pydoe.fracfact(" ".join(tokens)), dtype=float)
    # Yates standard order: first base factor changes fastest
    keys = [(matrix[:, j] > 0).astype(int) for j in base]
    order = np.lexsort(keys) if keys else np.arange(matrix.shape[0])  # last key primary
    return matrix[order]


def _gen_text(gens: dict[str, str]) -> str:
    return " ".join(f"{g}={w}" for g, w in gens.items()) or "(none)"


def roman(n: int) -> str:
    """A resolution in Roman numerals, as design texts write it (5 -> ``"V"``)."""
    table = {3: "III", 4: "IV", 5: "V", 6: "VI", 7: "VII", 8: "VIII", 9: "IX", 10: "X"}
    return table.get(int(n), str(n))
