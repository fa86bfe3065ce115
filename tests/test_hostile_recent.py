"""Failing reproducers from a hostile review of the recent changes (road argument
checks, the frequency-response type, the lazy numpy of the file layer, the command
line's messages).  Each test states what the tool should do; none simulates."""

from __future__ import annotations

import copy
import math
import pickle
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rh_exudyn.errors import SpecError
from rh_exudyn.files.bundled import locate
from rh_exudyn.files.roads import MAX_ROAD_SAMPLES
from rh_exudyn.lazy import LazyModule
from rh_exudyn.sim import road

sys.path.insert(0, str(Path(__file__).resolve().parent))
from crg_files import ramp_grid, write_crg  # noqa: E402

SRC = Path(__file__).resolve().parents[1] / "src"


def _cli(*argv: str, cwd=None) -> subprocess.CompletedProcess:
    env = {"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "rh_exudyn", *argv], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=120)


# --------------------------------------------------------------------------------------
# road generators: the size limit and a road with nothing on it
# --------------------------------------------------------------------------------------

def test_belgian_blocks_size_limit_counts_the_blocks_not_only_length_over_dx():
    """check_road_size counts (lead_in + length + run_out) / dx, but every block edge is an
    exact sample: 0.1 mm blocks on 200 m give 4 million samples, twice MAX_ROAD_SAMPLES,
    with no error (a typo '0.15 mm' for '0.15 m' is the realistic way in)."""
    try:
        profile = road.belgian_blocks(length=200.0, seed=1, block_length=1e-4, chamfer=1e-5)
    except SpecError:
        return
    assert len(profile.x) <= MAX_ROAD_SAMPLES, f"{len(profile.x)} samples, the limit is {MAX_ROAD_SAMPLES}"


def test_belgian_blocks_absurd_block_length_is_an_input_error_not_numpy_valueerror():
    """block_length=1e-300 passes the declaration (> 0) and the size check, then numpy
    raises ValueError('Maximum allowed dimension exceeded'): a traceback, not a SpecError."""
    with pytest.raises(SpecError):
        road.belgian_blocks(length=10.0, seed=1, block_length=1e-300, chamfer=1e-301)


def test_iso8608_section_shorter_than_every_harmonic_is_refused_not_a_flat_road():
    """A class C 'random road' of length 0.1 m has no harmonic in [n_min, n_max]
    (dn = 10 cycles/m > n_max): the generator returns a perfectly flat road
    (meta n_harmonics 0) with no error.  A typo 'length: 100 mm' gives a flat road with
    exit 0."""
    try:
        profile = road.iso8608(road_class="C", length=0.1, seed=1)
    except SpecError:
        return
    assert profile.meta["n_harmonics"] > 0 and abs(profile.z_left).max() > 0, \
        "an ISO 8608 road with no harmonic (flat) was generated without an error"


# --------------------------------------------------------------------------------------
# frequency response of a car unstable at the test speed
# --------------------------------------------------------------------------------------

def _oversteering_car(tmp_path: Path, rear_scale: float = 0.4) -> Path:
    """The bundled hatchback with its rear cornering stiffness scaled: at 0.4 it oversteers
    (K = -1.9 / -4.0 deg/g) and 100 km/h is above its critical speed (67 km/h at gvm)."""
    data = yaml.safe_load(Path(locate("compact_hatchback", "vehicle")).read_text())
    cs = data["axles"]["rear"]["tyre"]["cornering_stiffness"]
    cs["values"] = [[v * rear_scale for v in row] for row in cs["values"]]
    path = tmp_path / "oversteer.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize("ballast", ["kerb_2front", "gvm"])
def test_unstable_car_has_no_lateral_accel_bandwidth_or_null_gain(tmp_path, ballast):
    """Above the critical speed the yaw-roll model is unstable: the yaw-rate bandwidth,
    gains and phases are NaN 'the linear yaw_roll model is unstable ...', and the NaN note
    of lateral_accel_bandwidth_hz itself lists 'or the model is unstable at the test
    speed'; yet the selected (yaw_roll) lateral-acceleration bandwidth (0.012 / 0.152 Hz)
    and null-gain frequency (1.03 / 1.00 Hz) are numbers with no note, and the targets
    score them."""
    from rh_exudyn.files.io import load_vehicle
    from rh_exudyn.metrics.handling import handling_metrics

    hm = handling_metrics(load_vehicle(_oversteering_car(tmp_path)), ballast)
    assert math.isnan(hm.transient["yaw_rate_bandwidth_hz"])  # the model knows it is unstable
    assert math.isnan(hm.lateral_accel_bandwidth_hz), hm.lateral_accel_bandwidth_hz
    assert math.isnan(hm.null_gain_frequency_hz), hm.null_gain_frequency_hz
    assert "lateral_accel_bandwidth_hz" in hm.notes and "null_gain_frequency_hz" in hm.notes


# --------------------------------------------------------------------------------------
# lazy numpy: a LazyModule copied or unpickled
# --------------------------------------------------------------------------------------

def test_lazy_module_copy_does_not_recurse():
    """copy.copy builds the copy without __init__; its first attribute lookup (even of
    the slot _module) goes through __getattr__, which reads self._module: RecursionError."""
    lazy = LazyModule("json")
    clone = copy.copy(lazy)
    assert clone.dumps([1]) == "[1]"


def test_lazy_module_pickle_round_trip_does_not_recurse():
    """pickle.dumps of a LazyModule works (its slots), pickle.loads recurses."""
    lazy = LazyModule("json")
    clone = pickle.loads(pickle.dumps(lazy))
    assert clone.dumps([1]) == "[1]"


# --------------------------------------------------------------------------------------
# the command line's messages
# --------------------------------------------------------------------------------------

def test_crg_option_range_error_does_not_suggest_a_unit_the_option_refuses(tmp_path):
    """`ride VEHICLE --road-crg F --v-offset 101` says "a number without a unit is read as m;
    write e.g. '101.0 mm'", but --v-offset is an argparse float: '101.0 mm' is then
    "invalid float value".  The hint of a file's key is not the command line's."""
    crg = write_crg(tmp_path / "r.crg", ramp_grid(nu=201, nv=9), du=0.5)
    out = _cli("ride", "compact_hatchback", "--road-crg", str(crg), "--speed", "30", "--duration", "0.06",
               "--v-offset", "101")
    assert out.returncode == 2
    hint = re.search(r"write e\.g\. '([^']+)'", out.stderr)
    if hint is None:
        return
    followed = _cli("ride", "compact_hatchback", "--road-crg", str(crg), "--speed", "30", "--duration", "0.06",
                    "--v-offset", hint.group(1))
    assert "invalid float value" not in followed.stderr, (out.stderr, followed.stderr)


def test_unrecognised_argument_error_names_the_command():
    """Every error reads 'rh-exudyn COMMAND: error: ...'; an extra argument after a
    command's own reads 'rh-exudyn: error: unrecognized arguments: extra'."""
    out = _cli("schema", "vehicle", "extra")
    assert out.returncode == 2
    assert out.stderr.startswith("rh-exudyn schema: error:"), out.stderr


# --------------------------------------------------------------------------------------
# renamed study-file keys read from Python
# --------------------------------------------------------------------------------------

def test_renamed_key_warning_reaches_a_library_user_like_other_input_warnings(tmp_path):
    """RenamedKeyWarning is 'meant for whoever wrote the file' (rh_exudyn.deprecation), but it
    is a DeprecationWarning raised inside rh_exudyn, which Python's default filters ignore
    outside __main__: a script calling read_study on a file with optimisation.robust sees
    nothing (the key silently stops working next release), while a positive grading weight,
    a plain InputWarning, is shown under the same default filters."""
    study = Path(__file__).resolve().parent / "data" / "mini" / "study.yaml"
    text = study.read_text() + "optimisation: {robust: worst}\n"
    path = tmp_path / "study.yaml"
    path.write_text(text)
    for name in ("belgian_blocks", "cats_eyes", "single_sided_waves", "potholes", "cross_ditch"):
        (tmp_path / f"{name}.yaml").write_text((study.parent / f"{name}.yaml").read_text())
    script = ("from rh_exudyn.files.study import read_study\n"
              f"s = read_study({str(path)!r})\n"
              "assert s.criterion == 'worst'\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "deprecated name of optimisation.criterion" in out.stderr, repr(out.stderr)
