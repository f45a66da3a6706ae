#!/usr/bin/env python3
"""Bounded suboptimality and incumbents of the grid A*: scenario x W x time budget.

For every scenario, suboptimality W and budget, one 8-move joint (P44) A* run in its own fresh
worker process pinned to one core (the same worker as `mccd bench`; the plan is re-certified
with `mccd.verify_plan` outside the timed part). Prints status, P44 cost, the proven lower bound
on the 8-move optimum (`stats.lower_bound`), the gap cost / bound - 1 (the returned plan is within
that of the grid optimum), the wall time and the expansions; writes
benchmarks/results/bench_suboptimal.{csv,json}. The A* is deterministic, so one run per cell.
With W > 1 each cell runs twice: stopping at the first plan, and --anytime (restarts with W
halved towards 1 until the optimum is proven or the budget ends).

    python benchmarks/bench_suboptimal.py [--weights 1 1.05 1.1 1.5] [--budgets 5 60] [--no-anytime]
                                          [--scenarios four eight_sparse_clusters_uneven diagonal]

Targets (issue 14): eight_sparse_clusters_uneven optimal within 60 s, or at W = 1.05 within 5 s;
sixteen_sparse_clusters at W = 1.1 within 60 s.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from mccd.bench.dispatch import execute_runs
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.bench.runs import RunSpec

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

DEFAULT_SCENARIOS = (
    "four_clusters_square_swap",
    "eight_sparse_clusters_uneven",
    "two_clusters_diagonal_box",
    "sixteen_sparse_clusters",
)
FIELDS = ["scenario", "weight", "anytime", "budget_s", "status", "cost", "lower_bound", "gap_pct", "wall_s", "expanded"]
FIELDS += ["verified"]


def run_cell(path: Path, weight: float, anytime: bool, budget: float, run_id: int) -> dict[str, Any]:
    spec = RunSpec(
        run_id, path.stem, str(path), "astar-8", budget, None, (budget,), suboptimality=weight, anytime=anytime
    )
    record = execute_runs([spec], jobs=1, progress=False)[0]
    bound = record.stats.get("lower_bound")
    has_plan = record.solved
    gap = 100 * (record.cost / bound - 1) if has_plan and bound and math.isfinite(bound) and bound > 0 else None
    return {
        "scenario": path.stem,
        "weight": weight,
        "anytime": anytime,
        "budget_s": budget,
        "status": record.status if not record.error else f"error: {record.error}",
        "cost": round(record.cost, 4) if has_plan else None,
        "lower_bound": round(bound, 4) if bound is not None and math.isfinite(bound) else bound,
        "gap_pct": None if gap is None else round(gap, 3),
        "wall_s": round(record.wall_s, 3),
        "expanded": record.stats.get("expanded"),
        "verified": record.certified,
    }


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--weights", type=float, nargs="+", default=[1.0, 1.05, 1.1, 1.5])
    parser.add_argument("--budgets", type=float, nargs="+", default=[5.0, 60.0])
    parser.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS))
    parser.add_argument(
        "--anytime", action=argparse.BooleanOptionalAction, default=True, help="also the anytime runs (W > 1)"
    )
    args = parser.parse_args(argv)
    rows = []
    for name in args.scenarios:
        path = Path(name) if Path(name).exists() else ROOT / "scenarios" / f"{name}.toml"
        for weight in args.weights:
            for anytime in (False, True) if args.anytime and weight > 1 else (False,):
                for budget in args.budgets:
                    rows.append(run_cell(path, weight, anytime, budget, len(rows)))
    table = Table(title="8-move joint A*: W x budget, one fresh pinned worker per cell")
    for key in FIELDS:
        table.add_column(key, justify="left" if key in ("scenario", "status") else "right")
    for row in rows:
        table.add_row(*("" if row[k] is None else str(row[k]) for k in FIELDS))
    Console(width=200).print(table)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_csv(RESULTS / "bench_suboptimal.csv", FIELDS, rows)
    write_json(RESULTS / "bench_suboptimal.json", {"machine": machine_info(), "rows": rows})
    print(f"wrote {RESULTS / 'bench_suboptimal.csv'} and {RESULTS / 'bench_suboptimal.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
