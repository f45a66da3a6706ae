"""The whole pipeline behind ``mccd run``: check -> plan -> simulate -> verify -> report.

`run_pipeline` validates the scenario, plans it, simulates the plan, certifies the plan and audits
the simulation, and writes ``scenario.toml``, ``plan.json``, ``sim.npz`` and ``summary.json`` into
the output directory (`mccd.run_dir`; ``scenario.toml`` and ``summary.json`` also when no plan was
found). Then, unless ``report=False``, it renders from them the figures, the animation (unless
``animation=False``), the interactive view and ``report.html`` (`mccd.render`). It returns a
`RunOutcome` with a `RunStatus` and the `mccd.exit_codes.ExitCode` of that status (bad input
raises; the CLI maps it to ``BAD_INPUT``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mccd import _core
from mccd._core import ErrorCode, InvalidInputError
from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable, write_text
from mccd.audit import AuditResult, audit
from mccd.exit_codes import ExitCode
from mccd.plan_io import Plan, write_plan
from mccd.planning import ASTAR, OMPL_PREFIX, plan, plan_result_to_plan
from mccd.planning import Progress as PlanProgress
from mccd.records import clean, plan_record, scenario_record, simulation_record
from mccd.refinement import refine_if_joint
from mccd.render import render_run, rendered_files
from mccd.run_dir import (
    FIGURES_DIR,
    PLAN_FILE,
    RUN_FORMAT,
    SCENARIO_FILE,
    SIM_FILE,
    SUMMARY_FILE,
    Run,
    RunStatus,
    scenario_text,
)
from mccd.scenario import Scenario, load_scenario
from mccd.simulation import DEFAULT_DECIMATION, Progress, SimOutput, save_npz, simulate
from mccd.timing import StepTiming, step_timing
from mccd.verify import PlanVerification, verify_plan

__all__ = [
    "PLAN_FILE",
    "RUN_FORMAT",
    "SCENARIO_FILE",
    "SIM_FILE",
    "SUMMARY_FILE",
    "RunOutcome",
    "RunStatus",
    "run_pipeline",
]


@dataclass(eq=False)
class RunOutcome:
    """What ``run_pipeline`` did; stages that did not run are None."""

    status: RunStatus
    scenario: Scenario
    out_dir: Path
    plan_result: _core.PlanResult
    plan: Plan | None = None
    timing: StepTiming | None = None
    sim: SimOutput | None = None
    verification: PlanVerification | None = None
    audit: AuditResult | None = None
    timings: dict[str, float] = field(default_factory=dict)  # s per stage
    summary: dict[str, Any] = field(default_factory=dict)  # what summary.json holds

    @property
    def exit_code(self) -> ExitCode:
        """The exit code of `status`."""
        return self.status.exit_code

    def as_run(self) -> Run:
        """The run directory this outcome wrote, as `mccd.load_run` would read it back."""
        return Run(directory=self.out_dir, scenario=self.scenario, summary=self.summary, plan=self.plan, sim=self.sim)


def _refuse_foreign_files(out: Path, outputs: list[Path]) -> None:
    """Raises InvalidInputError (code run-directory) when ``out`` holds anything that is not an
    earlier run's file (which the run replaces): a mistyped --out must not mix a run into, or
    beside, someone else's files. ``force`` skips it (the run's own files are still replaced)."""
    if not out.is_dir():
        return
    known = {p.name for p in outputs if p.parent == out} | {FIGURES_DIR}
    foreign = sorted(
        p.name + ("/" if p.is_dir() else "")
        for p in out.iterdir()
        if p.name not in known and not (p.name.startswith(".") and ".tmp" in p.name)  # atomic writes' leftovers
    )
    figures = out / FIGURES_DIR
    if figures.is_dir():
        own = {p.name for p in outputs if p.parent == figures}
        foreign += sorted(f"{FIGURES_DIR}/{p.name}" for p in figures.iterdir() if p.name not in own)
    if foreign:
        listed = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise InvalidInputError(
            f"{out}: the output directory holds files that are not an earlier run's ({listed}); "
            "choose a new or empty directory, or use --force to write the run beside them",
            ErrorCode.RUN_DIRECTORY,
            field="out",
        )


def run_pipeline(
    scenario: Scenario | str | Path,
    out_dir: str | Path,
    *,
    planner: str = ASTAR,
    moves: int | None = None,
    cost: str = _core.CostKind.JOINT,
    time_limit: float | None = None,
    suboptimality: float | None = None,
    anytime: bool | None = None,
    incumbents: bool | None = None,
    dt: float | None = None,
    decimation: int = DEFAULT_DECIMATION,
    extra_time: float | None = None,
    force: bool = False,
    timing_mode: str | None = None,
    cruise_speed: float | None = None,
    safety_factor: float | None = None,
    report: bool = True,
    animation: bool = True,
    refine: bool = True,
    progress: Progress = True,
    plan_progress: PlanProgress | None = None,
    on_planned: Callable[[], None] | None = None,
) -> RunOutcome:
    """Runs check -> plan -> timing -> simulate -> verify + audit, writing the run's files into
    ``out_dir``, then (``report``) its figures, animation (``animation``), interactive view and
    report (`mccd.render.render_run`).

    ``scenario`` is a loaded Scenario or a path (``"-"``: standard input). ``progress`` is the
    simulation's (`mccd.simulation.simulate`), ``plan_progress`` the planner's callback
    (`mccd.planning.plan`); ``on_planned`` is called when planning ends (to clear a progress display
    before the simulation's). ``suboptimality`` is the A*'s W, ``anytime`` its restarts towards
    the optimum and ``incumbents`` its cheap-plan bounds (`mccd.planning.plan`).
    ``timing_mode``, ``cruise_speed`` and ``safety_factor`` override the
    scenario's ``[timing]`` (`mccd.step_timing`). ``refine`` (joint cost only) shortens the plan
    off the grid, certified, from it and the default seeds (`mccd.refinement.refine_plan`). Raises
    InvalidInputError (or another MccdError) for bad input (code ``timing-not-found`` when auto
    timing finds no timing within its bounds), and, unless ``force``, before planning when Theorem 3
    finds a cluster unstable.
    """
    timings: dict[str, float] = {}
    clock = time.perf_counter()
    start = clock
    source: str | Path = scenario.source if isinstance(scenario, Scenario) else scenario
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, allow_unstable=True)
    if not force:  # refuse before planning what would not be simulated
        for c in scenario.clusters:
            if not c.stability.stable:
                raise InvalidInputError(
                    f"{scenario.source}: cluster '{c.name}': the closed loop is unstable by Theorem 3 (a root has "
                    f"real part {c.stability.max_real_part:.6g} >= 0 at mu = {c.stability.worst_mu:.6g}); change "
                    f"the gains or the in-neighbours (force simulates anyway)",
                    ErrorCode.THEOREM3,
                    field="gains",
                    cluster=c.index,
                )
    out = Path(out_dir)
    outputs = [out / SCENARIO_FILE, *(out / f for f in (PLAN_FILE, SIM_FILE, SUMMARY_FILE)), *rendered_files(out)]
    refuse_to_overwrite_inputs(outputs, [source])
    refuse_unwritable(outputs, given=out, makes_directories=True)
    if not force:
        _refuse_foreign_files(out, outputs)
    out.mkdir(parents=True, exist_ok=True)
    for stale in outputs[1:]:  # an earlier run's file would pass for this run's
        stale.unlink(missing_ok=True)
    write_text(out / SCENARIO_FILE, scenario_text(scenario))
    clock = _lap(timings, "check", clock)

    moves = scenario.spec.planner.moves if moves is None else moves
    result = plan(
        scenario,
        planner=planner,
        moves=moves,
        cost=cost,
        time_limit=time_limit,
        suboptimality=suboptimality,
        anytime=anytime,
        incumbents=incumbents,
        progress=plan_progress,
    )
    if on_planned is not None:
        on_planned()
    clock = _lap(timings, "plan", clock)
    outcome = RunOutcome(status=RunStatus.OK, scenario=scenario, out_dir=out, plan_result=result, timings=timings)
    if not result.has_plan:  # a limit may leave the best plan it found: that one flies
        outcome.status = RunStatus(result.status)
        _finish(outcome, planner, moves, cost, start, animation, report, progress)
        return outcome

    outcome.plan = plan_result_to_plan(
        scenario, result, planner=planner, moves=moves, cost_kind=cost, seed=_seed(planner)
    )
    if refine:
        outcome.plan = refine_if_joint(scenario, outcome.plan, cost)
        clock = _lap(timings, "refine", clock)
    write_plan(out / PLAN_FILE, outcome.plan)
    clock = _lap(timings, "write_plan", clock)

    outcome.timing = step_timing(
        scenario,
        outcome.plan,
        mode=timing_mode,
        cruise_speed=cruise_speed,
        safety_factor=safety_factor,
        dt=dt,
        decimation=decimation,
        extra_time=extra_time,
        force=force,
        progress=progress,
    )
    clock = _lap(timings, "timing", clock)
    outcome.sim = outcome.timing.simulation  # auto's confirming simulation is the flight
    if outcome.sim is None:
        outcome.sim = simulate(
            scenario,
            outcome.plan,
            step_durations=outcome.timing.durations,
            dt=dt,
            decimation=decimation,
            extra_time=extra_time,
            force=force,
            progress=progress,
        )
        clock = _lap(timings, "simulate", clock)
    else:  # the flight was simulated within the timing stage: count it as the simulate stage, not twice
        timings["simulate"] = outcome.timing.simulation_time_s
        timings["timing"] -= timings["simulate"]
    save_npz(out / SIM_FILE, outcome.sim)
    clock = _lap(timings, "write_sim", clock)

    outcome.verification = verify_plan(scenario, outcome.plan)
    clock = _lap(timings, "verify", clock)
    outcome.audit = audit(outcome.sim, scenario)
    _lap(timings, "audit", clock)

    certified, audited = outcome.verification.valid, outcome.audit.passed
    if not certified and not audited:
        outcome.status = RunStatus.NOT_CERTIFIED_AND_AUDIT_FAILED
    elif not certified:
        outcome.status = RunStatus.NOT_CERTIFIED
    elif not audited:
        outcome.status = RunStatus.AUDIT_FAILED
    _finish(outcome, planner, moves, cost, start, animation, report, progress)
    return outcome


def _finish(
    outcome: RunOutcome,
    planner: str,
    moves: int,
    cost: str,
    start: float,
    animation: bool,
    report: bool,
    progress: Progress,
) -> None:
    """Writes the summary, renders the run from it (the report shows this first summary), then
    writes the summary again with the rendering timings. A run whose rendering fails keeps its
    summary."""
    outcome.timings["total"] = time.perf_counter() - start
    _write_summary(outcome, planner, moves, cost)
    if report:
        render_run(outcome.as_run(), animation=animation, progress=progress, timings=outcome.timings)
        outcome.timings["total"] = time.perf_counter() - start
        _write_summary(outcome, planner, moves, cost)


def _lap(timings: dict[str, float], name: str, since: float) -> float:
    now = time.perf_counter()
    timings[name] = now - since
    return now


def _seed(planner: str) -> int | None:
    """The seed an OMPL planner ran with (the run takes OMPL's default), None for the A*."""
    return _core.OmplSettings().seed if planner.startswith(OMPL_PREFIX) else None


def _write_summary(outcome: RunOutcome, planner: str, moves: int, cost: str) -> None:
    result = outcome.plan_result
    summary: dict[str, Any] = {
        "format": RUN_FORMAT,
        "scenario": scenario_record(outcome.scenario),
        "status": outcome.status,
        "exit_code": outcome.exit_code,
        # What plan.json holds (refined or not, with its proven gap), and the search's own record.
        "plan": plan_record(
            result, outcome.plan, planner=planner, moves=moves, cost_kind=cost, file=PLAN_FILE, seed=_seed(planner)
        ),
    }
    if outcome.verification is not None:
        summary["verification"] = outcome.verification.to_dict()
    if outcome.timing is not None:
        summary["timing"] = outcome.timing.to_dict()
    if outcome.sim is not None:
        summary["simulation"] = simulation_record(outcome.sim, SIM_FILE)
    if outcome.audit is not None:
        summary["audit"] = outcome.audit.to_dict()
    summary["timings_s"] = dict(outcome.timings)
    outcome.summary = clean(summary)
    text = json.dumps(outcome.summary, indent=2, allow_nan=False)
    write_text(outcome.out_dir / SUMMARY_FILE, text + "\n")
