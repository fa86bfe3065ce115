"""OpenCRG roads: heights under each wheel line, sections, laps, errors, the ride command.

Every surface is written by tests/crg_files.py from known heights (multiples of
1/128 m, exact in the text format's 7 decimals, in float32 and in double), so the heights
OpenCRG returns can be checked exactly.  Reference for every expected value: the
grid as written, bilinear in (u, v) (OpenCRG's evaluation; on a node or along a line of
constant v that is the plain linear interpolation in u), minus the height at the
reference point (u_start of the file, v = 0) that OpenCRG's default modifiers move to
z = 0 when a file has no $ROAD_CRG_MODS block.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from crg_files import write_crg
from rh_exudyn.cli import main
from rh_exudyn.errors import SpecError
from rh_exudyn.sim import crg, road, simulation
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.mechanics.resolve import resolve

Q = 1.0 / 128.0  # height quantum, m (exact in every representation used)


def grid_ij(nu, nv):
    """z[i, j] = (i + 2 j) / 128 m: each node's height names its indices."""
    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    return (i + 2.0 * j) * Q


@pytest.fixture(params=["LRFI", "KRBI"])
def fmt(request):
    return request.param


def test_heights_under_each_wheel_line_exact(tmp_path, fmt):
    # u = 0 .. 10 m every 0.5 m; v = -1 .. 1 m every 0.25 m (9 long sections)
    z = grid_ij(21, 9)
    path = write_crg(tmp_path / f"ij_{fmt}.crg", z, du=0.5, v_right=-1.0, dv=0.25, fmt=fmt)
    front, rear = crg.CrgRoad(file=str(path)).wheel_profiles(front_track=1.5, rear_track=1.0)
    shift = z[0, 4]  # reference point (u = 0, v = 0) moved to z = 0 by OpenCRG's default modifiers
    np.testing.assert_array_equal(front.x, np.arange(21) * 0.5)
    np.testing.assert_array_equal(rear.x, front.x)
    # FL at v = +0.75 (long section 8), FR at -0.75 (2), RL at +0.5 (7), RR at -0.5 (3), 1-based
    np.testing.assert_array_equal(front.z_left, z[:, 7] - shift)
    np.testing.assert_array_equal(front.z_right, z[:, 1] - shift)
    np.testing.assert_array_equal(rear.z_left, z[:, 6] - shift)
    np.testing.assert_array_equal(rear.z_right, z[:, 2] - shift)
    assert front.meta["lines"] == {"FL": 0.75, "FR": -0.75, "RL": 0.5, "RR": -0.5}


def test_v_offset_between_long_sections_is_bilinear(tmp_path):
    z = grid_ij(21, 9)
    path = write_crg(tmp_path / "ij.crg", z, du=0.5, v_right=-1.0, dv=0.25)
    front, rear = crg.CrgRoad(file=str(path), v_offset=0.1).wheel_profiles(1.5, 1.0)
    shift = z[0, 4]
    # z is linear in v: at v the height is (i + 2 (v + 1) / 0.25) / 128, exact up to rounding
    i = np.arange(21)
    for prof, (vl, vr) in ((front, (0.85, -0.65)), (rear, (0.6, -0.4))):
        np.testing.assert_allclose(prof.z_left, (i + 2 * (vl + 1) / 0.25) * Q - shift, rtol=0, atol=1e-12)
        np.testing.assert_allclose(prof.z_right, (i + 2 * (vr + 1) / 0.25) * Q - shift, rtol=0, atol=1e-12)


def test_explicit_empty_modifiers_keep_the_file_heights(tmp_path):
    z = grid_ij(5, 9)
    path = write_crg(tmp_path / "nomods.crg", z, du=1.0, v_right=-1.0, dv=0.25, mods=[])
    front, _ = crg.CrgRoad(file=str(path)).wheel_profiles(1.5, 1.0)
    np.testing.assert_array_equal(front.z_left, z[:, 7])  # no reference-point shift


def test_section_and_repeat(tmp_path):
    z = grid_ij(21, 9)
    path = write_crg(tmp_path / "ij.crg", z, du=0.5, v_right=-1.0, dv=0.25)
    shift = z[0, 4]
    one, _ = crg.CrgRoad(file=str(path), u_start=1.25, u_end=4.0).wheel_profiles(1.5, 1.0)
    # ends included exactly (1.25 is between cross sections 2 and 3: linear in u)
    np.testing.assert_array_equal(one.x, [1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0])
    np.testing.assert_allclose(one.z_left, (one.x / 0.5 + 14) * Q - shift, rtol=0, atol=1e-12)
    three, _ = crg.CrgRoad(file=str(path), u_start=1.25, u_end=4.0, repeat=3).wheel_profiles(1.5, 1.0)
    np.testing.assert_allclose(three.x[-1] - three.x[0], 3 * 2.75, rtol=0, atol=1e-12)
    # each lap is lap 1 shifted by the section length, away from the 1 m blend before each joint
    # (the blended joint itself: tests/test_crg_laps.py); the last lap is lap 1 exactly
    for k in range(3):
        free = (three.x >= 1.25 + k * 2.75 - 1e-12) & (three.x <= 3.0 + k * 2.75 + 1e-12)
        np.testing.assert_allclose(three.z_left[free], np.interp(three.x[free] - k * 2.75, one.x, one.z_left),
                                   rtol=0, atol=1e-12)
    last = three.x >= 1.25 + 2 * 2.75 - 1e-12
    np.testing.assert_allclose(three.z_left[last], one.z_left, rtol=0, atol=0)
    assert crg.CrgRoad(file=str(path), u_start=1.25, u_end=4.0, repeat=3).length() == pytest.approx(8.25)


@pytest.mark.parametrize("kwargs, key", [
    ({"repeat": 0}, "repeat"), ({"repeat": 1.5}, "repeat"), ({"u_start": 3.0, "u_end": 2.0}, "u_end"),
    ({"v_offset": math.nan}, "v_offset")])
def test_bad_parameters(tmp_path, kwargs, key):
    with pytest.raises(SpecError) as err:
        crg.CrgRoad(file="x.crg", **kwargs)
    assert err.value.key == key


def test_hole_under_a_wheel_line_is_an_error(tmp_path):
    z = grid_ij(21, 9)
    z[6, 7] = math.nan  # under FL (v = +0.75) at u = 3 m
    path = write_crg(tmp_path / "hole.crg", z, du=0.5, v_right=-1.0, dv=0.25)
    with pytest.raises(SpecError) as err:
        crg.CrgRoad(file=str(path)).wheel_profiles(1.5, 1.0)
    assert err.value.file == str(path)
    # OpenCRG gives no height on the cells next to a NaN node: u = 2.5 .. 3 m (cell [2.5, 3])
    assert "FL" in str(err.value) and "NaN" in str(err.value) and "u = 2.5 .. 3 m" in str(err.value)
    # a section that does not touch the hole is fine
    front, _ = crg.CrgRoad(file=str(path), u_end=2.0).wheel_profiles(1.5, 1.0)
    assert np.all(np.isfinite(front.z_left))


def test_hole_at_the_border_is_not_filled_in(tmp_path):
    # OpenCRG's default modifiers would replace border NaNs by the last valid value
    z = grid_ij(21, 9)
    z[4:8, 0] = math.nan  # rightmost long section, v = -1
    path = write_crg(tmp_path / "border.crg", z, du=0.5, v_right=-1.0, dv=0.25)
    with pytest.raises(SpecError, match="FR"):
        crg.CrgRoad(file=str(path), v_offset=-0.25).wheel_profiles(1.5, 1.0)   # FR at v = -1.0


def test_wheel_line_outside_the_v_range(tmp_path):
    path = write_crg(tmp_path / "narrow.crg", grid_ij(21, 9), du=0.5, v_right=-1.0, dv=0.25)
    with pytest.raises(SpecError) as err:
        crg.CrgRoad(file=str(path), v_offset=0.5).wheel_profiles(1.5, 1.0)
    assert err.value.file == str(path)
    assert "FL" in str(err.value) and "v range [-1, 1]" in str(err.value)


def test_unreadable_and_missing_files(tmp_path):
    bad = tmp_path / "garbage.crg"
    bad.write_text("this is not a CRG file\n")
    with pytest.raises(SpecError) as err:
        crg.surface_info(bad)
    assert err.value.file == str(bad) and "cannot read" in str(err.value)
    with pytest.raises(SpecError, match="not found"):
        crg.surface_info(tmp_path / "missing.crg")


# --------------------------------------------------------------------------------------
# through the ride command
# --------------------------------------------------------------------------------------

def _car_surface(tmp_path, fmt="LRFI"):
    """A 20 m surface for the bundled car (tracks 1.40 / 1.38 m): v = -1 .. 1 m every 0.01 m;
    heights (i % 4) / 128 m along u (du = 0.5 m), plus 1/128 m on the left half (v >= 0)."""
    nu, nv = 41, 201
    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    z = ((i % 4) + (j >= 100)) * Q * np.ones((nu, nv))
    return write_crg(tmp_path / f"car_{fmt}.crg", z, du=0.5, v_right=-1.0, dv=0.01, fmt=fmt), z


def _read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names = rows[0]
    data = np.array(rows[1:], dtype=float)
    return {n: data[:, k] for k, n in enumerate(names)}


def test_ride_road_crg_heights_under_each_contact_point(tmp_path, capsys):
    path, z = _car_surface(tmp_path, "KRBI")
    out = tmp_path / "out"
    code = main(["ride", "compact_hatchback", "--road-crg", str(path), "--speed", "36", "--duration", "1.5",
                 "--enveloping", "off", "--out", str(out), "--json"])
    assert code == 0
    capsys.readouterr()
    cols = _read_csv(out / "timeseries.csv")
    rv = resolve(load_vehicle("compact_hatchback"), "kerb_2front")
    t, V, L = cols["t"], 10.0, rv.wheelbase
    u_nodes = np.arange(41) * 0.5
    shift = z[0, 100]
    # lines: FL v = +0.70 -> j = 170, FR -0.70 -> 30, RL +0.69 -> 169, RR -0.69 -> 31
    expected = {"FL": np.interp(V * t, u_nodes, z[:, 170]), "FR": np.interp(V * t, u_nodes, z[:, 30]),
                "RL": np.interp(V * t - L, u_nodes, z[:, 169]), "RR": np.interp(V * t - L, u_nodes, z[:, 31])}
    for c, zc in expected.items():
        # the CSV keeps 9 significant digits
        np.testing.assert_allclose(cols[f"road_z_{c}"], zc - shift, rtol=0, atol=1e-9 * 0.04, err_msg=c)
    # the rear axle starts a wheelbase behind u = 0: flat at the first cross section
    assert np.all(cols["road_z_RL"][V * t < L] == z[0, 169] - shift)


def test_ride_road_crg_default_duration_and_enveloping(tmp_path, capsys):
    path, _ = _car_surface(tmp_path)
    sc = simulation.crg_scenario(str(path), 10.0, wheelbase=2.42)
    # the rear axle leaves the 20 m section after (20 + 2.42) / 10 s, then 1 s of settling
    assert sc.duration == pytest.approx(22.42 / 10.0 + simulation.CSV_SETTLE_TIME, rel=1e-12)
    rv = resolve(load_vehicle("compact_hatchback"), "kerb_2front")
    sc = simulation.crg_scenario(str(path), 10.0, duration=0.5)
    front, rear = simulation.axle_profiles(rv, sc)
    _, z_off, _ = simulation.corner_inputs(rv, sc, front, enveloping="none", rear_profile=rear)
    _, z_on, _ = simulation.corner_inputs(rv, sc, front, enveloping="tandem", rear_profile=rear)
    # enveloping smooths the 7.8 mm steps between cross sections: never above the raw peaks
    # (the surface is a triangle wave with 23 mm crests) and not identical to the raw input
    assert np.max(z_on) <= np.max(z_off) + 1e-12
    assert not np.allclose(z_on, z_off, atol=1e-4)


def test_ride_road_crg_errors_are_one_line_exit_2(tmp_path, capsys):
    z = grid_ij(21, 9)
    z[6, 7] = math.nan
    hole = write_crg(tmp_path / "hole.crg", z, du=0.5, v_right=-1.0, dv=0.25)   # v only +-1 m
    code = main(["ride", "compact_hatchback", "--road-crg", str(hole), "--speed", "36", "--duration", "0.5"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert str(hole) in err and "NaN" in err
    narrow = write_crg(tmp_path / "narrow.crg", grid_ij(21, 5), du=0.5, v_right=-0.5, dv=0.25)
    code = main(["ride", "compact_hatchback", "--road-crg", str(narrow), "--speed", "36", "--duration", "0.5"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and str(narrow) in err and "v range" in err
    garbage = tmp_path / "garbage.crg"
    garbage.write_bytes(b"\x00\x01 not a crg")
    code = main(["ride", "compact_hatchback", "--road-crg", str(garbage), "--speed", "36"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and str(garbage) in err


def test_scenario_file_with_an_opencrg_road(tmp_path, capsys):
    path, _ = _car_surface(tmp_path)
    (tmp_path / "crg_road.yaml").write_text(
        "schema: rh-exudyn/scenario\nversion: 1\nname: crg_road\nspeed: 36 km/h\nduration: 0.5 s\n"
        "time_step: 1 ms\nseed: 0\nroad:\n  type: opencrg\n  file: car_LRFI.crg\n  v_offset: 5 cm\n"
        "  u_start: 1 m\n  repeat: 2\n")
    sc = load_scenario(tmp_path / "crg_road.yaml")
    assert sc.road_kind == "opencrg" and sc.road_params["v_offset"] == pytest.approx(0.05)
    rv = resolve(load_vehicle("compact_hatchback"), "kerb_2front")
    front, rear = simulation.axle_profiles(rv, sc)
    assert front.meta["lines"]["FL"] == pytest.approx(0.75) and front.x[0] == 1.0
    assert front.x[-1] == pytest.approx(1.0 + 2 * 19.0)
    code = main(["ride", "compact_hatchback", str(tmp_path / "crg_road.yaml"), "--json"])
    assert code == 0


def test_road_registry_declares_opencrg():
    gen = road.GENERATORS["opencrg"]
    assert set(gen.params) == {"file", "v_offset", "u_start", "u_end", "repeat"}
    assert gen.params["file"].required and not gen.has_seed
