"""``mccd simulate SCENARIO --plan PLAN.json --out SIM.npz``: simulate the swarm flying a plan, and
audit the flight (exit code 1 when the audit fails; ``--no-audit`` skips it)."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console

from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable
from mccd.audit import audit
from mccd.cli.options import Subparsers, add_sim_options, add_timing_options, command
from mccd.cli.printing import print_audit, sim_line, timing_line
from mccd.cli.progress import add_progress_option, progress_wanted
from mccd.exit_codes import ExitCode
from mccd.plan_io import read_plan
from mccd.scenario import load_scenario
from mccd.simulation import save_npz, simulate
from mccd.timing import step_timing
from mccd.verify import verify_plan

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "simulate", "simulate the swarm flying a plan")
    parser.add_argument("--plan", required=True, metavar="PLAN.json", help="plan file (mccd-plan/1)")
    parser.add_argument("--out", required=True, metavar="SIM.npz", help="where to write the simulation")
    add_sim_options(parser)
    add_timing_options(parser)
    parser.add_argument(
        "--no-audit",
        action="store_true",
        help="skip the audit of the flight (docs/simulation.md#audit); without it, a failed audit exits with "
        f"code {int(ExitCode.NOT_VALID)} (the simulation is written either way)",
    )
    add_progress_option(parser)
    parser.set_defaults(handler=_simulate)


def _simulate(args: argparse.Namespace, console: Console) -> int:
    refuse_to_overwrite_inputs([args.out], [args.scenario, args.plan])
    refuse_unwritable([args.out])
    scenario = load_scenario(args.scenario, allow_unstable=True)  # the simulation refuses unstable clusters
    plan = read_plan(args.plan)
    if plan.scenario and plan.scenario != scenario.name:
        print(f"warning: the plan was made for scenario '{plan.scenario}', not '{scenario.name}'", file=sys.stderr)
    # A plan that is not certified (a step unsafe, or not from start to goal) is not flown unless
    # asked: its simulation would look like a flight of this scenario's plan.
    verification = verify_plan(scenario, plan)
    if not verification.valid:
        reasons = "; ".join(v.describe() for v in verification.violations[:3])
        more = len(verification.violations) - 3
        reasons += f"; and {more} more" if more > 0 else ""
        if not args.force:
            print(
                f"error: {args.plan}: the plan is not certified for {scenario.source} ({reasons}); "
                "run mccd verify for the details, or use --force to simulate it anyway",
                file=sys.stderr,
            )
            return ExitCode.NOT_VALID
        print(f"warning: {args.plan}: simulating a plan that is not certified ({reasons})", file=sys.stderr)
    settings = {
        "dt": args.dt,
        "decimation": args.decimation,
        "extra_time": args.extra_time,
        "force": args.force,
        "progress": progress_wanted(args),
    }
    timing = step_timing(
        scenario, plan, mode=args.timing, cruise_speed=args.cruise_speed, safety_factor=args.safety_factor, **settings
    )
    sim = timing.simulation  # auto's confirming simulation is the flight
    if sim is None:
        sim = simulate(scenario, plan, step_durations=timing.durations, **settings)
    save_npz(args.out, sim)
    console.print(timing_line(timing), markup=False, soft_wrap=True)
    console.print(sim_line(sim) + f" -> {args.out}", markup=False, soft_wrap=True)
    if args.no_audit:
        for j, name in enumerate(sim.cluster_names):
            delta = scenario.clusters[j].delta
            worst = float(sim.max_deviation[:, j].max())
            console.print(f"  cluster '{name}': max deviation {worst:.6g} m (delta {delta:.6g} m)", markup=False)
        console.print("not audited (--no-audit): the exit code says nothing about the flight", markup=False)
        return ExitCode.OK
    # The flight is audited as `mccd run` and `mccd verify --sim` audit it: a simulation that leaves
    # its margins is a failure of this command, not a success with numbers to read.
    result = audit(sim, scenario)
    print_audit(result, sim, console)
    return ExitCode.OK if result.passed else ExitCode.NOT_VALID
