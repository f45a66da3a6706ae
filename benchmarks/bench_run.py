#!/usr/bin/env python3
"""What ``mccd run`` costs, stage by stage, and what it writes.

Runs ``mccd run CASE --out DIR --no-progress`` --runs times per case, each a fresh process as a
user starts it (Python start-up and imports included), and reads the seconds of every stage from
the run's ``summary.json`` (``timings_s``: check, plan, timing, simulate, verify, audit, then the
rendering stages of `mccd.render`: figures, animation, interactive, report). ``process`` is the
wall time of the whole command; ``other`` what the stages do not cover (start-up, imports,
printing, writing the plan, simulation and summary). Prints the medians, stage by stage, and the
files of the last run with their sizes; writes benchmarks/results/bench_run.{csv,json}.

    python benchmarks/bench_run.py [--runs 5] [--timing fixed|speed|auto] [--case scenarios/x.toml ...]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.render import RENDER_STAGES
from mccd.run_dir import SUMMARY_FILE

ROOT = Path(__file__).resolve().parents[1]
CASES = [ROOT / "scenarios" / "paper_case1.toml", ROOT / "scenarios" / "paper_case2.toml"]
#: The pipeline's own stages before rendering, in order (summary.json may hold more: write_plan, ...).
RUN_STAGES = ("check", "plan", "timing", "simulate", "verify", "audit")


def _files(directory: Path) -> dict[str, int]:
    """Every file of the run directory, with its size in bytes."""
    return {p.relative_to(directory).as_posix(): p.stat().st_size for p in sorted(directory.rglob("*")) if p.is_file()}


def _one_run(case: Path, out: Path, timing: str | None) -> tuple[float, dict[str, Any]]:
    command = [sys.executable, "-m", "mccd", "run", str(case), "--out", str(out), "--no-progress"]
    if timing is not None:
        command += ["--timing", timing]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    if not (out / SUMMARY_FILE).is_file():
        raise SystemExit(f"{case}: mccd run exited {done.returncode} without a summary:\n{done.stderr}")
    return wall, json.loads((out / SUMMARY_FILE).read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--timing", choices=("fixed", "speed", "auto"), help="step timing (default: the scenario's)")
    parser.add_argument("--case", type=Path, action="append", help="scenario (default: the two paper cases)")
    args = parser.parse_args()
    stages = (*RUN_STAGES, *RENDER_STAGES, "other", "process")
    rows, files = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.case or CASES:
            seconds: dict[str, list[float]] = {stage: [] for stage in stages}
            for k in range(args.runs):
                out = Path(tmp) / f"{case.stem}-{k}"
                wall, summary = _one_run(case, out, args.timing)
                timings = summary["timings_s"]
                for stage in (*RUN_STAGES, *RENDER_STAGES):
                    seconds[stage].append(float(timings.get(stage, 0.0)))
                seconds["process"].append(wall)
                seconds["other"].append(wall - sum(seconds[s][-1] for s in (*RUN_STAGES, *RENDER_STAGES)))
            sizes = _files(out)
            rows.append(
                {
                    "case": case.stem,
                    "status": summary["status"],
                    "exit_code": summary["exit_code"],
                    "timing": args.timing or "scenario",
                    "runs": args.runs,
                    **{f"median_{stage}_s": round(statistics.median(v), 4) for stage, v in seconds.items()},
                    **{f"max_{stage}_s": round(max(v), 4) for stage, v in seconds.items()},
                    "files": len(sizes),
                    "bytes": sum(sizes.values()),
                }
            )
            files += [{"case": case.stem, "file": name, "bytes": size} for name, size in sizes.items()]

    info = machine_info()
    print(
        f"bench_run: median (max) of {args.runs} fresh mccd run processes "
        f"({info['cpu_model']}, {info['cpu_count']} cores)"
    )
    width = 22
    print(f"{'stage':<12}" + "".join(f"{r['case']:>{width}}" for r in rows))
    print("-" * (12 + width * len(rows)))
    for stage in stages:
        cells = "".join(f"{r[f'median_{stage}_s']:>12.3f} s ({r[f'max_{stage}_s']:.2f})".rjust(width) for r in rows)
        print(f"{stage:<12}{cells}")
    print(f"{'status':<12}" + "".join(f"{r['status']:>{width}}" for r in rows))
    print()
    print(f"{'case':<13}{'file':<26}{'bytes':>12}")
    for f in files:
        print(f"{f['case']:<13}{f['file']:<26}{f['bytes']:>12,}")
    results = ROOT / "benchmarks" / "results"
    results.mkdir(parents=True, exist_ok=True)
    write_csv(results / "bench_run.csv", list(rows[0]), rows)
    write_json(results / "bench_run.json", {"runs": args.runs, "machine": info, "cases": rows, "files": files})
    return 0


if __name__ == "__main__":
    sys.exit(main())
