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


def test_wheel_line_exactly_on_a_long_section_beside_a_nan_column(tmp_path):
    """Long sections at v = -1 .. 1 m every 0.25 m, the leftmost (v = 1 m) all NaN; a
    1.5 m track puts the left wheels exactly on the finite section at v = 0.75 m: the
    line never enters the NaN cells, and its heights are that section's, a i + b j with
    j = 7 (ramp_grid's closed form), less the height at u = v = 0 (j = 4) that OpenCRG's
    default modifiers subtract; float32 storage and the 1e-7 nudge: 1e-6 m."""
    z = ramp_grid(21, 9)
    z[:, 8] = np.nan
    path = write_crg(tmp_path / "nancol.crg", z, dv=0.25)
    front, _ = CrgRoad(str(path)).wheel_profiles(1.5, 1.5)
    assert np.allclose(front.z_left, 0.001 * front.x + 0.002 * (7 - 4), rtol=0, atol=1e-6)
    # one centimetre to the left the line runs in the NaN cells: still a hole
    with pytest.raises(SpecError, match="no height"):
        CrgRoad(str(path), v_offset=0.01).wheel_profiles(1.5, 1.5)


def test_section_ending_before_a_hole_cell(tmp_path):
    """A NaN node at u = 10 m under the left line: u_end = 9 m (the cross section before
    the hole's cells) drives no cell holding it; u_end = 9.5 m does (control)."""
    z = ramp_grid(21, 9)
    z[10, 7] = np.nan
    path = write_crg(tmp_path / "hole.crg", z, dv=0.25)
    front, _ = CrgRoad(str(path), u_end=9.0).wheel_profiles(1.5, 1.5)
    assert np.allclose(front.z_left, 0.001 * front.x + 0.002 * (7 - 4), rtol=0, atol=1e-6)
    with pytest.raises(SpecError, match="no height"):
        CrgRoad(str(path), u_end=9.5).wheel_profiles(1.5, 1.5)
    front, _ = CrgRoad(str(path), u_start=11.0).wheel_profiles(1.5, 1.5)  # starting after it
    assert np.all(np.isfinite(front.z_left))
