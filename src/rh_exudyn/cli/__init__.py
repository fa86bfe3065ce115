"""Command-line interface: ``rh-exudyn <command> ...``.

Thin by design: parse, load, call the library, write.  Each command lives in its own
module of this package and exposes ``register(subparsers)``, which adds a sub-parser
whose ``func`` default takes the parsed namespace and returns an exit code.

Exit codes: 0 success, 2 bad input (one line naming file, key, expectation, value),
3 simulation failure.  No tracebacks for either.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import pkgutil
import sys
import warnings

from rh_exudyn.errors import MESSAGE_LIMIT, SimulationError, SpecError, shorten

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_SIMULATION = 3


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors are one line on stderr with exit status 2."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


#: Every command: name -> (module of this package, the one-line help of ``rh-exudyn --help``).
#: Only the module of the command being run is imported (the others pull in scipy, pandas,
#: statsmodels or Exudyn), so ``rh-exudyn --help``, ``list``, ``show`` and ``schema`` start at
#: once.  A new command: add its module here with the help string its ``register`` uses
#: (tests/test_cli_startup.py checks both); a command module missing from the table is still
#: registered, by importing it at every start.
COMMANDS: dict[str, tuple[str, str]] = {
    "calibrate-ride": ("calibrate_ride", "fit ride-grade weights to expert ratings (least squares)"),
    "comfort": ("comfort", "ISO 2631-1 comfort metrics (a_w, MTVV, VDV) of an acceleration column"),
    "correlate": ("correlate", "correlate the analytic handling metrics with the multibody virtual tests "
                               "over a study's factors"),
    "design": ("design", "print (and write) the study's coded design with its properties"),
    "doe": ("doe", "run the study's design in batch, writing results.csv as runs finish"),
    "evaluate": ("evaluate", "ride grades + handling scores -> f(optimisation) per ballast"),
    "events": ("events", "run the bundled ride events at every ballast and tabulate"),
    "handling": ("handling", "handling metrics (roll and understeer gradients, steering sensitivity, "
                             "frequency responses) per ballast, analytic or simulated"),
    "list": ("list", "list the bundled data files with their descriptions"),
    "optimise": ("optimise", "fit a response surface to a results CSV and maximise it over the noise levels"),
    "pareto": ("pareto", "trade-off front of f_ride and f_handling on a results folder"),
    "predict": ("predict", "the response surfaces of a results folder at one point"),
    "ride": ("ride", "run a vehicle over a ride scenario (or a measured road CSV / OpenCRG file)"),
    "robustness": ("robustness", "production tolerances at the baseline and the optimum of a results folder"),
    "rsm": ("rsm", "fit a response surface (OLS, backward elimination) to a results CSV"),
    "schema": ("schema", "print the JSON Schema of a file kind (for editors)"),
    "sensitivity": ("sensitivity", "Sobol indices of the responses on the surfaces of a results folder"),
    "show": ("show", "print a bundled data file (to copy and edit)"),
    "study": ("study", "design, batch, response surface, optimum, confirmation, one recommendation against "
                       "the car, and report"),
    "vehicle": ("vehicle", "print the resolved 7-DOF model (SI) for a ballast"),
}


def _unlisted_modules() -> list[str]:
    """Command modules of this package that the table does not name (imported at every start)."""
    listed = {module for module, _ in COMMANDS.values()}
    return sorted(info.name for info in pkgutil.iter_modules(__path__)
                  if not info.name.startswith("_") and info.name not in listed)


def _register(sub, module_name: str) -> None:
    module = importlib.import_module(f"{__name__}.{module_name}")
    register = getattr(module, "register", None)
    if register is not None:
        register(sub)


def _command_of(argv: list[str]) -> str | None:
    """The command word of ``argv``: its first argument that is not an option (the top-level
    parser has only ``--help`` and ``--version``, neither takes a value)."""
    for arg in argv:
        if arg == "--":
            return None
        if not arg.startswith("-"):
            return arg
    return None


def build_parser(load=None) -> argparse.ArgumentParser:
    """The top-level parser.  ``load``: the commands whose modules are imported to build their
    full sub-parser (``None``: all of them); every other command of :data:`COMMANDS` gets a
    placeholder with its one-line help, enough for ``rh-exudyn --help`` and for argparse to
    know the name."""
    from rh_exudyn import __version__

    load = set(COMMANDS) if load is None else set(load)
    parser = _Parser(prog="rh-exudyn", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"rh-exudyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in sorted(COMMANDS):
        module_name, help_text = COMMANDS[name]
        if name in load:
            _register(sub, module_name)
        else:
            sub.add_parser(name, help=help_text, add_help=False)
    for module_name in _unlisted_modules():
        _register(sub, module_name)
    return parser


def _argument_names(parser: argparse.ArgumentParser, command: str) -> dict[str, str]:
    """Parameter name -> the command's own spelling (``speed`` -> ``--speed``, ``vehicle`` -> ``VEHICLE``)."""
    names: dict[str, str] = {}
    for action in parser._actions:  # noqa: SLF001 - argparse keeps sub-parsers here only
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:  # noqa: SLF001
            for arg in action.choices[command]._actions:  # noqa: SLF001
                if arg.option_strings:
                    names[arg.dest] = max(arg.option_strings, key=len)
                elif arg.dest != "help":
                    names[arg.dest] = arg.metavar or arg.dest
    return names


def _as_typed(exc: SpecError, parser: argparse.ArgumentParser, command: str) -> str:
    """The error as the user typed the command: a library key that is one of the command's
    arguments is shown as that argument (the library speaks of ``speed``, the user typed
    ``--speed``)."""
    if exc.file is None and exc.key:
        flag = _argument_names(parser, command).get(exc.key)
        if flag:
            return f"{flag}: {exc.detail}"
    return str(exc)


@contextlib.contextmanager
def _input_warnings_printed(command: str):
    """Print each :class:`~rh_exudyn.errors.InputWarning` once, as ``rh-exudyn COMMAND:
    warning: FILE: KEY: message`` on stderr (not Python's source-line format); other
    warnings go to the handler that was there."""
    from rh_exudyn.errors import InputWarning

    previous, seen = warnings.showwarning, set()

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, InputWarning):
            text = str(message)
            if text not in seen:
                seen.add(text)
                print(f"rh-exudyn {command}: warning: {text}", file=sys.stderr)
            return
        previous(message, category, filename, lineno, file, line)

    with warnings.catch_warnings():
        warnings.simplefilter("always", InputWarning)
        warnings.showwarning = show
        yield


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``rh-exudyn`` console script."""
    from rh_exudyn.cli._common import robust_streams

    robust_streams()  # any name prints, whatever the terminal's encoding
    argv = sys.argv[1:] if argv is None else [*argv]  # not list(): the `list` command module shadows it here
    command = _command_of(argv)
    parser = build_parser(load=[command] if command in COMMANDS else [])
    args, extra = parser.parse_known_args(argv)
    if extra:  # said by the command's own parser: "rh-exudyn COMMAND: error: ..."
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001
        sub.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        with _input_warnings_printed(args.command):
            code = args.func(args)
    except SpecError as exc:
        print(f"rh-exudyn {args.command}: error: {_as_typed(exc, parser, args.command)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationError as exc:
        print(f"rh-exudyn {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_SIMULATION
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # a file or folder that cannot be written or read
        where = f"{shorten(exc.filename)}: " if getattr(exc, "filename", None) else ""
        print(f"rh-exudyn {args.command}: error: {where}{shorten(exc.strerror or exc, MESSAGE_LIMIT)}",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"rh-exudyn {args.command}: interrupted", file=sys.stderr)
        return 130
    return EXIT_OK if code is None else int(code)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
