"""Runs every atheris fuzz target for a while and prints executions and seconds per target.

    python tests/fuzz/run.py [--seconds 60] [--targets scenario plan npz cli] [--out build/fuzz] [--jobs N]

Each target runs in its own process (libFuzzer's -max_total_time), --jobs of them at a time (one per
core by default: each fuzzer is single-threaded, so side by side they lose no executions), with a
corpus directory OUT/corpus/TARGET seeded here (scenarios/*.toml; a plan and a simulation of
paper_case1, made with the installed mccd) and kept between runs, so longer or repeated runs go
deeper. A crash, a timeout (-timeout, seconds per input) or an out-of-memory input saves the input as
OUT/artifacts/TARGET/crash-* (or timeout-*, oom-*) and makes this script exit 1. The table is also
written to OUT/results.json.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
TARGETS = ("scenario", "plan", "npz", "cli")
#: libFuzzer's closing line, e.g. "Done 12345 runs in 60 second(s)".
DONE = re.compile(r"Done (\d+) runs in (\d+) second")
#: Seconds one input may take before it counts as a hang (a planner past its limit, a reader stuck).
INPUT_TIMEOUT_S = 30
RSS_LIMIT_MB = 2048


def seed(target: str, corpus: Path) -> None:
    """Puts the seed inputs of ``target`` into ``corpus`` (files already there stay)."""
    corpus.mkdir(parents=True, exist_ok=True)
    if target == "scenario":
        for path in sorted((REPO / "scenarios").glob("*.toml")):
            shutil.copy(path, corpus / path.name)
        return
    if target == "cli":
        return  # the words are chosen from the parser's options and fixed files: libFuzzer starts from nothing
    import mccd

    scenario = mccd.load_scenario(REPO / "scenarios" / "paper_case1.toml")
    result = mccd.plan(scenario, progress=None)
    plan = mccd.plan_result_to_plan(scenario, result)
    if target == "plan":
        mccd.write_plan(corpus / "paper_case1.json", plan)
        (corpus / "empty_object.json").write_text("{}")
    elif target == "npz":
        # Few stored samples keep the seed small: libFuzzer mutates faster on short inputs.
        sim = mccd.simulate(scenario, plan, decimation=200, progress=False)
        mccd.save_npz(corpus / "paper_case1.npz", sim)


def run(target: str, seconds: int, out: Path) -> dict[str, object]:
    """Fuzzes ``target`` for ``seconds`` from its (already seeded) corpus and returns its table row."""
    corpus = out / "corpus" / target
    artifacts = out / "artifacts" / target
    artifacts.mkdir(parents=True, exist_ok=True)
    command = [
        sys.executable,
        str(HERE / f"fuzz_{target}.py"),
        str(corpus),
        f"-max_total_time={seconds}",
        f"-timeout={INPUT_TIMEOUT_S}",
        f"-rss_limit_mb={RSS_LIMIT_MB}",
        f"-artifact_prefix={artifacts}/",
        "-print_final_stats=1",
    ]
    start = time.perf_counter()
    proc = subprocess.run(command, cwd=HERE, capture_output=True, text=True, errors="replace")
    wall = time.perf_counter() - start
    log = proc.stdout + proc.stderr
    (out / f"{target}.log").write_text(log)
    done = DONE.search(log)
    runs = re.findall(r"stat::number_of_executed_units:\s*(\d+)", log)
    return {
        "target": target,
        "ok": proc.returncode == 0,
        "executions": int(done.group(1)) if done else (int(runs[-1]) if runs else None),
        "seconds": round(wall, 1),
        "corpus_files": sum(1 for _ in corpus.iterdir()),
        "artifacts": sorted(p.name for p in artifacts.iterdir()),
        "log": str(out / f"{target}.log"),
    }


def main() -> int:
    cli = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    cli.add_argument("--seconds", type=int, default=60, help="fuzzing time per target")
    cli.add_argument("--targets", nargs="+", choices=TARGETS, default=list(TARGETS))
    cli.add_argument("--out", type=Path, default=REPO / "build" / "fuzz")
    cli.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="targets fuzzed at a time")
    args = cli.parse_args()
    if args.jobs < 1:
        cli.error("--jobs must be at least 1")
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    for target in args.targets:  # in this process, before the fuzzers start: seeding imports and runs mccd
        seed(target, out / "corpus" / target)
    print(f"{'target':<10} {'ok':<4} {'executions':>10} {'seconds':>8} {'corpus':>7}  artifacts")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:  # threads only wait for their fuzzer processes
        results = list(pool.map(lambda target: run(target, args.seconds, out), args.targets))
    for row in results:
        print(
            f"{row['target']:<10} {'yes' if row['ok'] else 'NO':<4} {row['executions']!s:>10} {row['seconds']:>8} "
            f"{row['corpus_files']:>7}  {' '.join(row['artifacts']) or '-'}",  # type: ignore[arg-type]
            flush=True,
        )
        if not row["ok"]:
            print(f"  see {row['log']}", flush=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    return 0 if all(row["ok"] for row in results) else 1


if __name__ == "__main__":
    sys.exit(main())
