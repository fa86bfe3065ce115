"""rh_exudyn.metrics.handling split by concern: every name it offered before the split is
still importable from it, and is the object its new home defines (one definition, not a
copy); the module-level ``__getattr__`` keeps its deprecated name and its refusal.

``OLD_PUBLIC`` and ``OLD_PRIVATE_USED`` were listed from the module as it was before the
split (``git show main:src/rh_exudyn/metrics/handling.py``, every module-level ``def``,
``class`` and assignment).  Its other private helpers (``_bicycle_groups``,
``_curve_bandwidth``, ...) were used by no other module or test and are not kept.
"""

from __future__ import annotations

import importlib

import pytest

from rh_exudyn.metrics import handling as hd

OLD_PUBLIC = [
    "ANALYTIC_STEP", "ANALYTIC_STEP_TIME_STEP", "AxleTyreState", "BUDGET_TERMS", "DAMPER_REFERENCE_VELOCITY",
    "DEFAULT_FREQUENCY_RESPONSE_MODEL", "DEFAULT_ROLL_GRADIENT_MODEL", "FREQUENCY_GRID_HZ",
    "FREQUENCY_RESPONSE_MODELS", "FrequencyResponse", "HandlingInputs", "HandlingMetrics", "ROLL_GRADIENT_MODELS",
    "TRANSIENT_METRICS", "UndersteerBudget", "bandwidth_hz", "bicycle_polynomials", "compliant_roll_arm",
    "eq9_polynomials", "eq9_printed_polynomials", "equivalent_damping", "handling_inputs", "handling_metrics",
    "lateral_accel_response", "linear_step_history", "linear_transient_metrics", "null_gain_frequency_hz",
    "peak_ratio", "per_g_deg", "roll_gradient", "roll_gradient_compliant", "roll_gradient_with_gravity",
    "roll_polynomials", "roll_response", "state_space_response", "steering_sensitivity_constant_radius",
    "steering_sensitivity_constant_speed", "understeer_budget", "unsprung_cg_heights", "yaw_roll_response",
    "yaw_roll_state_space",
]
#: private names of the old module that other modules or tests use
OLD_PRIVATE_USED = ["_compliant_roll_inputs", "_DEPRECATED", "_NULL_FORM", "_RANK_WARNING", "_g_per_100deg",
                    "_input_errors"]
OLD_ALL = [
    "ANALYTIC_STEP", "AxleTyreState", "BUDGET_TERMS", "TRANSIENT_METRICS", "DAMPER_REFERENCE_VELOCITY",
    "FREQUENCY_GRID_HZ", "FrequencyResponse", "HandlingInputs", "HandlingMetrics", "UndersteerBudget",
    "bandwidth_hz", "bicycle_polynomials", "eq9_polynomials", "equivalent_damping", "handling_inputs",
    "handling_metrics", "lateral_accel_response", "linear_step_history", "linear_transient_metrics",
    "null_gain_frequency_hz", "peak_ratio", "per_g_deg", "roll_gradient", "roll_gradient_with_gravity",
    "roll_polynomials", "roll_response", "steering_sensitivity_constant_radius",
    "steering_sensitivity_constant_speed", "state_space_response", "understeer_budget", "unsprung_cg_heights",
    "yaw_roll_state_space",
]

#: where each moved name lives now
HOMES = {
    "rh_exudyn.metrics.handling_inputs": ["DAMPER_REFERENCE_VELOCITY", "HandlingInputs", "equivalent_damping",
                                          "handling_inputs", "unsprung_cg_heights"],
    "rh_exudyn.metrics.roll_gradient": ["compliant_roll_arm", "roll_gradient", "roll_gradient_compliant",
                                        "roll_gradient_with_gravity"],
    "rh_exudyn.metrics.understeer": ["AxleTyreState", "BUDGET_TERMS", "UndersteerBudget",
                                     "steering_sensitivity_constant_radius", "steering_sensitivity_constant_speed",
                                     "understeer_budget"],
    "rh_exudyn.metrics.linear_response": ["ANALYTIC_STEP", "ANALYTIC_STEP_TIME_STEP", "FREQUENCY_GRID_HZ",
                                          "TRANSIENT_METRICS", "bandwidth_hz", "bicycle_polynomials",
                                          "eq9_polynomials", "eq9_printed_polynomials", "lateral_accel_response",
                                          "linear_step_history", "linear_transient_metrics",
                                          "null_gain_frequency_hz", "peak_ratio", "roll_polynomials",
                                          "roll_response", "state_space_response", "yaw_roll_response",
                                          "yaw_roll_state_space"],
    "rh_exudyn.metrics.frequency_response": ["FrequencyResponse"],
}


@pytest.mark.parametrize("name", OLD_PUBLIC + OLD_PRIVATE_USED)
def test_every_name_of_the_old_module_still_imports(name):
    namespace: dict = {}
    exec(f"from rh_exudyn.metrics.handling import {name}", namespace)  # the statement callers write
    assert namespace[name] is getattr(hd, name)


def test_the_public_list_is_kept():
    assert set(OLD_ALL) <= set(hd.__all__)
    assert all(hasattr(hd, n) for n in hd.__all__)


@pytest.mark.parametrize("module, names", HOMES.items())
def test_a_moved_name_is_its_new_homes_object(module, names):
    home = importlib.import_module(module)
    for name in names:
        assert getattr(hd, name) is getattr(home, name), f"{name} is a copy, not {module}.{name}"
        assert name in home.__all__


def test_every_old_name_has_one_home_or_stays():
    moved = {n for names in HOMES.values() for n in names}
    stays = {"DEFAULT_FREQUENCY_RESPONSE_MODEL", "DEFAULT_ROLL_GRADIENT_MODEL", "FREQUENCY_RESPONSE_MODELS",
             "HandlingMetrics", "ROLL_GRADIENT_MODELS", "handling_metrics", "per_g_deg"}
    assert moved | stays == set(OLD_PUBLIC) and not moved & stays
    for name in ("HandlingMetrics", "handling_metrics", "per_g_deg"):
        assert getattr(hd, name).__module__ == "rh_exudyn.metrics.handling"


def test_the_former_private_compliant_roll_inputs_is_the_roll_gradient_modules():
    from rh_exudyn.metrics import roll_gradient

    assert hd._compliant_roll_inputs is roll_gradient.compliant_roll_inputs


def test_the_module_getattr_keeps_the_deprecated_name_and_refuses_others():
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.metrics\.handling\.UNSPRUNG_CG_HEIGHT is deprecated"):
        assert hd.UNSPRUNG_CG_HEIGHT == 0.28
    with pytest.raises(AttributeError, match=r"module 'rh_exudyn.metrics.handling' has no attribute 'NO_SUCH_NAME'"):
        hd.NO_SUCH_NAME  # noqa: B018
    # a name the split dropped is refused like any unknown one, not deprecated
    with pytest.raises(AttributeError):
        hd._curve_bandwidth  # noqa: B018
