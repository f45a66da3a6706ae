#!/usr/bin/env python3
"""Sweep engine throughput: N tiny points (paper case 2, 8 moves, plan only) on the local Dask
cluster with 1 and with 2 worker processes.

Per worker count (median of --runs sweeps, each into a fresh directory): points per second of the
execution phase (the cluster already up and its workers warmed up), the work per point (the
pipeline's own time, measured inside the worker) and the scheduling overhead per point, (workers x
execution time - total work) / N: what Dask, pickling and storing each row cost. Target (issue 15):
2 workers >= 1.8 x the points per second of 1 worker on a 2-core machine.
Writes benchmarks/results/bench_sweep.{csv,json}.

    python benchmarks/bench_sweep.py [--points 1000] [--runs 3] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
FIELDS = ["workers", "points", "runs", "startup_s", "execute_s", "points_per_s", "work_ms", "overhead_ms", "speedup"]
TARGET = 1.8


def sweep_text(points: int) -> str:
    return f"""name = "tiny_points"
[base]
scenario = "{ROOT / "scenarios" / "paper_case2.toml"}"
[axes]
moves = [8]
"scenario.seed" = {{stop = {points}}}
[run]
stop_after = "plan"
"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--runs", type=int, default=3, help="sweeps per worker count (medians)")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args(argv)
    if args.points < 1 or args.runs < 1 or min(args.workers) < 1:
        parser.error("--points, --runs and --workers must be >= 1")
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="mccd-bench-sweep-") as tmp:
        sweep = Path(tmp) / "sweep.toml"
        sweep.write_text(sweep_text(args.points), encoding="utf-8")
        for workers in args.workers:
            runs = []
            for run in range(args.runs):
                outcome = run_sweep(sweep, Path(tmp) / f"out_{workers}_{run}", workers=workers, progress=False)
                assert outcome.failed == 0, [r["message"] for r in outcome.rows if r["status"] != "ok"][:3]
                work = sum(float(r["wall_s"]) for r in outcome.rows)
                execute = outcome.timings["execute_s"]
                runs.append(
                    {
                        "startup_s": outcome.timings["startup_s"],
                        "execute_s": execute,
                        "points_per_s": args.points / execute,
                        "work_ms": 1e3 * work / args.points,
                        "overhead_ms": 1e3 * (workers * execute - work) / args.points,
                    }
                )
            median = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
            rows.append({"workers": workers, "points": args.points, "runs": args.runs, **median})
    base = rows[0]["points_per_s"]
    for row in rows:
        row["speedup"] = row["points_per_s"] / base
    print_table(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_csv(RESULTS / "bench_sweep.csv", FIELDS, rows)
    write_json(RESULTS / "bench_sweep.json", {"meta": machine_info(), "target_speedup": TARGET, "rows": rows}, indent=2)
    print(f"wrote {RESULTS / 'bench_sweep.csv'} and {RESULTS / 'bench_sweep.json'}")
    return 0


def print_table(rows: list[dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"mccd sweep: tiny points on the local Dask cluster (target: speed-up >= {TARGET:g})")
    for key in FIELDS:
        table.add_column(key, justify="right")
    for r in rows:
        table.add_row(*(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in FIELDS))
    Console(width=160).print(table)


if __name__ == "__main__":
    sys.exit(main())
