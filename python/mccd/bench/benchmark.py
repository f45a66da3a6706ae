"""Running the planner benchmark: grid A* (8 and 4 moves) against OMPL's sampling planners (``docs/planning.md``).

Grid: scenarios x planners x time budgets (default 1, 10, 60 s) x seeds (default 10 per OMPL
planner; the A* is deterministic: one run per budget).

Fairness: every planner uses the same certified checker (the OMPL motion validator calls the same
``StepChecker`` as the A*), the same cost (P44 = path length in R^(6m)) and the same machine, and
every run is single-threaded in its own fresh worker process pinned to one core
(``os.sched_setaffinity``). OMPL's PRM* checks for solutions in a second thread; pinned, both
threads share that core. Every solved plan is re-certified with ``mccd.verify_plan`` in the worker,
outside the timed part.

Budgets: the anytime OMPL planners run once per seed with the largest budget and are read at the
smaller budgets from their cost traces (``budgets``); the A* and RRT-Connect (first solution, then
simplification on the rest of the budget) run separately for each budget.

Files in the output directory: runs.csv / runs.json (one row per run and budget, with the machine),
summary.csv / summary.json / summary.md (per scenario, planner and budget),
cost_vs_time_<scenario>.png and <scenario>.log (OMPL's benchmark log format, for
``ompl_benchmark_statistics.py`` and Planner Arena).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import refuse_unwritable
from mccd.bench.arena_log import ArenaExperiment, write_arena_log
from mccd.bench.budgets import DEFAULT_BUDGETS, DEFAULT_SEEDS, validate_budgets
from mccd.bench.dispatch import execute_runs
from mccd.bench.fresh_process import usable_cores
from mccd.bench.machine import machine_info
from mccd.bench.planners import ASTAR_MAX_MEMORY_MB, available_bench_planners, is_anytime, resolve_planners
from mccd.bench.report import BUDGETS_NOTE, FAIRNESS, markdown_report, write_runs, write_summary
from mccd.bench.runs import RunRecord, budget_rows, build_runs
from mccd.bench.summary import SummaryRow, reference_costs, summarize

__all__ = ["BenchmarkResult", "available_bench_planners", "run_benchmark", "write_results"]


@dataclass
class BenchmarkResult:
    """Everything a benchmark produced: records (one per run), rows (per run and budget), summary, files."""

    records: list[RunRecord]
    rows: list[dict[str, Any]]
    summary: list[SummaryRow]
    report: str  # summary.md
    files: list[Path] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)


def _scenarios(paths: Sequence[str | Path]) -> tuple[dict[str, str], dict[str, int]]:
    """Stem -> path and stem -> cluster count; each file is loaded once here so bad input fails early."""
    from mccd.scenario import load_scenario

    if not paths:
        raise _core.InvalidInputError("no scenario given", ErrorCode.BAD_SHAPE, field="scenarios")
    stems: dict[str, str] = {}
    clusters: dict[str, int] = {}
    for path in map(Path, paths):
        if not path.is_file():
            raise _core.InvalidInputError(f"scenario file not found: {path}", ErrorCode.IO, field="scenarios")
        if path.stem in stems:
            raise _core.InvalidInputError(
                f"two scenarios named '{path.stem}': {stems[path.stem]} and {path}",
                ErrorCode.DUPLICATE_NAME,
                field="scenarios",
            )
        clusters[path.stem] = load_scenario(path).num_clusters
        stems[path.stem] = str(path.resolve())
    return stems, clusters


def _validate_counts(seeds: int, jobs: int) -> None:
    if isinstance(seeds, bool) or int(seeds) != seeds or seeds < 1:
        raise _core.InvalidInputError(
            f"seeds = {seeds!r}: must be an integer >= 1",
            ErrorCode.OUT_OF_RANGE,
            field="seeds",
        )
    if isinstance(jobs, bool) or int(jobs) != jobs or jobs < 1:
        raise _core.InvalidInputError(f"jobs = {jobs!r}: must be an integer >= 1", ErrorCode.OUT_OF_RANGE, field="jobs")
    usable_cores(int(jobs))


def _write_scenario_files(
    out: Path,
    records: Sequence[RunRecord],
    clusters: dict[str, int],
    references: dict[str, float],
    meta: dict[str, Any],
) -> list[Path]:
    """cost_vs_time_<scenario>.png and <scenario>.log of every scenario."""
    from mccd.bench.plots import plot_cost_vs_time  # matplotlib only here, never in the workers

    settings, machine = meta["settings"], meta["machine"]
    setup = "\n".join([FAIRNESS, BUDGETS_NOTE, f"mccd {machine['mccd']}, planners: {', '.join(settings['planners'])}"])
    files = []
    for stem, path in settings["scenarios"].items():
        mine = [r for r in records if r.spec.scenario == stem]
        files.append(plot_cost_vs_time(out / f"cost_vs_time_{stem}.png", stem, mine, references.get(stem)))
        seeds = sorted({r.spec.seed for r in mine if r.spec.seed is not None})
        experiment = ArenaExperiment(
            scenario=stem,
            scenario_path=path,
            clusters=clusters[stem],
            budgets=settings["budgets"],
            seeds=seeds,
            ompl_version=machine["ompl_version"],
            host=machine["host"],
            started=datetime.fromisoformat(settings["started"]),
            setup=setup,
            cpu_info=f"{machine['cpu_model']}\n{machine['cpu_count']} cores\n{machine['platform']}",
            memory_limit_mb=ASTAR_MAX_MEMORY_MB,
        )
        files.append(write_arena_log(out / f"{stem}.log", experiment, mine))
    return files


def run_benchmark(
    scenarios: Sequence[str | Path],
    planners: Iterable[str] | str | None = None,
    budgets: Iterable[float] = DEFAULT_BUDGETS,
    seeds: int = DEFAULT_SEEDS,
    jobs: int = 1,
    out: str | Path = "bench_results",
    progress: bool = True,
) -> BenchmarkResult:
    """Runs the benchmark grid (module docstring) and writes its files into ``out``.

    ``planners``: benchmark names ("astar-8", "astar-4", "ompl-<name>"), "astar" for both A* move
    modes, or None / "all" for every planner of this build. Raises ``InvalidInputError`` for bad
    input (naming the value) and ``NotAvailableError`` for an OMPL planner this build lacks; a
    planner that fails to solve is a row of the results, never an exception. ``progress``: a bar
    of the runs on stderr, only on a terminal (`mccd.progress.bars_drawn`).
    """
    stems, clusters = _scenarios(scenarios)
    names = resolve_planners(planners)
    budget_list = validate_budgets(budgets)
    _validate_counts(seeds, jobs)
    out = Path(out)
    refuse_unwritable([out / "summary.csv"], given=out, makes_directories=True)  # before any run
    out.mkdir(parents=True, exist_ok=True)
    settings = {
        "scenarios": stems,
        "clusters": clusters,
        "planners": names,
        "budgets": budget_list,
        "seeds": int(seeds),
        "jobs": int(jobs),
        "anytime": [p for p in names if is_anytime(p)],
        "started": datetime.now().isoformat(timespec="seconds"),
    }
    meta = {"machine": machine_info(), "settings": settings}

    start = time.perf_counter()
    records = execute_runs(build_runs(stems, names, budget_list, int(seeds)), jobs=int(jobs), progress=progress)
    settings["elapsed_s"] = time.perf_counter() - start

    return write_results(out, records, meta)


def write_results(out: Path, records: Sequence[RunRecord], meta: dict[str, Any]) -> BenchmarkResult:
    """Summarises ``records`` and writes every output file into ``out`` (see the module docstring)."""
    rows = [row for record in records for row in budget_rows(record)]
    summary = summarize(rows)
    clusters = meta["settings"]["clusters"]
    report = markdown_report(summary, clusters, meta)
    files = write_runs(out, rows, records, meta) + write_summary(out, summary, report, meta)
    files += _write_scenario_files(out, records, clusters, reference_costs(rows), meta)
    return BenchmarkResult(records=list(records), rows=rows, summary=summary, report=report, files=files, meta=meta)
