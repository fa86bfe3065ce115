"""``ride --plot DIR``: one PNG per group, written whole; lift-off intervals; output
folders with normal permissions."""

from __future__ import annotations

import os
import struct

import numpy as np

from rh_exudyn.cli import main
from rh_exudyn.cli._common import atomic_output_dir
from rh_exudyn.report import ride as ride_report


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_ride_plot_writes_every_figure(tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["ride", "compact_hatchback", "potholes", "--ballast", "gvm", "--duration", "1.0",
                 "--plot", str(out)]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in out.iterdir()) == sorted(ride_report.FIGURES)
    for name in ride_report.FIGURES:
        width, height = _png_size(out / name)
        assert width >= 1000 and height >= 500, name  # 110 dpi, 10-11 in wide


def test_failed_run_writes_no_plot(tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["ride", "compact_hatchback", "--road-csv", str(tmp_path / "missing.csv"), "--speed", "50",
                 "--plot", str(out)]) == 2
    capsys.readouterr()
    assert not out.exists()


def test_liftoff_intervals():
    t = np.arange(10) * 0.1
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 0, 1, 1], bool)
    # each sample covers half a step either side
    got = ride_report._intervals(mask, t)
    np.testing.assert_allclose(got, [(0.05, 0.25), (0.45, 0.55), (0.75, 0.95)], rtol=0, atol=1e-12)
    assert ride_report._intervals(np.zeros(10, bool), t) == []


def test_output_folders_get_normal_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        with atomic_output_dir(tmp_path / "new") as tmp:
            (tmp / "a.txt").write_text("x")
            assert os.stat(tmp).st_mode & 0o777 == 0o755
        assert os.stat(tmp_path / "new").st_mode & 0o777 == 0o755  # was 0o700 with mkdtemp
    finally:
        os.umask(umask)


def test_travel_legend_is_outside_the_axes(tmp_path, monkeypatch):
    """The travel figure's legend sits below the four axes and overlaps none of them
    (inside the first axes it covered the travel peak)."""
    from rh_exudyn.files.io import load_scenario, load_vehicle
    from rh_exudyn.sim import simulation

    ride = simulation.run(load_vehicle("compact_hatchback"), load_scenario("potholes"), duration=0.3)
    saved = {}
    real_save = ride_report._save

    def keep(fig, path, rect=None):
        saved["fig"] = fig
        return real_save(fig, path, rect=rect)

    monkeypatch.setattr(ride_report, "_save", keep)
    ride_report.travel_figure(ride, tmp_path / "travel.png")
    fig = saved["fig"]
    renderer = fig.canvas.get_renderer()
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in fig.axes)
    box = fig.legends[0].get_window_extent(renderer)
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent(renderer))
