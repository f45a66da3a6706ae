"""Runs of the benchmark: what one run is (``RunSpec``), what it gives (``RunRecord``), the grid of runs
and the rows (one per run and budget) read from a run's record.

The grid: for every scenario, the A* (8 and 4 moves) and RRT-Connect run once per budget (their result
depends on it; A* is deterministic, so one run, RRT-Connect once per seed); an anytime OMPL planner
runs once per seed with the largest budget and answers every budget from its cost trace
(``budgets.read_at_budget``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from mccd import _core
from mccd.bench.budgets import read_at_budget
from mccd.bench.planners import astar_moves, is_anytime

__all__ = ["ROW_FIELDS", "RunRecord", "RunSpec", "budget_rows", "build_runs"]


@dataclass(frozen=True)
class RunSpec:
    """One planner call: scenario, planner (benchmark name), time limit (s), OMPL seed (None for A*) and
    the A*'s cost ("joint" or "sum"; OMPL planners optimise the joint cost) and suboptimality W."""

    run_id: int
    scenario: str  # the scenario file's stem
    scenario_path: str
    planner: str
    budget_s: float
    seed: int | None
    read_budgets: tuple[float, ...]  # the budgets this run answers (all up to budget_s for anytime planners)
    cost: str = _core.CostKind.JOINT.value
    suboptimality: float = 1.0  # the A*'s W (1: optimal)
    max_memory_mb: float | None = None  # the A*'s memory limit (None: the benchmarks' default)
    anytime: bool = False  # the A*'s restarts towards the optimum after its first plan (W > 1)

    @staticmethod
    def from_dict(data: dict[str, Any]) -> RunSpec:
        return RunSpec(**{**data, "read_budgets": tuple(data["read_budgets"])})


@dataclass
class RunRecord:
    """What one run gave. Times in s, memory in MB, costs P44 (NaN when unsolved).

    ``memory_mb`` is the worker's peak RSS during the planner call minus its RSS after loading the
    scenario; ``planner_peak_mb`` the planner's own ``stats.peak_memory_mb``. ``certified`` is
    ``mccd.verify_plan``'s verdict on the solved plan (None when unsolved); ``status`` is "error" when
    the run failed (``error`` says why).
    """

    spec: RunSpec
    status: str = "error"
    solved: bool = False
    cost: float = math.nan
    objective: float = math.nan  # the optimised cost (the A*'s "sum" cost, else = cost)
    unsimplified_cost: float = math.nan
    first_solution_s: float = math.nan
    time_s: float = math.nan
    wall_s: float = math.nan
    cost_trace: list[list[float]] = field(default_factory=list)
    steps: int | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    clusters: int | None = None
    memory_mb: float = math.nan
    rss_base_mb: float = math.nan
    planner_peak_mb: float = math.nan
    certified: bool | None = None
    certification: str = ""  # the first violation when not certified
    diagnosis: str = ""  # why no plan exists, "<reason>:<cluster>" (empty when solved or not diagnosed)
    error: str = ""
    core: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_dict(data: dict[str, Any]) -> RunRecord:
        nan_fields = {f.name for f in fields(RunRecord) if isinstance(f.default, float)}
        values = {k: v for k, v in data.items() if k in {f.name for f in fields(RunRecord)}}
        values.update({k: math.nan for k in nan_fields if values.get(k, 0.0) is None})  # runs.json stores NaN as null
        values["spec"] = RunSpec.from_dict(data["spec"])
        return RunRecord(**values)


def build_runs(scenarios: dict[str, str], planners: list[str], budgets: list[float], seeds: int) -> list[RunSpec]:
    """The grid: scenarios (stem -> path) x planners x budgets x seeds (see the module docstring).

    OMPL seeds are 1..seeds (OMPL refuses seed 0).
    """
    budgets = sorted(budgets)
    specs: list[RunSpec] = []

    def add(stem: str, planner: str, budget: float, seed: int | None, read: list[float]) -> None:
        specs.append(RunSpec(len(specs), stem, scenarios[stem], planner, budget, seed, tuple(read)))

    for stem in scenarios:
        for planner in planners:
            if astar_moves(planner) is not None:
                for budget in budgets:
                    add(stem, planner, budget, None, [budget])
            elif is_anytime(planner):
                for seed in range(1, seeds + 1):
                    add(stem, planner, budgets[-1], seed, budgets)
            else:
                for budget in budgets:
                    for seed in range(1, seeds + 1):
                        add(stem, planner, budget, seed, [budget])
    return specs


#: Columns of runs.csv, one row per run and budget.
ROW_FIELDS = [
    "run_id",
    "scenario",
    "planner",
    "moves",
    "seed",
    "budget_s",
    "run_budget_s",
    "derived",
    "status",
    "solved",
    "cost",
    "first_solution_s",
    "unsimplified_cost",
    "time_s",
    "wall_s",
    "steps",
    "step_checks",
    "post_process_s",
    "expanded",
    "generated",
    "planner_peak_mb",
    "memory_mb",
    "rss_base_mb",
    "certified",
    "certification",
    "error",
    "core",
    "clusters",
]


def budget_rows(record: RunRecord) -> list[dict[str, Any]]:
    """The record's rows, one per budget it answers. A row read from the trace of a longer run
    (``derived``) has no effort or memory columns: those are of the whole run."""
    spec = record.spec
    rows = []
    for budget in spec.read_budgets:
        value = read_at_budget(
            run_budget_s=spec.budget_s,
            solved=record.solved,
            cost=record.cost,
            first_solution_s=record.first_solution_s,
            cost_trace=record.cost_trace,
            budget_s=budget,
        )
        row: dict[str, Any] = {k: None for k in ROW_FIELDS}
        row.update(
            run_id=spec.run_id,
            scenario=spec.scenario,
            planner=spec.planner,
            moves=astar_moves(spec.planner),
            seed=spec.seed,
            budget_s=budget,
            run_budget_s=spec.budget_s,
            derived=value.derived,
            solved=value.solved,
            cost=value.cost,
            first_solution_s=value.first_solution_s,
            certified=record.certified,
            certification=record.certification,
            error=record.error,
            core=record.core,
            clusters=record.clusters,
        )
        if record.status == "error":
            row["status"] = "error"
        elif value.derived:
            row["status"] = "solved" if value.solved else "time_limit"
        else:
            row.update(
                status=record.status,
                unsimplified_cost=record.unsimplified_cost,
                time_s=record.time_s,
                wall_s=record.wall_s,
                steps=record.steps,
                step_checks=record.stats.get("step_checks"),
                post_process_s=record.stats.get("post_process_s"),
                expanded=record.stats.get("expanded"),
                generated=record.stats.get("generated"),
                planner_peak_mb=record.planner_peak_mb,
                memory_mb=record.memory_mb,
                rss_base_mb=record.rss_base_mb,
            )
        rows.append(row)
    return rows
