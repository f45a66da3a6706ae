"""OMPL planners end at their budget and on Ctrl-C whatever their sampler does (issue 12).

AIT* on eight_sparse_clusters used to run for minutes past a 2 s budget, deaf to SIGINT: OMPL 1.5's
informed sampler rejected samples without a bound and without checking the termination condition.
Each run is a fresh process under a guard far above the budget; the status is asserted, not the
timing (overshoot is measured by benchmarks/bench_limits.py).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import mccd
from scenario_helpers import SCENARIOS

pytestmark = pytest.mark.skipif(not mccd.HAVE_OMPL, reason="built without OMPL")

#: Far above budget + 10 % + 0.5 s and a process start; far below the old hang (minutes).
GUARD_S = 40.0

_BUDGET_RUN = """
import sys
import mccd
scenario = mccd.load_scenario(sys.argv[1])
result = mccd.plan(scenario, planner=sys.argv[2], time_limit=float(sys.argv[3]), seed=int(sys.argv[4]))
print(result.status)
"""

# SIGINT after the planner has found its first plans and samples the informed set (where it hung).
_INTERRUPTED_RUN = """
import os, signal, sys, threading
import mccd
signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's `&` starts pytest ignoring SIGINT
scenario = mccd.load_scenario(sys.argv[1])
threading.Timer(float(sys.argv[3]), os.kill, (os.getpid(), signal.SIGINT)).start()
try:
    result = mccd.plan(scenario, planner=sys.argv[2], time_limit=1e6, max_memory_mb=1e6, seed=1)
    print("finished", result.status)
except KeyboardInterrupt:
    print("interrupted")
"""


def _run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", script, *args], capture_output=True, text=True, timeout=GUARD_S, check=False
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_aitstar_on_eight_sparse_clusters_ends_at_its_budget(seed):
    done = _run(_BUDGET_RUN, str(SCENARIOS / "eight_sparse_clusters.toml"), "ompl-aitstar", "1.5", str(seed))
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() in (["solved"], ["time_limit"]), done.stdout


@pytest.mark.parametrize("planner", ["ompl-bitstar", "ompl-informed-rrtstar"])
def test_other_informed_planners_end_at_their_budget(planner):
    done = _run(_BUDGET_RUN, str(SCENARIOS / "eight_sparse_clusters.toml"), planner, "1.5", "1")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() in (["solved"], ["time_limit"]), done.stdout


@pytest.mark.parametrize("delay_s", ["0.5", "3"])
def test_ctrl_c_stops_aitstar_while_it_samples_the_informed_set(delay_s):
    done = _run(_INTERRUPTED_RUN, str(SCENARIOS / "eight_sparse_clusters.toml"), "ompl-aitstar", delay_s)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["interrupted"], done.stdout


def test_bench_with_a_tiny_budget_does_not_hang(tmp_path):
    out = tmp_path / "bench"
    done = subprocess.run(
        [sys.executable, "-m", "mccd", "bench", str(SCENARIOS / "eight_sparse_clusters.toml"),
         "--planners", "ompl-aitstar,ompl-bitstar,ompl-informed-rrtstar", "--budgets", "0.5", "--seeds", "2",
         "--out", str(out), "--no-progress"],
        capture_output=True, text=True, timeout=GUARD_S * 2, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    files = sorted(p.name for p in out.iterdir())
    assert files, "bench wrote nothing"
    json_files = [p for p in out.iterdir() if p.suffix == ".json"]
    for p in json_files:
        json.loads(p.read_text())  # complete documents, not a run cut short
