"""``mccd report DIR``: write the figures, the animation, the interactive view and the report of an
earlier run again."""

from __future__ import annotations

import argparse

from rich.console import Console

from mccd.cli.options import Subparsers, add_render_options, command
from mccd.cli.progress import add_progress_option, progress_wanted
from mccd.exit_codes import ExitCode
from mccd.run_dir import ANIMATION_FILE, FIGURES_DIR, FLIGHT_VIEW_FILE, REPORT_FILE, load_run

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(
        sub,
        "report",
        f"write {REPORT_FILE}, {ANIMATION_FILE}, {FLIGHT_VIEW_FILE} and {FIGURES_DIR}/ of a run directory again",
        scenario=None,
    )
    parser.add_argument("directory", metavar="DIR", help="a run directory written by mccd run")
    add_render_options(parser)
    add_progress_option(parser)
    parser.set_defaults(handler=_report)


def _report(args: argparse.Namespace, console: Console) -> int:
    from mccd.render import rerender

    run = load_run(args.directory)
    paths = rerender(run, animation=not args.no_animation, progress=progress_wanted(args))
    console.print(f"{run.scenario.name}: {run.status}", markup=False)
    for path in paths:
        console.print(f"  {path} ({path.stat().st_size:,} bytes)", markup=False)
    console.print(f"report -> {run.directory / REPORT_FILE}", markup=False)
    return ExitCode.OK
