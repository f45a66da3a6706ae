"""Run directories for the export tests (not collected by pytest): a planned run of ``tiny``, and
runs of hand-written plans with holds, written as ``mccd run`` writes them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

import mccd
from mccd.run_dir import PLAN_FILE, RUN_FORMAT, SCENARIO_FILE, SIM_FILE, SUMMARY_FILE, scenario_text
from scenario_helpers import GOAL_A, START_A, shifted, tiny_with_pillar

# Leader waypoints of one cluster (K = 6, 5 steps) with every kind of hold: all move (step 1), the
# whole cluster holds (step 2), only leader 3 moves (step 3, so leaders 1-2 hold two steps in a
# row), leader 3 holds while the others move (step 4), all move (step 5).
STAY_WAYPOINTS = [
    START_A,
    shifted(START_A, 10, 0),
    shifted(START_A, 10, 0),
    [[20.0, 10.0], [50.0, 10.0], [30.0, 40.0]],
    [[30.0, 10.0], [60.0, 10.0], [30.0, 40.0]],
    GOAL_A,
]
#: Unequal step durations, so that the exports' timing can be told from a constant one.
STAY_DURATIONS = [20.0, 10.0, 15.0, 20.0, 25.0]


def stay_scenario() -> dict[str, Any]:
    """``tiny`` with the mid-sweep no-fly zone and the `STAY_DURATIONS`."""
    data = tiny_with_pillar()
    data["timing"] = {"step_duration": STAY_DURATIONS}
    return data


def write_run(directory: Path, data: dict[str, Any], waypoints: Any, *, simulate: bool = True) -> Path:
    """A run directory of scenario ``data`` and the plan ``waypoints`` ((K, 3, 2) for one cluster or
    (K, m, 3, 2)), simulated unless ``simulate`` is False; ``mccd.load_run`` reads it back."""
    scenario = mccd.scenario_from_dict(data)
    w = np.asarray(waypoints, dtype=float)
    plan = mccd.Plan(w[:, None] if w.ndim == 3 else w, scenario=scenario.name)
    directory.mkdir(parents=True)
    (directory / SCENARIO_FILE).write_text(scenario_text(scenario), encoding="utf-8")
    mccd.write_plan(directory / PLAN_FILE, plan)
    if simulate:
        mccd.save_npz(directory / SIM_FILE, mccd.simulate(scenario, plan, progress=False))
    summary = {
        "format": RUN_FORMAT,
        "scenario": {"name": scenario.name, "hash": mccd.scenario_hash(scenario)},
        "status": "ok",
        "timing": timing_record(scenario, plan),
    }
    (directory / SUMMARY_FILE).write_text(json.dumps(summary), encoding="utf-8")
    return directory


def timing_record(scenario: mccd.Scenario, plan: mccd.Plan) -> dict[str, Any]:
    """``summary.json``'s ``timing`` of the scenario's own timing, as ``mccd run`` writes it."""
    return mccd.step_timing(scenario, plan).to_dict()


def planned_run(directory: Path, data: dict[str, Any]) -> Path:
    """``mccd run`` of scenario ``data`` into ``directory``."""
    outcome = mccd.run_pipeline(mccd.scenario_from_dict(data), directory, progress=False)
    assert outcome.status == mccd.RunStatus.OK
    return directory


def back_and_forth(steps: int, *, holds: int = 0) -> list[list[list[float]]]:
    """Leader waypoints of ``tiny``'s cluster: ``steps`` moves between the start and 10 m east, then
    ``holds`` steps in place."""
    places = [START_A, shifted(START_A, 10, 0)]
    waypoints = [places[k % 2] for k in range(steps + 1)]
    return waypoints + [waypoints[-1]] * holds
