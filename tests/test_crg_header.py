"""OpenCRG files whose data contradict their own header, unreadable files and holes
beside the driven lines (what CrgRoad reads from a file, checked against the file)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.sim.crg import CrgRoad, surface_info

from crg_files import ramp_grid, write_crg


def _truncate_text(path, keep_rows: int, nv: int):
    """Keep only the first ``keep_rows`` cross sections of an LRFI file's data."""
    text = path.read_text(encoding="ascii")
    head, data = text.split("$" * 80 + "\n")
    per_row = -(-nv // 8)
    records = data.splitlines()[:keep_rows * per_row]
    path.write_text(head + "$" * 80 + "\n" + "\n".join(records) + "\n", encoding="ascii")


def test_truncated_text_file_is_refused(tmp_path):
    """Header u range 0 .. 20 m, data for u = 0 .. 3 m only: the C loader accepts it and
    would evaluate a 3 m surface; the file must be refused naming the contradiction."""
    path = write_crg(tmp_path / "trunc.crg", ramp_grid(21, 9), du=1.0)
    _truncate_text(path, 4, 9)
    with pytest.raises(SpecError, match=r"REFERENCE_LINE_END_U = 20 m but the data section ends at u = 3 m") as exc:
        surface_info(path)
    assert str(path) in str(exc.value)


def test_v_increment_contradicting_v_left_is_refused(tmp_path):
    """9 long sections from v = -1 m at 0.25 m end at v = 1 m; the header saying 0.5 m
    makes the library spread them to v = 3 m (a different surface)."""
    path = write_crg(tmp_path / "inc.crg", ramp_grid(21, 9), dv=0.25)
    text = path.read_text(encoding="ascii").replace("LONG_SECTION_V_INCREMENT = 0.25", "LONG_SECTION_V_INCREMENT = 0.5")
    path.write_text(text, encoding="ascii")
    with pytest.raises(SpecError, match=r"LONG_SECTION_V_LEFT = 1 m but 9 long sections"):
        CrgRoad(str(path)).wheel_profiles(1.5, 1.5)


def test_consistent_file_still_loads(tmp_path):
    """The same grid without the edits loads with the header's ranges (control)."""
    path = write_crg(tmp_path / "ok.crg", ramp_grid(21, 9), dv=0.25)
    info = surface_info(path)
    assert (info.u_min, info.u_max, info.v_min, info.v_max) == (0.0, 20.0, -1.0, 1.0)


def test_unreadable_file_message_is_one_printable_line_with_the_final_reason(tmp_path):
    """4 kB of seeded random bytes: pycrg's message quotes a header line it ignores, raw
    line breaks and control bytes included (4 lines for seed 4), then the final reason;
    the error must be one printable ASCII line ending with that reason (before: cut at
    the first raw line break, control bytes printed raw)."""
    path = tmp_path / "garbage.crg"
    path.write_bytes(np.random.default_rng(4).bytes(4000))
    with pytest.raises(SpecError) as exc:
        surface_info(path)
    text = str(exc.value)
    assert re.fullmatch(r"[ -~]+", text), text  # printable ASCII only, no line break
    assert text.endswith("this file contains no data section.")
