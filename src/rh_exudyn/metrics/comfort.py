"""ISO 2631-1:1997 whole-body vibration comfort processing.

Frequency weightings Wk (vertical), Wd (horizontal) and We (rotational) built from
the normative definition of Annex A (band limiting x acceleration-velocity transition
x upward step), their application to uniformly sampled signals, and the evaluation
quantities of clause 6: weighted r.m.s. ``a_w``, running r.m.s. with a 1 s integration
time and its maximum MTVV, the vibration dose value VDV, the crest factor, and the
comfort label of Annex C.

Weighting is applied in the frequency domain with the exact analog response (magnitude
and phase) on a zero-padded FFT, which equals the causal analog filter started from
rest at the first sample; see :func:`apply_weighting` and ``docs/comfort.md``.  A
measured record that does not start at rest makes that filter ring: ``settle`` in
:func:`comfort_metrics` drops the filter's settling time (:func:`settling_time`) from
every evaluation quantity (:func:`starts_at_rest` tells whether it is needed).

All quantities are SI: time in s, frequency in Hz, translational acceleration in
m/s^2 (rotational in rad/s^2), VDV in m/s^1.75.  Every function is pure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np
from scipy import fft as sp_fft

from rh_exudyn.errors import SpecError

__all__ = [
    "COMFORT_BOUNDARIES",
    "ComfortResult",
    "WEIGHTINGS",
    "WeightingParameters",
    "apply_weighting",
    "check_time_base",
    "comfort_label",
    "comfort_metrics",
    "crest_factor",
    "running_rms",
    "settling_time",
    "starts_at_rest",
    "sample_rate_warning",
    "MIN_SAMPLE_RATE_HZ",
    "SEAT_AXIS_WEIGHTINGS",
    "SEAT_COMFORT_FACTORS",
    "vibration_total_value",
    "vdv",
    "weighted_rms",
    "weighting_magnitude",
    "weighting_response",
    "weighting_tf",
]


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of one ISO 2631-1 Annex A frequency weighting (Table A.2).

    Attributes
    ----------
    f1, f2 : float
        Corner frequencies of the band-limiting high pass and low pass (Hz); both are
        2nd-order Butterworth (Q1 = Q2 = 1/sqrt(2)).
    f3, f4 : float
        Acceleration-velocity transition frequencies (Hz); ``f3 = inf`` means no zero.
    q4 : float
        Quality factor of the transition pole pair (-).
    f5, q5, f6, q6 : float or None
        Upward-step zero pair (f5, Q5) and pole pair (f6, Q6) in Hz and -; ``None``
        when the weighting has no upward step.
    k : float
        Gain factor K (-).
    """

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None
    k: float = 1.0


#: ISO 2631-1:1997 Table A.2 (identical values in ISO 8041:2005 Table 3).
WEIGHTINGS: Mapping[str, WeightingParameters] = MappingProxyType(
    {
        "Wk": WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
        "Wd": WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63),
        "We": WeightingParameters(0.4, 100.0, 1.0, 1.0, 0.63),
    }
)

#: Lower bounds (m/s^2) of the Annex C labels; see :func:`comfort_label`.
COMFORT_BOUNDARIES: tuple[tuple[float, str], ...] = (
    (0.0, "not uncomfortable"),
    (0.315, "a little uncomfortable"),
    (0.63, "fairly uncomfortable"),
    (1.0, "uncomfortable"),
    (1.6, "very uncomfortable"),
    (2.5, "extremely uncomfortable"),
)

#: Frequency weighting of each axis at the seat surface of a seated person (ISO 2631-1:1997
#: Table 1 / clause 8.2.2): Wd fore-aft (x) and lateral (y), Wk vertical (z), We on the
#: rotations roll (rx), pitch (ry) and yaw (rz).  ISO 8855 axes: x forward, y left, z up.
SEAT_AXIS_WEIGHTINGS: Mapping[str, str] = MappingProxyType(
    {"x": "Wd", "y": "Wd", "z": "Wk", "rx": "We", "ry": "We", "rz": "We"})

#: Multiplying factors k of the point vibration total value for comfort at the seat
#: surface (ISO 2631-1:1997 clause 8.2.2 / Table 1): x, y, z 1.0; rotations rx 0.63,
#: ry 0.40, rz 0.20 m/rad (so k a_w is m/s^2 for a rotational a_w in rad/s^2).  The
#: health set (clause 7.2.3: x, y 1.4, z 1.0) is for long-term exposure and takes no
#: rotations; ride grading is comfort, so this is the comfort set (docs/comfort.md).
SEAT_COMFORT_FACTORS: Mapping[str, float] = MappingProxyType(
    {"x": 1.0, "y": 1.0, "z": 1.0, "rx": 0.63, "ry": 0.40, "rz": 0.20})

_Q_BUTTERWORTH = 1.0 / math.sqrt(2.0)
#: Relative level to which the filter's impulse response has decayed at the end of
#: the zero padding used by :func:`apply_weighting` (time-aliasing bound).
_IMPULSE_DECAY = 1e-12
#: Default relative tolerance on the sampling interval (see :func:`check_time_base`).
DT_RTOL = 1e-6
#: Level to which the weighting filter's start transient has decayed (slowest pole's
#: envelope, relative to its start) when the assessment of a record that does not start
#: at rest begins: 1 % is 2.59 s for Wk, Wd and We (the 0.4 Hz band limit is the slowest
#: pole of all three).  On a 1 Hz sine it leaves crest factor 0.2 % and MTVV 0.05 % off
#: their closed forms (docs/comfort.md).
SETTLE_LEVEL = 0.01
#: A record starts at rest when the r.m.s. of its first REST_WINDOW_S is at most
#: REST_RTOL of the r.m.s. of the whole record (a simulated run from static equilibrium
#: over a flat lead-in; a measurement switched on with the car standing).
REST_WINDOW_S = 0.05
REST_RTOL = 0.01
#: Top of the frequency range the weightings evaluate (ISO 2631-1: 0.5 to 80 Hz for
#: health and comfort), Hz.  Below a sample rate of twice it (160 Hz) the record cannot
#: carry the weighted band and :func:`comfort_metrics` refuses it.
BAND_TOP_HZ = 80.0
MIN_SAMPLE_RATE_HZ = 2.0 * BAND_TOP_HZ


def sample_rate_warning(fs: float, name: str = "Wk") -> str | None:
    """A warning when ``fs`` carries the 0.5-80 Hz band but not the weighting's band
    limit f2 (100 Hz): the content between fs/2 and f2 is missing (a_w low by its share).
    ``None`` from 2 f2 (200 Hz) up."""
    f2 = _parameters(name).f2
    if MIN_SAMPLE_RATE_HZ <= fs < 2.0 * f2:
        return (f"the sampling rate {fs:g} Hz carries frequencies up to {fs / 2:g} Hz only, below the "
                f"{name} weighting's band limit {f2:g} Hz (sample at {2 * f2:g} Hz or more for the whole band)")
    return None


@dataclass(frozen=True)
class ComfortResult:
    """ISO 2631-1 comfort evaluation of one acceleration signal.

    Attributes
    ----------
    a_w : float
        Frequency-weighted r.m.s. acceleration over the whole signal (m/s^2).
    mtvv : float
        Maximum transient vibration value: maximum of the linear 1 s running r.m.s.
        (m/s^2).
    vdv : float
        Vibration dose value, (integral of a_w(t)^4 dt)^(1/4) (m/s^1.75).
    crest_factor : float
        max |a_w(t)| / a_w (-); NaN for an all-zero weighted signal.
    comfort_label : str
        ISO 2631-1 Annex C label of ``a_w`` (see :func:`comfort_label`).
    weighting : str
        Frequency weighting used (``"Wk"``, ``"Wd"`` or ``"We"``).
    duration : float
        Length of the assessed part of the signal, N * dt (s).
    settle : float
        Time dropped from the start of the record before the assessment (s): the
        weighting filter's settling time, 0 for a record that starts at rest.
    assessed_from, assessed_to : float
        First and last sample time of the assessed part, in the record's time base (s).
    """

    a_w: float
    mtvv: float
    vdv: float
    crest_factor: float
    comfort_label: str
    weighting: str
    duration: float
    settle: float = 0.0
    assessed_from: float = 0.0
    assessed_to: float = 0.0


# --------------------------------------------------------------------------- weighting


def _parameters(name: str) -> WeightingParameters:
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        known = ", ".join(WEIGHTINGS)
        raise SpecError(
            f"unknown frequency weighting {name!r}; expected one of {known}", key="weighting"
        ) from None


def _sections(name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """Factors (num, den) of the weighting, polynomials in s, descending powers."""
    p = _parameters(name)
    w = 2.0 * math.pi
    w1, w2, w4 = w * p.f1, w * p.f2, w * p.f4
    sections = [
        # band limiting high pass: s^2 / (s^2 + s w1/Q + w1^2)
        (np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / _Q_BUTTERWORTH, w1**2])),
        # band limiting low pass: w2^2 / (s^2 + s w2/Q + w2^2)
        (np.array([w2**2]), np.array([1.0, w2 / _Q_BUTTERWORTH, w2**2])),
    ]
    # a-v transition: (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)
    den_t = np.array([1.0, w4 / p.q4, w4**2])
    if math.isinf(p.f3):
        sections.append((np.array([w4**2]), den_t))
    else:
        w3 = w * p.f3
        sections.append((np.array([w4**2 / w3, w4**2]), den_t))
    if p.f5 is not None:
        # upward step: (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) (w5/w6)^2
        w5, w6 = w * p.f5, w * p.f6
        sections.append(
            (np.array([1.0, w5 / p.q5, w5**2]), np.array([1.0, w6 / p.q6, w6**2]))
        )
    return sections


def weighting_tf(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Analog transfer function of an ISO 2631-1 Annex A frequency weighting.

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        Weighting name.

    Returns
    -------
    num, den : numpy.ndarray
        Numerator and denominator coefficients of H(s), descending powers of s
        (s in rad/s), ``scipy.signal`` convention; the gain K is in ``num``.

    Raises
    ------
    SpecError
        If ``name`` is not a known weighting.
    """
    num, den = np.array([_parameters(name).k]), np.array([1.0])
    for n, d in _sections(name):
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def weighting_response(name: str, f_hz) -> np.ndarray:
    """Complex frequency response H(j 2 pi f) of a weighting.

    Evaluated section by section (better conditioned than the expanded polynomials).

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        Weighting name.
    f_hz : array_like
        Frequencies (Hz), any shape; 0 is allowed (the response is 0 there).

    Returns
    -------
    numpy.ndarray
        Complex response (-), same shape as ``f_hz``.
    """
    s = 2j * math.pi * np.asarray(f_hz, dtype=float)
    h = np.full(s.shape, complex(_parameters(name).k))
    for n, d in _sections(name):
        h = h * np.polyval(n, s) / np.polyval(d, s)
    return h


def weighting_magnitude(name: str, f_hz) -> np.ndarray:
    """Magnitude |H(j 2 pi f)| of a weighting (the factors of ISO 2631-1 Tables 3, 4).

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        Weighting name.
    f_hz : array_like
        Frequencies (Hz).

    Returns
    -------
    numpy.ndarray
        Weighting factor (-), same shape as ``f_hz``.
    """
    return np.abs(weighting_response(name, f_hz))


def _settling_time(name: str) -> float:
    """Time (s) for the slowest pole's impulse response to decay to _IMPULSE_DECAY."""
    return settling_time(name, _IMPULSE_DECAY)


def settling_time(name: str, level: float = SETTLE_LEVEL) -> float:
    """Time for the weighting filter's start transient to decay to ``level``.

    The envelope of the slowest pole, exp(-sigma t), reaches ``level`` at
    t = ln(1 / level) / sigma; sigma = 1.777 rad/s for Wk, Wd and We (the 0.4 Hz
    Butterworth band limit), so 2.59 s at the default 1 %.

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        Weighting name.
    level : float, optional
        Remaining fraction of the transient, in (0, 1).

    Returns
    -------
    float
        Settling time (s).
    """
    if not (isinstance(level, (int, float)) and 0.0 < level < 1.0):
        raise SpecError(f"settling level must be in (0, 1), got {level!r}", key="level")
    _, den = weighting_tf(name)
    sigma = float(np.min(-np.roots(den).real))
    return math.log(1.0 / level) / sigma


def starts_at_rest(a, fs: float, window_s: float = REST_WINDOW_S, rtol: float = REST_RTOL) -> bool:
    """Whether a record starts at rest: the r.m.s. of its first ``window_s`` is at most
    ``rtol`` times the r.m.s. of the whole record (an all-zero record is at rest).

    Parameters
    ----------
    a : array_like
        Acceleration, 1-D (m/s^2).
    fs : float
        Sample rate (Hz).
    window_s : float, optional
        Length of the start examined (s), at least one sample.
    rtol : float, optional
        Relative level (-).

    Returns
    -------
    bool
    """
    a = _check_signal(a)
    fs = _check_fs(fs)
    n = max(1, int(round(window_s * fs)))
    whole = float(np.sqrt(np.mean(a * a)))
    start = float(np.sqrt(np.mean(a[:n] ** 2)))
    return start <= rtol * whole


def _check_fs(fs) -> float:
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise SpecError(f"sample rate must be a number, got {fs!r}", key="fs") from None
    if not (math.isfinite(fs) and fs > 0.0):
        raise SpecError(f"sample rate must be finite and > 0 Hz, got {fs}", key="fs")
    return fs


def _check_signal(a, key: str = "a") -> np.ndarray:
    try:
        a = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise SpecError("signal must be a 1-D array of numbers", key=key) from None
    if a.ndim != 1 or a.size == 0:
        raise SpecError(f"signal must be a non-empty 1-D array, got shape {a.shape}", key=key)
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise SpecError(
            f"signal has {bad.size} non-finite value(s) (NaN/inf), first at sample "
            f"index {bad[0]}",
            key=key,
        )
    return a


def apply_weighting(a, fs: float, name: str = "Wk") -> np.ndarray:
    """Frequency-weight a uniformly sampled signal with the exact analog weighting.

    The signal is zero padded by the filter's settling time (the slowest pole's impulse
    response decays to 1e-12 of its initial value; 15.5 s for Wk/Wd/We), transformed
    with a real FFT, multiplied by the analog complex response H(j 2 pi f) at every
    bin and transformed back.  Because the padding is longer than the impulse
    response, circular convolution equals linear convolution: the result is the
    causal analog filter started from rest at the first sample (same start transient
    as a time-domain filter or an instrument switched on at t0), with the exact
    magnitude and phase at every frequency below Nyquist.  There is no bilinear
    frequency warping, so the accuracy does not degrade towards Nyquist.

    Parameters
    ----------
    a : array_like
        Acceleration samples, 1-D (m/s^2, or rad/s^2 for We).
    fs : float
        Sample rate (Hz).
    name : {"Wk", "Wd", "We"}
        Weighting name.

    Returns
    -------
    numpy.ndarray
        Weighted acceleration, same length and unit as ``a``.

    Raises
    ------
    SpecError
        Unknown weighting, non-positive sample rate, empty or non-finite signal.
    """
    a = _check_signal(a)
    fs = _check_fs(fs)
    n = a.size
    pad = int(math.ceil(_settling_time(name) * fs))
    length = sp_fft.next_fast_len(n + pad, real=True)
    spectrum = sp_fft.rfft(a, length)
    h = weighting_response(name, sp_fft.rfftfreq(length, 1.0 / fs))
    return sp_fft.irfft(spectrum * h, length)[:n]


# --------------------------------------------------------------------------- metrics


def weighted_rms(aw) -> float:
    """R.m.s. of a (weighted) signal over its whole length, ISO 2631-1 eq. (1).

    Parameters
    ----------
    aw : array_like
        Frequency-weighted acceleration (m/s^2).

    Returns
    -------
    float
        a_w = sqrt(mean(aw^2)) (m/s^2).
    """
    aw = _check_signal(aw, key="aw")
    return float(np.sqrt(np.mean(aw * aw)))


def running_rms(aw, fs: float, window_s: float = 1.0, method: str = "linear") -> np.ndarray:
    """Running r.m.s. of a weighted signal, ISO 2631-1 6.3.1.

    ``"linear"`` (the default, eq. 2): a_w(t0) = [1/tau int_{t0-tau}^{t0} a_w^2 dt]^(1/2)
    with tau = ``window_s`` rounded to W = round(tau fs) samples; the value at sample
    n is sqrt(sum(aw[n-W+1 .. n]^2) / W).  ``"exponential"`` (eq. 3, ISO 8041):
    a_w(t0) = [1/tau int_{-inf}^{t0} a_w^2(t) exp((t - t0)/tau) dt]^(1/2), evaluated
    exactly for a signal held constant over each sample interval.

    For both, the signal is taken as zero before its first sample (an instrument
    switched on at t0), so the output has the input's length; for the linear window
    the first W-1 values are partial windows divided by the full W, which never exceed
    the first full window, so ``max(running_rms(...))`` is the MTVV over full windows.

    Parameters
    ----------
    aw : array_like
        Frequency-weighted acceleration, 1-D (m/s^2).
    fs : float
        Sample rate (Hz).
    window_s : float, optional
        Integration time tau (s); the standard's value is 1 s.
    method : {"linear", "exponential"}, optional
        Integration type.

    Returns
    -------
    numpy.ndarray
        Running r.m.s. (m/s^2), value at each sample time (window ending there).

    Raises
    ------
    SpecError
        Bad signal, sample rate, window (must be at least one sample) or method.
    """
    aw = _check_signal(aw, key="aw")
    fs = _check_fs(fs)
    if not (isinstance(window_s, (int, float)) and math.isfinite(window_s) and window_s > 0):
        raise SpecError(
            f"window must be a finite time > 0 s, got {window_s!r}", key="window_s"
        )
    sq = aw * aw
    if method == "linear":
        width = int(round(window_s * fs))
        if width < 1:
            raise SpecError(
                f"window of {window_s} s is shorter than one sample at {fs} Hz", key="window_s"
            )
        csum = np.concatenate(([0.0], np.cumsum(sq)))
        idx = np.arange(1, aw.size + 1)
        ms = (csum[idx] - csum[np.maximum(idx - width, 0)]) / width
    elif method == "exponential":
        from scipy.signal import lfilter

        alpha = math.exp(-1.0 / (window_s * fs))
        ms = lfilter([1.0 - alpha], [1.0, -alpha], sq)
    else:
        raise SpecError(
            f"unknown running r.m.s. method {method!r}; expected 'linear' or 'exponential'",
            key="method",
        )
    # cumulative-sum round-off can leave tiny negatives after a loud passage
    return np.sqrt(np.maximum(ms, 0.0))


def vdv(aw, fs: float) -> float:
    """Vibration dose value, ISO 2631-1 6.3.2 eq. (5).

    VDV = (integral of a_w(t)^4 dt)^(1/4), rectangle rule: (sum(aw^4) / fs)^(1/4).
    A dose, not a mean: it grows with duration as T^(1/4) for stationary vibration.

    Parameters
    ----------
    aw : array_like
        Frequency-weighted acceleration, 1-D (m/s^2).
    fs : float
        Sample rate (Hz).

    Returns
    -------
    float
        VDV (m/s^1.75).
    """
    aw = _check_signal(aw, key="aw")
    fs = _check_fs(fs)
    sq = aw * aw
    return float((np.sum(sq * sq) / fs) ** 0.25)


def vibration_total_value(a_w: Mapping[str, float], factors: Mapping[str, float] = SEAT_COMFORT_FACTORS) -> float:
    """Point vibration total value a_v = sqrt(sum_i (k_i a_wi)^2), ISO 2631-1 8.2.2-8.2.3.

    Parameters
    ----------
    a_w : mapping
        Weighted r.m.s. per axis, keys of ``factors`` (``"x"``, ``"y"``, ``"z"`` in
        m/s^2; ``"rx"``, ``"ry"``, ``"rz"`` in rad/s^2); an axis not given is taken as
        not vibrating (the 7-DOF ride model has no yaw).
    factors : mapping, optional
        Multiplying factors k per axis (-, m/rad for rotations); default the comfort,
        seat-surface set :data:`SEAT_COMFORT_FACTORS`.

    Returns
    -------
    float
        a_v (m/s^2); NaN if any given a_w is NaN.

    Raises
    ------
    SpecError
        An axis without a factor, or a negative a_w.
    """
    total = 0.0
    for axis, value in a_w.items():
        if axis not in factors:
            raise SpecError(f"expected an axis of {sorted(factors)}, got {axis!r}", key="a_w")
        value = float(value)
        if value < 0.0:
            raise SpecError(f"expected a weighted r.m.s. >= 0 on axis {axis}, got {value!r}", key="a_w")
        total += (float(factors[axis]) * value) ** 2
    return float(math.sqrt(total))


def crest_factor(aw) -> float:
    """Crest factor max|a_w(t)| / a_w, ISO 2631-1 6.2.1.

    Parameters
    ----------
    aw : array_like
        Frequency-weighted acceleration, 1-D (m/s^2).

    Returns
    -------
    float
        Crest factor (-); NaN when the signal is identically zero.
    """
    aw = _check_signal(aw, key="aw")
    rms = float(np.sqrt(np.mean(aw * aw)))
    return float(np.max(np.abs(aw)) / rms) if rms > 0.0 else math.nan


def comfort_label(a_w: float) -> str:
    """ISO 2631-1 Annex C comfort label of a weighted r.m.s. acceleration.

    The standard's bands overlap (0.315-0.63, 0.5-1, 0.8-1.6, 1.25-2.5, > 2 m/s^2).
    This rule makes them disjoint by ending each band at the standard's upper limit
    for it, lower bound inclusive: < 0.315 not uncomfortable; [0.315, 0.63) a little;
    [0.63, 1.0) fairly; [1.0, 1.6) uncomfortable; [1.6, 2.5) very; >= 2.5 extremely
    uncomfortable.  Each resulting interval lies inside the standard's band.

    Parameters
    ----------
    a_w : float
        Weighted r.m.s. acceleration, >= 0 (m/s^2).

    Returns
    -------
    str
        The label, lower case.

    Raises
    ------
    SpecError
        If ``a_w`` is negative or not finite.
    """
    value = float(a_w)
    if not (math.isfinite(value) and value >= 0.0):
        raise SpecError(f"a_w must be finite and >= 0 m/s^2, got {a_w!r}", key="a_w")
    label = COMFORT_BOUNDARIES[0][1]
    for lower, name in COMFORT_BOUNDARIES:
        if value >= lower:
            label = name
    return label


# --------------------------------------------------------------------------- top level


def check_time_base(t, rtol: float = DT_RTOL) -> float:
    """Check that a time vector is strictly increasing and uniform; return fs.

    Every interval dt_i must satisfy |dt_i - dt| <= rtol * dt + 8 eps max|t|, with dt
    the median interval; the second term is the round-off of the stored time stamps
    themselves.  The rate returned is (N - 1) / (t[-1] - t[0]).

    Parameters
    ----------
    t : array_like
        Sample times, 1-D, at least 2 values (s).
    rtol : float, optional
        Relative tolerance on the interval (-), default 1e-6.

    Returns
    -------
    float
        Sample rate 1/dt (Hz).

    Raises
    ------
    SpecError
        (key ``"t"``) non-finite, fewer than 2 samples, not strictly increasing, or
        non-uniform, naming the offending intervals (the first three) and their count.
    """
    t = _check_signal(t, key="t")
    if t.size < 2:
        raise SpecError("time base needs at least 2 samples", key="t")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise SpecError(
            f"time must be strictly increasing; sample {i + 1} (t = {float(t[i + 1]):.12g} s) "
            f"follows t = {float(t[i]):.12g} s",
            key="t",
        )
    dt = (t[-1] - t[0]) / (t.size - 1)
    # judged against the median interval, so the offending intervals are the ones named
    # (against the mean, one bad interval shifts the mean and every interval looks bad)
    ref = float(np.median(steps))
    tol = rtol * ref + 8.0 * np.finfo(float).eps * float(np.max(np.abs(t)))
    dev = np.abs(steps - ref)
    bad = np.flatnonzero(dev > tol)
    if bad.size:
        named = ", ".join(f"{int(i)} -> {int(i) + 1} ({float(steps[i]):.9g} s)" for i in bad[:3])
        more = f" and {bad.size - 3} more" if bad.size > 3 else ""
        raise SpecError(
            f"time base is not uniform: the sampling interval is {ref:.9g} s (median) but "
            f"{bad.size} interval(s) differ from it by more than {rtol:g} relative: between samples "
            f"{named}{more}; resample to a constant step",
            key="t",
        )
    return float(1.0 / dt)


def comfort_metrics(
    t, a, weighting: str = "Wk", window_s: float = 1.0, rtol: float = DT_RTOL, settle=0.0
) -> ComfortResult:
    """ISO 2631-1 comfort evaluation of a uniformly sampled acceleration signal.

    Weights ``a`` (:func:`apply_weighting`, from rest at the first sample), drops the
    first ``settle`` seconds of the weighted signal, and evaluates a_w, MTVV (maximum of
    the linear running r.m.s.), VDV, crest factor and the Annex C label on the rest.

    Parameters
    ----------
    t : array_like
        Sample times, strictly increasing and uniform (s).
    a : array_like
        Acceleration, same length as ``t`` (m/s^2; rad/s^2 for We).
    weighting : {"Wk", "Wd", "We"}, optional
        Frequency weighting: Wk vertical, Wd horizontal, We rotational.
    window_s : float, optional
        Running r.m.s. integration time tau (s), 1 s in the standard.
    rtol : float, optional
        Relative tolerance on the sampling interval, see :func:`check_time_base`.
    settle : float or "auto", optional
        Time dropped from the start (s), rounded to whole samples; default 0 (a record
        that starts at rest, such as a simulated run).  ``"auto"``: the weighting's
        :func:`settling_time` when the record does not :func:`starts_at_rest`, else 0.

    Returns
    -------
    ComfortResult
        The evaluation; ``duration`` is the assessed N * dt (s), ``settle`` and
        ``assessed_from`` / ``assessed_to`` say which part was assessed.

    Raises
    ------
    SpecError
        Unknown weighting; bad time base or a sampling rate below
        :data:`MIN_SAMPLE_RATE_HZ` (key ``"t"``); non-finite values, length
        mismatch, or a signal shorter than one running r.m.s. window (key ``"a"``); a
        negative ``settle`` or one that leaves less than one window (key ``"settle"``).
    """
    _parameters(weighting)
    fs = check_time_base(t, rtol=rtol)
    if fs < MIN_SAMPLE_RATE_HZ:
        raise SpecError(
            f"expected a sampling rate of at least {MIN_SAMPLE_RATE_HZ:g} Hz (a Nyquist frequency at the "
            f"{BAND_TOP_HZ:g} Hz top of the {weighting} band, ISO 2631-1), found {fs:.6g} Hz "
            f"(time step {1.0 / fs:.6g} s; is the time column in seconds?)",
            key="t",
        )
    t = np.asarray(t, dtype=float)
    n_t = t.size
    a = _check_signal(a, key="a")
    if a.size != n_t:
        raise SpecError(f"signal has {a.size} samples but the time base has {n_t}", key="a")
    width = int(round(window_s * fs))
    if a.size < width:
        raise SpecError(
            f"signal is too short: {a.size} samples ({a.size / fs:g} s at {fs:g} Hz); "
            f"at least one running r.m.s. window of {window_s:g} s ({width} samples) "
            "is needed",
            key="a",
        )
    auto = isinstance(settle, str)
    if auto:
        if settle != "auto":
            raise SpecError(f"expected a time >= 0 s or 'auto', got {settle!r}", key="settle")
        settle = 0.0 if starts_at_rest(a, fs) else settling_time(weighting)
    if isinstance(settle, bool) or not isinstance(settle, (int, float)) or not (
            math.isfinite(settle) and settle >= 0.0):
        raise SpecError(f"expected a time >= 0 s or 'auto', got {settle!r}", key="settle")
    skip = int(round(min(settle, a.size / fs) * fs))  # a huge settle (1e308) would overflow int()
    if a.size - skip < width and auto:
        raise SpecError(
            f"the record does not start at rest and its {a.size / fs:g} s are too short to drop the "
            f"weighting filter's {settle:.3g} s settling time and keep a {window_s:g} s window; give a "
            "settling time explicitly (0 assesses the whole record, start transient included)",
            key="settle",
        )
    if a.size - skip < width:
        raise SpecError(
            f"dropping {settle:g} s of settling leaves {max(a.size - skip, 0) / fs:g} s of the "
            f"{a.size / fs:g} s record, less than one running r.m.s. window of {window_s:g} s",
            key="settle",
        )
    aw = apply_weighting(a, fs, weighting)[skip:]
    a_w = weighted_rms(aw)
    return ComfortResult(
        a_w=a_w,
        mtvv=float(np.max(running_rms(aw, fs, window_s))),
        vdv=vdv(aw, fs),
        crest_factor=crest_factor(aw),
        comfort_label=comfort_label(a_w),
        weighting=weighting,
        duration=aw.size / fs,
        settle=skip / fs,
        assessed_from=float(t[skip]),
        assessed_to=float(t[-1]),
    )
