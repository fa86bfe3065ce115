"""The command line: ``rh-exudyn ride`` (scenario files and measured road CSVs) and
``rh-exudyn vehicle``; output files, CSV-road semantics, static equilibrium, and the
error contract (exit 2 = bad input, 3 = simulation failure, one line on stderr, no
traceback, no partial output folder)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import BALLASTS, SCENARIOS, VEHICLE, assert_one_line_error
from rh_exudyn.sim import ride_model
from rh_exudyn.errors import SimulationError
from rh_exudyn.units import G

CORNERS = ("FL", "FR", "RL", "RR")
CONTRACT_COLUMNS = (
    ["t", "seat_az", "body_z", "body_roll", "body_pitch", "body_roll_acc", "body_pitch_acc"]
    + [f"{q}_{c}" for q in ("road_z", "travel", "spring_force", "damper_force", "bumper_force",
                            "rebound_force", "antiroll_force", "tyre_force", "liftoff") for c in CORNERS]
)
WHEELBASE = 2.42  # m, geometry.wheelbase of the bundled vehicle


def read_timeseries(folder: Path) -> dict[str, np.ndarray]:
    """The columns of ``folder/timeseries.csv`` by name (header row checked by the caller)."""
    path = folder / "timeseries.csv"
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    assert data.shape[1] == len(header)
    return {name: data[:, i] for i, name in enumerate(header)}


def header_of(folder: Path) -> list[str]:
    return (folder / "timeseries.csv").read_text().splitlines()[0].split(",")


# --------------------------------------------------------------------------------------
# bad input: exit 2, one line naming file and key, no traceback, no output folder
# --------------------------------------------------------------------------------------
def _scenario(name):
    return SCENARIOS / f"{name}.yaml"


# each case: (id, builder(variants, write_csv) -> (argv after "ride", fragments expected on stderr))
def _vehicle_case(action, key, value, *fragments):
    def build(variants, write_csv):
        path = variants.remove(key) if action == "remove" else getattr(variants, action)(key, value)
        return [path, _scenario("cats_eyes")], [str(path), key, *fragments]
    return build


def _scenario_case(key, value, *fragments):
    def build(variants, write_csv):
        path = variants.change(key, value, _scenario("potholes"))
        return [VEHICLE, path], [str(path), key, *fragments]
    return build


def _csv_case(rows, where, *fragments, header="x,z_left,z_right", speed="30"):
    def build(variants, write_csv):
        path = write_csv("road.csv", rows, header=header)
        return [VEHICLE, "--road-csv", path, "--speed", speed], [str(path), where, *fragments]
    return build


def _args_case(extra, *fragments):
    def build(variants, write_csv):
        return [VEHICLE, *extra(write_csv)], list(fragments)
    return build


def _flat_csv(write_csv):
    return write_csv("flat.csv", [(0, 0, 0), (10, 0, 0)])


BAD_RIDE_INPUTS = [
    ("typo", _vehicle_case("add", "body.sprung_mas", "960 kg", "unknown key")),
    ("missing-key", _vehicle_case("remove", "axles.front.spring.rate", None, "missing required key")),
    ("list-for-number", _vehicle_case("change", "body.sprung_mass", [960, 1], "got list [960, 1]")),
    ("string-for-number", _vehicle_case("change", "body.sprung_mass", "heavy", "got 'heavy'")),
    ("negative-mass", _vehicle_case("change", "body.sprung_mass", "-960 kg", ">= 50 and <= 50000 kg", "'-960 kg'")),
    ("negative-clearance", _vehicle_case("change", "axles.rear.bumper.clearance", "-8 mm", ">= 0 and <= 0.5 m", "'-8 mm'")),
    ("non-monotonic-damper", _vehicle_case("change", "axles.front.damper.compression.points",
                                           [[0, 0], [0.1, 190], [0.3, 100]], "points[2]",
                                           "190 N then 100 N")),
    ("non-monotonic-bumper", _vehicle_case("change", "axles.front.bumper.curve.points",
                                           [[0, 0], [10, 800], [20, 300]], "points[2]", "800 N then 300 N")),
    ("psi-for-spring-rate", _vehicle_case("change", "axles.rear.spring.rate", "20 psi", "unknown unit 'psi'",
                                          "'20 psi'")),
    ("unknown-schema", _vehicle_case("change", "schema", "rh-exudyn/truck", "'rh-exudyn/vehicle'",
                                     "'rh-exudyn/truck'")),
    ("unknown-version", _vehicle_case("change", "version", 7, "expected 1", "got 7")),
    ("scenario-speed-zero", _scenario_case("speed", "0 km/h", "<= 111.111 m/s", "'0 km/h'")),
    ("scenario-speed-negative", _scenario_case("speed", "-40 km/h", "<= 111.111 m/s", "'-40 km/h'")),
    ("scenario-unknown-schema", _scenario_case("schema", "rh-exudyn/road", "'rh-exudyn/scenario'")),
    ("scenario-bad-road-value", _scenario_case("road.depth", "-60 mm", "road.depth: expected a value >= 0 and <= 0.5 m")),
    ("csv-nan", _csv_case([(0, 0, 0), (1, 0, "nan"), (2, 0, 0)], "row 3", "z_right", "'nan'")),
    ("csv-unsorted", _csv_case([(0, 0, 0), (2, 0, 0), (1, 0, 0)], "row 4", "strictly increasing")),
    ("csv-missing-column", _csv_case([(0, 0), (1, 0)], "z_right", "missing column", header="x,z_left")),
    ("csv-non-numeric", _csv_case([(0, 0, 0), (1, "1O", 0)], "row 3", "z_left", "'1O'")),
    # a command-line value has no file: the message names the option and the value found
    ("speed-zero", _args_case(lambda w: ["--road-csv", _flat_csv(w), "--speed", "0"],
                              "--speed", "> 0 km/h", "got 0")),
    ("speed-negative", _args_case(lambda w: ["--road-csv", _flat_csv(w), "--speed", "-5"],
                                  "--speed", "> 0 km/h", "got -5")),
    ("speed-missing", _args_case(lambda w: ["--road-csv", _flat_csv(w)], "--speed")),
    ("unknown-ballast", _args_case(lambda w: [_scenario("cats_eyes"), "--ballast", "heavy"],
                                   str(VEHICLE), "ballast", "'heavy'", "'gvm'", "'kerb_2front'")),
    ("duration-negative", _args_case(lambda w: [_scenario("cats_eyes"), "--duration", "-1"],
                                     "--duration", "> 0 s")),
    ("scenario-and-csv", _args_case(lambda w: [_scenario("cats_eyes"), "--road-csv", _flat_csv(w),
                                               "--speed", "30"], "either SCENARIO or --road-csv")),
]


@pytest.mark.parametrize("build", [c[1] for c in BAD_RIDE_INPUTS], ids=[c[0] for c in BAD_RIDE_INPUTS])
def test_ride_bad_input_exits_2(cli, variants, write_csv, tmp_path, build):
    argv, fragments = build(variants, write_csv)
    out = tmp_path / "out"
    code, stdout, err = cli("ride", *argv, "--out", out)
    assert code == 2
    assert_one_line_error(err, "rh-exudyn ride: error: ", *fragments)
    assert not out.exists()
    assert not list(tmp_path.glob(".out.*"))  # no temporary folder left beside it


@pytest.mark.parametrize("which", ["vehicle", "scenario", "csv"])
def test_ride_file_not_found_exits_2(cli, tmp_path, which):
    absent = tmp_path / f"absent.{'csv' if which == 'csv' else 'yaml'}"
    argv = {"vehicle": [absent, _scenario("cats_eyes")],
            "scenario": [VEHICLE, absent],
            "csv": [VEHICLE, "--road-csv", absent, "--speed", "30"]}[which]
    code, _, err = cli("ride", *argv, "--out", tmp_path / "out")
    assert code == 2
    assert_one_line_error(err, str(absent), "not found")
    assert not (tmp_path / "out").exists()


def test_usage_error_is_one_line(cli, tmp_path):
    code, _, err = cli("ride", VEHICLE, _scenario("cats_eyes"), "--enveloping", "maybe", "--out", tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, "--enveloping", "'maybe'")
    assert not (tmp_path / "o").exists()


def test_vehicle_command_bad_input_exits_2(cli, variants):
    path = variants.change("axles.front.tyre.pressure", "30 N/mm")
    code, out, err = cli("vehicle", path, "--json")
    assert code == 2 and out == ""
    assert_one_line_error(err, "rh-exudyn vehicle: error: ", str(path), "axles.front.tyre.pressure",
                          "unknown unit 'N/mm' for a pressure", "'30 N/mm'")
    code, _, err = cli("vehicle", VEHICLE, "--ballast", "heavy")
    assert code == 2
    assert_one_line_error(err, str(VEHICLE), "ballast", "'heavy'", "'gvm'", "'kerb_2front'")


def test_bad_input_through_the_console_script(variants, tmp_path):
    """A real process: exit status 2, one stderr line, no traceback, no output folder."""
    path = variants.change("body.sprung_mass", "heavy")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "rh_exudyn", "ride", str(path), str(_scenario("cross_ditch")),
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert_one_line_error(proc.stderr, str(path), "body.sprung_mass", "got 'heavy'")
    assert not out.exists()


# --------------------------------------------------------------------------------------
# simulation failure: exit 3, nothing written
# --------------------------------------------------------------------------------------
def test_simulation_failure_exits_3(cli, monkeypatch, tmp_path):
    def fail(*args, **kwargs):
        raise SimulationError("non-finite state at t = 0.123 s", "cats_eyes")

    monkeypatch.setattr(ride_model, "simulate", fail)
    out = tmp_path / "out"
    code, stdout, err = cli("ride", VEHICLE, _scenario("cats_eyes"), "--out", out)
    assert code == 3
    assert_one_line_error(err, "simulation of scenario 'cats_eyes' failed", "t = 0.123 s")
    assert not out.exists()


def test_failure_while_writing_leaves_no_partial_folder(cli, monkeypatch, tmp_path):
    def half_written(self, path):
        Path(path).write_text("t,seat_az\n0,0\n")
        raise SimulationError("interrupted while writing")

    monkeypatch.setattr(ride_model.TimeHistory, "to_csv", half_written)
    out = tmp_path / "out"
    code, _, err = cli("ride", VEHICLE, _scenario("cross_ditch"), "--duration", "0.2", "--out", out)
    assert code == 3
    assert_one_line_error(err, "interrupted while writing")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary folder is gone too

    existing = tmp_path / "kept"
    existing.mkdir()
    (existing / "notes.txt").write_text("earlier run")
    code, _, _ = cli("ride", VEHICLE, _scenario("cross_ditch"), "--duration", "0.2", "--out", existing)
    assert code == 3
    assert sorted(p.name for p in existing.iterdir()) == ["notes.txt"]  # untouched


# --------------------------------------------------------------------------------------
# ride over a scenario: output files
# --------------------------------------------------------------------------------------
def test_ride_scenario_writes_timeseries_and_summary(cli, tmp_path):
    out = tmp_path / "run"
    code, stdout, err = cli("ride", VEHICLE, _scenario("cross_ditch"), "--ballast", "gvm", "--out", out, "--json")
    assert code == 0, err
    assert err == ""
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "timeseries.csv"]
    # the contract's columns first, in order; extra columns (heave acceleration, body
    # rates) may follow
    header = header_of(out)
    assert header[:len(CONTRACT_COLUMNS)] == CONTRACT_COLUMNS
    assert header[len(CONTRACT_COLUMNS):] == ["body_z_acc", "body_z_rate", "body_roll_rate", "body_pitch_rate",
                                             "seat_ax", "seat_ay"]
    cols = read_timeseries(out)
    t = cols["t"]
    # scenario file: duration 4.2 s, time_step 1 ms -> 4200 steps, t = 0 included
    assert len(t) == 4201
    assert t[0] == 0.0
    assert np.allclose(np.diff(t), 1e-3, rtol=0, atol=1e-9)  # uniform; CSV keeps 9 significant digits
    assert t[-1] == pytest.approx(4.2, abs=1e-9)
    for c in CORNERS:
        assert set(np.unique(cols[f"liftoff_{c}"])) <= {0.0, 1.0}
    summary = json.loads((out / "summary.json").read_text())
    assert json.loads(stdout) == summary
    assert summary["ballast"] == "gvm" and summary["scenario"] == "cross_ditch"
    assert set(summary["corners"]) == set(CORNERS)
    # the summary is computed from the same history: peak seat acceleration, CSV precision 1e-9 relative
    assert summary["seat_az_peak"] == pytest.approx(np.max(np.abs(cols["seat_az"])), rel=1e-8)


def test_duration_shortens_a_scenario(cli, tmp_path):
    out = tmp_path / "short"
    code, stdout, err = cli("ride", VEHICLE, _scenario("cats_eyes"), "--duration", "0.5", "--out", out, "--json")
    assert code == 0, err
    t = read_timeseries(out)["t"]
    # cats_eyes.yaml: time_step 0.5 ms -> 0.5 s is 1000 steps
    assert len(t) == 1001
    assert t[-1] == pytest.approx(0.5, abs=1e-9)
    assert json.loads(stdout)["duration"] == pytest.approx(0.5, abs=1e-12)


# --------------------------------------------------------------------------------------
# ride over a measured road CSV: what the wheels see
# --------------------------------------------------------------------------------------
def test_road_csv_semantics(cli, write_csv, tmp_path):
    # road from x = 5 m: left track steps up 20 mm between 6 and 7 m, right track drops 15 mm
    # between 7 and 8 m; the first row is not at zero height
    path = write_csv("measured.csv", [(5, 0.01, 0.005), (6, 0.01, 0.005), (7, 0.03, 0.005), (8, 0.03, -0.01)])
    out = tmp_path / "csvrun"
    code, _, err = cli("ride", VEHICLE, "--road-csv", path, "--speed", "36", "--enveloping", "off",
                       "--time-step", "0.001", "--out", out)
    assert code == 0, err
    cols = read_timeseries(out)
    t = cols["t"]
    # default duration: rear axle leaves the profile, then 1 s: (8 - 5 + 2.42) / 10 + 1 = 1.542 s, 1 ms steps
    assert len(t) == 1543
    assert np.allclose(np.diff(t), 1e-3, rtol=0, atol=1e-9)

    def z(corner, time):
        return cols[f"road_z_{corner}"][int(round(time / 1e-3))]

    # hand-computed: front axle at x = 5 + 10 t, rear axle at 5 + 10 t - 2.42 (10 m/s = 36 km/h);
    # before x = 5 the road is flat at the first row (0.01, 0.005), after x = 8 at the last row
    expected = {
        0.0: (0.01, 0.005, 0.01, 0.005),        # front at the first x, rear on the flat extension
        0.05: (0.01, 0.005, 0.01, 0.005),       # front 5.5 m, rear 3.08 m
        0.15: (0.02, 0.005, 0.01, 0.005),       # front 6.5 m: halfway up the left step
        0.25: (0.03, -0.0025, 0.01, 0.005),     # front 7.5 m: halfway down the right drop
        0.35: (0.03, -0.01, 0.0116, 0.005),     # front past the end; rear 6.08 m
        0.392: (0.03, -0.01, 0.02, 0.005),      # rear 6.5 m = where the front was at 0.15 s
        0.492: (0.03, -0.01, 0.03, -0.0025),    # rear 7.5 m = where the front was at 0.25 s
        1.5: (0.03, -0.01, 0.03, -0.01),        # everything past the end
    }
    for time, values in expected.items():
        for corner, value in zip(CORNERS, values):
            # CSV output keeps 9 significant digits: 1e-10 m absolute on centimetre heights
            assert z(corner, time) == pytest.approx(value, abs=1e-10), (corner, time)
    # every point reaches the rear axle wheelbase / speed = 0.242 s = 242 steps later
    for side in ("L", "R"):
        front, rear = cols[f"road_z_F{side}"], cols[f"road_z_R{side}"]
        assert np.allclose(rear[242:], front[:-242], rtol=0, atol=1e-10)
        assert np.allclose(rear[:243], front[0], rtol=0, atol=1e-10)  # flat at the first row until then

    # --duration shortens a CSV run
    code, _, err = cli("ride", VEHICLE, "--road-csv", path, "--speed", "36", "--duration", "0.4",
                       "--enveloping", "off", "--out", tmp_path / "short")
    assert code == 0, err
    assert len(read_timeseries(tmp_path / "short")["t"]) == 801  # 0.4 s / 0.5 ms (the CSV default) + 1


@pytest.mark.parametrize("ballast", BALLASTS)
def test_flat_road_csv_is_static_equilibrium(cli, write_csv, tmp_path, ballast):
    path = write_csv("flat.csv", [(0, 0, 0), (20, 0, 0)])
    code, stdout, err = cli("vehicle", VEHICLE, "--ballast", ballast, "--json")
    assert code == 0, err
    static = json.loads(stdout)["static_state"]
    out = tmp_path / "flat"
    code, _, err = cli("ride", VEHICLE, "--road-csv", path, "--speed", "50", "--duration", "1",
                       "--ballast", ballast, "--out", out)
    assert code == 0, err
    cols = read_timeseries(out)
    # contract: on a flat road the car stays in its static equilibrium
    for name in ("seat_az", "body_roll_acc", "body_pitch_acc"):
        assert np.max(np.abs(cols[name])) < 1e-3, name           # m/s^2 or rad/s^2
    assert np.max(np.abs(cols["body_z"] - static["body_z"])) < 1e-6      # m
    # resolve's equilibrium uses Exudyn's exact Rxyz kinematics, so pitch holds too (with small-angle
    # kinematics it drifted 1.46e-6 rad at GVM, static pitch -0.0206 rad: x pitch^3 / 6 of travel)
    assert np.max(np.abs(cols["body_pitch"] - static["body_pitch"])) < 1e-6  # rad
    assert np.max(np.abs(cols["body_roll"] - static["body_roll"])) < 1e-6   # rad
    for c in CORNERS:
        assert not cols[f"liftoff_{c}"].any()


# --------------------------------------------------------------------------------------
# rh-exudyn vehicle --json: the resolved model against hand computation from the YAML
# --------------------------------------------------------------------------------------
def _si(text) -> float:
    """'75 kg' / '-1.05 m' / 0.55 -> float, for the SI units used in the bundled file."""
    return float(str(text).split()[0])


@pytest.fixture(scope="module")
def hatchback_yaml() -> dict:
    return yaml.safe_load(VEHICLE.read_text())


def _hand_mass_properties(doc: dict, ballast: str):
    """Ballasted sprung mass, CG and inertia (parallel-axis theorem) from the file by hand."""
    body = doc["body"]
    points = [(_si(body["sprung_mass"]), np.array([_si(body["cg"][k]) for k in "xyz"]))]
    for m in doc["ballasts"][ballast]["masses"]:
        points.append((_si(m["mass"]), np.array([_si(m[k]) for k in "xyz"])))
    mass = sum(m for m, _ in points)
    cg = sum(m * r for m, r in points) / mass
    inertia = np.diag([_si(body["inertia"][k]) for k in ("roll", "pitch", "yaw")])
    for m, r in points:
        d = r - cg
        inertia = inertia + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, cg, inertia


@pytest.mark.parametrize("ballast", BALLASTS)
def test_vehicle_json_matches_hand_computation(cli, hatchback_yaml, ballast):
    code, stdout, err = cli("vehicle", VEHICLE, "--ballast", ballast, "--json")
    assert code == 0, err
    d = json.loads(stdout)
    for key in ("sprung_mass", "roll_inertia", "pitch_inertia", "yaw_inertia", "cg_to_front_axle",
                "wheelbase", "cg_height", "seat", "corners", "natural_frequencies_hz"):
        assert key in d, key
    assert list(d["corners"]) == list(CORNERS)
    corner_keys = {"position", "unsprung_mass", "wheel_rate", "anti_roll_rate", "damper_curve", "tyre_rate",
                   "tyre_damping", "bump_clearance", "bumper_curve", "rebound_clearance", "rebound_curve",
                   "static_tyre_load"}
    for c in CORNERS:
        assert corner_keys <= set(d["corners"][c]), c

    mass, cg, J = _hand_mass_properties(hatchback_yaml, ballast)
    ballast_mass = {"kerb_2front": 150.0, "gvm": 410.0}[ballast]  # sum of the file's point masses
    assert d["sprung_mass"] == pytest.approx(960.0 + ballast_mass, rel=1e-12)
    assert d["sprung_mass"] == pytest.approx(mass, rel=1e-12)
    assert d["roll_inertia"] == pytest.approx(J[0, 0], rel=1e-9)
    assert d["pitch_inertia"] == pytest.approx(J[1, 1], rel=1e-9)
    assert d["yaw_inertia"] == pytest.approx(J[2, 2], rel=1e-9)
    assert d["cg_to_front_axle"] == pytest.approx(-cg[0], rel=1e-12)
    assert d["cg_height"] == pytest.approx(cg[2], rel=1e-12)
    assert d["wheelbase"] == pytest.approx(WHEELBASE, rel=1e-15)
    assert d["seat"] == pytest.approx([-1.05 - cg[0], 0.37 - cg[1]], abs=1e-12)  # seat (x, y) from the CG

    # spring: 20 N/mm at installation ratio 0.95 on both axles -> wheel rate k IR^2
    wheel_rate = 20e3 * 0.95**2
    # front bar: k_t = G pi d^4 / (32 l), k_ar = 2 k_t IR^2 / r^2 (spec.AntiRollBar, METHOD section 3)
    k_t = 80e9 * math.pi * 0.020**4 / (32 * 0.75)
    front_ar = 2 * k_t * 0.5**2 / 0.25**2
    # twist beam: k_ar = 2 K / t^2 + added wheel rate (spec.TwistBeam)
    rear_ar = 2 * 2500 / 1.38**2 + 5e3
    a = -cg[0]
    positions = {"FL": (a, 0.70), "FR": (a, -0.70), "RL": (a - WHEELBASE, 0.69), "RR": (a - WHEELBASE, -0.69)}
    for c in CORNERS:
        corner = d["corners"][c]
        front = c[0] == "F"
        ir_damper = 0.95 if front else 0.9
        ir_stop = 0.95 if front else 0.9
        assert corner["position"] == pytest.approx(positions[c], abs=1e-12)
        assert corner["unsprung_mass"] == (38.0 if front else 32.0)
        assert corner["wheel_rate"] == pytest.approx(wheel_rate, rel=1e-12)
        assert corner["anti_roll_rate"] == pytest.approx(front_ar if front else rear_ar, rel=1e-12)
        assert corner["tyre_rate"] == pytest.approx(190e3, rel=1e-12)   # table point [30 psi, 190 N/mm]
        assert corner["tyre_damping"] == pytest.approx(100.0, rel=1e-12)
        # damper at the wheel: velocity / IR, force * IR; first rebound point [0.05 m/s, 220 or 200 N]
        curve = np.array(corner["damper_curve"])
        assert len(curve) == 11  # 6 rebound points + 5 compression points (shared origin)
        rebound_force = 220.0 if front else 200.0
        compression_force = 110.0 if front else 100.0
        assert any(np.allclose(p, [0.05 / ir_damper, rebound_force * ir_damper], rtol=1e-12) for p in curve)
        assert any(np.allclose(p, [-0.05 / ir_damper, -compression_force * ir_damper], rtol=1e-12) for p in curve)
        assert np.all(np.diff(curve[:, 0]) > 0) and np.all(np.diff(curve[:, 1]) > 0)
        # bumper / rebound stop at the wheel: first point [5 mm, 300 N] / [3 mm, 500 N]
        assert corner["bumper_curve"][1] == pytest.approx([5e-3 / ir_stop, 300 * ir_stop], rel=1e-12)
        assert corner["rebound_curve"][1] == pytest.approx([3e-3 / ir_stop, 500 * ir_stop], rel=1e-12)
        # clearances left at this ballast = design clearance (file value / IR) -/+ static travel
        bump_design = (0.057 if front else 0.080) / ir_stop
        rebound_design = (0.066 if front else 0.072) / ir_stop
        assert corner["bump_clearance"] == pytest.approx(bump_design - corner["static_travel"], abs=1e-12)
        assert corner["rebound_clearance"] == pytest.approx(rebound_design + corner["static_travel"], abs=1e-12)
        assert corner["bump_clearance"] > 0

    loads = [d["corners"][c]["static_tyre_load"] for c in CORNERS]
    # static tyre loads carry the whole car: (sprung + 2 x 38 + 2 x 32 kg) g
    assert sum(loads) == pytest.approx((mass + 140.0) * G, rel=1e-6)
    assert loads[0] == pytest.approx(loads[1], rel=1e-9) and loads[2] == pytest.approx(loads[3], rel=1e-9)

    freqs = d["natural_frequencies_hz"]
    assert len(freqs) == 7 and freqs == sorted(freqs)
    # three body modes in the passenger-car ride range (Gillespie, Fundamentals of Vehicle Dynamics, ch. 6)
    assert all(0.8 < f < 2.0 for f in freqs[:3])
    # wheel hop with the body held still: sqrt((k_w + k_t [+ k_ar]) / m_u) / 2 pi (in-phase / anti-phase
    # wheels of an axle); the moving body shifts them by well under 1 %
    hop = sorted(math.sqrt((wheel_rate + 190e3 + k) / m) / (2 * math.pi)
                 for m, ks in ((38.0, (0.0, front_ar)), (32.0, (0.0, rear_ar))) for k in ks)
    assert freqs[3:] == pytest.approx(hop, rel=1e-2)


def test_gvm_uses_more_bump_clearance_than_kerb(cli):
    clearance = {}
    for ballast in BALLASTS:
        code, stdout, err = cli("vehicle", VEHICLE, "--ballast", ballast, "--json")
        assert code == 0, err
        clearance[ballast] = [json.loads(stdout)["corners"][c]["bump_clearance"] for c in CORNERS]
    for c, kerb, gvm in zip(CORNERS, clearance["kerb_2front"], clearance["gvm"]):
        assert 0 < gvm < kerb, c  # 410 kg more load sags every corner (strict inequality)


def test_bare_2_2e5_spring_rate_through_the_cli(cli, variants):
    path = variants.change("axles.rear.spring.rate", "2.2e5")
    code, stdout, err = cli("vehicle", path, "--json")
    assert code == 0, err
    corners = json.loads(stdout)["corners"]
    assert corners["RL"]["wheel_rate"] == pytest.approx(2.2e5 * 0.95**2, rel=1e-12)   # SI N/m x IR^2
    assert corners["FL"]["wheel_rate"] == pytest.approx(20e3 * 0.95**2, rel=1e-12)    # untouched front


# known bugs (see the report): the --road-csv path never checks --duration, and a non-finite
# --duration reaches int(round(...)) in simulation.corner_inputs.  strict: fixing them flips these.

@pytest.mark.parametrize("duration, road_csv", [("0", True), ("-1", True), ("nan", True), ("inf", False)],
                         ids=["csv-zero", "csv-negative", "csv-nan", "scenario-inf"])
def test_bad_duration_exits_2(cli, write_csv, tmp_path, duration, road_csv):
    source = ["--road-csv", _flat_csv(write_csv), "--speed", "30"] if road_csv else [_scenario("cats_eyes")]
    code, _, err = cli("ride", VEHICLE, *source, "--duration", duration, "--out", tmp_path / "out")
    assert code == 2
    assert_one_line_error(err, "--duration", "> 0 s")
    assert not (tmp_path / "out").exists()


def test_the_text_summary_says_what_a_grade_leaves_out():
    """``ride`` on the cats' eyes prints absorption without the waves' head toss, and on the
    waves the points they cost in absorption: before, only ``--json`` said so."""
    from rh_exudyn.cli.ride import format_summary

    base = {"vehicle": "v", "ballast": "b", "scenario": "e", "speed": 13.9, "duration": 1.5, "time_step": 1e-3,
            "enveloping": "tandem", "seat_az_peak": 1.0, "seat_az_rms": 0.5, "seat_ax_peak": 0.1, "seat_ay_peak": 0.1,
            "body_pitch_acc_peak": 1.0, "body_roll_acc_peak": 1.0, "corners": {}, "liftoff": False,
            "features": {"head_ay_aw": 0.61}}
    cats = format_summary({**base, "grade": 6.44, "ride_metric": "absorption",
                           "grade_excludes": ["single_sided_waves"]})
    assert ("ride grade (absorption): 6.44 / 10; this event's terms only, without single_sided_waves "
            "(graded in the same metric)") in cats
    waves = format_summary({**base, "grade": None, "graded_in": {"absorption": -0.9156}})
    assert "graded in absorption: -0.92 points" in waves and "head toss (head lateral, Wd) a_w 0.610 m/s^2" in waves
