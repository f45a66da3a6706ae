#!/usr/bin/env python3
"""Optimal joint grid A* on the scenarios, every run in its own fresh worker process pinned to one core.

For every scenario under scenarios/ and both move modes (8 and 4) it runs `mccd.plan` --runs
times with the joint P44 cost (and, for the eight-cluster scenarios, also with `cost="sum"`, which
`mccd.plan` solves with independence detection) and prints status, P44 cost, steps, expanded and
generated nodes, the median wall time of the planner call, the planner's own peak memory
(`stats.peak_memory_mb`) and the worker's RSS growth during the call. The runs go through the same
worker as `mccd bench` (`mccd.bench.worker`: pinned to a core, peak RSS reset after loading, the
solved plan re-certified with `mccd.verify_plan` outside the timed part). Writes
benchmarks/results/bench_astar.{csv,json}.

    python benchmarks/bench_astar.py [--time-limit 60] [--runs 3] [--scenarios paper three]
                                     [--moves 8 4] [--costs joint sum]

`--scenarios` keeps the scenarios whose file stem contains any of the given words. A run that
hits the time or memory limit is not repeated (the row's `runs` says how many ran).

Targets, one core of the 2-core machine: paper cases 1 and 2 < 1 s each in both move
modes; three clusters < 10 s; four clusters < 60 s; eight sparse clusters < 60 s (P44 cost, or
`--cost sum` with independence detection).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path
from typing import Any

import mccd
from mccd.bench.dispatch import execute_runs
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.bench.planners import ASTAR_MAX_MEMORY_MB
from mccd.bench.runs import RunRecord, RunSpec
from mccd.bench.scenarios import INFEASIBLE_SCENARIOS, PLANNER_SCENARIOS

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
RESULTS = ROOT / "benchmarks" / "results"

#: Wall-time targets (s) by scenario stem (both move modes).
TARGETS = {
    "paper_case1": 1.0,
    "paper_case2": 1.0,
    "three_clusters_crossing": 10.0,
    "four_clusters_square_swap": 60.0,
    "eight_sparse_clusters": 60.0,
    "eight_sparse_clusters_uneven": 60.0,
}

#: Scenarios that also get a `cost="sum"` row by default (the eight-cluster target allows either cost).
SUM_TOO = ("eight_sparse_clusters", "eight_sparse_clusters_uneven")

#: Table order: these first, then the rest alphabetically.
ORDER = [*PLANNER_SCENARIOS, *INFEASIBLE_SCENARIOS]

#: Statuses after which a row is not run again: a limit says what it has to say once.
LIMIT_STATUSES = (mccd.PlanStatus.TIME_LIMIT, mccd.PlanStatus.MEMORY_LIMIT)

FIELDS = [
    "scenario",
    "clusters",
    "grid",
    "moves",
    "cost_kind",
    "status",
    "cost",
    "objective",
    "lower_bound",
    "steps",
    "expanded",
    "intermediate_expanded",
    "generated",
    "step_checks",
    "cache_hits",
    "median_s",
    "min_s",
    "max_s",
    "runs",
    "planner_peak_mb",
    "rss_growth_mb",
    "diagnosis",
    "verified",
    "target_s",
    "meets_target",
]


def run_row(path: Path, moves: int, cost_kind: str, runs: int, time_limit: float, first_id: int) -> list[RunRecord]:
    """Up to ``runs`` runs of one scenario / move mode / cost, each in a fresh worker; stops after a limit."""
    records: list[RunRecord] = []
    for k in range(runs):
        spec = RunSpec(first_id + k, path.stem, str(path), f"astar-{moves}", time_limit, None, (time_limit,), cost_kind)
        records += execute_runs([spec], jobs=1, progress=False)
        if records[-1].status == "error" or records[-1].status in LIMIT_STATUSES:
            break
    return records


def _rounded(value: float | None, digits: int) -> float | None:
    """``value`` rounded; None for a missing or NaN one (inf stays: no plan exists)."""
    if value is None or math.isnan(value):
        return None
    return value if math.isinf(value) else round(value, digits)


def row_of(path: Path, moves: int, cost_kind: str, records: list[RunRecord]) -> dict[str, Any]:
    """The table row of one scenario / move mode / cost from its runs (the last one's counters)."""
    scenario = mccd.load_scenario(path)
    last = records[-1]
    times = [r.wall_s for r in records]
    has_plan = last.solved  # solved, or a limit with the best plan found (incumbents)
    solved = last.status == "solved"
    target = TARGETS.get(path.stem)
    median = statistics.median(times)
    nx, ny = scenario.grid.shape
    return {
        "scenario": path.stem,
        "clusters": scenario.num_clusters,
        "grid": f"{nx}x{ny}",
        "moves": moves,
        "cost_kind": cost_kind,
        "status": last.status if not last.error else f"error: {last.error}",
        "cost": round(last.cost, 6) if has_plan else None,
        "objective": round(last.objective, 6) if has_plan else None,
        "lower_bound": _rounded(last.stats.get("lower_bound"), 4),
        "steps": last.steps,
        **{
            key: last.stats.get(key)
            for key in ("expanded", "intermediate_expanded", "generated", "step_checks", "cache_hits")
        },
        "median_s": round(median, 4),
        "min_s": round(min(times), 4),
        "max_s": round(max(times), 4),
        "runs": len(records),
        "planner_peak_mb": round(last.planner_peak_mb, 2),
        "rss_growth_mb": round(max(r.memory_mb for r in records), 1),
        "diagnosis": last.diagnosis,
        "verified": last.certified,
        "target_s": target,
        "meets_target": None if target is None else bool(solved and last.certified and median < target),
    }


def print_table(rows: list[dict[str, Any]]) -> None:
    columns = [
        ("scenario", "scenario"),
        ("moves", "mv"),
        ("cost_kind", "cost fn"),
        ("status", "status"),
        ("cost", "P44 cost"),
        ("lower_bound", "bound"),
        ("steps", "steps"),
        ("expanded", "expanded"),
        ("generated", "generated"),
        ("median_s", "median s"),
        ("planner_peak_mb", "peak MB"),
        ("rss_growth_mb", "RSS +MB"),
        ("diagnosis", "diagnosis"),
        ("meets_target", "target"),
    ]

    def cell(r: dict[str, Any], key: str) -> str:
        v = r[key]
        if key == "meets_target":
            return "-" if v is None else (f"< {r['target_s']:g} s ok" if v else f"< {r['target_s']:g} s MISSED")
        if key == "cost" and v is not None:
            return f"{v:.4f}"
        return "" if v is None else str(v)

    from rich.console import Console
    from rich.table import Table

    table = Table(title="grid A*: median wall time of the runs, each in a fresh worker pinned to one core")
    for key, title in columns:
        table.add_column(title, justify="left" if key in ("scenario", "cost_kind", "status", "diagnosis") else "right")
    for r in rows:
        table.add_row(*(cell(r, key) for key, _title in columns))
    Console(width=220).print(table)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--time-limit", type=float, default=60.0, help="planner time limit per run (s)")
    parser.add_argument("--runs", type=int, default=3, help="runs per scenario, cost and move mode (median)")
    parser.add_argument(
        "--scenarios",
        nargs="+",
        default=None,
        metavar="WORD",
        help="only scenarios whose file stem contains one of these words",
    )
    parser.add_argument("--moves", type=int, nargs="+", choices=mccd.MOVE_COUNTS, default=list(mccd.MOVE_COUNTS))
    parser.add_argument(
        "--costs",
        nargs="+",
        choices=list(mccd.CostKind),
        default=None,
        help="cost functions (default: joint everywhere, plus sum for the eight-cluster scenarios)",
    )
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be >= 1")
    if args.time_limit <= 0:
        parser.error("--time-limit must be > 0")

    rank = {name: i for i, name in enumerate(ORDER)}
    paths = sorted(SCENARIOS.glob("*.toml"), key=lambda p: (rank.get(p.stem, len(ORDER)), p.stem))
    if args.scenarios:
        paths = [p for p in paths if any(w in p.stem for w in args.scenarios)]
    if not paths:
        parser.error("no scenario matches --scenarios")
    rows = []
    for path in paths:
        costs = args.costs or (["joint", "sum"] if path.stem in SUM_TOO else ["joint"])
        for cost_kind in costs:
            for moves in args.moves:
                records = run_row(path, moves, cost_kind, args.runs, args.time_limit, first_id=len(rows) * args.runs)
                row = row_of(path, moves, cost_kind, records)
                rows.append(row)
                print(
                    f"{row['scenario']:<30} {cost_kind:<5} moves {moves}: {row['status']:<15} "
                    f"{row['median_s']:>9.3f} s (expanded {row['expanded']}, peak {row['planner_peak_mb']} MB, "
                    f"RSS +{row['rss_growth_mb']} MB)",
                    file=sys.stderr,
                    flush=True,
                )
    print_table(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_csv(RESULTS / "bench_astar.csv", FIELDS, rows)
    meta = {
        "machine": machine_info(),
        "time_limit_s": args.time_limit,
        "runs": args.runs,
        "planner_max_memory_mb": ASTAR_MAX_MEMORY_MB,
    }
    write_json(RESULTS / "bench_astar.json", {"meta": meta, "rows": rows}, indent=2)
    print(f"wrote {RESULTS / 'bench_astar.csv'} and {RESULTS / 'bench_astar.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
