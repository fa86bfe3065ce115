"""Comfort of measured records: the weighting filter's settling time is dropped from a
record that does not start at rest (``comfort --settle``, default ``auto``); a record that
starts at rest (a simulated run) is assessed whole, unchanged.

Closed forms for a pure sine a(t) = A sin(2 pi f t) after the filter has settled: the
weighted signal is a sine of amplitude |W(f)| A, so crest factor sqrt(2), MTVV (1 s
window, whole periods of 1 Hz) = a_w = |W(f)| A / sqrt(2), VDV = |W(f)| A (3 T / 8)^(1/4).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rh_exudyn.cli import main
from rh_exudyn.metrics import comfort as cf

FS = 1000.0


def _write(path, t, a):
    np.savetxt(path, np.column_stack([t, a]), delimiter=",", header="t,seat_az", comments="", fmt="%.17g")
    return path


@pytest.mark.parametrize("phase", [0.0, math.pi / 2])  # sin and cos: a record cut mid-signal
def test_one_hertz_sine_crest_and_mtvv(tmp_path, capsys, phase):
    t = np.arange(0.0, 20.0, 1.0 / FS)
    a = np.sin(2 * math.pi * t + phase)
    path = _write(tmp_path / "sine.csv", t, a)
    assert main(["comfort", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    steady = cf.weighting_magnitude("Wk", 1.0) / math.sqrt(2)
    assert out["starts_at_rest"] is False
    assert out["settle"] == pytest.approx(cf.settling_time("Wk"), abs=1.0 / FS)  # 2.59 s
    assert out["assessed_from"] == pytest.approx(out["settle"], abs=1e-12)
    # measured: crest 0.18 % (sin) / 0.09 % (cos) off sqrt(2); MTVV 0.045 % / 0.010 % off
    assert out["crest_factor"] == pytest.approx(math.sqrt(2), rel=5e-3)
    assert out["mtvv"] == pytest.approx(steady, rel=1e-3)
    # a_w over 17.41 s (not whole periods) and VDV over the assessed duration
    assert out["a_w"] == pytest.approx(steady, rel=3e-3)
    vdv = cf.weighting_magnitude("Wk", 1.0) * (3 * out["duration"] / 8) ** 0.25
    assert out["vdv"] == pytest.approx(vdv, rel=3e-3)
    # without the settling drop the start transient inflates both (the figures:
    # crest 1.49 / 2.39 and MTVV 6 % / 5 % high): this is what the default fixes
    whole = cf.comfort_metrics(t, a, settle=0.0)
    assert abs(whole.crest_factor / math.sqrt(2) - 1) > 0.04
    assert whole.mtvv / steady - 1 > 0.03


def test_record_at_rest_is_assessed_whole_and_unchanged(tmp_path, capsys):
    # 1 s at rest, then a 3 Hz burst: what a simulated run from static equilibrium looks like
    t = np.arange(0.0, 8.0, 1.0 / FS)
    a = np.where(t >= 1.0, np.sin(2 * math.pi * 3.0 * (t - 1.0)), 0.0)
    assert cf.starts_at_rest(a, FS)
    auto, zero = cf.comfort_metrics(t, a, settle="auto"), cf.comfort_metrics(t, a)
    assert auto == zero and auto.settle == 0.0 and auto.assessed_from == 0.0
    path = _write(tmp_path / "rest.csv", t, a)
    assert main(["comfort", str(path)]) == 0
    text = capsys.readouterr().out
    assert "assessed" in text and "t = 0.000 .. 7.999 s; whole record (starts at rest)" in text


def test_simulated_run_starts_at_rest(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["ride", "compact_hatchback", "cats_eyes", "--duration", "1.5", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["comfort", str(out / "timeseries.csv"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["starts_at_rest"] is True and res["settle"] == 0.0 and res["assessed_from"] == 0.0


def test_table_says_what_was_dropped(tmp_path, capsys):
    t = np.arange(0.0, 10.0, 1.0 / FS)
    path = _write(tmp_path / "sine.csv", t, np.sin(2 * math.pi * t))
    assert main(["comfort", str(path), "--settle", "4"]) == 0
    text = capsys.readouterr().out
    assert "t = 4.000 .. 9.999 s; first 4.000 s dropped: weighting filter settling" in text
    assert "duration                   6.000 s" in text


@pytest.mark.parametrize("value, fragment", [("-1", "expected a time >= 0 s"), ("abc", "expected a time"),
                                             ("9.5", "less than one running r.m.s. window")])
def test_bad_settle(tmp_path, capsys, value, fragment):
    t = np.arange(0.0, 10.0, 1.0 / FS)
    path = _write(tmp_path / "sine.csv", t, np.sin(2 * math.pi * t))
    assert main(["comfort", str(path), "--settle", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--settle" in err and fragment in err


def test_short_record_not_at_rest_asks_for_an_explicit_settle(tmp_path, capsys):
    t = np.arange(0.0, 3.0, 1.0 / FS)
    path = _write(tmp_path / "short.csv", t, np.sin(2 * math.pi * t))
    assert main(["comfort", str(path)]) == 2
    err = capsys.readouterr().err
    assert "does not start at rest" in err and "--settle" in err
