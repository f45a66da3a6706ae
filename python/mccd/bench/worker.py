"""One benchmark run inside a fresh worker process: ``python -m mccd.bench.worker RUN.json RECORD.json CORE``.

The parent starts the worker with thread pools of size 1 (``fresh_process.WORKER_ENV``); the worker pins itself
to one core before it loads the scenario (threads started later, such as PRM*'s solution checker,
inherit the affinity and share that core), loads the scenario, then times the planner call alone.
The solved plan is re-certified with ``mccd.verify_plan`` after the timed part.

The refinement rows (``astar-8+refine``, ``astar-8+simplify``) time the A* and what follows it
together: ``time_s`` is the A*'s time plus the post-processing's, the cost trace gains the improved
plan at that time, and ``unsimplified_cost`` keeps the A*'s cost.

Memory: on Linux the peak-RSS mark is reset (``/proc/self/clear_refs``) once the scenario is loaded,
so ``memory_mb`` = peak RSS during the call minus the RSS after loading. Elsewhere the lifetime peak
(``getrusage``) stands in for the peak.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import resource
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import mccd
from mccd.atomic_write import write_text
from mccd.bench.planners import (
    ASTAR_MAX_MEMORY_MB,
    REFINE,
    SIMPLIFY,
    SIMPLIFY_BUDGET_S,
    UNIFORM,
    astar_moves,
    base_planner,
    variant,
)
from mccd.bench.runs import RunRecord, RunSpec
from mccd.refinement import refine_if_joint

__all__ = ["execute_run"]


def pin_to_core(core: int | None) -> int | None:
    """Pins this process to ``core``; returns it, or None where the OS does not allow it."""
    if core is None or not hasattr(os, "sched_setaffinity"):
        return None
    try:
        os.sched_setaffinity(0, {core})
    except OSError:  # pragma: no cover - depends on the machine
        return None
    return core


def _proc_status_mb(key: str) -> float | None:
    """A VmRSS / VmHWM line of /proc/self/status in MB (None off Linux)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def _lifetime_peak_rss_mb() -> float:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux, bytes on macOS
    return rss / (1024.0 * 1024.0) if sys.platform == "darwin" else rss / 1024.0


def _reset_peak_rss() -> None:
    try:
        Path("/proc/self/clear_refs").write_text("5")  # "5": reset the peak RSS mark (Linux >= 4.0)
    except OSError:
        pass


def _rss_now_mb() -> float:
    now = _proc_status_mb("VmRSS")
    return _lifetime_peak_rss_mb() if now is None else now


def _peak_rss_mb() -> float:
    peak = _proc_status_mb("VmHWM")
    return _lifetime_peak_rss_mb() if peak is None else peak


def _call_planner(scenario: mccd.Scenario, spec: RunSpec) -> mccd.PlanResult:
    moves = astar_moves(spec.planner)
    if moves is not None:
        return mccd.plan(
            scenario,
            moves=moves,
            cost=spec.cost,
            time_limit=spec.budget_s,
            max_memory_mb=ASTAR_MAX_MEMORY_MB if spec.max_memory_mb is None else spec.max_memory_mb,
            suboptimality=spec.suboptimality,
            anytime=spec.anytime,
        )
    sampler = mccd.OmplSampler.UNIFORM if variant(spec.planner) == UNIFORM else None
    return mccd.plan(
        scenario, planner=base_planner(spec.planner), time_limit=spec.budget_s, seed=spec.seed, sampler=sampler
    )


def _as_plan(scenario: mccd.Scenario, spec: RunSpec, result: mccd.PlanResult) -> mccd.Plan:
    return mccd.plan_result_to_plan(
        scenario, result, planner=spec.planner, moves=astar_moves(spec.planner), cost_kind=spec.cost
    )


def _post_process(scenario: mccd.Scenario, spec: RunSpec, plan: mccd.Plan) -> mccd.Plan:
    """A refinement row's plan from the A*'s (module docstring)."""
    if variant(spec.planner) == REFINE:
        return refine_if_joint(scenario, plan, spec.cost)
    waypoints = mccd.simplify_path_ompl(scenario.step_checker(), plan.waypoints, SIMPLIFY_BUDGET_S)
    return dataclasses.replace(plan, waypoints=waypoints, cost=mccd.plan_cost(waypoints))


def _fill_post_processed(record: RunRecord, plan: mccd.Plan, post_s: float) -> None:
    record.unsimplified_cost = record.cost
    record.cost = float(mccd.plan_cost(plan.waypoints))
    record.time_s += post_s
    record.cost_trace.append([record.time_s, record.cost])
    record.steps = len(plan.waypoints) - 1
    record.stats["post_process_s"] = post_s


def _certify(scenario: mccd.Scenario, plan: mccd.Plan) -> tuple[bool, str]:
    """verify_plan's verdict on the solved plan and its first violation (empty when certified)."""
    verdict = mccd.verify_plan(scenario, plan)
    first = verdict.first_violation
    return bool(verdict.valid), "" if first is None else first.describe()


def _finite_or_nan(value: Any) -> float:
    value = float(value)
    return value if math.isfinite(value) else math.nan


def _fill_from_result(record: RunRecord, result: mccd.PlanResult) -> None:
    stats = result.stats
    record.status = str(result.status)
    record.solved = bool(result.has_plan)  # the A* may end at the budget with its best plan so far
    record.cost = float(result.cost) if record.solved else math.nan
    record.objective = float(result.objective) if record.solved else math.nan
    record.unsimplified_cost = _finite_or_nan(result.unsimplified_cost)
    record.first_solution_s = _finite_or_nan(stats.first_solution_s)
    record.time_s = float(stats.time_s)
    record.cost_trace = [[float(t), float(c)] for t, c in result.cost_trace]
    record.steps = len(result.waypoints) - 1 if record.solved else None
    record.stats = {k: v for k, v in stats.as_dict().items() if isinstance(v, (bool, int, float, str))}
    record.planner_peak_mb = float(stats.peak_memory_mb)
    if result.diagnosis.reason:
        record.diagnosis = f"{result.diagnosis.reason}:{result.diagnosis.cluster}"


def execute_run(spec: RunSpec, core: int | None) -> RunRecord:
    """Runs ``spec`` in this process (meant to be a fresh one) pinned to ``core``; never raises."""
    record = RunRecord(spec=spec, core=pin_to_core(core))
    try:
        scenario = mccd.load_scenario(spec.scenario_path)
        record.clusters = scenario.num_clusters
        record.rss_base_mb = _rss_now_mb()
        _reset_peak_rss()
        start = time.perf_counter()
        result = _call_planner(scenario, spec)
        post, post_s = None, 0.0
        if result.has_plan and variant(spec.planner) in (REFINE, SIMPLIFY):
            post_began = time.perf_counter()
            post = _post_process(scenario, spec, _as_plan(scenario, spec, result))
            post_s = time.perf_counter() - post_began
        record.wall_s = time.perf_counter() - start
        record.memory_mb = max(0.0, _peak_rss_mb() - record.rss_base_mb)
        _fill_from_result(record, result)
        if post is not None:
            _fill_post_processed(record, post, post_s)
        if record.solved:
            final = post if post is not None else _as_plan(scenario, spec, result)
            record.certified, record.certification = _certify(scenario, final)
    except Exception as exc:  # a failed run is a row of the table, not the end of the benchmark
        record.status, record.solved = "error", False
        record.error = f"{type(exc).__name__}: {exc}"
        print(traceback.format_exc(), file=sys.stderr)
    return record


def main(argv: list[str]) -> int:
    spec_path, record_path, core = argv
    spec = RunSpec.from_dict(json.loads(Path(spec_path).read_text(encoding="utf-8")))
    record = execute_run(spec, None if core == "none" else int(core))
    write_text(record_path, json.dumps(record.to_dict()))  # the parent finds a whole record or none
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
