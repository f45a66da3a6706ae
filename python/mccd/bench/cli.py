"""Command-line options of the benchmark, shared by ``mccd bench`` and ``benchmarks/bench_planners.py``.

Light on purpose: ``mccd`` imports it only for ``mccd bench``, and the benchmark itself only when it runs.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from mccd import _core
from mccd.bench.budgets import DEFAULT_BUDGETS, DEFAULT_SEEDS, validate_budgets
from mccd.cli.progress import add_progress_option, progress_wanted

__all__ = ["add_options", "parse_budgets", "run_from_args"]


def parse_budgets(text: str) -> list[float]:
    """argparse type: a comma list of seconds, each finite and > 0."""
    try:
        values = [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma list of seconds: '{text}'") from None
    try:
        return validate_budgets(values)
    except _core.InvalidInputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: '{text}'") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def add_options(parser: argparse.ArgumentParser, *, out_default: str) -> None:
    """--planners, --budgets, --seeds, --jobs, --out, --no-progress."""
    parser.add_argument(
        "--planners",
        default="all",
        metavar="LIST",
        help="comma list of astar-8, astar-4, astar (both), astar-8+refine, astar-8+simplify, ompl-<name>, "
        "ompl-<name>+uniform (the uniform sampler), or 'all' (this build's, without the +uniform ones)",
    )
    parser.add_argument(
        "--budgets",
        type=parse_budgets,
        default=",".join(f"{b:g}" for b in DEFAULT_BUDGETS),
        metavar="S,S,...",
        help="time budgets (s)",
    )
    parser.add_argument(
        "--seeds",
        type=_count,
        default=DEFAULT_SEEDS,
        metavar="N",
        help="seeds per OMPL planner (the A* is deterministic: one run per budget)",
    )
    parser.add_argument(
        "--jobs", type=_count, default=1, metavar="N", help="worker processes at once, each pinned to its own core"
    )
    parser.add_argument("--out", default=out_default, metavar="DIR", help="output directory")
    add_progress_option(parser)


def run_from_args(args: argparse.Namespace, scenarios: Sequence[str | Path]) -> int:
    """Runs the benchmark from parsed options; prints the tables and the files written. Returns 0."""
    from mccd.bench.benchmark import run_benchmark
    from mccd.bench.report import markdown_tables

    result = run_benchmark(
        scenarios,
        planners=args.planners,
        budgets=args.budgets,
        seeds=args.seeds,
        jobs=args.jobs,
        out=args.out,
        progress=progress_wanted(args),
    )
    print(markdown_tables(result.summary, result.meta["settings"]["clusters"]))
    print(f"wrote {len(result.files)} files to {args.out}: " + ", ".join(p.name for p in result.files))
    return 0
