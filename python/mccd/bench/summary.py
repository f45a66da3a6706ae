"""Aggregating the rows (one per run and budget) per scenario, planner and budget, and the markdown tables.

The reference cost of a scenario is the 8-move A*'s cost at the largest budget: the 8 moves contain
the 4-move steps, so it is the grid optimum. Sampling planners are not tied to the grid and may end
below it; such rows are flagged with their minimum cost and how far below it is.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["REFERENCE_PLANNER", "SummaryRow", "markdown_table", "reference_costs", "summarize"]

REFERENCE_PLANNER = "astar-8"

#: A cost counts as below the reference when it is smaller by more than this fraction (rounding aside).
BELOW_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SummaryRow:
    """One (scenario, planner, budget): counts, medians with interquartile ranges (over solved runs), the
    ratio to the reference cost, effort and memory medians (None where no run gives the value)."""

    scenario: str
    planner: str
    budget_s: float
    derived: bool  # the values were read from the traces of runs with a larger budget
    runs: int
    solved: int
    success_rate: float
    first_solution_median_s: float | None
    first_solution_q25_s: float | None
    first_solution_q75_s: float | None
    cost_median: float | None
    cost_q25: float | None
    cost_q75: float | None
    cost_min: float | None
    reference_cost: float | None
    cost_ratio: float | None  # median cost / reference
    below_optimum: bool
    below_optimum_pct: float | None  # (reference - min cost) / reference, in %, when below
    memory_median_mb: float | None  # worker peak RSS minus RSS after loading
    planner_peak_median_mb: float | None
    step_checks_median: float | None
    post_process_median_s: float | None  # a refinement row's time after the A* (included in its time)
    errors: int
    certification_failures: int


def _quartiles(values: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    if not values:
        return None, None, None
    q25, q50, q75 = np.percentile(np.asarray(values, dtype=float), [25, 50, 75])
    return float(q50), float(q25), float(q75)


def _median(values: Iterable[Any]) -> float | None:
    present = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return float(np.median(present)) if present else None


def reference_costs(rows: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Scenario -> the 8-move A* cost at the largest budget (scenarios where it did not solve are absent)."""
    largest = max((r["budget_s"] for r in rows), default=0.0)
    return {
        r["scenario"]: float(r["cost"])
        for r in rows
        if r["planner"] == REFERENCE_PLANNER and r["budget_s"] == largest and r["solved"] and r["status"] != "error"
    }


def _summary_row(key: tuple[str, str, float], group: list[dict[str, Any]], reference: float | None) -> SummaryRow:
    solved = [r for r in group if r["solved"] and r["status"] != "error"]
    first_median, first_q25, first_q75 = _quartiles([r["first_solution_s"] for r in solved])
    cost_median, cost_q25, cost_q75 = _quartiles([r["cost"] for r in solved])
    cost_min = min((float(r["cost"]) for r in solved), default=None)
    below = reference is not None and cost_min is not None and cost_min < reference * (1 - BELOW_TOLERANCE)
    return SummaryRow(
        scenario=key[0],
        planner=key[1],
        budget_s=key[2],
        derived=all(r["derived"] for r in group),
        runs=len(group),
        solved=len(solved),
        success_rate=len(solved) / len(group),
        first_solution_median_s=first_median,
        first_solution_q25_s=first_q25,
        first_solution_q75_s=first_q75,
        cost_median=cost_median,
        cost_q25=cost_q25,
        cost_q75=cost_q75,
        cost_min=cost_min,
        reference_cost=reference,
        cost_ratio=None if reference is None or cost_median is None else cost_median / reference,
        below_optimum=below,
        below_optimum_pct=100.0 * (reference - cost_min) / reference
        if below and reference is not None and cost_min is not None
        else None,
        memory_median_mb=_median(r["memory_mb"] for r in group),
        planner_peak_median_mb=_median(r["planner_peak_mb"] for r in group),
        step_checks_median=_median(r["step_checks"] for r in group),
        post_process_median_s=_median(r["post_process_s"] for r in solved),
        errors=sum(r["status"] == "error" for r in group),
        certification_failures=sum(r["certified"] is False for r in group),
    )


def summarize(rows: Sequence[dict[str, Any]]) -> list[SummaryRow]:
    """One SummaryRow per (scenario, planner, budget), in the rows' scenario and planner order, budgets ascending."""
    groups: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["scenario"], row["planner"], float(row["budget_s"])), []).append(row)
    scenario_rank = {s: i for i, s in enumerate(dict.fromkeys(r["scenario"] for r in rows))}
    planner_rank = {p: i for i, p in enumerate(dict.fromkeys(r["planner"] for r in rows))}
    order = sorted(groups, key=lambda k: (scenario_rank[k[0]], planner_rank[k[1]], k[2]))
    references = reference_costs(rows)
    return [_summary_row(key, groups[key], references.get(key[0])) for key in order]


# ---------------------------------------------------------------------------------------------
# markdown


def _num(value: float | None, fmt: str) -> str:
    return "" if value is None else format(value, fmt)


def _with_iqr(median: float | None, q25: float | None, q75: float | None, fmt: str) -> str:
    if median is None:
        return ""
    return f"{median:{fmt}} [{q25:{fmt}}, {q75:{fmt}}]"


def _notes(row: SummaryRow) -> str:
    notes = []
    if row.certification_failures:
        notes.append(f"**ERROR: {row.certification_failures} plan(s) NOT certified**")
    if row.errors:
        notes.append(f"**ERROR: {row.errors} run(s) failed**")
    if row.post_process_median_s is not None:
        notes.append(f"{_num(row.post_process_median_s, '.3g')} s after the A* plan")
    if row.below_optimum:
        notes.append(f"below the A* optimum: min {row.cost_min:.2f} ({row.below_optimum_pct:.2f} % below)")
    if row.derived:
        notes.append("read from the traces of the largest-budget runs")
    return "; ".join(notes)


COLUMNS = [
    "planner",
    "budget (s)",
    "runs",
    "solved",
    "1st solution (s): median [IQR]",
    "cost: median [IQR]",
    "min cost",
    "cost / A* opt.",
    "memory MB: RSS / planner",
    "step checks",
    "notes",
]


def _cells(row: SummaryRow) -> list[str]:
    memory = (
        ""
        if row.memory_median_mb is None
        else f"{row.memory_median_mb:.1f} / {_num(row.planner_peak_median_mb, '.1f')}"
    )
    return [
        row.planner,
        f"{row.budget_s:g}",
        str(row.runs),
        f"{row.solved} ({100 * row.success_rate:.0f} %)",
        _with_iqr(row.first_solution_median_s, row.first_solution_q25_s, row.first_solution_q75_s, ".3g"),
        _with_iqr(row.cost_median, row.cost_q25, row.cost_q75, ".2f"),
        _num(row.cost_min, ".2f"),
        _num(row.cost_ratio, ".3f"),
        memory,
        _num(row.step_checks_median, ".0f"),
        _notes(row),
    ]


def markdown_table(rows: Sequence[SummaryRow]) -> str:
    """A markdown table of summary rows (one scenario's, usually)."""
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "|".join("---" for _ in COLUMNS) + "|"]
    lines += ["| " + " | ".join(_cells(row)) + " |" for row in rows]
    return "\n".join(lines)
