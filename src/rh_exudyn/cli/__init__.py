"""Command-line interface: ``rh-exudyn <command> ...``.

Thin by design: parse, load, call the library, write.  Each command lives in its own
module of this package and exposes ``register(subparsers)``, which adds a sub-parser
whose ``func`` default takes the parsed namespace and returns an exit code.

Exit codes: 0 success, 2 bad input (one line naming file, key, expectation, value),
3 simulation failure.  No tracebacks for either.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from rh_exudyn.errors import MESSAGE_LIMIT, SimulationError, SpecError, shorten

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_SIMULATION = 3


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors are one line on stderr with exit status 2."""

    def error(self, message):  # noqa: D401 - argparse API
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every command module of this package."""
    from rh_exudyn import __version__

    parser = _Parser(prog="rh-exudyn", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"rh-exudyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(sub)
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


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``rh-exudyn`` console script."""
    from rh_exudyn.cli._common import robust_streams

    robust_streams()  # any name prints, whatever the terminal's encoding
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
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
