"""Progress bars: the one rule that says whether any bar of mccd is drawn, and the bar itself.

Every progress bar and status line of mccd (planning, simulating, rendering figures, animating,
sweeps, benchmarks) is a tqdm bar on stderr made by `progress_bar`, so all of them obey
`bars_drawn`: a bar is drawn only when it is asked for and both stdout and stderr are terminals. A
redirected stream is a script or a log (``mccd sweep ... > log 2>&1``), where a live display is
noise; the command line's ``--no-progress`` is the asking (`mccd.cli.progress.progress_wanted`).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from mccd.simulation import Progress

if TYPE_CHECKING:
    from tqdm import tqdm

__all__ = ["Progress", "bars_drawn", "progress_bar", "progress_steps"]


def _isatty(stream: object) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty()) if callable(isatty) else False
    except (OSError, ValueError):  # closed, or detached
        return False


def bars_drawn() -> bool:
    """Whether progress bars are drawn at all: stdout and stderr (where they are drawn) are both terminals."""
    return _isatty(sys.stdout) and _isatty(sys.stderr)


def progress_bar(wanted: bool = True, **options: Any) -> tqdm[Any]:
    """A tqdm bar on stderr with ``options``, disabled (it draws nothing) unless ``wanted`` and
    `bars_drawn`. The one way mccd makes a bar."""
    from tqdm import tqdm  # a declared dependency; imported only when a bar is made

    return tqdm(file=sys.stderr, disable=not (wanted and bars_drawn()), **options)


@contextmanager
def progress_steps(progress: Progress, total: int, desc: str, unit: str = "it") -> Iterator[Callable[[], None]]:
    """A ``step()`` to call after each of ``total`` units of work. ``progress`` as for
    `mccd.simulate`: True shows a bar (`progress_bar`: only on a terminal), a callable receives
    the fraction done after each step, False or None shows nothing."""
    if progress is None or progress is False:
        yield lambda: None
        return
    if callable(progress):
        report = progress
        done = [0]

        def step() -> None:
            done[0] += 1
            report(min(done[0] / total, 1.0) if total > 0 else 1.0)

        yield step
        return
    with progress_bar(total=total, desc=desc, unit=unit, leave=False) as bar:

        def advance() -> None:
            bar.update(1)

        yield advance
