"""Proven lower bounds on any certified plan's cost (issue 13, docs/planning.md#lower-bounds)."""

from __future__ import annotations

import math

import pytest

import mccd
from scenario_helpers import SCENARIOS


@pytest.mark.parametrize("name", ["paper_case1", "paper_case2", "narrow_channel", "three_clusters_crossing"])
def test_the_bounds_never_exceed_the_optimal_grid_plan(name):
    scenario = mccd.load_scenario(SCENARIOS / f"{name}.toml")
    bounds = mccd.plan_lower_bounds(scenario.step_checker(), scenario.start, scenario.goal)
    result = mccd.plan(scenario, time_limit=60)
    assert result.status == mccd.PlanStatus.SOLVED
    assert bounds.straight_line <= bounds.obstacle_aware <= result.objective
    assert bounds.best == bounds.obstacle_aware
    assert len(bounds.leader_distance) == 3 * len(scenario.clusters)


def test_an_nfz_in_the_way_raises_the_bound_above_the_straight_line():
    scenario = mccd.load_scenario(SCENARIOS / "narrow_channel.toml")
    bounds = mccd.plan_lower_bounds(scenario.step_checker(), scenario.start, scenario.goal)
    assert bounds.obstacle_aware > bounds.straight_line + 0.5


def test_a_walled_goal_has_an_infinite_bound():
    scenario = mccd.load_scenario(SCENARIOS / "infeasible_walled_goal.toml")
    bounds = mccd.plan_lower_bounds(scenario.step_checker(), scenario.start, scenario.goal)
    assert math.isinf(bounds.obstacle_aware) and math.isfinite(bounds.straight_line)


def test_sum_bound_is_the_sum_of_leader_distances():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case2.toml")
    bounds = mccd.plan_lower_bounds(scenario.step_checker(), scenario.start, scenario.goal, "sum")
    assert bounds.obstacle_aware == pytest.approx(sum(bounds.leader_distance), rel=1e-11)
    assert bounds.obstacle_aware <= mccd.plan(scenario, cost="sum").objective
