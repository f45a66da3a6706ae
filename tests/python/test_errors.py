"""Every error code: a real input that breaks its rule raises an mccd error carrying the code and the
location of the input, set by the layer that found it (C++ or the Python layer).

Each case is (trigger, exception class, expected location); the location is (field, cluster, uav,
index), None where the error has none. A last test puts every code through the C++ -> Python
translation, including the ones no valid input of the public API reaches.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mccd
from mccd import ErrorCode, _core
from scenario_helpers import GOAL_A, SCENARIOS, START_A, set_at, tiny, write

TRIANGLE = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]])
FLAT = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
CASE2 = SCENARIOS / "paper_case2.toml"


def _layout(*followers: list[float]) -> np.ndarray:
    return np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], *followers])


def _scenario(mutate: Callable[[dict[str, Any]], None]) -> Callable[[Path], object]:
    def load(tmp_path: Path) -> object:
        data = tiny()
        mutate(data)
        return mccd.scenario_from_dict(data)

    return load


def _tiny_scenario() -> mccd.Scenario:
    return mccd.scenario_from_dict(tiny())


def _straight_plan() -> np.ndarray:
    return np.array([[START_A], [GOAL_A]])


def _checker_and_ends() -> tuple[mccd.StepChecker, np.ndarray, np.ndarray]:
    scenario = _tiny_scenario()
    return scenario.step_checker(), scenario.start, scenario.goal


def _plan_on(grid: mccd.Grid) -> object:
    checker, start, goal = _checker_and_ends()
    return mccd.plan_astar(checker, grid, start, goal, mccd.PlannerSettings())


def _plan_groups_with_joint_cost() -> object:
    checker, start, goal = _checker_and_ends()
    grid = mccd.planner_grid(_tiny_scenario())
    return mccd.plan_independent_groups(checker, grid, start, goal, mccd.PlannerSettings(cost="joint"))


def _file(tmp_path: Path, name: str, content: bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(content)
    return path


def _too_large(tmp_path: Path) -> Path:
    path = tmp_path / "huge.toml"
    with open(path, "wb") as handle:
        handle.truncate(10 * 1024 * 1024 + 1)
    return path


def _simulate(**settings: Any) -> Callable[[Path], object]:
    return lambda tmp_path: mccd.simulate(_tiny_scenario(), _straight_plan(), progress=False, **settings)


def _unavailable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> object:
    monkeypatch.setattr(_core, "HAVE_OMPL", False)
    return mccd.plan(_tiny_scenario(), planner="ompl-rrtstar")


def _crazyflie_past_the_piece_limit(tmp_path: Path) -> object:
    # 32 steps back and forth: 32 pieces per UAV, one more than a Crazyflie's trajectory memory holds
    from mccd.export import export_run

    waypoints = np.array([[START_A if k % 2 == 0 else GOAL_A] for k in range(33)])
    plan = mccd.Plan(waypoints)
    summary = {"status": "ok", "timing": mccd.step_timing(_tiny_scenario(), plan).to_dict()}
    run = mccd.Run(tmp_path, _tiny_scenario(), summary, plan, None)
    return export_run(run, "crazyflie", tmp_path / "out")


def _audit_other_scenario(tmp_path: Path) -> object:
    sim = mccd.simulate(_tiny_scenario(), _straight_plan(), progress=False)
    return mccd.audit(sim, mccd.load_scenario(CASE2))


_UNSTABLE = {"g1": 1.0, "g2": 1.0, "g3": 1.0, "g4": 10.0}

# code -> (trigger(tmp_path), exception class, (field, cluster, uav, index))
CASES: dict[ErrorCode, tuple[Callable[..., object], type[mccd.MccdError], tuple[Any, Any, Any, Any]]] = {
    ErrorCode.INVALID_ARGUMENT: (
        lambda tmp_path: _core.simulate(mccd.sim_setup(_tiny_scenario(), _straight_plan()), progress=3),
        mccd.InvalidInputError,
        ("progress", None, None, None),
    ),
    ErrorCode.BAD_SHAPE: (
        lambda tmp_path: mccd.affine_map(np.zeros((2, 2)), TRIANGLE),
        mccd.InvalidInputError,
        ("initial", None, None, None),
    ),
    ErrorCode.NOT_FINITE: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [np.nan, 0.0], [0.0, 1.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, 1),
    ),
    ErrorCode.OUT_OF_RANGE: (
        lambda tmp_path: mccd.SimSettings(dt=0.0),
        mccd.InvalidInputError,
        ("dt", None, None, None),
    ),
    ErrorCode.UNKNOWN_NAME: (
        lambda tmp_path: mccd.PlannerSettings(moves=6),
        mccd.InvalidInputError,
        ("moves", None, None, None),
    ),
    ErrorCode.DEGENERATE_TRIANGLE: (
        lambda tmp_path: mccd.affine_map(FLAT, TRIANGLE),
        mccd.InvalidInputError,
        ("initial", None, None, None),
    ),
    ErrorCode.POLYGON_TOO_FEW_VERTICES: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [1.0, 0.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, None),
    ),
    ErrorCode.POLYGON_COINCIDENT_VERTICES: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, 1),
    ),
    ErrorCode.POLYGON_SELF_INTERSECTING: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, 0),
    ),
    ErrorCode.POLYGON_ZERO_AREA: (
        lambda tmp_path: mccd.ConvexPolygon(FLAT),
        mccd.InvalidInputError,
        ("vertices", None, None, None),
    ),
    ErrorCode.POLYGON_COLLINEAR: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, 1),
    ),
    ErrorCode.POLYGON_NOT_CONVEX: (
        lambda tmp_path: mccd.ConvexPolygon(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.2], [2.0, 2.0], [0.0, 2.0]])),
        mccd.InvalidInputError,
        ("vertices", None, None, 2),
    ),
    ErrorCode.FOLDED_DEFORMATION: (
        lambda tmp_path: mccd.polar_decomposition(np.diag([1.0, -1.0])),
        mccd.InvalidInputError,
        ("Q", None, None, None),
    ),
    ErrorCode.TOO_FEW_UAVS: (
        lambda tmp_path: mccd.communication_weights(TRIANGLE[:2], np.zeros((0, 3), dtype=int)),
        mccd.InvalidInputError,
        ("positions", None, None, None),
    ),
    ErrorCode.NEIGHBOUR_OUT_OF_RANGE: (
        lambda tmp_path: mccd.communication_weights(_layout([2.0, 2.0]), np.array([[0, 1, 7]])),
        mccd.InvalidInputError,
        ("in_neighbours", None, 3, 0),
    ),
    ErrorCode.NEIGHBOUR_IS_SELF: (
        lambda tmp_path: mccd.communication_weights(_layout([2.0, 2.0]), np.array([[0, 1, 3]])),
        mccd.InvalidInputError,
        ("in_neighbours", None, 3, 0),
    ),
    ErrorCode.NEIGHBOUR_REPEATED: (
        lambda tmp_path: mccd.communication_weights(_layout([2.0, 2.0]), np.array([[0, 1, 1]])),
        mccd.InvalidInputError,
        ("in_neighbours", None, 3, 0),
    ),
    ErrorCode.NEIGHBOUR_TRIANGLE_DEGENERATE: (
        # UAV 5's in-neighbours (1, 4, 6) lie on the diagonal through the origin.
        lambda tmp_path: mccd.communication_weights(
            _layout([2.0, 2.0], [3.0, 1.0], [4.0, 4.0]), np.array([[0, 1, 2], [0, 3, 5], [0, 1, 2]])
        ),
        mccd.InvalidInputError,
        ("in_neighbours", None, 4, 1),
    ),
    ErrorCode.FOLLOWER_OUTSIDE_TRIANGLE: (
        lambda tmp_path: mccd.communication_weights(_layout([20.0, 20.0]), np.array([[0, 1, 2]])),
        mccd.InvalidInputError,
        ("in_neighbours", None, 3, 0),
    ),
    ErrorCode.NOT_HURWITZ: (
        # Four followers that listen only to each other: no leader reaches them.
        lambda tmp_path: mccd.communication_weights(
            _layout([2.0, 2.0], [3.0, 2.0], [2.5, 3.0], [2.5, 2.3]),
            np.array([[4, 5, 6], [3, 5, 6], [3, 4, 6], [3, 4, 5]]),
        ),
        mccd.InvalidInputError,
        ("in_neighbours", None, 3, 0),
    ),
    ErrorCode.DELTA_MAX_NOT_POSITIVE: (
        lambda tmp_path: mccd.compute_margins(_layout([2.0, 2.0]), eps=5.0, lambda_min=0.5),
        mccd.InvalidInputError,
        (None, None, None, None),
    ),
    ErrorCode.MARGIN_MISSING: (
        lambda tmp_path: mccd.compute_margins(_layout([2.0, 2.0]), eps=0.5),
        mccd.InvalidInputError,
        (None, None, None, None),
    ),
    ErrorCode.MARGINS_INCONSISTENT: (
        lambda tmp_path: mccd.compute_margins(_layout([2.0, 2.0]), eps=0.5, lambda_min=0.5, delta=0.8),
        mccd.InvalidInputError,
        (None, None, None, None),
    ),
    ErrorCode.DELTA_TOO_LARGE: (
        lambda tmp_path: mccd.compute_margins(_layout([2.0, 2.0]), eps=0.5, delta=50.0),
        mccd.InvalidInputError,
        ("delta", None, None, None),
    ),
    ErrorCode.NOT_ON_GRID: (
        lambda tmp_path: _plan_on(mccd.Grid(0.5, 0.5, 10.0, 10.0, 10, 10)),
        mccd.InvalidInputError,
        ("start", 0, 0, 0),
    ),
    ErrorCode.OUTSIDE_GRID: (
        lambda tmp_path: _plan_on(mccd.Grid(0.0, 0.0, 10.0, 10.0, 3, 3)),
        mccd.InvalidInputError,
        ("start", 0, 1, 1),
    ),
    ErrorCode.COST_NOT_SUPPORTED: (
        lambda tmp_path: _plan_groups_with_joint_cost(),
        mccd.InvalidInputError,
        ("cost", None, None, None),
    ),
    ErrorCode.PLAN_START_MISMATCH: (
        lambda tmp_path: mccd.simulate(_tiny_scenario(), _straight_plan() + 1.0, progress=False),
        mccd.InvalidInputError,
        ("waypoints", 0, 0, 0),
    ),
    ErrorCode.THEOREM3: (
        lambda tmp_path: mccd.simulate(_tiny_scenario(), _straight_plan(), gains=(1.0, 1.0, 1.0, 1.0), progress=False),
        mccd.InvalidInputError,
        ("gains", 0, None, None),
    ),
    ErrorCode.DT_TOO_LARGE: (_simulate(dt=0.2), mccd.InvalidInputError, ("dt", 0, None, None)),
    ErrorCode.RESULT_TOO_LARGE: (
        _simulate(max_result_mb=1e-6),
        mccd.InvalidInputError,
        ("max_result_mb", None, None, None),
    ),
    ErrorCode.TOO_MANY_STEPS: (_simulate(dt=1e-9), mccd.InvalidInputError, ("dt", None, None, None)),
    ErrorCode.IO: (
        lambda tmp_path: mccd.load_scenario(tmp_path / "missing.toml"),
        mccd.ScenarioError,
        (None, None, None, None),
    ),
    ErrorCode.OUTPUT_IS_INPUT: (  # a scenario that happens to be named like the run's summary
        lambda tmp_path: mccd.run_pipeline(write(tmp_path, tiny(), mccd.pipeline.SUMMARY_FILE), tmp_path),
        mccd.InvalidInputError,
        ("out", None, None, None),
    ),
    ErrorCode.FILE_TOO_LARGE: (
        lambda tmp_path: mccd.load_scenario(_too_large(tmp_path)),
        mccd.ScenarioError,
        (None, None, None, None),
    ),
    ErrorCode.TOML: (lambda tmp_path: mccd.parse_scenario("x = "), mccd.ScenarioError, (None, None, None, None)),
    ErrorCode.SCHEMA: (
        _scenario(set_at(("cluster", 0, "eps"), "big")),
        mccd.ScenarioError,
        ("cluster[0].eps", None, None, None),
    ),
    ErrorCode.GRID_EMPTY: (
        _scenario(set_at(("grid",), {"x0": 200.0, "y0": 0.0, "dx": 1e6, "dy": 10.0})),
        mccd.ScenarioError,
        ("grid", None, None, None),
    ),
    ErrorCode.GRID_SIZE: (
        _scenario(set_at(("grid",), {"x0": 0.0, "y0": 0.0, "dx": 0.01, "dy": 0.01})),
        mccd.ScenarioError,
        ("grid", None, None, None),
    ),
    ErrorCode.DUPLICATE_NAME: (
        _scenario(lambda d: d.update(nfz=[{"name": "n", "vertices": [[90, 90], [95, 90], [95, 95]]}] * 2)),
        mccd.ScenarioError,
        ("nfz[1].name", None, None, None),
    ),
    ErrorCode.LEADER_OUTSIDE_AIRSPACE: (
        _scenario(set_at(("cluster", 0, "leaders", "goal", 1), [110.0, 10.0])),
        mccd.ScenarioError,
        ("cluster[0].leaders.goal[1]", None, None, None),
    ),
    ErrorCode.LEADER_OFF_GRID: (
        _scenario(set_at(("cluster", 0, "leaders", "start", 1), [45.0, 10.0])),
        mccd.ScenarioError,
        ("cluster[0].leaders.start[1]", None, None, None),
    ),
    ErrorCode.MIRRORED_GOAL: (
        _scenario(set_at(("cluster", 0, "leaders", "goal"), [[50.0, 10.0], [50.0, 40.0], [80.0, 10.0]])),
        mccd.ScenarioError,
        ("cluster[0].leaders.goal", None, None, None),
    ),
    ErrorCode.GOAL_DEFORMATION: (
        _scenario(set_at(("cluster", 0, "leaders", "goal"), [[10.0, 10.0], [20.0, 10.0], [10.0, 40.0]])),
        mccd.ScenarioError,
        ("cluster[0].leaders.goal", None, None, None),
    ),
    ErrorCode.START_CLEARANCE: (
        _scenario(set_at(("nfz",), [{"name": "b", "vertices": [[12.0, 12.0], [14.0, 12.0], [14.0, 14.0]]}])),
        mccd.ScenarioError,
        ("cluster[0].leaders.start", None, None, None),
    ),
    ErrorCode.GOAL_CLEARANCE: (
        _scenario(set_at(("nfz",), [{"name": "b", "vertices": [[52.0, 12.0], [54.0, 12.0], [54.0, 14.0]]}])),
        mccd.ScenarioError,
        ("cluster[0].leaders.goal", None, None, None),
    ),
    ErrorCode.PLAN_FILE: (
        lambda tmp_path: mccd.read_plan(_file(tmp_path, "p.json", json.dumps({"format": "other"}).encode())),
        mccd.PlanError,
        ("format", None, None, None),
    ),
    ErrorCode.SIM_FILE: (
        lambda tmp_path: mccd.load_npz(_file(tmp_path, "s.npz", b"not a zip")),
        mccd.SimFileError,
        (None, None, None, None),
    ),
    ErrorCode.PLAN_MISMATCH: (
        lambda tmp_path: mccd.verify_plan(_tiny_scenario(), mccd.Plan(np.zeros((2, 2, 3, 2)))),
        mccd.InvalidInputError,
        ("waypoints", None, None, None),
    ),
    ErrorCode.SIM_MISMATCH: (_audit_other_scenario, mccd.InvalidInputError, (None, None, None, None)),
    ErrorCode.RUN_DIRECTORY: (
        lambda tmp_path: mccd.load_run(tmp_path),
        mccd.InvalidInputError,
        ("summary.json", None, None, None),
    ),
    ErrorCode.EXPORT_LIMIT: (
        _crazyflie_past_the_piece_limit,
        mccd.InvalidInputError,
        ("pieces", 0, 0, None),
    ),
    ErrorCode.NOT_AVAILABLE: (_unavailable, mccd.NotAvailableError, ("planner", None, None, None)),
    ErrorCode.TIMING_NOT_FOUND: (
        lambda tmp_path: mccd.step_timing(
            _scenario(set_at(("timing",), {"mode": "auto", "max_step_duration": 1.5}))(tmp_path), _straight_plan()
        ),
        mccd.InvalidInputError,
        ("timing.max_step_duration", None, None, None),
    ),
    ErrorCode.SINGULAR_CONTROL: (
        lambda tmp_path: _core.feedback_inputs(np.zeros(14), np.ones(3)),
        mccd.NumericalError,
        (None, None, None, None),
    ),
}

# Codes no valid input of the public API reaches: a numerical failure deep inside a planner or
# the integrator, or an error raised without a code. The translation test below covers them.
UNREACHABLE = {
    ErrorCode.NUMERICAL,
    ErrorCode.DIVERGED,
    ErrorCode.UNCERTIFIED_PATH,
    ErrorCode.PLANNER_FAILED,
    ErrorCode.UNSPECIFIED,
}


def test_every_code_has_a_case_or_is_named_unreachable():
    assert set(CASES) | UNREACHABLE == set(ErrorCode)
    assert not set(CASES) & UNREACHABLE


@pytest.mark.parametrize("code", sorted(CASES))
def test_the_error_carries_its_code_and_location(code, tmp_path, monkeypatch):
    trigger, kind, (field, cluster, uav, index) = CASES[code]
    with pytest.raises(kind) as caught:
        if trigger is _unavailable:
            trigger(tmp_path, monkeypatch)
        else:
            trigger(tmp_path)
    error = caught.value
    assert isinstance(error, mccd.MccdError)
    assert error.code == code and isinstance(error.code, ErrorCode), str(error)
    assert (error.field, error.cluster, error.uav, error.index) == (field, cluster, uav, index), str(error)
    if isinstance(error, mccd.ScenarioError):
        assert error.issues[0].code == code and (error.issues[0].path or None) == field


@pytest.mark.parametrize("code", list(ErrorCode))
def test_every_code_crosses_from_cpp_with_its_location(code):
    kind = {ErrorCode.NOT_AVAILABLE: "not_available"}.get(code, "numerical" if code in UNREACHABLE else "invalid")
    expected = {"invalid": mccd.InvalidInputError, "numerical": mccd.NumericalError}.get(kind, mccd.NotAvailableError)
    with pytest.raises(expected) as caught:
        _core._throw(kind, code, "the message", "settings.dt", 2, 1, 4)
    error = caught.value
    assert str(error) == "the message"
    if kind == "invalid":
        assert (error.code, error.field, error.cluster, error.uav, error.index) == (code, "settings.dt", 2, 1, 4)
    else:  # numerical and not-available errors carry a code but no location
        assert error.code == (code if kind == "numerical" else ErrorCode.NOT_AVAILABLE)
        assert (error.field, error.cluster, error.uav, error.index) == (None, None, None, None)


def test_an_unknown_name_is_an_invalid_input_error_everywhere():
    # an argument converted by the caster, a settings field, and the enum class called directly
    for attempt in (
        lambda: mccd.PlannerSettings(cost="p44"),
        lambda: setattr(mccd.OmplSettings(), "planner", "rrt-sharp"),
        lambda: mccd.CostKind("p44"),
        lambda: mccd.plan(_tiny_scenario(), planner="ompl-rrtstar", cost="p44"),
    ):
        with pytest.raises(mccd.InvalidInputError) as caught:
            attempt()
        assert caught.value.code == ErrorCode.UNKNOWN_NAME and "must be" in str(caught.value)
    assert mccd.CostKind("sum") is mccd.CostKind.SUM


def test_python_raises_with_codes_and_defaults():
    error = mccd.InvalidInputError("bad", ErrorCode.SCHEMA, field="a.b", cluster=1)
    assert (error.code, error.field, error.cluster, error.uav, error.index) == (ErrorCode.SCHEMA, "a.b", 1, None, None)
    assert mccd.InvalidInputError("x").code == ErrorCode.INVALID_ARGUMENT
    assert mccd.NumericalError("x").code == ErrorCode.NUMERICAL
    assert mccd.NotAvailableError("x").code == ErrorCode.NOT_AVAILABLE
    assert mccd.MccdError("x").code == ErrorCode.UNSPECIFIED
    assert mccd.InvalidInputError("x", "not-hurwitz").code is ErrorCode.NOT_HURWITZ  # a name becomes the member
    with pytest.raises(mccd.InvalidInputError, match="error code must be"):
        mccd.InvalidInputError("x", "no-such-code")
    assert isinstance(mccd.InvalidInputError("x"), ValueError) and isinstance(mccd.NumericalError("x"), RuntimeError)


def test_errors_survive_pickling():
    import pickle

    error = mccd.InvalidInputError("bad", ErrorCode.DT_TOO_LARGE, field="dt", cluster=0)
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is mccd.InvalidInputError and str(back) == "bad"
    assert (back.code, back.field, back.cluster) == (ErrorCode.DT_TOO_LARGE, "dt", 0)
    scenario_error = mccd.ScenarioError("a.toml", [mccd.Issue("grid", ErrorCode.GRID_SIZE, "too many nodes")])
    back = pickle.loads(pickle.dumps(scenario_error))
    assert str(back) == str(scenario_error) and back.issues == scenario_error.issues and back.code == "grid-size"
    plan_error = pickle.loads(pickle.dumps(mccd.PlanError("p.json: bad", field="format")))
    assert (plan_error.code, plan_error.field) == (ErrorCode.PLAN_FILE, "format")


def test_locations_are_the_callers_own():
    # independence detection plans groups of clusters but names them by their place in the scenario
    scenario = mccd.load_scenario(SCENARIOS / "three_clusters_crossing.toml")
    start = scenario.start.copy()
    start[2, 1, 0] += 0.5  # leader 2 of cluster 3 off its node
    settings = mccd.PlannerSettings(cost="sum")
    with pytest.raises(mccd.InvalidInputError) as caught:
        mccd.plan_independent_groups(
            scenario.step_checker(), mccd.planner_grid(scenario), start, scenario.goal, settings
        )
    assert (caught.value.code, caught.value.field, caught.value.cluster, caught.value.uav, caught.value.index) == (
        ErrorCode.NOT_ON_GRID,
        "start",
        2,
        1,
        7,
    )
    walled = mccd.load_scenario(SCENARIOS / "infeasible_walled_goal.toml")
    joint, by_groups = mccd.plan(walled), mccd.plan(walled, cost="sum")
    assert joint.diagnosis.cluster == by_groups.diagnosis.cluster == 1
    # the simulation names the cluster whose formation breaks a rule
    two = tiny()
    second = {**two["cluster"][0], "name": "b"}
    second["leaders"] = {
        "start": [[10.0, 60.0], [40.0, 60.0], [10.0, 90.0]],
        "goal": [[50.0, 60.0], [80.0, 60.0], [50.0, 90.0]],
    }
    second["followers"] = {"positions": [[18.0, 68.0]], "in_neighbours": [[1, 2, 3]]}
    two["cluster"].append(second)
    loaded = mccd.scenario_from_dict(two)
    setup_clusters = [mccd.ClusterLayout(c.positions, c.in_neighbours, c.name) for c in loaded.clusters]
    outside = loaded.clusters[1].positions + np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [30.0, 0.0]])
    setup_clusters[1] = mccd.ClusterLayout(outside, np.array([[0, 1, 2]]))
    plan = np.stack([loaded.start, loaded.goal])
    with pytest.raises(mccd.InvalidInputError) as caught:
        _core.simulate(mccd.SimSetup(setup_clusters, plan))
    assert (caught.value.code, caught.value.cluster, caught.value.uav) == (ErrorCode.FOLLOWER_OUTSIDE_TRIANGLE, 1, 3)
    # every field by its own name
    with pytest.raises(mccd.InvalidInputError) as caught:
        mccd.Grid(0.0, 0.0, 1.0, -1.0, 5, 5)
    assert (caught.value.code, caught.value.field) == (ErrorCode.OUT_OF_RANGE, "dy")
    with pytest.raises(mccd.InvalidInputError) as caught:
        mccd.Airspace(0.0, np.nan, 0.0, 1.0)
    assert (caught.value.code, caught.value.field) == (ErrorCode.NOT_FINITE, "xmax")
