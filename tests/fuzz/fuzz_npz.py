"""Fuzz target: bytes -> .npz file -> mccd.load_npz (the reader of ``mccd simulate`` output, which
``mccd run``'s directory loader uses too); a file that loads is then audited.

Seeds: a short simulation of paper_case1 made by tests/fuzz/run.py.
"""

from __future__ import annotations

import sys

from harness import SCENARIOS, fuzz, library_call, quiet, scratch_file

import mccd

SCENARIO = mccd.load_scenario(SCENARIOS / "paper_case1.toml")


def one_input(data: bytes) -> None:
    path = scratch_file("sim.npz", data)
    with quiet():
        sim = library_call(lambda: mccd.load_npz(path))
        if sim is not None:
            library_call(lambda: mccd.audit(sim, SCENARIO))  # type: ignore[arg-type]


if __name__ == "__main__":
    fuzz(one_input)
    sys.exit(0)
