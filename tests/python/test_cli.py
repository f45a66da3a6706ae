"""The ``mccd`` command line: exit codes, messages on stderr, never a traceback."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import numpy as np
import pytest

import mccd
from mccd.cli import main
from scenario_helpers import GOAL_A, SCENARIOS, START_A, shifted, tiny, tiny_with_pillar, write


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _plan_file(tmp_path, configurations, name="plan.json"):
    path = tmp_path / name
    waypoints = np.array([[c] for c in configurations], dtype=float)
    mccd.write_plan(path, mccd.Plan(waypoints=waypoints, scenario="tiny", cost=mccd.plan_cost(waypoints)))
    return path


# --------------------------------------------------------------------------------------------
# check


@pytest.mark.parametrize("case", ["paper_case1", "paper_case2"])
def test_check_paper_scenarios(capsys, case):
    code, out, err = _run(capsys, "check", str(SCENARIOS / f"{case}.toml"))
    assert code == 0 and err == ""
    for word in (
        "cluster1",
        "cluster2",
        "d_s",
        "d_b",
        "delta_max",
        "lambda_min",
        "Hurwitz",
        "Thm 3",
        "0.2472",
        "0.1198",
        "0.5000",
        "stable",
        "18",
    ):
        assert word in out
    assert "start and goal configurations certified" in out


def test_check_bad_scenario_exits_2_with_located_errors(capsys, tmp_path):
    data = tiny()
    data["cluster"][0]["leaders"]["goal"][2] = [55.0, 40.0]
    data["cluster"][0]["eps"] = 0.5
    data["nfz"] = [{"name": "bow", "vertices": [[60.0, 60.0], [70.0, 70.0], [70.0, 60.0], [60.0, 70.0]]}]
    path = write(tmp_path, data, "bad.toml")
    code, out, err = _run(capsys, "check", str(path))
    assert code == 2 and out == ""
    assert f"{path}: cluster[0].leaders.goal[2]: " in err and "not on a grid node" in err
    assert f"{path}: nfz[0].vertices[0]: " in err and "self-intersecting" in err  # edges 1 and 3 meet


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "/nonexistent/x.toml"],
        ["check"],
        ["frobnicate"],
        ["verify", "x.toml"],
        ["generate-followers", "x.toml", "--count", "-3"],
    ],
    ids=["missing file", "no scenario", "unknown command", "no plan", "negative count"],
)
def test_bad_usage_exits_2(capsys, argv):
    code, _, err = _run(capsys, *argv)
    assert code == 2 and err


def test_help_exits_0(capsys):
    code, out, _ = _run(capsys, "--help")
    assert code == 0 and "check" in out and "verify" in out and "generate-followers" in out


@pytest.mark.parametrize(
    "command",
    ["check", "verify", "plan", "simulate", "run", "report", "animate", "new", "generate-followers", "sweep", "bench"],
)
def test_subcommand_help_documents_every_option(capsys, command):
    code, out, _ = _run(capsys, command, "--help")
    lines = out.splitlines()
    assert code == 0 and "  -h, --help" in out
    assert "(default: None)" not in out  # an unset default says what it falls back to instead
    for k, line in enumerate(lines):
        if line.startswith("  --") and len(line.split()) <= 2:  # an option with no help on its line ...
            assert lines[k + 1].startswith(" " * 10), f"{command}: {line.strip()} has no help"  # ... nor below


def test_package_surface():
    assert mccd.__version__ == "0.1.0"
    missing = [name for name in mccd.__all__ if not hasattr(mccd, name)]
    assert missing == []
    assert issubclass(mccd.ScenarioError, mccd.InvalidInputError) and issubclass(mccd.PlanError, ValueError)
    assert issubclass(mccd.NumericalError, RuntimeError) and issubclass(mccd.NotAvailableError, mccd.MccdError)


def test_python_dash_m(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "mccd", "check", str(SCENARIOS / "paper_case2.toml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0 and "cluster2" in result.stdout
    bad = write(tmp_path, {"name": "x"}, "x.toml")
    result = subprocess.run(
        [sys.executable, "-m", "mccd", "check", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr and "airspace: Field required" in result.stderr


# --------------------------------------------------------------------------------------------
# verify


@pytest.fixture()
def pillar(tmp_path):
    return write(tmp_path, tiny_with_pillar(), "pillar.toml")


def test_verify_certified_plan_exits_0(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, shifted(up, 40.0, 0.0), GOAL_A])
    code, out, err = _run(capsys, "verify", str(pillar), "--plan", str(plan))
    assert code == 0 and "certified: 3 step(s)" in out and err == ""


def test_verify_crossing_plan_exits_1_with_step_beta_margin(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, START_A, GOAL_A])
    code, out, _ = _run(capsys, "verify", str(pillar), "--plan", str(plan))
    assert code == 1
    assert "NOT certified: 1 violation(s) in 3 step(s)" in out
    line = next(line for line in out.splitlines() if "step 2" in line)
    assert "step 2 (waypoint 2 -> 3): nfz condition for cluster 'a' and nfz 'pillar'" in line
    assert "beta = " in line and "margin = -" in line


def test_verify_plan_not_ending_at_goal_exits_1(capsys, tmp_path, pillar):
    plan = _plan_file(tmp_path, [START_A, shifted(START_A, 0.0, 40.0)])
    code, out, _ = _run(capsys, "verify", str(pillar), "--plan", str(plan))
    assert code == 1 and "goal: the last waypoint is not the scenario's goal" in out


def test_verify_bad_plan_file_exits_2(capsys, tmp_path, pillar):
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "mccd-plan/1", "waypoints": [[[[0, 0], [1, 0]]]]}')
    code, out, err = _run(capsys, "verify", str(pillar), "--plan", str(broken))
    assert code == 2 and out == "" and f"{broken}: waypoints[0][0]: List should have at least 3 items" in err

    wrong_m = tmp_path / "two.json"
    mccd.write_plan(wrong_m, mccd.Plan(waypoints=np.zeros((2, 2, 3, 2))))
    code, _, err = _run(capsys, "verify", str(pillar), "--plan", str(wrong_m))
    assert code == 2 and "expected (K, 1, 3, 2)" in err


def test_verify_warns_about_a_wrong_reported_cost(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    path = tmp_path / "plan.json"
    waypoints = np.array([[c] for c in (START_A, up, shifted(up, 40.0, 0.0), GOAL_A)])
    mccd.write_plan(path, mccd.Plan(waypoints=waypoints, cost=1.0))
    code, _, err = _run(capsys, "verify", str(pillar), "--plan", str(path))
    assert code == 0 and "warning: the plan reports cost 1" in err


# --------------------------------------------------------------------------------------------
# generate-followers


def _two_cluster_file(tmp_path):
    data = tiny_with_pillar()
    data["description"] = "kept"
    data["timing"] = {"step_duration": [10.0, 20.0]}
    other = dict(
        data["cluster"][0],
        name="b",
        delta=0.3,
        leaders={"start": shifted(START_A, 0.0, 50.0), "goal": shifted(GOAL_A, 0.0, 50.0)},
    )
    other.pop("followers")
    data["cluster"].append(other)
    return write(tmp_path, data, "two.toml"), data


def test_generate_followers_rewrites_only_the_followers(capsys, tmp_path):
    path, before = _two_cluster_file(tmp_path)
    path.chmod(0o644)
    code, out, err = _run(capsys, "generate-followers", str(path), "--count", "6", "--seed", "5")
    assert code == 0 and err == "" and "wrote 6 follower(s) into every cluster (seed 5)" in out
    assert path.stat().st_mode & 0o777 == 0o644
    after = tomllib.loads(path.read_text())
    for key in ("name", "description", "seed", "airspace", "grid", "nfz", "timing"):
        assert after[key] == before[key]
    for new, old in zip(after["cluster"], before["cluster"], strict=True):
        assert {k: v for k, v in new.items() if k != "followers"} == {k: v for k, v in old.items() if k != "followers"}
        assert len(new["followers"]["positions"]) == 6 and len(new["followers"]["in_neighbours"]) == 6
    scenario = mccd.load_scenario(path)
    assert [c.num_uavs for c in scenario.clusters] == [9, 9]
    expected, _ = mccd.generate_followers(np.array(START_A), 6, 0.5, 5)
    np.testing.assert_array_equal(scenario.positions(0)[3:], expected)


def test_generate_followers_is_reproducible_and_selective(capsys, tmp_path):
    path, before = _two_cluster_file(tmp_path)
    assert _run(capsys, "generate-followers", str(path), "--count", "4", "--cluster", "b")[0] == 0
    first = path.read_bytes()
    after = tomllib.loads(first.decode())
    assert after["cluster"][0]["followers"] == before["cluster"][0]["followers"]  # untouched
    assert len(after["cluster"][1]["followers"]["positions"]) == 4
    assert _run(capsys, "generate-followers", str(path), "--count", "4", "--cluster", "b")[0] == 0
    assert path.read_bytes() == first  # same seed (the file's), same bytes


def test_generate_followers_unknown_cluster_exits_2(capsys, tmp_path):
    path, _ = _two_cluster_file(tmp_path)
    original = path.read_bytes()
    code, _, err = _run(capsys, "generate-followers", str(path), "--count", "4", "--cluster", "zzz")
    assert code == 2 and "no cluster named 'zzz'" in err
    assert path.read_bytes() == original


def test_generate_followers_keeps_the_file_when_the_result_is_invalid(capsys, tmp_path):
    data = tiny()
    data["cluster"][0]["leaders"]["goal"] = [[50.0, 10.0], [50.0, 40.0], [80.0, 10.0]]  # mirrored
    path = write(tmp_path, data)
    original = path.read_bytes()
    code, out, err = _run(capsys, "generate-followers", str(path), "--count", "3")
    assert code == 2 and out == "" and f"{path}: cluster[0].leaders.goal: " in err and "mirror image" in err
    assert path.read_bytes() == original


def test_generate_followers_on_a_schema_invalid_file_exits_2(capsys, tmp_path):
    data = tiny()
    data["cluster"][0]["eps"] = "big"
    path = write(tmp_path, data)
    code, _, err = _run(capsys, "generate-followers", str(path), "--count", "3")
    assert code == 2 and f"{path}: cluster[0].eps: Input should be a valid number" in err


# --------------------------------------------------------------------------------------------
# one source: exit codes, version, and what `mccd check` loads


def test_exit_code_table_is_spec_9():
    assert {code.name: code.value for code in mccd.ExitCode} == {
        "OK": 0,
        "NOT_VALID": 1,
        "BAD_INPUT": 2,
        "NO_SOLUTION": 3,
        "LIMIT": 4,
        "INTERRUPTED": 130,  # Ctrl-C (issue 12)
    }
    assert [mccd.RunStatus(s).exit_code for s in ("ok", "audit_failed", "no_solution", "memory_limit")] == [0, 1, 3, 4]


def test_version_comes_from_pyproject(capsys):
    project = tomllib.loads((SCENARIOS.parent / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert mccd.__version__ == project["version"]
    with pytest.raises(SystemExit):
        mccd.cli.app.parser().parse_args(["--version"])
    assert capsys.readouterr().out.strip() == f"mccd {project['version']}"


def test_check_does_not_import_the_benchmark():
    script = (
        "import sys\n"
        "from mccd.cli import main\n"
        f"code = main(['check', {str(SCENARIOS / 'paper_case2.toml')!r}])\n"
        "print(code, sorted(m for m in sys.modules if m.split('.')[:2] == ['mccd', 'bench']))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip().splitlines()[-1] == "0 []"


def test_check_and_run_without_report_import_no_plotting_library(tmp_path):
    heavy = ("matplotlib", "plotly", "jinja2")
    case, out = str(SCENARIOS / "paper_case2.toml"), str(tmp_path / "run")
    script = (
        "import sys\n"
        "from mccd.cli import main\n"
        f"codes = [int(main(['check', {case!r}])), int(main(['run', {case!r}, '--out', {out!r}, '--no-report']))]\n"
        f"print(codes, sorted(m for m in sys.modules if m.split('.')[0] in {heavy!r}))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip().splitlines()[-1] == "[0, 0] []"
    assert not (tmp_path / "run" / "report.html").exists()
