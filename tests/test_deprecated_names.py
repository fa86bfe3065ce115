"""Renamed modules: the vehicle mechanics in their own layer (rh_exudyn.mechanics), the
optimiser spelt optimise, the ride model named beside the handling model (rh_exudyn.sim.ride_model);
renamed names: the criterion over the noise levels (formerly ``robust``: that word now means
production tolerances only) and the centre spelling (``centre_points``, ``n_centre``).  The old
paths, keys, keywords and attributes keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import dataclasses
import importlib
import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from rh_exudyn.deprecation import RenamedKeyWarning
from rh_exudyn.errors import InputWarning, SpecError
from rh_exudyn.files import bundled
from rh_exudyn.files.study import read_study


def test_old_resolve_path_warns_and_gives_the_same_objects():
    from rh_exudyn.mechanics import resolve as new

    sys.modules.pop("rh_exudyn.files.resolve", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.files\.resolve moved to rh_exudyn\.mechanics\.resolve"):
        old = importlib.import_module("rh_exudyn.files.resolve")
    assert old.resolve is new.resolve and old.ResolvedVehicle is new.ResolvedVehicle
    assert old.static_equilibrium is new.static_equilibrium


def test_the_file_layer_imports_no_mechanics():
    """files is below mechanics: no module of it imports rh_exudyn.mechanics (the shim uses
    importlib, outside the import graph)."""
    from test_import_cycles import import_graph

    graph = import_graph()
    assert not [m for m, deps in graph.items() if m.startswith("rh_exudyn.files")
                and any(d.startswith("rh_exudyn.mechanics") for d in deps)]


def test_old_optimize_spelling_warns_and_gives_the_same_objects():
    from rh_exudyn.study import optimise as new

    sys.modules.pop("rh_exudyn.study.optimize", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.study\.optimize is now rh_exudyn\.study\.optimise"):
        old = importlib.import_module("rh_exudyn.study.optimize")
    assert old is new  # the module itself: a monkeypatch through the old name reaches the code


def test_old_resolve_path_is_the_module_itself():
    """Not a copy of its names: a monkeypatch or a setting made through the old path reaches
    the code that runs (before, patching ``rh_exudyn.files.resolve._solve`` changed nothing)."""
    from rh_exudyn.mechanics import resolve as new

    sys.modules.pop("rh_exudyn.files.resolve", None)
    with pytest.warns(DeprecationWarning):
        old = importlib.import_module("rh_exudyn.files.resolve")
    assert old is new


def test_old_ride_model_path_warns_and_gives_the_same_objects():
    from rh_exudyn.sim import ride_model as new

    sys.modules.pop("rh_exudyn.sim.model", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.sim\.model moved to rh_exudyn\.sim\.ride_model"):
        old = importlib.import_module("rh_exudyn.sim.model")
    assert old is new  # the module itself: a monkeypatch through the old name reaches the code
    sys.modules.pop("rh_exudyn.sim.model", None)
    with pytest.warns(DeprecationWarning, match=r"rh_exudyn\.sim\.ride_model"):
        from rh_exudyn.sim.model import TimeHistory, natural_frequencies, simulate
    assert (simulate, TimeHistory, natural_frequencies) == (new.simulate, new.TimeHistory, new.natural_frequencies)


# ------------------------------------------------------------------ renamed keys and keywords
# "robust" is kept for production tolerances (the robustness stage, the robust optimum); how a
# response is combined over the noise levels is the *criterion*; the code writes "centre".


def _study_file(tmp_path, edit, name="study.yaml"):
    """A copy of the bundled paper study (naming the bundled files by name) with ``edit(data)`` applied."""
    data = yaml.safe_load(bundled.find("paper_study").read_text(encoding="utf-8"))
    data["vehicle"], data["targets"], data["grading"] = "compact_hatchback", "targets", "ride_grading"
    data["events"] = [Path(e).stem for e in data["events"]]
    edit(data)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _rename(section, old, new, value=None):
    """An edit that writes ``section.new`` under its old name ``old`` (with ``value``, if given)."""

    def edit(d):
        d[section] = {(old if k == new else k): (v if value is None or k != new else value)
                      for k, v in d[section].items()}
    return edit


@pytest.mark.parametrize("section, old, new, value, attr", [
    ("optimisation", "robust", "criterion", "worst", "criterion"),
    ("design", "center_points", "centre_points", 3, "centre_points"),
])
def test_an_old_study_key_warns_naming_the_file_and_both_keys_and_reads_the_same(tmp_path, section, old, new,
                                                                                 value, attr):
    new_path = _study_file(tmp_path, lambda d: d[section].update({new: value}), "new.yaml")
    old_path = _study_file(tmp_path, _rename(section, old, new, value), "old.yaml")
    assert old in yaml.safe_load(old_path.read_text())[section]
    with pytest.warns(FutureWarning, match=rf"^{re.escape(str(old_path))}: {section}\.{old}: deprecated name of "
                                                rf"{section}\.{new} \(read as it until the next release\)$") as caught:
        got = read_study(old_path)
    assert [w.category for w in caught] == [RenamedKeyWarning]
    assert isinstance(caught[0].message, InputWarning)  # the command line prints it as an input warning
    assert (caught[0].message.file, caught[0].message.key) == (str(old_path), f"{section}.{old}")
    want = read_study(new_path)
    assert getattr(got, attr) == getattr(want, attr) == value
    assert dataclasses.replace(got, path=want.path) == want  # the same study, key for key


@pytest.mark.parametrize("section, old, new", [("optimisation", "robust", "criterion"),
                                               ("design", "center_points", "centre_points")])
def test_an_old_and_a_new_study_key_together_are_refused_naming_the_file_and_the_old_key(tmp_path, section, old,
                                                                                         new):
    path = _study_file(tmp_path, lambda d: d[section].update({old: d[section][new]}))
    with pytest.raises(SpecError, match=rf"{section}\.{new} and its deprecated name {section}\.{old} are both "
                                        rf"given; keep {section}\.{new} only") as info:
        read_study(path)
    assert (info.value.file, info.value.key) == (str(path), f"{section}.{old}")


def test_a_bad_value_under_the_old_key_is_named_by_the_key_the_file_wrote(tmp_path):
    path = _study_file(tmp_path, _rename("optimisation", "robust", "criterion", "median"))
    with pytest.warns(RenamedKeyWarning), pytest.raises(SpecError, match=r"expected one of") as info:
        read_study(path)
    assert info.value.key == "optimisation.robust"


def test_the_schema_marks_the_old_keys_deprecated_and_refuses_both():
    from rh_exudyn.files.kinds import json_schema

    schema = json_schema("study")
    opt, design = schema["properties"]["optimisation"], schema["properties"]["design"]
    assert opt["properties"]["robust"]["deprecated"] is True and "default" not in opt["properties"]["robust"]
    assert opt["properties"]["robust"]["enum"] == opt["properties"]["criterion"]["enum"]
    assert opt["properties"]["criterion"]["default"] == "mean"
    assert design["properties"]["center_points"]["deprecated"] is True
    assert {"not": {"required": ["center_points", "centre_points"]}} in design["allOf"]
    jsonschema = pytest.importorskip("jsonschema")
    both = {"robust": "mean", "criterion": "mean"}
    assert not jsonschema.Draft202012Validator(opt).is_valid(both)
    assert jsonschema.Draft202012Validator(opt).is_valid({"robust": "mean"})


def test_the_bundled_and_fixture_study_files_use_the_new_keys():
    root = Path(__file__).resolve().parents[1]
    files = sorted((root / "src" / "rh_exudyn" / "data" / "studies").glob("*.yaml")) + \
        sorted((root / "tests" / "data").rglob("*.yaml"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        for path in files:
            text = path.read_text(encoding="utf-8")
            assert "center_points" not in text and not any(
                line.strip().startswith("robust:") for line in text.splitlines()), path
            if "rh-exudyn/study" in text:
                read_study(path)


def test_study_robust_and_center_points_are_deprecated_aliases():
    study = read_study("paper_study")
    with pytest.warns(DeprecationWarning, match=r"Study\.robust is deprecated .*; use Study\.criterion"):
        assert study.robust == study.criterion == "mean"
    with pytest.warns(DeprecationWarning, match=r"Study\.center_points is deprecated .*; use Study\.centre_points"):
        assert study.center_points == study.centre_points == 2
    with pytest.warns(DeprecationWarning, match=r"Study\(robust=\) is deprecated .*; use criterion="):
        worst = dataclasses.replace(study, robust="worst")
    assert worst == dataclasses.replace(study, criterion="worst")
    with pytest.raises(TypeError, match=r"Study\(\) got criterion= and its deprecated name robust="):
        type(study)(**{f.name: getattr(study, f.name) for f in dataclasses.fields(study)}, robust="worst")


def _planted():
    from test_rsm_levels import PLANTED

    return PLANTED


def test_the_old_robust_keyword_warns_and_gives_the_same_result():
    from rh_exudyn.study import explore, optimise, recommend

    s = _planted()
    v = np.array([[4.0, 6.0], [1.0, 3.0]])
    calls = [
        (optimise.maximise, (s, "N"), {"k": 0.5, "seed": 2}),
        (optimise.predict, (s, {"A": 0.5}, "N"), {"k": 0.5}),
        (optimise.noise_table, (s, {"c": {}}, "N"), {"k": 0.5}),
        (optimise.combine, (v,), {"k": 0.5}),
        (explore.combine, (v[0],), {"k": 0.5}),
        (explore.combination_label, (), {"k": 0.5}),
        (recommend.level_weights, (v[0],), {"k": 0.5}),
        (recommend.bound_slopes, (s, {"A": 1.0}, "N", (-1.0, 1.0)), {"k": 0.5}),
    ]
    for func, args, kwargs in calls:
        want = func(*args, criterion="mean-kstd", **kwargs)
        with pytest.warns(DeprecationWarning, match=rf"{func.__name__}\(robust=\) is deprecated and goes in the "
                                                    r"next release; use criterion="):
            got = func(*args, robust="mean-kstd", **kwargs)
        if isinstance(want, np.ndarray):
            np.testing.assert_array_equal(got, want)
        elif isinstance(want, optimise.Optimum):
            assert (got.objective, got.per_noise, got.coded) == (want.objective, want.per_noise, want.coded)
        else:
            assert got == want
        with pytest.raises(TypeError, match=rf"{func.__name__}\(\) got criterion= and its deprecated name robust="):
            func(*args, robust="mean", criterion="mean", **kwargs)


def test_an_optimum_and_an_explorer_name_their_criterion():
    from rh_exudyn.study import optimise

    opt = optimise.maximise(_planted(), "N", criterion="worst")
    assert opt.criterion == "worst"
    with pytest.warns(DeprecationWarning, match=r"Optimum\.robust is deprecated .*; use Optimum\.criterion"):
        assert opt.robust == "worst"
    row = optimise.noise_table(_planted(), {"o": opt}, "N", criterion="worst")[0]
    assert row["criterion"] == row["robust"] == opt.objective  # the old key stays beside the new


def test_the_refinement_takes_the_old_keyword_with_the_same_result():
    from rh_exudyn.study import refine

    def simulate(points, index, purpose):  # a planted concave response, two noise levels
        y = 5.0 - np.sum((np.asarray(points) - 0.3) ** 2, axis=1)
        return np.column_stack([y, y - 0.5])

    args = (simulate, ["A", "B"], [0.0, 0.0], 6.0, [4.8, 4.3], 0.01)
    want = refine.refine(*args, criterion="worst", max_rounds=1)
    with pytest.warns(DeprecationWarning, match=r"refine\(robust=\) is deprecated"):
        got = refine.refine(*args, robust="worst", max_rounds=1)
    assert got.best_point == want.best_point and got.best_confirmed == want.best_confirmed


def test_the_centre_spelling_of_designs_and_curvature():
    from rh_exudyn.study import doe, rsm

    with pytest.warns(DeprecationWarning, match=r"full_factorial\(n_center=\) is deprecated .*; use n_centre="):
        old = doe.full_factorial(["A", "B", "C"], n_center=3)
    new = doe.full_factorial(["A", "B", "C"], n_centre=3)
    np.testing.assert_array_equal(old.coded, new.coded)
    assert new.n_centre == 3
    with pytest.warns(DeprecationWarning, match=r"Design\.n_center is deprecated .*; use Design\.n_centre"):
        assert new.n_center == 3
    for make in (doe.fractional_factorial, doe.face_centred_composite):
        with pytest.warns(DeprecationWarning, match=rf"{make.__name__}\(n_center=\)"):
            assert make(["A", "B", "C"], n_center=2).n_centre == make(["A", "B", "C"], n_centre=2).n_centre
    y = new.coded[:, 0] + new.coded[:, 0] * new.coded[:, 1] + np.where(np.all(new.coded == 0, axis=1), 1.0, 0.0)
    curv = rsm.fit_surface((new.coded, y), "y", ["A", "B", "C"]).curvature
    with pytest.warns(DeprecationWarning, match=r"Curvature\.n_center is deprecated .*; use Curvature\.n_centre"):
        assert curv.n_center == curv.n_centre == 3


@pytest.mark.parametrize("module, old, new", [
    ("rh_exudyn.study.optimise", "ROBUST_MODES", "CRITERIA"),
    ("rh_exudyn.files.study", "ROBUST", "CRITERIA"),
    ("rh_exudyn.files.study", "MAX_CENTER_POINTS", "MAX_CENTRE_POINTS"),
])
def test_renamed_constants_keep_their_old_names_for_one_release(module, old, new):
    mod = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=rf"{module}\.{old} is deprecated .*; use {module}\.{new}"):
        assert getattr(mod, old) == getattr(mod, new)
    with pytest.raises(AttributeError):
        getattr(mod, "NO_SUCH_NAME")


def test_the_robust_option_of_optimise_is_a_deprecated_criterion(tmp_path, cli):
    from test_optimise import write_results

    path = tmp_path / "results.csv"
    write_results(path)
    code, out, err = cli("optimise", path, "--criterion", "worst", "--json")
    assert code == 0 and err == ""
    code, old_out, old_err = cli("optimise", path, "--robust", "worst", "--json")
    assert code == 0 and json.loads(old_out) == json.loads(out)
    assert json.loads(out)["criterion"] == json.loads(out)["robust"] == "worst"
    assert old_err == "rh-exudyn optimise: warning: --robust: deprecated name of --criterion (read as it until the next release)\n"
    code, _, err = cli("optimise", path, "--robust", "worst", "--criterion", "mean")
    assert code == 2 and err == ("rh-exudyn optimise: error: --robust: --criterion and its deprecated name --robust "
                                 "are both given; keep --criterion only\n")


def test_an_old_study_key_is_one_warning_line_on_the_command_line(tmp_path, cli):
    path = _study_file(tmp_path, _rename("optimisation", "robust", "criterion"))
    code, out, err = cli("design", path)
    assert code == 0 and out
    assert err == (f"rh-exudyn design: warning: {path}: optimisation.robust: deprecated name of optimisation.criterion "
                   "(read as it until the next release)\n")
