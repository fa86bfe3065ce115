"""The recommendation's pure logic (rh_exudyn.study.recommend) on planted data, no simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rh_exudyn.files.spec import Factor
from rh_exudyn.metrics.scoring import MetricTarget, Targets
from rh_exudyn.metrics.ride import Grading, MetricGrading
from rh_exudyn.study import recommend as rec
from rh_exudyn.study.rsm import fit_surface

LEVELS = ("kerb", "gvm")


def cand(stage, kerb, gvm, coded=None, predicted=None, **extra):
    """A candidate whose f_optimisation is ``kerb`` / ``gvm`` (plus other planted columns)."""
    resp = {"kerb": {"f_optimisation": kerb}, "gvm": {"f_optimisation": gvm}}
    for col, (a, b) in extra.items():
        resp["kerb"][col], resp["gvm"][col] = a, b
    return rec.Candidate(stage=stage, coded=coded or {"x1": 0.0}, responses=resp, predicted=predicted)


# ------------------------------------------------------------------------------ choosing


def test_the_best_simulated_candidate_wins_not_the_best_predicted():
    base = cand("baseline", 7.0, 6.0)
    # the surface optimum predicts the most (9.0) but simulates less than the refined point
    cands = [cand("surface optimum", 7.5, 6.5, {"x1": 1.0}, predicted=9.0),
             cand("refined", 7.7, 6.7, {"x1": 0.5}, predicted=7.0)]
    ch = rec.choose(base, cands, "f_optimisation", LEVELS, "mean")
    assert ch.chosen.stage == "refined" and not ch.keep_car
    # planted means: refined (7.7 + 6.7) / 2 = 7.2, surface optimum 7.0, car 6.5
    assert "simulated 7.200" in ch.why and "7.000 for the surface optimum" in ch.why and "6.500 for the car" in ch.why
    assert ch.why_not[0] == "simulated 7.000 against 7.200 for the refined optimum" and ch.why_not[1] is None


@pytest.mark.parametrize("robust, k, winner", [
    # A: kerb 9, gvm 5 -> mean 7, worst 5, mean - 1 std = 7 - 2 = 5, mean - 0.2 std = 6.6
    # B: kerb 7, gvm 6.5 -> mean 6.75, worst 6.5, mean - 1 std = 6.75 - 0.25 = 6.5, mean - 0.2 std = 6.7
    ("mean", 1.0, "A"), ("worst", 1.0, "B"), ("mean-kstd", 1.0, "B"), ("mean-kstd", 0.2, "B")])
def test_each_robust_criterion_is_applied_to_the_simulated_values(robust, k, winner):
    base = cand("baseline", 6.0, 4.0)
    cands = [cand("A", 9.0, 5.0, {"x1": 1.0}), cand("B", 7.0, 6.5, {"x1": -1.0})]
    ch = rec.choose(base, cands, "f_optimisation", LEVELS, robust, k)
    assert ch.chosen.stage == winner


def test_mean_kstd_with_small_k_prefers_the_high_mean():
    # A: mean 7, std 2 -> 7 - 0.1*2 = 6.8; B: 6.75 - 0.1*0.25 = 6.725 (hand arithmetic)
    base = cand("baseline", 6.0, 4.0)
    cands = [cand("A", 9.0, 5.0, {"x1": 1.0}), cand("B", 7.0, 6.5, {"x1": -1.0})]
    assert rec.choose(base, cands, "f_optimisation", LEVELS, "mean-kstd", 0.1).chosen.stage == "A"


def test_keep_the_car_when_no_candidate_beats_it():
    base = cand("baseline", 7.0, 6.0)  # mean 6.5
    cands = [cand("surface optimum", 7.2, 5.6, {"x1": 1.0}, predicted=7.5),  # mean 6.4
             cand("refined", 6.9, 6.1, {"x1": 0.4})]  # mean 6.5: equal is not better
    ch = rec.choose(base, cands, "f_optimisation", LEVELS, "mean")
    assert ch.keep_car and ch.chosen is base
    assert ch.why.startswith("keep the car") and "6.500" in ch.why
    assert ch.why_not[0] == "simulated 6.400, not better than the car's 6.500"


def test_a_candidate_whose_run_failed_is_not_eligible():
    base = cand("baseline", 6.0, 5.0)
    cands = [cand("surface optimum", 9.0, math.nan, {"x1": 1.0}), cand("refined", 6.5, 5.5, {"x1": 0.2})]
    ch = rec.choose(base, cands, "f_optimisation", LEVELS, "mean")
    assert ch.chosen.stage == "refined" and ch.why_not[0] == "its simulation failed at gvm"


def test_build_keeps_the_car_in_plain_words():
    base = cand("baseline", 7.0, 6.0)
    out = rec.build(factors=[_factor("x1")], levels=LEVELS, response="f_optimisation", criterion="mean", k=1.0,
                    baseline=base, candidates=[cand("surface optimum", 6.0, 5.0, {"x1": 1.0})], specs=[])
    assert out["stage"] == "baseline" and out["objective"]["gain"] == 0.0
    assert out["objective"]["sentence"].startswith("keep the car")
    assert out["candidates"][0]["chosen"] is False and out["gives_up"] == []


# ----------------------------------------------------------------------- better / worse


def _factor(name, low=0.0, high=10.0, unit="N/mm", scale=1.0):
    return Factor(name=name, parameter="front.spring.rate", low=low, high=high, unit=unit, display_scale=scale,
                  label=f"factor {name}")


def _targets():
    return Targets(name="t", handling={
        "roll_gradient_deg_per_g": MetricTarget("roll_gradient_deg_per_g", "lower", 5.0, ceiling=7.0),
        "understeer_gradient_deg_per_g": MetricTarget("understeer_gradient_deg_per_g", "nominal", 2.5,
                                                      tolerance_below=1.5, tolerance_above=2.0)},
        ride_weights={"harshness": 1.0, "absorption": 1.0})


def _grading(sign=-1.0):
    return Grading(metrics={
        "harshness": MetricGrading(name="harshness", event="belgian_blocks", offset=10.0,
                                   weights={"seat_aw": sign * 3.5}),
        "absorption": MetricGrading(name="absorption", event="cats_eyes", offset=10.0,
                                    weights={"seat_aw": -2.0, "seat_peak": -0.2})})


def test_directions_come_from_the_grading_the_targets_and_the_scale():
    specs = {s.name: s for s in rec.metric_specs(_targets(), _grading(), ("harshness", "absorption"),
                                                 ("seat_aw", "seat_peak", "liftoff_time_front"))}
    assert specs["harshness_seat_aw"].better == "lower"  # weight -3.5 in the harshness grade
    assert specs["harshness_seat_peak"].better == "lower"  # not in harshness; negative in absorption
    assert specs["absorption_liftoff_time_front"].better == "lower"  # graded nowhere: lift-off is worse
    assert specs["grade_harshness"].better == "higher" and specs["f_optimisation"].better == "higher"
    assert specs["roll_gradient_deg_per_g"].better == "lower"  # shape lower
    assert specs["understeer_gradient_deg_per_g"].better is None  # nominal: by its score
    # a positive weight in the grading file turns the direction (read, not assumed)
    flipped = {s.name: s for s in rec.metric_specs(_targets(), _grading(+1.0), ("harshness",), ("seat_aw",))}
    assert flipped["harshness_seat_aw"].better == "higher"


def test_verdicts_follow_the_direction_each_metric_is_scored_in():
    specs = rec.metric_specs(_targets(), _grading(), ("harshness",), ("seat_aw",))
    base = {"kerb": {"harshness_seat_aw": 0.50, "grade_harshness": 8.0, "understeer_gradient_deg_per_g": 3.5,
                     "roll_gradient_deg_per_g": 4.0, "f_optimisation": 7.0},
            "gvm": {"harshness_seat_aw": 0.60, "grade_harshness": 7.0, "understeer_gradient_deg_per_g": 2.0,
                    "roll_gradient_deg_per_g": 6.0, "f_optimisation": 6.0}}
    new = {"kerb": {"harshness_seat_aw": 0.55, "grade_harshness": 7.5, "understeer_gradient_deg_per_g": 3.0,
                    "roll_gradient_deg_per_g": 4.5, "f_optimisation": 7.2},
           "gvm": {"harshness_seat_aw": 0.50, "grade_harshness": 7.0, "understeer_gradient_deg_per_g": 1.5,
                   "roll_gradient_deg_per_g": 6.5, "f_optimisation": 6.1}}
    rows = {r["name"]: r for r in rec.metric_table(specs, base, new, LEVELS)}
    v = {n: {lv: rows[n]["per_noise"][lv]["verdict"] for lv in LEVELS} for n in rows}
    assert v["harshness_seat_aw"] == {"kerb": "worse", "gvm": "better"}  # lower is better
    assert v["grade_harshness"] == {"kerb": "worse", "gvm": "same"}
    # nominal 2.5: 3.5 -> 3.0 moves toward the target (better); 2.0 -> 1.5 moves away (worse)
    assert v["understeer_gradient_deg_per_g"] == {"kerb": "better", "gvm": "worse"}
    # shape lower with target 5: 4.0 -> 4.5 both score 10 (no change); 6.0 -> 6.5 loses score
    assert v["roll_gradient_deg_per_g"] == {"kerb": "same", "gvm": "worse"}
    assert v["f_optimisation"] == {"kerb": "better", "gvm": "better"}
    # 0.50 -> 0.55 m/s^2 = +10 %
    assert rows["harshness_seat_aw"]["per_noise"]["kerb"]["change_percent"] == pytest.approx(10.0, rel=1e-9)
    gives = rec.gives_up(list(rows.values()), specs)
    # ranking: understeer -25 % (2.0 -> 1.5), seat a_w +10 %, roll gradient +8.3 % (6.0 -> 6.5), then the
    # grade -0.5 (5 % of the 10-point scale)
    assert gives[0].startswith("gvm understeer gradient -25.0 %")
    assert gives[1].startswith("kerb harshness seat a_w +10.0 %")
    assert gives[2].startswith("gvm roll gradient +8.3 %")
    assert gives[3] == "kerb harshness grade -0.50"


# ------------------------------------------------------------------------- the surface


def _planted_surface():
    """y = 1 + 0.5 x1 - 0.3 x2 + 0.1 x1 b + 0.2 x2 b - 0.4 b on a 2^3 full factorial (exact, plus a
    tiny deterministic wiggle so the residual error is finite)."""
    pts = np.array([[a, c, b] for a in (-1, 1) for c in (-1, 1) for b in (-1, 1)] + [[0, 0, -1], [0, 0, 1]],
                   dtype=float)
    x1, x2, b = pts.T
    y = 1 + 0.5 * x1 - 0.3 * x2 + 0.1 * x1 * b + 0.2 * x2 * b - 0.4 * b
    y = y + 1e-3 * np.array([1, -1, -1, 1, -1, 1, 1, -1, 0.5, -0.5])
    return fit_surface((pts, y), "f", ["x1", "x2", "ballast"], alpha=0.2), pts


def test_on_bound_slope_is_the_closed_form_gradient_outward():
    surf, _ = _planted_surface()
    # at x1 = +1 (high), x2 = -1 (low): d mean / d x1 = 0.5 (the b terms average out), d mean / d x2 = -0.3;
    # outward per 10 % of range: +0.5 * 0.2 = +0.1 and -(-0.3) * 0.2 = +0.06
    s = rec.bound_slopes(surf, {"x1": 1.0, "x2": -1.0}, "ballast", (-1.0, 1.0), "mean")
    assert s["x1"]["bound"] == "high" and s["x1"]["per_10_percent_outward"] == pytest.approx(0.1, abs=2e-3)
    assert s["x2"]["bound"] == "low" and s["x2"]["per_10_percent_outward"] == pytest.approx(0.06, abs=2e-3)
    # worst: the worse level at (1, -1) is b = +1 (y = 1 + .5 + .3 + .1 - .2 - .4 = 1.3 against 1.5 at b = -1),
    # where d/dx1 = 0.5 + 0.1 = 0.6, d/dx2 = -0.3 + 0.2 = -0.1 -> outward +0.12 and +0.02
    w = rec.bound_slopes(surf, {"x1": 1.0, "x2": -1.0}, "ballast", (-1.0, 1.0), "worst")
    assert w["x1"]["per_10_percent_outward"] == pytest.approx(0.12, abs=2e-3)
    assert w["x2"]["per_10_percent_outward"] == pytest.approx(0.02, abs=2e-3)
    assert rec.bound_slopes(surf, {"x1": 0.3, "x2": 0.0}, "ballast", (-1.0, 1.0)) == {}
    flag = rec.flag_on_bound(s, [_factor("x1"), _factor("x2")], "f", "refined")
    assert flag["kind"] == "on_bound" and flag["factors"] == ["x1", "x2"]
    assert "x1 (factor x1) at its high bound 10 N/mm" in flag["sentence"] and "+0.100" in flag["sentence"]


def test_gain_interval_brackets_the_predicted_gain_and_widens_with_the_error():
    surf, pts = _planted_surface()
    iv = rec.gain_interval(surf, pts, {"x1": 1.0, "x2": -1.0}, {"x1": 0.0, "x2": 0.0}, "ballast", (-1.0, 1.0))
    # predicted gain of the mean: 0.5 * 1 - 0.3 * (-1) = 0.8 (closed form of the planted surface)
    assert iv["predicted_gain"] == pytest.approx(0.8, abs=2e-3)
    assert iv["low"] < iv["predicted_gain"] < iv["high"]
    # the half width is at least t * s * sqrt(2 / L) (each design's new runs' own scatter): L = 2 -> t s
    from scipy import stats
    assert iv["high"] - iv["predicted_gain"] >= stats.t.ppf(0.975, surf.residual_df) * surf.sigma - 1e-12


# ----------------------------------------------------------------------------- flags


def test_score_saturated_flags_a_column_stuck_at_zero_or_ten():
    flags = rec.flag_score_saturated({"score_a": [0.0, 0.0, 0.0], "grade_b": [10.0] * 3,
                                      "score_c": [0.0, 3.0, 10.0], "score_d": [math.nan, 0.0]}, 3)
    got = {f["metrics"][0]: f for f in flags}
    assert set(got) == {"score_a", "grade_b", "score_d"}
    assert got["score_a"]["figures"]["value"] == 0.0 and got["grade_b"]["figures"]["value"] == 10.0
    assert got["score_d"]["figures"]["runs"] == 1  # the failed run is not counted


def test_failed_runs_are_counted_per_stage():
    stages = {"base design": {"runs": 132, "failed": 0}, "baseline": {"runs": 2, "failed": 0},
              "robustness": {"runs": 18, "failed": 6}, "front": {"runs": 10, "failed": 1}}
    f = rec.flag_failed_runs(stages, {"robustness": "the simulated check used 1 of 4 samples at the baseline"})
    assert f["kind"] == "failed_runs" and f["figures"]["failed"] == 7
    assert set(f["figures"]["per_stage"]) == {"robustness", "front"}
    assert "robustness 6 of 18 (the simulated check used 1 of 4" in f["sentence"] and "front 1 of 10" in f["sentence"]
    assert rec.flag_failed_runs({"base design": {"runs": 4, "failed": 0}}) is None


def test_refinement_unconfirmed_reads_the_stop_reason():
    assert rec.flag_refinement_unconfirmed({"stop": "confirmed", "rounds": [{}]}) is None
    f = rec.flag_refinement_unconfirmed({"stop": "stalled", "rounds": [{}, {}],
                                         "best": {"predicted": 7.9, "confirmed": 7.6}})
    assert f["kind"] == "refinement_unconfirmed" and "the gain stalled" in f["sentence"]
    assert "7.600 against 7.900" in f["sentence"]


def test_tolerance_outside_box_counts_samples():
    f = rec.flag_tolerance_outside({"optimum": {"share": 0.25, "samples": 4000, "simulated_outside": 1,
                                                "simulated": 4, "factors": ["x2"]},
                                    "baseline": {"share": 0.0, "samples": 4000}})
    assert len(f) == 1 and f[0]["figures"]["outside"] == 1000 and "1000 of the 4000" in f[0]["sentence"]


def test_settings_give_the_value_the_car_and_the_change():
    f = _factor("x2", low=18e3, high=22e3, scale=1e3)
    s = rec.settings([f], {"x2": 1.0}, {"x2": 0.0})[0]
    # coded +1 = 22 N/mm against the car's coded 0 = 20 N/mm: +2 N/mm, +10 %
    assert (s["value"], s["baseline"], s["change"], s["at_bound"]) == (22.0, 20.0, 2.0, "high")
    assert s["change_percent"] == pytest.approx(10.0, rel=1e-12)


def test_the_run_count_never_says_none_failed_when_a_stage_failed():
    from rh_exudyn.report.recommendation import run_count

    runs, failed, text = run_count({"base design": {"runs": 164, "failed": 0},
                                    "robustness": {"runs": 18, "failed": 6}})
    assert (runs, failed) == (182, 6)
    assert text == "182 runs in all stages (6 failed: robustness 6 of 18)"
    assert run_count({"base design": {"runs": 4, "failed": 0}})[2] == "4 runs in all stages (none failed)"


def test_keep_the_car_is_the_headline_in_words():
    from rh_exudyn.report.recommendation import headline_line

    base = cand("baseline", 7.0, 6.0)
    out = rec.build(factors=[_factor("x1")], levels=LEVELS, response="f_optimisation", criterion="worst", k=1.0,
                    baseline=base, candidates=[cand("refined", 8.0, 5.5, {"x1": 1.0})], specs=[])
    # worst: the refined point's 5.5 is below the car's 6.0, though its mean is higher
    assert out["stage"] == "baseline"
    assert headline_line(out).startswith("Recommendation: keep the car as given. Keep the car: no candidate beats it")


def test_an_also_event_gets_its_rows_weighed_in_its_metric():
    """The head-toss waves are graded inside absorption: the physical table has their head
    toss, lower is better by its weight there (-1.5), and no grade row of their own."""
    from rh_exudyn.metrics import ride
    from rh_exudyn.metrics.scoring import load_targets
    from rh_exudyn.study.evaluate import COMFORT_RESPONSES, FEATURE_RESPONSES, also_events, response_names

    grading, targets = ride.load_grading(), load_targets()
    assert also_events(grading) == ["single_sided_waves"]
    specs = {s.name: s for s in rec.metric_specs(targets, grading, ride.RIDE_METRICS + ("single_sided_waves",),
                                                 FEATURE_RESPONSES + COMFORT_RESPONSES,
                                                 response_names(targets, grading))}
    head = specs["single_sided_waves_head_ay_aw"]
    assert head.better == "lower" and "weight -1.5 in the absorption grade (single_sided_waves)" in head.basis
    assert "grade_single_sided_waves" not in specs and "absorption_head_ay_aw" in specs


def test_a_value_on_a_box_bound_is_at_its_limit_only_where_the_factor_may_not_go_further():
    """A recommendation past the box: 22 mm on the front bar's box bound with limits to 25 mm
    is not at its limit; a tyre pressure on its box bound without limits is (a hard bound)."""
    from rh_exudyn.files.spec import Factor
    from rh_exudyn.study.recommend import limit_side, settings

    bar = Factor(name="x4", parameter="front.anti_roll.diameter", low=0.018, high=0.022, limit_high=0.025)
    tyre = Factor(name="x5", parameter="front.tyre.pressure", low=26.0, high=34.0)
    rows = {r["factor"]: r for r in settings((bar, tyre), {"x4": 1.0, "x5": 1.0}, {})}
    assert rows["x4"]["at_bound"] == "high" and rows["x4"]["at_limit"] is None
    assert rows["x5"]["at_bound"] == "high" and rows["x5"]["at_limit"] == "high"
    # the bar at 25 mm: coded (0.025 - 0.020) / 0.002 = 2.5, its limit; past the box, on no box bound
    assert limit_side(bar, 2.5) == "high" and settings((bar,), {"x4": 2.5}, {})[0]["at_bound"] is None
