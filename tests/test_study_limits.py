"""Per-factor engineering limits in a study file: parsed to SI, checked like the factor's range."""

from pathlib import Path

import pytest
import yaml

from conftest import assert_one_line_error
from rh_exudyn.errors import SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files.study import DEFAULT_EXCURSION_BUDGET, load_study, read_study


def _study(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(bundled.find("paper_study").read_text(encoding="utf-8"))
    data["vehicle"], data["targets"], data["grading"] = "compact_hatchback", "targets", "ride_grading"
    data["events"] = [Path(e).stem for e in data["events"]]
    for f in data["factors"]:
        f.pop("limits", None)
    data["optimisation"].pop("excursion_budget", None)  # the default, unless a test sets it
    edit(data)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _factor(data, name):
    return next(f for f in data["factors"] if f["name"] == name)


def test_limits_are_si_and_coded_and_optional(tmp_path):
    def edit(d):
        _factor(d, "x2")["limits"] = ["14 N/mm", "30 N/mm"]
        _factor(d, "x7")["limits"] = [None, "40 %"]

    study = read_study(_study(tmp_path, edit))
    by = {f.name: f for f in study.factors}
    assert by["x2"].limit_low == pytest.approx(14e3) and by["x2"].limit_high == pytest.approx(30e3)
    # coded: (14 - 20) / 2 = -3, (30 - 20) / 2 = +5 (box 18..22 N/mm)
    assert by["x2"].coded_limits == pytest.approx((-3.0, 5.0), rel=1e-12)
    assert by["x7"].coded_limits == pytest.approx((-1.0, 2.0), rel=1e-12)  # 40 % on a +-20 % box
    assert by["x2"].has_limits and by["x7"].has_limits and not by["x3"].has_limits
    assert by["x3"].coded_limits == (-1.0, 1.0)
    assert study.excursion_budget == DEFAULT_EXCURSION_BUDGET


@pytest.mark.parametrize("limits, where, match", [
    (["19 N/mm", "30 N/mm"], "factors[1].limits[0]", "at or below the factor's low"),
    (["14 N/mm", "21 N/mm"], "factors[1].limits[1]", "at or above the factor's high"),
    (["14 mm", "30 N/mm"], "factors[1].limits[0]", "N/mm|stiffness"),
    (["14 N/mm"], "factors[1].limits", "a list of two values"),
    ("30 N/mm", "factors[1].limits", "a list of two values"),
    (["-5 N/mm", "30 N/mm"], "factors[1].limits[0]", ">|range"),
])
def test_bad_limits_are_one_line_naming_the_key(tmp_path, limits, where, match):
    path = _study(tmp_path, lambda d: _factor(d, "x2").__setitem__("limits", limits))
    with pytest.raises(SpecError) as exc:
        read_study(path)
    assert_one_line_error(str(exc.value), str(path), where)
    assert exc.value.key == where
    import re
    assert re.search(match, str(exc.value))


@pytest.mark.parametrize("limits, where", [(["20 psi", "34 psi"], "factors[4].limits[0]"),
                                           (["26 psi", "40 psi"], "factors[4].limits[1]")])
def test_a_tyre_pressure_limit_outside_the_tyre_table_is_refused(tmp_path, limits, where):
    # the bundled car's tyre tables span 26 .. 34 psi (vehicles/compact_hatchback.yaml): a limit beyond
    # them would extrapolate the cornering stiffness, so it is refused like a level would be
    path = _study(tmp_path, lambda d: _factor(d, "x5").__setitem__("limits", limits))
    with pytest.raises(SpecError) as exc:
        load_study(path)
    assert exc.value.key == where


def test_a_relative_limit_the_vehicle_cannot_take_is_refused(tmp_path):
    path = _study(tmp_path, lambda d: _factor(d, "x7").__setitem__("limits", ["-100 %", "20 %"]))
    with pytest.raises(SpecError) as exc:
        read_study(path)
    assert exc.value.key == "factors[6].limits[0]"


def test_the_budget_is_bounded(tmp_path):
    path = _study(tmp_path, lambda d: d["optimisation"].__setitem__("excursion_budget", -1))
    with pytest.raises(SpecError) as exc:
        read_study(path)
    assert exc.value.key == "optimisation.excursion_budget"
