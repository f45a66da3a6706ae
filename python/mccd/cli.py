"""The ``mccd`` command line (SPEC §9). Thin: parsing, calling the library, printing.

Exit codes: 0 success, 1 the plan is not certified (``verify``), 2 bad input, 3 no plan exists
(``plan``), 4 a planner limit was hit (``plan``).
"""

from __future__ import annotations

import argparse
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from rich.console import Console
from rich.table import Table

from mccd import _core
from mccd.layout import generate_followers
from mccd.plan_io import read_plan, write_plan
from mccd.planning import STATUS_EXIT, plan, plan_result_to_plan
from mccd.scenario import Scenario, load_scenario, parse_scenario, read_scenario_data, validate_spec
from mccd.toml_format import dumps_toml
from mccd.verify import verify_plan

__all__ = ["main"]

EXIT_OK = 0
EXIT_VIOLATION = 1
EXIT_BAD_INPUT = 2


def _margins_table(scenario: Scenario) -> Table:
    """Per cluster: N, d_s, d_b, delta_max, delta (m), lambda_min, A Hurwitz and Theorem 3 verdicts."""
    table = Table(title=f"scenario '{scenario.name}' ({scenario.source})")
    table.add_column("cluster", no_wrap=True)
    for column in ("N", "d_s", "d_b", "delta_max", "delta", "lambda_min", "A Hurwitz (max Re)", "Thm 3 (max Re)"):
        table.add_column(column, justify="right", no_wrap=True)
    for c in scenario.clusters:
        m, w, s = c.margins, c.weights, c.stability
        table.add_row(
            c.name, str(c.num_uavs), f"{m.d_s:.4f}", f"{m.d_b:.4f}", f"{m.delta_max:.4f}",
            f"{m.delta:.4f}", f"{m.lambda_min:.4f}",
            f"{'yes' if w.hurwitz else 'NO'} ({w.max_real_eigenvalue:.3g})",
            f"{'stable' if s.stable else 'UNSTABLE'} ({s.max_real_root:.3g})",
        )
    return table


def _print_summary(scenario: Scenario, console: Console) -> None:
    console.print(_margins_table(scenario))
    nx, ny = scenario.grid.shape
    a = scenario.spec.airspace
    console.print(
        f"airspace [{a.xmin:g}, {a.xmax:g}] x [{a.ymin:g}, {a.ymax:g}] at z = {a.z:g} m; "
        f"grid {nx} x {ny} nodes; {len(scenario.nfzs)} no-fly zone(s); "
        f"start and goal configurations certified"
    )


def _cmd_check(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    _print_summary(scenario, console)
    return EXIT_OK


def _cmd_verify(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    plan = read_plan(args.plan)
    result = verify_plan(scenario, plan, mode=args.mode)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if result.valid:
        console.print(f"certified: {result.num_steps} step(s), cost {result.cost:.6g} (P44), mode {args.mode}")
        return EXIT_OK
    console.print(f"NOT certified: {len(result.violations)} violation(s) in {result.num_steps} step(s)", markup=False)
    for violation in result.violations:
        console.print(f"  {violation.describe()}", markup=False, soft_wrap=True)
    return EXIT_VIOLATION


def _cmd_plan(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    moves = scenario.spec.planner.moves if args.moves is None else args.moves
    result = plan(scenario, planner=args.planner, moves=moves, cost=args.cost, time_limit=args.time_limit,
                  max_expansions=args.max_expansions, max_memory_mb=args.max_memory_mb)
    s = result.stats
    console.print(f"{result.status}: expanded {s.expanded}, generated {s.generated}, "
                  f"{s.step_checks} step certificates, {s.time_s:.3f} s, peak {s.peak_memory_mb:.1f} MB")
    if not result.solved:
        if result.diagnosis.message:
            console.print(f"  {result.diagnosis.message}", markup=False, soft_wrap=True)
        return STATUS_EXIT.get(result.status, EXIT_BAD_INPUT)
    write_plan(args.out, plan_result_to_plan(scenario, result, planner=args.planner, moves=moves, cost_kind=args.cost))
    console.print(f"plan: {len(result.waypoints) - 1} step(s), cost {result.cost:.6g} (P44), "
                  f"objective {result.objective:.6g} ({args.cost}) -> {args.out}")
    return EXIT_OK


def _cmd_generate_followers(args: argparse.Namespace, console: Console) -> int:
    path = Path(args.scenario)
    data = read_scenario_data(path)
    spec = validate_spec(data, str(path))
    names = [c.name for c in spec.cluster]
    if args.cluster is not None and args.cluster not in names:
        raise _core.InvalidInputError(f"{path}: no cluster named '{args.cluster}' (clusters: {', '.join(names)})")
    seed = spec.seed if args.seed is None else args.seed
    for index, cluster in enumerate(spec.cluster):
        if args.cluster is not None and cluster.name != args.cluster:
            continue
        positions, in_neighbours = generate_followers(cluster.leaders.start, args.count, cluster.eps, seed)
        data["cluster"][index]["followers"] = {
            "positions": positions.tolist(),
            "in_neighbours": in_neighbours.tolist(),
        }
    text = dumps_toml(data)
    scenario = parse_scenario(text, str(path))  # the file is only rewritten when the result is valid
    _write_atomically(path, text)
    which = f"cluster '{args.cluster}'" if args.cluster is not None else "every cluster"
    console.print(f"wrote {args.count} follower(s) into {which} (seed {seed}) of {path}")
    _print_summary(scenario, console)
    return EXIT_OK


def _write_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.chmod(tmp, stat.S_IMODE(path.stat().st_mode))  # mkstemp makes 0600; keep the file's mode
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mccd", description="Multi-cluster continuum deformation: certified safety and planning.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"mccd {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="validate a scenario and print its margins",
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    check.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    check.set_defaults(handler=_cmd_check)

    verify = sub.add_parser("verify", help="certify every step of a plan",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    verify.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    verify.add_argument("--plan", required=True, metavar="PLAN.json", help="plan file (mccd-plan/1)")
    verify.add_argument("--mode", choices=("certified", "paper"), default="certified",
                        help="safety conditions: SPEC §4 (certified) or the paper's Props 4-5")
    verify.set_defaults(handler=_cmd_verify)

    planp = sub.add_parser("plan", help="plan the leaders with the optimal grid A*",
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    planp.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    planp.add_argument("--out", required=True, metavar="PLAN.json", help="where to write the plan")
    planp.add_argument("--planner", default="astar", help="astar (OMPL planners: ompl-<name>, when built)")
    planp.add_argument("--moves", type=int, choices=(8, 4), default=None, help="grid moves (default: scenario)")
    planp.add_argument("--cost", choices=("joint", "sum"), default="joint",
                       help="joint: P44 step length in the joint leader space; sum: leaders' own path lengths")
    planp.add_argument("--time-limit", type=float, default=None, metavar="S", help="seconds (default: scenario)")
    planp.add_argument("--max-expansions", type=_non_negative_int, default=None, metavar="N")
    planp.add_argument("--max-memory-mb", type=float, default=None, metavar="M")
    planp.set_defaults(handler=_cmd_plan)

    generate = sub.add_parser("generate-followers", help="write a seeded follower layout into a scenario",
                              formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    generate.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file, rewritten in place")
    generate.add_argument("--count", type=_non_negative_int, required=True, help="followers per cluster")
    generate.add_argument("--seed", type=_non_negative_int, default=None, help="seed (default: the scenario's)")
    generate.add_argument("--cluster", default=None, metavar="NAME", help="only this cluster (default: all)")
    generate.set_defaults(handler=_cmd_generate_followers)
    return parser


def _version() -> str:
    from mccd import __version__

    return __version__


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit code (bad input is printed, never a traceback)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    # Rich falls back to 80 columns off a terminal; the margins table needs a little more.
    console = Console(file=sys.stdout, highlight=False, width=None if sys.stdout.isatty() else 120)
    handler: Callable[[argparse.Namespace, Console], int] = args.handler
    try:
        return handler(args, console)
    except _core.MccdError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
