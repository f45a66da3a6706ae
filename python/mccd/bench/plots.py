"""Cost-vs-time plots (matplotlib, Agg backend): one figure per scenario.

Top panel: for each OMPL planner, the median best cost at time t over its largest-budget runs, with
the interquartile band, from their cost traces (log time axis). A run not solved by t counts as
infinite cost, so the curves only fall and the median appears once half the runs are solved. The
A* runs of the largest budget are markers at (solve time, cost); the A* optimum is a horizontal
line. Bottom panel: the fraction of runs solved by time t.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from mccd.atomic_write import atomic_binary
from mccd.bench.budgets import best_cost_at
from mccd.bench.planners import astar_moves, variant
from mccd.bench.runs import RunRecord

__all__ = ["plot_cost_vs_time", "time_grid"]

#: Earliest time on the plots (s) unless a solution comes earlier (small scenarios solve within a millisecond).
EARLIEST_S = 1e-3


def time_grid(largest_budget_s: float, first_event_s: float = math.inf, points: int = 200) -> np.ndarray:
    """Log-spaced times from before the first solution (at most EARLIEST_S) to the largest budget."""
    earliest = min(EARLIEST_S, largest_budget_s / 10.0, 0.5 * first_event_s)
    return np.geomspace(earliest, largest_budget_s, points)


def _first_event_s(records: Sequence[RunRecord]) -> float:
    times = [t for r in records for t, _ in r.cost_trace[:1] if t > 0]
    return min(times, default=math.inf)


def _curves(records: Sequence[RunRecord], times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Quartiles of the best cost over all runs at each time (a run unsolved by then counts as infinite
    cost, so each curve only falls; NaN where the quartile is infinite) and the solved fraction."""
    costs = np.array(
        [best_cost_at(r.cost_trace, times) if r.status != "error" else np.full(times.shape, math.inf) for r in records]
    )
    with np.errstate(invalid="ignore"):  # inf - inf between two unsolved runs: the quartile is undefined
        q25, median, q75 = np.percentile(costs, [25, 50, 75], axis=0)
    for quartile in (q25, median, q75):
        quartile[~np.isfinite(quartile)] = np.nan
    return median, q25, q75, np.isfinite(costs).mean(axis=0)


def _plot_astar(ax: Axes, records: Sequence[RunRecord]) -> None:
    for record in records:
        if not record.solved:
            continue
        when = record.first_solution_s if math.isfinite(record.first_solution_s) else record.time_s
        # A square for 8 moves, a diamond for 4, a triangle for the refinement rows.
        marker = "^" if variant(record.spec.planner) else "s" if astar_moves(record.spec.planner) == 8 else "D"
        ax.plot(
            [when],
            [record.cost],
            marker=marker,
            linestyle="none",
            color="black",
            markersize=7,
            markerfacecolor="none" if marker == "D" else "black",
            label=f"{record.spec.planner} ({when:.3g} s)",
        )


def plot_cost_vs_time(path: Path | str, scenario: str, records: Sequence[RunRecord], reference: float | None) -> Path:
    """Writes the scenario's figure to ``path`` from its run records (all budgets; the largest is used)."""
    largest = max(r.spec.budget_s for r in records)
    longest = [r for r in records if r.spec.budget_s == largest]
    times = time_grid(largest, _first_event_s(longest))
    figure, (cost_ax, solved_ax) = plt.subplots(
        2, 1, sharex=True, figsize=(8, 7), gridspec_kw={"height_ratios": [3, 1]}
    )
    ompl = list(dict.fromkeys(r.spec.planner for r in longest if astar_moves(r.spec.planner) is None))
    for planner in ompl:
        runs = [r for r in longest if r.spec.planner == planner]
        median, q25, q75, fraction = _curves(runs, times)
        (line,) = cost_ax.plot(times, median, label=f"{planner} (median, IQR of {len(runs)} runs)")
        cost_ax.fill_between(times, q25, q75, color=line.get_color(), alpha=0.2, linewidth=0)
        solved_ax.plot(times, fraction, color=line.get_color())
    _plot_astar(cost_ax, [r for r in longest if astar_moves(r.spec.planner) is not None])
    if reference is not None:
        cost_ax.axhline(reference, color="gray", linestyle="--", linewidth=1, label=f"A* optimum {reference:.2f}")
    cost_ax.set_xscale("log")
    cost_ax.set_ylabel("best P44 cost (m); unsolved runs = inf")
    cost_ax.set_title(f"{scenario}: best cost vs time ({largest:g} s runs, one core each)")
    cost_ax.grid(True, which="both", alpha=0.3)
    if cost_ax.get_legend_handles_labels()[0]:
        cost_ax.legend(fontsize="small")
    solved_ax.set_ylim(-0.05, 1.05)
    solved_ax.set_ylabel("solved fraction")
    solved_ax.set_xlabel("time since the call started (s)")
    solved_ax.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    with atomic_binary(path) as handle:
        figure.savefig(handle, dpi=120, format=Path(path).suffix.lstrip(".") or "png")
    plt.close(figure)
    return Path(path)
