"""``mccd new --clusters M --nfz K --size W,H --seed S --out F.toml``: write a random scenario.

The options are the fields of `mccd.generator.GeneratorParams` (with dashes), which validates them
and holds their defaults. The generator is imported, and the options added, only when ``new`` is
the command being parsed: every other command starts without it (about 28 ms). The file is
written atomically and never replaces an existing file unless ``--force``; ``--out -`` writes the
scenario to standard output and the report to stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import refuse_unwritable, write_text
from mccd.cli.options import Subparsers, command
from mccd.cli.printing import print_summary
from mccd.exit_codes import ExitCode
from mccd.scenario import parse_scenario

__all__ = ["register"]

#: How the summary names a scenario written to standard output.
STDOUT_SOURCE = "<stdout>"


def _default(name: str) -> object:
    from mccd.generator import GeneratorParams

    return GeneratorParams.model_fields[name].default


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(
        sub, "new", "write a random scenario with certified starts and goals and convex no-fly zones", scenario=None
    )
    if invoked == "new":  # the generator's options, only when they will be parsed
        _add_options(parser)
    parser.set_defaults(handler=_new)


def _add_options(parser: argparse.ArgumentParser) -> None:
    from mccd.generator import GeneratorParams, GoalShape

    parser.add_argument("--clusters", type=int, required=True, metavar="M", help="number of clusters, at least 1")
    parser.add_argument("--nfz", type=int, required=True, metavar="K", help="number of no-fly zones, 0 or more")
    parser.add_argument(
        "--size", type=_pair, required=True, metavar="W,H", help="width and height of the airspace [0, W] x [0, H] (m)"
    )
    parser.add_argument(
        "--seed", type=int, required=True, metavar="S", help="seed of every random choice; the scenario's seed"
    )
    parser.add_argument(
        "--out", required=True, metavar="FILE", help="scenario file to write; - writes it to standard output"
    )
    parser.add_argument("--force", action="store_true", help="replace FILE if it exists")
    parser.add_argument(
        "--lambda-min", type=float, default=_default("lambda_min"), metavar="L", help="every cluster's lambda_min"
    )
    parser.add_argument(
        "--delta",
        type=float,
        default=None,
        metavar="M",
        help="every cluster's delta (m), written beside lambda_min (default: derived from lambda_min and the layout)",
    )
    parser.add_argument(
        "--followers",
        type=int,
        default=_default("followers"),
        metavar="N",
        help="followers per cluster, laid out by mccd generate-followers' generator",
    )
    parser.add_argument("--eps", type=float, default=_default("eps"), metavar="M", help="UAV body radius (m)")
    parser.add_argument(
        "--spacing", type=float, default=_default("spacing"), metavar="M", help="grid spacing along x and y (m)"
    )
    parser.add_argument(
        "--triangle-cells",
        type=int,
        default=_default("triangle_cells"),
        metavar="C",
        help="leading triangles span C x C grid cells",
    )
    parser.add_argument(
        "--goal-shape",
        choices=[g.value for g in GoalShape],
        default=GoalShape(str(_default("goal_shape"))).value,
        help="goal triangle: the start one translated, also rotated by a multiple of 90 degrees, or also deformed "
        "within lambda_min",
    )
    low, high = GeneratorParams.model_fields["nfz_size"].default
    parser.add_argument(
        "--nfz-size",
        type=_pair,
        default=None,
        metavar="LO,HI",
        help=f"range of each NFZ's semi-axes in grid cells (default: {low:g},{high:g})",
    )
    parser.add_argument(
        "--max-attempts",
        type=int,
        default=_default("max_attempts"),
        metavar="N",
        help="positions tried per cluster start, goal and NFZ in one try",
    )
    parser.add_argument(
        "--restarts",
        type=int,
        default=_default("restarts"),
        metavar="N",
        help="times the placement starts over when a cluster or NFZ finds no room",
    )
    parser.add_argument(
        "--follower-seed", type=int, default=_default("follower_seed"), metavar="S", help="seed of the follower layouts"
    )
    parser.add_argument("--name", default=None, help="scenario name (default: random_c<M>_nfz<K>_seed<S>)")


def _pair(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be two numbers separated by a comma, e.g. 100,80; got {text!r}"
        ) from None


def _new(args: argparse.Namespace, console: Console) -> int:
    from mccd.generator import GeneratorParams, generate_scenario, scenario_toml

    out = None if args.out == "-" else Path(args.out)
    if out is not None and not args.force and (out.exists() or out.is_symlink()):
        raise _core.InvalidInputError(
            f"{out} exists; refusing to replace it (use --force to overwrite it)",
            ErrorCode.INVALID_ARGUMENT,
            field="out",
        )
    if out is not None:
        refuse_unwritable([out])
    names = GeneratorParams.model_fields
    fields = {name: getattr(args, name) for name in names if getattr(args, name, None) is not None}
    text = scenario_toml(generate_scenario(**fields))
    # What is written is what the loader reads back (and the summary names the file).
    scenario = parse_scenario(text, STDOUT_SOURCE if out is None else str(out))
    what = (
        f"{scenario.num_clusters} cluster(s) of {scenario.clusters[0].num_uavs} UAVs and {len(scenario.nfzs)} "
        f"no-fly zone(s), seed {scenario.seed}"
    )
    if out is None:
        sys.stdout.write(text)
        sys.stdout.flush()
        console = Console(file=sys.stderr, highlight=False, width=None if sys.stderr.isatty() else 120)
        console.print(f"wrote scenario '{scenario.name}' to stdout: {what}")
    else:
        write_text(out, text)
        console.print(f"wrote {out}: scenario '{scenario.name}', {what}")
    print_summary(scenario, console)
    return ExitCode.OK
