"""The ``mccd`` command line: thin, it parses, calls the library and prints.

One module per subcommand (`mccd.cli.app` lists them); `mccd.cli.options` and `mccd.cli.printing`
hold what they share. Exit codes: `mccd.exit_codes.ExitCode`. Errors print their message; a refusal
that ``--force`` overrides (by its `ErrorCode`) adds a hint. The benchmark package is imported only
by ``mccd bench``; matplotlib, plotly and Jinja2 only when a report is written (``mccd run`` without
``--no-report``, ``mccd report``).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """The ``mccd`` entry point: `mccd.cli.app.main`, loaded here so that a Ctrl-C while the
    command line loads (most of its start-up) also exits with 130 and no traceback."""
    try:
        from mccd.cli.app import main as run
    except KeyboardInterrupt:
        from mccd.cli.app import interrupted

        return interrupted(None, list(sys.argv[1:] if argv is None else argv))
    return run(argv)
