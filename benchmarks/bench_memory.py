#!/usr/bin/env python3
"""How closely the A*'s memory limit holds: the planner call's peak RSS growth against max_memory_mb.

Every bundled scenario, 8 and 4 moves, once per --limits value (MB), each run in a fresh worker
(mccd.bench.worker: the peak-RSS mark is reset after the scenario is loaded, so the growth is the
peak RSS during the call minus the RSS before it). The limit covers every structure that grows (the
search core's open list, node pool and duplicate table; the environment's move cache, intermediate
nodes and heuristic tables; the incumbent and diagnosis searches, each given what is left).

Target (issue 14): RSS growth <= the limit + 10 % on every row. Writes
benchmarks/results/bench_memory.{csv,json}.

    python benchmarks/bench_memory.py [--limits 16 64 256] [--time-limit 30] [--scenarios WORD ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import mccd
from mccd.bench.dispatch import execute_runs
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.bench.runs import RunSpec
from mccd.bench.scenarios import INFEASIBLE_SCENARIOS, PLANNER_SCENARIOS

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
RESULTS = ROOT / "benchmarks" / "results"

#: Issue 14's target: peak RSS growth <= the limit times this.
SLACK = 1.10

FIELDS = ["scenario", "moves", "limit_mb", "status", "planner_peak_mb", "rss_growth_mb", "growth_over_limit", "ok"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--limits", type=float, nargs="+", default=[16.0, 64.0, 256.0], help="max_memory_mb values")
    parser.add_argument("--time-limit", type=float, default=30.0, help="planner time limit per run (s)")
    parser.add_argument("--scenarios", nargs="+", default=None, metavar="WORD", help="only stems with these words")
    args = parser.parse_args(argv)
    if any(limit <= 0 for limit in args.limits) or args.time_limit <= 0:
        parser.error("--limits and --time-limit must be > 0")
    names = [
        n
        for n in (*PLANNER_SCENARIOS, *INFEASIBLE_SCENARIOS)
        if not args.scenarios or any(w in n for w in args.scenarios)
    ]
    if not names:
        parser.error("no scenario matches --scenarios")
    specs = [
        RunSpec(
            run_id=i,
            scenario=name,
            scenario_path=str(SCENARIOS / f"{name}.toml"),
            planner=f"astar-{moves}",
            budget_s=args.time_limit,
            seed=None,
            read_budgets=(args.time_limit,),
            max_memory_mb=limit,
        )
        for i, (name, moves, limit) in enumerate(
            (name, moves, limit) for name in names for moves in mccd.MOVE_COUNTS for limit in args.limits
        )
    ]
    rows: list[dict[str, Any]] = []
    for spec, record in zip(specs, execute_runs(specs, jobs=1), strict=True):
        limit = float(spec.max_memory_mb or 0)
        growth = record.memory_mb
        rows.append(
            {
                "scenario": spec.scenario,
                "moves": int(spec.planner.rsplit("-", 1)[1]),
                "limit_mb": limit,
                "status": record.status if not record.error else f"error: {record.error}",
                "planner_peak_mb": round(record.planner_peak_mb, 2),
                "rss_growth_mb": round(growth, 2),
                "growth_over_limit": round(growth / limit, 3),
                "ok": bool(growth <= SLACK * limit and not record.error),
            }
        )
    print_table(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_csv(RESULTS / "bench_memory.csv", FIELDS, rows)
    meta = {"machine": machine_info(), "time_limit_s": args.time_limit, "limits_mb": args.limits, "slack": SLACK}
    write_json(RESULTS / "bench_memory.json", {"meta": meta, "rows": rows}, indent=2)
    print(f"wrote {RESULTS / 'bench_memory.csv'} and {RESULTS / 'bench_memory.json'}")
    return 0 if all(r["ok"] for r in rows) else 1


def print_table(rows: list[dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"grid A*: peak RSS growth of the planner call against max_memory_mb (target <= {SLACK:g} x)")
    for key in FIELDS:
        table.add_column(key, justify="left" if key in ("scenario", "status") else "right")
    for r in rows:
        table.add_row(*("" if r[key] is None else str(r[key]) for key in FIELDS))
    Console(width=200).print(table)


if __name__ == "__main__":
    sys.exit(main())
