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
