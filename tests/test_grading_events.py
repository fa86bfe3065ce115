"""How the events of a study or of ``evaluate`` meet the grading's ``also`` events: an
``also`` event that declares a ``ride_metric`` (it would replace that metric's own event:
the absorption grade was computed from the waves alone), two metrics on one event."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from rh_exudyn.errors import SpecError
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.files.study import load_study
from rh_exudyn.metrics import ride
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.sim import simulation
from rh_exudyn.study import evaluate as ev

MINI = Path(__file__).resolve().parent / "data" / "mini"
EVENTS = ("belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch")


def _waves_claiming(tmp_path: Path, metric: str) -> Path:
    folder = tmp_path / "events"
    folder.mkdir()
    for name in EVENTS:
        shutil.copy(MINI / f"{name}.yaml", folder)
    path = folder / "single_sided_waves.yaml"
    data = yaml.safe_load(path.read_text())
    data["ride_metric"] = metric
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return folder


@pytest.mark.parametrize("metric", ["absorption", "harshness"])
def test_evaluate_refuses_an_also_event_that_claims_a_ride_metric(tmp_path, monkeypatch, metric):
    folder = _waves_claiming(tmp_path, metric)
    grading = ride.load_grading()
    events = ev.load_events(folder, grading)

    def no_run(*a, **k):
        raise AssertionError("simulated before the events were checked")

    monkeypatch.setattr(simulation, "run", no_run)
    with pytest.raises(SpecError) as info:
        ev.evaluate(load_vehicle("compact_hatchback"), events, grading, load_targets(None), ["kerb_2front"])
    assert info.value.file == str(folder / "single_sided_waves.yaml") and info.value.key == "ride_metric"
    assert "inside ['absorption']" in info.value.detail and "expected no ride_metric" in info.value.detail


def test_evaluate_refuses_two_events_for_one_metric(tmp_path, monkeypatch):
    folder = tmp_path / "events"
    folder.mkdir()
    for name in EVENTS:
        shutil.copy(MINI / f"{name}.yaml", folder)
    grading = ride.load_grading("ride_grading_vertical")
    events = ev.load_events(folder, grading) + [load_scenario(folder / "cats_eyes.yaml")]
    monkeypatch.setattr(simulation, "run", lambda *a, **k: pytest.fail("simulated before the check"))
    with pytest.raises(SpecError, match=r"a second event for the ride metric 'absorption'"):
        ev.evaluate(load_vehicle("compact_hatchback"), events, grading, load_targets(None), ["kerb_2front"])


def test_a_study_names_the_ride_metric_of_an_also_event(tmp_path):
    """Before: 'also grades the events ['single_sided_waves'] ... expected them among the
    study's events' for a study that lists them."""
    folder = _waves_claiming(tmp_path, "absorption")
    study = yaml.safe_load((MINI / "study.yaml").read_text())
    for events in ([f"{e}.yaml" for e in EVENTS], ["belgian_blocks.yaml", "single_sided_waves.yaml",
                                                    "potholes.yaml", "cross_ditch.yaml"]):
        study["events"] = events
        path = folder / "study.yaml"
        path.write_text(yaml.safe_dump(study, sort_keys=False))
        with pytest.raises(SpecError) as info:
            load_study(path)
        assert info.value.file == str(folder / "single_sided_waves.yaml") and info.value.key == "ride_metric"


def test_a_grading_refuses_two_metrics_on_one_event(tmp_path):
    data = yaml.safe_load((Path(ride.__file__).parents[1] / "data" / "scenarios" / "ride_grading.yaml").read_text())
    data["metrics"]["harshness"]["event"] = "cats_eyes"
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SpecError, match=r"metrics\.absorption\.event: the event 'cats_eyes' is already the own "
                                        r"event of the ride metric 'harshness'"):
        ride.load_grading(path)


def test_evaluate_scenarios_folder_without_an_also_event_says_why_it_is_needed(tmp_path):
    for name in ("belgian_blocks", "cats_eyes", "potholes", "cross_ditch"):
        shutil.copy(MINI / f"{name}.yaml", tmp_path)
    with pytest.raises(SpecError) as info:
        ev.load_events(tmp_path, ride.load_grading())
    assert info.value.file == str(tmp_path / "single_sided_waves.yaml")
    assert "grades the event 'single_sided_waves' in ['absorption']" in info.value.detail
    assert len(ev.load_events(tmp_path, ride.load_grading("ride_grading_vertical"))) == 4


def test_a_positive_weight_on_a_magnitude_is_a_warning_naming_the_file_and_key(tmp_path):
    from rh_exudyn.errors import InputWarning

    data = yaml.safe_load((Path(ride.__file__).parents[1] / "data" / "scenarios" / "ride_grading.yaml").read_text())
    data["metrics"]["absorption"]["weights"]["seat_peak"] = 0.2  # more peak acceleration would read as better
    data["metrics"]["ride_balance"]["weights"]["front_rear_phase_deg"] = 0.01  # a signed feature: either sign
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.warns(InputWarning) as caught:
        grading = ride.load_grading(path)
    assert grading.metrics["absorption"].weights["seat_peak"] == 0.2  # used as written
    texts = [str(w.message) for w in caught]
    assert len(texts) == 1, texts
    assert texts[0].startswith(f"{path}: metrics.absorption.weights.seat_peak: weight +0.2 raises the grade")
    assert "expected a weight <= 0" in texts[0]


def test_the_bundled_grading_reads_without_a_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ride.load_grading(None)


def test_the_command_line_prints_an_input_warning_once_in_its_own_format(capsys):
    import warnings

    from rh_exudyn.cli import _input_warnings_printed
    from rh_exudyn.errors import InputWarning

    with _input_warnings_printed("evaluate"):
        for _ in range(2):
            warnings.warn(InputWarning("weight +1 raises the grade", "g.yaml", "metrics.x.weights.seat_aw"))
    err = capsys.readouterr().err
    assert err == "rh-exudyn evaluate: warning: g.yaml: metrics.x.weights.seat_aw: weight +1 raises the grade\n"
