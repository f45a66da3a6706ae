"""Fuzz target: bytes -> scenario TOML file -> mccd.load_scenario; a scenario that loads is then
checked (what ``mccd check --json`` computes), certified on one step and planned with tiny limits.

Seeds: scenarios/*.toml (tests/fuzz/run.py copies them into the corpus directory).
"""

from __future__ import annotations

import sys

import numpy as np
from harness import fuzz, library_call, quiet, scratch_file

import mccd
from mccd.cli.check import check_document

# Tiny limits: one input must take well under a second, whatever grid the fuzzer writes.
PLAN_LIMITS = {"time_limit": 0.05, "max_expansions": 50, "max_memory_mb": 64.0, "progress": None}


def _use(scenario: mccd.Scenario) -> None:
    check_document(scenario)
    checker = scenario.step_checker()
    # One step: every leader moves a tenth of the way to its goal.
    step_end = scenario.start + 0.1 * (scenario.goal - scenario.start)
    certificate = library_call(lambda: checker.certify_step(scenario.start, step_end))
    if certificate is not None:
        assert certificate.valid == (certificate.first_violation is None), "verdict and conditions disagree"
    result = library_call(lambda: mccd.plan(scenario, **PLAN_LIMITS))
    if result is not None:
        assert np.all(np.isfinite(np.asarray(result.cost))) or result.status != "solved", (
            "solved with a non-finite cost"
        )


def one_input(data: bytes) -> None:
    path = scratch_file("scenario.toml", data)
    with quiet():
        scenario = library_call(lambda: mccd.load_scenario(path))
        if scenario is not None:
            _use(scenario)  # type: ignore[arg-type]


if __name__ == "__main__":
    fuzz(one_input)
    sys.exit(0)
