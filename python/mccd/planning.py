"""Planning from a scenario: the grid A* (SPEC §5) behind ``mccd.plan`` and ``mccd plan``.

The search runs in C++ with the GIL released; ``progress`` (optional) receives the running
statistics about every 0.25 s and may return False to stop. A limit or an infeasible problem is a
status of the result, never an exception.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from mccd import _core
from mccd.plan_io import Plan
from mccd.scenario import Scenario

__all__ = ["planner_grid", "plan", "plan_result_to_plan"]

#: Exit codes of ``mccd plan`` by status (SPEC §9).
STATUS_EXIT = {"solved": 0, "no_solution": 3, "time_limit": 4, "expansion_limit": 4, "memory_limit": 4}


def planner_grid(scenario: Scenario) -> Any:
    """The scenario's grid nodes inside the airspace as a ``_core.Grid``."""
    g = scenario.grid
    nx, ny = g.shape
    return _core.Grid(g.x0 + g.i_range[0] * g.dx, g.y0 + g.j_range[0] * g.dy, g.dx, g.dy, nx, ny)


def plan(
    scenario: Scenario,
    *,
    planner: str = "astar",
    moves: int | None = None,
    cost: str = "joint",
    heuristic: str = "max",
    time_limit: float | None = None,
    max_expansions: int | None = None,
    max_memory_mb: float | None = None,
    operator_decomposition: bool = True,
    move_cache: bool = True,
    independence_detection: bool = True,
    progress: Callable[[Any], bool | None] | None = None,
) -> Any:
    """Plans the scenario's leaders from start to goal; returns a ``_core.PlanResult``.

    Unset limits and ``moves`` come from the scenario's ``[planner]`` table. ``cost`` is "joint"
    (P44, default) or "sum" (leaders' own path lengths); the result's ``cost`` is always P44 and
    ``objective`` the optimised one. With ``cost="sum"`` the clusters are planned with
    independence detection (exact for that additive cost) unless ``independence_detection`` is off;
    the joint cost is always planned jointly.
    """
    if planner != "astar":
        raise _core.NotAvailableError(f"planner '{planner}' is not available (this build has: astar)")
    spec = scenario.spec.planner
    settings = _core.PlannerSettings(
        moves=spec.moves if moves is None else moves,
        cost=cost,
        heuristic=heuristic,
        time_limit_s=spec.time_limit_s if time_limit is None else time_limit,
        max_expansions=(spec.max_expansions if spec.max_expansions is not None else -1)
        if max_expansions is None else max_expansions,
        max_memory_mb=spec.max_memory_mb if max_memory_mb is None else max_memory_mb,
        operator_decomposition=operator_decomposition,
        move_cache=move_cache,
    )
    search = _core.plan_independent_groups if cost == "sum" and independence_detection else _core.plan_astar
    return search(scenario.step_checker(), planner_grid(scenario), scenario.start, scenario.goal, settings, progress)


def plan_result_to_plan(scenario: Scenario, result: Any, *, planner: str = "astar", moves: int = 8,
                        cost_kind: str = "joint") -> Plan:
    """A ``Plan`` (for ``write_plan``) from a solved ``PlanResult``; raises ValueError otherwise."""
    if not result.solved:
        raise _core.InvalidInputError(f"no plan to write: the planner ended with status '{result.status}'")
    stats = result.stats.as_dict()
    stats = {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in stats.items()}
    return Plan(
        waypoints=result.waypoints,
        scenario=scenario.name,
        planner=planner,
        moves=moves,
        status=result.status,
        cost=float(result.cost),
        stats=stats,
        extra={"cost_kind": cost_kind, "objective": float(result.objective)},
    )
