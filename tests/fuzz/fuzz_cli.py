"""Fuzz target: bytes -> an argument list for ``mccd.cli.main``, run in a scratch directory.

The bytes choose a subcommand, then words: the subcommands' own option strings (read from the
parser, so new options are fuzzed too), file names of seed files (a scenario, a plan, a simulation,
a run directory), numbers at the edges, and free text. ``main`` must return an exit code (or
argparse exits); any exception escaping it is a finding, since the CLI promises no traceback.

Every file the command line names is a relative name inside the scratch directory, which gets
fresh copies of the seeds before each input: free text with a path separator or made of dots is
replaced, so no command can write outside it. Left out: ``bench`` (runs benchmarks for seconds),
``report`` and ``animate`` (matplotlib rendering, seconds per input); ``run`` always gets
``--no-report``. Plans get a short ``--time-limit`` appended (the last value wins).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys

import atheris
from harness import SCENARIOS, SCRATCH, fuzz, quiet

from mccd.cli.app import main, parser

SKIPPED = ("bench", "report", "animate")
SEED_DIR = SCRATCH / "seeds"
WORK_DIR = SCRATCH / "work"


def _options() -> dict[str, list[str]]:
    subparsers = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {
        name: sorted({flag for action in sub._actions for flag in action.option_strings})
        for name, sub in subparsers.choices.items()
        if name not in SKIPPED
    }


OPTIONS = _options()
COMMANDS = sorted(OPTIONS)
VALUES = [
    "scenario.toml",
    "infeasible.toml",
    "plan.json",
    "sim.npz",
    "rundir",
    "-",
    "out.json",
    "out.npz",
    "out.csv",
    "newdir",
    "0",
    "1",
    "2",
    "-1",
    "0.01",
    "1e309",
    "nan",
    "inf",
    "-0",
    "99999999999999999999",
    "astar",
    "ompl-rrtconnect",
    "ompl-aitstar",
    "sum",
    "joint",
    "",
]


def _seed_files() -> None:
    """Seeds for the command line's file arguments (made once; copied into WORK_DIR per input)."""
    SEED_DIR.mkdir(parents=True, exist_ok=True)
    shutil.copy(SCENARIOS / "paper_case1.toml", SEED_DIR / "scenario.toml")
    shutil.copy(SCENARIOS / "infeasible_walled_goal.toml", SEED_DIR / "infeasible.toml")
    with quiet():
        code = main(["plan", str(SEED_DIR / "scenario.toml"), "--out", str(SEED_DIR / "plan.json")])
        code |= main(
            [
                "simulate",
                str(SEED_DIR / "scenario.toml"),
                "--plan",
                str(SEED_DIR / "plan.json"),
                "--out",
                str(SEED_DIR / "sim.npz"),
            ]
        )
        code |= main(["run", str(SEED_DIR / "scenario.toml"), "--out", str(SEED_DIR / "rundir"), "--no-report"])
    assert code == 0, "the seed files could not be made"


def _free_text(provider: atheris.FuzzedDataProvider) -> str:
    word = provider.ConsumeUnicodeNoSurrogates(provider.ConsumeIntInRange(0, 24))
    if os.sep in word or (os.altsep and os.altsep in word) or (word.strip(".") == "" and word):
        return "x"  # could name a place outside the scratch directory
    return word.replace("\0", "")


def argv_of(data: bytes) -> list[str]:
    provider = atheris.FuzzedDataProvider(data)
    command = provider.PickValueInList(COMMANDS)
    words = [command]
    for _ in range(provider.ConsumeIntInRange(0, 8)):
        kind = provider.ConsumeIntInRange(0, 2)
        if kind == 0 and OPTIONS[command]:
            words.append(provider.PickValueInList(OPTIONS[command]))
        elif kind == 1:
            words.append(provider.PickValueInList(VALUES))
        else:
            words.append(_free_text(provider))
    if command in ("plan", "run") and "--time-limit" in OPTIONS[command]:
        words += ["--time-limit", "0.5"]
    if command == "run":
        words.append("--no-report")
    return words


def one_input(data: bytes) -> None:
    argv = argv_of(data)
    shutil.rmtree(WORK_DIR, ignore_errors=True)
    shutil.copytree(SEED_DIR, WORK_DIR)
    os.chdir(WORK_DIR)
    with quiet():
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's --help and --version
            code = exc.code if isinstance(exc.code, int) else 2
    assert isinstance(code, int) and 0 <= code <= 130, f"exit code {code!r} for {argv}"


if __name__ == "__main__":
    _seed_files()
    fuzz(one_input)
    sys.exit(0)
