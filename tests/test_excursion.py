"""Sequential steepest ascent beyond the factor box, on planted functions (no simulator).

The planted objective is a quadratic with its maximum outside the box, so the study's
surface (an exact fit on a face-centred composite) is the planted function itself and
every expected point below is a closed form.
"""

import itertools

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study.excursion import excursion, region
from rh_exudyn.study.optimise import maximise
from rh_exudyn.study.rsm import fit_surface

OPT = np.array([1.8, 0.3])  # the planted maximum (coded units of the box): x1 beyond the +1 bound


def planted(x, noise):
    """8 - (x1 - 1.8)^2 - 0.5 (x2 - 0.3)^2 + 0.1 noise x2: the noise term cancels in the mean."""
    x = np.atleast_2d(x)
    return 8.0 - (x[:, 0] - OPT[0]) ** 2 - 0.5 * (x[:, 1] - OPT[1]) ** 2 + 0.1 * noise * x[:, 1]


def box_surface():
    pts = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=2)))
    X = np.vstack([np.column_stack([pts, np.full(len(pts), v)]) for v in (-1.0, 1.0)])
    y = planted(X[:, :2], X[:, 2])
    return fit_surface((X, y), "f", ["x1", "x2", "ballast"], alpha=0.05)


class Sim:
    def __init__(self, fail=None):
        self.points, self.fail = [], fail

    def __call__(self, points, purpose):
        pts = np.atleast_2d(points)
        self.points.extend(pts.tolist())
        y = np.column_stack([planted(pts, -1.0), planted(pts, 1.0)])
        if self.fail is not None:
            y[self.fail(pts)] = np.nan
        return y


def start():
    surf = box_surface()
    opt = maximise(surf, "ballast")
    x0 = np.array([opt.coded["x1"], opt.coded["x2"]])
    assert x0[0] == pytest.approx(1.0, abs=1e-9)  # the box optimum sits on the x1 = +1 bound
    y0 = np.array([planted(x0, -1.0)[0], planted(x0, 1.0)[0]])
    return surf, x0, y0


def test_an_optimum_outside_the_box_is_reached_within_the_limits():
    surf, x0, y0 = start()
    sim = Sim()
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200)
    # the local quadratic fit is exact, so its confirmed optimum is the planted one (closed form)
    np.testing.assert_allclose(ex.best_point, OPT, atol=1e-6)
    assert ex.best_value == pytest.approx(8.0, abs=1e-9)
    assert ex.gain == pytest.approx(8.0 - float(np.mean(y0)), rel=1e-9)
    assert ex.stop == "interior" and ex.left_box
    assert np.all(np.array(sim.points)[:, 0] <= 3.0 + 1e-12)
    assert ex.runs == len(sim.points) * 2 <= 200
    # the path went along +x1 only (x2 is interior at the box optimum)
    assert ex.moves[0].outward == ("x1",)


def test_the_limit_is_never_crossed_and_is_named_as_the_stop():
    surf, x0, y0 = start()
    sim = Sim()
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[1.4, 1.0], budget=200)
    assert ex.best_point[0] == pytest.approx(1.4, abs=1e-9)  # the limit, below the planted 1.8
    assert ex.best_point[1] == pytest.approx(OPT[1], abs=1e-6)
    assert max(p[0] for p in sim.points) <= 1.4 + 1e-12
    assert ex.stop == "at_limit" and ex.at_limit == ("x1",)
    # the value at the limit, closed form: 8 - 0.4^2
    assert ex.best_value == pytest.approx(8.0 - 0.16, abs=1e-9)


def test_the_budget_stops_the_excursion_with_the_best_simulated_point():
    surf, x0, y0 = start()
    sim = Sim()
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=5)
    assert ex.stop == "budget" and ex.runs <= 5
    # two path steps of 0.5 fit the budget (2 runs each): x1 = 1.5, then 2.0
    assert ex.best_point[0] == pytest.approx(2.0, abs=1e-9)
    assert ex.best_value == pytest.approx(float(np.mean([planted(ex.best_point, v)[0] for v in (-1, 1)])), abs=1e-12)


def test_without_room_or_with_an_interior_optimum_nothing_is_simulated():
    surf, x0, y0 = start()
    sim = Sim()
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[1.0, 1.0], budget=200)
    assert ex.stop == "at_limit" and ex.runs == 0 and sim.points == []
    ex = excursion(sim, ["x1", "x2"], [0.5, 0.3], y0, surf, lo=[-2.0, -2.0], hi=[3.0, 2.0], budget=200)
    assert ex.stop == "interior" and ex.runs == 0


def test_a_failed_path_run_ends_the_path_without_being_taken_for_a_gain():
    surf, x0, y0 = start()
    sim = Sim(fail=lambda pts: pts[:, 0] > 1.2)  # every run beyond x1 = 1.2 fails
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200, polish=False)
    assert ex.stop == "no_gain" and ex.failed == 2
    np.testing.assert_allclose(ex.best_point, x0, atol=0)
    assert ex.gain == 0.0
    assert ex.polish == () and ex.polish_stop == "skipped"


def test_the_polish_steps_past_failed_runs_to_the_last_point_that_runs():
    surf, x0, y0 = start()
    sim = Sim(fail=lambda pts: pts[:, 0] > 1.2)  # every run beyond x1 = 1.2 fails
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200)
    assert ex.stop == "no_gain" and ex.polish_stop == "converged"
    # the polls at x1 = 1.5 and 1.25 fail; 1.125 (the smallest step, 0.125) runs and is better
    assert ex.best_point[0] == pytest.approx(1.125, abs=1e-12) and ex.best_point[1] == pytest.approx(0.3, abs=1e-9)
    # closed form: 8 - (1.125 - 1.8)^2 against the start's 8 - (1 - 1.8)^2
    assert ex.best_value == pytest.approx(8.0 - 0.675 ** 2, abs=1e-12)
    assert ex.polish_gain == pytest.approx(0.8 ** 2 - 0.675 ** 2, abs=1e-12) == pytest.approx(ex.gain, abs=1e-12)
    assert all(p.accepted is False for p in ex.polish if not np.isfinite(p.value))
    assert ex.runs == len(sim.points) * 2


def quartic(x, noise):
    """8 - (x1 - 1.8)^2 - 4 (x2 + 0.45)^4: separable, x2's optimum at -0.45 where no quadratic of a region
    away from it puts it; the noise term cancels in the mean."""
    x = np.atleast_2d(x)
    return 8.0 - (x[:, 0] - OPT[0]) ** 2 - 4.0 * (x[:, 1] + 0.45) ** 4 + 0.1 * noise * x[:, 1]


class QuarticSim(Sim):
    def __call__(self, points, purpose):
        pts = np.atleast_2d(points)
        self.points.extend(pts.tolist())
        return np.column_stack([quartic(pts, -1.0), quartic(pts, 1.0)])


def test_the_polish_finds_what_the_quadratic_surfaces_miss_within_its_smallest_step():
    surf, x0, _ = start()  # the box surface of the quadratic: it puts x2's optimum at 0.3
    y0 = np.array([quartic(x0, -1.0)[0], quartic(x0, 1.0)[0]])
    lo, hi = [-1.0, -1.0], [3.0, 1.0]
    off = excursion(QuarticSim(), ["x1", "x2"], x0, y0, surf, lo=lo, hi=hi, budget=400, polish=False)
    sim = QuarticSim()
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=lo, hi=hi, budget=400)
    assert ex.polish_stop == "converged" and ex.polish_step == pytest.approx(0.125)
    # a converged compass search on a separable unimodal function: no +-h step improves, so each
    # coordinate lies within h = 0.125 of its optimum (1.8, -0.45)
    assert abs(ex.best_point[0] - 1.8) < 0.125 and abs(ex.best_point[1] + 0.45) < 0.125
    assert ex.best_value >= off.best_value and ex.polish_gain == pytest.approx(ex.best_value - off.best_value)
    # every point reported was simulated, the limits and the budget hold
    pts = np.array(sim.points)
    assert any(np.allclose(p, ex.best_point, atol=1e-12) for p in pts)
    assert ex.best_value == pytest.approx(float(np.mean([quartic(ex.best_point, v)[0] for v in (-1, 1)])), abs=1e-12)
    assert np.all(pts >= np.array(lo) - 1e-12) and np.all(pts <= np.array(hi) + 1e-12)
    assert ex.runs == 2 * len(pts) <= 400
    # the polls are the last points simulated, and none repeats a point simulated before it
    polled = [tuple(np.round(p, 9)) for p in pts[-len(ex.polish):]]
    assert polled == [tuple(np.round(p.coded, 9)) for p in ex.polish]
    before = {tuple(np.round(p, 9)) for p in pts[:-len(ex.polish)]}
    assert len(set(polled)) == len(polled) and not before & set(polled)


def test_the_polish_stops_on_the_budget_and_within_the_limits():
    surf, x0, _ = start()
    y0 = np.array([quartic(x0, -1.0)[0], quartic(x0, 1.0)[0]])
    for budget in (40, 47, 60):
        sim = QuarticSim()
        ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[1.9, 1.0], budget=budget)
        assert ex.runs <= budget and ex.runs == 2 * len(sim.points)
        assert max(p[0] for p in sim.points) <= 1.9 + 1e-12
        if ex.polish:
            assert ex.polish_stop in ("budget", "converged")
            assert ex.polish_stop == "converged" or ex.runs + 2 > budget


def test_limits_inside_the_box_are_refused():
    surf, x0, y0 = start()
    with pytest.raises(SpecError, match="limits outside the factor box"):
        excursion(Sim(), ["x1", "x2"], x0, y0, surf, lo=[-0.5, -1.0], hi=[3.0, 1.0])


def test_a_region_slides_inside_the_limits_and_shrinks_only_when_they_are_narrower():
    low, high = region(np.array([2.9, 0.0]), 0.5, np.array([-1.0, -1.0]), np.array([3.0, 1.0]))
    np.testing.assert_allclose(low, [2.0, -0.5])
    np.testing.assert_allclose(high, [3.0, 0.5])
    low, high = region(np.array([0.0]), 2.0, np.array([-1.0]), np.array([1.5]))
    np.testing.assert_allclose([low[0], high[0]], [-1.0, 1.5])


def _record():
    """The planted excursion's record as the study writes it (natural units of a 2-factor study)."""
    from rh_exudyn.files.spec import Factor

    surf, x0, y0 = start()
    ex = excursion(Sim(), ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200)
    factors = (Factor(name="x1", parameter="front.spring.rate", low=18e3, high=22e3, label="front spring",
                      unit="N/mm", display_scale=1e3, limit_high=26e3),
               Factor(name="x2", parameter="rear.spring.rate", low=18e3, high=22e3, label="rear spring",
                      unit="N/mm", display_scale=1e3))
    rec = ex.to_dict(["kerb", "gvm"])
    by = {f.name: f for f in factors}
    nat = lambda c: {n: by[n].display(by[n].natural(v)) for n, v in c.items()}  # noqa: E731
    rec["best"]["natural"], rec["start"]["natural"] = nat(rec["best"]["coded"]), nat(rec["start"]["coded"])
    for p in rec["points"]:
        p["natural"] = nat(p["coded"])
    rec["limits"] = {f.name: {"low": f.display(f.low), "high": f.display(f.limit_high or f.high), "unit": f.unit}
                     for f in factors}
    rec["gain_percent"] = 100.0 * ex.gain / ex.start_value
    return rec, factors


def test_the_flag_and_the_report_say_where_the_study_went_and_why_it_stopped(tmp_path):
    from types import SimpleNamespace

    from rh_exudyn.report import beyond_box as text
    from rh_exudyn.study.beyond_box import flag

    rec, factors = _record()
    f = flag(rec, {"coded": rec["best"]["coded"]}, factors)
    assert f["kind"] == "beyond_box" and f["factors"] == ["x1"]
    # x1 at coded 1.8: 20 + 1.8 x 2 = 23.6 N/mm (the planted optimum, in natural units)
    assert "x1 to 23.6 N/mm" in f["sentence"] and "outside the DOE box" in f["sentence"]
    assert f"{rec['gain']:+.3f}" in f["sentence"]
    study = SimpleNamespace(factors=factors, response="f", criterion="mean")
    lines = "\n".join(text.section(study, rec, text.path_plot(tmp_path, study, rec)))
    assert "23.6" in lines and "inside the explored region" in lines
    assert (tmp_path / text.PATH_PLOT).stat().st_size > 1000


def test_a_value_past_the_box_sits_on_no_bound_of_it():
    from rh_exudyn.study.recommend import bound_side

    assert bound_side(1.0) == "high" and bound_side(-1.0 + 1e-9) == "low"
    assert bound_side(2.5) is None and bound_side(-1.5) is None and bound_side(0.3) is None
