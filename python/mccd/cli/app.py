"""The ``mccd`` parser and entry point: one module per subcommand, registered here in help order.

Each subcommand module has ``register(sub, *, invoked)``: it adds its parser and sets ``handler``,
a function ``(args, console) -> exit code``. ``invoked`` is the command being run, so a command
can leave out options whose import is heavy unless it is the one running (``bench``).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from rich.console import Console

from mccd import _core
from mccd._core import ErrorCode
from mccd.cli import (
    animate,
    bench,
    check,
    export,
    generate_followers,
    new,
    plan,
    report,
    run,
    schema,
    simulate,
    sweep,
    verify,
)
from mccd.cli.json_output import emit_error, emit_interrupted
from mccd.cli.options import DefaultsFormatter
from mccd.exit_codes import MEANING, ExitCode

__all__ = ["interrupted", "main", "parser"]

#: The subcommands, in the order --help lists them.
COMMANDS = (check, plan, verify, simulate, run, report, animate, export, new, generate_followers, schema, sweep, bench)

#: Refusals that --force overrides, by their error code, and the commands that take --force.
_FORCEABLE = (ErrorCode.THEOREM3, ErrorCode.DT_TOO_LARGE)
_WITH_FORCE = ("simulate", "run")


def _version() -> str:
    from mccd import __version__

    return __version__


class UsageError(Exception):
    """A command line argparse refuses; the message is argparse's ``prog: error: ...`` line."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error raises UsageError (after printing the usage to stderr) instead of
    exiting, so that ``--json`` can still print its error document."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        raise UsageError(f"{self.prog}: error: {message}")


def parser(invoked: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand; ``invoked`` is the one about to run (see the module docstring)."""
    top = _Parser(
        prog="mccd",
        description="Multi-cluster continuum deformation: certified safety, planning and simulation. "
        "SCENARIO is a TOML file (docs/scenario-format.md), or - to read it from standard input.",
        epilog="exit codes: "
        + "; ".join(f"{int(code)} {meaning}" for code, meaning in MEANING.items())
        + " (docs/command-line.md#exit-codes)",
        formatter_class=DefaultsFormatter,
    )
    top.add_argument("--version", action="version", version=f"mccd {_version()}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub, invoked=invoked)
    return top


def _print_error(exc: Exception, command: str) -> None:
    print(f"error: {exc}", file=sys.stderr)
    if command in _WITH_FORCE and isinstance(exc, _core.MccdError) and exc.code in _FORCEABLE:
        print("hint: use --force to simulate anyway", file=sys.stderr)


def _invoked(words: Sequence[str]) -> str | None:
    """The command named on the command line ``words`` (the first word that is not an option)."""
    return next((word for word in words if not word.startswith("-")), None)


def interrupted(args: argparse.Namespace | None, words: Sequence[str]) -> int:
    """What Ctrl-C prints: one line ``interrupted`` on stderr and, with ``--json``, the interrupted
    document (`mccd.cli.json_output.emit_interrupted`) on stdout; ``args`` is None when it came
    before the command line was parsed. Returns the exit code (130)."""
    print("interrupted", file=sys.stderr)
    if getattr(args, "json", False) if args is not None else "--json" in words:
        emit_interrupted(args, args.command if args is not None else _invoked(words))
    # CPython notes "an unhandled KeyboardInterrupt" when one ends code run by exec of a string (a
    # dataclass's generated methods, say), caught or not, and under `python -m mccd` the process
    # then kills itself with SIGINT at exit instead of returning 130. The next string exec clears it.
    exec("", {})
    return ExitCode.INTERRUPTED


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit code (bad input is printed, never a traceback).

    With ``--json``, bad input also prints an error document on stdout (`mccd.cli.json_output`):
    stdout then always holds exactly one JSON document, and stderr the message for people.
    Ctrl-C exits with 130, the shell's convention (128 + SIGINT), and no traceback.
    """
    words = list(sys.argv[1:] if argv is None else argv)
    invoked = _invoked(words)
    args = None
    try:
        try:
            args = parser(invoked).parse_args(words)
        except SystemExit as exc:  # argparse: --help or --version (0)
            return int(exc.code) if isinstance(exc.code, int) else ExitCode.BAD_INPUT
        except UsageError as exc:
            print(exc, file=sys.stderr)
            if "--json" in words:
                emit_error(_core.InvalidInputError(str(exc), ErrorCode.INVALID_ARGUMENT), invoked)
            return ExitCode.BAD_INPUT
        return _run(args)
    except KeyboardInterrupt:
        return interrupted(args, words)


def _run(args: argparse.Namespace) -> int:
    # Rich falls back to 80 columns off a terminal; the margins table needs a little more.
    console = Console(file=sys.stdout, highlight=False, width=None if sys.stdout.isatty() else 120)
    handler: Callable[[argparse.Namespace, Console], int] = args.handler
    try:
        return handler(args, console)
    except (_core.MccdError, OSError) as exc:
        _print_error(exc, args.command)
        if getattr(args, "json", False):
            emit_error(exc, args.command)
        return ExitCode.BAD_INPUT
    except RecursionError:  # input nested deeper than any reader follows (a JSON or TOML bomb)
        nested = _core.InvalidInputError("the input is nested too deeply to read", ErrorCode.INVALID_ARGUMENT)
        _print_error(nested, args.command)
        if getattr(args, "json", False):
            emit_error(nested, args.command)
        return ExitCode.BAD_INPUT
