"""Plan files (mccd-plan/1): round trip, strict validation with file and field, P44 cost."""

from __future__ import annotations

import json
import math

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
        stats={"expanded": 12, "generated": 340, "time_s": 0.5, "peak_memory_mb": 1.5},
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
    assert back.stats == plan.stats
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
        "waypoints",
        "stats",
    ]


def test_extra_keys_are_allowed(tmp_path):
    data = _valid_dict()
    data["stats"]["states_per_s"] = 1e6
    data["planner_settings"] = {"heuristic": "p42"}
    plan = mccd.read_plan(_write_json(tmp_path, data))
    assert plan.stats["states_per_s"] == 1e6 and plan.extra["planner_settings"] == {"heuristic": "p42"}


def test_minimal_plan_gets_defaults(tmp_path):
    plan = mccd.read_plan(_write_json(tmp_path, {"format": "mccd-plan/1", "waypoints": WAYPOINTS.tolist()}))
    assert plan.cost is None and plan.status == "solved" and plan.num_steps == 2 and plan.num_clusters == 2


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
        (lambda d: d["stats"].update(expanded=1.5), "stats.expanded", "valid integer"),
    ],
    ids=["format", "no waypoints", "empty", "3 coords", "ragged", "string", "negative cost", "moves", "stats"],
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
