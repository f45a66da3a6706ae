"""``mccd generate-followers SCENARIO --count K``: write a seeded follower layout into a scenario.

The scenario file is rewritten in place. With ``-`` it is read from standard input and the result
is written to standard output (the report goes to stderr), so the command works as a filter.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from rich.console import Console

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import refuse_unwritable, write_text
from mccd.cli.options import Subparsers, command, non_negative_int
from mccd.cli.printing import print_summary
from mccd.exit_codes import ExitCode
from mccd.layout import generate_followers
from mccd.scenario import MAX_FOLLOWERS, STDIN, parse_scenario, read_scenario_data, scenario_source, validate_spec
from mccd.toml_format import dumps_toml

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(
        sub,
        "generate-followers",
        "write a seeded follower layout into a scenario",
        "scenario TOML file, rewritten in place; - reads standard input and writes the result to stdout",
    )
    parser.add_argument(
        "--count", type=_follower_count, required=True, help=f"followers per cluster, 0 to {MAX_FOLLOWERS}"
    )
    parser.add_argument("--seed", type=non_negative_int, default=None, help="seed (default: the scenario's)")
    parser.add_argument("--cluster", default=None, metavar="NAME", help="only this cluster (default: all)")
    parser.set_defaults(handler=_generate)


def _follower_count(text: str) -> int:
    count = non_negative_int(text)
    if count > MAX_FOLLOWERS:
        raise argparse.ArgumentTypeError(f"at most {MAX_FOLLOWERS} followers per cluster, got {count}")
    return count


def _generate(args: argparse.Namespace, console: Console) -> int:
    source = scenario_source(args.scenario)
    if args.scenario != STDIN:  # it is rewritten in place
        refuse_unwritable([args.scenario], field="scenario")
    data = read_scenario_data(args.scenario)
    spec = validate_spec(data, source)
    names = [c.name for c in spec.cluster]
    if args.cluster is not None and args.cluster not in names:
        raise _core.InvalidInputError(
            f"{source}: no cluster named '{args.cluster}' (clusters: {', '.join(names)})",
            ErrorCode.UNKNOWN_NAME,
            field="cluster",
        )
    seed = spec.seed if args.seed is None else args.seed
    for index, cluster in enumerate(spec.cluster):
        if args.cluster is not None and cluster.name != args.cluster:
            continue
        # The margin Theorem 1 will ask of the layout: (delta + eps) / (delta_max + eps) <= lambda_min,
        # with delta 0 and lambda_min 1 when the scenario leaves them to be derived.
        lambda_min = 1.0 if cluster.lambda_min is None else cluster.lambda_min
        needed = ((cluster.delta or 0.0) + cluster.eps) / lambda_min - cluster.eps
        try:
            positions, in_neighbours = generate_followers(
                np.array(cluster.leaders.start), args.count, cluster.eps, seed, min_delta_max=max(needed, 0.0)
            )
        except _core.InvalidInputError as exc:
            message = f"{source}: cluster '{cluster.name}': {exc}"
            raise _core.InvalidInputError(message, exc.code, field="count") from None
        data["cluster"][index]["followers"] = {
            "positions": positions.tolist(),
            "in_neighbours": in_neighbours.tolist(),
        }
    text = dumps_toml(data)
    scenario = parse_scenario(text, source)  # the file is only rewritten when the result is valid
    which = f"cluster '{args.cluster}'" if args.cluster is not None else "every cluster"
    if args.scenario == STDIN:  # a filter: the scenario on stdout, the report on stderr
        sys.stdout.write(text)
        sys.stdout.flush()
        console = Console(file=sys.stderr, highlight=False, width=None if sys.stderr.isatty() else 120)
        console.print(f"wrote {args.count} follower(s) into {which} (seed {seed}) of the scenario on stdout")
    else:
        write_text(Path(args.scenario), text)
        console.print(f"wrote {args.count} follower(s) into {which} (seed {seed}) of {source}")
    print_summary(scenario, console)
    return ExitCode.OK
