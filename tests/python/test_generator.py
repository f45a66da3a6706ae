"""Random scenarios (``mccd new``, `mccd.generate_scenario`): every generated scenario passes the
loader's checks (what ``mccd check`` runs), an independent shapely/numpy oracle agrees with what they
promise, the same parameters give the same bytes, and requests that cannot be met fail at once with
a clear message."""

from __future__ import annotations

import itertools
import math
import pickle
import shlex
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

import mccd
from mccd.cli import main
from mccd.cli.app import parser as cli_parser
from mccd.generator import (
    MIN_ANGLE_DEG,
    GeneratorError,
    GeneratorParams,
    GoalShape,
    _layout,
    _shapes,
    generate_scenario,
    scenario_toml,
)
from scenario_helpers import REPO, SANITIZED

#: Seconds a request that cannot be met may take to say so (the core is several times slower under ASan).
FAIL_FAST_S = 20.0 if SANITIZED else 2.0

SHAPES = list(GoalShape)


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _seed_params(seed: int) -> GeneratorParams:
    """The 200-seed sweep: clusters 1..6, nfz 0..4, every goal shape, several lambda_min; followers
    (2 per cluster) on every tenth seed, whose layouts the cache shares."""
    return GeneratorParams(
        clusters=1 + seed % 6,
        nfz=seed % 5,
        size=(160.0, 150.0),
        seed=seed,
        goal_shape=SHAPES[seed % 3],
        lambda_min=(0.3, 0.5, 0.8, 1.0)[seed % 4],
        followers=2 if seed % 10 == 0 else 0,
    )


# --------------------------------------------------------------------------------------------
# The oracle: shapely and numpy, nothing of mccd's geometry


def _radii(scenario: mccd.Scenario) -> list[float]:
    """delta + eps of each cluster (the loader's margins: Theorem 1 is not the oracle's to redo)."""
    return [c.delta + c.eps for c in scenario.clusters]


def _oracle(spec: mccd.ScenarioSpec, radii: list[float], params: GeneratorParams) -> None:
    """What a generated scenario promises, checked without mccd's certifier."""
    width, height = params.size
    assert len(spec.cluster) == params.clusters and len(spec.nfz) == params.nfz
    assert (spec.airspace.xmin, spec.airspace.xmax, spec.airspace.ymin, spec.airspace.ymax) == (0, width, 0, height)
    assert spec.grid.dx == spec.grid.dy == params.spacing and spec.seed == params.seed
    starts, goals = [], []
    for cluster in spec.cluster:
        start, goal = np.array(cluster.leaders.start), np.array(cluster.leaders.goal)
        for leaders in (start, goal):  # grid nodes inside the airspace
            cells = leaders / params.spacing
            assert np.allclose(cells, np.round(cells), atol=1e-9, rtol=0)
            assert leaders.min() >= 0 and np.all(leaders.max(axis=0) <= [width, height])
        assert not np.array_equal(start, goal)
        assert len(cluster.followers.positions) == params.followers
        assert cluster.lambda_min == params.lambda_min and cluster.eps == params.eps
        # The goal is the start deformed within lambda_min, without a fold: singular values of
        # Q = D_goal D0^-1 by numpy's SVD (the certifier's tolerance, 1e-6 relative, allowed).
        d0 = np.column_stack([start[1] - start[0], start[2] - start[0]])
        q = np.column_stack([goal[1] - goal[0], goal[2] - goal[0]]) @ np.linalg.inv(d0)
        assert np.linalg.det(q) > 0
        assert np.linalg.svd(q, compute_uv=False).min() >= params.lambda_min * (1 - 1e-6)
        if params.goal_shape != GoalShape.DEFORMED:  # rigid: a rotation by a multiple of 90 degrees
            assert np.allclose(q, np.round(q), atol=1e-9) and np.allclose(q @ q.T, np.eye(2), atol=1e-9)
            if params.goal_shape == GoalShape.TRANSLATED:
                assert np.allclose(q, np.eye(2), atol=1e-9)
        # Followers strictly inside the start triangle (Theorem 1 keeps them there).
        triangle = Polygon(start)
        for follower in cluster.followers.positions:
            assert triangle.contains(Point(follower))
        starts.append(Polygon(start))
        goals.append(Polygon(goal))
    for triangles in (starts, goals):  # pairwise disjoint, with both clusters' clearance between them
        for (i, a), (j, b) in itertools.combinations(enumerate(triangles), 2):
            assert a.distance(b) >= radii[i] + radii[j] - 1e-9, (i, j)
    nfzs = [Polygon(nfz.vertices) for nfz in spec.nfz]
    for nfz in nfzs:
        assert nfz.is_valid and nfz.area > 0
        assert nfz.convex_hull.equals(nfz)  # convex
        assert nfz.bounds[0] >= 0 and nfz.bounds[1] >= 0 and nfz.bounds[2] <= width and nfz.bounds[3] <= height
        for k, triangle in enumerate(starts + goals):
            assert nfz.distance(triangle) >= radii[k % len(starts)] - 1e-9
    for a, b in itertools.combinations(nfzs, 2):
        assert a.disjoint(b)


# --------------------------------------------------------------------------------------------
# Generated scenarios pass the check


def test_200_seeds_pass_the_check_and_the_oracle():
    followers_seen = 0
    for seed in range(200):
        params = _seed_params(seed)
        scenario = generate_scenario(params)
        # What mccd check runs: the loader's every rule (it raises ScenarioError), on the written text.
        reloaded = mccd.parse_scenario(scenario_toml(scenario), f"seed{seed}.toml")
        assert reloaded.spec == scenario.spec
        _oracle(reloaded.spec, _radii(reloaded), params)
        followers_seen += params.followers > 0
    assert followers_seen == 20


def test_the_cli_writes_what_the_api_makes_and_mccd_check_accepts_it(tmp_path):
    """A fresh process (an empty layout cache, another hash seed) writes the API's bytes."""
    for seed, extra in ((3, []), (11, ["--followers", "2", "--goal-shape", "deformed"]), (40, ["--lambda-min", "0.8"])):
        out = tmp_path / f"s{seed}.toml"
        argv = ["new", "--clusters", "3", "--nfz", "2", "--size", "120,100", "--seed", str(seed), "--out", str(out)]
        made = subprocess.run(
            [sys.executable, "-m", "mccd", *argv, *extra], capture_output=True, text=True, timeout=120
        )
        assert made.returncode == 0, made.stderr
        assert f"wrote {out}" in made.stdout and "start and goal configurations certified" in made.stdout
        checked = subprocess.run(
            [sys.executable, "-m", "mccd", "check", str(out)], capture_output=True, text=True, timeout=120
        )
        assert checked.returncode == 0 and checked.stderr == "", checked.stderr
        args = cli_parser("new").parse_args(argv + extra)
        fields = {k: getattr(args, k) for k in GeneratorParams.model_fields if getattr(args, k, None) is not None}
        assert out.read_text(encoding="utf-8") == scenario_toml(generate_scenario(**fields))


# --------------------------------------------------------------------------------------------
# Determinism


def test_same_seed_same_bytes_and_different_seeds_differ(capsys, tmp_path):
    params = GeneratorParams(clusters=4, nfz=3, size=(120, 120), seed=5, followers=2, goal_shape="deformed")
    first = scenario_toml(generate_scenario(params))
    assert scenario_toml(generate_scenario(params)) == first
    files = []
    for k in range(2):
        path = tmp_path / f"run{k}.toml"
        argv = ["new", "--clusters", "4", "--nfz", "3", "--size", "120,120", "--seed", "5", "--followers", "2"]
        assert _run(capsys, *argv, "--goal-shape", "deformed", "--out", str(path))[0] == 0
        files.append(path.read_bytes())
    assert files[0] == files[1] == first.encode("utf-8")
    others = {scenario_toml(generate_scenario(params, seed=s)) for s in range(6, 12)}
    assert len(others) == 6 and first not in others


def test_the_description_holds_the_command_that_remakes_the_file(capsys, tmp_path):
    params = GeneratorParams(clusters=2, nfz=1, size=(90, 70), seed=9, lambda_min=0.7, delta=0.9, name="my run")
    text = scenario_toml(generate_scenario(params))
    description = tomllib.loads(text)["description"]
    command = description.split("`")[1]
    assert command == params.command_line() and "--delta 0.9" in command and "--name 'my run'" in command
    path = tmp_path / "again.toml"
    words = shlex.split(command)
    assert words[:2] == ["mccd", "new"]
    assert _run(capsys, *words[1:], "--out", str(path))[0] == 0
    assert path.read_text(encoding="utf-8") == text


def test_stdout_output_and_no_overwrite_without_force(capsys, tmp_path):
    argv = ["new", "--clusters", "2", "--nfz", "1", "--size", "80,80", "--seed", "1"]
    code, out, err = _run(capsys, *argv, "--out", "-")
    assert code == 0 and out == scenario_toml(generate_scenario(clusters=2, nfz=1, size=(80, 80), seed=1))
    assert "wrote scenario 'random_c2_nfz1_seed1' to stdout" in err and "<stdout>" in err
    path = tmp_path / "s.toml"
    path.write_text("keep me")
    code, out, err = _run(capsys, *argv, "--out", str(path))
    assert code == 2 and "exists" in err and "--force" in err and path.read_text() == "keep me"
    assert _run(capsys, *argv, "--out", str(path), "--force")[0] == 0
    assert mccd.load_scenario(path).name == "random_c2_nfz1_seed1"


# --------------------------------------------------------------------------------------------
# Requests that cannot be met, bad arguments


def test_an_impossible_request_fails_at_once_api_and_cli(capsys, tmp_path):
    started = time.perf_counter()
    with pytest.raises(GeneratorError, match=r"cannot place 50 clusters in a 50 x 50 m airspace: .*enlarge") as info:
        generate_scenario(clusters=50, nfz=0, size=(50, 50), seed=0)
    assert isinstance(info.value, ValueError) and info.value.field == "clusters"
    assert info.value.code == mccd.ErrorCode.OUT_OF_RANGE
    back = pickle.loads(pickle.dumps(info.value))  # it crosses to worker processes and back
    assert type(back) is GeneratorError and (str(back), back.field) == (str(info.value), "clusters")
    out = tmp_path / "never.toml"
    code, stdout, err = _run(
        capsys, "new", "--clusters", "50", "--nfz", "0", "--size", "50,50", "--seed", "0", "--out", str(out)
    )
    assert code == 2 and stdout == "" and not out.exists()
    assert err.count("\n") == 1 and err.startswith("error: cannot place 50 clusters in a 50 x 50 m airspace")
    assert time.perf_counter() - started < FAIL_FAST_S


def test_a_request_the_area_bound_lets_through_ends_after_bounded_attempts(capsys):
    # 5 triangles 20 m across with about 5 m of clearance each on a 6 x 6 node grid: the area bound
    # lets it through, every try ends with no room for the fifth, and the message says how far it got.
    for seed in range(3):
        started = time.perf_counter()
        with pytest.raises(GeneratorError, match=r"cluster 5 fits nowhere after trying all 16 grid positions") as info:
            generate_scenario(clusters=5, size=(50, 50), seed=seed)
        assert "only 4 fit (the best of 11 tries)" in str(info.value) and info.value.field == "clusters"
        assert time.perf_counter() - started < FAIL_FAST_S
    argv = ["new", "--clusters", "2", "--nfz", "30", "--size", "60,60", "--seed", "4", "--out", "-"]
    code, _, err = _run(capsys, *argv, "--max-attempts", "100", "--restarts", "1")
    assert code == 2 and "cannot place 30 no-fly zones" in err and "after 100 attempts only" in err
    assert "(the best of 2 tries)" in err
    with pytest.raises(GeneratorError, match=r"the no-fly zones cover at least \d+ m\^2") as info:
        generate_scenario(clusters=2, nfz=1000, size=(100, 100))
    assert info.value.field == "nfz"


def test_a_triangle_too_small_for_the_margins_is_a_clear_error():
    with pytest.raises(GeneratorError, match=r"satisfies Theorem 1 with 5 follower\(s\), lambda_min = 0.1") as info:
        generate_scenario(clusters=2, size=(60, 60), followers=5, lambda_min=0.1)
    assert info.value.field == "followers" and "fewer followers" in str(info.value)
    with pytest.raises(GeneratorError, match=r"a smaller delta"):
        generate_scenario(clusters=2, size=(60, 60), delta=6.0)


@pytest.mark.parametrize(
    ("fields", "field", "phrase"),
    [
        ({"clusters": 0}, "clusters", "greater than or equal to 1"),
        ({"nfz": -1}, "nfz", "greater than or equal to 0"),
        ({"size": (-5, 60)}, "size[0]", "greater than 0"),
        ({"size": ("60", 60)}, "size[0]", "valid number"),
        ({"size": (5, 60)}, "size", "fewer than one triangle"),
        ({"lambda_min": 0.0}, "lambda_min", "greater than 0"),
        ({"lambda_min": 1.5}, "lambda_min", "less than or equal to 1"),
        ({"followers": -1}, "followers", "greater than or equal to 0"),
        ({"clusters": True}, "clusters", "valid integer"),
        ({"nfz_size": (2, 1)}, "nfz_size", "low <= high"),
        ({"goal_shape": "spun"}, "goal_shape", "'translated', 'rotated' or 'deformed'"),
        ({"eps": float("nan")}, "eps", "finite number"),
        ({"colour": "red"}, "colour", "unknown generator parameter 'colour'"),
        ({"size": (1e6, 1e6), "spacing": 0.1}, "size", "per axis"),
    ],
)
def test_bad_parameters_are_named(fields, field, phrase):
    with pytest.raises(GeneratorError, match="invalid generator parameters") as info:
        generate_scenario(**{"clusters": 2, "size": (60, 60), **fields})
    assert info.value.field == field and phrase in str(info.value)
    assert info.value.code == mccd.ErrorCode.INVALID_ARGUMENT


@pytest.mark.parametrize(
    ("argv", "phrase"),
    [
        (["--clusters", "0"], "clusters: Input should be greater than or equal to 1"),
        (["--size", "abc"], "argument --size: must be two numbers separated by a comma"),
        (["--nfz", "-2"], "nfz: Input should be greater than or equal to 0"),
        (["--clusters", "two"], "argument --clusters: invalid int value: 'two'"),
        (["--goal-shape", "spun"], "argument --goal-shape: invalid choice"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(capsys, argv, phrase):
    base = {"--clusters": "2", "--nfz": "1", "--size": "80,80", "--seed": "0", "--out": "-"}
    base.update(dict(zip(argv[::2], argv[1::2], strict=True)))
    code, out, err = _run(capsys, "new", *itertools.chain.from_iterable(base.items()))
    assert code == 2 and out == "" and phrase in err


def test_seed_is_required_on_the_command_line(capsys):
    code, _, err = _run(capsys, "new", "--clusters", "2", "--nfz", "1", "--size", "80,80", "--out", "-")
    assert code == 2 and "--seed" in err


# --------------------------------------------------------------------------------------------
# Parameters, shapes, goals


def test_params_take_toml_values_and_overrides():
    params = GeneratorParams.model_validate(tomllib.loads('clusters = 3\nsize = [100, 80]\ngoal_shape = "translated"'))
    assert params.size == (100.0, 80.0) and params.goal_shape is GoalShape.TRANSLATED and params.nfz == 0
    with pytest.raises(Exception, match="frozen"):
        params.clusters = 4  # type: ignore[misc]
    moved = generate_scenario(params, seed=8, nfz=1)
    assert moved.seed == 8 and len(moved.nfzs) == 1 and moved.name == "random_c3_nfz1_seed8"
    assert scenario_toml(moved) == scenario_toml(generate_scenario(params.model_copy(update={"seed": 8, "nfz": 1})))


def test_every_shape_is_a_well_shaped_lattice_triangle_and_its_layout_keeps_the_margins():
    params = GeneratorParams(clusters=1, size=(100, 100), followers=2)
    shapes = _shapes(params.triangle_cells)
    assert len(shapes) == 96 and len({s.key for s in shapes}) == 4  # 4 classes for 2 cells
    reference = {}
    for shape in shapes:
        t = shape.offsets
        assert t.min(axis=0).tolist() == [0, 0] and t.max() == params.triangle_cells
        sides = [np.linalg.norm(t[(k + 1) % 3] - t[k]) for k in range(3)]
        for k in range(3):  # law of cosines, independently of the generator's angle test
            a, b, c = sides[k], sides[(k + 1) % 3], sides[(k + 2) % 3]
            assert math.degrees(math.acos((b * b + c * c - a * a) / (2 * b * c))) >= MIN_ANGLE_DEG - 1e-9
        key = np.array(shape.key).reshape(3, 2)
        assert np.array_equal((key + shape.shift) @ shape.matrix, t[list(shape.perm)])
        followers, in_neighbours = _layout(shape, params)
        positions = np.vstack([t * params.spacing, followers])
        weights = mccd.communication_weights(positions, in_neighbours - 1)  # inside their in-neighbours
        assert weights.hurwitz
        margins = mccd.compute_margins(positions, params.eps, params.lambda_min)
        first = reference.setdefault(shape.key, margins)
        assert margins.d_s == pytest.approx(first.d_s, abs=1e-12) and margins.d_b == pytest.approx(first.d_b, abs=1e-12)


def test_deformed_goals_deform_within_lambda_min():
    for lambda_min in (0.5, 1.0):
        scenario = generate_scenario(clusters=6, size=(200, 200), seed=2, goal_shape="deformed", lambda_min=lambda_min)
        stretches = [mccd.singular_values(mccd.affine_map(c.start, c.goal)[0]) for c in scenario.clusters]
        assert any(not np.allclose(s, 1.0) for s in stretches)  # not a rigid motion
        assert min(s[0] for s in stretches) >= lambda_min * (1 - 1e-6)  # at lambda_min = 1: stretched only
    squeezed = generate_scenario(clusters=6, size=(200, 200), seed=2, goal_shape="deformed", lambda_min=0.3)
    assert min(mccd.singular_values(mccd.affine_map(c.start, c.goal)[0])[0] for c in squeezed.clusters) < 0.9


def test_a_forged_overlap_is_refused_by_the_loader_and_by_the_oracle():
    """Negative control: the 200-seed test would see a generator that put two goals on each other."""
    params = GeneratorParams(clusters=2, size=(100, 100), seed=2, goal_shape="translated")
    scenario = generate_scenario(params)
    _oracle(scenario.spec, _radii(scenario), params)
    data = tomllib.loads(scenario_toml(scenario))
    goals = [np.array(c["leaders"]["goal"]) for c in data["cluster"]]
    data["cluster"][0]["leaders"]["goal"] = (goals[0] - goals[0].min(axis=0) + goals[1].min(axis=0)).tolist()
    with pytest.raises(mccd.ScenarioError, match="goal configuration violates the cluster_pair condition"):
        mccd.scenario_from_dict(data)
    with pytest.raises(AssertionError, match=r"\(0, 1\)"):
        _oracle(mccd.validate_spec(data), _radii(scenario), params)


def test_every_parameter_is_an_option_and_documented_with_its_default(capsys):
    code, out, _ = _run(capsys, "new", "--help")
    assert code == 0
    page = (REPO / "docs" / "scenario-format.md").read_text(encoding="utf-8")
    rows = {line.split(" | ")[0].strip("| `"): line for line in page.splitlines() if line.startswith("| `--")}
    for name, info in GeneratorParams.model_fields.items():
        flag = "--" + name.replace("_", "-")
        assert flag in out and flag in rows, flag
        default = info.default
        if info.is_required() or default is None or name == "name":
            continue
        shown = default.value if isinstance(default, GoalShape) else ",".join(f"{v:g}" for v in np.atleast_1d(default))
        assert f"`{shown}`" in rows[flag], (flag, shown)


# --------------------------------------------------------------------------------------------
# Generated scenarios plan


@pytest.mark.parametrize(
    ("clusters", "goal_shape", "seed"), [(1, "rotated", 1), (2, "translated", 0), (2, "rotated", 3)]
)
def test_small_generated_scenarios_are_solved(clusters, goal_shape, seed):
    scenario = generate_scenario(clusters=clusters, nfz=1, size=(80, 80), seed=seed, goal_shape=goal_shape)
    result = mccd.plan(scenario, moves=4, time_limit=20, progress=False)
    assert result.status == mccd.PlanStatus.SOLVED
    plan = mccd.plan_result_to_plan(scenario, result, moves=4)
    assert mccd.verify_plan(scenario, plan).valid
