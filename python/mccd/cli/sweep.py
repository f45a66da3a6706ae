"""``mccd sweep SWEEP.toml --out DIR``: run a parameter sweep on Dask (`mccd.sweep`, docs/studies.md)."""

from __future__ import annotations

import argparse
from collections import Counter

from rich.console import Console

from mccd.cli.options import DefaultsFormatter, Subparsers
from mccd.cli.progress import add_progress_option, progress_wanted
from mccd.exit_codes import ExitCode

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = sub.add_parser(
        "sweep",
        help="run a parameter sweep: every point of SWEEP through the pipeline, on Dask (docs/studies.md)",
        formatter_class=DefaultsFormatter,
    )
    parser.add_argument("sweep", metavar="SWEEP", help="the sweep file (TOML, docs/studies.md)")
    parser.add_argument(
        "--out", required=True, help="results directory; rerunning into it runs only the points not stored yet"
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="a running Dask scheduler (tcp://HOST:8786); default: a local cluster on this machine",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes of the local cluster (default: one per usable core)",
    )
    add_progress_option(parser)
    parser.set_defaults(handler=_sweep)


def _sweep(args: argparse.Namespace, console: Console) -> int:
    from mccd._core import ErrorCode, InvalidInputError
    from mccd.sweep import run_sweep

    if args.workers is not None and args.workers < 1:
        raise InvalidInputError(f"--workers must be >= 1, got {args.workers}", ErrorCode.OUT_OF_RANGE, field="workers")
    if args.workers is not None and args.scheduler is not None:
        raise InvalidInputError(
            "--workers sizes the local cluster; with --scheduler the cluster's own workers run the points",
            ErrorCode.INVALID_ARGUMENT,
            field="workers",
        )
    outcome = run_sweep(
        args.sweep, args.out, scheduler=args.scheduler, workers=args.workers, progress=progress_wanted(args)
    )
    counts = Counter(str(r.get("status")) for r in outcome.rows)
    where = f" on {outcome.scheduler}" if outcome.scheduler else ""
    console.print(
        f"sweep '{outcome.spec.name}': {len(outcome.rows)} point(s), {outcome.ran} run now, {outcome.skipped} stored "
        f"before; " + ", ".join(f"{n} {status}" for status, n in counts.most_common()) + f"; {outcome.wall_s:.1f} s"
        f"{where} -> {outcome.out}",
        markup=False,
    )
    return ExitCode.OK
