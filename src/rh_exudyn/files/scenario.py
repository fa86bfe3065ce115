"""Declaration of the scenario file (``schema: rh-exudyn/scenario``) and its reader.

A scenario is a road event: speed, duration (or length), time step, seed, tyre
enveloping, and a ``road`` section whose keys are declared per road type in
:mod:`rh_exudyn.files.roads`.  The reader builds the frozen
:class:`~rh_exudyn.files.spec.Scenario`; file paths in the road section are resolved
against the scenario file's folder.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace

from rh_exudyn.errors import SpecError
from rh_exudyn.files.bundled import locate
from rh_exudyn.files.roads import ROAD_TYPES, check_road_size
from rh_exudyn.files.schema import (
    At,
    Decl,
    FileKind,
    Integer,
    Obj,
    Quantity,
    Tagged,
    Text,
    header,
)
from rh_exudyn.files.spec import RIDE_METRICS, Scenario

SCHEMA_ID = "rh-exudyn/scenario"
ENVELOPING = ("tandem", "moving_average", "none")
#: shortest run accepted, in time steps (features such as jerk and VDV need a few samples)
MIN_STEPS = 100
#: longest run accepted, in time steps (1000 s at 2 kHz)
MAX_STEPS = 2_000_000
#: slowest speed accepted, m/s (0.1 km/h)
MIN_SPEED = 0.1 / 3.6
#: fastest speed accepted, m/s (400 km/h: above the top speed of road-going passenger
#: cars; beyond it a speed is a unit mistake, and at 1e9 km/h the road passes under the
#: wheels between two steps and the run reports a perfect ride)
MAX_SPEED = 400.0 / 3.6
#: longest simulated time, s
MAX_DURATION = 600.0


class _MissingForRoad(Obj):
    """A road section: a missing required key names the road type."""

    def __init__(self, kind: str, fields, description: str):
        super().__init__(fields, description)
        self.kind = kind

    def read(self, raw, at: At):
        for name, decl in self.fields.items():
            if decl.required and name not in raw:
                raise at.child(name).error(f"missing required key for a {self.kind!r} road "
                                           f"({ROAD_TYPES[self.kind].params[name].doc})")
        values = super().read(raw, at)
        values.pop("type")
        return values


def _road_variant(kind: str) -> Obj:
    fields: dict[str, Decl] = {"type": Text(choices=(kind,))}
    for name, spec in ROAD_TYPES[kind].params.items():
        if name == "seed":
            fields[name] = replace(spec, default=None).decl()  # none: the scenario's seed
        else:
            fields[name] = spec.decl()
    return _MissingForRoad(kind, fields, ROAD_TYPES[kind].doc)


ROAD = Tagged({kind: _road_variant(kind) for kind in ROAD_TYPES},
              "the road: type selects the generator and its keys")


def _scenario(v, at: At) -> Scenario:
    kind = v["road"]["_kind"]
    params = dict(v["road"])
    del params["_kind"]
    base_dir = os.path.dirname(at.file or "")
    for name, spec in ROAD_TYPES[kind].params.items():
        if name == "seed" and params.get("seed") is None:
            params["seed"] = v["seed"]
        if spec.relative and base_dir and isinstance(params.get(name), str) and not os.path.isabs(params[name]):
            params[name] = os.path.join(base_dir, params[name])
    has_duration, has_length = v["duration"] is not None, v["length"] is not None
    if has_duration == has_length:
        raise at.child("duration").error("expected exactly one of 'duration' (simulated time) or 'length' "
                                         "(distance the front axle travels)")
    duration = v["duration"] if has_duration else v["length"] / v["speed"]
    if duration / v["time_step"] > MAX_STEPS:
        raise at.child("duration" if has_duration else "length").error(
            f"expected a run of at most {MAX_STEPS} time steps ({MAX_STEPS * v['time_step']:g} s at "
            f"{v['time_step']:g} s), got {duration:g} s")
    try:
        check_road_size(params)
    except SpecError as exc:
        raise at.child("road").child(exc.key).error(exc.detail) from None
    if duration / v["time_step"] < MIN_STEPS:
        raise at.child("duration" if has_duration else "length").error(
            f"the run must last at least {MIN_STEPS} time steps ({MIN_STEPS * v['time_step']:g} s at "
            f"{v['time_step']:g} s), got {duration:g} s")
    return Scenario(name=v["name"], speed=v["speed"], duration=duration, time_step=v["time_step"], seed=v["seed"],
                    road_kind=kind, road_params=params, enveloping=v["enveloping"], ride_metric=v["ride_metric"],
                    description=v["description"], source=at.file or "")


class _Road(Decl):
    """The road section, remembering which type it was."""

    description = ROAD.description

    def read(self, raw, at: At):
        values = ROAD.read(raw, at)
        values["_kind"] = raw["type"]
        return values

    def json(self) -> dict:
        return ROAD.json()


SCENARIO = Obj({
    **header(SCHEMA_ID),
    "name": Text("event name (a grading file's metric names its event by this name)"),
    "description": Text("one-line description", default=""),
    "ride_metric": Text("the ride grade this event feeds (empty: found by the event's name)", default="",
                        choices=("",) + RIDE_METRICS),
    "speed": Quantity("speed", "constant vehicle speed (0.1 .. 400 km/h)", lo=MIN_SPEED, hi=MAX_SPEED),
    "time_step": Quantity("time", "integration time step", lo=0, lo_open=True, hi=0.01),
    "seed": Integer("random seed of the road (>= 0)", lo=0),
    "enveloping": Text("tyre enveloping filter", default="tandem", choices=ENVELOPING),
    "road": _Road(),
    "duration": Quantity("time", "simulated time (exactly one of duration or length)", default=None,
                         lo=0, lo_open=True, hi=MAX_DURATION),
    "length": Quantity("length", "distance the front axle travels (exactly one of duration or length)",
                       default=None, lo=0, lo_open=True, hi=10000.0),
}, "a road event for rh-exudyn", build=_scenario, title="rh-exudyn scenario")

KIND = FileKind("scenario", SCHEMA_ID, "rh-exudyn scenario file", SCENARIO)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file (``schema: rh-exudyn/scenario``); a bare name is a bundled one."""
    return KIND.read(str(locate(path, "scenario")))


def at_speed(scenario: Scenario, speed: float, *, key: str = "speed") -> Scenario:
    """``scenario`` driven at another ``speed`` (m/s): the same road over the same length.

    The road is built from the scenario's parameters and seed as before (a random road
    stays the same road); the duration follows the speed, ``duration * old / new``, so
    the front axle covers the distance it covered at the scenario's own speed; the time
    step is kept.  Checked as the file's own values: 0.1 .. 400 km/h, and the re-timed
    run within :data:`MIN_STEPS` .. :data:`MAX_STEPS` steps and :data:`MAX_DURATION`.

    Raises
    ------
    SpecError
        (``key``) the speed or the re-timed duration out of range, stating the limit.
    """
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not math.isfinite(speed):
        raise SpecError(f"expected a speed in km/h, got {speed!r}", key=key)
    if not MIN_SPEED * (1 - 1e-12) <= speed <= MAX_SPEED * (1 + 1e-12):
        raise SpecError(f"expected a speed of {MIN_SPEED * 3.6:g} .. {MAX_SPEED * 3.6:g} km/h, got {speed * 3.6:g}",
                        key=key)
    duration = scenario.duration * scenario.speed / speed
    steps = duration / scenario.time_step
    length = scenario.duration * scenario.speed
    if duration > MAX_DURATION or steps > MAX_STEPS:
        raise SpecError(f"at {speed * 3.6:g} km/h the {length:.4g} m of {scenario.name!r} take {duration:.4g} s, "
                        f"more than {min(MAX_DURATION, MAX_STEPS * scenario.time_step):g} s ({MAX_STEPS} steps of "
                        f"{scenario.time_step:g} s); the slowest speed for it is "
                        f"{length / min(MAX_DURATION, MAX_STEPS * scenario.time_step) * 3.6:.4g} km/h", key=key)
    if steps < MIN_STEPS:
        raise SpecError(f"at {speed * 3.6:g} km/h the {length:.4g} m of {scenario.name!r} take {duration:.4g} s, "
                        f"fewer than {MIN_STEPS} steps of {scenario.time_step:g} s; the fastest speed for it is "
                        f"{length / (MIN_STEPS * scenario.time_step) * 3.6:.4g} km/h", key=key)
    return replace(scenario, speed=float(speed), duration=float(duration))
