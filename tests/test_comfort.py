"""Tests of rh_exudyn.metrics.comfort (ISO 2631-1 comfort processing) and ``rh-exudyn comfort``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import signal

from rh_exudyn.metrics import comfort as cf
from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError

# One-third-octave nominal frequencies 0.5 Hz .. 80 Hz (bands -3 .. 19).  The standard
# tabulates the weighting at these *nominal* frequencies (the factors computed at the
# exact 10^(n/10) Hz differ from the table by up to 1.4 %).
F_NOMINAL = [0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0,
             12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0]

# ISO 2631-1:1997 Table 3 (principal weightings Wk, Wd) and Table 4 (additional
# weightings, column We), weighting factor x 1000 at F_NOMINAL, 3 significant figures.
TABLE = {
    "Wk": [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988,
           902, 768, 636, 513, 405, 314, 246, 186, 132],
    # Wd at 10 Hz is printed as 212 in Table 3; that is a misprint: the normative
    # Annex A definition gives 201.7, and the neighbours follow the 1/f asymptote
    # (253 at 8 Hz -> 202 at 10 Hz -> 161 at 12.5 Hz).  202 is used here.
    "Wd": [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 202,
           161, 125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1],
    "We": [862, 939, 941, 880, 772, 632, 512, 409, 323, 253, 202, 160, 125, 100,
           80.1, 62.5, 50.0, 39.9, 31.6, 24.7, 19.4, 14.8, 10.5],
}


def sine(f, amplitude, duration, fs):
    """Samples t = k/fs, k = 0..N-1, N = duration*fs, of amplitude*sin(2 pi f t)."""
    t = np.arange(int(round(duration * fs))) / fs
    return t, amplitude * np.sin(2.0 * np.pi * f * t)


# ------------------------------------------------------------------------ weightings


@pytest.mark.parametrize("name", ["Wk", "Wd", "We"])
def test_magnitude_matches_iso_table(name):
    computed = cf.weighting_magnitude(name, F_NOMINAL)
    table = np.array(TABLE[name]) / 1000.0
    # tolerance 0.5 %: the table is rounded to 3 significant figures (<= 0.5 % rel.)
    np.testing.assert_allclose(computed, table, rtol=5e-3, atol=0)


@pytest.mark.parametrize("name", ["Wk", "Wd", "We"])
def test_tf_polynomials_match_sectioned_response(name):
    num, den = cf.weighting_tf(name)
    f = np.logspace(-1, 3, 200)
    _, h = signal.freqs(num, den, worN=2 * np.pi * f)
    # reference: the section-by-section response; the two forms differ by round-off
    np.testing.assert_allclose(h, cf.weighting_response(name, f), rtol=1e-9)
    # the band-limiting high pass makes the DC response exactly zero
    assert cf.weighting_magnitude(name, 0.0) == 0.0
    # all poles in the open left half plane (stable analog filter)
    assert np.all(np.roots(den).real < 0)


def test_wk_parameters_give_step_of_two():
    # Annex A: the upward step's gain goes from (w5/w6)^2 = (2.37/3.35)^2 at DC to 1;
    # num/den of the step section at s = 0 give w5^2/w6^2
    p = cf.WEIGHTINGS["Wk"]
    assert (p.f1, p.f2, p.f3, p.f4, p.q4) == (0.4, 100.0, 12.5, 12.5, 0.63)
    assert (p.f5, p.q5, p.f6, p.q6, p.k) == (2.37, 0.91, 3.35, 0.91, 1.0)
    num, den = cf._sections("Wk")[-1]
    assert num[-1] / den[-1] == pytest.approx((2.37 / 3.35) ** 2, rel=1e-12)


def test_unknown_weighting():
    with pytest.raises(SpecError, match="unknown frequency weighting 'Wz'"):
        cf.weighting_tf("Wz")
    with pytest.raises(SpecError, match="unknown frequency weighting"):
        cf.apply_weighting(np.zeros(10), 1000.0, "Wb")


# ---------------------------------------------------------------- digital application


@pytest.mark.parametrize("name", ["Wk", "Wd", "We"])
@pytest.mark.parametrize("fs", [1000.0, 2000.0])
def test_apply_weighting_sine_rms_equals_analog_magnitude(name, fs):
    # 20 s of sine; the last 4 s (integer number of periods for every frequency
    # below) are evaluated, after the start transient (slowest pole decays as
    # exp(-1.78 t): < 1e-12 after 16 s).
    for f in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0]:
        t, x = sine(f, 1.0, 20.0, fs)
        y = cf.apply_weighting(x, fs, name)
        tail = t >= 16.0
        rms_out = np.sqrt(np.mean(y[tail] ** 2))
        expected = cf.weighting_magnitude(name, f) * np.sqrt(np.mean(x[tail] ** 2))
        # the FFT application is exact to ~3e-8 (measured); 1e-6 leaves margin, far
        # inside the 1 % that a bilinear IIR at fs = 1 kHz would miss (3.4 % at 80 Hz)
        assert rms_out == pytest.approx(expected, rel=1e-6), f


def test_apply_weighting_phase_matches_analog():
    fs, f = 1000.0, 6.3
    t, x = sine(f, 1.0, 20.0, fs)
    y = cf.apply_weighting(x, fs, "Wk")
    h = complex(cf.weighting_response("Wk", f))
    expected = abs(h) * np.sin(2 * np.pi * f * t + np.angle(h))
    # skip the start transient (16 s) and the last 0.1 s: the band-limited response
    # is not exactly causal, so the abrupt end of the record disturbs the last ~20
    # samples by up to 1.4e-6 (measured)
    tail = (t >= 16.0) & (t < 19.9)
    # reference: analog steady-state response |H| sin(wt + arg H)
    np.testing.assert_allclose(y[tail], expected[tail], rtol=0, atol=1e-7)


def test_apply_weighting_is_causal_without_wraparound():
    # changing the second half of the input must not change the first half of the
    # output (no circular wrap-around of the zero-padded FFT)
    fs = 1000.0
    rng = np.random.default_rng(1)
    x = rng.standard_normal(8000)
    x2 = x.copy()
    x2[4000:] = 10.0 * rng.standard_normal(4000)
    y, y2 = cf.apply_weighting(x, fs, "Wk"), cf.apply_weighting(x2, fs, "Wk")
    scale = np.max(np.abs(y2))
    # only the band-limiting precursor (<= 0.2 % of an impulse peak, decaying ~1/k)
    # reaches back; 200 samples (0.2 s) before the change it is below 1e-3 of scale
    assert np.max(np.abs(y[:3800] - y2[:3800])) < 1e-3 * scale
    # a zero input gives a zero output
    assert np.all(cf.apply_weighting(np.zeros(1000), fs, "Wd") == 0.0)


# --------------------------------------------------------------------------- metrics


def test_vdv_of_sine_closed_form():
    # closed form: integral over integer periods of (A sin)^4 = A^4 * 3/8 * T
    fs, f, amplitude, duration = 1000.0, 5.0, 2.0, 8.0
    _, x = sine(f, amplitude, duration, fs)
    expected = (amplitude**4 * 3.0 / 8.0 * duration) ** 0.25
    # the rectangle rule is exact for sin^4 sampled over whole periods (> 4 samples
    # per period), so only round-off remains
    assert cf.vdv(x, fs) == pytest.approx(expected, rel=1e-12)


def test_running_rms_of_stationary_sine_and_mtvv():
    fs, f, amplitude = 1000.0, 5.0, 1.5
    _, x = sine(f, amplitude, 10.0, fs)
    r = cf.running_rms(x, fs, 1.0)
    assert r.shape == x.shape
    # every full 1 s window holds 5 whole periods: mean of sin^2 is exactly 1/2
    np.testing.assert_allclose(r[999:], amplitude / math.sqrt(2), rtol=1e-12)
    # MTVV = max of the running r.m.s. = the r.m.s. of the stationary sine
    assert np.max(r) == pytest.approx(amplitude / math.sqrt(2), rel=1e-12)


def test_running_rms_of_burst():
    # zero, then a 2 s burst of a 10 Hz sine (amplitude 2) from t = 3 s to 5 s, then zero
    fs, amplitude = 1000.0, 2.0
    t = np.arange(10000) / fs
    x = np.where((t >= 3.0) & (t < 5.0), amplitude * np.sin(2 * np.pi * 10.0 * t), 0.0)
    r = cf.running_rms(x, fs, 1.0)
    rms = amplitude / math.sqrt(2)
    # windows ending at sample n cover samples n-999..n.  References: windows fully
    # outside the burst are 0; fully inside are A/sqrt(2); a window holding 0.5 s
    # (5 whole periods) of burst is sqrt(0.5) A/sqrt(2).  Round-off tolerance only.
    assert np.max(np.abs(r[:3000])) == 0.0
    assert r[3999] == pytest.approx(rms, rel=1e-12)
    assert r[4999] == pytest.approx(rms, rel=1e-12)
    assert r[3499] == pytest.approx(rms * math.sqrt(0.5), rel=1e-12)
    assert r[5499] == pytest.approx(rms * math.sqrt(0.5), rel=1e-12)
    assert np.max(np.abs(r[5999:])) < 1e-12  # cumulative-sum round-off only
    assert np.max(r) == pytest.approx(rms, rel=1e-12)


def test_running_rms_exponential_step():
    # constant c from t = 0: exact exponential average of c^2 held over each sample
    # interval is c^2 (1 - exp(-(n+1) dt / tau))
    fs, c, tau = 100.0, 0.7, 1.0
    r = cf.running_rms(np.full(500, c), fs, tau, method="exponential")
    n = np.arange(500)
    np.testing.assert_allclose(r, c * np.sqrt(1 - np.exp(-(n + 1) / (tau * fs))), rtol=1e-12)
    with pytest.raises(SpecError, match="unknown running r.m.s. method"):
        cf.running_rms(np.ones(10), fs, method="box")


def test_crest_factor_of_sine():
    # reference: peak/r.m.s. of a sine is sqrt(2); the 5 Hz sine at 1 kHz has a sample
    # exactly at its peak, so only round-off remains
    _, x = sine(5.0, 3.0, 2.0, 1000.0)
    assert cf.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-12)
    assert math.isnan(cf.crest_factor(np.zeros(100)))


@pytest.mark.parametrize(
    "a_w, label",
    [
        (0.0, "not uncomfortable"),
        (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.6299, "a little uncomfortable"),
        (0.63, "fairly uncomfortable"),
        (0.9999, "fairly uncomfortable"),
        (1.0, "uncomfortable"),
        (1.5999, "uncomfortable"),
        (1.6, "very uncomfortable"),
        (2.4999, "very uncomfortable"),
        (2.5, "extremely uncomfortable"),
        (10.0, "extremely uncomfortable"),
    ],
)
def test_comfort_label_boundaries(a_w, label):
    assert cf.comfort_label(a_w) == label


def test_comfort_label_rejects_negative():
    with pytest.raises(SpecError):
        cf.comfort_label(-0.1)


def test_comfort_metrics_of_sine():
    fs, f, amplitude, duration = 1000.0, 5.0, 1.0, 60.0
    t, x = sine(f, amplitude, duration, fs)
    res = cf.comfort_metrics(t, x, "Wk")
    assert isinstance(res, cf.ComfortResult)
    steady = cf.weighting_magnitude("Wk", f) * amplitude / math.sqrt(2)
    # reference: steady-state |Wk(5 Hz)| A/sqrt(2).  The filter starts from rest, and
    # its start transient changes a_w by -0.05 % and MTVV by +0.26 % (measured) over
    # 60 s; tolerances 0.1 % and 0.5 %
    assert res.a_w == pytest.approx(steady, rel=1e-3)
    assert res.mtvv == pytest.approx(steady, rel=5e-3)
    # VDV of the steady weighted sine: (|W| A)^4 3/8 T; same transient tolerance
    peak = cf.weighting_magnitude("Wk", f) * amplitude
    expected_vdv = (peak**4 * 3 / 8 * duration) ** 0.25
    assert res.vdv == pytest.approx(expected_vdv, rel=1e-3)
    # a weighted sine keeps crest factor sqrt(2) apart from the start transient
    assert res.crest_factor == pytest.approx(math.sqrt(2), rel=5e-2)
    assert res.comfort_label == "fairly uncomfortable"  # a_w = 0.734 m/s^2
    assert res.weighting == "Wk"
    assert res.duration == pytest.approx(duration, rel=1e-12)  # N * dt
    with pytest.raises(AttributeError):
        res.a_w = 0.0  # frozen


def test_comfort_metrics_validation():
    t = np.arange(2000) / 1000.0
    a = np.zeros(2000)
    t_bad = t.copy()
    t_bad[700] += 1e-5  # 1 % jitter of one time stamp
    with pytest.raises(SpecError, match="not uniform") as exc:
        cf.comfort_metrics(t_bad, a)
    assert exc.value.key == "t"
    t_back = t.copy()
    t_back[5] = t_back[3]
    with pytest.raises(SpecError, match="strictly increasing"):
        cf.comfort_metrics(t_back, a)
    with pytest.raises(SpecError, match="too short") as exc:
        cf.comfort_metrics(t[:999], a[:999])  # 0.999 s < one 1 s window
    assert exc.value.key == "a"
    a_nan = a.copy()
    a_nan[10] = np.nan
    with pytest.raises(SpecError, match="non-finite"):
        cf.comfort_metrics(t, a_nan)
    with pytest.raises(SpecError, match="samples but the time base"):
        cf.comfort_metrics(t, a[:-1])
    with pytest.raises(SpecError, match="unknown frequency weighting"):
        cf.comfort_metrics(t, a, weighting="wk")
    # exactly one window (1000 samples at 1 kHz) is accepted
    assert cf.comfort_metrics(t[:1000], a[:1000]).duration == pytest.approx(1.0, rel=1e-12)


def test_time_base_rounded_to_microseconds_is_uniform():
    # time stamps printed with 6 decimals (as CSV writers do) parse with ~1e-13 s
    # error, far inside the 1e-6 relative tolerance on a 0.5 ms step
    t = np.array([float(f"{k * 0.0005 + 100.0:.6f}") for k in range(4000)])
    assert cf.check_time_base(t) == pytest.approx(2000.0, rel=1e-9)


# ------------------------------------------------------------------------------- CLI

JSON_KEYS = {"a_w", "mtvv", "vdv", "crest_factor", "comfort_label", "weighting", "duration", "settle",
             "assessed_from", "assessed_to", "starts_at_rest"}


def write_csv(path, columns, fmt="%.17g"):
    names = list(columns)
    data = np.column_stack([columns[n] for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt=fmt)
    return path


@pytest.fixture
def seat_csv(tmp_path):
    t, az = sine(4.0, 0.5, 5.0, 1000.0)
    _, ax = sine(2.0, 0.3, 5.0, 1000.0)
    return write_csv(tmp_path / "run.csv", {"t": t, "seat_ax": ax, "seat_az": az}), t, az, ax


def test_cli_json(seat_csv, capsys):
    path, t, az, ax = seat_csv
    assert main(["comfort", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == JSON_KEYS
    # default column is seat_az; a sine does not start at rest: the CLI's default drops
    # the weighting filter's settling time
    ref = cf.comfort_metrics(t, az, "Wk", settle="auto")
    assert ref.settle == pytest.approx(cf.settling_time("Wk"), abs=1e-3) and out["starts_at_rest"] is False
    # the CSV carries 17 significant digits, so the values agree to round-off
    for key in ("a_w", "mtvv", "vdv", "crest_factor", "duration"):
        assert out[key] == pytest.approx(getattr(ref, key), rel=1e-9), key
    assert out["comfort_label"] == ref.comfort_label
    assert out["weighting"] == "Wk"


def test_cli_column_and_weighting(seat_csv, capsys):
    path, t, az, ax = seat_csv
    argv = ["comfort", str(path), "--column", "seat_ax", "--weighting", "Wd", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    # reference: the library on the same samples (round-off tolerance)
    assert out["a_w"] == pytest.approx(cf.comfort_metrics(t, ax, "Wd", settle="auto").a_w, rel=1e-9)
    assert out["weighting"] == "Wd"


def test_cli_table(seat_csv, capsys):
    path, *_ = seat_csv
    assert main(["comfort", str(path)]) == 0
    out = capsys.readouterr().out
    for text in ("seat_az", "Wk", "m/s^2", "m/s^1.75", "MTVV", "VDV", "crest factor"):
        assert text in out


def test_cli_single_column_is_default(tmp_path, capsys):
    t, a = sine(4.0, 0.5, 2.0, 1000.0)
    path = write_csv(tmp_path / "one.csv", {"t": t, "acc": a})
    # 2 s of a sine: too short to drop the 2.59 s settling time, so the whole record is asked for
    assert main(["comfort", str(path), "--json", "--settle", "0"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["a_w"] == pytest.approx(cf.comfort_metrics(t, a).a_w, rel=1e-9)  # round-off


def expect_bad(argv, capsys, *fragments):
    """Run the CLI, expect exit status 2 and one stderr line containing fragments."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    return err


def test_cli_ambiguous_column(tmp_path, capsys):
    t, a = sine(4.0, 0.5, 2.0, 1000.0)
    path = write_csv(tmp_path / "two.csv", {"t": t, "x": a, "y": a})
    expect_bad(["comfort", str(path)], capsys, str(path), "--column", "'x'", "'y'")


def test_cli_missing_column(seat_csv, capsys):
    path, *_ = seat_csv
    err = expect_bad(["comfort", str(path), "--column", "head_az"], capsys, str(path),
                     "head_az", "'seat_az'", "'seat_ax'", "'t'")
    assert "no such column" in err


def test_cli_missing_time_column(tmp_path, capsys):
    columns = {"time": np.arange(2000) / 1e3, "seat_az": np.zeros(2000)}
    path = write_csv(tmp_path / "not.csv", columns)
    expect_bad(["comfort", str(path)], capsys, str(path), "no time column 't'", "'time'")


def test_cli_missing_file(tmp_path, capsys):
    path = tmp_path / "nope.csv"
    expect_bad(["comfort", str(path), "--column", "seat_az"], capsys, str(path), "not found")


def test_cli_non_uniform_time(tmp_path, capsys):
    t = np.arange(3000) / 1000.0
    t[1500:] += 0.0004  # one 1.4 ms step
    path = write_csv(tmp_path / "jitter.csv", {"t": t, "seat_az": np.zeros(3000)})
    expect_bad(["comfort", str(path)], capsys, f"{path}: t:", "not uniform")


def test_cli_too_short(tmp_path, capsys):
    t, a = sine(4.0, 0.5, 0.5, 1000.0)
    path = write_csv(tmp_path / "short.csv", {"t": t, "seat_az": a})
    expect_bad(["comfort", str(path)], capsys, f"{path}: seat_az:", "too short")


def test_cli_nan(tmp_path, capsys):
    t, a = sine(4.0, 0.5, 2.0, 1000.0)
    a[99] = np.nan  # data row 100 -> line 101 (header is line 1)
    path = write_csv(tmp_path / "nan.csv", {"t": t, "seat_az": a})
    expect_bad(["comfort", str(path)], capsys, f"{path}: seat_az:", "non-finite", "line 101")


def test_cli_non_numeric_cell(tmp_path, capsys):
    t, a = sine(4.0, 0.5, 2.0, 1000.0)
    path = write_csv(tmp_path / "text.csv", {"t": t, "seat_az": a})
    lines = path.read_text().splitlines()
    lines[6] = lines[6].split(",")[0] + ",abc"  # line 7 of the file
    path.write_text("\n".join(lines) + "\n")
    expect_bad(["comfort", str(path)], capsys, f"{path}: seat_az:", "line 7", "'abc'")


def test_cli_bad_weighting_is_usage_error(seat_csv, capsys):
    path, *_ = seat_csv
    # argparse usage errors leave through SystemExit(2) (rh_exudyn.cli._Parser.error)
    with pytest.raises(SystemExit) as exc:
        main(["comfort", str(path), "--weighting", "Wz"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err
