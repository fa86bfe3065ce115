"""The steering inputs of the virtual tests refuse absurd durations with a named key before
allocating anything (a sweep of 1e300 s used to overflow with a traceback)."""

from __future__ import annotations

import math

import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.metrics import virtual_tests as vt


@pytest.mark.parametrize("make,test,key", [
    (vt.sweep_input, vt.SweepTest(duration=1e300), "sweep"),
    (vt.sweep_input, vt.SweepTest(tail=math.inf), "sweep.tail"),
    (vt.sweep_input, vt.SweepTest(settle=-1.0), "sweep.settle"),
    (vt.step_input, vt.StepTest(hold=1e12), "step"),
    (vt.step_input, vt.StepTest(rise=0.0), "step.rise"),
    (vt.step_input, vt.StepTest(settle=math.nan), "step.settle"),
    (vt.ramp_input, vt.RampTest(duration=1e12), "ramp"),
])
def test_absurd_test_durations_are_input_errors(make, test, key):
    with pytest.raises(SpecError) as info:
        make(test, 1e-3)
    assert info.value.key == key


def test_the_default_tests_are_within_the_limit():
    # closed forms: (settle + duration + tail) / dt + 1 samples
    assert len(vt.sweep_input(vt.SweepTest(), 1e-3)) == round((1.0 + 30.0 + 3.0) / 1e-3) + 1
    assert len(vt.step_input(vt.StepTest(), 1e-3)) == round((1.0 + 0.15 + 4.0) / 1e-3) + 1
    # the largest test allowed: MAX_TEST_SAMPLES steps
    n = vt.MAX_TEST_SAMPLES
    assert len(vt.step_input(vt.StepTest(settle=0.0, rise=1e-3, hold=n * 1e-3 - 1e-3), 1e-3)) == n + 1
