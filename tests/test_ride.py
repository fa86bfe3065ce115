"""Ride features, weight-matrix grades and their calibration."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import assert_one_line_error
from rh_exudyn.metrics import ride
from rh_exudyn.sim import simulation
from rh_exudyn.study.calibrate import calibrate
from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_scenario, load_vehicle

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "vehicles" / "compact_hatchback.yaml"
GRADING = ROOT / "scenarios" / "ride_grading.yaml"
EVENTS = {"harshness": "belgian_blocks", "absorption": "cats_eyes", "jounce_bumper": "potholes",
          "ride_balance": "cross_ditch"}


@pytest.fixture(scope="module")
def bundled_grades():
    """Grades of the bundled vehicle on the bundled events at both ballasts (absorption over
    the cats' eyes and the head-toss waves, its ``also`` event)."""
    vehicle = load_vehicle(VEHICLE)
    grading = ride.load_grading(GRADING)
    assert grading.events == ("belgian_blocks", "cats_eyes", "potholes", "cross_ditch", "single_sided_waves")
    out = {}
    for ballast in ("kerb_2front", "gvm"):
        feats = {}
        for event in grading.events:
            run = simulation.run(vehicle, load_scenario(ROOT / "scenarios" / f"{event}.yaml"), ballast)
            feats[event] = ride.event_features(run)
        grades = ride.grade_events(grading, feats)
        for metric, event in EVENTS.items():
            out[(ballast, metric)] = (grades[metric], feats[event])
    return out


def test_bundled_grades_in_band_and_gvm_lowers_jounce_bumper(bundled_grades):
    # The bundled default is documented to put the bundled car in the 4-9 band on every
    # metric at both ballasts, with GVM lower on jounce bumper (more bumper contact).
    for (ballast, metric), (grade, feats) in bundled_grades.items():
        assert 4.0 <= grade <= 9.0, (ballast, metric, grade)
        assert ride.isfinite_features(feats)
    assert bundled_grades[("gvm", "jounce_bumper")][0] < bundled_grades[("kerb_2front", "jounce_bumper")][0] - 0.5
    # GVM leaves ~10 mm of rear bump clearance: the potholes must reach the rear bumpers
    assert bundled_grades[("gvm", "jounce_bumper")][1]["bumper_force_peak_rear"] > 1000.0


def test_every_default_grade_falls_as_its_features_rise():
    grading = ride.load_grading(GRADING)
    for metric in grading.metrics.values():
        base = {k: 1.0 for k in ride.FEATURES}
        others = {e: dict(base) for e in metric.also}
        g0 = metric.raw(base, others)
        for feat, w in metric.weights.items():
            assert w < 0, (metric.name, feat)
            bumped = dict(base)
            bumped[feat] = 1.0 + 1.0 / abs(w)  # raises the raw grade deficit by exactly 1 point
            assert metric.raw(bumped, others) == pytest.approx(g0 - 1.0, abs=1e-12)
        for event, weights in metric.also.items():
            for feat, w in weights.items():
                assert w < 0, (metric.name, event, feat)
                bumped = {**others, event: {**base, feat: 1.0 + 1.0 / abs(w)}}
                assert metric.raw(base, bumped) == pytest.approx(g0 - 1.0, abs=1e-12)


def test_grade_is_clipped_to_0_10():
    m = ride.MetricGrading("harshness", "belgian_blocks", 10.0, {"seat_aw": -4.0})
    assert m.grade({"seat_aw": 0.0}) == 10.0
    assert m.grade({"seat_aw": 3.0}) == 0.0  # raw -2 clipped
    assert m.grade({"seat_aw": 1.0}) == pytest.approx(6.0, abs=1e-12)  # 10 - 4 * 1


def test_harshness_anchor_on_iso_comfort_scale():
    # ISO 2631-1 Annex C: a total value of 0.315 / 1.0 m/s^2 is the "not uncomfortable" /
    # "fairly uncomfortable" boundary; the default grades them 10 - 3.5 a_v (damper term 0).
    m = ride.load_grading(GRADING).metrics["harshness"]
    feats = {"seat_av": 0.315, "damper_force_rms_front": 0.0}
    assert m.grade(feats) == pytest.approx(10 - 3.5 * 0.315, abs=1e-12)
    feats["seat_av"] = 1.0
    assert m.grade(feats) == pytest.approx(6.5, abs=1e-12)


def test_default_grading_sees_roll_and_the_vertical_one_stays_bundled(cli):
    default, vertical = ride.load_grading(GRADING), ride.load_grading("ride_grading_vertical")
    # the default grades the ISO 2631-1 total value and head toss (on the single-sided waves) ...
    assert "seat_av" in default.metrics["harshness"].weights
    assert "seat_av" in default.metrics["absorption"].weights
    assert default.metrics["absorption"].also == {"single_sided_waves": {"head_ay_aw": -1.5}}
    # ... the vertical-only one is the paper's: seat_aw, no rotation or horizontal axis
    for m in vertical.metrics.values():
        assert not set(m.weights) & {"seat_av", "seat_ax_aw", "seat_ay_aw", "roll_acc_we_rms", "head_ay_aw"}
        assert not m.also
    assert vertical.metrics["harshness"].weights == {"seat_aw": -3.5, "damper_force_rms_front": -0.0015}
    code, out, _ = cli("list")
    assert code == 0 and "ride_grading_vertical" in out


def test_mtvv_of_a_run_under_one_second_is_nan_with_a_reason():
    """The 1 s running r.m.s. of a 0.8 s run never covers a window: MTVV is not defined
    (before: silently a_w).  A 2 s run keeps it, >= a_w (a maximum of 1 s means)."""
    from rh_exudyn.sim.ride_model import column_names

    fs = 1000.0

    def hist(duration):
        t = np.arange(int(duration * fs) + 1) / fs
        cols = {n: np.zeros_like(t) for n in column_names()}
        cols["t"], cols["seat_az"] = t, np.sin(2 * np.pi * 4.0 * t)
        return cols

    short = ride.features(hist(0.8), np.zeros(4))
    assert np.isnan(short["seat_mtvv"]) and np.isfinite(short["seat_aw"])
    reasons = ride.nan_reasons(short, hist(0.8))
    assert list(reasons) == ["seat_mtvv"] and "shorter than the 1 s" in reasons["seat_mtvv"]
    long = ride.features(hist(2.0), np.zeros(4))
    assert long["seat_mtvv"] >= long["seat_aw"]


def test_ride_json_names_a_nan_mtvv(cli):
    code, out, err = cli("ride", VEHICLE, ROOT / "scenarios" / "cross_ditch.yaml", "--duration", "0.5", "--json")
    assert code == 0, err
    import json
    data = json.loads(out)
    assert data["features"]["seat_mtvv"] is None  # NaN in JSON is null
    assert "seat_mtvv" in data["nan_features"]


def test_front_rear_phase_keeps_its_sign():
    """Rear travel 60 deg behind the front: +60; 60 deg ahead: -60 (before: abs(), +60
    for both).  Planted sines, 1.2 Hz, whole record after the obstacle."""
    dt = 1e-3
    t = np.arange(0, 6, dt)
    w = 2 * np.pi * 1.2
    flat = np.zeros_like(t)
    lag = ride.pitch_after_obstacle(_history(t, flat, flat, np.sin(w * t), np.sin(w * t - np.pi / 3)))
    lead = ride.pitch_after_obstacle(_history(t, flat, flat, np.sin(w * t), np.sin(w * t + np.pi / 3)))
    # windowed FFT at the nearest bin: within 3 deg of the planted phase
    assert lag["front_rear_phase_deg"] == pytest.approx(60.0, abs=3.0)
    assert lead["front_rear_phase_deg"] == pytest.approx(-60.0, abs=3.0)


def _history(t, pitch, road_rear, travel_f=None, travel_r=None):
    n = t.size
    cols = {"t": t, "body_pitch": pitch, "road_z_RL": road_rear, "road_z_RR": road_rear,
            "travel_FL": travel_f if travel_f is not None else np.zeros(n),
            "travel_FR": travel_f if travel_f is not None else np.zeros(n),
            "travel_RL": travel_r if travel_r is not None else np.zeros(n),
            "travel_RR": travel_r if travel_r is not None else np.zeros(n)}
    return cols


def test_the_ride_envelops_each_axles_road_with_its_tyre():
    # the ride's road input: each axle's tandem cams have its tyre's free radius as half
    # axes (Schmeitz: a_e ~ b_e ~ r0), so the rear road is enveloped with the rear tyre
    import dataclasses as dc

    from rh_exudyn.mechanics.resolve import resolve
    from rh_exudyn.sim import road

    veh = load_vehicle(VEHICLE)
    veh = dc.replace(veh, front=dc.replace(veh.front, tyre=dc.replace(veh.front.tyre, free_radius=0.25)),
                     rear=dc.replace(veh.rear, tyre=dc.replace(veh.rear.tyre, free_radius=0.35)))
    rv = resolve(veh, "kerb_2front")
    sc = load_scenario(ROOT / "scenarios" / "cats_eyes.yaml")
    profile, rear = simulation.axle_profiles(rv, sc)
    t, z, _ = simulation.corner_inputs(rv, sc, profile, rear_profile=rear)
    args = dict(speed=sc.speed, wheelbase=rv.wheelbase, t=t, enveloping=sc.enveloping)
    for cols, corner, r in ((slice(0, 2), rv.corners[0], 0.25), (slice(2, 4), rv.corners[2], 0.35)):
        ref, _ = road.corner_inputs(profile, contact_length=corner.contact_length,
                                    envelop_options={"cam_half_length": r, "cam_height": r}, **args)
        np.testing.assert_array_equal(z[:, cols], ref[:, cols])
        old, _ = road.corner_inputs(profile, contact_length=corner.contact_length, **args)  # 0.30 m cams
        assert np.max(np.abs(z[:, cols] - old[:, cols])) > 1e-4


def test_pitch_after_obstacle_on_a_known_decay():
    # pitch = A exp(-s t') cos(w t') after the rear leaves the obstacle at t0: settling to
    # 10 % of the peak takes about ln(10)/s (closed form of the envelope), within one
    # half period; the overshoot count counts the sign changes of excursions beyond 10 %.
    dt, t0 = 1e-3, 0.5
    t = np.arange(0, 6, dt)
    s, w, A = 1.5, 2 * np.pi * 1.2, 0.01
    tp = np.clip(t - t0, 0, None)
    pitch = np.where(t >= t0, A * np.exp(-s * tp) * np.cos(w * tp), A)
    road = np.where(t < t0, -0.05, 0.0)
    out = ride.pitch_after_obstacle(_history(t, pitch, road, np.sin(w * t), np.sin(w * t - np.pi / 3)))
    envelope_settle = np.log(10) / s
    assert abs(out["pitch_settling_time"] - envelope_settle) < np.pi / w  # half a period
    # analytic derivative -A e^(-s t') (s cos + w sin), maximised on a fine grid
    tf = np.linspace(0, 3, 300001)
    rate_exact = np.max(np.abs(A * np.exp(-s * tf) * (s * np.cos(w * tf) + w * np.sin(w * tf))))
    assert out["pitch_rate_peak_after"] == pytest.approx(rate_exact, rel=0.01)
    expected_crossings = int(np.floor((envelope_settle * w - np.pi / 2) / np.pi)) + 1
    assert abs(out["pitch_overshoots_after"] - expected_crossings) <= 1
    assert out["front_rear_phase_deg"] == pytest.approx(60.0, abs=3.0)  # planted 60 deg lag


# ------------------------------------------------------------------------------ calibration
def _write_ratings(path, rows, columns):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        w.writerows(rows)


def _planted(n, noise, seed=1):
    rng = np.random.default_rng(seed)
    aw = rng.uniform(0.3, 1.6, n)
    damp = rng.uniform(200, 700, n)
    grade = 9.2 - 3.1 * aw - 0.0021 * damp + rng.normal(0, noise, n)
    return [["harshness", a, d, g] for a, d, g in zip(aw, damp, grade)]


COLUMNS = ["metric", "seat_av", "damper_force_rms_front", "subjective_grade"]


def test_calibration_recovers_planted_weights_exactly(tmp_path):
    _write_ratings(tmp_path / "r.csv", _planted(10, 0.0), COLUMNS)
    grading, fits = calibrate(str(tmp_path / "r.csv"), ride.load_grading(GRADING))
    h = grading.metrics["harshness"]
    # planted values; noise-free least squares is exact up to round-off
    assert h.offset == pytest.approx(9.2, abs=1e-9)
    assert h.weights["seat_av"] == pytest.approx(-3.1, abs=1e-9)
    assert h.weights["damper_force_rms_front"] == pytest.approx(-0.0021, abs=1e-12)
    assert fits[0].r2 == pytest.approx(1.0, abs=1e-12)
    # metrics without ratings keep the base weights
    assert grading.metrics["absorption"] == ride.load_grading(GRADING).metrics["absorption"]


def test_calibration_noisy_weights_inside_confidence_intervals(tmp_path):
    _write_ratings(tmp_path / "r.csv", _planted(40, 0.2, seed=7), COLUMNS)
    _, fits = calibrate(str(tmp_path / "r.csv"), ride.load_grading(GRADING))
    ci = fits[0].conf_int
    for name, true in (("Intercept", 9.2), ("seat_av", -3.1), ("damper_force_rms_front", -0.0021)):
        lo, hi = ci[name]
        assert lo <= true <= hi, (name, lo, hi)
    # leave-one-out error of a correct model ~ the planted noise (0.2), never far below
    assert 0.1 < fits[0].loo_rmse < 0.4


def test_calibrate_ride_cli_writes_a_usable_grading(tmp_path, capsys):
    _write_ratings(tmp_path / "r.csv", _planted(10, 0.0), COLUMNS)
    out = tmp_path / "g.yaml"
    assert main(["calibrate-ride", str(tmp_path / "r.csv"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "confidence interval" in text and "leave-one-out" in text
    g = ride.load_grading(out)
    assert g.metrics["harshness"].weights["seat_av"] == pytest.approx(-3.1, abs=1e-9)



def test_calibrate_ride_writes_a_grading_in_the_current_folder(tmp_path, monkeypatch, capsys):
    """``--out g.yaml`` (no folder): before, the read-back of the temporary ``.g.yaml.tmp``
    took it for a bundled name and refused every such run."""
    _write_ratings(tmp_path / "r.csv", _planted(10, 0.0), COLUMNS)
    monkeypatch.chdir(tmp_path)
    assert main(["calibrate-ride", "r.csv", "--out", "g.yaml"]) == 0
    assert ride.load_grading(tmp_path / "g.yaml").metrics["harshness"].weights["seat_av"] == pytest.approx(-3.1)


def test_calibrating_a_metric_with_also_events_says_it_drops_them(tmp_path, capsys):
    """The ratings hold one event's features per row: the fitted absorption grades the cats'
    eyes alone.  Before, the head-toss term vanished from the written grading without a word."""
    rng = np.random.default_rng(3)
    av, peak, jerk = rng.uniform(0.8, 1.6, 10), rng.uniform(3, 8, 10), rng.uniform(100, 400, 10)
    rows = [["absorption", a, p, j, 10 - 1.5 * a - 0.2 * p - 0.003 * j] for a, p, j in zip(av, peak, jerk)]
    _write_ratings(tmp_path / "r.csv", rows, ["metric", "seat_av", "seat_peak", "seat_jerk_peak", "subjective_grade"])
    out = tmp_path / "g.yaml"
    assert main(["calibrate-ride", str(tmp_path / "r.csv"), "--out", str(out)]) == 0
    io = capsys.readouterr()
    assert ("warning: absorption: the base grading also grades single_sided_waves (head_ay_aw); the ratings give "
            "one event's features per row, so the calibrated absorption grades cats_eyes alone") in io.err
    g = ride.load_grading(out)
    assert not g.metrics["absorption"].also and "single_sided_waves" in g.metrics["absorption"].note

def test_calibrate_ride_refuses_a_row_with_extra_cells_in_one_line(tmp_path, cli):
    _write_ratings(tmp_path / "r.csv", _planted(10, 0.0), COLUMNS)
    lines = (tmp_path / "r.csv").read_text().splitlines()
    lines[3] += ",9,9"  # a ratings row with two cells more than the header
    (tmp_path / "r.csv").write_text("\n".join(lines) + "\n")
    code, _, err = cli("calibrate-ride", tmp_path / "r.csv", "--out", tmp_path / "g.yaml")
    # before: AttributeError traceback ('list' object has no attribute 'strip')
    assert code == 2
    assert_one_line_error(err, f"{tmp_path / 'r.csv'}: row 4: expected 4 cells (one per header column), found 6")
    assert not (tmp_path / "g.yaml").exists() and not list(tmp_path.glob(".g.yaml*"))


def test_calibrate_ride_errors_name_the_output_not_its_temporary_file(tmp_path, cli, monkeypatch):
    from rh_exudyn.cli import calibrate_ride

    _write_ratings(tmp_path / "r.csv", _planted(10, 0.0), COLUMNS)
    real = calibrate_ride.load_grading

    def reread(path=None):  # the grading just written does not read back (a disk that lies, say)
        if path is not None and str(path).endswith(".tmp"):
            raise SpecError("expected a number, got 'x'", str(path), "metrics.harshness.offset")
        return real(path)

    monkeypatch.setattr(calibrate_ride, "load_grading", reread)
    code, _, err = cli("calibrate-ride", tmp_path / "r.csv", "--out", tmp_path / "g.yaml")
    # before: the error named the temporary file .g.yaml.tmp, which was left behind
    assert code == 2
    assert_one_line_error(err, f"{tmp_path / 'g.yaml'}: metrics.harshness.offset: the calibrated grading does not "
                               "read back")
    assert ".tmp" not in err and sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_calibration_refuses_underdetermined_fit(tmp_path, capsys):
    _write_ratings(tmp_path / "r.csv", _planted(3, 0.0), COLUMNS)
    code = main(["calibrate-ride", str(tmp_path / "r.csv"), "--out", str(tmp_path / "g.yaml")])
    err = capsys.readouterr().err
    assert code == 2
    assert "3 rated row(s) cannot determine 3 coefficients" in err
    assert not (tmp_path / "g.yaml").exists()


@pytest.mark.parametrize("rows,columns,match", [
    ([["harshness", 0.5, 300, 7]], ["metric", "seat_av", "damper_force_rms_front"], "subjective_grade"),
    ([["comfort", 0.5, 300, 7]] * 5, COLUMNS, "unknown ride metric in row 2"),
    ([["harshness", "abc", 300, 7]] * 5, COLUMNS, "expected a number in row 2"),
    ([["harshness", 0.5, 300, 12]] * 5, COLUMNS, r"\[0, 10\]"),
    ([["harshness", 0.5, 300, 7]] * 5, ["metric", "seat_awx", "damper_force_rms_front", "subjective_grade"],
     "unknown feature column"),
])
def test_bad_ratings_files(tmp_path, rows, columns, match):
    _write_ratings(tmp_path / "r.csv", rows, columns)
    with pytest.raises(SpecError, match=match):
        calibrate(str(tmp_path / "r.csv"), ride.load_grading(GRADING))


# ------------------------------------------------------------------------------ grading file
def test_also_event_terms_add_to_the_grade_and_write_back(tmp_path):
    """A metric's ``also`` events add their weighted features (planted numbers, by hand) and
    survive a write/read round trip."""
    m = ride.MetricGrading("absorption", "cats_eyes", 10.0, {"seat_av": -1.5},
                           also={"single_sided_waves": {"head_ay_aw": -1.5}})
    assert m.events == ("cats_eyes", "single_sided_waves")
    assert m.raw({"seat_av": 1.0}, {"single_sided_waves": {"head_ay_aw": 0.6}}) == pytest.approx(10 - 1.5 - 0.9)
    with pytest.raises(SpecError, match=r"also grades the event 'single_sided_waves', which was not run"):
        m.raw({"seat_av": 1.0})
    with pytest.raises(SpecError, match=r"needs feature\(s\) \['head_ay_aw'\] that the event 'single_sided_waves'"):
        m.raw({"seat_av": 1.0}, {"single_sided_waves": {"seat_aw": 1.0}})
    grading = ride.load_grading(GRADING)
    ride.write_grading(grading, tmp_path / "g.yaml")
    back = ride.load_grading(tmp_path / "g.yaml")
    assert back.metrics["absorption"].also == grading.metrics["absorption"].also
    assert back.events == grading.events


@pytest.mark.parametrize("edit,match", [
    (lambda d: d["metrics"]["absorption"]["also"].update(potholes={"seat_aw": -1.0}),
     r"metrics\.absorption\.also\.potholes: the event 'potholes' is the own event of the ride metric "
     r"'jounce_bumper'"),
    (lambda d: d["metrics"]["absorption"]["also"]["single_sided_waves"].update(head_toss=-1.0),
     r"metrics\.absorption\.also\.single_sided_waves\.head_toss: unknown feature"),
    (lambda d: d["metrics"]["absorption"]["also"].update(single_sided_waves={}),
     r"metrics\.absorption\.also\.single_sided_waves: expected at least 1 entry, got 0"),
])
def test_bad_also_entries_name_the_key(tmp_path, edit, match):
    with pytest.raises(SpecError, match=match):
        ride.load_grading(_grading_variant(tmp_path, edit))


def test_ride_of_one_event_says_what_its_grade_leaves_out(tmp_path):
    """``ride`` on the cats' eyes grades its own terms and names the waves it leaves out;
    on the waves it gives the points they cost inside absorption (-1.5 x head_ay_aw)."""
    from rh_exudyn.files.io import load_scenario as ls

    vehicle = load_vehicle(VEHICLE)
    grading = ride.load_grading(GRADING)
    waves = simulation.run(vehicle, ls("single_sided_waves"), "kerb_2front", duration=1.5)
    rep = ride.event_report(waves, grading)
    assert "ride_metric" not in rep and rep["grade"] is None
    assert rep["graded_in"]["absorption"] == pytest.approx(-1.5 * rep["features"]["head_ay_aw"], rel=1e-12)
    cats = simulation.run(vehicle, ls("cats_eyes"), "kerb_2front", duration=1.5)
    rep = ride.event_report(cats, grading)
    assert rep["ride_metric"] == "absorption" and rep["grade_excludes"] == ["single_sided_waves"]
    assert rep["grade"] == pytest.approx(grading.metrics["absorption"].own_raw(rep["features"]), abs=1e-12)


def _grading_variant(tmp_path, edit):
    data = yaml.safe_load(GRADING.read_text())
    edit(data)
    path = tmp_path / "grading.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("edit,match", [
    (lambda d: d["metrics"]["harshness"]["weights"].update({"seat_awx": -1.0}), r"metrics\.harshness\.weights\.seat_awx"),
    (lambda d: d["metrics"].pop("ride_balance"), r"metrics\.ride_balance: missing ride metric"),
    (lambda d: d["metrics"]["absorption"].update({"offset": "ten"}), r"metrics\.absorption\.offset"),
    (lambda d: d["metrics"]["absorption"].update({"events": "x"}), r"metrics\.absorption\.events: unknown key"),
    (lambda d: d.update({"schema": "rh-exudyn/vehicle"}), r"schema: expected 'rh-exudyn/ride-grading'"),
    (lambda d: d["metrics"].update({"comfort": d["metrics"]["harshness"]}), r"metrics\.comfort: unknown ride metric"),
])
def test_bad_grading_files(tmp_path, edit, match):
    path = _grading_variant(tmp_path, edit)
    with pytest.raises(SpecError, match=match):
        ride.load_grading(path)


def test_ride_json_carries_features_and_grade(capsys):
    code = main(["ride", str(VEHICLE), str(ROOT / "scenarios" / "cross_ditch.yaml"), "--json"])
    assert code == 0
    import json
    data = json.loads(capsys.readouterr().out)
    assert data["ride_metric"] == "ride_balance"
    assert 0.0 <= data["grade"] <= 10.0
    assert set(ride.FEATURES) <= set(data["features"])


@pytest.mark.parametrize("make,match", [
    (lambda p: os.mkfifo(p), r"a FIFO \(named pipe\)"),
    (lambda p: p.mkdir(), r"a folder"),
    (lambda p: p.write_bytes(b"\xff\xfe\x00bad"), r"not a UTF-8 text file"),
])
def test_ratings_file_that_is_not_a_regular_text_file_is_refused_at_once(tmp_path, make, match):
    """A FIFO used to block the reader for ever, a folder gave a traceback: both are refused
    by the input-file check before anything is opened (the file named)."""
    path = tmp_path / "r.csv"
    make(path)
    with pytest.raises(SpecError, match=match) as info:
        calibrate(str(path), ride.load_grading(GRADING))
    assert info.value.file == str(path)
