#!/usr/bin/env python3
"""How closely the planners keep their limits: time-limit overshoot, progress-stop and Ctrl-C latency.

The tests assert what a limit does (the status, the callback not called again, an interrupt
ending the run); how fast it does it is measured here, in fresh processes, median and maximum of
--runs runs:

* time limit: wall time of `mccd.plan` minus the limit, for the A* (8 and 4 moves, on
  four_clusters_square_swap, which takes tens of seconds to solve; its per-cluster diagnosis shares
  the budget) and every OMPL planner of this build (on infeasible_walled_goal, never solved);
* progress stop: wall time from the callback's first False to the return of `mccd.plan`;
* Ctrl-C: wall time from SIGINT (0.5 s into a run with a budget of days) to KeyboardInterrupt.

With --sweep, only the time-limit overshoot, of every OMPL planner on every bundled scenario, seeds
1..--runs (a run that has not returned after --guard seconds is killed and counted as hung, its
overshoot as at least guard - limit: OMPL 1.5's informed sampler once looped for minutes).

Targets: time-limit overshoot <= 10 % of the limit + 0.1 s (issue 14, also with operator
decomposition off: the `astar-od-off` rows); progress-stop and Ctrl-C latencies <= 10 % + 0.5 s.
Writes benchmarks/results/bench_limits.{csv,json} (bench_limits_sweep.* with --sweep).

    python benchmarks/bench_limits.py [--runs 5] [--limit 1.0] [--sweep] [--guard 60]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
from pathlib import Path
from typing import Any

import mccd
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
RESULTS = ROOT / "benchmarks" / "results"

#: Issue 14's target for the time limit: overshoot <= 10 % of the limit + this (the latencies: + 0.5 s).
TIME_LIMIT_SLACK_S = 0.1
#: The pseudo-planner name of the A* with operator decomposition off.
OD_OFF = "astar-od-off"

# One measurement in a fresh process; prints a JSON number (seconds).
_PROBE = (
    f"OD_OFF = {OD_OFF!r}\n"
    + """
import json, os, signal, sys, threading, time
import mccd
kind, planner, scenario_path, moves, limit, seed = sys.argv[1:7]
seed = None if seed == "-" else int(seed)
scenario = mccd.load_scenario(scenario_path)
moves = None if moves == "-" else int(moves)
limit = float(limit)
options = {}
if planner == OD_OFF:  # the A* without operator decomposition: long enumerations in one expansion
    planner, options = "astar", {"operator_decomposition": False}
if kind == "time_limit":
    t0 = time.perf_counter()
    result = mccd.plan(scenario, planner=planner, moves=moves, time_limit=limit, seed=seed, **options)
    assert seed is not None or result.status in ("time_limit", "no_solution"), result.status
    print(json.dumps(time.perf_counter() - t0 - limit))
elif kind == "progress_stop":
    stopped = []
    def progress(stats):
        stopped.append(time.perf_counter())
        return False
    result = mccd.plan(
        scenario, planner=planner, moves=moves, time_limit=1e6, max_memory_mb=1e6, progress=progress, **options
    )
    print(json.dumps(time.perf_counter() - stopped[0]))
else:  # ctrl_c
    sent = []
    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(0.5, interrupt).start()
    try:
        mccd.plan(scenario, planner=planner, moves=moves, time_limit=1e6, max_memory_mb=1e6, **options)
    except KeyboardInterrupt:
        print(json.dumps(time.perf_counter() - sent[0]))
"""
)


def probe(
    kind: str, planner: str, scenario: str, moves: int | None, limit: float, seed: int | None = None, guard: float = 120
) -> float:
    """The measurement in seconds; inf when the run had not returned after `guard` seconds (killed)."""
    try:
        done = subprocess.run(
            [
                sys.executable,
                "-c",
                _PROBE,
                kind,
                planner,
                str(SCENARIOS / f"{scenario}.toml"),
                str(moves or "-"),
                str(limit),
                str(seed or "-"),
            ],
            capture_output=True,
            text=True,
            check=True,
            timeout=guard,
        )
    except subprocess.TimeoutExpired:
        return float("inf")
    except subprocess.CalledProcessError as error:
        if seed is None:
            raise
        # A sweep run that raised: reported (NaN), the sweep goes on.
        print(f"  {planner} on {scenario}, seed {seed} failed: {error.stderr.strip().splitlines()[-1:]}", flush=True)
        return float("nan")
    return float(json.loads(done.stdout.strip().splitlines()[-1]))


def cases() -> list[tuple[str, str, str, int | None]]:
    """(measurement, planner, scenario, moves) of this build."""
    out: list[tuple[str, str, str, int | None]] = []
    for kind in ("time_limit", "progress_stop", "ctrl_c"):
        for moves in mccd.MOVE_COUNTS:
            out.append((kind, "astar", "four_clusters_square_swap", moves))
            out.append((kind, OD_OFF, "four_clusters_square_swap", moves))
        out += [(kind, p, "infeasible_walled_goal", None) for p in mccd.available_planners() if p.startswith("ompl-")]
    return out


def sweep(runs: int, limit: float, guard: float) -> int:
    """Time-limit overshoot per OMPL planner and bundled scenario, seeds 1..runs; 0 when all meet the target."""
    target = 0.1 * limit + 0.5
    planners = [p for p in mccd.available_planners() if p.startswith("ompl-")]
    rows: list[dict[str, Any]] = []
    for scenario in sorted(path.stem for path in SCENARIOS.glob("*.toml")):
        for planner in planners:
            values = [probe("time_limit", planner, scenario, None, limit, seed, guard) for seed in range(1, runs + 1)]
            failed = sum(1 for v in values if math.isnan(v))
            hung = sum(1 for v in values if v == float("inf"))
            values = [v for v in values if not math.isnan(v)] or [float("inf")]  # all failed: no figure
            finite = [v for v in values if v != float("inf")]
            row = {
                "planner": planner,
                "scenario": scenario,
                "limit_s": limit,
                "seeds": runs,
                "hung": hung,
                "failed": failed,
                "median_s": round(statistics.median(values), 4) if finite else None,
                "max_s": round(max(finite), 4) if len(finite) == len(values) else None,
                "per_seed_s": [round(v, 4) if v != float("inf") else None for v in values],
                "target_s": round(target, 3),
                "meets_target": not failed and len(finite) == len(values) and max(values) <= target,
            }
            rows.append(row)
            shown = "HUNG" if row["max_s"] is None else f"{row['max_s']:7.3f} s"
            print(
                f"{scenario:<34} {planner:<22} median {row['median_s']} s  max {shown}  "
                f"({'ok' if row['meets_target'] else 'MISSED'})",
                flush=True,
            )
    overshoots = sorted(v for r in rows for v in r["per_seed_s"] if v is not None)
    hung = sum(r["hung"] for r in rows)
    print(
        f"{len(overshoots) + hung} runs: overshoot median {statistics.median(overshoots):.3f} s, "
        f"90th percentile {overshoots[int(0.9 * (len(overshoots) - 1))]:.3f} s, max {overshoots[-1]:.3f} s, "
        f"{hung} hung (target <= {target:g} s)"
    )
    RESULTS.mkdir(parents=True, exist_ok=True)
    csv_rows = [{k: v for k, v in r.items() if k != "per_seed_s"} for r in rows]
    write_csv(RESULTS / "bench_limits_sweep.csv", list(csv_rows[0]), csv_rows)
    meta = {"machine": machine_info(), "seeds": runs, "limit_s": limit, "guard_s": guard}
    write_json(RESULTS / "bench_limits_sweep.json", {"meta": meta, "rows": rows}, indent=2)
    print(f"wrote {RESULTS / 'bench_limits_sweep.csv'} and {RESULTS / 'bench_limits_sweep.json'}")
    return 0 if all(r["meets_target"] for r in rows) else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per case (median and maximum)")
    parser.add_argument("--limit", type=float, default=1.0, help="the time limit of the time-limit runs (s)")
    parser.add_argument(
        "--sweep", action="store_true", help="time-limit overshoot of every OMPL planner on every scenario"
    )
    parser.add_argument("--guard", type=float, default=60.0, help="with --sweep: seconds before a run counts as hung")
    args = parser.parse_args(argv)
    if args.sweep:
        return sweep(args.runs, args.limit, args.guard)
    rows: list[dict[str, Any]] = []
    for kind, planner, scenario, moves in cases():
        target = 0.1 * args.limit + TIME_LIMIT_SLACK_S if kind == "time_limit" else 0.1 * args.limit + 0.5
        values = [probe(kind, planner, scenario, moves, args.limit) for _ in range(args.runs)]
        row = {
            "measurement": kind,
            "planner": planner if moves is None else f"{planner}-{moves}",
            "scenario": scenario,
            "runs": args.runs,
            "median_s": round(statistics.median(values), 4),
            "max_s": round(max(values), 4),
            "target_s": round(target, 3),
            "meets_target": max(values) <= target,
        }
        rows.append(row)
        print(
            f"{kind:<14} {row['planner']:<24} median {row['median_s']:>7.3f} s  max {row['max_s']:>7.3f} s  "
            f"(target <= {target:g} s: {'ok' if row['meets_target'] else 'MISSED'})",
            flush=True,
        )
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_csv(RESULTS / "bench_limits.csv", list(rows[0]), rows)
    meta = {"machine": machine_info(), "runs": args.runs, "limit_s": args.limit}
    write_json(RESULTS / "bench_limits.json", {"meta": meta, "rows": rows}, indent=2)
    print(f"wrote {RESULTS / 'bench_limits.csv'} and {RESULTS / 'bench_limits.json'}")
    return 0 if all(r["meets_target"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
