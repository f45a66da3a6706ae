"""Planning from a scenario behind ``mccd.plan`` and ``mccd plan`` (``docs/planning.md``).

Two planners share one result type (``_core.PlanResult``), one certified checker and one cost:

* ``"astar"``: the optimal joint grid A* (8 or 4 moves per leader);
* ``"ompl-<name>"`` (when built with OMPL, see ``available_planners()``): OMPL's sampling-based
  planners in the continuous joint leader space R^(6m), whose motion validator certifies every
  straight joint segment with the A*'s own checks and whose objective, path length in R^(6m), is
  the P44 cost. RRT-Connect stops at its first plan and is then simplified; the others are
  anytime planners that use their whole budget (or stop once provably within
  ``optimality_tolerance`` of the straight-line lower bound).

The search runs in C++ with the GIL released; ``progress`` (optional) receives the running
statistics about every 0.25 s and may return False to stop (an exception it raises propagates);
Ctrl-C stops a run within about 0.25 s, callback or not. A limit or an infeasible problem is a
status of the result, never an exception. Every default (limits, heuristic, OMPL seed and
tolerance) is the C++ settings struct's, unless the scenario's ``[planner]`` table sets it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

from mccd import _core
from mccd._boundary import integer, real
from mccd._core import ErrorCode
from mccd.plan_io import Plan, PlanSearch, optimality_gap
from mccd.scenario import Scenario

__all__ = [
    "ASTAR",
    "OMPL_PREFIX",
    "available_planners",
    "lower_bound",
    "ompl_planner_of",
    "optimality_gap",
    "plan",
    "plan_result_to_plan",
    "planner_grid",
    "search_record",
]

#: The grid A*'s planner name.
ASTAR = "astar"
#: Prefix of the OMPL planners' names (``ompl-rrtstar``, ...).
OMPL_PREFIX = "ompl-"

Progress = Callable[[_core.PlanStats], bool | None]


def available_planners() -> list[str]:
    """The planner names this build accepts: "astar", then "ompl-<name>" for each OMPL planner."""
    return [ASTAR] + ([OMPL_PREFIX + name for name in _core.OmplPlanner] if _core.HAVE_OMPL else [])


def ompl_planner_of(planner: str) -> _core.OmplPlanner | None:
    """The OMPL planner named by "ompl-<name>", None for other names; InvalidInputError for an
    "ompl-" name that is not an OMPL planner, NotAvailableError in a build without OMPL."""
    if not planner.startswith(OMPL_PREFIX):
        return None
    name = planner[len(OMPL_PREFIX) :]
    if name not in list(_core.OmplPlanner):
        known = ", ".join(OMPL_PREFIX + n for n in _core.OmplPlanner)
        raise _core.InvalidInputError(
            f"unknown planner '{planner}' (OMPL planners: {known})", ErrorCode.UNKNOWN_NAME, field="planner"
        )
    if not _core.HAVE_OMPL:
        raise _core.NotAvailableError(
            f"planner '{planner}' needs OMPL, and this build of mccd has none (install libompl-dev and "
            f"reinstall mccd); available: {', '.join(available_planners())}",
            field="planner",
        )
    return _core.OmplPlanner(name)


def planner_grid(scenario: Scenario) -> _core.Grid:
    """The scenario's grid nodes inside the airspace as a ``_core.Grid``."""
    return scenario.grid.to_core()


def plan(
    scenario: Scenario,
    *,
    planner: str = ASTAR,
    moves: int | None = None,
    cost: str = _core.CostKind.JOINT,
    heuristic: str | None = None,
    time_limit: float | None = None,
    suboptimality: float | None = None,
    anytime: bool | None = None,
    max_expansions: int | None = None,
    max_memory_mb: float | None = None,
    operator_decomposition: bool | None = None,
    incumbents: bool | None = None,
    incumbent_probe: int | None = None,
    move_cache: bool | None = None,
    independence_detection: bool = True,
    seed: int | None = None,
    simplify: bool | None = None,
    optimality_tolerance: float | None = None,
    sampler: str | None = None,
    progress: Progress | Literal[False] | None = None,
) -> _core.PlanResult:
    """Plans the scenario's leaders from start to goal; returns a ``_core.PlanResult``.

    ``planner`` is "astar" or an OMPL planner "ompl-<name>" (``available_planners()``). The OMPL
    planners use ``time_limit`` (default: the scenario's, else ``OmplSettings``'), ``seed``
    (ompl::RNG; a run is repeatable in a fresh process), ``simplify`` (None: only RRT-Connect's path
    is simplified), ``optimality_tolerance``, ``sampler`` ("deformation", default, or "uniform") and
    ``max_memory_mb``; the grid-only arguments do not apply to them.

    Unset limits and ``moves`` come from the scenario's ``[planner]`` table, the rest from
    ``PlannerSettings()``. ``cost`` is "joint" (P44, default) or "sum" (leaders' own path lengths);
    the result's ``cost`` is always P44 and ``objective`` the optimised one. With ``cost="sum"`` the
    clusters are planned with independence detection (exact for that additive cost) unless
    ``independence_detection`` is off; the joint cost is always planned jointly.

    ``suboptimality`` W >= 1 (default: the scenario's) asks the A* for a plan within W times the
    optimum; ``anytime`` (default: the scenario's) then keeps searching with W halved towards 1
    until the optimum is proven or a limit ends it (docs/planning.md#anytime). ``incumbents``
    (default on, joint cost) lets cheap plans bound the search and be the answer when a limit ends
    it: then ``status`` is the limit, ``has_plan`` is true and
    ``stats.lower_bound`` is the proven bound on the optimum (docs/planning.md#incumbents).
    """
    if not isinstance(planner, str):
        raise _core.InvalidInputError(
            f"planner must be a planner name ({', '.join(available_planners())}), got {planner!r}",
            ErrorCode.UNKNOWN_NAME,
            field="planner",
        )
    # The arguments' types and 64-bit ranges here, their rules in the C++ settings' validation;
    # max_expansions has no sentinel: None is "no limit" (the core's -1 is not an argument).
    moves = None if moves is None else integer(moves, "moves")
    max_expansions = None if max_expansions is None else integer(max_expansions, "max_expansions", 0)
    incumbent_probe = None if incumbent_probe is None else integer(incumbent_probe, "incumbent_probe", 0)
    seed = None if seed is None else integer(seed, "seed")
    time_limit = None if time_limit is None else real(time_limit, "time_limit")
    suboptimality = None if suboptimality is None else real(suboptimality, "suboptimality")
    max_memory_mb = None if max_memory_mb is None else real(max_memory_mb, "max_memory_mb")
    optimality_tolerance = None if optimality_tolerance is None else real(optimality_tolerance, "optimality_tolerance")
    for name, flag in (
        ("operator_decomposition", operator_decomposition),
        ("move_cache", move_cache),
        ("incumbents", incumbents),
        ("anytime", anytime),
        ("independence_detection", independence_detection),
        ("simplify", simplify),
    ):
        if flag is not None and not isinstance(flag, bool):
            raise _core.InvalidInputError(
                f"{name} must be True or False, got {flag!r}", ErrorCode.INVALID_ARGUMENT, field=name
            )
    for name, text in (
        ("cost", cost),
        ("heuristic", "" if heuristic is None else heuristic),
        ("sampler", "" if sampler is None else sampler),
    ):
        if not isinstance(text, str):
            raise _core.InvalidInputError(f"{name} must be a name, got {text!r}", ErrorCode.UNKNOWN_NAME, field=name)
    if progress is False:  # as in simulate(progress=False): no progress reports
        progress = None
    if progress is not None and not callable(progress):
        raise _core.InvalidInputError(
            f"progress must be a callable, None or False, got {progress!r} (plan draws no bar of its own; "
            "the CLI does)",
            ErrorCode.INVALID_ARGUMENT,
            field="progress",
        )
    ompl = ompl_planner_of(planner)
    if ompl is not None:
        if _core.CostKind(cost) != _core.CostKind.JOINT:
            raise _core.InvalidInputError(
                f"planner '{planner}' optimises the joint (P44) cost only, not cost='{cost}'",
                ErrorCode.COST_NOT_SUPPORTED,
                field="cost",
            )
        return _plan_ompl(
            scenario,
            ompl,
            time_limit=time_limit,
            seed=seed,
            simplify=simplify,
            optimality_tolerance=optimality_tolerance,
            max_memory_mb=max_memory_mb,
            sampler=sampler,
            progress=progress,
        )
    if planner != ASTAR:
        raise _core.InvalidInputError(
            f"unknown planner '{planner}' (this build has: {', '.join(available_planners())})",
            ErrorCode.UNKNOWN_NAME,
            field="planner",
        )
    spec = scenario.spec.planner
    settings = _core.PlannerSettings()
    settings.moves = spec.moves if moves is None else moves
    settings.cost = cost
    settings.time_limit_s = spec.time_limit_s if time_limit is None else time_limit
    expansions = spec.max_expansions if max_expansions is None else max_expansions
    if expansions is not None:
        settings.max_expansions = expansions
    settings.max_memory_mb = spec.max_memory_mb if max_memory_mb is None else max_memory_mb
    if heuristic is not None:
        settings.heuristic = heuristic
    if operator_decomposition is not None:
        settings.operator_decomposition = operator_decomposition
    if move_cache is not None:
        settings.move_cache = move_cache
    if incumbents is not None:
        settings.incumbents = incumbents
    if incumbent_probe is not None:
        settings.incumbent_probe = incumbent_probe
    settings.suboptimality = spec.suboptimality if suboptimality is None else suboptimality
    settings.anytime = spec.anytime if anytime is None else anytime
    sum_cost = settings.cost == _core.CostKind.SUM
    search = _core.plan_independent_groups if sum_cost and independence_detection else _core.plan_astar
    return search(scenario.step_checker(), planner_grid(scenario), scenario.start, scenario.goal, settings, progress)


def _plan_ompl(
    scenario: Scenario,
    planner: _core.OmplPlanner,
    *,
    time_limit: float | None,
    seed: int | None,
    simplify: bool | None,
    optimality_tolerance: float | None,
    max_memory_mb: float | None,
    sampler: str | None,
    progress: Progress | None,
) -> _core.PlanResult:
    spec = scenario.spec.planner
    settings = _core.OmplSettings(planner=planner)
    # Anytime planners use their whole budget: the A*'s generous scenario default applies only when
    # the scenario sets it; otherwise OmplSettings' own budget.
    if time_limit is not None:
        settings.time_limit_s = time_limit
    elif "time_limit_s" in spec.model_fields_set:
        settings.time_limit_s = spec.time_limit_s
    settings.max_memory_mb = spec.max_memory_mb if max_memory_mb is None else max_memory_mb
    if seed is not None:
        settings.seed = seed
    settings.simplify = simplify
    if optimality_tolerance is not None:
        settings.optimality_tolerance = optimality_tolerance
    if sampler is not None:
        settings.sampler = sampler
    return _core.plan_ompl(scenario.step_checker(), scenario.start, scenario.goal, settings, progress)


def plan_result_to_plan(
    scenario: Scenario,
    result: _core.PlanResult,
    *,
    planner: str = ASTAR,
    moves: int | None = None,
    cost_kind: str = _core.CostKind.JOINT,
    seed: int | None = None,
) -> Plan:
    """A ``Plan`` (for ``write_plan``) from a solved ``PlanResult``; raises ValueError otherwise.

    Its cost, steps, lower bound (``lower_bound(scenario)``) and gap are the waypoints'; its
    ``search`` (`search_record`) what the search returned. ``moves`` defaults to
    ``PlannerSettings()``'s. OMPL plans are off the grid: their ``moves`` is None, and ``seed``
    (when given) is recorded.
    """
    if not result.has_plan:
        raise _core.InvalidInputError(
            f"no plan to write: the planner ended with status '{result.status}'", ErrorCode.INVALID_ARGUMENT
        )
    cost = float(result.cost)
    bound = lower_bound(scenario)
    return Plan(
        waypoints=result.waypoints,
        scenario=scenario.name,
        planner=planner,
        moves=None if planner.startswith(OMPL_PREFIX) else (_core.PlannerSettings().moves if moves is None else moves),
        status=str(result.status),
        cost=cost,
        lower_bound=bound,
        gap=optimality_gap(cost, bound),
        search=search_record(result, cost_kind=cost_kind, seed=seed),
    )


def search_record(
    result: _core.PlanResult, *, cost_kind: str = _core.CostKind.JOINT, seed: int | None = None
) -> PlanSearch:
    """What a search returned, as a plan file's ``search`` records it (`mccd.plan_io.PlanSearch`):
    its plan's cost, objective and steps (None without a plan), its own proven bound
    (``stats.lower_bound`` when finite) and gap, its seed and counters (non-finite ones as None)."""
    solved = bool(result.has_plan)
    stats: dict[str, int | float | None] = {
        k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in result.stats.as_dict().items()
    }
    bound = float(result.stats.lower_bound)
    bound_or_none = bound if math.isfinite(bound) else None
    objective = float(result.objective) if solved else None
    return PlanSearch(
        cost_kind=str(_core.CostKind(cost_kind)),
        cost=float(result.cost) if solved else None,
        objective=objective,
        lower_bound=bound_or_none,
        gap=optimality_gap(objective, bound_or_none),
        steps=len(result.waypoints) - 1 if solved else None,
        seed=seed,
        stats=stats,
    )


def lower_bound(scenario: Scenario, checker: _core.StepChecker | None = None) -> float:
    """The best proven lower bound on the joint (P44) cost of any certified plan of the scenario
    (``plan_lower_bounds(...).best``; inf when a goal is unreachable)."""
    checker = scenario.step_checker() if checker is None else checker
    return float(_core.plan_lower_bounds(checker, scenario.start, scenario.goal, _core.CostKind.JOINT).best)
