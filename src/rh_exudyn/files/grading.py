"""Declaration of the ride grading file (``schema: rh-exudyn/ride-grading``) and its reader.

For each of the four ride metrics: the event (scenario name) it is graded on, an offset
``w0`` and weights of the event's features (per SI unit of the feature).  The reader
returns the validated values (:class:`GradingValues`); :func:`rh_exudyn.metrics.ride.load_grading`
builds the library's :class:`~rh_exudyn.metrics.ride.Grading` from them.
"""

from __future__ import annotations

from dataclasses import dataclass

from rh_exudyn.files.bundled import DEFAULT_GRADING, locate
from rh_exudyn.files.schema import At, FileKind, MapOf, Obj, Quantity, Text, header
from rh_exudyn.files.spec import RIDE_FEATURES, RIDE_METRICS

SCHEMA_ID = "rh-exudyn/ride-grading"


@dataclass(frozen=True)
class MetricValues:
    """One ride metric of a grading file (values as read)."""

    name: str
    event: str
    offset: float
    weights: dict
    note: str = ""
    also: dict = None  # event name -> {feature: weight}: features of further events in this grade


@dataclass(frozen=True)
class GradingValues:
    """A validated grading file."""

    metrics: dict  # name -> MetricValues, every one of RIDE_METRICS
    description: str = ""
    source: str = ""


def _weights(values: dict, at: At) -> dict:
    if not values:
        raise at.error("expected at least one feature weight")
    return values


def _metrics(values: dict, at: At) -> dict:
    for name in RIDE_METRICS:
        if name not in values:
            raise at.child(name).error("missing ride metric (a grading file grades all four)")
    own = {v["event"]: name for name, v in values.items()}
    for name, v in values.items():
        for event in v["also"]:
            if event in own:
                raise at.child(name).child("also").child(event).error(
                    f"the event {event!r} is the own event of the ride metric {own[event]!r}; expected an event "
                    f"no metric is graded on")
    return {name: MetricValues(name=name, **v) for name, v in values.items()}


_WEIGHTS = MapOf(Quantity("dimensionless", "weight of the feature, grade points per SI unit of the feature"),
                 "feature weights W (grade = clip(w0 + sum W f, 0, 10))", keys=tuple(RIDE_FEATURES),
                 unknown=f"unknown feature; expected one of {sorted(RIDE_FEATURES)}", build=_weights,
                 min_items=1)


_METRIC = Obj({
    "event": Text("name of the scenario (event) this metric is graded on"),
    "offset": Quantity("dimensionless", "offset w0 of the grade"),
    "weights": _WEIGHTS,
    "also": MapOf(_WEIGHTS, "features of further events graded into this metric (event name -> feature "
                  "weights), e.g. a head-toss road in absorption; a study then needs those events too",
                  key_what="an event name", key_pattern=r"[A-Za-z0-9_][A-Za-z0-9_.-]*",
                  key_expected="an event (scenario) name", default={}),
    "note": Text("where the weights come from", default=""),
}, "one ride metric")

GRADING = Obj({
    **header(SCHEMA_ID),
    "description": Text("one-line description", default=""),
    "metrics": MapOf(_METRIC, "the four ride metrics", keys=RIDE_METRICS,
                     unknown=f"unknown ride metric; expected one of {list(RIDE_METRICS)}", key_what="a ride metric",
                     build=_metrics, required_keys=RIDE_METRICS),
}, "ride grading weights for rh-exudyn", title="rh-exudyn ride grading",
    build=lambda v, at: GradingValues(metrics=v["metrics"], description=v["description"], source=at.file or ""))

KIND = FileKind("grading", SCHEMA_ID, "rh-exudyn ride grading file", GRADING)


def read_grading(path=None) -> GradingValues:
    """Read and validate a grading file; a bare name is a bundled one (default: the bundled grading)."""
    return KIND.read(str(locate(path or DEFAULT_GRADING, "grading")))
