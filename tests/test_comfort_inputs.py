"""comfort on ride's own time series, on records sampled too slowly for the weighting,
and on non-uniform time bases (which interval is named)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.metrics import comfort as cf
from rh_exudyn.sim.ride_model import column_names


def _write(path, t, a, header="t,a"):
    np.savetxt(path, np.column_stack([t, a]), delimiter=",", header=header, comments="", fmt="%.17g")
    return path


def test_comfort_on_rides_own_timeseries_agrees_with_ride(cli, write_csv, tmp_path):
    """A 1 % grade from t = 0 (the car accelerates at once: the first 0.05 s are not
    'quiet') and a 1.5 s run (too short to drop 2.59 s): ride assesses its run whole from
    static equilibrium, and comfort on ride's timeseries.csv must give the same a_w
    (before: refused, or 2.59 s dropped).  Reference: ride's summary.json seat_aw; the
    CSV keeps 9 significant digits, so 1e-6 relative."""
    road = write_csv("grade.csv", [(0, 0, 0), (20, 0.2, 0.2), (20.5, 0.21, 0.21), (60, 0.6, 0.6)])
    out = tmp_path / "run"
    code, _, err = cli("ride", "compact_hatchback", "--road-csv", road, "--speed", 50, "--duration", 1.5,
                       "--out", out)
    assert code == 0, err
    seat_aw = json.loads((out / "summary.json").read_text())["features"]["seat_aw"]
    code, text, err = cli("comfort", out / "timeseries.csv", "--json")
    assert code == 0, err
    res = json.loads(text)
    assert res["settle"] == 0.0 and res["starts_at_rest"] is True
    assert res["a_w"] == pytest.approx(seat_aw, rel=1e-6)


def test_ride_header_does_not_hide_a_cut_record(cli, tmp_path):
    """The same header on a record whose first row is not at rest (a 1 Hz cosine, cut
    mid-signal) is still settled: only a run from equilibrium is assessed whole."""
    t = np.arange(0.0, 8.0, 1e-3)
    names = column_names()
    data = np.zeros((t.size, len(names)))
    data[:, 0] = t
    data[:, names.index("seat_az")] = np.cos(2 * math.pi * t)
    path = tmp_path / "timeseries.csv"
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    code, text, err = cli("comfort", path, "--json")
    assert code == 0, err
    # settling time to 1 % of the Wk filter (docs/comfort.md), rounded to whole samples
    assert json.loads(text)["settle"] == pytest.approx(cf.settling_time("Wk"), abs=1e-3)


def test_time_in_milliseconds_is_refused(cli, tmp_path):
    """t written in ms (1 ms samples read as 1 s): 1 Hz cannot carry the weighted band
    (Nyquist 0.5 Hz < 80 Hz); before, a_w came out ~1e-4 m/s^2, 'not uncomfortable'."""
    k = np.arange(5000)
    path = _write(tmp_path / "t_ms.csv", k * 1.0, np.sin(2 * math.pi * 5.0 * k / 1000))
    code, _, err = cli("comfort", path)
    assert code == 2
    assert str(path) in err and ": t: " in err and "found 1 Hz" in err and "at least 160 Hz" in err


@pytest.mark.parametrize("fs, warned", [(180.0, True), (1000.0, False)])
def test_rate_between_band_top_and_band_limit_warns(cli, tmp_path, fs, warned):
    """Nyquist 90 Hz: the 0.5-80 Hz range is carried, the band limit f2 = 100 Hz is not
    (warning); 1 kHz carries everything (no warning)."""
    t = np.arange(0.0, 5.0, 1.0 / fs)
    path = _write(tmp_path / "r.csv", t, np.sin(2 * math.pi * 3.0 * t))
    code, _, err = cli("comfort", path)
    assert code == 0
    assert ("warning" in err) is warned


def test_non_uniform_time_names_the_bad_interval():
    """t = k/1000 with every sample from k = 1000 on shifted by +0.3 ms: the only bad
    interval is 999 -> 1000 (before: 'between samples 0 and 1 ... 19999 such')."""
    t = np.arange(20000) / 1000.0
    t[1000:] += 0.0003
    with pytest.raises(SpecError, match=r"1 interval\(s\) differ .* between samples 999 -> 1000 \(0\.0013 s\)"):
        cf.check_time_base(t)
