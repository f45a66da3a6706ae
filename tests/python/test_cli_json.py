"""``--json`` on check, plan and verify: one JSON document on stdout (results and errors), the exit
codes of the plain commands, messages and warnings on stderr."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import mccd
from mccd.audit import CHECK_KINDS
from mccd.cli import main
from mccd.cli.json_output import CHECK_FORMAT, ERROR_FORMAT, PLAN_RESULT_FORMAT, VERIFY_FORMAT
from scenario_helpers import GOAL_A, SCENARIOS, START_A, shifted, tiny, tiny_with_pillar, write

CASE2 = SCENARIOS / "paper_case2.toml"


def _json(capsys, *argv) -> tuple[int, dict, str]:
    """Runs mccd; stdout must be exactly one JSON document."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    document = json.loads(out)  # the whole of stdout, nothing before or after
    assert document["exit_code"] == code
    return code, document, err


def _plan_file(tmp_path, configurations, name="plan.json", cost=None):
    waypoints = np.array([[c] for c in configurations], dtype=float)
    path = tmp_path / name
    plan_cost = mccd.plan_cost(waypoints) if cost is None else cost
    mccd.write_plan(path, mccd.Plan(waypoints=waypoints, scenario="tiny", cost=plan_cost))
    return path


def _assert_error(document, command, code, field=None):
    assert document["format"] == ERROR_FORMAT and document["command"] == command and document["exit_code"] == 2
    error = document["error"]
    assert error["code"] == code and error["field"] == field
    assert {"kind", "message", "cluster", "uav", "index", "source", "issues"} <= set(error)
    return error


# --------------------------------------------------------------------------------------------
# check


def test_check_json_reports_every_cluster(capsys):
    code, doc, err = _json(capsys, "check", CASE2, "--json")
    assert code == 0 and err == ""
    assert doc["format"] == CHECK_FORMAT
    scenario = mccd.load_scenario(CASE2)
    assert doc["scenario"] == {"name": "paper_case2", "source": str(CASE2), "hash": mccd.scenario_hash(scenario)}
    assert doc["grid"] == {"nx": 12, "ny": 12, "num_nodes": 144} and doc["nfz"] == ["rectangle", "triangle"]
    assert doc["airspace"] == {"xmin": 0.0, "xmax": 110.0, "ymin": 0.0, "ymax": 110.0, "z": 10.0}
    assert [c["name"] for c in doc["clusters"]] == ["cluster1", "cluster2"]
    for record, cluster in zip(doc["clusters"], scenario.clusters, strict=True):
        assert record["num_uavs"] == 18 and record["hurwitz"] is True and record["theorem3"]["stable"] is True
        assert record["margins"]["delta_max"] == pytest.approx(cluster.margins.delta_max)
    assert [c["margins"]["delta"] for c in doc["clusters"]] == [0.2472, 0.1198]  # the file's values
    assert [c["margins"]["lambda_min"] for c in doc["clusters"]] == [0.5, 0.5]
    assert doc["start_and_goal_certified"] is True


def test_check_json_without_followers_has_null_d_b(capsys, tmp_path):
    data = tiny()
    data["cluster"][0]["followers"] = {"positions": [], "in_neighbours": []}
    _, doc, _ = _json(capsys, "check", write(tmp_path, data), "--json")
    assert doc["clusters"][0]["margins"]["d_b"] is None  # infinite: no follower


def test_check_json_bad_scenario_is_an_error_document(capsys, tmp_path):
    data = tiny()
    data["cluster"][0]["leaders"]["goal"][2] = [55.0, 40.0]
    data["nfz"] = [{"name": "bow", "vertices": [[60.0, 60.0], [70.0, 70.0], [70.0, 60.0], [60.0, 70.0]]}]
    path = write(tmp_path, data, "bad.toml")
    code, doc, err = _json(capsys, "check", path, "--json")
    assert code == 2 and f"error: {path}: 2 errors" in err  # the message for people, on stderr
    error = _assert_error(doc, "check", "polygon-self-intersecting", "nfz[0].vertices[0]")
    assert error["kind"] == "ScenarioError" and error["source"] == str(path)
    issues = {i["path"]: i["code"] for i in error["issues"]}
    assert issues == {
        "nfz[0].vertices[0]": "polygon-self-intersecting",
        "cluster[0].leaders.goal[2]": "leader-off-grid",
    }


def test_check_json_missing_file(capsys, tmp_path):
    code, doc, _ = _json(capsys, "check", tmp_path / "nope.toml", "--json")
    error = _assert_error(doc, "check", "io")
    assert code == 2 and "cannot read the file" in error["message"]


def test_usage_error_with_json_is_an_error_document(capsys):
    code, doc, err = _json(capsys, "verify", "x.toml", "--json")
    error = _assert_error(doc, "verify", "invalid-argument")
    assert code == 2 and "the following arguments are required: --plan" in error["message"]
    assert "usage: mccd verify" in err
    code, doc, _ = _json(capsys, "plan", CASE2, "--out", "x.json", "--moves", "5", "--json")
    assert code == 2 and "invalid choice: 5" in _assert_error(doc, "plan", "invalid-argument")["message"]


def test_without_json_stdout_is_not_json(capsys):
    assert main(["check", str(CASE2)]) == 0
    out = capsys.readouterr().out
    with pytest.raises(json.JSONDecodeError):
        json.loads(out)


# --------------------------------------------------------------------------------------------
# plan


def test_plan_json_solved_writes_the_plan_it_describes(capsys, tmp_path):
    scenario = write(tmp_path, tiny_with_pillar())
    out = tmp_path / "plan.json"
    code, doc, err = _json(capsys, "plan", scenario, "--out", out, "--json")
    assert code == 0 and err == ""
    assert doc["format"] == PLAN_RESULT_FORMAT and doc["scenario"]["name"] == "tiny"
    record = doc["plan"]
    written = mccd.read_plan(out)
    assert record["status"] == "solved" and record["file"] == str(out)
    assert record["planner"] == "astar" and record["moves"] == 8 and record["refined"] is False
    assert record["cost"] == pytest.approx(written.cost) and record["steps"] == written.num_steps
    assert record["cost"] == pytest.approx(mccd.plan_cost(written.waypoints))
    assert record["lower_bound"] == written.lower_bound and record["gap"] == written.gap
    search = record["search"]  # the search's record, as the plan file holds it
    assert {k: v for k, v in search.items() if k not in ("cost_trace", "notes")} == mccd.plan_to_dict(written)["search"]
    assert search["cost_kind"] == "joint" and search["steps"] == written.num_steps and search["seed"] is None
    assert set(search["stats"]) == {name for name, _kind, _doc in mccd.PlanStats.FIELDS}
    assert record["diagnosis"] is None and record["diagnosis_reason"] is None
    assert search["cost_trace"][-1][1] == pytest.approx(record["cost"])


def test_plan_json_no_solution_exits_3_with_a_diagnosis(capsys, tmp_path):
    out = tmp_path / "plan.json"
    code, doc, _ = _json(capsys, "plan", SCENARIOS / "infeasible_walled_goal.toml", "--out", out, "--json")
    record = doc["plan"]
    assert code == 3 and record["status"] == "no_solution" and not out.exists()
    assert record["diagnosis_reason"] == "leader_unreachable" and record["diagnosis_cluster"] == 1
    assert "walled" in record["diagnosis"]
    assert record["cost"] is None and record["steps"] is None and record["file"] is None


def test_plan_json_limit_exits_4(capsys, tmp_path):
    out = tmp_path / "plan.json"
    code, doc, _ = _json(capsys, "plan", CASE2, "--out", out, "--max-expansions", "1", "--json")
    assert code == 4 and doc["plan"]["status"] == "expansion_limit" and not out.exists()


def test_plan_json_refusing_to_overwrite_the_scenario(capsys, tmp_path):
    scenario = write(tmp_path, tiny())
    before = scenario.read_bytes()
    code, doc, _ = _json(capsys, "plan", scenario, "--out", scenario, "--json")
    assert code == 2 and scenario.read_bytes() == before
    _assert_error(doc, "plan", "output-is-input", "out")


# --------------------------------------------------------------------------------------------
# verify


@pytest.fixture()
def pillar(tmp_path):
    return write(tmp_path, tiny_with_pillar(), "pillar.toml")


def test_verify_json_certified(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, shifted(up, 40.0, 0.0), GOAL_A])
    code, doc, err = _json(capsys, "verify", pillar, "--plan", plan, "--json")
    assert code == 0 and err == "" and doc["format"] == VERIFY_FORMAT and doc["valid"] is True
    v = doc["verification"]
    assert (
        v["certified"] is True
        and v["num_steps"] == 3
        and v["violations"] == []
        and v["cost"] == pytest.approx(3 * 40 * 3**0.5)
    )
    assert doc["plan"]["hash"] == mccd.plan_hash(mccd.read_plan(plan)) and doc["mode"] == "certified"
    assert doc["simulation"] is None and doc["audit"] is None


def test_verify_json_violation_has_step_kind_beta_and_margin(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, START_A, GOAL_A])
    code, doc, _ = _json(capsys, "verify", pillar, "--plan", plan, "--json")
    assert code == 1 and doc["valid"] is False and doc["verification"]["certified"] is False
    (violation,) = doc["verification"]["violations"]
    assert violation["kind"] == "nfz" and violation["step"] == 2 and violation["cluster"] == 0
    assert violation["other"] == 0 and 0 <= violation["beta"] <= 1 and violation["margin"] < 0
    assert violation["message"].startswith("step 2 (waypoint 2 -> 3): nfz condition for cluster 'a' and nfz 'pillar'")


def test_verify_json_paper_mode_misses_the_sweep(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, START_A, GOAL_A])
    code, doc, _ = _json(capsys, "verify", pillar, "--plan", plan, "--mode", "paper", "--json")
    assert code == 0 and doc["mode"] == "paper" and doc["valid"] is True


def test_verify_json_warnings_go_to_stderr_and_into_the_document(capsys, tmp_path, pillar):
    up = shifted(START_A, 0.0, 40.0)
    plan = _plan_file(tmp_path, [START_A, up, shifted(up, 40.0, 0.0), GOAL_A], cost=1.0)
    code, doc, err = _json(capsys, "verify", pillar, "--plan", plan, "--json")
    assert code == 0 and "warning: the plan reports cost 1" in err
    assert doc["verification"]["reported_cost"] == 1.0
    assert any("reports cost 1" in w for w in doc["warnings"])


def test_verify_json_with_a_simulation_audits_it(capsys, tmp_path):
    scenario = write(tmp_path, tiny())
    plan = _plan_file(tmp_path, [START_A, GOAL_A])
    sim = tmp_path / "sim.npz"
    assert main(["simulate", str(scenario), "--plan", str(plan), "--out", str(sim)]) == 0
    capsys.readouterr()
    code, doc, _ = _json(capsys, "verify", scenario, "--plan", plan, "--sim", sim, "--json")
    assert code == 0 and doc["valid"] is True
    assert doc["simulation"]["file"] == str(sim) and doc["simulation"]["plan_hash"] == doc["plan"]["hash"]
    audit = doc["audit"]
    assert audit["passed"] is True and [c["name"] for c in audit["clusters"]] == ["a"]
    kinds = [check["kind"] for check in audit["clusters"][0]["checks"]]
    assert kinds == [str(k) for k in CHECK_KINDS]


def test_verify_json_bad_plan_file(capsys, tmp_path, pillar):
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "mccd-plan/1", "waypoints": [[[[0, 0], [1, 0]]]]}')
    code, doc, _ = _json(capsys, "verify", pillar, "--plan", broken, "--json")
    error = _assert_error(doc, "verify", "plan-file", "waypoints[0][0]")
    assert code == 2 and error["kind"] == "PlanError" and "at least 3 items" in error["message"]


def test_json_commands_import_no_display_or_plotting_library(tmp_path):
    script = (
        "import contextlib, io, sys\n"
        "from mccd.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    codes = [main(['check', {str(CASE2)!r}, '--json']),\n"
        f"             main(['plan', {str(CASE2)!r}, '--out', {str(tmp_path / 'plan.json')!r}, '--json'])]\n"
        "heavy = ('tqdm', 'matplotlib', 'plotly', 'imageio')\n"
        "loaded = sorted(m for m in sys.modules if m.split('.')[0] in heavy or m.startswith('mccd.bench'))\n"
        "print([int(c) for c in codes], loaded)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=120)
    assert done.stdout.strip().splitlines()[-1] == "[0, 0] []"
