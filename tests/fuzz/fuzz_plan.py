"""Fuzz target: bytes -> plan JSON file -> mccd.read_plan; a plan that reads is then verified
against scenarios/paper_case1.toml (its shape may not fit: that is an InvalidInputError).

Seeds: plans of the scenarios made by tests/fuzz/run.py (A* on paper_case1), plus small JSON texts.
"""

from __future__ import annotations

import sys

from harness import SCENARIOS, fuzz, library_call, quiet, scratch_file

import mccd

SCENARIO = mccd.load_scenario(SCENARIOS / "paper_case1.toml")


def one_input(data: bytes) -> None:
    path = scratch_file("plan.json", data)
    with quiet():
        plan = library_call(lambda: mccd.read_plan(path))
        if plan is not None:
            library_call(lambda: mccd.verify_plan(SCENARIO, plan))  # type: ignore[arg-type]


if __name__ == "__main__":
    fuzz(one_input)
    sys.exit(0)
