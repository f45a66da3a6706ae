#!/usr/bin/env python3
"""What the report of a run costs: wall time of the figures, the animation, the interactive view and
the report, and the size of every file they write.

Runs ``mccd.run_pipeline`` (with the report) --runs times on each case and reads the rendering
stages from its timings (``figures``: every figure as PNG and SVG; ``animation``:
flight.gif; ``interactive``: the plotly view, embedded and standalone; ``report``: report.html).
Prints the median, the first run (it imports matplotlib, plotly and Jinja2) and the files of the last run; writes
benchmarks/results/bench_report.{csv,json}.

    python benchmarks/bench_report.py [--runs 3] [--case scenarios/paper_case1.toml ...]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import mccd
from mccd.bench.files import write_csv, write_json
from mccd.bench.machine import machine_info
from mccd.render import RENDER_STAGES, rendered_files

ROOT = Path(__file__).resolve().parents[1]
CASES = [ROOT / "scenarios" / "paper_case1.toml", ROOT / "scenarios" / "paper_case2.toml"]


def _files(directory: Path) -> dict[str, int]:
    """Every file the rendering wrote (report, view, animation, figures) with its size in bytes."""
    rendered = sorted(p for p in rendered_files(directory) if p.exists())
    return {p.relative_to(directory).as_posix(): p.stat().st_size for p in rendered}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--case", type=Path, action="append", help="scenario (default: the two paper cases)")
    args = parser.parse_args()
    cases = args.case or CASES
    rows, files = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            scenario = mccd.load_scenario(case)
            timings: dict[str, list[float]] = {stage: [] for stage in (*RENDER_STAGES, "total")}
            for k in range(args.runs):
                out = Path(tmp) / f"{scenario.name}-{k}"
                start = time.perf_counter()
                outcome = mccd.run_pipeline(scenario, out, progress=False)
                wall = time.perf_counter() - start
                for stage in RENDER_STAGES:
                    timings[stage].append(outcome.timings[stage])
                timings["total"].append(wall)
            sizes = _files(out)
            rows.append(
                {
                    "case": scenario.name,
                    "status": str(outcome.status),
                    "uavs": outcome.sim.num_uavs if outcome.sim is not None else 0,
                    "samples": outcome.sim.num_samples if outcome.sim is not None else 0,
                    "runs": args.runs,
                    **{f"median_{stage}_s": round(statistics.median(v), 4) for stage, v in timings.items()},
                    **{f"first_{stage}_s": round(v[0], 4) for stage, v in timings.items()},
                    "rendering_share": round(
                        statistics.median(
                            sum(timings[s][k] for s in RENDER_STAGES) / timings["total"][k] for k in range(args.runs)
                        ),
                        3,
                    ),
                    "report_html_bytes": sizes[mccd.run_dir.REPORT_FILE],
                    "flight_html_bytes": sizes[mccd.run_dir.FLIGHT_VIEW_FILE],
                    "figures_bytes": sum(v for k, v in sizes.items() if k.startswith(mccd.run_dir.FIGURES_DIR)),
                }
            )
            files += [{"case": scenario.name, "file": name, "bytes": size} for name, size in sizes.items()]

    info = machine_info()
    print(
        f"bench_report: median of {args.runs} runs per case ({info['cpu_model']}, {info['cpu_count']} cores; "
        "timings on a shared machine are noisy)"
    )
    header = (
        f"{'case':<13}{'figures s':>11}{'view s':>9}{'report s':>10}{'run s':>8}{'render %':>10}{'first fig s':>13}"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        print(
            f"{r['case']:<13}{r['median_figures_s']:>11.3f}{r['median_interactive_s']:>9.3f}"
            f"{r['median_report_s']:>10.3f}{r['median_total_s']:>8.3f}{100 * r['rendering_share']:>9.0f}%"
            f"{r['first_figures_s']:>13.3f}"
        )
    print()
    print(f"{'case':<13}{'file':<26}{'bytes':>12}")
    for f in files:
        print(f"{f['case']:<13}{f['file']:<26}{f['bytes']:>12,}")
    results = ROOT / "benchmarks" / "results"
    results.mkdir(parents=True, exist_ok=True)
    write_csv(results / "bench_report.csv", list(rows[0]), rows)
    write_json(results / "bench_report.json", {"runs": args.runs, "machine": info, "cases": rows, "files": files})
    return 0


if __name__ == "__main__":
    sys.exit(main())
