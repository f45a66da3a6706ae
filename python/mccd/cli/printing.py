"""How the subcommands show results in the terminal: the margins and audit tables, verdict lines."""

from __future__ import annotations

import math
import sys

from rich.console import Console
from rich.table import Table

from mccd import _core
from mccd._core import CheckMode, CostKind, PlanResult, PlanStatus
from mccd.audit import AuditCheckKind, AuditResult
from mccd.exit_codes import ExitCode, for_plan_status
from mccd.plan_io import Plan
from mccd.planning import ASTAR, OMPL_PREFIX, available_planners
from mccd.scenario import Scenario
from mccd.simulation import SimOutput
from mccd.tables import AUDIT_COLUMNS, MARGINS_COLUMNS, audit_notes, audit_rows, margins_rows
from mccd.timing import StepTiming, TimingMode
from mccd.verify import PAPER_MODE_NOTE, PlanVerification

__all__ = [
    "audit_table",
    "margins_table",
    "no_plan_hint",
    "plan_line",
    "planner_stats_line",
    "print_audit",
    "print_summary",
    "print_verification",
    "sim_line",
    "timing_line",
]


def margins_table(scenario: Scenario) -> Table:
    """Per cluster: N, d_s, d_b, delta_max, delta (m), lambda_min, A Hurwitz and Theorem 3 verdicts."""
    table = Table(title=f"scenario '{scenario.name}' ({scenario.source})")
    table.add_column(MARGINS_COLUMNS[0], no_wrap=True)
    for column in MARGINS_COLUMNS[1:]:
        table.add_column(column, justify="right", no_wrap=True)
    for row in margins_rows(scenario):
        table.add_row(*row)
    return table


def plan_line(plan: Plan) -> str:
    """ "plan: K step(s), cost C (P44), lower bound B, gap G %": the plan in the file; then, when a
    limit ended the search, the search's own bound, and the refinement and its input when refined."""
    line = f"plan: {plan.num_steps} step(s), cost {plan.cost:#.6g} (P44)"
    if plan.lower_bound is not None:
        line += f", lower bound {plan.lower_bound:#.6g}"
    if plan.gap is not None:
        line += f", gap {100 * plan.gap:.3g} %"
    search = plan.search
    if search is not None and search.cost_kind != CostKind.JOINT and search.objective is not None:
        line += f"; the search optimised the {search.cost_kind} cost: {search.objective:#.6g}"
    if plan.status != PlanStatus.SOLVED and search is not None and search.lower_bound is not None:
        # A limit ended the search with its incumbent (docs/planning.md#incumbents).
        within = f"within {100 * search.gap:.3g} % of " if search.gap is not None else "above "
        line += (
            f"; {plan.status}: the best plan found, {within}the search's lattice optimum "
            f"(>= {search.lower_bound:#.6g}, {search.cost_kind} cost)"
        )
    if plan.refinement is not None:
        r = plan.refinement
        seed = "" if r.get("seed", r["input_planner"]) == r["input_planner"] else f", from the {r['seed']} plan"
        steps = f"{search.steps} step(s), " if search is not None and search.steps is not None else ""
        line += (
            f"; refined from {r['input_planner']}'s {steps}cost "
            f"{r['input_cost']:#.6g}{seed} ({r['iterations']} convex programs, {r['time_s']:.3f} s)"
        )
    return line


def planner_stats_line(result: PlanResult, planner: str, seed: int | None) -> str:
    """How the planner ended and what it did, in its own terms: the A*'s nodes expanded and
    generated; an OMPL planner's graph vertices and certificates (it expands no node)."""
    s = result.stats
    if planner.startswith(OMPL_PREFIX):
        first = "no plan" if math.isnan(s.first_solution_s) else f"first plan at {s.first_solution_s:.3f} s"
        return (
            f"{result.status} ({planner}, seed {seed}): {first}, {len(result.cost_trace)} "
            f"improvement(s), {s.generated} graph vertices, {s.step_checks} segment and "
            f"{s.configuration_checks} configuration certificates, {s.time_s:.3f} s, "
            f"memory +{s.peak_memory_mb:.1f} MB"
        )
    return (
        f"{result.status}: expanded {s.expanded}, generated {s.generated}, "
        f"{s.step_checks} step certificates, {s.time_s:.3f} s, peak {s.peak_memory_mb:.1f} MB"
    )


#: The W that `no_plan_hint` suggests to an optimal A* (a restart of the anytime search starts there too).
SUGGESTED_SUBOPTIMALITY = 1.5

# What raises each limit: the option of ``mccd plan`` and the scenario's key (``mccd run`` has the key only).
_LIMIT_SETTINGS = {
    PlanStatus.TIME_LIMIT: ("--time-limit", "planner.time_limit_s"),
    PlanStatus.MEMORY_LIMIT: ("--max-memory-mb", "planner.max_memory_mb"),
    PlanStatus.EXPANSION_LIMIT: ("--max-expansions", "planner.max_expansions"),
}


def no_plan_hint(result: PlanResult, *, planner: str, cost: str, suboptimality: float, command: str) -> str | None:
    """What to try when a planner limit ended the search without a plan (exit code 4): the other
    planners that fit (OMPL optimises the joint cost only), a bounded-suboptimal A*, or a larger
    limit (``command``'s option, else the scenario's key). None when there is a plan, or when no
    plan exists (a proof, not a limit)."""
    if result.has_plan or for_plan_status(result.status) != ExitCode.LIMIT:
        return None
    status = PlanStatus(result.status)
    tries: list[str] = []
    ompl = [name for name in available_planners() if name.startswith(OMPL_PREFIX)]
    rrtconnect = OMPL_PREFIX + _core.OmplPlanner.RRTCONNECT
    if _core.CostKind(cost) == _core.CostKind.JOINT and rrtconnect in ompl and planner != rrtconnect:
        tries.append(f"--planner {rrtconnect} (a first certified plan, fast, not optimal)")
        anytime = [name for name in ompl if name not in (rrtconnect, planner)]
        if planner == ASTAR and anytime:
            tries.append(f"an OMPL planner that improves its plan for the whole budget ({', '.join(anytime)})")
    if planner == ASTAR:
        w = SUGGESTED_SUBOPTIMALITY if suboptimality <= 1.0 else None
        tries.append(
            f"--suboptimality {w:g} (a plan within {w:g} times the optimum, from a smaller search)"
            if w is not None
            else f"a larger --suboptimality than {suboptimality:g}"
        )
    option, key = _LIMIT_SETTINGS[status]
    limit = status.value.replace("_", " ")
    where = f"{option}, or the scenario's {key}" if command == "plan" or status == PlanStatus.TIME_LIMIT else key
    tries.append(f"a larger {limit} ({where})")
    ran = f" ({result.stats.time_s:.3g} s)" if status == PlanStatus.TIME_LIMIT else ""
    listed = ", ".join(tries[:-1]) + f" or {tries[-1]}" if len(tries) > 1 else tries[0]
    return f"hint: no plan within the {limit}{ran}; try {listed}"


def print_summary(scenario: Scenario, console: Console) -> None:
    console.print(margins_table(scenario))
    nx, ny = scenario.grid.shape
    a = scenario.spec.airspace
    console.print(
        f"airspace [{a.xmin:g}, {a.xmax:g}] x [{a.ymin:g}, {a.ymax:g}] at z = {a.z:g} m; "
        f"grid {nx} x {ny} nodes; {len(scenario.nfzs)} no-fly zone(s); "
        f"start and goal configurations certified"
    )


def print_verification(result: PlanVerification, mode: str, console: Console) -> None:
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if result.valid and mode == CheckMode.PAPER:
        console.print(
            f"passes the paper's conditions: {result.num_steps} step(s), cost {result.cost:.6g} (P44); "
            f"{PAPER_MODE_NOTE}",
            markup=False,
            soft_wrap=True,
        )
        return
    if result.valid:
        console.print(f"certified: {result.num_steps} step(s), cost {result.cost:.6g} (P44), mode {mode}")
        return
    console.print(f"NOT certified: {len(result.violations)} violation(s) in {result.num_steps} step(s)", markup=False)
    for violation in result.violations:
        console.print(f"  {violation.describe()}", markup=False, soft_wrap=True)


def audit_table(result: AuditResult, sim: SimOutput | None = None) -> Table:
    """One row per cluster and check: worst value, limit, margin, when, verdict."""
    title = f"simulation audit ({result.num_steps} steps, {result.duration:.6g} s"
    title += f", dt {sim.dt:g} s)" if sim is not None else ")"
    table = Table(title=title)
    for column in AUDIT_COLUMNS[:2]:
        table.add_column(column, no_wrap=True)
    for column in AUDIT_COLUMNS[2:]:
        table.add_column(column, justify="right", no_wrap=True)
    for row in audit_rows(result):
        table.add_row(*row)
    return table


def print_audit(result: AuditResult, sim: SimOutput | None, console: Console) -> None:
    console.print(audit_table(result, sim))
    for note in audit_notes(result):
        console.print(f"  {note}", markup=False, soft_wrap=True)
    checks = [result.check(AuditCheckKind.DEVIATION, j) for j in range(len(result.cluster_names))]
    deviations = ", ".join(
        f"'{name}' {c.value:.4g} m <= delta {c.limit:.4g} m: {'yes' if c.passed else 'NO'}"
        for name, c in zip(result.cluster_names, checks, strict=True)
    )
    console.print(f"max deviation vs delta: {deviations}", markup=False, soft_wrap=True)
    if result.passed:
        console.print(f"audit passed: {len(result.checks)} check(s) at every step", markup=False)
        return
    console.print(f"audit FAILED: {len(result.failures)} check(s)", markup=False)
    for failure in result.failures_by_time:
        console.print(f"  {failure.describe()}", markup=False, soft_wrap=True)


def sim_line(sim: SimOutput) -> str:
    return (
        f"simulated {sim.num_uavs} UAVs for {sim.duration:.6g} s: {sim.num_steps} RK4 steps of {sim.dt:g} s "
        f"in {sim.wall_time_s:.3g} s ({sim.real_time_factor:.4g}x real time, "
        f"{sim.uav_steps_per_second:.3g} UAV-steps/s), {sim.num_samples} samples stored"
    )


def timing_line(timing: StepTiming) -> str:
    """The chosen timing: mode, flight time, steps and, for auto, the deviation / delta reached."""
    d = timing.durations
    steps = f"{timing.num_steps} step(s)"
    if timing.num_steps:
        low, high = float(d.min()), float(d.max())
        steps += f" of {low:.4g} s" if high == low else f" of {low:.4g}-{high:.4g} s"
    text = f"timing: {timing.mode}, flight {timing.flight_time:.6g} s in {steps}"
    spec = timing.spec
    if timing.mode == TimingMode.SPEED:
        text += f"; cruise speed {spec.cruise_speed:g} m/s peak, at least {spec.min_step_duration:g} s per step"
    if timing.mode == TimingMode.AUTO and timing.deviation_fraction is not None:
        reached = ", ".join(
            f"'{name}' {f:.3g}" for name, f in zip(timing.cluster_names, timing.deviation_fraction, strict=True)
        )
        text += (
            f"; max deviation / delta: {reached} (target <= {spec.safety_factor:g}); "
            f"{timing.num_simulations} simulations in {timing.wall_time_s:.3g} s"
        )
    return text
