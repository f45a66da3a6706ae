"""``mccd verify SCENARIO --plan PLAN.json [--sim SIM.npz]``: certify every step of a plan, and
audit a simulation of it."""

from __future__ import annotations

import argparse
import sys

from rich.console import Console

from mccd import _core
from mccd._core import CheckMode, ErrorCode
from mccd.audit import audit
from mccd.cli.json_output import VERIFY_FORMAT, add_json_option, emit, finished
from mccd.cli.options import Subparsers, command
from mccd.cli.printing import print_audit, print_verification
from mccd.exit_codes import ExitCode
from mccd.plan_io import Plan, read_plan
from mccd.records import scenario_record, simulation_record
from mccd.scenario import Scenario, load_scenario
from mccd.simulation import SimOutput, load_npz, plan_hash, scenario_hash
from mccd.verify import PAPER_MODE_NOTE, verify_plan

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "verify", "certify every step of a plan (and audit its simulation)")
    parser.add_argument("--plan", required=True, metavar="PLAN.json", help="plan file (mccd-plan/1)")
    parser.add_argument(
        "--mode",
        choices=list(_core.CheckMode),
        default=_core.CheckMode.CERTIFIED.value,
        help="certified: every instant of every step (docs/safety.md); paper: the paper's conditions at "
        "the waypoints only, for comparison (not sufficient)",
    )
    parser.add_argument(
        "--sim", default=None, metavar="SIM.npz", help="also audit this simulation of the plan (mccd simulate)"
    )
    add_json_option(parser, VERIFY_FORMAT)
    parser.set_defaults(handler=_verify)


def _warn(warnings: list[str], message: str) -> None:
    warnings.append(message)
    print(f"warning: {message}", file=sys.stderr)


def _load_sim_for(scenario: Scenario, plan: Plan, path: str, warnings: list[str]) -> SimOutput:
    """The simulation file, checked to be of ``plan`` (bad input otherwise); warns on other mismatches."""
    sim = load_npz(path)
    if sim.plan_hash != plan_hash(plan):
        raise _core.InvalidInputError(
            f"{path}: the simulation was made from a different plan (plan hash "
            f"{sim.plan_hash[:12]}..., the plan's is {plan_hash(plan)[:12]}...)",
            ErrorCode.SIM_MISMATCH,
            field="plan_hash",
        )
    if sim.scenario != scenario.name:
        _warn(warnings, f"{path}: the simulation is of scenario '{sim.scenario}', not '{scenario.name}'")
    elif sim.scenario_hash != scenario_hash(scenario):
        _warn(warnings, f"{path}: the scenario '{scenario.name}' changed since it was simulated")
    if sim.forced:
        _warn(warnings, f"{path}: the simulation was forced past a stability refusal")
    return sim


def _plan_part(path: str, plan: Plan) -> dict[str, object]:
    """The ``plan`` of the verify document: the file and what identifies the plan."""
    return {"file": path, "scenario": plan.scenario, "planner": plan.planner, "hash": plan_hash(plan)}


def _verify(args: argparse.Namespace, console: Console) -> int:
    # With a simulation, a scenario whose gains fail Theorem 3 can still be audited (mccd simulate --force).
    scenario = load_scenario(args.scenario, allow_unstable=args.sim is not None)
    finished(args, "scenario", lambda: scenario_record(scenario))
    plan = read_plan(args.plan)
    finished(args, "plan", lambda: _plan_part(args.plan, plan))
    result = verify_plan(scenario, plan, mode=args.mode)
    finished(args, "verification", result.to_dict)
    warnings: list[str] = []
    sim = None
    if args.sim is not None:
        sim = _load_sim_for(scenario, plan, args.sim, warnings)
        finished(args, "simulation", lambda: simulation_record(sim, args.sim))
        for c in scenario.clusters:
            if not c.stability.stable:
                _warn(warnings, f"cluster '{c.name}': the gains fail Theorem 3")
    audited = audit(sim, scenario) if sim is not None else None
    valid = result.valid and (audited is None or audited.passed)
    code = ExitCode.OK if valid else ExitCode.NOT_VALID
    if args.json:
        for warning in result.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        emit(
            {
                "format": VERIFY_FORMAT,
                "exit_code": int(code),
                "valid": valid,
                "mode": args.mode,
                # Only the certified mode certifies; paper mode's "valid" is the paper's conditions.
                "certified": valid and args.mode == CheckMode.CERTIFIED,
                "note": PAPER_MODE_NOTE if args.mode == CheckMode.PAPER else None,
                "scenario": scenario_record(scenario),
                "plan": _plan_part(args.plan, plan),
                "verification": result.to_dict(),
                "simulation": simulation_record(sim, args.sim) if sim is not None else None,
                "audit": audited.to_dict() if audited is not None else None,
                "warnings": list(result.warnings) + warnings,
            }
        )
        return code
    print_verification(result, args.mode, console)
    if audited is not None:
        print_audit(audited, sim, console)
    return code
