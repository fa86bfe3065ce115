"""Study plots read without a key: factor labels and units, noise levels by name, and the
main effects drawn from the surface itself (checked against a planted closed form)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rh_exudyn.files.spec import Factor
from rh_exudyn.report import plots
from rh_exudyn.study.rsm import fit_surface

A = Factor("a", "front.spring.rate", 18e3, 22e3, label="front spring rate", unit="N/mm", display_scale=1e3)
B = Factor("b", "front.damper.scale", -0.2, 0.2, label="front damping", unit="%", display_scale=0.01,
           mode="relative")
LEVELS = ("kerb_2front", "gvm")
NAMES = ["a", "b", "ballast"]


def planted(a, b, n):
    """The planted surface (coded): curved in a, an a x ballast interaction, curved in b."""
    return 5.0 + 1.0 * a - 0.8 * a ** 2 + 0.5 * b + 0.4 * b ** 2 + 0.3 * n + 0.2 * a * n


@pytest.fixture(scope="module")
def data():
    # 3^2 full factorial crossed with the two ballasts, twice; a 1e-4 scatter so the fit has residuals
    X = np.array([p for p in itertools.product((-1.0, 0.0, 1.0), (-1.0, 0.0, 1.0), (-1.0, 1.0))] * 2)
    y = planted(*X.T) + np.random.default_rng(4).normal(0.0, 1e-4, len(X))
    return X, y, fit_surface((X, y), "f_optimisation", NAMES)


def test_main_effects_draw_the_surface_over_the_whole_range_in_display_units(data):
    X, y, surface = data
    fig = plots.main_effects_figure(surface, [A, B], "ballast", LEVELS, at={"b": 0.5}, at_text="b at +0.5",
                                    X=X, y=y)
    ax = fig.axes[0]
    assert "front spring rate [N/mm]" in ax.get_xlabel().replace("\n", " ")
    assert "front damping [%]" in fig.axes[1].get_xlabel().replace("\n", " ")
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    for name, n in (("kerb_2front", -1.0), ("gvm", 1.0)):
        xd, yd = lines[f"surface, {name}"].get_data()
        # the whole range in N/mm, with enough points to show curvature
        assert xd[0] == pytest.approx(18.0, abs=1e-9) and xd[-1] == pytest.approx(22.0, abs=1e-9)
        assert len(xd) >= 21
        coded = (np.asarray(xd) - 20.0) / 2.0
        # closed form of the planted surface at b = +0.5; tolerance: the 1e-4 scatter's effect on the fit
        np.testing.assert_allclose(yd, planted(coded, 0.5, n), atol=2e-4)
        # markers: mean of the runs at a = -1, 0, +1 for this ballast; closed form over b in {-1, 0, 1}:
        # 0.5 b averages to 0 and 0.4 b^2 to 0.8 / 3
        mx, my = lines[f"simulated runs' mean, {name}"].get_data()
        np.testing.assert_allclose(mx, [18.0, 20.0, 22.0], atol=1e-9)
        a = np.array([-1.0, 0.0, 1.0])
        expect = 5.0 + a - 0.8 * a ** 2 + 0.8 / 3 + 0.3 * n + 0.2 * a * n
        np.testing.assert_allclose(my, expect, atol=2e-4)
    # the damping panel is in percent, -20 .. +20
    xd, _ = fig.axes[1].get_lines()[0].get_data()
    assert xd[0] == pytest.approx(-20.0) and xd[-1] == pytest.approx(20.0)
    legend = " ".join(t.get_text() for leg in fig.legends for t in leg.get_texts())
    assert "kerb_2front" in legend and "gvm" in legend and "+1" not in legend and "-1" not in legend
    assert "b at +0.5" in fig._suptitle.get_text()
    plots._plt().close(fig)


def test_a_wrong_held_value_is_seen(data):
    # the same plot with b at the centre must differ from the b = +0.5 closed form (the test can fail)
    X, y, surface = data
    fig = plots.main_effects_figure(surface, [A, B], "ballast", LEVELS, at={})
    xd, yd = fig.axes[0].get_lines()[0].get_data()
    coded = (np.asarray(xd) - 20.0) / 2.0
    assert np.max(np.abs(yd - planted(coded, 0.5, -1.0))) > 0.1
    np.testing.assert_allclose(yd, planted(coded, 0.0, -1.0), atol=2e-4)
    plots._plt().close(fig)


def test_pareto_names_terms_by_label_and_unit(data):
    _, _, surface = data
    fig = plots.pareto_figure(surface, [A, B], "ballast")
    ticks = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert "front spring rate [N/mm]" in ticks
    assert "front spring rate x ballast" in ticks
    assert "front spring rate, squared" in ticks
    assert not any(t in ("a", "b", "a:ballast", "a^2") for t in ticks)
    plots._plt().close(fig)


def test_noise_interactions_name_the_levels(data):
    X, y, _ = data
    fig = plots.noise_interactions_figure(X, y, NAMES, [A, B], "ballast", LEVELS, "f_optimisation")
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert set(lines) == set(LEVELS)
    # means at a = -1 and +1 for gvm: closed form as above, with n = +1
    _, yd = lines["gvm"].get_data()
    np.testing.assert_allclose(yd, [5.0 - 1 - 0.8 + 0.8 / 3 + 0.3 - 0.2, 5.0 + 1 - 0.8 + 0.8 / 3 + 0.3 + 0.2],
                               atol=2e-4)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["18", "22"]
    plots._plt().close(fig)


def test_sobol_plot_names_factors_and_levels():
    ind = {f: {"S1": s, "S1_conf": 0.01, "ST": s + 0.05, "ST_conf": 0.01} for f, s in (("a", 0.6), ("b", 0.2))}
    fig = plots.sobol_figure({"f_ride": ind}, {"a": "front spring rate [N/mm]", "b": "front damping [%]"},
                             over="kerb_2front and gvm")
    ticks = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert ticks == ["front spring rate [N/mm]", "front damping [%]"]  # largest total first, top down
    assert "kerb_2front and gvm" in fig._suptitle.get_text()
    plots._plt().close(fig)


def test_the_report_gives_every_stage_its_wall_time():
    from rh_exudyn.report.study import stage_times

    summ = {"stage_wall_time": {"batch": 43.04, "confirmation": 5.2, "refinement": 98.0, "pareto": 15.0,
                                "sensitivity": 1.2, "robustness": 20.4, "total": 183.0}}
    (line, _) = stage_times(summ)
    for text in ("batch (the design's runs, axial points included) 43.0 s", "confirmation runs 5.2 s",
                 "refinement rounds 98.0 s", "trade-off front 15.0 s", "Sobol indices 1.2 s", "tolerances 20.4 s",
                 "total 183.0 s"):
        assert text in line
    assert stage_times({}) == []
