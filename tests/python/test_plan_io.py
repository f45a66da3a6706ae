"""Plan files (mccd-plan/1): round trip, strict validation with file and field, P44 cost."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import mccd

WAYPOINTS = (
    np.array(
        [
            [[[10, 10], [40, 30], [10, 50]], [[100, 10], [100, 40], [70, 30]]],
            [[[20, 20], [50, 40], [20, 60]], [[90, 10], [90, 40], [60, 30]]],
            [[[30, 20], [60, 40], [30, 60]], [[90, 20], [90, 50], [60, 40]]],
        ],
        dtype=float,
    )
    + 0.125
)  # binary fractions stay exact through JSON


def _plan(**kw) -> mccd.Plan:
    fields = dict(
        waypoints=WAYPOINTS,
        scenario="paper_case1",
        planner="astar",
        moves=8,
        status="solved",
        cost=mccd.plan_cost(WAYPOINTS),
        search=mccd.PlanSearch(
            cost=mccd.plan_cost(WAYPOINTS),
            objective=mccd.plan_cost(WAYPOINTS),
            lower_bound=mccd.plan_cost(WAYPOINTS),
            gap=0.0,
            steps=2,
            stats={"expanded": 12, "generated": 340, "time_s": 0.5, "peak_memory_mb": 1.5},
        ),
    )
    fields.update(kw)
    return mccd.Plan(**fields)


def _write_json(tmp_path, data, name="plan.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def _valid_dict() -> dict:
    return mccd.plan_to_dict(_plan())


def test_round_trip_is_exact_and_byte_identical(tmp_path):
    plan = _plan(extra={"note": "hand-made", "history": [1, 2]})
    first = tmp_path / "a.json"
    mccd.write_plan(first, plan)
    back = mccd.read_plan(first)
    np.testing.assert_array_equal(back.waypoints, plan.waypoints)
    assert back.waypoints.shape == (3, 2, 3, 2)
    assert (back.scenario, back.planner, back.moves, back.status) == ("paper_case1", "astar", 8, "solved")
    assert back.cost == plan.cost
    assert back.search is not None and plan.search is not None
    assert back.search.stats == plan.search.stats and back.search.steps == 2 and back.search.cost == plan.cost
    assert back.extra == {"note": "hand-made", "history": [1, 2]}
    second = tmp_path / "b.json"
    mccd.write_plan(second, back)
    assert first.read_bytes() == second.read_bytes()
    data = json.loads(first.read_text())
    assert data["format"] == "mccd-plan/1" and data["waypoints"][0][1][2] == [70.125, 30.125]
    assert list(data)[:12] == [
        "format",
        "scenario",
        "planner",
        "moves",
        "status",
        "cost",
        "lower_bound",
        "gap",
        "refined",
        "refinement",
        "search",
        "waypoints",
    ]
    assert list(data["search"]) == ["cost_kind", "cost", "objective", "lower_bound", "gap", "steps", "seed", "stats"]


def test_extra_keys_are_allowed(tmp_path):
    data = _valid_dict()
    data["search"]["stats"]["states_per_s"] = 1e6
    data["search"]["heuristic"] = "p42"
    data["planner_settings"] = {"heuristic": "p42"}
    plan = mccd.read_plan(_write_json(tmp_path, data))
    assert plan.search is not None and plan.search.stats["states_per_s"] == 1e6
    assert plan.search.extra == {"heuristic": "p42"} and plan.extra["planner_settings"] == {"heuristic": "p42"}
    assert mccd.plan_to_dict(plan)["search"]["heuristic"] == "p42"


def test_minimal_plan_gets_defaults(tmp_path):
    plan = mccd.read_plan(_write_json(tmp_path, {"format": "mccd-plan/1", "waypoints": WAYPOINTS.tolist()}))
    assert plan.cost is None and plan.status == "solved" and plan.num_steps == 2 and plan.num_clusters == 2
    assert plan.search is None and mccd.plan_to_dict(plan)["search"] is None


@pytest.mark.parametrize(
    "mutate,field,phrase",
    [
        (lambda d: d.update(format="mccd-plan/2"), "format", "Input should be 'mccd-plan/1'"),
        (lambda d: d.pop("waypoints"), "waypoints", "Field required"),
        (lambda d: d.update(waypoints=[]), "waypoints", "at least 1 item"),
        (lambda d: d["waypoints"][1][0][2].append(1.0), "waypoints[1][0][2]", "at most 2 items"),
        (lambda d: d["waypoints"][2].pop(), "waypoints", "disagree on the number of clusters"),
        (lambda d: d["waypoints"][0][0][0].__setitem__(0, "10"), "waypoints[0][0][0][0]", "valid number"),
        (lambda d: d.update(cost=-1.0), "cost", "greater than or equal to 0"),
        (lambda d: d.update(moves=6), "moves", "moves must be 8, 4 or null"),
        (lambda d: d["search"]["stats"].update(expanded=1.5), "search.stats.expanded", "valid integer"),
        (lambda d: d["search"].update(cost_kind="manhattan"), "search.cost_kind", "joint or sum"),
        (lambda d: d["search"].update(lower_bound=-1.0), "search.lower_bound", "greater than or equal to 0"),
        (lambda d: d.update(objective=1.0), "<root>", "objective: the older layout of 'search'"),
    ],
    ids=[
        "format",
        "no waypoints",
        "empty",
        "3 coords",
        "ragged",
        "string",
        "negative cost",
        "moves",
        "stats",
        "cost kind",
        "search bound",
        "both layouts",
    ],
)
def test_invalid_plans_name_file_and_field(tmp_path, mutate, field, phrase):
    data = _valid_dict()
    mutate(data)
    path = _write_json(tmp_path, data)
    with pytest.raises(mccd.PlanError) as info:
        mccd.read_plan(path)
    assert isinstance(info.value, mccd.InvalidInputError) and isinstance(info.value, ValueError)
    assert f"{path}: {field}: " in str(info.value) and phrase in str(info.value)


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_non_finite_json_numbers_are_rejected(tmp_path, literal):
    text = json.dumps(_valid_dict()).replace('"cost": ', f'"cost": {literal}, "was": ', 1)
    path = tmp_path / "plan.json"
    path.write_text(text)
    with pytest.raises(mccd.PlanError, match="finite"):
        mccd.read_plan(path)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(mccd.PlanError, match="cannot read the file"):
        mccd.read_plan(tmp_path / "missing.json")
    path = tmp_path / "broken.json"
    path.write_text('{"format": ')
    with pytest.raises(mccd.PlanError, match=r"broken\.json: invalid JSON"):
        mccd.read_plan(path)
    with pytest.raises(mccd.PlanError, match="<root>"):
        mccd.plan_from_dict([1, 2, 3], "list.json")


def test_plan_constructor_checks_shape_and_finiteness():
    with pytest.raises(mccd.PlanError, match="shape"):
        mccd.Plan(waypoints=np.zeros((2, 1, 3, 3)))
    with pytest.raises(mccd.PlanError, match="finite"):
        mccd.Plan(waypoints=np.full((2, 1, 3, 2), np.nan))
    plan = mccd.Plan(waypoints=np.zeros((2, 1, 3, 2)))
    with pytest.raises(ValueError):
        plan.waypoints[0, 0, 0, 0] = 1.0


def test_costs():
    # Step 1: cluster 1 moves (10, 10) per leader, cluster 2 (-10, 0); step 2: (10, 0) and (0, 10).
    step1 = math.sqrt(3 * 200 + 3 * 100)
    step2 = math.sqrt(3 * 100 + 3 * 100)
    assert mccd.plan_cost(WAYPOINTS) == pytest.approx(step1 + step2, rel=1e-15)
    assert mccd.plan_cost(WAYPOINTS, "joint") == pytest.approx(step1 + step2, rel=1e-15)
    assert mccd.plan_cost(WAYPOINTS, "sum") == pytest.approx(3 * math.sqrt(200) + 3 * 10 + 6 * 10, rel=1e-15)
    assert mccd.plan_cost(WAYPOINTS[:1]) == 0.0
    with pytest.raises(mccd.InvalidInputError, match="joint' or 'sum"):
        mccd.plan_cost(WAYPOINTS, "manhattan")


# ------------------------------------------------------------------ the layout before `search`

#: Plan files written by mccd at 466ee78 (paper case 2): the search's stats, objective, cost_kind
#: and seed at the top level, also in a refined plan, beside the refined plan's cost and bound.
OLD_PLANS = Path(__file__).parent / "data" / "plans_466ee78"
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_an_old_refined_plan_reads_with_its_search_record_apart(tmp_path):
    plan = mccd.read_plan(OLD_PLANS / "astar_refined.json")
    assert plan.refined and plan.num_steps == 2
    assert plan.cost == pytest.approx(190.2736, abs=1e-4) and plan.lower_bound == pytest.approx(190.2704, abs=1e-4)
    search = plan.search
    assert search is not None
    # The stale top-level objective and stats.lower_bound were the A*'s lattice values: now the search's.
    assert search.objective == search.lower_bound == search.cost == pytest.approx(210.7107, abs=1e-4)
    assert search.cost_kind == "joint" and search.gap == 0.0 and search.stats["expanded"] == 9
    assert search.steps is None  # the old layout did not record the search's steps of a refined plan
    assert "objective" not in plan.extra and "cost_kind" not in plan.extra
    # Written back in the new layout: the top level describes only the plan in the file.
    mccd.write_plan(tmp_path / "new.json", plan)
    data = json.loads((tmp_path / "new.json").read_text())
    assert not {"stats", "objective", "cost_kind", "seed"} & set(data)
    assert (
        data["search"]["objective"] == search.objective and data["search"]["stats"]["lower_bound"] == search.objective
    )
    again = mccd.read_plan(tmp_path / "new.json")
    assert again.search is not None and again.search.objective == search.objective
    np.testing.assert_array_equal(again.waypoints, plan.waypoints)


def test_old_grid_and_ompl_plans_read_and_still_verify():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case2.toml")
    grid = mccd.read_plan(OLD_PLANS / "astar_grid.json")
    assert not grid.refined and grid.search is not None
    assert grid.search.steps == grid.num_steps == 9 and grid.search.cost == grid.cost
    ompl = mccd.read_plan(OLD_PLANS / "ompl_rrtconnect.json")
    assert ompl.moves is None and ompl.search is not None
    assert ompl.search.seed == 1 and ompl.search.lower_bound is None and ompl.search.gap is None
    for plan in (grid, ompl, mccd.read_plan(OLD_PLANS / "astar_refined.json")):
        assert mccd.verify_plan(scenario, plan).valid
