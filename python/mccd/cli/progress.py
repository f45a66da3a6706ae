"""The progress display of ``mccd plan`` and ``mccd run`` while the planner searches.

A one-line tqdm status on stderr: seconds since the start and the planner's running statistics (expanded and
generated nodes, step certificates, memory). It is fed by the planner's progress callback, which
the C++ search calls about every 0.25 s (the rate limit is in C++), so the display costs a few
microseconds per call. The display is shown only on a terminal (`progress_wanted`, by the rule of
every bar: `mccd.progress.bars_drawn`).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Never

from mccd import _core
from mccd.progress import bars_drawn, progress_bar

if TYPE_CHECKING:
    from tqdm import tqdm

__all__ = ["PlanDisplay", "add_progress_option", "plan_progress", "progress_wanted"]


def add_progress_option(parser: argparse.ArgumentParser) -> None:
    """``--no-progress``: no progress display even on a terminal."""
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress display (it is shown only when stdout and stderr are both terminals)",
    )


def progress_wanted(args: argparse.Namespace) -> bool:
    """Whether to show progress: not ``--no-progress``, and bars are drawn here at all
    (`mccd.progress.bars_drawn`: stdout and stderr are both terminals)."""
    return not getattr(args, "no_progress", False) and bars_drawn()


def _describe(stats: _core.PlanStats) -> str:
    text = f"{stats.expanded:,} expanded, {stats.generated:,} generated, {stats.step_checks:,} certificates"
    return text + f", {stats.peak_memory_mb:,.0f} MB"


class PlanDisplay:
    """The status line ``label: seconds | statistics`` on stderr; call it with the planner's stats.

    The line appears at the first call (a plan found within 0.25 s shows nothing) and stays until
    `close`."""

    def __init__(self, label: str):
        self._label = label
        self._start = time.perf_counter()
        self._bar: tqdm[Never] | None = None

    def __call__(self, stats: _core.PlanStats) -> None:
        bar = self._bar
        if bar is None:
            bar = self._bar = progress_bar(desc=self._label, bar_format="{desc}: {postfix}", leave=False)
        seconds = time.perf_counter() - self._start
        bar.set_postfix_str(f"{seconds:.1f} s | {_describe(stats)}", refresh=False)
        bar.refresh()

    def close(self) -> None:
        """Clears the line (idempotent)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


@contextmanager
def plan_progress(enabled: bool, label: str) -> Iterator[PlanDisplay | None]:
    """A `PlanDisplay` (a planner progress callback) shown while the block runs, or None when not
    ``enabled``. It is closed at the end of the block, or earlier by its ``close()``."""
    display = PlanDisplay(label) if enabled else None
    try:
        yield display
    finally:
        if display is not None:
            display.close()
