"""One definition of a gain in percent (``rh_exudyn.study.optimise.gain_percent``): 100 x gain /
|baseline value of the same criterion|; every stage of the study that writes a ``gain_percent`` or
a ``change_percent`` uses it (before, the refinement and the confirmation divided by the signed
baseline, so a gain on a negative baseline came out as a negative percentage)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from rh_exudyn.files.spec import Factor
from rh_exudyn.study import analyses, recommend
from rh_exudyn.study.optimise import gain_percent, predict


@pytest.mark.parametrize("gain, baseline, expected", [
    (1.0, 4.0, 25.0),        # 100 x 1 / 4
    (-1.0, 4.0, -25.0),      # a loss stays negative
    (1.0, -4.0, 25.0),       # the magnitude of the baseline: a gain on a negative baseline is positive
    (-2.0, -0.5, -400.0),
    (1.2135, 5.8142, 100.0 * 1.2135 / 5.8142),
])
def test_the_percentage_is_the_gain_over_the_baselines_magnitude(gain, baseline, expected):
    assert gain_percent(gain, baseline) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("gain, baseline", [(1.0, 0.0), (0.0, 0.0), (math.nan, 2.0), (1.0, math.nan),
                                            (math.inf, 2.0), (1.0, -math.inf)])
def test_the_percentage_of_a_zero_or_undefined_baseline_is_none(gain, baseline):
    assert gain_percent(gain, baseline) is None


LEVELS = ("kerb", "gvm")


def _candidate(stage, values, coded):
    return recommend.Candidate(stage=stage, coded=coded, responses={lv: {"f": v} for lv, v in zip(LEVELS, values)})


def test_the_recommendation_and_its_tables_use_the_definition():
    factor = Factor(name="x1", parameter="front.spring.rate", low=18e3, high=22e3, unit="N/mm", display_scale=1e3)
    base = _candidate("baseline", [-2.0, -4.0], {"x1": 0.0})        # criterion (mean) -3
    best = _candidate("surface optimum", [-1.0, -2.0], {"x1": 1.0})  # -1.5: a gain of +1.5
    spec = recommend.MetricSpec("f", "f", "-", "higher", "higher is better", "objective")
    out = recommend.build(factors=[factor], levels=LEVELS, response="f", criterion="mean", k=1.0, baseline=base,
                          candidates=[best], specs=[spec])
    assert out["objective"]["gain"] == pytest.approx(1.5)
    assert out["objective"]["gain_percent"] == pytest.approx(50.0)  # 100 x 1.5 / |-3|
    cell = out["metrics"][0]["per_noise"]["gvm"]
    assert cell["change_percent"] == pytest.approx(50.0)  # -4 -> -2: 100 x 2 / |-4|
    assert out["settings"][0]["change_percent"] == pytest.approx(10.0)  # 20 -> 22 N/mm


def test_the_refinement_gain_is_in_percent_of_the_baselines_magnitude(tmp_path):
    """A baseline criterion of -3 and a refined optimum at -1.5: +50 % (the signed baseline gave -50 %)."""
    from test_rsm_levels import surface

    factor = Factor(name="A", parameter="front.spring.rate", low=18e3, high=22e3)
    study = SimpleNamespace(factors=(factor,), noise_levels=LEVELS, noise_name="N", criterion="mean", k=1.0,
                            alpha=0.05, seed=0)
    planted = surface({"Intercept": -2.0, "A": 0.5}, ["A", "N"])
    optimum = predict(planted, {"A": 1.0}, "N")
    stage = analyses.refinement(SimpleNamespace(study=study), planted, optimum, {"kerb": -1.0, "gvm": -2.0},
                                {"kerb": -2.0, "gvm": -4.0}, tmp_path, baseline_predicted=-3.0, max_rounds=0)
    assert stage.record["gain"] == pytest.approx(1.5)
    assert stage.record["gain_percent"] == pytest.approx(50.0)
