"""The grid A* from Python (docs/planning.md): certified plans, determinism, limits, accelerations,
infeasibility diagnosis, the ``mccd plan`` exit codes and the progress callback.

The scenarios are the committed files under scenarios/ (see scenarios/README.md), or subsets of
them. Each test is chosen to run in well under a few seconds.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

import mccd
from mccd.cli import main
from mccd.scenario import read_scenario_data
from scenario_helpers import SANITIZED, SCENARIOS

#: The statistics measured by the clock: everything else is the same in every run.
CLOCK_STATS = ("time_s", "first_solution_s", "side_time_s")

# The hard scenarios (a 1 s limit always stops them; they take tens of seconds to solve).
HARD = "four_clusters_square_swap"


def _data(name: str) -> dict:
    return read_scenario_data(SCENARIOS / f"{name}.toml")


def _load(name: str, clusters: list[int] | None = None, **cluster_overrides) -> mccd.Scenario:
    """A committed scenario, optionally only some of its clusters, optionally with cluster fields changed."""
    data = _data(name)
    if clusters is not None:
        data["cluster"] = [data["cluster"][j] for j in clusters]
    for c in data["cluster"]:
        for key, value in cluster_overrides.items():
            if value is None:
                c.pop(key, None)
            else:
                c[key] = value
    return mccd.scenario_from_dict(data, f"{name}(subset)")


@pytest.fixture(scope="module")
def scenarios() -> dict[str, mccd.Scenario]:
    return {}


def _scenario(cache: dict, name: str) -> mccd.Scenario:
    if name not in cache:
        cache[name] = mccd.load_scenario(SCENARIOS / f"{name}.toml")
    return cache[name]


def _plan_file_bytes(tmp_path, scenario, result, moves: int, name: str) -> bytes:
    plan = mccd.plan_result_to_plan(scenario, result, moves=moves)
    assert plan.search is not None
    stats = dict(plan.search.stats)
    for timing in CLOCK_STATS:  # the only run-dependent values in a plan file
        stats[timing] = 0.0
    path = tmp_path / name
    mccd.write_plan(path, dataclasses.replace(plan, search=dataclasses.replace(plan.search, stats=stats)))
    return path.read_bytes()


def _min_lambda1(waypoints: np.ndarray, cluster: int) -> float:
    """Smallest singular value of Q = D D0^-1 over the waypoints of one cluster."""
    p0 = waypoints[0, cluster]
    d0 = np.column_stack([p0[1] - p0[0], p0[2] - p0[0]])
    inv = np.linalg.inv(d0)
    return min(
        float(np.linalg.svd(np.column_stack([p[1] - p[0], p[2] - p[0]]) @ inv, compute_uv=False).min())
        for p in waypoints[:, cluster]
    )


# --------------------------------------------------------------------------------------------
# returned plans are certified, legal grid paths from start to goal


CERTIFIED_CASES = [
    ("paper_case2", 8),
    ("paper_case2", 4),
    ("paper_case1", 8),
    ("narrow_channel", 8),
    ("narrow_channel", 4),
    ("three_clusters_crossing", 4),
    ("eight_sparse_clusters", 8),
]


@pytest.mark.parametrize(("name", "moves"), CERTIFIED_CASES, ids=[f"{n}-{m}" for n, m in CERTIFIED_CASES])
def test_every_step_of_a_returned_plan_is_recertified(scenarios, name, moves):
    scenario = _scenario(scenarios, name)
    result = mccd.plan(scenario, moves=moves, time_limit=30.0)
    assert result.status == "solved" and result.solved
    w = np.asarray(result.waypoints)
    assert w.shape[1:] == (scenario.num_clusters, 3, 2) and w.shape[0] >= 2
    # start and goal are the scenario's, exactly
    np.testing.assert_array_equal(w[0], np.asarray(scenario.start).reshape(-1, 3, 2))
    np.testing.assert_array_equal(w[-1], np.asarray(scenario.goal).reshape(-1, 3, 2))
    # each step is a grid move: every leader by at most one cell per axis (4 moves: one axis), not all staying
    g = scenario.spec.grid
    cells = np.stack([(w[..., 0] - g.x0) / g.dx, (w[..., 1] - g.y0) / g.dy], axis=-1)
    np.testing.assert_allclose(cells, np.round(cells), atol=1e-9)
    steps = np.round(np.diff(cells, axis=0)).astype(int)
    assert np.all(np.abs(steps) <= 1)
    if moves == 4:
        assert np.all(np.abs(steps).sum(axis=-1) <= 1)
    assert np.all(np.abs(steps).reshape(len(steps), -1).sum(axis=1) > 0)
    # the reported costs are the P44 cost of the waypoints (joint: objective == cost)
    assert result.cost == pytest.approx(mccd.plan_cost(w), rel=1e-12)
    assert result.objective == pytest.approx(result.cost, rel=1e-12)
    # an independent re-certification of every step, through the plan file model
    plan = mccd.plan_result_to_plan(scenario, result, moves=moves)
    verdict = mccd.verify_plan(scenario, plan)
    assert verdict.valid, verdict.first_violation and verdict.first_violation.describe()
    assert verdict.num_steps == len(w) - 1 and all(c.valid for c in verdict.certificates)
    assert verdict.start_error == 0.0 and verdict.goal_error == 0.0
    assert verdict.cost == pytest.approx(result.cost, rel=1e-12)


@pytest.mark.parametrize("moves", [8, 4])
def test_narrow_channel_is_passed_by_deforming(scenarios, moves):
    scenario = _scenario(scenarios, "narrow_channel")
    result = mccd.plan(scenario, moves=moves, time_limit=30.0)
    assert result.solved
    w = np.asarray(result.waypoints)
    lam = _min_lambda1(w, 0)
    assert lam < 0.99, "the cluster never deforms: the channel does not constrain it"
    assert lam >= scenario.clusters[0].lambda_min - 1e-12
    # and the cluster really goes through: at some waypoint it overlaps the channel (x in [65, 95]) and
    # every leader is within the channel's y range (37, 63)
    inside = [
        p[:, 0].max() >= 65.0 and p[:, 0].min() <= 95.0 and p[:, 1].min() > 37.0 and p[:, 1].max() < 63.0
        for p in w[:, 0]
    ]
    assert any(inside)


@pytest.mark.skipif(SANITIZED, reason="exhausts the lattice within 30 s, not under ASan")
def test_narrow_channel_rigid_cluster_has_no_plan():
    # lambda_min = 1 forbids any deformation (only rotations): the 30 m triangle cannot pass the channel.
    scenario = _load("narrow_channel", lambda_min=1.0, delta=0.05)
    result = mccd.plan(scenario, moves=4, time_limit=30.0)
    assert result.status == "no_solution"


# --------------------------------------------------------------------------------------------
# determinism


@pytest.mark.parametrize(("name", "moves"), [("three_clusters_crossing", 4), ("paper_case2", 8), ("paper_case2", 4)])
def test_two_runs_give_byte_identical_plan_files(scenarios, tmp_path, name, moves):
    scenario = _scenario(scenarios, name)
    a = mccd.plan(scenario, moves=moves, time_limit=30.0)
    b = mccd.plan(scenario, moves=moves, time_limit=30.0)
    assert a.solved and b.solved
    sa, sb = a.stats.as_dict(), b.stats.as_dict()
    for timing in CLOCK_STATS:
        sa.pop(timing), sb.pop(timing)
    assert sa == sb  # the same search, node for node
    assert _plan_file_bytes(tmp_path, scenario, a, moves, "a.json") == _plan_file_bytes(
        tmp_path, scenario, b, moves, "b.json"
    )


# --------------------------------------------------------------------------------------------
# limits


def test_expansion_limit_is_honoured_exactly(scenarios):
    scenario = _scenario(scenarios, "three_clusters_crossing")
    full = mccd.plan(scenario, moves=4, time_limit=30.0, incumbents=False)
    assert full.solved
    needed = full.stats.expanded
    assert needed > 10
    exact = mccd.plan(scenario, moves=4, time_limit=30.0, max_expansions=needed, incumbents=False)
    assert exact.solved and exact.cost == full.cost and exact.stats.expanded == needed
    for n in (needed - 1, 10, 1):
        r = mccd.plan(scenario, moves=4, time_limit=30.0, max_expansions=n, incumbents=False)
        assert r.status == "expansion_limit" and not r.solved and not r.has_plan
        assert r.stats.expanded == n  # the side searches' expansions are counted apart
        assert len(r.waypoints) == 0
        assert 0 < r.stats.lower_bound <= full.objective  # the open list's smallest f


@pytest.mark.parametrize("moves", [8, 4])
def test_time_limit_stops_the_search(scenarios, moves):
    # How closely the limit is kept is measured by benchmarks/bench_limits.py, not asserted here.
    scenario = _scenario(scenarios, HARD)
    r = mccd.plan(scenario, moves=moves, time_limit=1.0, incumbents=False)
    assert r.status == "time_limit" and not r.solved and len(r.waypoints) == 0
    assert r.stats.time_s >= 1.0


def _stiff_row(n: int) -> dict:
    """n stiff clusters (lambda_min 0.8) that must all cross a wall through a gap too narrow for them;
    proving that alone takes each per-cluster search tens of seconds."""
    clusters = []
    for k in range(n):
        x = 30.0 * k
        clusters.append(
            {
                "name": f"stiff{k}",
                "eps": 0.5,
                "lambda_min": 0.8,
                "leaders": {
                    "start": [[x, 0.0], [x + 20, 0.0], [x, 20.0]],
                    "goal": [[x, 50.0], [x + 20, 50.0], [x, 70.0]],
                },
                "followers": {"positions": [[x + 5, 5.0]], "in_neighbours": [[1, 2, 3]]},
            }
        )
    width = 30.0 * n - 10
    return {
        "name": "stiff_row",
        "airspace": {"xmin": 0.0, "xmax": width, "ymin": 0.0, "ymax": 70.0},
        "grid": {"x0": 0.0, "y0": 0.0, "dx": 10.0, "dy": 10.0},
        "nfz": [
            {"name": "wall_west", "vertices": [[-10.0, 34.0], [76.0, 34.0], [76.0, 36.0], [-10.0, 36.0]]},
            {"name": "wall_east", "vertices": [[94.0, 34.0], [width + 10, 34.0], [width + 10, 36.0], [94.0, 36.0]]},
        ],
        "cluster": clusters,
    }


def test_time_limit_includes_the_per_cluster_diagnosis():
    # Each per-cluster diagnosis alone would take tens of seconds; the run ends at the limit
    # (benchmarks/bench_limits.py measures by how much it overshoots).
    scenario = mccd.scenario_from_dict(_stiff_row(8))
    r = mccd.plan(scenario, moves=8, time_limit=1.0)
    assert r.status in ("time_limit", "no_solution")


def test_memory_limit_stops_before_exceeding_it(scenarios):
    scenario = _scenario(scenarios, "three_clusters_crossing")
    for moves in (8, 4):
        r = mccd.plan(scenario, moves=moves, time_limit=30.0, max_memory_mb=2.0)
        assert r.status == "memory_limit" and not r.solved
        assert 0.0 < r.stats.peak_memory_mb <= 2.0 + 0.25
    # the same search with room to spare is solved, so it was the limit that stopped it
    assert mccd.plan(scenario, moves=4, time_limit=30.0, max_memory_mb=512.0).solved


def test_memory_limit_is_not_overshot_on_a_hard_scenario(scenarios):
    scenario = _scenario(scenarios, HARD)
    r = mccd.plan(scenario, moves=8, time_limit=30.0, max_memory_mb=5.0)
    assert r.status == "memory_limit"
    assert r.stats.peak_memory_mb <= 5.0 * 1.05 + 0.1


# --------------------------------------------------------------------------------------------
# every acceleration can be switched off without changing the optimum


#: The time limit of the equal-cost runs below: a guard against a hang, not what they test. Under
#: ASan (several times slower) the P42 runs on the interacting pair need more than 30 s.
GUARD_S = 300.0 if SANITIZED else 30.0

ACCELERATIONS_OFF = [
    {"operator_decomposition": False},
    {"move_cache": False},
    {"heuristic": "lattice"},
    {"heuristic": "euclidean"},
]


@pytest.mark.parametrize("moves", [8, 4])
@pytest.mark.parametrize("off", ACCELERATIONS_OFF, ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
def test_switching_an_acceleration_off_keeps_the_cost_on_an_interacting_pair(off, moves):
    # Two clusters of the square swap that really interact: the joint optimum is above the free lattice cost.
    scenario = _load("four_clusters_square_swap", [0, 3])
    base = mccd.plan(scenario, moves=moves, time_limit=GUARD_S)
    other = mccd.plan(scenario, moves=moves, time_limit=GUARD_S, **off)
    assert base.solved and other.solved
    assert other.cost == pytest.approx(base.cost, rel=1e-12, abs=1e-9)
    assert mccd.verify_plan(scenario, mccd.plan_result_to_plan(scenario, other, moves=moves)).valid
    if moves == 8:  # the interaction is real: 2 x 3 leaders moving 5 cells in free space would cost 5 * 10 * sqrt(6)
        assert base.cost > 50.0 * np.sqrt(6.0) + 1.0


@pytest.mark.parametrize("moves", [8, 4])
@pytest.mark.parametrize(
    "off",
    [o for o in ACCELERATIONS_OFF if o.get("heuristic") != "euclidean"],
    ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()),
)
def test_switching_an_acceleration_off_keeps_the_cost_on_paper_case2(scenarios, off, moves):
    # (The P42 heuristic alone does not finish paper_case2 within a minute: it is covered on the pair above.)
    scenario = _scenario(scenarios, "paper_case2")
    base = mccd.plan(scenario, moves=moves, time_limit=GUARD_S)
    other = mccd.plan(scenario, moves=moves, time_limit=GUARD_S, **off)
    assert base.solved and other.solved
    assert other.cost == pytest.approx(base.cost, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("moves", [8, 4])
@pytest.mark.parametrize("name", ["paper_case2", "pair"])
def test_plain_astar_without_partial_expansion_or_diagnosis_keeps_the_cost(scenarios, name, moves):
    scenario = (
        _scenario(scenarios, "paper_case2") if name == "paper_case2" else _load("four_clusters_square_swap", [0, 3])
    )
    base = mccd.plan(scenario, moves=moves, time_limit=GUARD_S)
    checker, grid = scenario.step_checker(), mccd.planner_grid(scenario)
    for settings in (
        mccd.PlannerSettings(moves=moves, partial_expansion_window=1e9, time_limit_s=GUARD_S),
        mccd.PlannerSettings(moves=moves, diagnose=False, time_limit_s=GUARD_S),
    ):
        r = mccd.plan_astar(checker, grid, scenario.start, scenario.goal, settings)
        assert r.solved and r.cost == pytest.approx(base.cost, rel=1e-12, abs=1e-9)


def test_everything_off_at_once_keeps_the_cost_on_the_pair():
    scenario = _load("four_clusters_square_swap", [0, 3])
    base = mccd.plan(scenario, moves=4, time_limit=GUARD_S)
    settings = mccd.PlannerSettings(
        moves=4,
        heuristic="euclidean",
        operator_decomposition=False,
        move_cache=False,
        diagnose=False,
        time_limit_s=GUARD_S,
    )
    r = mccd.plan_astar(scenario.step_checker(), mccd.planner_grid(scenario), scenario.start, scenario.goal, settings)
    assert r.solved and r.cost == pytest.approx(base.cost, rel=1e-12, abs=1e-9)


# --------------------------------------------------------------------------------------------
# infeasible problems: no_solution with the diagnosis


@pytest.mark.parametrize("moves", [8, 4])
def test_walled_goal_is_diagnosed_leader_unreachable_before_search(scenarios, moves):
    scenario = _scenario(scenarios, "infeasible_walled_goal")
    r = mccd.plan(scenario, moves=moves, time_limit=30.0)
    assert r.status == "no_solution" and not r.solved and len(r.waypoints) == 0
    assert r.diagnosis.reason == "leader_unreachable"
    assert r.diagnosis.cluster == 1 and "walled" in r.diagnosis.message
    assert r.stats.expanded == 0


def test_deformation_bound_is_diagnosed_cluster_unreachable(scenarios):
    scenario = _scenario(scenarios, "infeasible_deformation")
    r = mccd.plan(scenario, moves=4, time_limit=60.0)
    assert r.status == "no_solution"
    assert r.diagnosis.reason == "cluster_unreachable"
    assert r.diagnosis.cluster == 1 and "stiff" in r.diagnosis.message


def test_deformation_bound_is_the_cause():
    # 'stiff' alone: the search is exhaustive (reason 'exhausted', no cluster) ...
    alone = mccd.plan(_load("infeasible_deformation", [1]), moves=4, time_limit=60.0)
    assert alone.status == "no_solution" and alone.diagnosis.reason == "exhausted" and alone.diagnosis.cluster == -1
    # ... still so with a much smaller clearance (delta 0.05 m instead of the derived 1.59 m) ...
    thin = mccd.plan(_load("infeasible_deformation", [1], delta=0.05), moves=4, time_limit=60.0)
    assert thin.status == "no_solution"
    # ... but a softer deformation bound lets it through the same gap, squeezed below 0.8.
    soft = _load("infeasible_deformation", [1], lambda_min=0.7, delta=0.05)
    r = mccd.plan(soft, moves=4, time_limit=60.0)
    assert r.solved
    assert _min_lambda1(np.asarray(r.waypoints), 0) < 0.8
    # and the other cluster, 'small', passes the gap as it is
    assert mccd.plan(_load("infeasible_deformation", [0]), moves=4, time_limit=60.0).solved


# --------------------------------------------------------------------------------------------
# mccd plan: exit codes, and the written plan verifies


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


@pytest.mark.parametrize("moves", ["8", "4"])
def test_cli_plan_solved_exits_0_and_the_plan_verifies(capsys, tmp_path, moves):
    scenario = str(SCENARIOS / "paper_case2.toml")
    out = tmp_path / "plan.json"
    code, text, _ = _cli(capsys, "plan", scenario, "--out", str(out), "--moves", moves)
    assert code == 0 and out.exists() and "solved" in text
    plan = mccd.read_plan(out)
    assert plan.status == "solved" and plan.moves == int(moves) and plan.planner == "astar"
    assert plan.cost == pytest.approx(mccd.plan_cost(plan.waypoints), rel=1e-12)
    code, text, _ = _cli(capsys, "verify", scenario, "--plan", str(out))
    assert code == 0 and "certified" in text


def test_cli_plan_infeasible_exits_3_without_a_plan_file(capsys, tmp_path):
    out = tmp_path / "plan.json"
    code, text, _ = _cli(capsys, "plan", str(SCENARIOS / "infeasible_walled_goal.toml"), "--out", str(out))
    assert code == 3 and not out.exists()
    assert "no_solution" in text and "walled" in text


@pytest.mark.parametrize(
    "limit",
    [["--max-expansions", "5"], ["--time-limit", "0.5"], ["--max-memory-mb", "2"]],
    ids=["expansions", "time", "memory"],
)
def test_cli_plan_limit_exits_4_without_a_plan_file(capsys, tmp_path, limit):
    out = tmp_path / "plan.json"
    code, text, _ = _cli(capsys, "plan", str(SCENARIOS / f"{HARD}.toml"), "--out", str(out), "--no-incumbents", *limit)
    assert code == 4 and not out.exists()
    assert {"--max-expansions": "expansion_limit", "--time-limit": "time_limit", "--max-memory-mb": "memory_limit"}[
        limit[0]
    ] in text


# --------------------------------------------------------------------------------------------
# progress callback


def test_progress_callback_is_called_with_growing_statistics(scenarios):
    seen = []

    def progress(stats):
        seen.append((stats.expanded, stats.generated, stats.time_s))
        return None  # keep going

    r = mccd.plan(_scenario(scenarios, HARD), moves=8, time_limit=1.2, progress=progress)
    assert r.status == "time_limit"
    assert len(seen) >= 2
    assert all(a <= b for a, b in itertools.pairwise(seen))
    assert seen[-1][1] > 0 and seen[-1][2] <= r.stats.time_s


def test_progress_callback_returning_false_stops_the_search(scenarios):
    calls = []

    def progress(stats):
        calls.append(stats.expanded)
        return False

    r = mccd.plan(_scenario(scenarios, HARD), moves=8, time_limit=30.0, progress=progress)
    assert r.status == "time_limit" and not r.solved
    assert len(calls) == 1  # the first call stops it: a run that went on would be called every 0.25 s


def test_progress_answers_are_python_truth_values(scenarios):
    # numpy's bool counts like bool; an exception raised by the answer's __bool__ propagates as itself
    calls = []
    r = mccd.plan(
        _scenario(scenarios, HARD), moves=8, time_limit=30.0, progress=lambda stats: calls.append(1) or np.bool_(False)
    )
    assert r.status == "time_limit" and len(calls) == 1

    class NoTruthValue:
        def __bool__(self):
            raise ZeroDivisionError("no truth value")

    with pytest.raises(ZeroDivisionError, match="no truth value"):
        mccd.plan(_scenario(scenarios, HARD), moves=8, time_limit=30.0, progress=lambda stats: NoTruthValue())


def test_progress_callback_exception_propagates(scenarios):
    def progress(stats):
        raise RuntimeError("stop from the callback")

    with pytest.raises(RuntimeError, match="stop from the callback"):
        mccd.plan(_scenario(scenarios, HARD), moves=8, time_limit=5.0, progress=progress)
