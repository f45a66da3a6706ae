"""``--json``: one machine-readable document on standard output, and nothing else there.

A command run with ``--json`` prints exactly one JSON document on stdout, whatever happens: its
result (``format`` ``mccd-check/1``, ``mccd-plan-result/2``, ``mccd-verify/1``), for bad input an
error document (`ERROR_FORMAT`), or, after Ctrl-C, an interrupted document (`INTERRUPTED_FORMAT`)
with the parts of the result finished before it (each command names them with `finished` as it
goes). Human-readable messages and warnings go to stderr. The exit codes are those of the command
without ``--json``. The formats are described in
``docs/command-line.md#json-output``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

from mccd.exit_codes import ExitCode
from mccd.records import clean, error_record

__all__ = [
    "CHECK_FORMAT",
    "ERROR_FORMAT",
    "INTERRUPTED_FORMAT",
    "INTERRUPTED_STATUS",
    "PLAN_RESULT_FORMAT",
    "VERIFY_FORMAT",
    "add_json_option",
    "emit",
    "emit_error",
    "emit_interrupted",
    "finished",
]

#: ``format`` of the documents of ``mccd check --json``, ``mccd plan --json``, ``mccd verify --json``.
CHECK_FORMAT = "mccd-check/1"
PLAN_RESULT_FORMAT = "mccd-plan-result/2"  # /2 (issue 26): the search's numbers under plan.search
VERIFY_FORMAT = "mccd-verify/1"
#: ``format`` of the document any ``--json`` command prints instead when its input is bad (exit 2).
ERROR_FORMAT = "mccd-error/1"
#: ``format`` and ``status`` of the document any ``--json`` command prints instead when Ctrl-C stops it (exit 130).
INTERRUPTED_FORMAT = "mccd-interrupted/1"
INTERRUPTED_STATUS = "interrupted"
#: Where `finished` keeps a run's finished parts, on its parsed arguments.
_FINISHED = "json_finished"


def add_json_option(parser: argparse.ArgumentParser, document: str) -> None:
    """``--json``: the result as one JSON document of format ``document`` on stdout."""
    parser.add_argument(
        "--json",
        action="store_true",
        help=f"print the result as one JSON document ({document}) on stdout, messages on stderr; "
        f"bad input prints a {ERROR_FORMAT} document",
    )


def emit(document: dict[str, Any]) -> None:
    """Prints ``document`` (made JSON-ready by `mccd.records.clean`) on stdout as one JSON document."""
    sys.stdout.write(json.dumps(clean(document), indent=2, allow_nan=False) + "\n")
    sys.stdout.flush()


def emit_error(exc: BaseException, command: str | None, exit_code: int = ExitCode.BAD_INPUT) -> None:
    """Prints the error document of ``exc`` (`mccd.records.error_record`) on stdout."""
    emit({"format": ERROR_FORMAT, "command": command, "exit_code": int(exit_code), "error": error_record(exc)})


def finished(args: argparse.Namespace, key: str, part: Callable[[], Any]) -> None:
    """Records that the part ``key`` of this run's result document is done: ``part()`` makes it,
    with the key and content it has in the result, and is called only if the run is interrupted
    (`emit_interrupted`). Nothing is kept without ``--json``."""
    if getattr(args, "json", False):
        vars(args).setdefault(_FINISHED, {})[key] = part


def emit_interrupted(args: argparse.Namespace | None, command: str | None) -> None:
    """Prints the interrupted document of a run stopped by Ctrl-C: the parts `finished` recorded."""
    parts = vars(args).get(_FINISHED, {}) if args is not None else {}
    emit(
        {
            "format": INTERRUPTED_FORMAT,
            "command": command,
            "exit_code": int(ExitCode.INTERRUPTED),
            "status": INTERRUPTED_STATUS,
            **{key: part() for key, part in parts.items()},
        }
    )
