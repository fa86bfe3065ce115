"""The command table of the CLI and its lazy start-up.

``rh-exudyn --help`` lists every command from :data:`rh_exudyn.cli.COMMANDS` without importing
the command modules; the one command being run is the only one imported.  CPU timings are
measured in benchmarks/bench_startup.py, never asserted here.
"""

from __future__ import annotations

import argparse
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import rh_exudyn.cli as cli

SRC = str(Path(cli.__file__).resolve().parents[2])
HEAVY = ("statsmodels", "pandas", "scipy.signal", "scipy", "exudyn", "matplotlib")
#: the light commands describe or list files: they need not even numpy (the file layer imports it
#: on first use, rh_exudyn.lazy)
LIGHT_FREE = HEAVY + ("numpy",)


def _subparsers(parser: argparse.ArgumentParser) -> argparse._SubParsersAction:  # noqa: SLF001
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001


def _loaded_after(argv: list[str]) -> tuple[set[str], str]:
    """Modules loaded by a fresh interpreter that runs ``rh-exudyn ARGV``, and its stdout."""
    code = ("import sys, json\n"
            "from rh_exudyn.cli import main\n"
            "try:\n"
            f"    main({argv!r})\n"
            "except SystemExit:\n"
            "    pass\n"
            "sys.stderr.write('\\n@@' + json.dumps(sorted(sys.modules)))\n")
    env = dict(os.environ, PYTHONPATH=SRC)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    return set(json.loads(proc.stderr.rsplit("@@", 1)[1])), proc.stdout


def test_every_command_module_is_in_the_table():
    modules = {i.name for i in pkgutil.iter_modules(cli.__path__) if not i.name.startswith("_")}
    assert {module for module, _ in cli.COMMANDS.values()} == modules
    assert cli._unlisted_modules() == []


@pytest.mark.parametrize("name", sorted(cli.COMMANDS))
def test_each_command_registers_under_its_name_with_the_tables_help(name):
    module = __import__(f"rh_exudyn.cli.{cli.COMMANDS[name][0]}", fromlist=["register"])
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    module.register(sub)
    assert list(sub.choices) == [name]
    helps = {a.dest: a.help for a in sub._choices_actions}  # noqa: SLF001
    assert helps[name] == cli.COMMANDS[name][1]
    assert callable(sub.choices[name].get_default("func"))


def test_a_lazy_parser_knows_every_command_and_loads_only_the_one_asked_for():
    parser = cli.build_parser(load=["list"])
    sub = _subparsers(parser)
    assert sorted(sub.choices) == sorted(cli.COMMANDS)
    # the loaded command has its full options, a placeholder has none
    assert any("--kind" in a.option_strings for a in sub.choices["list"]._actions)  # noqa: SLF001
    assert not sub.choices["rsm"]._actions  # noqa: SLF001
    args = parser.parse_args(["list", "--kind", "vehicle"])
    assert args.kind == "vehicle" and callable(args.func)


def test_the_full_parser_has_every_commands_options():
    sub = _subparsers(cli.build_parser())
    for name, parser in sub.choices.items():
        assert parser.get_default("func") is not None, name


def test_command_word_skips_top_level_options():
    assert cli._command_of(["--version"]) is None
    assert cli._command_of(["-h", "rsm", "x"]) == "rsm"
    assert cli._command_of(["list", "--json"]) == "list"
    assert cli._command_of([]) is None


def test_help_lists_every_command_without_importing_the_heavy_libraries():
    loaded, out = _loaded_after(["--help"])
    for name, (_, help_text) in cli.COMMANDS.items():
        assert name in out
        assert help_text.split()[0] in out
    assert not [m for m in HEAVY if m in loaded], sorted(m for m in HEAVY if m in loaded)
    assert not [m for m in loaded if m.startswith("rh_exudyn.cli.") and m != "rh_exudyn.cli._common"]


@pytest.mark.parametrize("argv", [["list"], ["show", "compact_hatchback"], ["schema", "vehicle"]])
def test_light_commands_import_neither_scipy_pandas_statsmodels_nor_exudyn(argv):
    loaded, out = _loaded_after(argv)
    assert out.strip(), "the command printed nothing"
    assert not [m for m in LIGHT_FREE if m in loaded], sorted(m for m in LIGHT_FREE if m in loaded)
    others = {f"rh_exudyn.cli.{m}" for m, _ in cli.COMMANDS.values()} - {f"rh_exudyn.cli.{argv[0]}"}
    assert not others & loaded


def test_a_commands_own_help_shows_its_full_options(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["rsm", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--response" in out and "RESULTS.csv" in out


def test_the_lazy_module_is_the_module_once_used():
    from rh_exudyn.lazy import LazyModule

    lazy = LazyModule("json")
    assert "not" not in repr(lazy) and "imported" not in repr(lazy)
    assert lazy.dumps([1]) == json.dumps([1]) and lazy.JSONDecodeError is json.JSONDecodeError
    assert "(imported)" in repr(lazy)
    with pytest.raises(AttributeError):
        lazy.no_such_name  # noqa: B018
    with pytest.raises(ModuleNotFoundError):
        LazyModule("rh_exudyn_no_such_module").anything  # noqa: B018
