"""The study's plausibility flags: the handling checks on the simulated metrics of the car and the
recommendation reach study.json -> flags with where they hold."""

from types import SimpleNamespace

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.metrics import plausibility
from rh_exudyn.metrics.scoring import load_targets
from rh_exudyn.study.pipeline import _plausibility_flags


def test_a_near_neutral_recommendation_is_flagged_where_it_holds():
    sctx = SimpleNamespace(study=SimpleNamespace(noise_levels=("kerb_2front", "gvm")),
                           vehicle=load_vehicle("compact_hatchback"), targets=load_targets("targets"))
    sound = {"understeer_gradient_deg_per_g": 2.5, "roll_gradient_deg_per_g": 5.0,
             "steering_sensitivity_g_per_100deg": 1.5}
    # |K| below the module's near-neutral bound, at gvm only
    neutral = dict(sound, understeer_gradient_deg_per_g=0.5 * plausibility.NEAR_NEUTRAL_UNDERSTEER)
    flags = _plausibility_flags(sctx, {"car": {"kerb_2front": sound, "gvm": sound},
                                       "recommendation": {"kerb_2front": sound, "gvm": neutral}})
    near = [f for f in flags if f["figures"]["check"] == "near_neutral_steer"]
    assert len(near) == 1 and near[0]["kind"] == "plausibility"
    assert near[0]["figures"]["where"] == ["recommendation at gvm"]
    assert "recommendation at gvm" in near[0]["sentence"]
    assert near[0]["metrics"] == ["understeer_gradient_deg_per_g"]
    # the sound car alone raises nothing of that kind
    assert not [f for f in _plausibility_flags(sctx, {"car": {"kerb_2front": sound, "gvm": sound}})
                if f["figures"]["check"] == "near_neutral_steer"]


def test_every_seat_vibration_row_has_a_direction_even_where_the_grading_does_not_weigh_it():
    # the default grading grades harshness on seat_av, not seat_aw: the seat_aw row is still
    # lower-is-better (ISO 2631-1), never a row with no direction ("None" in the report)
    from rh_exudyn.metrics import ride
    from rh_exudyn.study.evaluate import COMFORT_RESPONSES, FEATURE_RESPONSES
    from rh_exudyn.study.recommend import metric_specs

    specs = metric_specs(load_targets("targets"), ride.load_grading("ride_grading"), ride.RIDE_METRICS,
                         FEATURE_RESPONSES + COMFORT_RESPONSES)
    by = {s.name: s for s in specs}
    for metric in ride.RIDE_METRICS:
        for feat in ("seat_aw", "seat_av", "seat_ay_aw", "roll_acc_we_rms"):
            assert by[f"{metric}_{feat}"].better == "lower", (metric, feat)
