"""Scenario loader: schema strictness, every semantic rejection, all errors at once, paper files."""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mccd
import mccd.scenario  # the module itself (format_path, MAX_FOLLOWERS): this file can run alone
from scenario_helpers import SCENARIOS, START_A, set_at, shifted, tiny, write


def _load_error(tmp_path, data: dict[str, Any], name: str = "bad.toml") -> tuple[str, mccd.ScenarioError]:
    path = write(tmp_path, data, name)
    with pytest.raises(mccd.ScenarioError) as info:
        mccd.load_scenario(path)
    return str(path), info.value


# --------------------------------------------------------------------------------------------
# A valid scenario and its accessors


def test_tiny_scenario_loads_with_numpy_accessors(tmp_path):
    scenario = mccd.load_scenario(write(tmp_path, tiny()))
    assert scenario.name == "tiny" and scenario.num_clusters == 1
    assert scenario.start.shape == (1, 3, 2) and scenario.goal.shape == (1, 3, 2)
    np.testing.assert_array_equal(scenario.start[0], START_A)
    cluster = scenario.clusters[0]
    assert scenario.positions(0).shape == (4, 2)
    np.testing.assert_array_equal(scenario.in_neighbours(0), [[0, 1, 2]])  # 1-based in the file
    assert cluster.weights.weights.shape == (1, 3)
    assert np.all(cluster.weights.weights > 0)
    assert cluster.delta == pytest.approx(0.2) and cluster.lambda_min == pytest.approx(0.5)
    assert scenario.margins[0].eps == pytest.approx(0.5)
    assert scenario.grid.shape == (11, 11) and scenario.grid.num_nodes == 121
    checker = scenario.step_checker()
    assert checker.is_valid_configuration(scenario.start)
    assert scenario.safety_problem("paper").mode == "paper"
    with pytest.raises(ValueError):
        scenario.start[0, 0, 0] = 1.0  # read-only


def test_step_durations(tmp_path):
    data = tiny()
    assert mccd.load_scenario(write(tmp_path, data)).step_durations(3).tolist() == [20.0, 20.0, 20.0]
    data["timing"] = {"step_duration": [5.0, 7.5]}
    scenario = mccd.load_scenario(write(tmp_path, data))
    assert scenario.step_durations(2).tolist() == [5.0, 7.5]
    with pytest.raises(mccd.InvalidInputError, match="2 durations but the plan has 3 steps"):
        scenario.step_durations(3)


def test_defaults_are_the_paper_gains(tmp_path):
    spec = mccd.load_scenario(write(tmp_path, tiny())).spec
    assert spec.controller.gains == mccd.PAPER_GAINS == (30.9375, 52.8438, 33.6875, 9.5)
    assert spec.planner.moves == 8 and spec.airspace.z == 10.0


# --------------------------------------------------------------------------------------------
# The paper scenarios


@pytest.mark.parametrize(("case", "nfzs"), [("paper_case1", 0), ("paper_case2", 2)])
def test_paper_scenarios_load(case, nfzs):
    scenario = mccd.load_scenario(SCENARIOS / f"{case}.toml")
    assert scenario.name == case and len(scenario.nfzs) == nfzs
    assert [c.num_uavs for c in scenario.clusters] == [18, 18]
    c1, c2 = scenario.clusters
    assert c1.delta == pytest.approx(0.2472, abs=1e-12) and c2.delta == pytest.approx(0.1198, abs=1e-12)
    assert c1.lambda_min == c2.lambda_min == 0.5
    assert c1.margins.delta_max >= 0.9944 and c2.margins.delta_max >= 0.7395  # docs/deformation.md#paper-case-studies
    assert all(c.weights.hurwitz and c.stability.stable for c in scenario.clusters)
    assert all(np.all(c.weights.weights > 0) for c in scenario.clusters)
    assert scenario.spec.timing.step_duration == 20.0 and scenario.spec.airspace.z == 10.0
    np.testing.assert_array_equal(scenario.start[1], [[100, 10], [100, 40], [70, 30]])


def test_paper_deltas_follow_from_the_papers_margins():
    # docs/deformation.md#paper-case-studies: d_s^1 = 2.989 (d_s-limited), d_s^2 = 2.4789, d_b^2 = 2.0206, eps = 0.5.
    delta_max_1 = (2.989 - 1.0) / 2.0
    assert mccd.delta_from_lambda_min(0.5, delta_max_1, 0.5) == pytest.approx(0.2472, abs=1e-4)
    delta_max_2 = min((2.4789 - 1.0) / 2.0, 2.0206 - 0.5)
    assert mccd.delta_from_lambda_min(0.5, delta_max_2, 0.5) == pytest.approx(0.1198, abs=1e-4)
    assert mccd.lambda_min_from_delta(0.2472, delta_max_1, 0.5) == pytest.approx(0.5, abs=1e-4)


# --------------------------------------------------------------------------------------------
# One test per semantic rejection


def _second_cluster(start: list[list[float]], goal: list[list[float]]) -> Callable[[dict[str, Any]], None]:
    def mutate(data: dict[str, Any]) -> None:
        other = copy.deepcopy(data["cluster"][0])
        other.update(name="b", followers={"positions": [], "in_neighbours": []}, leaders={"start": start, "goal": goal})
        data["cluster"].append(other)

    return mutate


def _cycle(data: dict[str, Any]) -> None:
    data["cluster"][0]["followers"] = {
        "positions": [[15.0, 15.0], [25.0, 12.0], [12.0, 25.0], [17.0, 17.0]],
        "in_neighbours": [[5, 6, 7], [4, 6, 7], [4, 5, 7], [4, 5, 6]],
    }


BAD = {
    "degenerate start": (
        set_at(("cluster", 0, "leaders", "start"), [[10.0, 10.0], [20.0, 10.0], [30.0, 10.0]]),
        "degenerate-triangle",
        "start leading triangle",
        "cluster[0].leaders.start",
    ),
    "degenerate goal": (
        set_at(("cluster", 0, "leaders", "goal"), [[50.0, 10.0], [60.0, 10.0], [70.0, 10.0]]),
        "degenerate-triangle",
        "goal leading triangle",
        "cluster[0].leaders.goal",
    ),
    "mirrored goal": (
        set_at(("cluster", 0, "leaders", "goal"), [[50.0, 10.0], [50.0, 40.0], [80.0, 10.0]]),
        "mirrored-goal",
        "mirror image",
        "cluster[0].leaders.goal",
    ),
    "goal below lambda_min": (
        set_at(("cluster", 0, "leaders", "goal"), [[10.0, 10.0], [20.0, 10.0], [10.0, 40.0]]),
        "goal-deformation",
        "lambda1 = 0.333333 < lambda_min = 0.5",
        "cluster[0].leaders.goal",
    ),
    "follower outside its triangle": (
        set_at(("cluster", 0, "followers", "positions"), [[35.0, 35.0]]),
        "follower-outside-triangle",
        "does not strictly contain",
        "cluster[0].followers.in_neighbours[0]",
    ),
    "in-neighbour out of range": (
        set_at(("cluster", 0, "followers", "in_neighbours"), [[1, 2, 9]]),
        "neighbour-out-of-range",
        "out of range",
        "cluster[0].followers.in_neighbours[0]",
    ),
    "in-neighbour zero": (
        set_at(("cluster", 0, "followers", "in_neighbours"), [[0, 2, 3]]),
        "neighbour-out-of-range",
        "out of range",
        "cluster[0].followers.in_neighbours[0]",
    ),
    "follower lists itself": (
        set_at(("cluster", 0, "followers", "in_neighbours"), [[1, 2, 4]]),
        "neighbour-is-self",
        "lists itself",
        "cluster[0].followers.in_neighbours[0]",
    ),
    "A not Hurwitz": (_cycle, "not-hurwitz", "not reached from any leader", "cluster[0].followers.in_neighbours[0]"),
    "gains fail Theorem 3": (
        set_at(("controller",), {"g1": 1.0, "g2": 1.0, "g3": 1.0, "g4": 10.0}),
        "theorem3",
        "the gains fail Theorem 3",
        "controller",
    ),
    "delta_max <= 0": (
        set_at(("cluster", 0, "followers", "positions"), [[10.5, 10.6]]),
        "delta-max-not-positive",
        "delta_max",
        "cluster[0]",
    ),
    "delta inconsistent with lambda_min": (
        set_at(("cluster", 0, "delta"), 10.0),
        "margins-inconsistent",
        "inconsistent with Theorem 1",
        "cluster[0]",
    ),
    "non-convex nfz": (
        set_at(
            ("nfz",),
            [{"name": "n", "vertices": [[60.0, 60.0], [70.0, 60.0], [65.0, 62.0], [70.0, 70.0], [60.0, 70.0]]}],
        ),
        "polygon-not-convex",
        "not convex",
        "nfz[0].vertices[2]",
    ),
    "self-intersecting nfz": (
        set_at(("nfz",), [{"name": "n", "vertices": [[60.0, 60.0], [70.0, 70.0], [70.0, 60.0], [60.0, 70.0]]}]),
        "polygon-self-intersecting",
        "self-intersecting",
        "nfz[0].vertices[0]",
    ),
    "nfz with two vertices": (
        set_at(("nfz",), [{"name": "n", "vertices": [[60.0, 60.0], [65.0, 60.0]]}]),
        "polygon-too-few-vertices",
        "at least 3",
        "nfz[0].vertices",
    ),
    "leader start off grid": (
        set_at(("cluster", 0, "leaders", "start", 1), [45.0, 10.0]),
        "leader-off-grid",
        "not on a grid node; nearest node",
        "cluster[0].leaders.start[1]",
    ),
    "leader goal off grid": (
        set_at(("cluster", 0, "leaders", "goal", 2), [55.0, 40.0]),
        "leader-off-grid",
        "nearest node (60, 40)",
        "cluster[0].leaders.goal[2]",
    ),
    "leader goal outside airspace": (
        set_at(("cluster", 0, "leaders", "goal", 1), [110.0, 10.0]),
        "leader-outside-airspace",
        "outside the airspace",
        "cluster[0].leaders.goal[1]",
    ),
    "start inside an nfz's clearance": (
        set_at(("nfz",), [{"name": "blob", "vertices": [[12.0, 12.0], [14.0, 12.0], [14.0, 14.0], [12.0, 14.0]]}]),
        "start-clearance",
        "start configuration violates the nfz condition for cluster 'a' and nfz 'blob'",
        "cluster[0].leaders.start",
    ),
    "goal inside an nfz's clearance": (
        set_at(("nfz",), [{"name": "blob", "vertices": [[52.0, 12.0], [54.0, 12.0], [54.0, 14.0], [52.0, 14.0]]}]),
        "goal-clearance",
        "goal configuration violates the nfz condition",
        "cluster[0].leaders.goal",
    ),
    "start clusters too close": (
        _second_cluster([[30.0, 20.0], [60.0, 20.0], [30.0, 50.0]], [[30.0, 60.0], [60.0, 60.0], [30.0, 90.0]]),
        "start-clearance",
        "cluster_pair condition for clusters 'a' and 'b'",
        "cluster[0].leaders.start",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_semantic_rejection(tmp_path, case):
    mutate, code, phrase, field = BAD[case]
    data = tiny()
    mutate(data)
    source, error = _load_error(tmp_path, data)
    assert isinstance(error, mccd.InvalidInputError) and isinstance(error, ValueError)
    assert isinstance(error, mccd.MccdError)
    assert code in [issue.code for issue in error.issues], str(error)
    assert phrase in str(error)
    assert f"{source}: {field}: " in str(error)


def test_theorem3_verdict_of_the_paper_gains():
    stable = mccd.theorem3(np.array([-1.0, -0.5 + 0.1j]), mccd.PAPER_GAINS)
    assert stable.stable and stable.max_real_part < 0
    # mu = -1 alone is the leaders' quartic s^4 + g1 s^3 + g2 s^2 + g3 s + g4, whose roots numpy finds too.
    leaders = mccd.theorem3(np.array([], dtype=complex), mccd.PAPER_GAINS)
    assert leaders.max_real_part == pytest.approx(np.roots([1.0, *mccd.PAPER_GAINS]).real.max())
    assert not mccd.theorem3(np.array([0.1 + 0j]), mccd.PAPER_GAINS).stable  # mu > 0: never stable


def test_duplicate_cluster_name(tmp_path):
    data = tiny()
    _second_cluster([[10.0, 60.0], [40.0, 60.0], [10.0, 90.0]], [[50.0, 60.0], [80.0, 60.0], [50.0, 90.0]])(data)
    data["cluster"][1]["name"] = "a"
    source, error = _load_error(tmp_path, data)
    assert f"{source}: cluster[1].name: name 'a' is already used by cluster[0]" in str(error)


def test_a_valid_second_cluster_is_accepted(tmp_path):
    data = tiny()
    _second_cluster([[10.0, 60.0], [40.0, 60.0], [10.0, 90.0]], [[50.0, 60.0], [80.0, 60.0], [50.0, 90.0]])(data)
    assert mccd.load_scenario(write(tmp_path, data)).num_clusters == 2


def test_all_semantic_errors_are_reported_at_once(tmp_path):
    data = tiny()
    data["cluster"][0]["leaders"]["start"][1] = [45.0, 10.0]  # off grid
    data["cluster"][0]["followers"]["in_neighbours"] = [[1, 2, 4]]  # lists itself
    data["nfz"] = [{"name": "n", "vertices": [[60.0, 60.0], [70.0, 70.0], [70.0, 60.0], [60.0, 70.0]]}]
    _second_cluster([[10.0, 60.0], [40.0, 60.0], [10.0, 90.0]], [[50.0, 60.0], [50.0, 90.0], [80.0, 60.0]])(data)
    data["cluster"][1]["delta"] = 20.0  # inconsistent with lambda_min 0.5
    source, error = _load_error(tmp_path, data)
    codes = {issue.code for issue in error.issues}
    assert {"leader-off-grid", "neighbour-is-self", "polygon-self-intersecting", "mirrored-goal"} <= codes
    assert "margins-inconsistent" in codes
    text = str(error)
    assert text.splitlines()[0] == f"{source}: {len(error.issues)} errors"
    for field in (
        "cluster[0].leaders.start[1]",
        "cluster[0].followers.in_neighbours[0]",
        "nfz[0].vertices",
        "cluster[1].leaders.goal",
        "cluster[1]: ",
    ):
        assert f"{source}: {field}" in text


def test_all_schema_errors_are_reported_at_once(tmp_path):
    data = tiny()
    data["grid"]["dx"] = "10"
    data["airspace"]["ymax"] = math.inf
    data["cluster"][0]["eps"] = -1.0
    data["cluster"][0]["leaders"]["goal"] = data["cluster"][0]["leaders"]["goal"][:2]
    data["planner"] = {"moves": 6}
    source, error = _load_error(tmp_path, data)
    paths = [issue.path for issue in error.issues]
    assert set(paths) >= {"grid.dx", "airspace.ymax", "cluster[0].eps", "cluster[0].leaders.goal", "planner.moves"}
    assert all(issue.code == "schema" for issue in error.issues)
    assert f"{source}: cluster[0].leaders.goal: List should have at least 3 items" in str(error)


# --------------------------------------------------------------------------------------------
# Schema strictness


NUMBER_FIELDS = [
    ("airspace", "xmin"),
    ("airspace", "z"),
    ("grid", "x0"),
    ("grid", "dy"),
    ("cluster", 0, "eps"),
    ("cluster", 0, "lambda_min"),
    ("cluster", 0, "delta"),
    ("cluster", 0, "leaders", "start", 0, 0),
    ("cluster", 0, "leaders", "goal", 2, 1),
    ("cluster", 0, "followers", "positions", 0, 1),
    ("nfz", 0, "vertices", 1, 0),
    ("timing", "step_duration"),
    ("timing", "step_duration", 1),
    ("controller", "g1"),
    ("controller", "k_psi_dot"),
    ("planner", "time_limit_s"),
    ("planner", "max_memory_mb"),
]


def _full() -> dict[str, Any]:
    data = tiny()
    data["nfz"] = [{"name": "far", "vertices": [[70.0, 70.0], [80.0, 70.0], [80.0, 80.0]]}]
    data["timing"] = {"step_duration": 20.0}
    data["controller"] = dict(zip(("g1", "g2", "g3", "g4"), mccd.PAPER_GAINS, strict=True), k_psi=4.0, k_psi_dot=4.0)
    data["planner"] = {"moves": 8, "time_limit_s": 60.0, "max_memory_mb": 512.0, "max_expansions": 1000}
    return data


def _field_path(path: tuple[Any, ...]) -> str:
    return mccd.scenario.format_path(path)


def test_full_file_is_valid(tmp_path):
    assert mccd.load_scenario(write(tmp_path, _full())).spec.planner.max_expansions == 1000


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("path", NUMBER_FIELDS, ids=_field_path)
def test_non_finite_numbers_are_rejected_everywhere(tmp_path, path, value):
    data = _full()
    if path == ("timing", "step_duration", 1):
        data["timing"]["step_duration"] = [20.0, 20.0]
    set_at(path, value)(data)
    path_file = write(tmp_path, data)
    assert ("nan" if math.isnan(value) else "inf") in path_file.read_text()  # TOML literals
    source, error = _load_error(tmp_path, data)
    assert f"{source}: {_field_path(path)}: " in str(error)
    assert "finite number" in str(error)


@pytest.mark.parametrize("bad", ["10.0", True], ids=["string", "bool"])
@pytest.mark.parametrize(
    "path",
    [("grid", "dx"), ("cluster", 0, "eps"), ("cluster", 0, "leaders", "start", 0, 0), ("controller", "g2")],
    ids=_field_path,
)
def test_strings_and_booleans_are_not_numbers(tmp_path, path, bad):
    data = _full()
    set_at(path, bad)(data)
    source, error = _load_error(tmp_path, data)
    assert f"{source}: {_field_path(path)}: Input should be a valid number" in str(error)


@pytest.mark.parametrize(
    "path,value",
    [
        (("seed",), 1.0),
        (("seed",), True),
        (("planner", "moves"), 8.0),
        (("cluster", 0, "followers", "in_neighbours", 0, 0), 1.0),
        (("planner", "max_expansions"), "5"),
    ],
)
def test_integers_are_strict(tmp_path, path, value):
    data = tiny()
    data["planner"] = {}
    set_at(path, value)(data)
    source, error = _load_error(tmp_path, data)
    assert f"{source}: {_field_path(path)}: Input should be a valid integer" in str(error)


def test_unknown_key_suggests_the_known_one(tmp_path):
    data = tiny()
    data["cluster"][0]["lamda_min"] = 0.5
    source, error = _load_error(tmp_path, data)
    assert f"{source}: cluster[0].lamda_min: unknown key; did you mean 'lambda_min'?" in str(error)


def _drop_margins(data: dict[str, Any]) -> None:
    del data["cluster"][0]["delta"], data["cluster"][0]["lambda_min"]


@pytest.mark.parametrize(
    "mutate,phrase,field",
    [
        (_drop_margins, "give lambda_min, delta", "cluster[0]"),
        (set_at(("cluster", 0, "lambda_min"), 1.5), "less than or equal to 1", "cluster[0].lambda_min"),
        (set_at(("cluster", 0, "delta"), 0.0), "greater than 0", "cluster[0].delta"),
        (set_at(("cluster", 0, "eps"), 0.0), "greater than 0", "cluster[0].eps"),
        (set_at(("airspace", "xmax"), -5.0), "xmin = 0 must be < xmax = -5", "airspace"),
        (set_at(("grid", "dx"), 0.0), "greater than 0", "grid.dx"),
        (set_at(("timing",), {"step_duration": [20.0, -1.0]}), "greater than 0", "timing.step_duration[1]"),
        (
            set_at(("cluster", 0, "followers", "in_neighbours"), []),
            "1 positions but 0 in_neighbours",
            "cluster[0].followers",
        ),
        (set_at(("cluster",), []), "at least 1 item", "cluster"),
        (lambda d: d.pop("grid"), "Field required", "grid"),
    ],
    ids=[
        "no margin",
        "lambda_min > 1",
        "delta = 0",
        "eps = 0",
        "airspace inverted",
        "dx = 0",
        "negative step",
        "followers length",
        "no cluster",
        "no grid",
    ],
)
def test_schema_rules(tmp_path, mutate, phrase, field):
    data = tiny()
    mutate(data)
    source, error = _load_error(tmp_path, data)
    assert f"{source}: {field}: " in str(error) and phrase in str(error)


# --------------------------------------------------------------------------------------------
# Grid size, files


@pytest.mark.parametrize("dx", [1e-6, 1e-300])
def test_absurd_grid_is_rejected_before_anything_is_allocated(tmp_path, dx):
    data = tiny()
    data["grid"]["dx"] = dx
    source, error = _load_error(tmp_path, data)
    assert [issue.code for issue in error.issues] == ["grid-size"]
    assert f"{source}: grid: the grid has" in str(error) and "more than the limit 10000000" in str(error)


def test_grid_with_no_node_in_the_airspace(tmp_path):
    data = tiny()
    data["grid"].update(x0=150.0, dx=200.0)  # nodes ..., -50, 150, ...
    source, error = _load_error(tmp_path, data)
    assert f"{source}: grid: no grid node lies inside the airspace along x" in str(error)


def test_grid_node_count_is_exact(tmp_path):
    data = tiny()
    data["grid"].update(x0=-5.0, dx=10.0, dy=0.1)
    data["cluster"][0]["leaders"]["start"] = shifted(START_A, -5.0, 0.0)
    data["cluster"][0]["leaders"]["goal"] = shifted(START_A, 35.0, 0.0)
    data["cluster"][0]["followers"]["positions"] = [[13.0, 18.0]]
    scenario = mccd.load_scenario(write(tmp_path, data))
    assert scenario.grid.i_range == (1, 10) and scenario.grid.j_range == (0, 1000)  # 0.1 * 1000 = 100


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(mccd.InvalidInputError, match="cannot read the file"):
        mccd.load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "syntax.toml"
    bad.write_text("name = \n")
    with pytest.raises(mccd.ScenarioError, match=r"syntax\.toml: invalid TOML"):
        mccd.load_scenario(bad)


def test_parse_scenario_names_its_source():
    with pytest.raises(ValueError, match=r"^inline: grid: Field required"):
        mccd.parse_scenario(
            'name = "x"\n[airspace]\nxmin = 0.0\nxmax = 1.0\nymin = 0.0\nymax = 1.0\n'
            '[[cluster]]\nname = "a"\neps = 0.5\nlambda_min = 0.5\n'
            "[cluster.leaders]\nstart = [[0, 0], [1, 0], [0, 1]]\ngoal = [[0, 0], [1, 0], [0, 1]]\n",
            source="inline",
        )


def test_too_many_followers_is_a_schema_error(tmp_path):
    data = tiny()
    count = mccd.scenario.MAX_FOLLOWERS + 1
    data["cluster"][0]["followers"] = {"positions": [[18.0, 18.0]] * count, "in_neighbours": [[1, 2, 3]] * count}
    source, error = _load_error(tmp_path, data)
    assert f"{source}: cluster[0].followers.positions: List should have at most 1000 items" in str(error)


# --------------------------------------------------------------------------------------------
# Fuzz: any mutation gives a Scenario or a ScenarioError, nothing else

_PATHS = [
    ("name",),
    ("seed",),
    ("airspace",),
    ("airspace", "xmax"),
    ("grid", "dx"),
    ("grid", "y0"),
    ("cluster",),
    ("cluster", 0),
    ("cluster", 0, "eps"),
    ("cluster", 0, "delta"),
    ("cluster", 0, "leaders", "start"),
    ("cluster", 0, "leaders", "goal", 1),
    ("cluster", 0, "leaders", "goal", 1, 0),
    ("cluster", 0, "followers", "positions"),
    ("cluster", 0, "followers", "positions", 0),
    ("cluster", 0, "followers", "in_neighbours", 0),
    ("cluster", 0, "followers", "in_neighbours", 0, 2),
    ("nfz",),
    ("timing", "step_duration"),
    ("planner", "moves"),
]
_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(-200, 200), max_size=4),
    st.lists(st.lists(st.floats(-200, 200), min_size=2, max_size=2), max_size=5),
    st.lists(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=2, max_size=2), max_size=4),
    st.lists(st.lists(st.integers(-2, 8), min_size=3, max_size=3), max_size=3),
    st.dictionaries(st.sampled_from(["name", "vertices", "x", "eps"]), st.integers(0, 3), max_size=2),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edits=st.lists(st.tuples(st.sampled_from(_PATHS), _VALUES), min_size=1, max_size=3))
def test_loader_only_raises_scenario_error(edits):
    data = tiny()
    data["timing"] = {"step_duration": 20.0}
    data["planner"] = {"moves": 8}
    for path, value in edits:
        try:
            set_at(path, value)(data)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed the container
    try:
        scenario = mccd.scenario_from_dict(data, "fuzz.toml")
    except mccd.ScenarioError as error:
        assert error.issues and str(error).startswith("fuzz.toml: ")
    else:
        assert scenario.start.shape == (scenario.num_clusters, 3, 2)


@pytest.mark.parametrize("nesting", ["a = " + "[" * 100_000, "a = " + "{b = " * 100_000])
def test_deeply_nested_toml_is_invalid_toml_not_a_recursion_error(nesting):
    # Found by tests/fuzz/fuzz_scenario.py: tomllib recurses once per level.
    with pytest.raises(mccd.ScenarioError, match="invalid TOML") as info:
        mccd.parse_scenario(nesting, "deep.toml")
    assert info.value.code == mccd.ErrorCode.TOML


@pytest.mark.parametrize("offset", [0.1, 1.1])
def test_a_goal_below_lambda_min_by_rounding_alone_says_so(offset):
    # Issue 26: the deformation bound is exact, so with lambda_min = 1 a translation whose coordinates
    # round (a grid at 0.1 + 10 k) leaves lambda1 a hair below 1. The message says why and what to do,
    # instead of "lambda1 = 1 < lambda_min = 1".
    data = tiny()
    cluster = data["cluster"][0]
    cluster["lambda_min"] = 1.0
    del cluster["delta"]
    data["grid"].update(x0=offset, y0=offset)
    for key in ("start", "goal"):
        cluster["leaders"][key] = [[x + offset, y + offset] for x, y in cluster["leaders"][key]]
    cluster["followers"]["positions"] = [[x + offset, y + offset] for x, y in cluster["followers"]["positions"]]
    with pytest.raises(mccd.ScenarioError) as info:
        mccd.scenario_from_dict(data)
    assert [i.code for i in info.value.issues] == [mccd.ErrorCode.GOAL_DEFORMATION]
    assert "a hair below lambda_min = 1.0" in str(info.value) and "rounding" in str(info.value)
    # On an exact grid the same translation is valid.
    exact = tiny()
    exact["cluster"][0]["lambda_min"] = 1.0
    del exact["cluster"][0]["delta"]
    mccd.scenario_from_dict(exact)
