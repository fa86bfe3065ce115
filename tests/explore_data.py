"""A results folder of planted responses for the explorer, `predict` and report.html tests
(no simulation: the surfaces are fitted by the study's own code to planted polynomials).

The study is the mini study with x2's box moved to 21 .. 25 N/mm, so that the car's own
front spring (20 N/mm, tests/data/mini's vehicle) lies below the box (coded -1.5).  The
design is a face-centred composite (2^3 corners, 6 axial points, a centre) crossed with
both ballasts.  Each response is a planted quadratic in coded units, with a small seeded
noise (sd NOISE) so that the elimination has residual degrees of freedom.
"""

from __future__ import annotations

import csv
import itertools
import json
from pathlib import Path

import numpy as np
import yaml

from rh_exudyn.study import results

DATA = Path(__file__).resolve().parent / "data" / "mini"
NAMES = ("x2", "x4", "x7")
LEVELS = ("kerb_2front", "gvm")  # coded -1, +1
NOISE = 1e-3
#: display-unit boxes of the planted study (x2 moved so the car lies outside)
BOX = {"x2": (21.0, 25.0), "x4": (18.0, 22.0), "x7": (-20.0, 20.0)}
CAR = {"x2": 20.0, "x4": 20.0, "x7": 0.0}  # the vehicle file's own values, display units


def planted(response: str, coded: dict[str, float], b: float) -> float:
    """The noise-free planted value of ``response`` at coded point ``coded`` and noise ``b``:
    a quadratic whose coefficients are drawn from the response's name (one per response)."""
    rng = np.random.default_rng(sum(ord(c) for c in response))
    c = rng.uniform(0.2, 1.0, size=9) * rng.choice([-1.0, 1.0], size=9)
    x2, x4, x7 = coded["x2"], coded["x4"], coded["x7"]
    return float(5.0 + c[0] * x2 + c[1] * x4 + c[2] * x7 + c[3] * b + c[4] * x2 * x4 + c[5] * x4 * b
                 + c[6] * x7 * b + c[7] * x2 ** 2 + c[8] * x7 ** 2)


def coded_of(name: str, display_value: float) -> float:
    """Display value -> coded, from the planted box (display units are linear in SI)."""
    lo, hi = BOX[name]
    return (display_value - 0.5 * (lo + hi)) / (0.5 * (hi - lo))


def study_file(folder: Path) -> Path:
    raw = yaml.safe_load((DATA / "study.yaml").read_text())
    raw["events"] = [str((DATA / e).resolve()) for e in raw["events"]]
    raw["factors"][0]["low"], raw["factors"][0]["high"] = "21 N/mm", "25 N/mm"
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


RESPONSES = ("f_optimisation", "f_ride", "f_handling", "grade_harshness", "grade_absorption",
             "score_roll_gradient_deg_per_g", "score_understeer_gradient_deg_per_g")


def results_folder(root: Path) -> Path:
    """``root/results``: results.csv (planted responses) and a manifest naming the planted study."""
    from rh_exudyn.study.batch import input_hashes
    from rh_exudyn.study.pipeline import load_study

    root.mkdir(parents=True, exist_ok=True)
    study = load_study(study_file(root))
    folder = root / "results"
    folder.mkdir()
    points = [p for p in itertools.product((-1.0, 0.0, 1.0), repeat=3)
              if sum(v != 0 for v in p) in (0, 1, 3)]  # corners, axial points, centre
    rng = np.random.default_rng(11)
    header = results.header(study.factors, study.noise_name, RESPONSES)
    rows, rid = [], 1
    for j, level in enumerate(LEVELS):
        b = -1.0 if j == 0 else 1.0
        for p in points:
            coded = dict(zip(NAMES, p))
            row = {"run_id": rid, "std_order": rid, "ballast": level, "coded_ballast": b, "status": "ok",
                   "error": "", "wall_time": 0.0}
            for f in study.factors:
                row[results.CODED_PREFIX + f.name] = coded[f.name]
                row[results.display_column(f)] = repr(f.display(f.natural(coded[f.name])))
            for r in RESPONSES:
                row[r] = repr(planted(r, coded, b) + rng.normal(0.0, NOISE))
            rows.append(row)
            rid += 1
    with open(folder / "results.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header)
        w.writeheader()
        w.writerows(rows)
    (folder / "manifest.json").write_text(json.dumps({"inputs": input_hashes(study.inputs())}))
    return folder
