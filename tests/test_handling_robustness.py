"""Robustness of the simulated handling path: the frequency metrics' definitions on
synthetic responses, the ramp rate near the critical speed, SIGINT, output paths.

Fast: the extraction is checked on synthetic signals (scipy transfer functions), the CLI
with the simulation replaced by a stub that records whether it ran.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import os
import signal
import threading

import numpy as np
import pytest
from scipy import signal as sps

from rh_exudyn.cli import main
from rh_exudyn.cli import handling as cli_handling
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.metrics import virtual_tests as vt
from rh_exudyn.report import handling as report
from rh_exudyn.sim import handling_model as hm
from rh_exudyn.study import correlate as corr
from rh_exudyn.units import DEG, G



pytestmark = pytest.mark.usefixtures("ctrl_c_raises")

def _response(f, h, coherence=None):
    return vt.SweepResponse(f=f, a_y=h, roll=np.full(f.shape, 0.01 + 0j),
                            coherence=np.ones(f.shape) if coherence is None else coherence)


# ------------------------------------------------------------------ null gain
def test_null_gain_is_the_first_true_minimum_not_a_deeper_later_dip():
    # a yaw zero pair at 1.6 Hz (gain minimum there), then a deeper roll-like notch at
    # 3.4 Hz: the null gain is the first minimum (the one eq. 9 predicts), not the global one
    f = np.arange(0.15, 3.6, 0.03)
    s = 2j * np.pi * f
    w0, wz, wr = 2 * np.pi * 1.0, 2 * np.pi * 1.6, 2 * np.pi * 3.4
    h = (6.0 * (s**2 + 0.3 * wz * s + wz**2) / wz**2 * w0**2 / (s**2 + 1.2 * w0 * s + w0**2)
         * (s**2 + 0.05 * wr * s + wr**2) / (s**2 + 0.6 * wr * s + wr**2))
    ref = f[np.argmin(np.abs(h[f < 2.5]))]  # the first minimum, on a 0.03 Hz grid
    m = vt.frequency_metrics(_response(f, h))
    assert m["null_gain_frequency_hz"] == pytest.approx(ref, abs=0.05)
    assert np.argmin(np.abs(h)) > np.argmin(np.abs(h[f < 2.5]))  # the global minimum is the later dip


def test_null_gain_at_the_band_edge_is_not_a_minimum():
    # a gain that rises to a peak and falls to the sweep's top edge has no null gain:
    # NaN, a stated reason, JSON null, and no correlation level
    f = np.arange(0.15, 3.6, 0.03)
    s = 2j * np.pi * f
    w0 = 2 * np.pi * 1.7
    h = 9.0 * w0**2 / (s**2 + 0.6 * w0 * s + w0**2)
    m = vt.frequency_metrics(_response(f, h))
    assert math.isnan(m["null_gain_frequency_hz"]) and math.isnan(m["null_gain_depth"])
    value, j, reason = vt.null_gain(f, np.abs(h), 0.15)
    assert j == -1 and "edge" in reason
    key = "null_gain_frequency_hz"
    levels = corr.correlation_levels({key: 1.6}, {key: m[key]}, keys=(key,))
    assert json.loads(cli_handling.dumps(levels)) == {key: None}
    rec = {"solver": {"integrator": "generalized-alpha", "time_step": 0.01}, "test_speed": 27.8,
           "analytic_models": {"roll_gradient_model": "c", "frequency_response_model": "y"}, "wall_time": {"a": 1.0},
           "simulated": {k: (m[key] if k == key else 1.0) for _, k, _, _ in report.SIMULATED_ROWS},
           "analytic": {k: 1.0 for _, k, _, _ in report.SIMULATED_ROWS},
           "correlation_level": {k: (None if k == key else 1.0) for _, k, _, _ in report.SIMULATED_ROWS}}
    text = report.format_simulated({"kerb": rec}, "car")
    assert "n/a%" not in text and "100.0%" in text


# ------------------------------------------------------------------ bandwidth normalisation
def test_bandwidth_is_normalised_by_the_sweeps_own_low_frequency_gain():
    # second-order a_y/delta with a known -3 dB frequency: the low-frequency bins with
    # coherence > 0.95 give the steady gain, a first bin of poor coherence is left out
    f = np.arange(0.12, 3.6, 0.03)
    s = 2j * np.pi * f
    w0, z = 2 * np.pi * 1.0, 0.7
    h = 6.372 * w0**2 / (s**2 + 2 * z * w0 * s + w0**2)
    coh = np.ones(f.shape)
    coh[0] = 0.5
    h = h.copy()
    h[0] *= 1.3  # a leaky first bin
    m = vt.frequency_metrics(_response(f, h, coh))
    assert m["steady_gain"] == pytest.approx(np.mean(np.abs(h[1:4])), rel=1e-12)
    assert m["steady_gain"] == pytest.approx(6.372, rel=0.005)  # |H| of the lowest bins (closed form)
    # -3 dB of the closed form |H(jw)| / H(0): solve numerically on a fine grid
    ff = np.linspace(0.5, 2.0, 150001)
    hh = np.abs(w0**2 / ((2j * np.pi * ff)**2 + 2 * z * w0 * 2j * np.pi * ff + w0**2))
    f3 = ff[np.argmax(hh < 10 ** (-3 / 20))]
    assert m["lateral_accel_bandwidth_hz"] == pytest.approx(f3, rel=0.01)


# ------------------------------------------------------------------ critical speed, absurd speed
def test_understeering_car_is_never_said_to_be_above_a_critical_speed():
    t = np.arange(0, 20, 0.01)
    delta = np.maximum(0.0, 0.05 * (t - 1.0))
    ay = 6.0 * delta + 2.0 * np.sin(3.0 * t) * (delta > 0)  # reaches 0.4 g but not steadily
    h = {"steering_wheel_angle": delta, "a_y": ay, "roll": 0.0 * ay, "speed": np.full_like(t, 27.0)}
    # no critical speed (an understeering car has none): the refusal says the response is
    # not a steady turn and that no critical speed is known, never that it is above one
    with pytest.raises(SimulationError, match=r"a_y does not rise steadily with the steering wheel .*"
                                              r"not a steady turn \(no critical speed is known") as info:
        vt.steady_state_metrics(h, 16.5, 2.42)
    assert "above its critical speed" not in str(info.value)
    with pytest.raises(SimulationError, match=r"a_y does not rise steadily .*unstable or not quasi-steady at "
                                              r"97 km/h, above its critical speed 20 km/h"):
        vt.steady_state_metrics(h, 16.5, 2.42, critical_speed=20 / 3.6)


def test_absurd_test_speed_is_refused_before_simulating():
    veh = load_vehicle("compact_hatchback")
    fast = dc.replace(veh, test_conditions=dc.replace(veh.test_conditions, speed=5000 / 3.6))
    with pytest.raises(SpecError, match="test_conditions.speed.*at most 300 km/h"):
        corr.simulate_handling_metrics(fast, "kerb_2front")


# ------------------------------------------------------------------ quasi-steady ramp
def test_quasi_steady_ramp_rate_keeps_the_gradient_within_one_percent():
    # a car near its critical speed: a_y follows the steering wheel through a slow first-
    # order lag (tau 4.2 s, the bicycle model's slow pole of the tester's 50 km/h car);
    # scipy simulates it, the fitted steer gradient must be 1/gain within 1 %
    tau, gain = 4.19, 37.5  # s, (m/s^2)/rad of steering wheel
    rate = vt.quasi_steady_ramp_rate(tau, gain, 0.05 * G)
    test = vt.RampTest(rate=rate, duration=vt.ramp_duration(rate, 0.5 * G, gain))
    dt = 0.05
    delta = vt.ramp_input(test, dt)
    t = np.arange(delta.size) * dt
    _, ay, _ = sps.lsim(([gain], [tau, 1.0]), delta, t)
    h = {"steering_wheel_angle": delta, "a_y": ay, "roll": 0.0 * ay, "speed": np.full_like(t, 13.9)}
    ss = vt.steady_state_metrics(h, 16.5, 2.42)
    assert ss.steer_gradient == pytest.approx(1.0 / gain, rel=0.01)
    # the 4 deg/s default is not quasi-steady for this car: > 10 % off, or 0.4 g not reached
    fast = vt.RampTest(rate=4 * DEG, duration=vt.ramp_duration(4 * DEG, 0.5 * G, gain))
    d2 = vt.ramp_input(fast, dt)
    t2 = np.arange(d2.size) * dt
    _, ay2, _ = sps.lsim(([gain], [tau, 1.0]), d2, t2)
    assert ay2.max() < 0.4 * G


def test_yaw_time_constant_is_the_slow_pole_near_the_critical_speed():
    # the slow pole of the bicycle model tends to zero at the critical speed: the time
    # constant at 0.9 of the critical speed is much longer than at 0.5 of it
    veh = load_vehicle("compact_hatchback")
    rear = veh.rear
    t = rear.tyre
    weak = dc.replace(t.cornering_stiffness, values=tuple(tuple(0.3 * v for v in row)
                                                         for row in t.cornering_stiffness.values))
    over = dc.replace(veh, rear=dc.replace(rear, tyre=dc.replace(t, cornering_stiffness=weak)))
    from rh_exudyn.metrics import handling as hd
    an = hd.handling_metrics(over, "kerb_2front")
    vc = corr.critical_speed(an)
    assert math.isfinite(vc)
    taus = []
    for frac in (0.5, 0.9):
        v = dc.replace(over, test_conditions=dc.replace(over.test_conditions, speed=frac * vc))
        taus.append(corr.yaw_time_constant(hd.handling_metrics(v, "kerb_2front")))
    assert taus[1] > 3 * taus[0]
    assert math.isnan(corr.critical_speed(hd.handling_metrics(veh, "kerb_2front")))  # understeer: none


# ------------------------------------------------------------------ SIGINT
def test_sigint_during_a_run_propagates_and_keeps_stdout_clean(monkeypatch, capsys):
    veh = load_vehicle("compact_hatchback")
    rv = resolve(veh, "kerb_2front")
    real = hm._settings

    def settings_then_interrupt(solver, steps):  # called just before the solver starts
        threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT)).start()
        return real(solver, steps)

    monkeypatch.setattr(hm, "_settings", settings_then_interrupt)
    delta = np.zeros(int(200 / 0.02) + 1)  # 200 s: far longer than the 0.3 s until SIGINT
    with pytest.raises(KeyboardInterrupt):
        hm.simulate_handling(veh, rv, delta, veh.test_conditions.speed, solver=hm.HandlingSolver(time_step=0.02))
    assert "SOLVER FAILED" not in capsys.readouterr().out
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


def test_cli_interrupt_exit_130(monkeypatch, capsys):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_handling, "handling_record", interrupted)
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", "kerb_2front", "--json"]) == 130
    io = capsys.readouterr()
    assert io.out == "" and "interrupted" in io.err


# ------------------------------------------------------------------ output paths
class _Stub:
    constant_radius = None

    def steady_state_table(self):
        return {"t": np.zeros(2), "a_y": np.ones(2)}

    def frequency_response_table(self):
        return {"f": np.ones(2), "gain": np.ones(2)}


@pytest.fixture
def stub_runs(monkeypatch):
    runs = []

    def record(vehicle, name, **kw):
        runs.append(name)
        return {"ballast": name}, None, _Stub()

    monkeypatch.setattr(cli_handling, "handling_record", record)
    return runs


def test_cli_bad_plot_path_fails_before_simulating_and_writes_nothing(tmp_path, capsys, stub_runs):
    plot = tmp_path / "plotfile"
    plot.write_text("x")
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--json", "--out", str(out),
                 "--plot", str(plot)]) == 2
    err = capsys.readouterr().err
    assert str(plot) in err and err.count("\n") == 1
    assert stub_runs == [] and not out.exists() and plot.read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plotfile"]  # no temporary folder left


def test_cli_unwritable_out_names_the_users_path(tmp_path, capsys, stub_runs):
    locked = tmp_path / "ro"
    locked.mkdir()
    target = locked / "rhx"
    os.chmod(locked, 0o500)
    try:
        bad = "/proc/rhx" if os.geteuid() == 0 else str(target)  # root may write anywhere but /proc
        assert main(["handling", "compact_hatchback", "--simulate", "--json", "--out", bad]) == 2
    finally:
        os.chmod(locked, 0o700)
    err = capsys.readouterr().err
    assert bad in err and ".rhx." not in err and err.count("\n") == 1
    assert stub_runs == []


def test_cli_empty_ballast_is_refused(capsys, stub_runs):
    assert main(["handling", "compact_hatchback", "--simulate", "--ballast", ""]) == 2
    assert "--ballast" in capsys.readouterr().err and stub_runs == []


def test_cli_out_into_an_existing_folder_leaves_no_stale_files(tmp_path, capsys, stub_runs):
    out = tmp_path / "out"
    assert main(["handling", "compact_hatchback", "--simulate", "--json", "--out", str(out)]) == 0
    assert (out / "gvm" / "steady_state.csv").is_file() and (out / "kerb_2front" / "frequency_response.csv").is_file()
    (out / "notes.txt").write_text("mine")
    assert main(["handling", "compact_hatchback", "--simulate", "--json", "--ballast", "gvm", "--out", str(out)]) == 0
    capsys.readouterr()
    # the previous run's per-ballast files are gone, the user's own file stays
    assert sorted(p.name for p in out.iterdir()) == ["frequency_response.csv", "notes.txt", "steady_state.csv"]
