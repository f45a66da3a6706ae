"""The A*'s incumbents (plans of cheap searches that bound the search and answer when a limit ends
it) and bounded suboptimality (weighted A*): docs/planning.md#incumbents, #bounded-suboptimality."""

from __future__ import annotations

import json
import math

import pytest

import mccd
from mccd.cli import main
from scenario_helpers import SCENARIOS

#: The 8-move optimum of paper case 1 (P44, benchmarks/reports/planners_2026-12-13.md).
PAPER1_OPTIMUM = 195.4654
#: The small scenario a new user tries first: two clusters crossing diagonally around one box.
DIAGONAL = "two_clusters_diagonal_box"


@pytest.fixture(scope="module")
def paper1() -> mccd.Scenario:
    return mccd.load_scenario(SCENARIOS / "paper_case1.toml")


def _certified(scenario: mccd.Scenario, result: mccd.PlanResult) -> bool:
    return bool(mccd.verify_plan(scenario, mccd.plan_result_to_plan(scenario, result)).valid)


def test_a_short_search_is_unchanged(paper1):
    # Paper case 1 ends before the first probe: no incumbent search runs, the result is the same.
    with_incumbents = mccd.plan(paper1, moves=8)
    without = mccd.plan(paper1, moves=8, incumbents=False)
    assert with_incumbents.solved and without.solved
    assert with_incumbents.cost == pytest.approx(PAPER1_OPTIMUM, abs=1e-4)
    assert with_incumbents.waypoints.tolist() == without.waypoints.tolist()
    assert with_incumbents.stats.generated < mccd.PlannerSettings().incumbent_probe
    # Solved optimally: the proven bound is the optimum itself.
    assert with_incumbents.stats.lower_bound == pytest.approx(with_incumbents.objective, rel=1e-12)
    # The per-cluster diagnosis searches are counted apart from the joint search.
    assert with_incumbents.stats.side_expanded == without.stats.side_expanded > 0


@pytest.fixture(scope="module")
def diagonal() -> mccd.Scenario:
    return mccd.load_scenario(SCENARIOS / f"{DIAGONAL}.toml")


#: Expansions that take the 8-move search of the diagonal scenario past its first probe (about
#: 4,600 expansions) but nowhere near its end (it has not ended after 29,000).
DIAGONAL_EXPANSIONS = 6000


def test_an_expansion_limit_returns_the_incumbent_with_its_bound(diagonal):
    r = mccd.plan(diagonal, max_expansions=DIAGONAL_EXPANSIONS)
    assert r.status == "expansion_limit" and not r.solved and r.has_plan
    assert r.stats.expanded == DIAGONAL_EXPANSIONS
    assert 0 < r.stats.lower_bound <= r.objective
    assert r.stats.side_expanded > 0 and r.stats.side_time_s > 0
    assert len(r.cost_trace) >= 1 and r.stats.first_solution_s <= r.stats.time_s
    assert _certified(diagonal, r)
    plan = mccd.plan_result_to_plan(diagonal, r)
    assert plan.status == "expansion_limit" and plan.gap is not None and plan.gap >= 0
    # Without incumbents the same limit leaves nothing; the bound it proves is no better.
    bare = mccd.plan(diagonal, max_expansions=DIAGONAL_EXPANSIONS, incumbents=False)
    assert not bare.has_plan and 0 < bare.stats.lower_bound <= r.cost


def test_the_new_users_scenario_gets_a_plan_within_its_budget(diagonal):
    # The 8-move P44 search alone ran 600 s to 3.1 GB without a plan (issue 14); the 4-move
    # plan takes 0.15 s. With incumbents a short budget ends with a certified plan and its bound.
    r = mccd.plan(diagonal, time_limit=5.0)
    assert r.has_plan and r.status in ("solved", "time_limit")
    assert r.stats.lower_bound <= r.objective
    assert _certified(diagonal, r)


def test_the_incumbents_are_optimal_whatever_the_joint_weight(diagonal):
    # The incumbent searches once inherited W: at W = 1.5 the weighted 4-move search offered a plan
    # of 711.69 where the 4-move optimum is 391.92. They run at W = 1 now, and that plan is within
    # W of the weighted search's proven bound, so the search ends there, solved.
    four = mccd.plan(diagonal, moves=4, incumbents=False)
    r = mccd.plan(diagonal, moves=8, suboptimality=1.5, max_expansions=DIAGONAL_EXPANSIONS)
    assert four.solved and r.solved
    assert r.objective <= four.objective * (1 + 1e-12)
    assert r.stats.lower_bound <= r.objective <= 1.5 * r.stats.lower_bound
    assert _certified(diagonal, r)


@pytest.mark.parametrize("weight", [1.2, 2.0])
def test_suboptimality_bounds_the_cost_and_the_bound_holds(paper1, weight):
    optimal = mccd.plan(paper1, moves=8, incumbents=False)
    r = mccd.plan(paper1, moves=8, suboptimality=weight, incumbents=False)
    assert r.solved
    assert optimal.cost * (1 - 1e-12) <= r.cost <= weight * optimal.cost * (1 + 1e-12)
    assert r.stats.lower_bound <= optimal.cost * (1 + 1e-12)
    assert r.stats.expanded < optimal.stats.expanded
    assert _certified(paper1, r)


@pytest.mark.parametrize("bad", [0.99, math.inf, math.nan])
def test_a_bad_suboptimality_is_refused_naming_the_field(paper1, bad):
    with pytest.raises(mccd.InvalidInputError, match="suboptimality") as info:
        mccd.plan(paper1, suboptimality=bad)
    assert info.value.field == "suboptimality"


def test_the_scenario_field_is_validated():
    data = mccd.scenario.read_scenario_data(SCENARIOS / "paper_case2.toml")
    data["planner"]["suboptimality"] = 0.5
    with pytest.raises(mccd.InvalidInputError, match=r"planner\.suboptimality"):
        mccd.scenario_from_dict(data)
    data["planner"]["suboptimality"] = 1.5
    assert mccd.scenario_from_dict(data).spec.planner.suboptimality == 1.5


def test_cli_writes_the_incumbent_at_a_limit_and_exits_0(capsys, tmp_path):
    out = tmp_path / "plan.json"
    scenario = str(SCENARIOS / f"{DIAGONAL}.toml")
    limit = str(DIAGONAL_EXPANSIONS)
    code = main(["plan", scenario, "--out", str(out), "--max-expansions", limit, "--json"])
    document = json.loads(capsys.readouterr().out)
    assert code == 0 and out.exists()
    assert document["plan"]["status"] == "expansion_limit" and document["plan"]["file"] == str(out)
    search = document["plan"]["search"]
    assert search["lower_bound"] == search["stats"]["lower_bound"] <= search["objective"]
    assert search["objective"] == pytest.approx(document["plan"]["cost"], rel=1e-12)
    assert mccd.read_plan(out).status == "expansion_limit"
    out.unlink()
    assert main(["plan", scenario, "--out", str(out), "--max-expansions", limit]) == 0
    assert "expansion_limit: the best plan found, within" in capsys.readouterr().out
    # --no-incumbents: the same limit leaves no plan (exit 4, nothing written).
    out.unlink()
    assert main(["plan", scenario, "--out", str(out), "--max-expansions", limit, "--no-incumbents"]) == 4
    assert not out.exists()
    capsys.readouterr()
    assert main(["plan", scenario, "--out", str(out), "--suboptimality", "0.5"]) == 2
    assert "--suboptimality" in capsys.readouterr().err


def test_sixteen_clusters_are_planned_within_the_scenarios_bound():
    # Issue 14's scale case: 16 clusters (R^96) at the file's suboptimality 1.1, well inside 60 s
    # (about a second here: the sum-cost incumbent is within W of the root's bound).
    scenario = mccd.load_scenario(SCENARIOS / "sixteen_sparse_clusters.toml")
    assert scenario.spec.planner.suboptimality == 1.1
    r = mccd.plan(scenario, time_limit=60.0)
    assert r.status == "solved" and r.has_plan
    assert 0 < r.stats.lower_bound <= r.objective <= 1.1 * r.stats.lower_bound
    assert _certified(scenario, r)


def test_the_probe_count_is_an_argument(diagonal):
    # Probing at once: the incumbents exist before the first expansion, and 50 expansions end with
    # a plan; at the default probe (200,000 generated nodes) the same 50 expansions end with none.
    early = mccd.plan(diagonal, max_expansions=50, incumbent_probe=0)
    assert early.status == "expansion_limit" and early.has_plan and _certified(diagonal, early)
    assert 0 < early.stats.lower_bound <= early.objective
    late = mccd.plan(diagonal, max_expansions=50)
    assert late.status == "expansion_limit" and not late.has_plan
    for bad in (-1, 1.5, True):
        with pytest.raises(mccd.InvalidInputError, match="incumbent_probe"):
            mccd.plan(diagonal, incumbent_probe=bad)


def test_run_takes_no_incumbents(tmp_path):
    # The 8-move search alone finds nothing in 0.3 s: a limit without a plan (exit 4), nothing flown.
    scenario = str(SCENARIOS / f"{DIAGONAL}.toml")
    out = tmp_path / "run"
    assert main(["run", scenario, "--out", str(out), "--time-limit", "0.3", "--no-incumbents", "--no-report"]) == 4
    assert not (out / "sim.npz").exists()


def test_anytime_restarts_reach_the_optimum_and_prove_it(paper1):
    # W = 2 alone stops at its first plan; --anytime restarts with W halved towards 1 until the
    # optimum is proven (docs/planning.md#anytime).
    optimal = mccd.plan(paper1, moves=8, incumbents=False)
    weighted = mccd.plan(paper1, moves=8, suboptimality=2.0, incumbents=False)
    r = mccd.plan(paper1, moves=8, suboptimality=2.0, anytime=True, incumbents=False)
    assert r.status == "solved" and r.has_plan
    assert r.objective == pytest.approx(optimal.objective, rel=1e-12)
    assert r.stats.lower_bound == pytest.approx(r.objective, rel=1e-12)
    assert r.stats.expanded > weighted.stats.expanded
    costs = [c for _t, c in r.cost_trace]
    assert costs == sorted(costs, reverse=True) and costs[-1] == pytest.approx(r.cost)
    assert _certified(paper1, r)
    # Cut short by the expansion limit: still the weighted plan's bound, a proven lower bound.
    cut = mccd.plan(
        paper1, moves=8, suboptimality=2.0, anytime=True, incumbents=False, max_expansions=weighted.stats.expanded + 1
    )
    assert cut.status == "solved"
    assert cut.objective <= 2.0 * optimal.objective * (1 + 1e-12)
    assert cut.stats.lower_bound <= optimal.objective * (1 + 1e-12)
    with pytest.raises(mccd.InvalidInputError, match="anytime") as info:
        mccd.plan(paper1, anytime="yes")
    assert info.value.field == "anytime"


def test_anytime_from_the_scenario_and_the_command_line(capsys, tmp_path):
    data = mccd.scenario.read_scenario_data(SCENARIOS / "paper_case2.toml")
    data["planner"]["anytime"] = "sometimes"
    with pytest.raises(mccd.InvalidInputError, match=r"planner\.anytime"):
        mccd.scenario_from_dict(data)
    data["planner"]["anytime"] = True
    assert mccd.scenario_from_dict(data).spec.planner.anytime is True
    out = tmp_path / "plan.json"
    scenario = str(SCENARIOS / "paper_case1.toml")
    args = ["plan", scenario, "--out", str(out), "--suboptimality", "2", "--no-incumbents", "--json"]
    assert main([*args, "--anytime"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["plan"]["cost"] == pytest.approx(PAPER1_OPTIMUM, abs=1e-4)
    search = document["plan"]["search"]
    assert search["lower_bound"] == pytest.approx(search["objective"], rel=1e-12)
    out.unlink()
    assert main([*args, "--no-anytime"]) == 0
    assert json.loads(capsys.readouterr().out)["plan"]["search"]["lower_bound"] < PAPER1_OPTIMUM * (1 - 1e-6)
