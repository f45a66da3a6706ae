"""``--json``: one machine-readable document on standard output, and nothing else there.

A command run with ``--json`` prints exactly one JSON document on stdout, whatever happens: its
result (``format`` ``mccd-check/1``, ``mccd-plan-result/2``, ``mccd-verify/1``) or, for bad input,
an error document (`ERROR_FORMAT`). Human-readable messages and warnings go to stderr. The exit
codes are those of the command without ``--json``. The formats are described in
``docs/command-line.md#json-output``.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mccd.exit_codes import ExitCode
from mccd.records import clean, error_record

__all__ = [
    "CHECK_FORMAT",
    "ERROR_FORMAT",
    "PLAN_RESULT_FORMAT",
    "VERIFY_FORMAT",
    "add_json_option",
    "emit",
    "emit_error",
]

#: ``format`` of the documents of ``mccd check --json``, ``mccd plan --json``, ``mccd verify --json``.
CHECK_FORMAT = "mccd-check/1"
PLAN_RESULT_FORMAT = "mccd-plan-result/2"  # /2 (issue 26): the search's numbers under plan.search
VERIFY_FORMAT = "mccd-verify/1"
#: ``format`` of the document any ``--json`` command prints instead when its input is bad (exit 2).
ERROR_FORMAT = "mccd-error/1"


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
