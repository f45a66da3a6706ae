"""The OMPL planner: same checker, same cost, same result type as the grid A*."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import mccd
from mccd import _core
from mccd.cli import main
from mccd.plan_io import read_plan
from scenario_helpers import SANITIZED, SCENARIOS, shifted, tiny, write

needs_ompl = pytest.mark.skipif(not mccd.HAVE_OMPL, reason="this build has no OMPL")
OMPL_PLANNERS = [p for p in mccd.available_planners() if p.startswith("ompl-")]


def two_clusters_straight(tmp_path):
    """Two clusters far apart, each translating +40 m in x: the straight joint segment is valid."""
    data = tiny()
    second = dict(data["cluster"][0])
    second["name"] = "b"
    second["leaders"] = {
        "start": shifted(second["leaders"]["start"], 0, 50),
        "goal": shifted(second["leaders"]["goal"], 0, 50),
    }
    second["followers"] = {"positions": [[18.0, 68.0]], "in_neighbours": [[1, 2, 3]]}
    data["cluster"].append(second)
    return mccd.load_scenario(write(tmp_path, data))


def straight_length(scenario) -> float:
    return float(np.linalg.norm(scenario.goal - scenario.start))


def test_ompl_planner_names_match_the_build():
    assert mccd.available_planners()[0] == "astar"
    assert bool(OMPL_PLANNERS) == mccd.HAVE_OMPL
    if mccd.HAVE_OMPL:
        assert OMPL_PLANNERS == ["ompl-" + n for n in _core.OmplPlanner]
        for required in ("rrtstar", "informed-rrtstar", "prmstar", "bitstar", "rrtconnect"):
            assert "ompl-" + required in OMPL_PLANNERS


@needs_ompl
@pytest.mark.parametrize("sampler", ["uniform", "deformation"])
@pytest.mark.parametrize("planner", OMPL_PLANNERS)
def test_every_planner_finds_the_straight_segment_within_1_percent(tmp_path, planner, sampler):
    scenario = two_clusters_straight(tmp_path)
    direct = scenario.step_checker().certify_step(scenario.start, scenario.goal)
    assert direct.valid
    result = mccd.plan(scenario, planner=planner, time_limit=10.0, seed=11, optimality_tolerance=0.005, sampler=sampler)
    assert result.status == "solved"
    optimum = straight_length(scenario)
    # RRT* with the deformation sampler converges more slowly in open space (3.9 % above after
    # 10 s with this seed, against the straight segment at once with uniform samples): its samples
    # rarely lie near the rigid translation. Every other planner reaches 1 % with either sampler.
    slack = 0.05 if (planner, sampler) == ("ompl-rrtstar", "deformation") else 0.01
    assert optimum * (1 - 1e-12) <= result.cost <= (1 + slack) * optimum
    np.testing.assert_array_equal(result.waypoints[0], scenario.start)
    np.testing.assert_array_equal(result.waypoints[-1], scenario.goal)
    verification = mccd.verify_plan(scenario, mccd.plan_result_to_plan(scenario, result, planner=planner))
    assert verification.valid, verification.violations


@needs_ompl
@pytest.mark.parametrize("planner", ["ompl-rrtconnect", "ompl-bitstar", "ompl-prmstar"])
def test_ompl_plans_on_the_paper_case_are_certified(planner):
    scenario = mccd.load_scenario(SCENARIOS / "paper_case1.toml")
    result = mccd.plan(scenario, planner=planner, time_limit=1.0, seed=5)
    assert result.status == "solved"
    plan = mccd.plan_result_to_plan(scenario, result, planner=planner, seed=5)
    assert plan.moves is None and plan.search is not None and plan.search.seed == 5
    verification = mccd.verify_plan(scenario, plan)
    assert verification.valid, verification.violations
    assert verification.cost == pytest.approx(result.cost, rel=1e-12)
    # The anytime curve: time-ordered, strictly improving, ending at the returned plan.
    trace = result.cost_trace
    assert trace.shape[1] == 2 and len(trace) >= 1
    assert np.all(np.diff(trace[:, 0]) >= 0) and np.all(np.diff(trace[:, 1]) < 0)
    assert trace[-1, 1] == result.cost
    assert result.stats.first_solution_s == trace[0, 0] <= result.stats.time_s
    if planner == "ompl-rrtconnect":
        assert result.unsimplified_cost >= result.cost
    else:
        assert np.isnan(result.unsimplified_cost)


@needs_ompl
@pytest.mark.parametrize("planner", OMPL_PLANNERS)
def test_an_infeasible_scenario_ends_at_the_budget_with_a_status(planner):
    scenario = mccd.load_scenario(SCENARIOS / "infeasible_walled_goal.toml")
    result = mccd.plan(scenario, planner=planner, time_limit=0.5)
    assert result.status == "time_limit"
    assert result.stats.time_s >= 0.5  # it used its budget (how closely: benchmarks/bench_limits.py)
    assert result.cost_trace.shape == (0, 2)
    assert np.isnan(result.stats.first_solution_s)


def test_astar_results_carry_a_one_point_trace():
    scenario = mccd.load_scenario(SCENARIOS / "paper_case2.toml")
    result = mccd.plan(scenario)
    assert result.cost_trace.tolist() == [[result.stats.time_s, result.cost]]
    assert result.stats.first_solution_s == result.stats.time_s
    assert np.isnan(result.unsimplified_cost)


@needs_ompl
def test_same_seed_same_plan_in_fresh_processes():
    script = (
        "import json, mccd\n"
        "s = mccd.load_scenario('scenarios/paper_case1.toml')\n"
        "r = mccd.plan(s, planner='ompl-rrtconnect', time_limit=5.0, seed={seed}, simplify=False)\n"
        "print(json.dumps(r.waypoints.tolist()))\n"
    )
    outputs = []
    for seed in (3, 3, 4):
        done = subprocess.run(
            [sys.executable, "-c", script.format(seed=seed)],
            cwd=SCENARIOS.parent,
            capture_output=True,
            text=True,
            check=True,
        )
        outputs.append(json.loads(done.stdout))
    assert outputs[0] == outputs[1]
    assert outputs[0] != outputs[2]


@needs_ompl
def test_progress_false_stops_and_an_exception_in_progress_propagates():
    scenario = mccd.load_scenario(SCENARIOS / "infeasible_walled_goal.toml")
    seen = []
    # False at the first report: a run that went on would report again every 0.25 s for 30 s.
    result = mccd.plan(
        scenario, planner="ompl-prmstar", time_limit=30.0, progress=lambda stats: seen.append(stats.time_s) or False
    )
    assert result.status == "time_limit" and len(seen) == 1

    def fail(_stats):
        raise RuntimeError("stop from the callback")

    with pytest.raises(RuntimeError, match="stop from the callback"):
        mccd.plan(scenario, planner="ompl-prmstar", time_limit=30.0, progress=fail)


def test_bad_ompl_requests_are_clear_errors(tmp_path, monkeypatch):
    scenario = mccd.load_scenario(SCENARIOS / "paper_case2.toml")
    with pytest.raises(mccd.InvalidInputError, match="unknown planner 'ompl-rrt-sharp'"):
        mccd.plan(scenario, planner="ompl-rrt-sharp")
    with pytest.raises(mccd.InvalidInputError, match="unknown planner 'dijkstra'"):
        mccd.plan(scenario, planner="dijkstra")
    with pytest.raises(mccd.InvalidInputError, match="joint"):
        mccd.plan(scenario, planner="ompl-rrtstar", cost="sum")
    if mccd.HAVE_OMPL:
        with pytest.raises(mccd.InvalidInputError, match="seed"):
            mccd.plan(scenario, planner="ompl-rrtstar", seed=0, time_limit=1.0)
        with pytest.raises(mccd.InvalidInputError, match="time_limit_s"):
            mccd.plan(scenario, planner="ompl-rrtstar", time_limit=0.0)
        with pytest.raises(mccd.InvalidInputError, match="optimality_tolerance"):
            mccd.plan(scenario, planner="ompl-rrtstar", time_limit=1.0, optimality_tolerance=-1.0)
    # The path a build without OMPL takes (the C++ side of it runs in `make test-no-ompl`).
    monkeypatch.setattr(_core, "HAVE_OMPL", False)
    with pytest.raises(mccd.NotAvailableError, match="needs OMPL"):
        mccd.plan(scenario, planner="ompl-rrtstar")
    assert issubclass(mccd.NotAvailableError, RuntimeError) and issubclass(mccd.NotAvailableError, mccd.MccdError)


def _cli(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out + captured.err


@needs_ompl
def test_cli_plan_with_an_ompl_planner_writes_a_plan_that_verifies(capsys, tmp_path):
    scenario = str(SCENARIOS / "paper_case2.toml")
    out = tmp_path / "plan.json"
    code, text = _cli(
        capsys, "plan", scenario, "--planner", "ompl-bitstar", "--time-limit", "1", "--seed", "9", "--out", str(out)
    )
    assert code == 0, text
    assert "ompl-bitstar, seed 9" in text
    plan = read_plan(out)
    assert plan.planner == "ompl-bitstar" and plan.moves is None and plan.search is not None and plan.search.seed == 9
    code, text = _cli(capsys, "verify", scenario, "--plan", str(out))
    assert code == 0, text


@needs_ompl
def test_cli_plan_ompl_budget_exhausted_exits_4(capsys, tmp_path):
    out = tmp_path / "plan.json"
    code, _ = _cli(
        capsys,
        "plan",
        str(SCENARIOS / "infeasible_walled_goal.toml"),
        "--planner",
        "ompl-rrtconnect",
        "--time-limit",
        "0.3",
        "--out",
        str(out),
    )
    assert code == 4
    assert not out.exists()


def test_cli_plan_unknown_planner_exits_2(capsys, tmp_path):
    code, text = _cli(
        capsys, "plan", str(SCENARIOS / "paper_case2.toml"), "--planner", "ompl-nope", "--out", str(tmp_path / "p.json")
    )
    assert code == 2
    assert "ompl-nope" in text


def test_no_ompl_type_in_a_public_header():
    include = SCENARIOS.parent / "cpp" / "include"

    def code(path):  # the header without its // comments (which may name OMPL classes)
        return "\n".join(line.split("//")[0] for line in path.read_text().splitlines())

    headers = list(include.rglob("*.hpp"))
    assert len(headers) > 20
    offenders = [str(p.relative_to(include)) for p in headers if "ompl::" in code(p) or "<ompl/" in code(p)]
    assert offenders == []


_REPEATED_AITSTAR = """
import sys, mccd
scenario = mccd.load_scenario(sys.argv[1])
def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20
growth = []
for seed in range(1, 7):
    mccd.plan(scenario, planner="ompl-aitstar", time_limit=1.0, seed=seed)
    growth.append(rss_mb())
print(growth[-1] - growth[0])
"""


@needs_ompl
@pytest.mark.skipif(SANITIZED, reason="ASan's quarantine keeps freed memory resident")
def test_repeated_aitstar_runs_do_not_keep_their_graphs():
    # OMPL's AITstar::getPlannerData keeps every vertex in a function-static set (about 1.3 MB per
    # 1 s run here when it was called); the planner must not call it.
    done = subprocess.run(
        [sys.executable, "-c", _REPEATED_AITSTAR, str(SCENARIOS / "paper_case1.toml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) < 1.5  # MB of resident growth over five more runs
