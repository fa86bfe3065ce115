"""The car as the baseline: each factor's value on the vehicle file, coded against the study's box."""

import dataclasses

import pytest

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.files.spec import Factor
from rh_exudyn.study.baseline import car_coded, car_natural, outside_box
from rh_exudyn.study.factors import apply, get_parameter


def test_car_values_code_back_to_the_vehicle_file():
    car = load_vehicle("compact_hatchback")
    rate = get_parameter(car, "front.spring.rate")  # SI, from the vehicle file
    # a box whose centre is not the car: the car sits at coded (rate - mid) / half
    f = Factor(name="x2", parameter="front.spring.rate", low=rate * 0.95, high=rate * 1.25, unit="N/mm",
               display_scale=1000.0)
    d = Factor(name="x7", parameter="front.damper.scale", low=-0.2, high=0.2, mode="relative", unit="%",
               display_scale=0.01)
    coded = car_coded(car, [f, d])
    assert coded["x2"] == pytest.approx((rate - 1.10 * rate) / (0.15 * rate), rel=1e-12)  # -2/3, by hand
    assert coded["x7"] == pytest.approx(0.0, abs=1e-15)  # relative: the nominal curve
    back = apply(car, [f, d], coded)
    assert get_parameter(back, "front.spring.rate") == pytest.approx(rate, rel=1e-12)
    assert get_parameter(back, "front.damper.scale") == pytest.approx(get_parameter(car, "front.damper.scale"),
                                                                      rel=1e-12)
    assert car_natural(car, f) == rate
    assert outside_box(car, [f, d]) == []


def test_a_car_outside_the_box_is_named_with_its_value_and_the_range():
    car = load_vehicle("compact_hatchback")
    rate = get_parameter(car, "front.spring.rate")
    f = Factor(name="x2", parameter="front.spring.rate", low=rate * 1.1, high=rate * 1.3, label="front spring",
               unit="N/mm", display_scale=1000.0)
    (out,) = outside_box(car, [f])
    assert out.factor == "x2" and out.coded == pytest.approx(-2.0, rel=1e-12)  # (1 - 1.2) / 0.1
    text = out.sentence()
    assert f"{rate / 1000:g} N/mm" in text and "below" in text and f"{rate * 1.1 / 1000:g}" in text
    # exactly on a bound is inside
    g = dataclasses.replace(f, low=rate, high=rate * 1.2)
    assert outside_box(car, [g]) == []
