"""Tests of rh_exudyn.metrics.scoring: normalisation shapes, balance factor, aggregations,
eqs. (11)-(13) and the targets file.

References: the shapes' breakpoints by definition (figures 8-10), hand arithmetic, and
the paper's Table 1 correlation levels for eq. (11).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rh_exudyn.metrics import scoring as sc
from rh_exudyn.errors import SpecError
from rh_exudyn.metrics.handling import handling_metrics
from rh_exudyn.files.io import load_vehicle

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ROOT / "vehicles" / "targets.yaml"
BUNDLED = ROOT / "vehicles" / "compact_hatchback.yaml"


# ------------------------------------------------------------------------ shapes
def test_nominal_breakpoints():
    f = lambda v, tol=1.0: sc.score(v, "nominal", 2.5, tolerance=tol)  # noqa: E731
    # exact by construction (linear pieces), so equality to 1e-12
    assert f(2.5) == 10.0
    assert f(1.5) == pytest.approx(0.0, abs=1e-12) and f(3.5) == pytest.approx(0.0, abs=1e-12)
    assert f(2.0) == pytest.approx(5.0, abs=1e-12) and f(3.0) == pytest.approx(5.0, abs=1e-12)
    assert f(0.0) == 0.0 and f(9.0) == 0.0
    g = lambda v: sc.score(v, "nominal", 2.5, tolerance=(1.5, 2.0))  # noqa: E731
    assert g(1.0) == pytest.approx(0.0, abs=1e-12) and g(4.5) == pytest.approx(0.0, abs=1e-12)
    assert g(1.75) == pytest.approx(5.0, abs=1e-12) and g(3.5) == pytest.approx(5.0, abs=1e-12)


def test_higher_and_lower_breakpoints():
    h = lambda v: sc.score(v, "higher", 1.2, floor=0.5)  # noqa: E731
    assert h(0.5) == 0.0 and h(0.2) == 0.0
    assert h(1.2) == pytest.approx(10.0, abs=1e-12) and h(3.0) == 10.0
    assert h(0.85) == pytest.approx(5.0, abs=1e-12)
    lo = lambda v: sc.score(v, "lower", 5.0, ceiling=7.0)  # noqa: E731
    assert lo(5.0) == 10.0 and lo(2.0) == 10.0
    assert lo(7.0) == pytest.approx(0.0, abs=1e-12) and lo(9.0) == 0.0
    assert lo(6.0) == pytest.approx(5.0, abs=1e-12)


def test_nan_scores_zero():
    assert sc.score(math.nan, "higher", 1.2, floor=0.5) == 0.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(shape="higher", floor=1.5), "floor .* must be below"),
    (dict(shape="lower", ceiling=1.0), "ceiling .* must be above"),
    (dict(shape="nominal", tolerance=0.0), "tolerances > 0"),
    (dict(shape="nominal", floor=0.5), "takes a 'tolerance'"),
    (dict(shape="middle", tolerance=1.0), "expected a shape"),
])
def test_score_bad_arguments(kwargs, match):
    shape = kwargs.pop("shape")
    with pytest.raises(SpecError, match=match):
        sc.score(1.0, shape, 1.2, **kwargs)


# ------------------------------------------------------------------ balance factor
def test_balance_factor_values():
    assert sc.balance_factor(10.0) == pytest.approx(1.0, rel=1e-15)
    assert sc.balance_factor(0.0) == pytest.approx(6.0, rel=1e-15)  # (10 + 2) / 2
    assert sc.balance_factor(0.0, c=5.0) == pytest.approx(3.0, rel=1e-15)
    h = sc.balance_factor(np.linspace(0, 10, 11))
    assert np.all(np.diff(h) < 0)  # falls as the score rises
    with pytest.raises(SpecError, match="balance constant c > 0"):
        sc.balance_factor(5.0, c=0.0)
    with pytest.raises(SpecError, match=r"scores in \[0, 10\]"):
        sc.balance_factor(11.0)


def test_low_score_pulls_down_more_than_a_high_one_lifts():
    base = {k: 5.0 for k in "abcde"}
    f0 = sc.f_handling(base)
    assert f0 == pytest.approx(5.0, rel=1e-15)
    drop = f0 - sc.f_handling({**base, "a": 0.0})
    lift = sc.f_handling({**base, "a": 10.0}) - f0
    assert drop > lift > 0
    # without the balance factor the plain mean moves by 1 both ways (hand arithmetic)
    assert f0 - sc.f_handling({**base, "a": 0.0}, balance_constant=None) == pytest.approx(1.0, rel=1e-12)
    assert sc.f_handling({**base, "a": 10.0}, balance_constant=None) - f0 == pytest.approx(1.0, rel=1e-12)
    # hand arithmetic for {10, 0}: weights 1 and 6 -> 10 / 7
    assert sc.f_handling({"x": 10.0, "y": 0.0}) == pytest.approx(10.0 / 7.0, rel=1e-12)


def test_weights_and_derringer_suich():
    s = {"a": 8.0, "b": 4.0}
    p = {"a": 3.0, "b": 1.0}
    assert sc.f_handling(s, p, balance_constant=None) == pytest.approx(7.0, rel=1e-12)
    # weighted geometric mean 10 (0.8^3 0.4)^(1/4) (hand arithmetic)
    expected = 10.0 * (0.8**3 * 0.4) ** 0.25
    assert sc.f_handling(s, p, balance_constant=None, aggregation="derringer_suich") == pytest.approx(expected, rel=1e-12)
    assert sc.f_handling({"a": 8.0, "b": 0.0}, aggregation="derringer_suich") == 0.0
    # a zero weight removes a metric
    assert sc.f_handling({"a": 8.0, "b": 0.0}, {"a": 1.0, "b": 0.0}) == pytest.approx(8.0, rel=1e-12)
    with pytest.raises(SpecError, match="same metrics"):
        sc.f_handling(s, {"a": 1.0})
    with pytest.raises(SpecError, match="aggregation"):
        sc.f_handling(s, aggregation="median")


def test_f_ride_and_f_optimisation():
    grades = {"harshness": 6.0, "absorption": 6.0, "jounce_bumper": 6.0, "ride_balance": 6.0}
    assert sc.f_ride(grades) == pytest.approx(6.0, rel=1e-15)
    assert sc.f_optimisation(6.0, 8.0) == pytest.approx(7.0, rel=1e-15)
    assert sc.f_optimisation(6.0, 8.0, p_ride=1.0, p_handling=3.0) == pytest.approx(7.5, rel=1e-15)
    with pytest.raises(SpecError, match="not both zero"):
        sc.f_optimisation(6.0, 8.0, 0.0, 0.0)


# Table 1 of the paper: (reference, model, printed correlation in %)
TABLE1 = [(4.93, 4.56, 92.5), (3.85, 3.92, 98.2), (1.55, 1.50, 96.8), (1.35, 1.53, 88.2),
          (2.09, 2.04, 97.6), (2.24, 2.24, 100.0)]


@pytest.mark.parametrize("ref, model, printed", TABLE1)
def test_correlation_level_reproduces_table1(ref, model, printed):
    # the paper prints one decimal of a percentage: tolerance 0.05 percentage points
    assert 100 * sc.correlation_level(ref, model) == pytest.approx(printed, abs=0.05)


def test_correlation_level_edge_cases():
    assert sc.correlation_level(0.0, 0.0) == 1.0
    assert sc.correlation_level(1.0, -1.0) == 0.0
    assert sc.correlation_level(-2.0, -1.0) == pytest.approx(0.5, rel=1e-15)


# ------------------------------------------------------------------- targets file
def test_bundled_targets_file():
    t = sc.load_targets(TARGETS)
    # the paper's five, the steering sensitivity in its constant-speed form (no pole at K = 0)
    assert set(t.handling) == (set(sc.HANDLING_METRICS) - {"steering_sensitivity_g_per_100deg"}
                               | {"steering_sensitivity_constant_speed_g_per_100deg"})
    assert t.handling["roll_gradient_deg_per_g"].shape == "lower"
    assert t.handling["roll_gradient_deg_per_g"].target == 5.0
    assert t.handling["understeer_gradient_deg_per_g"].shape == "nominal"
    assert t.handling["understeer_gradient_deg_per_g"].target == 2.5
    # Table 3's understeer target at 100 km/h, L = 2.42 m, r = 16.5: 1/((L/V^2 + K) r) = 1.42
    assert t.handling["steering_sensitivity_constant_speed_g_per_100deg"].target == 1.4
    assert t.applies_to == {"vehicle_class": "b_segment", "mass": (950.0, 1700.0), "wheelbase": (2.3, 2.65)}
    assert t.handling["roll_peak_ratio"].target == 1.5
    assert t.handling["lateral_accel_bandwidth_hz"].shape == "higher"
    assert t.handling["lateral_accel_bandwidth_hz"].target == 1.2
    assert t.balance_constant == 2.0 and t.aggregation == "weighted_mean"
    assert (t.p_ride, t.p_handling) == (1.0, 1.0)


def test_bundled_vehicle_scores_sensibly():
    """Not all 10 and not all 0 at either ballast, and f(handling) strictly inside (0, 10)."""
    t = sc.load_targets(TARGETS)
    v = load_vehicle(BUNDLED)
    for ballast in v.ballasts:
        scores = sc.handling_scores(handling_metrics(v, ballast).metrics(), t)
        values = list(scores.values())
        assert any(s < 10.0 for s in values) and any(s > 0.0 for s in values), (ballast, scores)
        f = t.f_handling(handling_metrics(v, ballast).metrics())
        assert 0.0 < f < 10.0
        assert f < np.mean(values)  # the balance factor pulls towards the weak metrics


GOOD = """\
schema: rh-exudyn/targets
version: 1
name: t
weights: {ride: 1, handling: 1}
handling:
  roll_gradient_deg_per_g: {shape: lower, target: 5.0, ceiling: 7.0}
  understeer_gradient_deg_per_g: {shape: nominal, target: 2.5, tolerance: 2.0}
  steering_sensitivity_g_per_100deg: {shape: nominal, target: 1.5, tolerance_below: 0.75, tolerance_above: 1.5}
  roll_peak_ratio: {shape: lower, target: 1.5, ceiling: 2.5}
  lateral_accel_bandwidth_hz: {shape: higher, target: 1.2, floor: 0.5}
ride_weights: {harshness: 1, absorption: 1, jounce_bumper: 1, ride_balance: 1}
"""


def _write(tmp_path, text):
    path = tmp_path / "targets.yaml"
    path.write_text(text)
    return path


def test_minimal_file_and_defaults(tmp_path):
    t = sc.load_targets(_write(tmp_path, GOOD))
    assert t.balance_constant == 2.0 and t.aggregation == "weighted_mean"
    assert t.handling["understeer_gradient_deg_per_g"].tolerance_below == 2.0
    assert t.handling["roll_peak_ratio"].weight == 1.0
    t2 = sc.load_targets(_write(tmp_path, GOOD + "balance_constant: null\n"))
    assert t2.balance_constant is None


@pytest.mark.parametrize("old, new, match", [
    ("schema: rh-exudyn/targets", "schema: rh-exudyn/vehicle", r"schema: expected 'rh-exudyn/targets'"),
    ("version: 1", "version: 2", r"version: expected 1"),
    ("name: t\n", "name: t\ncolour: red\n", r"colour: unknown key"),
    ("weights: {ride: 1, handling: 1}", "weights: {ride: 1}", r"weights\.handling: missing required key"),
    ("  roll_peak_ratio: {shape: lower, target: 1.5, ceiling: 2.5}\n", "",
     r"handling\.roll_peak_ratio: missing handling metric"),
    ("{shape: lower, target: 5.0, ceiling: 7.0}", "{shape: lower, target: 5.0, ceiling: 4.0}",
     r"handling\.roll_gradient_deg_per_g\.ceiling: .*must be above its target 5"),
    ("{shape: higher, target: 1.2, floor: 0.5}", "{shape: higher, target: 1.2, floor: 1.5}",
     r"handling\.lateral_accel_bandwidth_hz\.floor: .*must be below its target 1\.2"),
    ("{shape: higher, target: 1.2, floor: 0.5}", "{shape: higher, target: 1.2, ceiling: 1.5}",
     r"lateral_accel_bandwidth_hz\.floor: missing required key"),
    ("{shape: lower, target: 1.5, ceiling: 2.5}", "{shape: lower, target: 1.5, ceiling: 2.5, floor: 1.0}",
     r"roll_peak_ratio\.floor: unknown key"),
    ("{shape: lower, target: 5.0, ceiling: 7.0}", "{shape: smaller, target: 5.0, ceiling: 7.0}",
     r"roll_gradient_deg_per_g\.shape: expected one of \['nominal', 'higher', 'lower'\]"),
    ("{shape: nominal, target: 2.5, tolerance: 2.0}",
     "{shape: nominal, target: 2.5, tolerance: 2.0, tolerance_below: 1.0, tolerance_above: 1.0}",
     r"understeer_gradient_deg_per_g\.tolerance: a nominal-the-better metric needs either"),
    ("{shape: nominal, target: 2.5, tolerance: 2.0}", "{shape: nominal, target: 2.5, tolerance: -1}",
     r"understeer_gradient_deg_per_g\.tolerance: expected a value > 0"),
    ("{shape: nominal, target: 2.5, tolerance: 2.0}", "{shape: nominal, target: '2.5 deg/g', tolerance: 2}",
     r"understeer_gradient_deg_per_g\.target: expected a plain number in deg/g"),
    ("{shape: lower, target: 5.0, ceiling: 7.0}", "{shape: lower, target: 5.0, ceiling: 7.0, weight: -1}",
     r"roll_gradient_deg_per_g\.weight: expected a value >= 0"),
    ("name: t\n", "name: t\naggregation: median\n", r"aggregation: expected one of"),
    ("name: t\n", "name: t\nbalance_constant: 0\n", r"balance_constant: expected a value > 0"),
    ("ride_weights: {harshness: 1, absorption: 1, jounce_bumper: 1, ride_balance: 1}",
     "ride_weights: {harshness: 0, absorption: 0, jounce_bumper: 0, ride_balance: 0}",
     r"ride_weights: expected at least one"),
    # f(ride) aggregates all four grades: a weight for an unknown grade, or a missing one, would fail every run
    ("ride_weights: {harshness: 1, absorption: 1,", "ride_weights: {harshnes: 1, absorption: 1,",
     r"ride_weights\.harshnes: unknown ride grade; expected one of \['harshness'"),
    ("ride_weights: {harshness: 1, absorption: 1,", "ride_weights: {absorption: 1,",
     r"ride_weights\.harshness: missing ride grade weight"),
])
def test_bad_targets_files(tmp_path, old, new, match):
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(SpecError, match=match) as info:
        sc.load_targets(path)
    assert info.value.file == str(path)  # every message names the file


def test_missing_targets_file(tmp_path):
    with pytest.raises(SpecError, match="file not found"):
        sc.load_targets(tmp_path / "nope.yaml")


def test_targets_and_metrics_pickle():
    """Process-pool batches ship targets and results between processes."""
    import pickle

    t = sc.load_targets(TARGETS)
    m = handling_metrics(load_vehicle(BUNDLED), "gvm")
    t2, m2 = pickle.loads(pickle.dumps(t)), pickle.loads(pickle.dumps(m))
    assert t2.f_handling(m2.metrics()) == t.f_handling(m.metrics())
