"""Hostile review of the move past the box and its compass search (``optimisation.excursion_budget``).

Each test is a reproducer of a finding and fails on the code it was written against.  The
planted-function tests call :func:`rh_exudyn.study.excursion.excursion` directly; the study
tests run the whole pipeline on the mini study's events with the vehicle evaluation replaced
by a planted function of the factors (``evaluate_ballast``: no simulation, a second or two),
so the factors still reach the vehicle through :func:`rh_exudyn.study.factors.apply` and the
tyre checks, and every batch, folder and record is the real one.  One slow test repeats the
tyre-pressure case on the real simulation.
"""

import itertools
import signal
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.study.excursion import excursion
from rh_exudyn.study.optimise import maximise
from rh_exudyn.study.rsm import fit_surface
from test_excursion import QuarticSim, quartic, start

MINI = Path(__file__).resolve().parent / "data" / "mini"
L = 2  # noise levels of the planted functions


class Recorder:
    """A planted simulator that records every point it is asked for, with its purpose."""

    def __init__(self, f, fail=None):
        self.f, self.fail, self.calls = f, fail, []

    def __call__(self, points, purpose):
        pts = np.atleast_2d(points)
        self.calls.extend((purpose, p.copy()) for p in pts)
        y = np.column_stack([self.f(pts, -1.0), self.f(pts, 1.0)])
        if self.fail is not None:
            y[self.fail(pts)] = np.nan
        return y

    def points(self, purpose=None):
        return [p for k, p in self.calls if purpose is None or k == purpose]


def _quartic_start():
    surf, x0, _ = start()
    return surf, x0, np.array([quartic(x0, -1.0)[0], quartic(x0, 1.0)[0]])


class _Timeout(Exception):
    pass


def _with_alarm(seconds, fn):
    """fn() or _Timeout after ``seconds`` (the compass search is pure Python: SIGALRM interrupts it)."""
    def handler(signum, frame):
        raise _Timeout(f"no return within {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.alarm(seconds)
    try:
        return fn()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# ------------------------------------------------------------------ the budget the ascent leaves


def test_the_budget_a_local_design_cannot_use_goes_to_the_polish():
    # budget 16: three path steps (6 runs), then the local design (9 points, the path's two among them, so 14
    # runs, + the confirmation's 2) does not fit; 10 runs are left, 5 polls' worth: they go to the polish
    # (before, it was "skipped": "nothing was left to polish (the ascent simulated nothing or spent the budget)")
    surf, x0, y0 = _quartic_start()
    ex = excursion(QuarticSim(), ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=16)
    assert ex.stop == "budget" and ex.runs - ex.polish_runs == 6
    left = ex.budget - ex.runs
    assert ex.polish_stop != "skipped", f"{left} runs of {ex.budget} left unspent; the polish was skipped"
    assert ex.polish_runs > 0 and ex.runs <= ex.budget


# ------------------------------------------------------------------ absurd polish steps


def test_a_polish_min_step_below_1e_12_ends():
    # was accepted by the check (0 < min <= step) but `step / 2 < min_step - 1e-12` was never true: the step
    # halved to 0.0 and the loop polled nothing, forever. A step below the excursion's resolution
    # (ON_BOUND, 1e-6 coded) is now refused, and one just above it ends.
    surf, x0, y0 = _quartic_start()

    def run(min_step):
        return excursion(QuarticSim(), ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200,
                         polish_min_step=min_step)

    with pytest.raises(SpecError, match="polish_min_step"):
        _with_alarm(5, lambda: run(1e-13))
    ex = _with_alarm(5, lambda: run(2e-6))
    assert ex.polish_stop in ("converged", "budget")


def test_an_infinite_polish_step_is_refused_or_ends():
    # polish_step = inf passes the check; inf / 2 is inf, so the step never reaches polish_min_step and,
    # once every clipped poll is known, nothing is simulated again: the search never returns
    surf, x0, y0 = _quartic_start()

    def run():
        try:
            return excursion(QuarticSim(), ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0],
                             budget=200, polish_step=float("inf"))
        except SpecError:
            return None  # refused: fine

    ex = _with_alarm(5, run)
    assert ex is None or ex.polish_stop in ("converged", "budget")


# ------------------------------------------------------------------ the limits, to the digit


def test_no_point_is_simulated_past_a_limit_of_more_than_nine_decimals():
    # the points are clipped to the limits and then rounded to 1e-9 (_snap): a limit of coded 5/3
    # (for example 27.6 .. 32.4 psi with a 34 psi limit) rounds up to 1.666666667, past it
    surf, x0, y0 = _quartic_start()
    lo, hi = np.array([-1.0, -1.0]), np.array([5.0 / 3.0, 1.0])
    sim = Recorder(quartic)
    excursion(sim, ["x1", "x2"], x0, y0, surf, lo=lo, hi=hi, budget=400)
    past = {}
    for purpose in ("path", "confirm", "poll"):
        pts = np.array(sim.points(purpose))
        assert len(pts), purpose
        out = pts[np.any(pts > hi, axis=1) | np.any(pts < lo, axis=1)]
        if len(out):
            past[purpose] = [tuple(float(v) for v in p) for p in out]
    assert not past, f"simulated past the limits {hi.tolist()}: {past}"


# ------------------------------------------------------------------ simulated once


def test_the_ascent_simulates_no_point_twice():
    # the local design's centre is the best path point and its faces along the path are the path's
    # other points: test_excursion's own planted case simulates (1.5, 0.3), (2.0, 0.3) and (2.5, 0.3)
    # twice (6 of its 50 runs); the polish checks what was simulated, the ascent does not
    from test_excursion import Sim

    surf, x0, y0 = start()

    class Rec(Sim):
        def __init__(self):
            super().__init__()
            self.calls = []

        def __call__(self, points, purpose):
            self.calls.extend((purpose, tuple(np.round(p, 9))) for p in np.atleast_2d(points))
            return super().__call__(points, purpose)

    sim = Rec()
    excursion(sim, ["x1", "x2"], x0, y0, surf, lo=[-1.0, -1.0], hi=[3.0, 1.0], budget=200)
    seen, twice = {}, []
    for purpose, p in sim.calls:
        if p in seen:
            twice.append((tuple(float(v) for v in p), seen[p], purpose))
        seen.setdefault(p, purpose)
    assert not twice, f"simulated twice (point, first as, again as): {twice}"


# ------------------------------------------------------------------ the best point, found again


def _corner():
    """A planted function whose best feasible point is the corner (7/3, 5/3) of limits that are no
    multiples of 1e-9: the local design simulates that corner; the local quadratic misses it (the
    quartic term), and the polish takes the corner from the design's records without simulating it."""
    c = np.array([2.5, 2.5])

    def f(x, noise):
        x = np.atleast_2d(x)
        return 8 - (x[:, 0] - c[0]) ** 2 - 0.5 * (x[:, 0] - c[0]) ** 4 - (x[:, 1] - c[1]) ** 2 + 0.1 * noise * x[:, 1]

    pts = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=2)))
    X = np.vstack([np.column_stack([pts, np.full(len(pts), v)]) for v in (-1.0, 1.0)])
    surf = fit_surface((X, f(X[:, :2], X[:, 2])), "f", ["x1", "x2", "ballast"], alpha=0.05)
    opt = maximise(surf, "ballast")
    x0 = np.array([opt.coded["x1"], opt.coded["x2"]])
    y0 = np.array([f(x0, -1.0)[0], f(x0, 1.0)[0]])
    return f, surf, x0, y0, [-4.0 / 3.0, -4.0 / 3.0], [7.0 / 3.0, 5.0 / 3.0]


def test_the_best_point_is_a_simulated_point_to_the_digit():
    # the study finds the best point's responses by matching it to a simulated point within 1e-12
    # (study.beyond_box); here the best is the design's corner, reported rounded to 1e-9
    # (2.333333333, 1.666666667) while it was simulated at (7/3, 5/3): no simulated point matches
    f, surf, x0, y0, lo, hi = _corner()
    sim = Recorder(f)
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=lo, hi=hi, budget=200)
    assert ex.gain > 0
    assert any(np.allclose(p, ex.best_point, atol=1e-12, rtol=0.0) for p in sim.points()), (
        f"best {ex.best_point} is no simulated point")
    assert np.all(np.asarray(ex.best_point) <= np.asarray(hi)), f"best {ex.best_point} past the limits {hi}"


def test_every_poll_of_the_record_was_simulated_as_a_poll():
    # the record's polish says 5 polls (1 improved) and 8 runs: one "poll" is the local design's corner
    # taken from its records, not a simulation (the report then says "each poll simulated at every
    # noise level")
    f, surf, x0, y0, lo, hi = _corner()
    sim = Recorder(f)
    ex = excursion(sim, ["x1", "x2"], x0, y0, surf, lo=lo, hi=hi, budget=200)
    polled = sim.points("poll")
    assert ex.polish_runs == L * len(polled)
    rec = ex.to_dict(["kerb", "gvm"])
    assert rec["polish"]["polls"] * L == rec["polish"]["runs"], rec["polish"]


# ------------------------------------------------------------------ whole studies on a planted car


def _planted_study(tmp_path, monkeypatch, factors, fake, budget=200, design=None):
    """The mini study's events and vehicle with ``factors``, the evaluation replaced by ``fake``."""
    import rh_exudyn.study.evaluate as evaluate

    monkeypatch.setattr(evaluate, "evaluate_ballast", fake)
    raw = yaml.safe_load((MINI / "study.yaml").read_text())
    raw["events"] = [str(MINI / e) for e in raw["events"]]
    raw["factors"] = factors
    if design:
        raw["design"] = design
    raw["optimisation"] = {"excursion_budget": budget}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def _responses(f):
    return SimpleNamespace(responses=lambda: {"f_optimisation": f, "f_ride": f, "f_handling": f})


def _run(path, out):
    from rh_exudyn.study.pipeline import load_study, run_study

    return run_study(load_study(path), out, executor="serial", quiet=True, refine_rounds=0, analyses=False)


def test_the_study_recommends_the_best_point_it_found_past_the_box(tmp_path, monkeypatch):
    # _corner's function on two springs (box 18 .. 24 N/mm, limits 17 .. 28 and 17 .. 26: coded 7/3 and
    # 5/3): the move past the box simulates 7.277 at the limits' corner and study.json -> beyond_box
    # says so, but its responses are not found again (best_responses None), so the candidate
    # "beyond the box" is dropped and the study recommends the surface optimum, simulated 0.969
    from rh_exudyn.study.factors import get_parameter

    def fake(vehicle, ballast, events, grading, targets, handling_mode="analytic"):
        c1 = (get_parameter(vehicle, "front.spring.rate") / 1e3 - 21.0) / 3.0
        c2 = (get_parameter(vehicle, "rear.spring.rate") / 1e3 - 21.0) / 3.0
        noise = -1.0 if ballast == "kerb_2front" else 1.0
        return _responses(8 - (c1 - 2.5) ** 2 - 0.5 * (c1 - 2.5) ** 4 - (c2 - 2.5) ** 2 + 0.1 * noise * c2)

    path = _planted_study(tmp_path, monkeypatch, [
        {"name": "x1", "parameter": "front.spring.rate", "low": "18 N/mm", "high": "24 N/mm",
         "limits": ["17 N/mm", "28 N/mm"]},
        {"name": "x2", "parameter": "rear.spring.rate", "low": "18 N/mm", "high": "24 N/mm",
         "limits": ["17 N/mm", "26 N/mm"]}], fake, design={"type": "face_centred_composite", "seed": 3})
    res = _run(path, tmp_path / "out")
    best = res.beyond_box.record["best"]["value"]
    stages = {c["stage"]: c["simulated"]["value"] for c in res.recommendation["candidates"]}
    assert "beyond the box" in stages, f"beyond the box simulated {best:.3f}; the candidates: {stages}"
    assert res.recommendation["stage"] == "beyond the box"


def _springs_and_rear_pressure(low, high):
    return [{"name": "x2", "parameter": "front.spring.rate", "low": "18 N/mm", "high": "22 N/mm",
             "limits": ["14 N/mm", "30 N/mm"]},
            {"name": "x6", "parameter": "rear.tyre.pressure", "low": low, "high": high,
             "limits": ["26 psi", "34 psi"]}]


def test_tyre_pressure_limits_at_the_tyre_tables_edges_are_simulated(tmp_path, monkeypatch):
    # 30 psi +- 8 % (27.6 .. 32.4 psi) with the limits at the tyre tables' edges, 26 and 34 psi: the
    # study file is accepted (the limits lie inside the tables), but the path clipped to 26 psi is
    # rounded to coded -1.666666667, 26 psi less 8e-10 psi: both runs fail ("inflation pressure 26 psi
    # lies outside the radial_stiffness table (26 .. 34 psi)") and the study ends with a
    # SimulationError after its whole design
    from rh_exudyn.study.factors import get_parameter
    from rh_exudyn.units import UNITS

    psi = UNITS["pressure"]["psi"]

    def fake(vehicle, ballast, events, grading, targets, handling_mode="analytic"):
        k = get_parameter(vehicle, "front.spring.rate") / 1e3
        p = get_parameter(vehicle, "rear.tyre.pressure") / psi
        return _responses(8 - 0.01 * (k - 27) ** 2 - 0.05 * (p - 20) ** 2 + (0.1 if ballast == "gvm" else 0.0))

    path = _planted_study(tmp_path, monkeypatch, _springs_and_rear_pressure("27.6 psi", "32.4 psi"), fake,
                          budget=60)
    res = _run(path, tmp_path / "out")  # SimulationError: every run of the batch failed
    rec = res.beyond_box.record
    assert rec["failed"] == 0
    assert min(p["coded"]["x6"] for p in rec["points"]) >= -5.0 / 3.0 - 1e-15


def test_a_poll_that_fails_at_every_ballast_does_not_end_the_study(tmp_path, monkeypatch):
    # the excursion takes a failed run as NaN and the polish steps past it (test_excursion), but in
    # the study a poll is a batch of one point at both ballasts, and a batch whose every run failed
    # raises SimulationError: one failing car among the polls ends the whole study (exit 3)
    from rh_exudyn.study.factors import get_parameter

    def fake(vehicle, ballast, events, grading, targets, handling_mode="analytic"):
        k = get_parameter(vehicle, "front.spring.rate") / 1e3  # coded (k - 20) / 2
        c2 = (get_parameter(vehicle, "rear.spring.rate") / 1e3 - 20.0) / 2.0
        if 24.3 < k < 24.7:  # coded 2.15 .. 2.35: only the polls of step 0.25 reach it
            raise SimulationError("planted failure of this car")
        c1 = (k - 20.0) / 2.0
        return _responses(8 - (c1 - 2.0) ** 2 - (c2 - 0.2) ** 2 + (0.1 if ballast == "gvm" else 0.0))

    path = _planted_study(tmp_path, monkeypatch, [
        {"name": "x1", "parameter": "front.spring.rate", "low": "18 N/mm", "high": "22 N/mm",
         "limits": ["14 N/mm", "30 N/mm"]},
        {"name": "x2", "parameter": "rear.spring.rate", "low": "18 N/mm", "high": "22 N/mm"}], fake,
        design={"type": "face_centred_composite", "seed": 3})
    res = _run(path, tmp_path / "out")
    rec = res.beyond_box.record
    assert rec["polish"]["polls"] > 0
    assert rec["failed"] >= 2  # the failed poll is counted, the study goes on


@pytest.mark.slow
def test_tyre_pressure_limits_at_the_tables_edges_on_the_real_simulation(tmp_path):
    """The tyre-pressure case end to end on the simulation (about 40 s)."""
    from rh_exudyn.cli import main

    raw = yaml.safe_load((MINI / "study.yaml").read_text())
    raw["events"] = [str(MINI / e) for e in raw["events"]]
    raw["factors"] = _springs_and_rear_pressure("27.6 psi", "32.4 psi") + [
        {"name": "x5", "parameter": "front.tyre.pressure", "low": "27.6 psi", "high": "32.4 psi",
         "limits": ["26 psi", "34 psi"]}]
    raw["optimisation"] = {"excursion_budget": 60}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    assert main(["study", str(path), "--out", str(tmp_path / "out"), "--executor", "serial", "--quiet",
                 "--no-plots", "--refine", "0", "--no-analyses"]) == 0
