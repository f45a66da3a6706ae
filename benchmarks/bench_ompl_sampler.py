#!/usr/bin/env python3
"""OMPL's success with the uniform and the deformation-aware state sampler (OmplSettings.sampler).

Every (scenario, planner, sampler, seed) runs `mccd.plan` in its own fresh process pinned to one
core (`taskset`-like affinity), --jobs at a time; the solved plans are re-certified with
mccd.verify_plan. Prints per scenario, planner and sampler: solved / seeds, median time to the
first plan and median cost of the solved runs; writes benchmarks/results/bench_ompl_sampler.{csv,json}.

    python benchmarks/bench_ompl_sampler.py [--budget 10] [--seeds 10] [--jobs 2]
        [--scenarios four_clusters_square_swap eight_sparse_clusters] [--planners ompl-rrtconnect ...]

Target (issue 13): with the deformation sampler, four_clusters_square_swap and eight_sparse_clusters
solved in >= 8 of 10 seeds at 10 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import queue
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"

#: One run in a fresh interpreter: the result as one JSON line on stdout.
_RUN = """
import json, os, sys, mccd
os.sched_setaffinity(0, {int(sys.argv[6])})
scenario = mccd.load_scenario(sys.argv[1])
r = mccd.plan(scenario, planner=sys.argv[2], sampler=sys.argv[3], seed=int(sys.argv[4]), time_limit=float(sys.argv[5]))
certified = r.solved and mccd.verify_plan(scenario, mccd.plan_result_to_plan(scenario, r, planner=sys.argv[2])).valid
print(json.dumps({"status": str(r.status), "cost": r.cost if r.solved else None, "certified": bool(certified),
                  "first_solution_s": r.stats.first_solution_s if r.solved else None, "time_s": r.stats.time_s}))
"""


def run(scenario: str, planner: str, sampler: str, seed: int, budget: float, core: int) -> dict[str, Any]:
    path = ROOT / "scenarios" / f"{scenario}.toml"
    args = [sys.executable, "-c", _RUN, str(path), planner, sampler, str(seed), str(budget), str(core)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=budget * 3 + 60, check=False)
    row: dict[str, Any] = {"scenario": scenario, "planner": planner, "sampler": sampler, "seed": seed}
    if done.returncode != 0:
        return {**row, "status": f"crashed ({done.returncode}): {done.stderr.strip()[-200:]}", "certified": False}
    return {**row, **json.loads(done.stdout.strip().splitlines()[-1])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=float, default=10.0)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--scenarios", nargs="+", default=["four_clusters_square_swap", "eight_sparse_clusters"])
    parser.add_argument("--planners", nargs="+", default=["ompl-rrtconnect", "ompl-informed-rrtstar", "ompl-prmstar"])
    parser.add_argument("--samplers", nargs="+", default=["uniform", "deformation"])
    parser.add_argument("--out", type=Path, default=RESULTS / "bench_ompl_sampler")
    args = parser.parse_args()
    machine = machine_info()
    jobs = [
        (s, p, m, seed)
        for s in args.scenarios
        for p in args.planners
        for m in args.samplers
        for seed in range(1, args.seeds + 1)
    ]
    cores: queue.Queue[int] = queue.Queue()
    for core in sorted(os.sched_getaffinity(0))[: args.jobs]:
        cores.put(core)

    def pinned(job: tuple[str, str, str, int]) -> dict[str, Any]:
        core = cores.get()  # a core of its own for the whole run
        try:
            return run(*job, args.budget, core)
        finally:
            cores.put(core)

    with ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(pinned, jobs))
    print(f"| scenario | planner | sampler | certified / {args.seeds} | first plan s (median) | cost (median) |")
    print("|---|---|---|---|---|---|")
    summary = []
    for s in args.scenarios:
        for p in args.planners:
            for m in args.samplers:
                group = [r for r in rows if (r["scenario"], r["planner"], r["sampler"]) == (s, p, m)]
                solved = [r for r in group if r.get("certified")]
                first = statistics.median(r["first_solution_s"] for r in solved) if solved else math.nan
                cost = statistics.median(r["cost"] for r in solved) if solved else math.nan
                summary.append({"scenario": s, "planner": p, "sampler": m, "solved": len(solved), "seeds": len(group)})
                print(f"| {s} | {p} | {m} | {len(solved)} / {len(group)} | {first:.3g} | {cost:.2f} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(args.out.with_suffix(".csv"), list(dict.fromkeys(k for r in rows for k in r)), rows)
    write_json(args.out.with_suffix(".json"), {"machine": machine, "budget_s": args.budget, "rows": rows})
    return 0 if all("crashed" not in str(r["status"]) for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
