"""One frequency-response type and the searches on it, for analytic and simulated curves.

This module owns :class:`FrequencyResponse`: a complex output/input ratio sampled on a
frequency grid (Hz), its 0 Hz value, and, for an analytic curve, the callable it was
sampled from.  Every handling figure read off a curve over frequency is a method of it:

* the normalised gain ``|H(f)| / |H(0)|`` and the unwrapped phase, on the grid or at one
  frequency (:meth:`~FrequencyResponse.gain_at`, :meth:`~FrequencyResponse.phase_deg_at`);
* the -3 dB bandwidth (:meth:`~FrequencyResponse.bandwidth`);
* the gain minimum, the null gain of a lateral-acceleration response
  (:meth:`~FrequencyResponse.gain_minimum`);
* the gain peak, the roll peak ratio (:meth:`~FrequencyResponse.peak`).

The analytic models (:mod:`rh_exudyn.metrics.linear_response`: transfer functions and
state space) and the simulated sweeps (:mod:`rh_exudyn.metrics.virtual_tests`) differ
only in how the curve is obtained, so they share the type and the searches.  The one
difference is what happens *between* grid points: a curve with a ``system`` is evaluated
there (root and extremum found by Brent's methods), a measured curve is interpolated.

Edge rules (also in ``docs/handling.md``, "One frequency-response type"):

* **bandwidth**: the first grid interval, from the lowest frequency up, over which the
  normalised gain passes from at or above the level (default ``10^(-3/20)``) to below
  it.  NaN, with the reason, when the gain never falls below the level on the grid (the
  bandwidth lies above the range: not the range's end) and when it is already below at
  the lowest grid frequency (the crossing lies below the range: not the range's start),
  and when the 0 Hz value is zero or not finite.  Inside the interval: the root of
  ``|H(f)| / |H(0)| - level`` (Brent, to 1e-12 Hz) with a ``system``, else linear
  interpolation of the normalised gain in frequency.
* **gain minimum**: the first local minimum of the gain, in increasing frequency inside
  the band ``[f_lo, f_hi]``, whose prominence is at least :data:`GAIN_MINIMUM_PROMINENCE`
  (the gain rises by that factor on both sides within the band before it falls lower;
  scipy ``find_peaks`` on ``-log gain``).  A minimum at the band's edge does not count:
  a gain that falls (or rises) to the edge has no minimum, NaN with the reason.
  Refined between the neighbouring grid points: with a ``system`` the bounded Brent
  minimum of ``|H|`` (to 1e-10 Hz), else the vertex of a least-squares parabola of log
  gain over log frequency within +-20 % of the bin (at least five bins, the vertex
  inside them; otherwise the bin itself: measured bins carry leakage).
* **phase**: unwrapped along the grid from its lowest frequency (where a stable
  response with a positive 0 Hz value has a phase near 0); at a frequency between grid
  points the exact phase (``system``) is put on the branch of the grid point below it,
  a measured phase is interpolated linearly.  NaN outside the grid's range.

Units: frequencies in Hz, gains in the quantity's SI units (normalised gains are
dimensionless), phases in deg, negative = lagging the input.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
from scipy import optimize, signal

__all__ = [
    "GAIN_MINIMUM_PROMINENCE",
    "MINUS_3DB",
    "SEARCH_GRID_HZ",
    "FrequencyResponse",
    "polynomial_response",
    "search_grid",
]

#: the -3 dB level of a normalised gain, ``10^(-3/20) = 0.708`` (Kunkel and Leffert)
MINUS_3DB = 10.0 ** (-3.0 / 20.0)

#: depth criterion of a gain minimum: a local minimum counts only if the gain rises by at
#: least this factor on both sides within the band (scipy ``find_peaks`` prominence of
#: ``-log gain``)
GAIN_MINIMUM_PROMINENCE = 1.05

#: points of the log-spaced search grid of an analytic curve (0.33 % steps from 1 mHz to 20 Hz)
SEARCH_GRID_POINTS = 3001


def search_grid(f_max_hz: float = 20.0, f_min_hz: float = 1e-3, points: int = SEARCH_GRID_POINTS) -> np.ndarray:
    """Log-spaced frequencies (Hz) from ``f_min_hz`` to ``f_max_hz`` on which an analytic
    curve is scanned before its root or extremum is refined between grid points."""
    return np.logspace(math.log10(f_min_hz), math.log10(f_max_hz), points)


#: the analytic curves' search grid, 1 mHz to 20 Hz (read-only)
SEARCH_GRID_HZ = search_grid()
SEARCH_GRID_HZ.setflags(write=False)

System = Callable[[np.ndarray], np.ndarray]


def polynomial_response(num, den, frequency_hz) -> np.ndarray:
    """``num(s) / den(s)`` at ``s = j 2 pi f`` (coefficients highest power first)."""
    s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    return np.polyval(num, s) / np.polyval(den, s)


@dataclass(frozen=True)
class FrequencyResponse:
    """A complex frequency response sampled at ``frequency_hz``.

    Parameters
    ----------
    frequency_hz : ndarray
        Increasing frequencies (Hz).
    response : ndarray
        Output/input ratio (complex, SI units of the quantity, e.g. m/s^2 per rad) at
        ``frequency_hz[k]``.
    steady_state : float
        Its value at 0 Hz, the reference of the normalised gain (for a measured curve
        an estimate of it, e.g. the sweep's low-frequency gain).
    label : str
        What the curve is (model or test), for plots and messages.
    system : callable, optional
        ``system(frequency_hz) -> complex ndarray``, the function the curve was sampled
        from; None for a measured curve.  With it the searches refine between grid
        points by evaluating the curve (see the module's edge rules); a partial of a
        module-level function keeps the response picklable.
    """

    frequency_hz: np.ndarray
    response: np.ndarray
    steady_state: float
    label: str = ""
    system: System | None = field(default=None, repr=False, compare=False)

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_system(cls, system: System, frequency_hz=SEARCH_GRID_HZ, label: str = "",
                    steady_state: float | None = None) -> FrequencyResponse:
        """Sample ``system`` at ``frequency_hz``; the 0 Hz value is ``system(0)``'s real part
        unless ``steady_state`` is given."""
        f = np.asarray(frequency_hz, dtype=float)
        h0 = float(system(np.zeros(1))[0].real) if steady_state is None else float(steady_state)
        return cls(f, np.asarray(system(f), dtype=complex), h0, label, system)

    @classmethod
    def from_polynomials(cls, num, den, frequency_hz=SEARCH_GRID_HZ, label: str = "") -> FrequencyResponse:
        """The transfer function ``num(s) / den(s)`` (coefficients highest power first)."""
        num, den = np.asarray(num, dtype=float), np.asarray(den, dtype=float)
        return cls.from_system(functools.partial(polynomial_response, num, den), frequency_hz, label,
                               steady_state=float(num[-1] / den[-1]))

    def resampled(self, frequency_hz) -> FrequencyResponse:
        """The same analytic curve on another grid (needs ``system``)."""
        if self.system is None:
            raise ValueError(f"the measured response {self.label!r} has no system to evaluate on another grid")
        f = np.asarray(frequency_hz, dtype=float)
        return replace(self, frequency_hz=f, response=np.asarray(self.system(f), dtype=complex))

    # ---------------------------------------------------------------- on the grid
    @property
    def gain(self) -> np.ndarray:
        """``|response|`` in the quantity's SI units."""
        return np.abs(self.response)

    @property
    def normalised_gain(self) -> np.ndarray:
        """``|response| / |steady_state|`` (dimensionless)."""
        return np.abs(self.response) / abs(self.steady_state)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of the response, deg, unwrapped from the lowest frequency."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    # ---------------------------------------------------------------- at one frequency
    def _inside(self, frequency_hz: float) -> bool:
        f = self.frequency_hz
        return bool(f.size) and f[0] <= frequency_hz <= f[-1]

    def _value(self, frequency_hz: float) -> np.complex128:
        # a numpy scalar: a zero 0 Hz gain divides to NaN under the caller's errstate
        return self.system(np.array([float(frequency_hz)]))[0]

    def gain_at(self, frequency_hz: float) -> float:
        """``|H|`` at ``frequency_hz`` (exact with a ``system``, else interpolated); NaN
        outside the grid's range."""
        if not self._inside(frequency_hz):
            return math.nan
        if self.system is not None:
            return float(abs(self._value(frequency_hz)))
        return float(np.interp(frequency_hz, self.frequency_hz, self.gain))

    def normalised_gain_at(self, frequency_hz: float) -> float:
        """``|H(f)| / |H(0)|`` at ``frequency_hz`` (dimensionless); NaN outside the grid."""
        return self.gain_at(frequency_hz) / abs(self.steady_state)

    def phase_deg_at(self, frequency_hz: float) -> float:
        """Phase (deg) at ``frequency_hz``, on the branch unwrapped from the lowest grid
        frequency; NaN outside the grid's range."""
        if not self._inside(frequency_hz):
            return math.nan
        f = self.frequency_hz
        unwrapped = np.unwrap(np.angle(self.response))
        if self.system is None:
            return float(np.degrees(np.interp(frequency_hz, f, unwrapped)))
        i = int(np.searchsorted(f, frequency_hz, side="right")) - 1
        step = np.angle(self._value(frequency_hz)) - unwrapped[i]
        return float(np.degrees(unwrapped[i] + math.remainder(step, 2.0 * math.pi)))

    # ---------------------------------------------------------------- searches
    def bandwidth(self, level_db: float = -3.0) -> tuple[float, str]:
        """Lowest frequency (Hz) where the normalised gain falls below ``level_db`` (dB,
        default -3 dB), by the module's edge rule; ``(NaN, reason)`` when there is none in
        the grid's range, ``(value, "")`` otherwise."""
        level = 10.0 ** (level_db / 20.0)
        h0 = abs(self.steady_state)
        f = self.frequency_hz
        if not (math.isfinite(h0) and h0 > 0.0):
            return math.nan, f"the {self._what()} has no finite, non-zero 0 Hz gain to normalise by ({h0!r})"
        g = self.gain / h0
        below = np.nonzero(g < level)[0]
        if below.size == 0:
            return math.nan, (f"the {self._what()}'s normalised gain does not fall to {level_db:g} dB between "
                              f"{f[0]:.3g} and {f[-1]:.3g} Hz")
        i = int(below[0])
        if i == 0:
            return math.nan, (f"the {self._what()}'s normalised gain is already below {level_db:g} dB at the lowest "
                              f"frequency {f[0]:.3g} Hz: its crossing lies below the range")
        lo, hi = float(f[i - 1]), float(f[i])
        if self.system is None:
            return float(lo + (level - g[i - 1]) * (hi - lo) / (g[i] - g[i - 1])), ""
        return float(optimize.brentq(lambda x: abs(self._value(x)) / h0 - level, lo, hi, xtol=1e-12,
                                     rtol=1e-13)), ""

    def bandwidth_hz(self, level_db: float = -3.0) -> float:
        """:meth:`bandwidth` without the reason (Hz, NaN if none)."""
        return self.bandwidth(level_db)[0]

    def gain_minimum(self, f_lo: float | None = None, f_hi: float | None = None,
                     prominence: float = GAIN_MINIMUM_PROMINENCE) -> tuple[float, int, str]:
        """The first true gain minimum in ``[f_lo, f_hi]`` (Hz; default the whole grid) by
        the module's edge rule.

        Returns ``(frequency_hz, grid index, reason)``: NaN, -1 and why when the band
        holds no such minimum, else reason ``""``.
        """
        f, g = self.frequency_hz, self.gain
        lo = float(f[0]) if f_lo is None else float(f_lo)
        hi = float(f[-1]) if f_hi is None else float(f_hi)
        sel = np.nonzero((f >= lo) & (f <= hi))[0]
        if sel.size < 3:
            return math.nan, -1, f"fewer than 3 frequencies between {lo:.3g} and {hi:.3g} Hz"
        depth = -np.log(np.maximum(g[sel], np.finfo(float).tiny))
        peaks, _ = signal.find_peaks(depth, prominence=math.log(prominence))
        if peaks.size == 0:
            return math.nan, -1, (f"no local gain minimum with a {100 * (prominence - 1):.0f} % rise on both sides "
                                  f"between {f[sel[0]]:.3g} and {f[sel[-1]]:.3g} Hz (a minimum at the band's edge "
                                  f"does not count)")
        j = int(sel[peaks[0]])
        if self.system is not None:
            res = optimize.minimize_scalar(lambda x: abs(self._value(x)), bounds=(f[j - 1], f[j + 1]),
                                           method="bounded", options={"xatol": 1e-10})
            return float(res.x), j, ""
        # measured: the minimum is broad and the bins carry leakage: least-squares parabola
        # of log gain over log frequency within +-20 % of the bin, its vertex if inside
        win = (f >= 0.8 * f[j]) & (f <= 1.2 * f[j])
        if np.count_nonzero(win) >= 5:
            x = np.log(f[win])
            c2, c1, _ = np.polyfit(x, np.log(g[win]), 2)
            if c2 > 0:
                xv = -c1 / (2.0 * c2)
                if x.min() <= xv <= x.max():
                    return float(math.exp(xv)), j, ""
        return float(f[j]), j, ""

    def gain_minimum_hz(self, f_lo: float | None = None, f_hi: float | None = None) -> float:
        """:meth:`gain_minimum`'s frequency (Hz, NaN if none)."""
        return self.gain_minimum(f_lo, f_hi)[0]

    def peak(self) -> tuple[float, float]:
        """The largest normalised gain and its frequency (Hz): the grid's largest,
        refined between its neighbours (bounded Brent on ``system``, to 1e-12 Hz; a
        measured curve keeps the grid point).  ``(1.0, 0.0)`` when the gain never exceeds
        its 0 Hz value."""
        f, g = self.frequency_hz, self.normalised_gain
        i = int(np.argmax(g))
        if g[i] <= 1.0:
            return 1.0, 0.0
        if self.system is None:
            return float(g[i]), float(f[i])
        h0 = abs(self.steady_state)
        res = optimize.minimize_scalar(lambda x: -abs(self._value(x)) / h0, bounds=(f[max(i - 1, 0)],
                                       f[min(i + 1, f.size - 1)]), method="bounded", options={"xatol": 1e-12})
        return float(-res.fun), float(res.x)

    def _what(self) -> str:
        return f"{self.label} response" if self.label else "response"
