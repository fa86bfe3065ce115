"""Declaration of the ride grading file (``schema: rh-exudyn/ride-grading``) and its reader.

For each of the four ride metrics: the event (scenario name) it is graded on, an offset
``w0`` and weights of the event's features (per SI unit of the feature), and under ``also``
the weights of further events' features graded into the same metric.  The reader
returns the validated values (:class:`GradingValues`); :func:`rh_exudyn.metrics.ride.load_grading`
builds the library's :class:`~rh_exudyn.metrics.ride.Grading` from them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from rh_exudyn.errors import InputWarning, SpecError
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


#: features whose sign carries meaning (a phase lag): any weight sign may be meant
SIGNED_FEATURES = ("front_rear_phase_deg",)


def _weights(values: dict, at: At) -> dict:
    if not values:
        raise at.error("expected at least one feature weight")
    for feature, w in values.items():
        if w > 0 and feature not in SIGNED_FEATURES:  # every other feature is a magnitude where more is worse
            warnings.warn(InputWarning(
                f"weight {w:+g} raises the grade as {feature} grows (more vibration, force or time would read as "
                f"better ride); expected a weight <= 0", at.file, at.child(feature).path), stacklevel=2)
    return values


def _metrics(values: dict, at: At) -> dict:
    for name in RIDE_METRICS:
        if name not in values:
            raise at.child(name).error("missing ride metric (a grading file grades all four)")
    own: dict[str, str] = {}
    for name, v in values.items():
        if v["event"] in own:  # one event feeds one metric (a run's features are the metric's)
            raise at.child(name).child("event").error(
                f"the event {v['event']!r} is already the own event of the ride metric {own[v['event']]!r}; "
                f"expected one event per ride metric")
        own[v["event"]] = name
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


def metric_of_event(grading, scenario) -> str | None:
    """The ride metric a scenario's run grades as its own event: its ``ride_metric`` when the
    grading has it, else the metric whose ``event`` is the scenario's name (None: none)."""
    if scenario.ride_metric in grading.metrics:
        return scenario.ride_metric
    return next((m.name for m in grading.metrics.values() if m.event == scenario.name), None)


def check_events(grading, scenarios, file: str | None = None, key: str | None = None) -> None:
    """Refuse, before any simulation, events that do not give the grading exactly what it
    grades: every metric's own event once, every ``also`` event once, nothing else, and no
    ``also`` event that declares a ``ride_metric`` (it would become that metric's own event
    and replace it).  ``grading``: a :class:`GradingValues` or a ``ride.Grading``;
    ``file``/``key``: where the list of events is written (a study's ``events``), else each
    event is named by its file."""
    also: dict[str, list[str]] = {}
    for name, m in grading.metrics.items():
        for event in m.also or {}:
            also.setdefault(event, []).append(name)

    def where(i: int) -> tuple[str | None, str | None]:
        return (file, f"{key}[{i}]") if key else (scenarios[i].source or None, None)

    def label(i: int) -> str:
        return f"{key}[{i}]" if key else repr(scenarios[i].source or scenarios[i].name)

    covered: dict[str, int] = {}
    seen_also: dict[str, int] = {}
    for i, sc in enumerate(scenarios):
        if sc.name in also and sc.ride_metric:
            own = grading.metrics[sc.ride_metric].event if sc.ride_metric in grading.metrics else None
            instead = f" in place of {own!r}" if own and own != sc.name else ""
            raise SpecError(f"the grading {grading.source} grades the event {sc.name!r} inside {also[sc.name]} "
                            f"(their 'also'), but the scenario declares ride_metric {sc.ride_metric!r}, which would "
                            f"make it that metric's own event{instead}; expected no ride_metric for an 'also' event",
                            sc.source or file, "ride_metric")
        metric = metric_of_event(grading, sc)
        if metric is None and sc.name in also:
            if sc.name in seen_also:
                raise SpecError(f"the event {sc.name!r} is named twice ({label(seen_also[sc.name])} too)", *where(i))
            seen_also[sc.name] = i
            continue
        if metric is None:
            expected = sorted({m.event for m in grading.metrics.values()} | set(also))
            raise SpecError(f"no ride metric of the grading {grading.source} is graded on the event {sc.name!r}; "
                            f"expected events {expected}", *where(i))
        if metric in covered:
            raise SpecError(f"a second event for the ride metric {metric!r} ({label(covered[metric])} grades it)",
                            *where(i))
        covered[metric] = i
    missing = [m for m in grading.metrics if m not in covered]
    if missing:
        need = {m: grading.metrics[m].event for m in missing}
        raise SpecError(f"the events give no grade for {missing}; the grading needs the events {need}", file, key)
    lacking = [e for e in also if e not in seen_also]
    if lacking:
        need = {e: also[e][0] if len(also[e]) == 1 else also[e] for e in lacking}
        whose = "study's " if key else ""
        raise SpecError(f"the grading {grading.source} also grades the events {lacking} (inside {need}); "
                        f"expected them among the {whose}events", file, key)
