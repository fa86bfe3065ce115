"""The README's description of ``timeseries.csv`` names the columns in the file's order."""

from __future__ import annotations

import re
from pathlib import Path

from rh_exudyn.sim.ride_model import column_names

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_timeseries_column_order_matches_the_file():
    text = README.read_text(encoding="utf-8")
    para = text[text.index("The CSV has these columns:"):]
    para = " ".join(para[:para.index("All values are SI")].split())
    ticks = re.findall(r"`([^`]+)`", para)
    body = [n.strip() for n in ticks[0].split(",")]
    quantities = []
    for tick in ticks[1:]:
        m = re.fullmatch(r"(\w+?)_(?:\*|FL \.\. \w+)", tick)
        if m:
            quantities.append(m.group(1))
    last = [n.strip() for n in ticks[-1].split(",")]
    corners = ("FL", "FR", "RL", "RR")
    described = body + [f"{q}_{c}" for q in quantities for c in corners] + last
    assert described == column_names()
