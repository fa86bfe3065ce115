"""Shared fixtures: the bundled vehicle and scenarios, YAML variants that break one key,
road CSV files and an in-process runner for the command line."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
VEHICLE = REPO / "vehicles" / "compact_hatchback.yaml"
SCENARIOS = REPO / "scenarios"
RIDE_EVENTS = ("belgian_blocks", "cats_eyes", "potholes", "cross_ditch")
BALLASTS = ("kerb_2front", "gvm")

_PART = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def key_parts(key: str) -> list:
    """``"axles.front.damper.rebound.points[2]"`` -> ``["axles", ..., "points", 2]``."""
    parts = [int(idx) if idx else name for name, idx in _PART.findall(key)]
    if not parts:
        raise ValueError(f"empty key path {key!r}")
    return parts


class YamlVariants:
    """Writes copies of a bundled YAML file with exactly one key changed, removed or added.

    The copy is loaded with ``yaml.safe_load``, edited as a dict and written back with
    ``yaml.safe_dump``; it keeps the source file's name (in its own folder under
    ``tmp_path``) so error messages name the same file as for the original.  Key paths
    are dotted with list indices in brackets, as in the loader's messages:
    ``ballasts.gvm.masses[0].mass``.
    """

    def __init__(self, tmp_path: Path):
        self.tmp_path = tmp_path
        self.count = 0

    def _edit(self, src: Path, key: str, action: str, value=None) -> Path:
        data = yaml.safe_load(Path(src).read_text(encoding="utf-8"))
        *parents, last = key_parts(key)
        node = data
        for part in parents:
            node = node[part]  # KeyError/IndexError: the test names a key that is not there
        if action == "change":
            if isinstance(node, dict) and last not in node:
                raise KeyError(f"{key}: not in {src.name}; use add() for a new key")
            node[last] = value
        elif action == "remove":
            del node[last]
        elif action == "add":
            if last in node:
                raise KeyError(f"{key}: already in {src.name}; use change()")
            node[last] = value
        self.count += 1
        folder = self.tmp_path / f"variant{self.count}"
        folder.mkdir()
        out = folder / Path(src).name
        out.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
        return out

    def change(self, key: str, value, src: Path = VEHICLE) -> Path:
        """Copy of ``src`` with the existing ``key`` set to ``value``."""
        return self._edit(src, key, "change", value)

    def remove(self, key: str, src: Path = VEHICLE) -> Path:
        """Copy of ``src`` without ``key``."""
        return self._edit(src, key, "remove")

    def add(self, key: str, value, src: Path = VEHICLE) -> Path:
        """Copy of ``src`` with the new ``key`` (a typo, an unsupported option)."""
        return self._edit(src, key, "add", value)


@pytest.fixture
def vehicle_path() -> Path:
    """The bundled vehicle file."""
    return VEHICLE


@pytest.fixture
def scenario_path():
    """``scenario_path("cats_eyes")``: path of a bundled scenario file."""
    return lambda name: SCENARIOS / f"{name}.yaml"


@pytest.fixture
def variants(tmp_path) -> YamlVariants:
    """Modified copies of the bundled vehicle (default) or of any scenario file."""
    return YamlVariants(tmp_path)


@pytest.fixture
def write_csv(tmp_path):
    """``write_csv("road.csv", rows, header="x,z_left,z_right")`` -> path of the file."""

    def write(name: str, rows, header: str = "x,z_left,z_right") -> Path:
        path = tmp_path / name
        lines = [header] + [",".join(str(v) for v in row) for row in rows]
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path

    return write


@pytest.fixture
def cli(capsys):
    """Run ``rh-exudyn ARGS...`` in-process: returns ``(exit_code, stdout, stderr)``.

    argparse usage errors (``SystemExit``) are turned into their exit code; any other
    exception propagates and fails the test (the CLI must never show a traceback).
    """
    from rh_exudyn.cli import main

    def run(*argv) -> tuple[int, str, str]:
        capsys.readouterr()
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out, err = capsys.readouterr()
        return code, out, err

    return run


def assert_one_line_error(err: str, *fragments: str) -> str:
    """stderr is exactly one line, without a traceback, containing every fragment."""
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}:\n{err}"
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} not in {lines[0]!r}"
    return lines[0]


def set_key(data: dict, key: str, value) -> dict:
    """Set ``key`` (dotted, list indices as numbers: ``ballasts.gvm.masses.0.mass``) in ``data``."""
    *parents, last = key.split(".")
    node = data
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return data


@pytest.fixture
def ctrl_c_raises():
    """Ctrl-C raises KeyboardInterrupt in the test whatever an earlier test in this worker process
    left as the SIGINT handler (a handler that ignores it would make an interrupt test pass nothing)."""
    import signal

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
