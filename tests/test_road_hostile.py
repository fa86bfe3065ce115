"""Hostile road runs: point contact coarser than the profile's features, and a bundled
event driven at another speed (``ride VEHICLE SCENARIO --speed KPH``)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_scenario
from rh_exudyn.files.scenario import at_speed
from rh_exudyn.sim import road, simulation


def _blocks():
    # 5 mm chamfers between 0.15 m blocks of sigma 5 mm (docs/roads.md section 2)
    return road.belgian_blocks(length=10.0, seed=1)


# ------------------------------------------------------------ point contact
def test_point_contact_coarser_than_the_chamfers_warns(recwarn):
    t = np.arange(2001) * 1e-3  # 1 ms at 50 km/h: 13.9 mm a step against 5 mm chamfers
    with pytest.warns(road.RoadWarning, match=r"reads the road every 13\.9 mm .* features of 5 mm"):
        road.corner_inputs(_blocks(), speed=50 / 3.6, wheelbase=2.5, t=t, enveloping="none")


def test_the_rule_is_the_height_missed_between_steps():
    # the same road and speed: the warning's miss is the largest gap between the profile and
    # the road as the steps see it, recomputed here from the profile itself
    prof, speed, dt = _blocks(), 50 / 3.6, 1e-3
    x0, x1 = float(prof.x[0]), float(prof.x[0]) + speed * 2.0
    steps = x0 + speed * dt * np.arange(int(round((x1 - x0) / (speed * dt))) + 1)
    inside = (prof.x >= x0) & (prof.x <= x1)
    miss = max(float(np.max(np.abs(z[inside] - np.interp(prof.x[inside], steps, np.interp(steps, prof.x, z)))))
               for z in (prof.z_left, prof.z_right))
    (text,) = road.point_contact_warnings(prof, speed=speed, time_step=dt, x0=x0, x1=x1)
    assert f"misses up to {miss * 1e3:.3g} mm" in text
    assert miss > road.POINT_CONTACT_MISS
    # a 50x finer step resolves the chamfers: no warning
    assert road.point_contact_warnings(prof, speed=speed, time_step=dt / 50, x0=x0, x1=x1) == []


def test_smooth_roads_and_enveloped_inputs_do_not_warn():
    t = np.arange(2001) * 1e-3
    ditch = road.cross_ditch()  # a 2.5 m cosine: point contact is exact enough (METHOD section 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", road.RoadWarning)
        road.corner_inputs(ditch, speed=40 / 3.6, wheelbase=2.5, t=t, enveloping="none")
        road.corner_inputs(_blocks(), speed=50 / 3.6, wheelbase=2.5, t=t, enveloping="tandem",
                           contact_length=0.15)


def test_the_ride_command_reports_the_warning_in_its_json(cli):
    code, out, err = cli("ride", "compact_hatchback", "belgian_blocks", "--enveloping", "off", "--duration", 0.3,
                         "--json")
    assert code == 0
    warnings_ = json.loads(out)["warnings"]
    assert any("point contact (enveloping off)" in w for w in warnings_)
    assert "warning: point contact (enveloping off)" in err


# ------------------------------------------------------------ --speed on a scenario
def test_an_event_at_another_speed_keeps_its_road_and_length():
    sc = load_scenario("potholes")  # 40 km/h, 4 s
    fast = at_speed(sc, 80 / 3.6)
    assert fast.speed == pytest.approx(80 / 3.6, rel=1e-15)
    assert fast.duration == pytest.approx(2.0, rel=1e-12)  # the same 44.4 m in half the time
    assert fast.time_step == sc.time_step and fast.road_params == sc.road_params and fast.seed == sc.seed
    assert simulation.build_profile(fast) == simulation.build_profile(sc)  # the same random road, bit for bit


@pytest.mark.parametrize("kph, match", [
    (0.2, r"take 840 s, more than 600 s .* the slowest speed for it is 0\.28 km/h"),
    (500, r"expected a speed of 0\.1 \.\. 400 km/h, got 500"),
])
def test_a_speed_the_event_cannot_be_run_at_is_refused_with_the_limit(kph, match):
    with pytest.raises(SpecError, match=match):
        at_speed(load_scenario("cross_ditch"), kph / 3.6)


def test_ride_scenario_speed_re_times_the_run(cli):
    code, out, err = cli("ride", "compact_hatchback", "cross_ditch", "--speed", 80, "--json")
    assert code == 0, err
    summary = json.loads(out)
    assert summary["speed"] == pytest.approx(80 / 3.6, rel=1e-12)
    assert summary["duration"] == pytest.approx(4.2 * 40 / 80, abs=1e-3)  # the bundled 4.2 s at 40 km/h
    code, _, err = cli("ride", "compact_hatchback", "cross_ditch", "--speed", 0)
    assert code == 2 and "--speed: expected a speed of 0.1 .. 400 km/h" in err
