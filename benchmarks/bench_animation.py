#!/usr/bin/env python3
"""How long the flight animation takes, on one core: GIF and MP4 of the paper cases at the defaults.

Makes a run directory per case (``mccd run``, into a temporary directory unless --runs-dir is given),
then renders each case and format --repeats times, every render in a fresh process pinned to core 0
(``taskset -c 0``; ffmpeg, its child, is pinned with it). Reports the median and largest wall time of
`mccd.animation.write_animation` (imports and loading the run excluded), the CPU time of the Python
process and of ffmpeg, the frame count and the file size. Then profiles one GIF render per case
(cProfile, in this process, pinned to core 0) and prints where the time goes.

Target: a paper case in under 20 s on one core. Writes benchmarks/results/bench_animation.{csv,json}.

    python benchmarks/bench_animation.py [--repeats 3] [--runs-dir DIR] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import mccd
from mccd.animation import DEFAULT_DPI, DEFAULT_FPS, DEFAULT_LENGTH_S, ffmpeg_exe, write_animation
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper_case1", "paper_case2")
TARGET_S = 20.0

# One render in a fresh process: prints wall and CPU seconds of write_animation, and the file size.
_RENDER = """
import json, resource, sys, time
import mccd
from mccd.animation import write_animation
run = mccd.load_run(sys.argv[1])
start, cpu = time.perf_counter(), time.process_time()
path = write_animation(run, sys.argv[2], progress=False)
wall, cpu = time.perf_counter() - start, time.process_time() - cpu
child = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"wall_s": wall, "cpu_s": cpu, "ffmpeg_cpu_s": child.ru_utime + child.ru_stime,
                  "bytes": path.stat().st_size}))
"""

# (label, file suffix, function name): the phases of a render, by their functions' cumulative time.
_PHASES = (
    ("frame data (flight_frames: windows, violations, margins)", "flight_frames.py", "flight_frames"),
    ("figure and static background (_Scene.__init__)", "animation.py", "__init__"),
    ("GIF palette (palette_from)", "gif_stream.py", "palette_from"),
    ("drawing frames (_Scene.render: update artists, blit)", "animation.py", "render"),
    ("  text, here and in the background (matplotlib Text.draw)", "matplotlib/text.py", "draw"),
    ("GIF encoding (GifStream.add: quantise, diff, LZW)", "gif_stream.py", "add"),
    ("  palette lookups, here and for the palette (Image.quantize)", "PIL/Image.py", "quantize"),
)


def _pin() -> list[str]:
    return ["taskset", "-c", "0"] if shutil.which("taskset") else []


def make_runs(directory: Path) -> dict[str, Path]:
    """A run directory per case (reused when it holds a run of the case already)."""
    runs = {}
    for case in CASES:
        out = directory / case
        if not (out / "sim.npz").is_file():
            outcome = mccd.run_pipeline(ROOT / "scenarios" / f"{case}.toml", out, progress=False)
            if outcome.sim is None:
                raise SystemExit(f"{case}: no simulation ({outcome.status})")
        runs[case] = out
    return runs


def render_once(run_dir: Path, target: Path) -> dict[str, float]:
    done = subprocess.run(
        [*_pin(), sys.executable, "-c", _RENDER, str(run_dir), str(target)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def profile_gif(run_dir: Path, target: Path) -> tuple[float, list[tuple[str, float]], str]:
    """(total seconds, [(phase, seconds)], the top functions by own time) of one GIF render."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    run = mccd.load_run(run_dir)
    profiler = cProfile.Profile()
    profiler.enable()
    write_animation(run, target, progress=False)
    profiler.disable()
    stats = pstats.Stats(profiler)
    entries = stats.stats  # type: ignore[attr-defined]
    total = max(ct for (_cc, _nc, _tt, ct, _callers) in entries.values())
    phases = []
    for label, suffix, name in _PHASES:
        seconds = sum(
            ct
            for (file, _line, func), (_cc, _nc, _tt, ct, _callers) in entries.items()
            if file.endswith(suffix) and func == name
        )
        phases.append((label, seconds))
    top = io.StringIO()
    pstats.Stats(profiler, stream=top).sort_stats("tottime").print_stats(12)
    return total, phases, top.getvalue()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="renders per case and format (median)")
    parser.add_argument("--runs-dir", type=Path, default=None, help="where the run directories are (made if missing)")
    parser.add_argument("--out-dir", type=Path, default=None, help="where the animations go (default: a temp dir)")
    args = parser.parse_args()

    formats = [".gif"]
    try:
        ffmpeg_exe()
        formats.append(".mp4")
    except mccd.NotAvailableError as exc:
        print(f"no MP4: {exc}", file=sys.stderr)

    with tempfile.TemporaryDirectory(prefix="bench_animation_") as scratch:
        runs = make_runs(args.runs_dir or Path(scratch) / "runs")
        out_dir = args.out_dir or Path(scratch) / "animations"
        out_dir.mkdir(parents=True, exist_ok=True)
        frames = round(DEFAULT_FPS * DEFAULT_LENGTH_S)
        rows: list[dict[str, Any]] = []
        for case, run_dir in runs.items():
            run = mccd.load_run(run_dir)
            assert run.sim is not None
            for suffix in formats:
                target = out_dir / f"{case}{suffix}"
                results = [render_once(run_dir, target) for _ in range(args.repeats)]
                wall = [r["wall_s"] for r in results]
                rows.append(
                    {
                        "case": case,
                        "format": suffix[1:],
                        "uavs": run.sim.num_uavs,
                        "flight_s": run.sim.duration,
                        "frames": frames,
                        "fps": DEFAULT_FPS,
                        "dpi": DEFAULT_DPI,
                        "median_s": round(statistics.median(wall), 3),
                        "max_s": round(max(wall), 3),
                        "median_ms_per_frame": round(1000 * statistics.median(wall) / frames, 2),
                        "median_cpu_s": round(statistics.median(r["cpu_s"] for r in results), 3),
                        "median_ffmpeg_cpu_s": round(statistics.median(r["ffmpeg_cpu_s"] for r in results), 3),
                        "bytes": int(results[-1]["bytes"]),
                        "meets_target": max(wall) <= TARGET_S,
                    }
                )
        profiles = {case: profile_gif(run_dir, out_dir / f"{case}_profiled.gif") for case, run_dir in runs.items()}

    print(
        f"bench_animation: median of {args.repeats} renders, one core (taskset -c 0; {machine_info()['cpu_model']}), "
        f"defaults: {frames} frames, {DEFAULT_FPS:g} fps, {DEFAULT_LENGTH_S:g} s, dpi {DEFAULT_DPI}"
    )
    header = (
        f"{'case':<13}{'format':>7}{'UAVs':>6}{'frames':>8}{'median s':>10}{'max s':>8}{'ms/frame':>10}"
        f"{'cpu s':>8}{'ffmpeg s':>10}{'size':>10}  ok"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        print(
            f"{r['case']:<13}{r['format']:>7}{r['uavs']:>6}{r['frames']:>8}{r['median_s']:>10.2f}{r['max_s']:>8.2f}"
            f"{r['median_ms_per_frame']:>10.1f}{r['median_cpu_s']:>8.2f}{r['median_ffmpeg_cpu_s']:>10.2f}"
            f"{r['bytes'] / 1e6:>8.2f}MB  {'yes' if r['meets_target'] else 'NO'}"
        )
    print(f"target: every render <= {TARGET_S:g} s on one core")
    profile_records = {}
    for case, (total, phases, top) in profiles.items():
        print(f"\nprofile of one GIF render of {case} (cProfile, one core): {total:.2f} s")
        for label, seconds in phases:
            print(f"  {label:<58}{seconds:>7.2f} s {100 * seconds / total:>5.1f} %")
        print("\n".join("  " + line for line in top.strip().splitlines()[-14:]))
        profile_records[case] = {"total_s": round(total, 3), "phases": {k: round(v, 3) for k, v in phases}}

    results_dir = ROOT / "benchmarks" / "results"
    results_dir.mkdir(parents=True, exist_ok=True)
    write_csv(results_dir / "bench_animation.csv", list(rows[0]), rows)
    write_json(
        results_dir / "bench_animation.json",
        {
            "repeats": args.repeats,
            "target_s": TARGET_S,
            "machine": machine_info(),
            "cases": rows,
            "profiles": profile_records,
        },
        indent=2,
    )
    return 0 if all(r["meets_target"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
