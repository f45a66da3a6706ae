#!/usr/bin/env python3
"""How fast Ctrl-C ends `mccd sweep` on its local Dask cluster (issue 26; target: under 2 s).

`tests/python/test_interrupt.py` asserts what an interrupt does (exit 130, one line, no process
left); how fast is measured here. Each try starts `mccd sweep` on twelve points that each plan
four_clusters_square_swap for 6 s (their time limit) on two local workers, waits until the first
point is stored (the workers are then a moment into the next points), sends SIGINT and measures
the wall time until the command has exited. ``--group``
sends it to the whole process group, as a terminal's Ctrl-C does; without it, to the command alone
(``kill -INT``). Prints the median, the minimum and the maximum over ``--runs`` tries.

    python benchmarks/bench_sweep_interrupt.py [--runs 5] [--group]
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Seconds after SIGINT at which a sweep still running counts as hung (it is killed, and counted as this).
GUARD_S = 60.0
SWEEP = f"""
name = "interrupt"
[base]
scenario = "{ROOT / "scenarios" / "four_clusters_square_swap.toml"}"
[axes]
moves = [8]
"scenario.timing.step_duration" = {{start = 10, stop = 22}}
[run]
stop_after = "plan"
time_limit_s = 6.0
"""


def one_try(directory: Path, group: bool) -> tuple[float, bool]:
    """Seconds from SIGINT to the exit of `mccd sweep`, sent once a point is stored, and whether
    it printed more than its one line ``interrupted`` (a traceback, Dask's logs)."""
    sweep, out = directory / "sweep.toml", directory / "out"
    sweep.write_text(SWEEP, encoding="utf-8")
    process = subprocess.Popen(
        [sys.executable, "-m", "mccd", "sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    while not any((out / "points").glob("*.json")):
        if process.poll() is not None:
            raise SystemExit(f"the sweep ended before a point was stored (exit {process.returncode})")
        time.sleep(0.01)
    time.sleep(0.2)  # the next points are running
    start = time.monotonic()
    (os.killpg if group else os.kill)(process.pid, signal.SIGINT)
    try:
        _, err = process.communicate(timeout=GUARD_S)
    except subprocess.TimeoutExpired:  # hung: counted as the guard
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        return GUARD_S, True
    seconds = time.monotonic() - start
    if process.returncode != 130:
        raise SystemExit(f"exit {process.returncode}, stderr: {err}")
    return seconds, err.strip() != "interrupted"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="tries")
    parser.add_argument("--group", action="store_true", help="SIGINT to the process group, as a terminal sends it")
    args = parser.parse_args()
    seconds = []
    for i in range(args.runs):
        with tempfile.TemporaryDirectory(prefix="mccd-interrupt-") as tmp:
            taken, noisy = one_try(Path(tmp), args.group)
        seconds.append(taken)
        print(
            f"try {i + 1}: {taken:.2f} s from SIGINT to exit{', and more than one line' if noisy else ''}", flush=True
        )
    print(
        f"Ctrl-C to exit while points run ({'process group' if args.group else 'the command alone'}): median "
        f"{statistics.median(seconds):.2f} s, min {min(seconds):.2f} s, max {max(seconds):.2f} s over {args.runs} tries"
    )


if __name__ == "__main__":
    main()
