"""``mccd run SCENARIO --out DIR``: check, plan, simulate and verify, writing a run directory."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from mccd.cli.options import (
    Subparsers,
    add_planner_options,
    add_refine_option,
    add_render_options,
    add_sim_options,
    add_timing_options,
    command,
)
from mccd.cli.printing import (
    no_plan_hint,
    plan_line,
    planner_stats_line,
    print_audit,
    print_summary,
    print_verification,
    sim_line,
    timing_line,
)
from mccd.cli.progress import add_progress_option, plan_progress, progress_wanted
from mccd.pipeline import run_pipeline
from mccd.render import RENDER_STAGES
from mccd.run_dir import (
    ANIMATION_FILE,
    FIGURES_DIR,
    FLIGHT_VIEW_FILE,
    PLAN_FILE,
    REPORT_FILE,
    SCENARIO_FILE,
    SIM_FILE,
    SUMMARY_FILE,
)

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "run", "check, plan, simulate and verify; write plan, simulation, summary and report")
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help=f"output directory ({SCENARIO_FILE}, {PLAN_FILE}, {SIM_FILE}, {SUMMARY_FILE}, {REPORT_FILE}, "
        f"{FLIGHT_VIEW_FILE}, {FIGURES_DIR}/)",
    )
    add_planner_options(parser)
    add_refine_option(parser, default=True)
    add_sim_options(parser)
    add_timing_options(parser)
    add_progress_option(parser)
    parser.add_argument(
        "--no-report",
        action="store_true",
        help=f"skip {REPORT_FILE}, {ANIMATION_FILE}, {FLIGHT_VIEW_FILE} and {FIGURES_DIR}/ (mccd report DIR writes "
        "them later)",
    )
    add_render_options(parser)
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace, console: Console) -> int:
    show = progress_wanted(args)
    with plan_progress(show, f"planning ({args.planner})") as display:
        outcome = run_pipeline(
            args.scenario,
            args.out,
            planner=args.planner,
            moves=args.moves,
            cost=args.cost,
            time_limit=args.time_limit,
            suboptimality=args.suboptimality,
            anytime=args.anytime,
            incumbents=args.incumbents,
            dt=args.dt,
            decimation=args.decimation,
            extra_time=args.extra_time,
            force=args.force,
            timing_mode=args.timing,
            cruise_speed=args.cruise_speed,
            safety_factor=args.safety_factor,
            report=not args.no_report,
            animation=not args.no_animation,
            refine=args.refine,
            progress=show,
            plan_progress=display,
            on_planned=display.close if display is not None else None,
        )
    out = Path(args.out)
    print_summary(outcome.scenario, console)
    result = outcome.plan_result
    seed = (outcome.summary["plan"].get("search") or {}).get("seed")  # the OMPL seed planned with; None for the A*
    console.print("plan: " + planner_stats_line(result, args.planner, seed), markup=False, soft_wrap=True)
    if outcome.plan is None:
        if result.diagnosis.message:
            console.print(f"  {result.diagnosis.message}", markup=False, soft_wrap=True)
        planner = outcome.scenario.spec.planner
        suboptimality = planner.suboptimality if args.suboptimality is None else args.suboptimality
        hint = no_plan_hint(result, planner=args.planner, cost=args.cost, suboptimality=suboptimality, command="run")
        if hint is not None:
            console.print(hint, markup=False, soft_wrap=True)
        console.print(f"no plan; summary -> {out / SUMMARY_FILE}", markup=False)
        _print_report(outcome.timings, out, console)
        return outcome.exit_code
    console.print(plan_line(outcome.plan) + f" -> {out / PLAN_FILE}", markup=False, soft_wrap=True)
    assert outcome.sim is not None and outcome.verification is not None and outcome.audit is not None
    assert outcome.timing is not None
    console.print(timing_line(outcome.timing), markup=False, soft_wrap=True)
    console.print(sim_line(outcome.sim) + f" -> {out / SIM_FILE}", markup=False, soft_wrap=True)
    print_verification(outcome.verification, "certified", console)
    print_audit(outcome.audit, outcome.sim, console)
    t = outcome.timings
    console.print(
        f"timings: check {t['check']:.3f} s, plan {t['plan']:.3f} s, timing {t['timing']:.3f} s, "
        f"simulate {t['simulate']:.3f} s, "
        f"verify {t['verify']:.3f} s, audit {t['audit']:.3f} s, total {t['total']:.3f} s; "
        f"summary -> {out / SUMMARY_FILE}",
        markup=False,
        soft_wrap=True,
    )
    _print_report(t, out, console)
    return outcome.exit_code


def _print_report(timings: dict[str, float], out: Path, console: Console) -> None:
    if "report" not in timings:
        return
    stages = ", ".join(f"{stage} {timings[stage]:.3f} s" for stage in RENDER_STAGES if stage in timings)
    console.print(f"rendered: {stages} -> {out / REPORT_FILE}", markup=False, soft_wrap=True)
