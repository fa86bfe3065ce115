"""What each factor does, per physical metric: the low -> high changes of the simulated runs,
the factors whose effects cancel in an aggregate, and the report text around them (planted
results tables, no simulation)."""

from __future__ import annotations

import csv
import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest

from rh_exudyn.report.analyses import sensitivity_section
from rh_exudyn.study import analyses
from rh_exudyn.study.sensitivity import cancelled_in_aggregate, extra_responses, low_high_effects

NAMES = ["a", "b", "c", "ballast"]
LEVELS = ("kerb_2front", "gvm")


def planted(a, b, c, n):
    """A metric: a raises it by 2 per coded unit, b by 1.5 at kerb and lowers it by 1.5 at gvm
    (it cancels in the mean over ballast), c by 0.3; centre runs and the noise shift it too."""
    return 1.0 + 2.0 * a - 1.5 * b * n + 0.3 * c + 0.5 * n + 0.7 * a * a


def design():
    X = np.array(list(itertools.product((-1.0, 1.0), (-1.0, 1.0), (-1.0, 1.0), (-1.0, 1.0))))
    centre = np.array([[0.0, 0.0, 0.0, -1.0], [0.0, 0.0, 0.0, 1.0]])  # centre runs: not at +-1, left out
    return np.vstack([X, centre])


def test_low_high_changes_per_noise_level_from_the_runs():
    X = design()
    y = planted(*X.T)
    eff = low_high_effects(X, y, NAMES, "ballast", level_names=LEVELS)
    # closed form: the change low -> high is twice the linear coefficient (+- b n at each ballast);
    # the a^2 term and the centre runs do not enter a +1 minus -1 difference
    assert eff["a"]["per_noise"] == pytest.approx({"kerb_2front": 4.0, "gvm": 4.0}, abs=1e-12)
    assert eff["b"]["per_noise"] == pytest.approx({"kerb_2front": 3.0, "gvm": -3.0}, abs=1e-12)
    assert eff["b"]["mean"] == pytest.approx(0.0, abs=1e-12)
    assert eff["c"]["mean"] == pytest.approx(0.6, abs=1e-12)
    assert eff["a"]["n_low"] == {"kerb_2front": 4, "gvm": 4}
    assert "ballast" not in eff
    # a NaN run is left out, not propagated
    y2 = y.copy()
    y2[0] = np.nan
    assert np.isfinite(low_high_effects(X, y2, NAMES, "ballast", level_names=LEVELS)["a"]["mean"])


def test_a_factor_that_cancels_in_the_aggregate_is_named():
    X = design()
    eff = {"harshness_seat_aw": low_high_effects(X, planted(*X.T), NAMES, "ballast", level_names=LEVELS),
           "grade_harshness": low_high_effects(X, -planted(*X.T), NAMES, "ballast", level_names=LEVELS)}
    sens = {"f_optimisation": {"a": {"ST": 0.9}, "b": {"ST": 0.01}, "c": {"ST": 0.02}}}
    # b: |3| >= 0.25 * 4 at each ballast; c: 0.6 < 1 is small anyway; a: large ST; grades are not physical
    assert cancelled_in_aggregate(sens, eff) == {"b": ["harshness_seat_aw"]}


def test_extra_responses_pick_grades_scores_handling_and_physical_metrics():
    cols = ["run_id", "coded_a", "f_optimisation", "f_ride", "f_handling", "grade_harshness", "score_roll_gradient",
            "roll_gradient", "null_gain_frequency_hz", "harshness_seat_aw", "harshness_seat_peak",
            "potholes_bumper_force_peak_front", "potholes_bumper_force_peak_rear", "status", "wall_time"]
    assert extra_responses(cols, ["roll_gradient"]) == [
        "grade_harshness", "score_roll_gradient", "roll_gradient", "harshness_seat_aw",
        "potholes_bumper_force_peak_front", "potholes_bumper_force_peak_rear"]


def _study(tmp_path):
    factors = tuple(SimpleNamespace(name=n, label=lab) for n, lab in
                    (("a", "front spring rate"), ("b", "front damping"), ("c", "rear bar")))
    return SimpleNamespace(factors=factors, noise_name="ballast", noise_levels=LEVELS, seed=0, alpha=0.05,
                           response="f_optimisation",
                           grading_path=str(tmp_path / "none.yaml"))


def _results(tmp_path, X, responses):
    path = tmp_path / "results.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run_id"] + [f"coded_{n}" for n in NAMES] + list(responses) + ["status"])
        for i, row in enumerate(X):
            w.writerow([i + 1] + list(row) + [responses[r][i] for r in responses] + ["ok"])
    return path


def test_sensitivity_of_every_metric_and_the_report_text(tmp_path):
    rng = np.random.default_rng(2)
    X = np.vstack([design()] * 2)
    y = planted(*X.T)
    resp = {"f_optimisation": 5 + 0.8 * X[:, 0] + 0.01 * rng.normal(size=len(X)),
            "f_ride": 5 + 0.5 * X[:, 0] + 0.01 * rng.normal(size=len(X)),
            "f_handling": 5 + 0.3 * X[:, 2] + 0.01 * rng.normal(size=len(X)),
            "harshness_seat_aw": y + 0.01 * rng.normal(size=len(X)),
            "harshness_bumper_force_peak_front": np.zeros(len(X))}
    path = _results(tmp_path, X, resp)
    study = _study(tmp_path)
    surfs = analyses.surfaces(study, path)
    sens = analyses.sensitivity(study, surfs, n=256, results_csv=path)
    assert list(sens) == ["f_optimisation", "f_ride", "f_handling", "harshness_seat_aw",
                          "harshness_bumper_force_peak_front"]
    assert "effect" not in sens["f_optimisation"]["a"]  # the three aggregates keep their form
    aw = sens["harshness_seat_aw"]
    # the runs' change low -> high (closed form above, within the 0.01 scatter) beside the indices
    assert aw["b"]["per_noise"]["kerb_2front"]["effect"] == pytest.approx(3.0, abs=0.03)
    assert aw["b"]["per_noise"]["gvm"]["effect"] == pytest.approx(-3.0, abs=0.03)
    assert aw["b"]["effect"] == pytest.approx(0.0, abs=0.03)
    # Sobol on the metric's own surface: at kerb y = 2a + 1.5b + 0.3c + 0.7a^2 (+ const); b is a real share there
    assert aw["b"]["per_noise"]["kerb_2front"]["ST"] > 0.2
    assert aw["a"]["ST"] > aw["c"]["ST"]
    flat = sens["harshness_bumper_force_peak_front"]  # no variance: zero shares, zero change
    assert flat["a"]["ST"] == 0.0 and flat["a"]["effect"] == 0.0
    text = "\n".join(sensitivity_section(study, sens))
    # b has ST ~ 0 on f_optimisation (it does not enter it) but moves the seat a_w: named, not "no effect"
    assert sens["f_optimisation"]["b"]["ST"] < 0.05
    assert "**b (front damping) has ST" in text and "is not without effect" in text
    assert "a (front spring rate)" not in text.split("is not without effect")[0].split("**")[-2]
    assert "not that the factor does nothing" in text
    # the effects table: signed changes per ballast, in m/s^2
    row = next(ln for ln in text.splitlines() if ln.startswith("| seat a_w, harshness") and "| gvm |" in ln)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "m/s^2"
    assert float(cells[3]) == pytest.approx(4.0, abs=0.03) and cells[3].startswith("+")
    assert float(cells[4]) == pytest.approx(-3.0, abs=0.03) and cells[4].startswith("-")
    assert math.isclose(float(cells[5]), 0.6, abs_tol=0.03)
