"""Running one sweep point (in a Dask worker process): its pipeline, and the row it leaves.

`run_point` never raises for what a point does: bad input, an error of any stage and the planner's
limits all become the row's ``status`` and ``message`` (`SweepStatus`), so that one point never
stops the sweep. Only a dead worker (a segfault, an out-of-memory kill) leaves no row: the engine
records that point as ``crashed``.
"""

from __future__ import annotations

import faulthandler
import os
import platform
import signal
import time
import traceback
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from mccd import _core
from mccd.plan_io import Plan
from mccd.run_dir import RunStatus
from mccd.sweep.points import SweepBase, SweepPoint, point_scenario
from mccd.sweep.spec import RUN_OPTIONS, SCENARIO_TWINS, Stage

#: The scenario axis that sets the planner's time limit.
TIME_LIMIT_FIELD = SCENARIO_TWINS["time_limit"]

__all__ = ["CRASH_HOOK_ENV", "OK", "PointTask", "SweepStatus", "run_point", "run_points", "warm_up"]

#: Test hook: a worker whose environment sets this to a point's index dies of SIGSEGV on that point.
CRASH_HOOK_ENV = "MCCD_SWEEP_CRASH_ON_POINT"


class SweepStatus(StrEnum):
    """How a point ended, beyond the run's own statuses (`mccd.run_dir.RunStatus`, e.g. ``ok``)."""

    BAD_INPUT = "bad_input"  # the point's values make an invalid scenario or run option
    ERROR = "error"  # a stage raised
    CRASHED = "crashed"  # the worker process died on it (segfault, memory kill)


#: A point that ran to the end and passed (the pipeline's own OK).
OK = RunStatus.OK.value


@dataclass(frozen=True)
class PointTask:
    """What a worker needs to run one point (pickled to it)."""

    base: SweepBase
    point: SweepPoint
    stage: Stage
    time_limit_s: float | None  # [run] time_limit_s: applies unless an axis sets the time limit
    runs_dir: str  # audit stage: the point's run files go to runs_dir/<point id>/ (an absolute path)
    planner_memory_mb: float | None = None  # the cap on the planner's max_memory_mb
    timeout_s: float | None = None  # wall time after which the worker process ends itself


def warm_up() -> None:
    """Imports what every point needs, once per worker before the first point (not in its time)."""
    import mccd.pipeline
    import mccd.planning  # noqa: F401


def run_point(task: PointTask) -> dict[str, Any]:
    """The row of ``task``'s point (`mccd.sweep.results.ROW_COLUMNS`); never raises for the point's own failures."""
    started = time.perf_counter()
    if os.environ.get(CRASH_HOOK_ENV) == str(task.point.index):
        os.kill(os.getpid(), signal.SIGSEGV)  # dies as a crashing extension would
    row: dict[str, Any] = {"point_id": task.point.point_id, "index": task.point.index, **task.point.values, **_host()}
    try:
        scenario = point_scenario(task.base, task.point, planner_memory_mb=task.planner_memory_mb)
        row.update(clusters=len(scenario.clusters), nfz=len(scenario.spec.nfz))
        options = {RUN_OPTIONS[k]: v for k, v in task.point.run_options().items()}
        if task.time_limit_s is not None and not set(task.point.values) & {"time_limit", TIME_LIMIT_FIELD}:
            options["time_limit"] = task.time_limit_s
        if task.stage == Stage.PLAN:
            _plan_only(scenario, options, row)
        else:
            _whole_pipeline(scenario, options, Path(task.runs_dir) / task.point.point_id, row)
    except _core.InvalidInputError as exc:
        row.update(status=SweepStatus.BAD_INPUT.value, message=str(exc))
    except Exception as exc:  # any stage's failure is this point's result
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" ({last[0].filename}:{last[0].lineno})" if last else ""
        row.update(status=SweepStatus.ERROR.value, message=f"{type(exc).__name__}: {exc}{where}")
    row["wall_s"] = time.perf_counter() - started
    return row


def run_points(tasks: list[PointTask]) -> list[dict[str, Any]]:
    """The rows of a batch of points, run one after the other (one Dask task: see `mccd.sweep.engine`).

    Each point runs under a watchdog: past its ``timeout_s`` the process dumps its stacks to stderr
    and exits, which Dask sees as a dead worker (the point's ``crashed`` row says so)."""
    rows = []
    for task in tasks:
        if task.timeout_s is not None:
            faulthandler.dump_traceback_later(task.timeout_s, exit=True)
        try:
            rows.append(run_point(task))
        finally:
            if task.timeout_s is not None:
                faulthandler.cancel_dump_traceback_later()
    return rows


def _host() -> dict[str, Any]:
    from mccd import __version__

    return {"host": platform.node(), "mccd_version": __version__, "ompl_version": str(_core.OMPL_VERSION)}


def _plan_fields(result: _core.PlanResult, plan: Plan | None, cost_kind: str, row: dict[str, Any]) -> None:
    """The row's plan columns, read from the final plan (the one written and, with ``audit``, flown:
    refined or not) and its ``search`` record; the search's columns also when there is no plan."""
    from mccd.planning import search_record

    search = None if plan is None else plan.search
    if search is None:
        search = search_record(result, cost_kind=cost_kind)
    stats = result.stats
    row.update(
        plan_status=str(result.status),
        plan_cost=None if plan is None else plan.cost,
        lower_bound=None if plan is None else plan.lower_bound,
        gap=None if plan is None else plan.gap,
        steps=None if plan is None else plan.num_steps,
        refined=None if plan is None else plan.refined,
        search_objective=search.objective,
        search_lower_bound=search.lower_bound,
        search_gap=search.gap,
        search_steps=search.steps,
        plan_time_s=float(stats.time_s),
        expansions=int(stats.expanded),
        generated=int(stats.generated),
        peak_memory_mb=float(stats.peak_memory_mb),
    )


def _plan_only(scenario: Any, options: dict[str, Any], row: dict[str, Any]) -> None:
    from mccd.planning import ASTAR, plan, plan_result_to_plan

    result = plan(scenario, progress=False, **options)
    cost_kind = options.get("cost", _core.CostKind.JOINT)
    final = None
    if result.has_plan:  # the plan `mccd plan` would write: not refined
        final = plan_result_to_plan(
            scenario,
            result,
            planner=options.get("planner", ASTAR),
            moves=options.get("moves", scenario.spec.planner.moves),
            cost_kind=cost_kind,
        )
    _plan_fields(result, final, cost_kind, row)
    solved = str(result.status) == str(_core.PlanStatus.SOLVED)
    row.update(status=OK if solved else str(result.status), message="")


def _whole_pipeline(scenario: Any, options: dict[str, Any], out: Path, row: dict[str, Any]) -> None:
    from mccd.pipeline import run_pipeline

    outcome = run_pipeline(scenario, out, report=False, animation=False, progress=False, **options)
    _plan_fields(outcome.plan_result, outcome.plan, options.get("cost", _core.CostKind.JOINT), row)
    row.update(status=str(outcome.status), message="", run_dir=str(out))
    if outcome.verification is not None:
        row["certified"] = bool(outcome.verification.valid)
    if outcome.audit is not None:
        row["audit_passed"] = bool(outcome.audit.passed)
        ratios = [c["deviation_ratio"] for c in outcome.audit.to_dict()["clusters"]]
        row["deviation_ratios"] = ratios
        finite = [r for r in ratios if r is not None]
        row["max_deviation_ratio"] = max(finite) if len(finite) == len(ratios) and finite else None
