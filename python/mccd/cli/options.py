"""What the subcommands share on their command lines: argument types, the help formatter, and the
planner and simulation options of ``plan``, ``simulate`` and ``run``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, TypeAlias

from mccd import _core
from mccd.planning import ASTAR, OMPL_PREFIX
from mccd.run_dir import ANIMATION_FILE
from mccd.scenario import TimingMode
from mccd.simulation import DEFAULT_DECIMATION

__all__ = [
    "SCENARIO_HELP",
    "DefaultsFormatter",
    "Subparsers",
    "add_planner_options",
    "add_render_options",
    "add_sim_options",
    "add_timing_options",
    "command",
    "non_negative_float",
    "non_negative_int",
    "positive_float",
    "positive_int",
    "unit_fraction",
]

if TYPE_CHECKING:
    Subparsers: TypeAlias = argparse._SubParsersAction[argparse.ArgumentParser]
else:  # not subscriptable at run time
    Subparsers: TypeAlias = argparse._SubParsersAction


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def positive_float(text: str) -> float:
    value = float(text)
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def at_least_one(text: str) -> float:
    value = float(text)
    if not (value >= 1 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 1, got {text}")
    return value


def non_negative_float(text: str) -> float:
    value = float(text)
    if not (value >= 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


def unit_fraction(text: str) -> float:
    value = float(text)
    if not (value > 0 and value <= 1):
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1], got {text}")
    return value


class DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default, except None (those options say in their help what they fall back
    to) and the False of an on/off flag (it is off unless given)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or (action.nargs == 0 and isinstance(action.default, bool)):
            return action.help
        return super()._get_help_string(action)


#: Help of a SCENARIO argument: every command reads a file or standard input.
SCENARIO_HELP = "scenario TOML file, or - to read it from standard input"


def command(sub: Subparsers, name: str, help: str, scenario: str | None = SCENARIO_HELP) -> argparse.ArgumentParser:
    """A subcommand with defaults shown in --help, taking a SCENARIO (help text ``scenario``) unless
    ``scenario`` is None."""
    parser = sub.add_parser(name, help=help, formatter_class=DefaultsFormatter)
    if scenario is not None:
        parser.add_argument("scenario", metavar="SCENARIO", help=scenario)
    return parser


def add_planner_options(parser: argparse.ArgumentParser) -> None:
    """--planner, --moves, --cost, --time-limit, --suboptimality, --anytime, --incumbents: what plan and run share."""
    parser.add_argument(
        "--planner",
        default=ASTAR,
        help=f"astar, or an OMPL planner: {', '.join(OMPL_PREFIX + n for n in _core.OmplPlanner)}"
        f"{'' if _core.HAVE_OMPL else ' (this build has no OMPL)'}",
    )
    parser.add_argument(
        "--moves",
        type=int,
        choices=_core.MOVE_COUNTS,
        default=None,
        help="grid moves per leader (default: the scenario's planner.moves)",
    )
    parser.add_argument(
        "--cost",
        choices=list(_core.CostKind),
        default=_core.CostKind.JOINT.value,
        help="joint: P44 step length in the joint leader space; sum: leaders' own path lengths",
    )
    parser.add_argument(
        "--time-limit",
        type=positive_float,
        default=None,
        metavar="S",
        help="planner wall-clock seconds (default: the scenario's planner.time_limit_s)",
    )
    parser.add_argument(
        "--suboptimality",
        type=at_least_one,
        default=None,
        metavar="W",
        help="A*: a plan within W times the optimum (weighted A*; default: the scenario's planner.suboptimality, "
        "1 = optimal)",
    )
    parser.add_argument(
        "--anytime",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="A*, with --suboptimality W > 1: after the first plan, search again with W halved towards 1 until the "
        "optimum is proven or the time limit ends it (default: the scenario's planner.anytime)",
    )
    parser.add_argument(
        "--incumbents",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="A*, joint cost: plans of cheap searches (sum cost, 4 moves) bound the search and are the answer when "
        "a limit ends it (default: on)",
    )


def add_sim_options(parser: argparse.ArgumentParser) -> None:
    """--dt, --decimation, --extra-time, --force: what simulate and run share."""
    defaults = _core.SimSettings()
    parser.add_argument(
        "--dt", type=positive_float, default=None, metavar="S", help=f"RK4 step in s (default: {defaults.dt:g})"
    )
    parser.add_argument(
        "--decimation",
        type=positive_int,
        default=DEFAULT_DECIMATION,
        metavar="N",
        help="store every N-th step (the audit uses every step)",
    )
    parser.add_argument(
        "--extra-time",
        type=non_negative_float,
        default=defaults.extra_time,
        metavar="S",
        help="simulated seconds after the last waypoint, to watch the swarm settle",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="simulate even if Theorem 3 finds a cluster unstable, dt is too large for RK4 or the plan is not "
        "certified (simulate); write into an output directory that holds other files (run)",
    )


def add_timing_options(parser: argparse.ArgumentParser) -> None:
    """--timing, --cruise-speed, --safety-factor: the step timing of simulate and run (`mccd.timing`)."""
    parser.add_argument(
        "--timing",
        choices=[m.value for m in TimingMode],
        default=None,
        help="how long each step lasts: fixed (the scenario's step_duration), speed (in proportion to the "
        "leaders' travel, from the cruise speed) or auto (the shortest steps whose simulated deviation stays "
        "within safety_factor * delta) (default: scenario's [timing] mode)",
    )
    parser.add_argument(
        "--cruise-speed",
        type=positive_float,
        default=None,
        metavar="M/S",
        help="speed timing: peak desired speed of the fastest UAV of each step (default: scenario)",
    )
    parser.add_argument(
        "--safety-factor",
        type=unit_fraction,
        default=None,
        metavar="F",
        help="auto timing: largest deviation allowed, as a fraction of delta (default: scenario)",
    )


def add_refine_option(parser: argparse.ArgumentParser, *, default: bool) -> None:
    """--refine / --no-refine: certified convex refinement off the grid (docs/planning.md#refinement)."""
    parser.add_argument(
        "--refine",
        action=argparse.BooleanOptionalAction,
        default=default,
        help="shorten the plan off the grid by certified convex refinement, from it, the sum-cost grid plan "
        f"and the straight line; joint cost only (default: {'on' if default else 'off'})",
    )


def add_render_options(parser: argparse.ArgumentParser) -> None:
    """--no-animation: what run and report share (the animation is the slowest rendering stage)."""
    parser.add_argument(
        "--no-animation", action="store_true", help=f"skip {ANIMATION_FILE} (mccd animate DIR writes it later)"
    )
