"""Ctrl-C stops a long planner run, with or without a progress callback: the planners run with the GIL
released and check for pending signals about every 0.25 s.

No timing is asserted (interrupt latency is measured by benchmarks/bench_limits.py): every run here has
a budget far longer than the test's guard, so it ends within the guard only if the interrupt stops it.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

import mccd
from scenario_helpers import SCENARIOS

# Sends SIGINT to itself 0.5 s into a planner run that would otherwise go on for days.
_INTERRUPTED_RUN = """
import os, signal, sys, threading
import mccd
signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's `&` starts pytest ignoring SIGINT
scenario = mccd.load_scenario(sys.argv[1])
progress = (lambda stats: None) if sys.argv[3] == "callback" else None
moves = int(sys.argv[4]) if sys.argv[4] != "-" else None
threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
try:
    result = mccd.plan(scenario, planner=sys.argv[2], moves=moves, time_limit=1e6, max_memory_mb=1e6,
                       progress=progress)
    print("finished", result.status)
except KeyboardInterrupt:
    print("interrupted")
"""

# (planner, scenario, moves): the 4-move A* needs minutes on the uneven eight clusters; OMPL never
# solves the walled goal.
RUNS = [("astar", "eight_sparse_clusters_uneven", "4")]
if mccd.HAVE_OMPL:
    RUNS += [("ompl-rrtstar", "infeasible_walled_goal", "-"), ("ompl-prmstar", "infeasible_walled_goal", "-")]

#: Far beyond 0.5 s plus one progress period, far below any run's own end.
GUARD_S = 30.0


@pytest.mark.parametrize("with_callback", ["callback", "none"])
@pytest.mark.parametrize("planner, scenario, moves", RUNS)
def test_ctrl_c_stops_a_planner_run(planner, scenario, moves, with_callback):
    done = subprocess.run(
        [sys.executable, "-c", _INTERRUPTED_RUN, str(SCENARIOS / f"{scenario}.toml"), planner, with_callback, moves],
        capture_output=True,
        text=True,
        timeout=GUARD_S,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["interrupted"], done.stdout
