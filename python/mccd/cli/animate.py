"""``mccd animate DIR [--out PATH]``: the animation of a run's flight, a GIF or an MP4."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rich.console import Console

from mccd.animation import DEFAULT_DPI, DEFAULT_FPS, DEFAULT_LENGTH_S, FORMATS, frame_count, write_animation
from mccd.atomic_write import refuse_to_overwrite_inputs
from mccd.cli.options import Subparsers, command, positive_float, positive_int
from mccd.cli.progress import add_progress_option, progress_wanted
from mccd.exit_codes import ExitCode
from mccd.run_dir import ANIMATION_FILE, PLAN_FILE, SCENARIO_FILE, SIM_FILE, SUMMARY_FILE, load_run

__all__ = ["register"]


def register(sub: Subparsers, *, invoked: str | None) -> None:
    parser = command(sub, "animate", "animate a run's flight: a GIF, or an MP4 with ffmpeg", scenario=None)
    parser.add_argument("run_dir", metavar="DIR", help="run directory (mccd run SCENARIO --out DIR)")
    parser.add_argument(
        "--out",
        default=None,
        metavar="PATH",
        help=f"a {' or '.join(FORMATS)} file; MP4 needs ffmpeg (default: DIR/{ANIMATION_FILE})",
    )
    parser.add_argument("--fps", type=positive_float, default=DEFAULT_FPS, metavar="N", help="frames per second")
    parser.add_argument(
        "--length", type=positive_float, default=DEFAULT_LENGTH_S, metavar="S", help="seconds the whole flight takes"
    )
    parser.add_argument(
        "--dpi", type=positive_int, default=DEFAULT_DPI, metavar="N", help="pixels per inch of the figure (6 in high)"
    )
    add_progress_option(parser)
    parser.set_defaults(handler=_animate)


def _animate(args: argparse.Namespace, console: Console) -> int:
    directory = Path(args.run_dir)
    out = Path(args.out) if args.out is not None else directory / ANIMATION_FILE
    inputs = [directory / name for name in (SCENARIO_FILE, PLAN_FILE, SIM_FILE, SUMMARY_FILE)]
    refuse_to_overwrite_inputs([out], inputs, field="out")
    run = load_run(directory)
    start = time.perf_counter()
    path = write_animation(run, out, fps=args.fps, length_s=args.length, dpi=args.dpi, progress=progress_wanted(args))
    seconds = time.perf_counter() - start
    console.print(
        f"animated '{run.scenario.name}': {frame_count(args.fps, args.length)} frames at {args.fps:g} fps "
        f"in {seconds:.1f} s -> {path}",
        markup=False,
        soft_wrap=True,
    )
    return ExitCode.OK
