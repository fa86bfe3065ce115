"""The docs and the README cannot drift from the code.

* Every dotted ``rh_exudyn.*`` name they mention imports: a module, or an attribute of the
  longest importable module prefix (``rh_exudyn.files.io.load_vehicle``).
* Every CLI default they state next to an option (`` `--confirm N` (default 5) ``) is that
  option's argparse default, for the command the text is about (the only command with the
  option, or the nearest ``rh-exudyn CMD`` before it when several commands disagree).
"""

from __future__ import annotations

import argparse
import importlib
import re
from pathlib import Path

import pytest

from rh_exudyn.cli import COMMANDS, build_parser

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
NAME = re.compile(r"\brh_exudyn(?:\.[A-Za-z_][A-Za-z_0-9]*)+")
# `--opt`, `--opt ARG` or `rh-exudyn CMD --opt ARG` in backticks, then within the same
# clause "(default X"
DEFAULT = re.compile(r"`(?:rh-exudyn ([a-z][a-z-]*) )?(--[a-z][a-z0-9-]*)(?: [^`]*)?`[^`.;]{0,60}?"
                     r"\(default:? ([^;,)\s]+)")


def _texts() -> dict[str, str]:
    return {str(p.relative_to(ROOT)): p.read_text(encoding="utf-8") for p in FILES}


def _names() -> list[tuple[str, str]]:
    return sorted({(where, m.group(0).rstrip(".")) for where, text in _texts().items()
                   for m in NAME.finditer(text)})


def resolves(dotted: str) -> bool:
    """True if ``dotted`` is a module or an attribute chain of one."""
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:n]))
        except ModuleNotFoundError:
            continue
        for attr in parts[n:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def test_the_docs_mention_module_names_at_all():
    assert len(_names()) >= 20  # the check below is not vacuous


@pytest.mark.parametrize("where, dotted", _names())
def test_every_documented_dotted_name_imports(where, dotted):
    assert resolves(dotted), f"{where}: `{dotted}` is neither a module nor a module attribute"


def test_the_resolver_refuses_stale_names():
    assert resolves("rh_exudyn.sim.linear") and resolves("rh_exudyn.files.io.load_vehicle")
    assert not resolves("rh_exudyn.comfort") and not resolves("rh_exudyn.files.io.no_such_loader")


def _option_defaults() -> dict[str, dict[str, object]]:
    """--option -> {command: argparse default}."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001
    out: dict[str, dict[str, object]] = {}
    for command, p in sub.choices.items():
        for action in p._actions:  # noqa: SLF001
            for opt in action.option_strings:
                if opt.startswith("--"):
                    out.setdefault(opt, {})[command] = action.default
    return out


def _same(documented: str, default) -> bool:
    if isinstance(default, bool) or default is None:
        return documented.lower() in {str(default).lower(), "off" if default in (False, None) else "on"}
    try:
        return float(documented) == float(default)
    except (TypeError, ValueError):
        return documented.strip("`'\"") == str(default)


def _documented_defaults() -> list[tuple[str, str, str, str | None]]:
    """(file, option, documented default, nearest preceding `rh-exudyn CMD`)."""
    found = []
    for where, text in _texts().items():
        flat = " ".join(text.split())
        for m in DEFAULT.finditer(flat):
            before = re.findall(r"rh-exudyn ([a-z][a-z-]*)", flat[:m.start()])
            near = m.group(1) or next((c for c in reversed(before) if c in COMMANDS), None)
            found.append((where, m.group(2), m.group(3), near))
    return found


def test_the_docs_state_cli_defaults_at_all():
    assert len(_documented_defaults()) >= 3


@pytest.mark.parametrize("where, option, documented, near", _documented_defaults())
def test_every_documented_cli_default_is_the_commands_default(where, option, documented, near):
    defaults = _option_defaults()
    assert option in defaults, f"{where}: `{option}` is an option of no command"
    by_command = defaults[option]
    if near in by_command and re.search(rf"`rh-exudyn {near} {option}", " ".join(Path(ROOT / where).read_text().split())):
        by_command = {near: by_command[near]}  # the text names the command with the option
    if len({repr(v) for v in by_command.values()}) > 1:
        assert near in by_command, (f"{where}: `{option}` has different defaults in {sorted(by_command)} "
                                    f"and the text does not say which command it means")
        by_command = {near: by_command[near]}
    for command, default in by_command.items():
        assert _same(documented, default), (f"{where}: `{option}` documented with default {documented}, "
                                            f"`rh-exudyn {command}` has {default!r}")


# `key` (`a` | `b`, default `x`) or `key: a | b` (default `x`): a file key's choices and default
FILE_DEFAULT = re.compile(r"`([a-z_]+)(?::([^`]*))?` \(((?:`[^`]+`(?: \| )?)*)(?:, )?default `([^`]+)`\)")


def _file_keys() -> dict[str, list[dict]]:
    """Key name -> its JSON-schema declarations (any file kind, any depth) that have a default."""
    from rh_exudyn.files.kinds import KINDS, json_schema

    out: dict[str, list[dict]] = {}

    def walk(node):
        if isinstance(node, dict):
            for name, decl in (node.get("properties") or {}).items():
                if isinstance(decl, dict) and "default" in decl:
                    out.setdefault(name, []).append(decl)
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    for kind in KINDS:
        walk(json_schema(kind))
    return out


def _documented_file_defaults():
    found = []
    for where, text in _texts().items():
        for m in FILE_DEFAULT.finditer(" ".join(text.split())):
            inline = [c.strip() for c in m.group(2).split("|")] if "|" in (m.group(2) or "") else []
            ticked = re.findall(r"`([^`]+)`", m.group(3) or "")
            found.append((where, m.group(1), inline or ticked, m.group(4)))
    return found


def test_the_docs_state_file_defaults_at_all():
    assert len(_documented_file_defaults()) >= 3


@pytest.mark.parametrize("where, key, choices, documented", _documented_file_defaults())
def test_every_documented_file_default_and_choice_list_is_the_schemas(where, key, choices, documented):
    decls = _file_keys().get(key)
    if not decls:
        pytest.skip(f"{key} is not a file key with a default (a library or CLI name)")
    assert any(d["default"] == documented for d in decls), (
        f"{where}: `{key}` documented with default `{documented}`, the schema has "
        f"{sorted({str(d['default']) for d in decls})}")
    if choices:
        enums = [sorted(d["enum"]) for d in decls if "enum" in d]
        assert sorted(choices) in enums, f"{where}: `{key}` documented as {choices}, the schema allows {enums}"


def _importers(package: str) -> set[str]:
    """Modules of rh_exudyn whose source imports ``package`` (or a submodule of it)."""
    import ast

    src = ROOT / "src"
    found = set()
    for path in (src / "rh_exudyn").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            if any(n == package or n.startswith(package + ".") for n in names):
                found.add(".".join(path.relative_to(src).with_suffix("").parts))
    return found


def test_the_only_statsmodels_importer_is_the_one_the_docs_name():
    text = " ".join((ROOT / "docs" / "doe_rsm.md").read_text(encoding="utf-8").split())
    assert "`rh_exudyn.study.rsm` (regression; the only statsmodels importer)" in text
    assert _importers("statsmodels") == {"rh_exudyn.study.rsm"}


def test_the_exudyn_importers_are_the_ones_the_docs_name():
    text = " ".join((ROOT / "docs" / "model.md").read_text(encoding="utf-8").split())
    assert ("only `sim/` imports Exudyn (this module, `rh_exudyn.sim.handling_model` and their shared scaffold "
            "`rh_exudyn.sim.exudyn_model`") in text
    assert _importers("exudyn") == {"rh_exudyn.sim.ride_model", "rh_exudyn.sim.handling_model",
                                    "rh_exudyn.sim.exudyn_model"}


def test_the_scipy_optimize_importers_are_the_ones_the_docs_name():
    # docs/doe_rsm.md: the optimiser, the static solver, the frequency-response searches,
    # the robust optimum
    assert _importers("scipy.optimize") == {
        "rh_exudyn.study.optimise", "rh_exudyn.mechanics.resolve", "rh_exudyn.metrics.frequency_response",
        "rh_exudyn.study.robustness"}


PY_PATH = re.compile(r"(?<![\w/.-])((?:[a-z_]+/)*[a-z_]+\.py)\b")


def _py_paths() -> list[tuple[str, str]]:
    return sorted({(where, m.group(1)) for where, text in _texts().items() for m in PY_PATH.finditer(text)})


@pytest.mark.parametrize("where, path", _py_paths())
def test_every_documented_python_file_exists(where, path):
    # a path relative to the repository or to the package; a bare name anywhere in it
    pkg = ROOT / "src" / "rh_exudyn"
    if "/" in path:
        assert (ROOT / path).is_file() or (pkg / path).is_file(), f"{where}: {path} does not exist"
    else:
        assert any(next(d.rglob(path), None) for d in (pkg, ROOT / "tests", ROOT / "benchmarks")), \
            f"{where}: {path} does not exist"
