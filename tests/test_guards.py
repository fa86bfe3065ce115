"""Runs that cannot pass garbage off as a result: speed bounds, the time step against the
model's highest natural frequency, physical bounds on travel and forces, unresolved stop
contacts, and a clean stdout (no solver banner) for ``--json``.

Each case here gave exit 0 with a wrong answer before the guards (1e9 km/h: a 9.5/10 ride
grade; a road CSV in mm: 1 m of travel and 0.8 MN; a bumper "wall": 3.7e11 N).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from rh_exudyn.cli import main
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.sim import linear, ride_model, simulation

REPO = Path(__file__).resolve().parents[1]
VEHICLE = REPO / "vehicles" / "compact_hatchback.yaml"
EXAMPLE_ROAD = REPO / "scenarios" / "data" / "example_road.csv"


def _scenario_copy(tmp_path, name, **changes):
    data = yaml.safe_load((REPO / "scenarios" / f"{name}.yaml").read_text())
    data.update(changes)
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _vehicle_copy(tmp_path, edit):
    data = yaml.safe_load(VEHICLE.read_text())
    edit(data)
    out = tmp_path / "vehicle.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


# ---------------------------------------------------------------------------------- speed

def test_absurd_speed_is_refused(tmp_path, capsys):
    code = main(["ride", "compact_hatchback", "--road-csv", str(EXAMPLE_ROAD), "--speed", "1e9"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "--speed" in err and "400 km/h" in err and len(err.splitlines()) == 1
    path = _scenario_copy(tmp_path, "potholes", speed="1e9 km/h")
    code = main(["ride", "compact_hatchback", str(path)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and f"{path}: speed:" in err


def test_speed_bounds_are_inclusive():
    assert simulation.check_speed(simulation.MAX_SPEED) == simulation.MAX_SPEED
    assert simulation.check_speed(simulation.MIN_SPEED) == simulation.MIN_SPEED
    for bad in (simulation.MAX_SPEED * 1.001, 0.0, -1.0, math.inf, math.nan):
        with pytest.raises(SpecError):
            simulation.check_speed(bad)


# ------------------------------------------------------------------------------ time step

def test_coarse_time_step_is_refused_naming_the_frequency(tmp_path, capsys):
    rv = resolve(load_vehicle(VEHICLE), "kerb_2front")
    f_max, label = simulation.highest_mode(rv)
    # the oracle's own eigen-analysis: the highest of its seven frequencies
    assert f_max == pytest.approx(float(np.max(linear.natural_frequencies(rv))), rel=1e-12)
    assert label.startswith("wheel hop")
    path = _scenario_copy(tmp_path, "potholes", time_step="10 ms")  # omega h = 0.82
    code = main(["ride", "compact_hatchback", str(path)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and f"{path}: time_step:" in err and f"{f_max:.4g} Hz" in err and "wheel hop" in err
    # the bundled steps pass with room: omega h = 2 pi 13.1 Hz 1 ms = 0.082
    assert simulation.check_time_step(rv, 1e-3) == pytest.approx(2 * math.pi * f_max * 1e-3)


def test_light_wheels_need_a_finer_step(tmp_path, capsys):
    # 1 kg wheels: wheel hop sqrt((k_t + k_w) / m) ~ 72 Hz, omega h = 0.45 at 1 ms
    def light(d):
        d["axles"]["front"]["unsprung_mass"] = "1 kg"
        d["axles"]["rear"]["unsprung_mass"] = "1 kg"
    path = _vehicle_copy(tmp_path, light)
    code = main(["ride", str(path), "--road-csv", str(EXAMPLE_ROAD), "--speed", "60", "--time-step", "0.001"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "--time-step" in err and "wheel hop" in err


def _step_response(rv, h, duration=1.0, t0=0.1, height=0.01):
    n = int(round(duration / h))
    t = np.arange(n + 1) * h
    z = np.where(t[:, None] >= t0 - 1e-12, height, 0.0) * np.ones((1, 4))
    return ride_model.simulate(rv, z, np.zeros_like(z), h, "step")


def test_time_step_bound_measurement():
    """The measurement behind OMEGA_H_MAX: a 10 mm road step under all four wheels of
    the bundled car excites the wheel hop; the peak of the dynamic tyre force is
    compared with a converged run (omega h = 0.01).  Reference figures (docs/model.md):
    0.4 % at omega h = 0.1, 2.4 % at 0.3, 17 % at 1.0."""
    rv = resolve(load_vehicle(VEHICLE), "kerb_2front")
    omega = 2 * math.pi * simulation.highest_mode(rv)[0]

    def peak(h):
        h = 0.1 / max(1, round(0.1 / h))  # the step falls on a sample instant
        F = _step_response(rv, h).corner("tyre_force")
        return np.max(np.abs(F - F[0]), axis=0), omega * h

    ref, _ = peak(0.01 / omega)
    errors = {}
    for wh in (simulation.OMEGA_H_MAX, 1.0):
        p, actual = peak(wh / omega)
        errors[wh] = float(np.max(np.abs(p / ref - 1)))
    assert errors[simulation.OMEGA_H_MAX] < 0.03  # 2.4 % measured
    assert errors[1.0] > 0.10                     # 17 % measured: the bound is not idle


# ------------------------------------------------------------------------- physical bounds

def test_road_in_millimetres_is_a_simulation_failure(tmp_path, capsys):
    lines = []
    for line in EXAMPLE_ROAD.read_text().splitlines():
        if line.startswith("#") or line.startswith("x"):
            lines.append(line)
            continue
        x, zl, zr = line.split(",")
        lines.append(f"{x},{float(zl) * 1000:.3f},{float(zr) * 1000:.3f}")
    mm = tmp_path / "road_mm.csv"
    mm.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    code = main(["ride", "compact_hatchback", "--road-csv", str(mm), "--speed", "60", "--duration", "2.5",
                 "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 3 and captured.out == "" and not out.exists()
    assert "beyond the physical bound" in captured.err and len(captured.err.strip().splitlines()) == 1


def test_bumper_wall_is_a_simulation_failure(tmp_path, capsys):
    """The wall bumper's contact is the reason given, also when the solver gives up before the
    end (it does on this car: the steps it finished are searched for the contact)."""
    def wall(d):
        for axle in ("front", "rear"):
            d["axles"][axle]["bumper"]["curve"]["points"] = [[0, 0], [0.01, 1e9]]  # 1e9 N in 0.01 mm
    path = _vehicle_copy(tmp_path, wall)
    code = main(["ride", str(path), "potholes", "--json"])
    captured = capsys.readouterr()
    assert code == 3 and captured.out == ""
    assert "bumper contact is not resolved" in captured.err


def test_check_physical_bounds_from_the_vehicle():
    rv = resolve(load_vehicle(VEHICLE), "kerb_2front")
    h = _step_response(rv, 1e-3, duration=0.3, height=0.0)
    simulation.check_physical(rv, h)  # at rest: inside
    bounds = simulation.physical_bounds(rv)
    # compression bound = static bump clearance + curve length + max(curve length, 50 mm)
    c = rv.corners[0]
    lb = c.bumper_curve.x[-1]
    assert bounds["compression"][0] == pytest.approx(rv.bump_clearance[0] + lb + max(lb, 0.05))
    for column, value in (("travel_FL", 1e6), ("travel_RR", -1e6), ("tyre_force_RL", 1e13),
                          ("damper_force_FR", -1e13), ("bumper_force_FL", math.nan)):
        bad = ride_model.TimeHistory(columns={**h.columns, column: h[column] + value})
        with pytest.raises(SimulationError, match=column.split("_")[-1]):
            simulation.check_physical(rv, bad)


# --------------------------------------------------------------------------- clean stdout

def test_json_stdout_stays_json_and_stderr_quiet(capsys):
    code = main(["ride", "compact_hatchback", "--road-csv", str(EXAMPLE_ROAD), "--speed", "60",
                 "--duration", "0.5", "--json"])
    captured = capsys.readouterr()
    assert code == 0 and captured.err == ""
    assert json.loads(captured.out)["warnings"] == []


def test_solver_banner_never_reaches_stdout(tmp_path, capsys):
    # a wall bumper at 3.5 ms makes Exudyn's solver give up; it prints a banner to stdout
    def wall(d):
        for axle in ("front", "rear"):
            d["axles"][axle]["bumper"]["curve"]["points"] = [[0, 0], [0.01, 1e9]]
    vehicle = _vehicle_copy(tmp_path, wall)
    scenario = _scenario_copy(tmp_path, "potholes", time_step="3.5 ms")
    code = main(["ride", str(vehicle), str(scenario), "--json"])
    captured = capsys.readouterr()
    assert code == 3 and captured.out == ""
    assert len(captured.err.strip().splitlines()) == 1 and "DYNAMIC SOLVER FAILED" not in captured.err


def test_a_guarded_run_is_a_failed_row_in_a_batch(tmp_path):
    from rh_exudyn.metrics.ride import load_grading
    from rh_exudyn.metrics.scoring import load_targets
    from rh_exudyn.study import batch

    def wall(d):
        for axle in ("front", "rear"):
            d["axles"][axle]["bumper"]["curve"]["points"] = [[0, 0], [0.01, 1e9]]
    vehicle = load_vehicle(_vehicle_copy(tmp_path, wall))
    grading = load_grading()  # the potholes first: the guard trips there, before the other events run
    events = (load_scenario("potholes"),) + tuple(load_scenario(e) for e in grading.events if e != "potholes")
    ctx = batch.Context(vehicle=vehicle, factors=(), events=events, grading=grading, targets=load_targets())
    row = batch.run_task(ctx, batch.Task(run_id=1, std_order=1, coded=(), noise_level="kerb_2front",
                                         coded_noise=-1.0))
    assert row["status"] == batch.STATUS_FAILED and "bumper contact is not resolved" in row["error"]

