"""``mccd plan SCENARIO --out PLAN.json``: plan the leaders (optimal grid A*, or an OMPL planner)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from rich.console import Console

from mccd import _core
from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable
from mccd.cli.json_output import PLAN_RESULT_FORMAT, add_json_option, emit, finished
from mccd.cli.options import (
    Subparsers,
    add_planner_options,
    add_refine_option,
    command,
    non_negative_float,
    positive_float,
    positive_int,
)
from mccd.cli.printing import no_plan_hint, plan_line, planner_stats_line
from mccd.cli.progress import PlanDisplay, add_progress_option, plan_progress, progress_wanted
from mccd.exit_codes import ExitCode, for_plan_status
from mccd.plan_io import Plan, write_plan
from mccd.planning import OMPL_PREFIX, plan, plan_result_to_plan
from mccd.records import plan_record, scenario_record
from mccd.scenario import load_scenario

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "plan", "plan the leaders (optimal grid A*, or an OMPL planner)")
    parser.add_argument("--out", required=True, metavar="PLAN.json", help="where to write the plan (mccd-plan/1)")
    add_planner_options(parser)
    add_refine_option(parser, default=False)
    parser.add_argument(
        "--max-expansions",
        type=positive_int,
        default=None,
        metavar="N",
        help="A* node expansions (default: the scenario's planner.max_expansions, unset: no limit)",
    )
    parser.add_argument(
        "--max-memory-mb",
        type=positive_float,
        default=None,
        metavar="M",
        help="planner memory in MB (default: the scenario's planner.max_memory_mb)",
    )
    ompl = parser.add_argument_group("OMPL planners")
    ompl_defaults = _core.OmplSettings()
    ompl.add_argument("--seed", type=positive_int, default=None, help=f"ompl::RNG seed (default: {ompl_defaults.seed})")
    ompl.add_argument(
        "--simplify",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="OMPL path simplification after planning (default: only for ompl-rrtconnect)",
    )
    ompl.add_argument(
        "--optimality-tolerance",
        type=non_negative_float,
        default=None,
        metavar="TOL",
        help="stop once the cost is within TOL of the straight-line lower bound (0: whole budget; "
        f"default: {ompl_defaults.optimality_tolerance:g})",
    )
    ompl.add_argument(
        "--sampler",
        choices=list(_core.OmplSampler),
        default=None,
        help="state sampler: deformation (each cluster a deformed copy of its triangle within the deformation "
        f"bound) or uniform (every coordinate uniform); default: {ompl_defaults.sampler}",
    )
    add_progress_option(parser)
    add_json_option(parser, PLAN_RESULT_FORMAT)
    parser.set_defaults(handler=_plan)


def _plan(args: argparse.Namespace, console: Console) -> int:
    refuse_to_overwrite_inputs([args.out], [args.scenario])
    refuse_unwritable([args.out])
    scenario = load_scenario(args.scenario)
    finished(args, "scenario", lambda: scenario_record(scenario))
    moves = scenario.spec.planner.moves if args.moves is None else args.moves
    is_ompl = args.planner.startswith(OMPL_PREFIX)
    seed = (_core.OmplSettings().seed if args.seed is None else args.seed) if is_ompl else None
    with plan_progress(progress_wanted(args), f"planning {scenario.name} ({args.planner})") as display:
        progress = _recording(args, display) if args.json else display
        result = plan(
            scenario,
            planner=args.planner,
            moves=moves,
            cost=args.cost,
            time_limit=args.time_limit,
            suboptimality=args.suboptimality,
            max_expansions=args.max_expansions,
            anytime=args.anytime,
            incumbents=args.incumbents,
            max_memory_mb=args.max_memory_mb,
            seed=args.seed,
            simplify=args.simplify,
            optimality_tolerance=args.optimality_tolerance,
            sampler=args.sampler,
            progress=progress,
        )
    # A limit that leaves the best plan found so far is not a failure: the plan is certified, and
    # its status and gap say how far from optimal it may be.
    code = ExitCode.OK if result.has_plan else for_plan_status(result.status)
    # The search is done; an interrupted document has no file (none was written).
    finished(
        args,
        "plan",
        lambda: plan_record(result, None, planner=args.planner, moves=moves, cost_kind=args.cost, file=None, seed=seed),
    )
    plan_file = None
    if result.has_plan:
        plan_file = plan_result_to_plan(
            scenario, result, planner=args.planner, moves=moves, cost_kind=args.cost, seed=seed
        )
        if args.refine:
            from mccd.refinement import refine_if_joint  # scipy and Clarabel: only when refining

            plan_file = refine_if_joint(scenario, plan_file, args.cost)
        write_plan(args.out, plan_file)
    suboptimality = scenario.spec.planner.suboptimality if args.suboptimality is None else args.suboptimality
    hint = no_plan_hint(result, planner=args.planner, cost=args.cost, suboptimality=suboptimality, command="plan")
    if args.json:
        for note in result.notes:
            print(f"note: {note}", file=sys.stderr)
        if hint is not None:
            print(hint, file=sys.stderr)
        record = plan_record(
            result, plan_file, planner=args.planner, moves=moves, cost_kind=args.cost, file=args.out, seed=seed
        )
        emit(
            {
                "format": PLAN_RESULT_FORMAT,
                "exit_code": int(code),
                "scenario": scenario_record(scenario),
                "plan": record,
            }
        )
        return code
    _print_result(result, plan_file, args, seed, hint, console)
    return code


def _recording(args: argparse.Namespace, display: PlanDisplay | None) -> Callable[[_core.PlanStats], None]:
    """A planner progress callback that keeps the latest statistics as the ``planner_progress``
    of an interrupted --json document (and feeds ``display``, if any)."""
    latest: list[dict[str, int | float]] = []

    def record(stats: _core.PlanStats) -> None:
        latest[:] = [stats.as_dict()]
        if display is not None:
            display(stats)

    finished(args, "planner_progress", lambda: latest[0] if latest else None)
    return record


def _print_result(
    result: _core.PlanResult,
    plan_file: Plan | None,
    args: argparse.Namespace,
    seed: int | None,
    hint: str | None,
    console: Console,
) -> None:
    console.print(planner_stats_line(result, args.planner, seed), markup=False, soft_wrap=True)
    if seed is not None:
        for note in result.notes:
            console.print(f"  {note}", markup=False, soft_wrap=True)
    if plan_file is None:
        if result.diagnosis.message:
            console.print(f"  {result.diagnosis.message}", markup=False, soft_wrap=True)
        if hint is not None:
            console.print(hint, markup=False, soft_wrap=True)
        return
    console.print(plan_line(plan_file) + f" -> {args.out}", markup=False, soft_wrap=True)
