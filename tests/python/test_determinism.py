"""Plans and simulations are byte-identical across runs in fresh processes (timings aside).

Each run is a new ``python -m mccd`` process, so nothing cached in one process (hash seeds, memo
tables, OMPL's RNG state) can make two runs agree by accident. What may differ is listed once,
here: the planner's wall-clock stats and the simulation's wall time.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mccd

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SCENARIO = SCENARIOS / "paper_case1.toml"

#: Plan stats measured by the clock, not counted: the only fields allowed to differ between runs.
#: OMPL's peak_memory_mb is the process's RSS sampled on a clock period (RunMonitor::housekeeping):
#: a loaded machine samples a 1 ms run at another moment.
PLAN_TIMINGS = ("time_s", "first_solution_s", "peak_memory_mb", "side_time_s")
#: Simulation metadata measured by the clock.
SIM_TIMINGS = ("wall_time_s",)


def _mccd(*words: str) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "mccd", *words], capture_output=True, text=True, timeout=300, check=False
    )
    assert result.returncode == 0, result.stderr


def _plan_without_timings(path: Path) -> dict[str, Any]:
    data = json.loads(path.read_text())
    for name in PLAN_TIMINGS:
        assert name in data["search"]["stats"], f"stats has no {name}: the list of timings is out of date"
        data["search"]["stats"].pop(name)
    # The time column of the cost trace is the clock too; its costs must agree.
    if "cost_trace" in data:
        data["cost_trace"] = [row[1:] for row in data["cost_trace"]]
    return data


def _plan_twice(tmp_path: Path, *options: str) -> tuple[Path, Path]:
    paths = (tmp_path / "a.json", tmp_path / "b.json")
    for path in paths:
        _mccd("plan", str(SCENARIO), "--out", str(path), *options)
    return paths


PLANNERS = [pytest.param(("--planner", "astar"), id="astar")]
if mccd.HAVE_OMPL:
    # RRT-Connect stops at its first solution, so a seeded run does not depend on the clock.
    PLANNERS.append(pytest.param(("--planner", "ompl-rrtconnect", "--seed", "7", "--time-limit", "20"), id="ompl"))


@pytest.mark.parametrize("options", PLANNERS)
def test_plans_are_identical_across_processes(tmp_path: Path, options: tuple[str, ...]) -> None:
    first, second = _plan_twice(tmp_path, *options)
    assert _plan_without_timings(first) == _plan_without_timings(second)
    # The timings are the only difference: with them put back the files are the same bytes.
    a, b = json.loads(first.read_text()), json.loads(second.read_text())
    for name in PLAN_TIMINGS:
        b["search"]["stats"][name] = a["search"]["stats"][name]
    if "cost_trace" in a:
        b["cost_trace"] = [[ra[0], *rb[1:]] for ra, rb in zip(a["cost_trace"], b["cost_trace"], strict=True)]
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_simulations_are_identical_across_processes(tmp_path: Path) -> None:
    plan = tmp_path / "plan.json"
    _mccd("plan", str(SCENARIO), "--out", str(plan))
    sims = [tmp_path / "a.npz", tmp_path / "b.npz"]
    for sim in sims:
        _mccd("simulate", str(SCENARIO), "--plan", str(plan), "--out", str(sim))
    with np.load(sims[0]) as a, np.load(sims[1]) as b:
        assert sorted(a.files) == sorted(b.files)
        for key in a.files:
            if key == "metadata":
                meta_a, meta_b = json.loads(str(a[key])), json.loads(str(b[key]))
                for name in SIM_TIMINGS:
                    assert name in meta_a, f"metadata has no {name}: the list of timings is out of date"
                    meta_a.pop(name), meta_b.pop(name)
                assert meta_a == meta_b
            else:
                assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
                assert a[key].tobytes() == b[key].tobytes(), f"array {key} differs between runs"
