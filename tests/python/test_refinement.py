"""Certified convex refinement (mccd.refinement, docs/planning.md#refinement).

Oracles: the C++ certifier (verify_plan) for every refined plan; the proven lower bound; numpy's
SVD and shapely's distances, densely sampled, for the convexity claim the refinement rests on.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import mccd
from mccd import refinement
from mccd.cli import main
from mccd.plan_io import plan_from_dict, plan_to_dict, read_plan
from mccd.planning import plan, plan_result_to_plan
from mccd.refinement import RefineSettings, refine, refine_plan
from mccd.scenario import load_scenario
from mccd.verify import verify_plan

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _astar_plan(name: str) -> tuple[mccd.Scenario, mccd.Plan]:
    scenario = load_scenario(SCENARIOS / f"{name}.toml")
    result = plan(scenario, time_limit=30)
    assert result.solved
    return scenario, plan_result_to_plan(scenario, result)


@pytest.fixture(scope="module")
def case1() -> tuple[mccd.Scenario, mccd.Plan]:
    return _astar_plan("paper_case1")


@pytest.mark.parametrize("name", ["paper_case1", "paper_case2", "narrow_channel"])
def test_refined_plans_are_certified_shorter_and_within_one_percent_of_the_bound(name: str) -> None:
    scenario, grid_plan = _astar_plan(name)
    refined, result = refine_plan(scenario, grid_plan, seeds=refinement.default_seeds(scenario))
    verification = verify_plan(scenario, refined)
    assert verification.valid, verification.first_violation
    assert refined.cost == pytest.approx(mccd.plan_cost(refined.waypoints), rel=1e-12)
    assert refined.cost < grid_plan.cost
    assert refined.lower_bound is not None and refined.lower_bound <= refined.cost
    assert refined.gap is not None and 0 <= refined.gap < 0.01  # the target; measured 0.80 % at worst
    assert refined.refined and refined.refinement is not None
    assert refined.refinement["input_cost"] == pytest.approx(grid_plan.cost)
    assert refined.refinement["iterations"] >= 1
    assert result.history == sorted(result.history, reverse=True)  # accepted iterates only shorten


def test_the_straight_line_through_an_nfz_still_refines_from_the_grid_plan(case1) -> None:
    scenario, grid_plan = case1
    checker = scenario.step_checker()
    assert not checker.is_valid_step(scenario.start, scenario.goal)  # the straight line is not a plan here
    result = refine(scenario, grid_plan.waypoints)
    assert np.all(checker.valid_steps(result.waypoints))
    assert result.cost < 0.9 * grid_plan.cost
    np.testing.assert_array_equal(result.waypoints[0], scenario.start)
    np.testing.assert_array_equal(result.waypoints[-1], scenario.goal)


class _OnlyTheseSteps:
    """A checker that certifies exactly the given steps: every refined step fails, so the
    refinement must fall back to the input plan."""

    def __init__(self, waypoints: np.ndarray) -> None:
        self.steps = {(a.tobytes(), b.tobytes()) for a, b in itertools.pairwise(waypoints)}

    def is_valid_step(self, frm: np.ndarray, to: np.ndarray) -> bool:
        a, b = np.asarray(frm, dtype=float), np.asarray(to, dtype=float)
        return (a.tobytes(), b.tobytes()) in self.steps or (b.tobytes(), a.tobytes()) in self.steps

    def valid_steps(self, waypoints: np.ndarray) -> np.ndarray:
        w = np.asarray(waypoints, dtype=float)
        return np.array([self.is_valid_step(w[k], w[k + 1]) for k in range(len(w) - 1)], dtype=bool)


def test_steps_that_do_not_certify_fall_back_to_the_input(case1) -> None:
    scenario, grid_plan = case1
    result = refine(
        scenario, grid_plan.waypoints, RefineSettings(min_segments=1), checker=_OnlyTheseSteps(grid_plan.waypoints)
    )  # type: ignore[arg-type]
    np.testing.assert_array_equal(result.waypoints, grid_plan.waypoints)
    assert result.cost == pytest.approx(grid_plan.cost)


def test_an_uncertified_input_is_refused(case1) -> None:
    scenario, grid_plan = case1
    bad = np.stack([scenario.start, scenario.goal])
    with pytest.raises(mccd.InvalidInputError, match="not certified"):
        refine(scenario, bad)
    with pytest.raises(mccd.InvalidInputError, match="shape"):
        refine(scenario, grid_plan.waypoints[:, :1])
    with pytest.raises(mccd.InvalidInputError, match="max_iterations"):
        RefineSettings(max_iterations=0)


def test_a_zero_length_plan_is_returned_as_is(case1) -> None:
    scenario, _ = case1
    line = np.stack([scenario.start, scenario.start])
    result = refine(scenario, line)
    assert result.cost == 0 and result.iterations == 0


def test_plan_files_carry_the_bound_the_gap_and_the_refinement(case1, tmp_path: Path) -> None:
    scenario, grid_plan = case1
    assert grid_plan.lower_bound == pytest.approx(mccd.lower_bound(scenario))
    assert grid_plan.gap == pytest.approx(grid_plan.cost / grid_plan.lower_bound - 1)
    assert not grid_plan.refined
    refined, _ = refine_plan(scenario, grid_plan)
    path = tmp_path / "plan.json"
    mccd.write_plan(path, refined)
    back = read_plan(path)
    assert back.refined and back.refinement == refined.refinement
    assert back.lower_bound == refined.lower_bound and back.gap == refined.gap
    data = plan_to_dict(refined)
    data["refinement"] = None
    with pytest.raises(mccd.PlanError, match="refinement record"):
        plan_from_dict(data)
    data = plan_to_dict(grid_plan)
    data["gap"] = -0.5
    with pytest.raises(mccd.PlanError, match="gap"):
        plan_from_dict(data)


def test_mccd_plan_prints_cost_bound_and_gap(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p.json"
    assert main(["plan", str(SCENARIOS / "paper_case2.toml"), "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "lower bound 190.27" in text and "gap 10.7 %" in text
    assert main(["plan", str(SCENARIOS / "paper_case2.toml"), "--out", str(out), "--refine", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "refined from astar" in text and "gap 0.00" in text
    assert json.loads(out.read_text())["refined"] is True


def test_a_refined_plan_flies_and_passes_the_audit_with_speed_timing(tmp_path: Path) -> None:
    outcome = mccd.run_pipeline(
        SCENARIOS / "paper_case2.toml",
        tmp_path / "run",
        timing_mode="speed",
        cruise_speed=0.5,  # the grid plan's average speed at 20 s per step; at 1 m/s the refined plan's long steps fail
        report=False,
        progress=False,
    )
    assert outcome.plan is not None and outcome.plan.refined
    assert outcome.verification is not None and outcome.verification.valid
    assert outcome.audit is not None and outcome.audit.passed, outcome.audit
    assert outcome.summary["plan"]["refined"] is True
    assert outcome.summary["plan"]["gap"] < 0.01
    assert outcome.summary["plan"]["search"]["cost"] > outcome.summary["plan"]["cost"]


# --- the convexity claim, against dense sampling ------------------------------------------------

BETAS = np.linspace(0.0, 1.0, 401)
coordinate = st.floats(-3.0, 3.0, allow_nan=False)
triangles = st.lists(st.tuples(coordinate, coordinate), min_size=3, max_size=3).map(np.array)


def _non_degenerate(t: np.ndarray) -> bool:
    e = t[1:] - t[0]
    return abs(e[0, 0] * e[1, 1] - e[0, 1] * e[1, 0]) > 0.5


@settings(max_examples=150, deadline=None)
@given(a=triangles.filter(_non_degenerate), b=triangles.filter(_non_degenerate), ref=triangles.filter(_non_degenerate))
def test_the_deformation_constraint_holds_for_every_beta(a: np.ndarray, b: np.ndarray, ref: np.ndarray) -> None:
    """sym(R^T Q) >= c I at both ends, one rotation R: then sigma_min(Q(beta)) >= c and det Q > 0 all along."""
    d0_inv = np.linalg.inv((ref[1:] - ref[0]).T)

    def jacobian(t: np.ndarray) -> np.ndarray:
        return (t[1:] - t[0]).T @ d0_inv

    rot = refinement._polar_rotation(0.5 * (jacobian(a) + jacobian(b)))
    c = min(np.linalg.eigvalsh(0.5 * (rot.T @ q + q.T @ rot)).min() for q in (jacobian(a), jacobian(b)))
    if c <= 0:
        return  # the ends are not in a convex set of this kind: nothing is claimed
    for beta in BETAS:
        q = jacobian((1 - beta) * a + beta * b)
        assert np.linalg.svd(q, compute_uv=False).min() >= c * (1 - 1e-9)
        assert np.linalg.det(q) > 0


points6 = st.lists(st.tuples(coordinate, coordinate), min_size=6, max_size=6).map(np.array)


@settings(max_examples=150, deadline=None)
@given(ends=points6, offset=st.tuples(st.floats(-8, 8), st.floats(-8, 8)), nfz=triangles.filter(_non_degenerate))
def test_the_separating_normal_bounds_every_instant(
    ends: np.ndarray, offset: tuple[float, float], nfz: np.ndarray
) -> None:
    """The normal chosen for a step (both ends' leaders vs a polygon) gives a separation that every
    instantaneous triangle keeps (shapely's distance), and equals the hulls' distance when disjoint."""
    nfz = nfz + np.array(offset)
    normal, sep = refinement._separation(ends, nfz)
    assert math.isclose(np.linalg.norm(normal), 1.0, rel_tol=1e-12)
    assert sep == pytest.approx((ends @ normal).min() - (nfz @ normal).max(), abs=1e-12)
    polygon = shapely.convex_hull(shapely.MultiPoint(nfz))
    hull_distance = shapely.convex_hull(shapely.MultiPoint(ends)).distance(polygon)
    if hull_distance > 1e-9:
        assert sep == pytest.approx(hull_distance, abs=1e-9)  # the best separation is the distance
    if sep > 0:
        for beta in BETAS[::8]:
            tri = (1 - beta) * ends[:3] + beta * ends[3:]
            assert shapely.convex_hull(shapely.MultiPoint(tri)).distance(polygon) >= sep - 1e-9


def test_settings_are_validated() -> None:
    with pytest.raises(mccd.InvalidInputError, match="trust_region"):
        RefineSettings(trust_region=-1.0)
    with pytest.raises(mccd.InvalidInputError, match="lambda_slack"):
        RefineSettings(lambda_slack=0.1)
