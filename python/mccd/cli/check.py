"""``mccd check SCENARIO``: validate a scenario and print its margins."""

from __future__ import annotations

import argparse

from rich.console import Console

from mccd.cli.json_output import CHECK_FORMAT, add_json_option, emit, finished
from mccd.cli.options import Subparsers, command
from mccd.cli.printing import print_summary
from mccd.exit_codes import ExitCode
from mccd.records import cluster_record, scenario_record
from mccd.scenario import Scenario, load_scenario

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "check", "validate a scenario and print its margins")
    add_json_option(parser, CHECK_FORMAT)
    parser.set_defaults(handler=_check)


def _check(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    finished(args, "scenario", lambda: scenario_record(scenario))
    if args.json:
        emit(check_document(scenario))
    else:
        print_summary(scenario, console)
    return ExitCode.OK


def check_document(scenario: Scenario) -> dict[str, object]:
    """The ``mccd check --json`` document of a valid scenario (``mccd-check/1``)."""
    nx, ny = scenario.grid.shape
    return {
        "format": CHECK_FORMAT,
        "exit_code": int(ExitCode.OK),
        "scenario": scenario_record(scenario),
        "airspace": scenario.spec.airspace.model_dump(),
        "grid": {"nx": nx, "ny": ny, "num_nodes": scenario.grid.num_nodes},
        "nfz": [nfz.name for nfz in scenario.spec.nfz],
        "clusters": [cluster_record(c) for c in scenario.clusters],
        "start_and_goal_certified": True,  # the loader refuses a scenario whose start or goal is not
    }
