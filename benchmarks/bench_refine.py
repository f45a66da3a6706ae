#!/usr/bin/env python3
"""Certified convex refinement (mccd.refinement) on the planner scenarios, pinned to one core.

For every scenario of the planner benchmark: the grid A* plan (8 moves, joint cost, --time-limit),
the `sum`-cost grid plan (independence detection), the proven lower bound, then `refine_plan` from
the A* plan (the `sum` plan when the A* hits its limit) with the default seeds, --runs times.
Prints and writes (benchmarks/results/bench_refine.{csv,json}) per scenario: grid cost, refined
cost, the seed the best result came from, lower bound, gap = refined / bound - 1, the median
refinement time (all seeds, their `sum` plan excluded), convex programs solved and steps; every
refined plan is re-certified with mccd.verify_plan outside the timed part. With OMPL, the baseline
`astar+simplify`: OMPL's PathSimplifier (same certified motion validator) on the same seed plan
for 1 s, its cost and gap.

    python benchmarks/bench_refine.py [--runs 5] [--time-limit 60] [--scenarios paper eight]

Targets (issue 13, one core): gap < 1 % on every scenario; refinement < 0.5 s up to four clusters,
< 3 s for eight.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from pathlib import Path
from typing import Any

import mccd
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.bench.planners import SIMPLIFY_BUDGET_S
from mccd.bench.scenarios import PLANNER_SCENARIOS
from mccd.refinement import default_seeds, refine_plan

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def _time_target(clusters: int) -> float:
    return 0.5 if clusters <= 4 else 3.0


def bench(name: str, runs: int, time_limit: float) -> dict[str, Any]:
    scenario = mccd.load_scenario(ROOT / "scenarios" / f"{name}.toml")
    grid = mccd.plan(scenario, time_limit=time_limit)
    total = mccd.plan(scenario, cost="sum", time_limit=time_limit)
    primary = grid if grid.solved else total
    if not primary.solved:
        return {"scenario": name, "status": f"no seed ({grid.status}, sum {total.status})"}
    seed_plan = mccd.plan_result_to_plan(
        scenario, primary, planner="astar" if grid.solved else "astar-sum", cost_kind="joint" if grid.solved else "sum"
    )
    seeds = default_seeds(scenario, time_limit=time_limit)
    times, refined = [], None
    for _ in range(runs):
        began = time.perf_counter()
        refined, _result = refine_plan(scenario, seed_plan, seeds=seeds)
        times.append(time.perf_counter() - began)
    assert refined is not None and refined.refinement is not None
    verification = mccd.verify_plan(scenario, refined)
    simplified_cost = simplified_s = None
    if mccd.HAVE_OMPL:  # the baseline: OMPL's PathSimplifier on the same seed plan, same certified checks
        began = time.perf_counter()
        simplified = mccd.simplify_path_ompl(scenario.step_checker(), seed_plan.waypoints, SIMPLIFY_BUDGET_S)
        simplified_s = time.perf_counter() - began
        simplified_cost = mccd.plan_cost(simplified)
    seconds = statistics.median(times)
    bound = float(refined.lower_bound or math.nan)
    return {
        "scenario": name,
        "clusters": scenario.num_clusters,
        "status": "ok" if verification.valid else "ERROR: refined plan not certified",
        "grid_cost": float(grid.cost) if grid.solved else None,
        "grid_status": str(grid.status),
        "sum_plan_cost": float(total.cost) if total.solved else None,
        "refined_cost": refined.cost,
        "simplified_cost": simplified_cost,
        "simplified_gap_percent": None
        if simplified_cost is None
        else 100 * float(mccd.optimality_gap(simplified_cost, bound) or math.nan),
        "simplify_s": simplified_s,
        "best_seed": refined.refinement["seed"],
        "lower_bound": refined.lower_bound,
        "gap_percent": None if refined.gap is None else 100 * refined.gap,
        "refine_s_median": seconds,
        "refine_s_min": min(times),
        "refine_s_max": max(times),
        "time_target_s": _time_target(scenario.num_clusters),
        "programs": refined.refinement["iterations"],
        "steps": refined.num_steps,
        "meets_targets": bool(
            verification.valid
            and refined.gap is not None
            and refined.gap < 0.01
            and seconds < _time_target(scenario.num_clusters)
        ),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=60.0, help="grid planners' budget (s)")
    parser.add_argument("--scenarios", nargs="+", default=None, help="keep scenarios whose name contains a word")
    parser.add_argument("--out", type=Path, default=RESULTS / "bench_refine")
    args = parser.parse_args()
    machine = machine_info()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as the targets say
    names = [n for n in PLANNER_SCENARIOS if args.scenarios is None or any(w in n for w in args.scenarios)]
    rows = [bench(name, args.runs, args.time_limit) for name in names]
    columns = [
        "scenario",
        "grid_cost",
        "refined_cost",
        "simplified_cost",
        "best_seed",
        "lower_bound",
        "gap_percent",
        "simplified_gap_percent",
        "refine_s_median",
        "programs",
        "steps",
        "meets_targets",
        "status",
    ]
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))
    for row in rows:
        cells = [row.get(c) for c in columns]
        print("| " + " | ".join(f"{c:.6g}" if isinstance(c, float) else str(c) for c in cells) + " |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(key for row in rows for key in row))
    write_csv(args.out.with_suffix(".csv"), fields, rows)
    write_json(args.out.with_suffix(".json"), {"machine": machine, "runs": args.runs, "rows": rows})
    return 0 if all(r.get("status") == "ok" for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
