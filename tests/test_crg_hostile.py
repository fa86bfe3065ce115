"""Hostile OpenCRG inputs: modifiers the C loader drops, a run longer than its section,
laps that meet with a step, holes reported by what lies under the wheel.

Surfaces are written from known heights by tests/crg_files.py (no pycrg involved)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import assert_one_line_error
from crg_files import ramp_grid, write_crg
from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.sim import crg

Q = 1.0 / 128.0  # height quantum, m (exact in text and float32)


# ------------------------------------------------------------ modifiers
@pytest.mark.parametrize("mods, match", [
    (["RFERENCE_POINT_U = 1"], r"line 13: expected a modifier OpenCRG knows, .* found 'RFERENCE_POINT_U = 1'"),
    (["GRID_NAN_MODE = 9"], r"line 13: expected a modifier OpenCRG knows, .* found 'GRID_NAN_MODE = 9'"),
    (["REFLINE_OFFSET_Z = one metre"], r"expected a number for REFLINE_OFFSET_Z, found 'one metre'"),
])
def test_a_modifier_line_opencrg_drops_is_refused(tmp_path, mods, match):
    # before: OpenCRG printed 'ignoring line 13' (or read the text as 0) and the run went on
    # without the modifier, exit 0
    path = write_crg(tmp_path / "m.crg", ramp_grid(), mods=mods)
    with pytest.raises(SpecError, match=r"\$ROAD_CRG_MODS: " + match) as info:
        crg.CrgRoad(file=str(path)).wheel_profiles(1.4, 1.4)
    assert info.value.file == str(path)


@pytest.mark.parametrize("mods, match", [
    (["SCALE_Z_GRID = 1e400"], r"expected a finite number for SCALE_Z_GRID, found inf"),
    (["REFPOINT_U = 500"], r"expected REFPOINT_U inside the surface \(0 \.\. 20 m\), found 500 m"),
    (["REFPOINT_V_FRACTION = 2"], r"expected REFPOINT_V_FRACTION inside the surface \(0 \.\. 1\), found 2"),
])
def test_a_modifier_opencrg_would_apply_silently_is_refused(tmp_path, mods, match):
    # 1e400 made every height NaN (reported as holes under every wheel); a reference point
    # off the surface was clamped to the border and moved every height
    path = write_crg(tmp_path / "m.crg", ramp_grid(), mods=mods)
    with pytest.raises(SpecError, match=match):
        crg.surface_info(path)


def test_a_known_modifier_still_applies(tmp_path):
    # REFLINE_OFFSET_Z lifts the whole surface: 1 m above the stored heights (no default
    # reference-point shift once the file has its own $ROAD_CRG_MODS)
    z = ramp_grid()
    path = write_crg(tmp_path / "m.crg", z, mods=["REFLINE_OFFSET_Z = 1"])
    front, _ = crg.CrgRoad(file=str(path)).wheel_profiles(1.5, 1.5)
    # FL at v = +0.75 between long sections 3 (0.5 m) and 4 (1 m): bilinear, z linear in v
    expected = 1.0 + 0.001 * np.arange(21) + 0.002 * (0.75 + 1.0) / 0.5
    np.testing.assert_allclose(front.z_left, expected, rtol=0, atol=1e-6)  # float32 storage


# ------------------------------------------------------------ holes under the wheel
def test_a_hole_is_counted_under_the_wheel_not_over_the_surface(tmp_path):
    z = ((np.arange(41)[:, None] % 4) * Q) * np.ones((41, 9))  # u = 0 .. 20 m every 0.5 m; v = -1 .. 1 m
    z[10, 7] = math.nan      # u = 5 m, v = 0.75 m: beside the FL line at v = 0.7 m
    z[30:36, 0] = math.nan   # far right edge, under no wheel
    z[2:40, 8] = math.nan    # left edge v = 1 m, under no wheel
    path = write_crg(tmp_path / "hole.crg", z, du=0.5, v_right=-1.0, dv=0.25, mods=[])
    with pytest.raises(SpecError) as info:
        crg.CrgRoad(file=str(path)).wheel_profiles(1.4, 1.38)
    text = str(info.value)
    # FL at v = 0.7 runs between the long sections at 0.5 and 0.75 m: one NaN node among them
    assert "FL wheel line at v = 0.7 m: 1 NaN node(s) of the long section(s) at v = 0.5 and 0.75 m" in text
    assert "at u = 5 .. 5 m" in text


# ------------------------------------------------------------ a run longer than the section
def _car_surface(tmp_path):
    """20 m, v = -1 .. 1 m every 0.01 m, heights (i % 4) / 128 m (du = 0.5 m)."""
    z = (np.arange(41)[:, None] % 4) * Q * np.ones((41, 201))
    return write_crg(tmp_path / "car.crg", z, du=0.5, v_right=-1.0, dv=0.01, mods=[])


def test_a_run_longer_than_its_section_is_refused_with_the_duration_that_fits(cli, tmp_path):
    path = _car_surface(tmp_path)
    # a 10 m section at 50 km/h for 2.5 s: the front axle would drive 34.7 m, 24.7 m of it flat
    code, _, err = cli("ride", "compact_hatchback", "--road-crg", path, "--speed", 50, "--u-end", 10,
                       "--duration", 2.5)
    assert code == 2
    wheelbase = load_vehicle("compact_hatchback").wheelbase
    fits = (10.0 + wheelbase) / (50 / 3.6) + 1.0  # rear axle out of the section, then 1 s to settle
    line = assert_one_line_error(err, "--duration: the OpenCRG section car.crg is 10 m long", "at 50 km/h",
                                 "needs 34.72 m")
    assert f"--duration {math.floor(fits * 1000) / 1000:g} s fits" in line


def test_the_default_duration_and_one_that_fits_run(cli, tmp_path):
    path = _car_surface(tmp_path)
    wheelbase = load_vehicle("compact_hatchback").wheelbase
    fits = math.floor(((10.0 + wheelbase) / 10.0 + 1.0) * 1000) / 1000  # 36 km/h
    code, out, err = cli("ride", "compact_hatchback", "--road-crg", path, "--speed", 36, "--u-end", 10,
                         "--duration", fits, "--time-step", 0.001, "--json")
    assert code == 0, err
    assert json.loads(out)["duration"] == pytest.approx(fits, abs=1e-3)


# ------------------------------------------------------------ laps
def test_laps_are_blended_over_a_raised_cosine_without_a_step(tmp_path):
    z = np.tile(np.linspace(0.0, 0.02, 21)[:, None], (1, 9))  # u = 0 .. 20 m, the end 20 mm above the start
    path = write_crg(tmp_path / "lap.crg", z, du=1.0, v_right=-1.0, dv=0.25, mods=[])
    one, _ = crg.CrgRoad(file=str(path)).wheel_profiles(1.5, 1.5)
    two, _ = crg.CrgRoad(file=str(path), repeat=2).wheel_profiles(1.5, 1.5)
    step = float(one.z_left[-1] - one.z_left[0])
    assert step == pytest.approx(0.02, abs=1e-6)
    blend = crg.LAP_BLEND_LENGTH
    joint = 20.0
    # before: the last cell (1 m) ramped by 20 mm -> the ride saw a 20 mm slope change of 2 %
    # plus the lap's own slope; now the joint is continuous and the extra slope is at most
    # pi * step / (2 B) (the raised cosine's steepest point), sampled every B / 32
    zone = (two.x >= joint - blend - 1e-12) & (two.x <= joint + 1e-12)
    assert np.count_nonzero(zone) == 33
    extra = two.z_left - np.interp(np.where(two.x > joint, two.x - 20.0, two.x), one.x, one.z_left)
    slope_extra = np.diff(extra[zone]) / np.diff(two.x[zone])
    assert np.max(np.abs(slope_extra)) <= math.pi * step / (2 * blend) + 1e-9
    k = int(np.flatnonzero(np.isclose(two.x, joint))[0])
    assert two.z_left[k] == pytest.approx(one.z_left[0], abs=1e-12)  # meets the next lap's start
    assert abs(two.z_left[k + 1] - two.z_left[k]) <= abs(one.z_left[1] - one.z_left[0]) + 1e-12  # no step
    # outside the blend zone the first lap is the section itself
    free = two.x < joint - blend - 1e-12
    np.testing.assert_allclose(two.z_left[free], np.interp(two.x[free], one.x, one.z_left), rtol=0, atol=1e-12)


def test_a_lap_joint_above_the_bound_is_refused(tmp_path):
    z = np.tile(np.linspace(0.0, 0.06, 21)[:, None], (1, 9))  # the section ends 60 mm above its start
    path = write_crg(tmp_path / "steep.crg", z, du=1.0, v_right=-1.0, dv=0.25, mods=[])
    with pytest.raises(SpecError, match=r"2 laps: the section ends 60\.0 mm above its start on the FL wheel line .*"
                                        r"only up to 50 mm") as info:
        crg.CrgRoad(file=str(path), repeat=2).wheel_profiles(1.5, 1.5)
    assert info.value.file == str(path)
