"""``mccd run``, ``mccd simulate`` and ``mccd verify --sim``: files, exit codes, agreement, refusals."""

from __future__ import annotations

import json
import re
import tomllib

import numpy as np
import pytest
import tomli_w

import mccd
from mccd.cli import main
from scenario_helpers import GOAL_A, SCENARIOS, START_A, tiny, write

CASE2 = SCENARIOS / "paper_case2.toml"


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _short_steps(tmp_path, seconds: float = 3.0):
    data = tomllib.loads(CASE2.read_text())
    data["timing"]["step_duration"] = seconds
    path = tmp_path / "short.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    return path


def _deviations(text: str) -> list[float]:
    """The max deviations printed in the 'max deviation vs delta' line."""
    line = next(x for x in text.splitlines() if x.startswith("max deviation vs delta"))
    return [float(v) for v in re.findall(r"' ([0-9.eE+-]+) m <= delta", line)]


def test_run_paper_case2_writes_plan_sim_summary_and_report(capsys, tmp_path):
    out_dir = tmp_path / "out"
    code, out, err = _run(capsys, "run", CASE2, "--out", out_dir)
    assert code == 0, out + err
    assert err == ""
    for name in ("scenario.toml", "plan.json", "sim.npz", "summary.json", "report.html", "flight.html"):
        assert (out_dir / name).is_file()
    assert sorted(p.name for p in (out_dir / "figures").iterdir()) == sorted(
        f"{name}.{fmt}" for name in mccd.run_dir.FIGURE_NAMES for fmt in ("png", "svg")
    )
    assert f"-> {out_dir / 'report.html'}" in out
    for word in (
        "d_s",
        "Thm 3",
        "simulation audit",
        "deviation <= delta",
        "in leading triangle",
        "audit passed",
        "refined from astar's 9 step(s)",
    ):
        assert word in out
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["format"] == "mccd-run/2" and summary["status"] == "ok" and summary["exit_code"] == 0
    assert summary["scenario"]["name"] == "paper_case2"
    # Refined (the default of run): the grid plan's 9 steps merge into a few (2 or 3: which of the
    # equally cheap grid plans the A*'s tie-breaking returns decides).
    steps = summary["plan"]["steps"]
    assert summary["plan"]["status"] == "solved" and 2 <= steps <= 3
    assert f"certified: {steps} step(s)" in out
    assert summary["plan"]["cost"] == pytest.approx(summary["verification"]["cost"])
    assert summary["plan"]["refined"] is True and summary["plan"]["refinement"]["input_planner"] == "astar"
    search = summary["plan"]["search"]  # the A*'s own result, apart from the refined plan's
    assert search["cost"] == search["objective"] == pytest.approx(210.7107, abs=1e-4)  # the grid optimum
    assert search["steps"] == 9 and search["lower_bound"] == pytest.approx(search["cost"])
    assert summary["plan"]["lower_bound"] <= summary["plan"]["cost"] < search["cost"]
    assert 0 <= summary["plan"]["gap"] < 1e-3
    assert search["stats"]["expanded"] > 0
    assert not {"stats", "objective", "cost_kind", "planner_cost"} & set(summary["plan"])
    assert summary["verification"]["certified"] is True
    assert summary["audit"]["passed"] is True
    clusters = summary["audit"]["clusters"]
    assert [c["name"] for c in clusters] == ["cluster1", "cluster2"]
    assert [c["delta"] for c in clusters] == [0.2472, 0.1198]
    assert all(0 < c["max_deviation"] < c["delta"] for c in clusters)
    assert all(len(c["checks"]) == 5 and all(x["passed"] for x in c["checks"]) for c in clusters)
    assert summary["simulation"]["num_uavs"] == 36 and summary["simulation"]["dt"] == 0.02
    assert set(summary["timings_s"]) >= {"check", "plan", "simulate", "verify", "audit", "total", "figures", "report"}
    plan = mccd.read_plan(out_dir / "plan.json")
    sim = mccd.load_npz(out_dir / "sim.npz")
    assert sim.plan_hash == mccd.plan_hash(plan) == summary["simulation"]["plan_hash"]
    np.testing.assert_allclose(_deviations(out), [c["max_deviation"] for c in clusters], rtol=1e-3)


def test_simulate_then_verify_sim_agree_with_run(capsys, tmp_path):
    code, _, _ = _run(capsys, "run", CASE2, "--out", tmp_path / "run", "--no-report")
    assert code == 0
    plan = tmp_path / "run" / "plan.json"
    sim_path = tmp_path / "again.npz"
    code, out, err = _run(capsys, "simulate", CASE2, "--plan", plan, "--out", sim_path)
    assert code == 0 and err == "" and sim_path.is_file()
    steps = len(mccd.read_plan(plan).waypoints) - 1
    step_s = mccd.load_scenario(CASE2).spec.timing.step_duration
    assert f"simulated 36 UAVs for {steps * step_s:g} s" in out and "audit passed" in out
    simulated = _deviations(out)  # simulate audits the flight as verify --sim does
    code, out, err = _run(capsys, "verify", CASE2, "--plan", plan, "--sim", sim_path)
    assert code == 0 and err == "", out + err
    assert f"certified: {steps} step(s)" in out and "audit passed" in out
    # Deterministic: the separate simulation equals the run's, the printed audit equals the summary's.
    again, first = mccd.load_npz(sim_path), mccd.load_npz(tmp_path / "run" / "sim.npz")
    np.testing.assert_array_equal(again.max_deviation, first.max_deviation)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    np.testing.assert_allclose(_deviations(out), [c["max_deviation"] for c in summary["audit"]["clusters"]], rtol=1e-3)
    assert simulated == _deviations(out)


def test_short_steps_fail_the_audit_exit_1(capsys, tmp_path):
    scenario = _short_steps(tmp_path)
    code, out, err = _run(capsys, "run", scenario, "--out", tmp_path / "run", "--no-report", "--no-refine")
    assert code == 1, out + err
    assert "audit FAILED" in out and "certified: 9 step(s)" in out  # the plan itself is fine
    assert re.search(r"cluster 'cluster1': max deviation [0-9.]+ .*FAILED first at t = ", out)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "audit_failed" and summary["exit_code"] == 1
    assert all(c["max_deviation"] > c["delta"] for c in summary["audit"]["clusters"])
    # verify --sim reads the same verdict from the files.
    code, out, _ = _run(
        capsys, "verify", scenario, "--plan", tmp_path / "run" / "plan.json", "--sim", tmp_path / "run" / "sim.npz"
    )
    assert code == 1 and "audit FAILED" in out and "FAIL" in out


def test_verify_sim_of_another_plan_is_bad_input(capsys, tmp_path):
    code, _, _ = _run(capsys, "run", CASE2, "--out", tmp_path / "run", "--no-report")
    assert code == 0
    plan = mccd.read_plan(tmp_path / "run" / "plan.json")
    # The same start and goal through one more (certified) waypoint would be a different plan.
    other = mccd.Plan(waypoints=np.concatenate([plan.waypoints[:1], plan.waypoints]), scenario="paper_case2")
    mccd.write_plan(tmp_path / "other.json", other)
    code, _out, err = _run(
        capsys, "verify", CASE2, "--plan", tmp_path / "other.json", "--sim", tmp_path / "run" / "sim.npz"
    )
    assert code == 2 and "made from a different plan" in err
    code, _, err = _run(
        capsys, "verify", CASE2, "--plan", tmp_path / "run" / "plan.json", "--sim", tmp_path / "missing.npz"
    )
    assert code == 2 and "missing.npz" in err


def test_verify_sim_warns_when_the_scenario_changed(capsys, tmp_path):
    code, _, _ = _run(capsys, "run", CASE2, "--out", tmp_path / "run", "--no-report")
    assert code == 0
    changed = _short_steps(tmp_path, 20.0)  # rewritten, same content: same hash, no warning
    code, _, err = _run(
        capsys, "verify", changed, "--plan", tmp_path / "run" / "plan.json", "--sim", tmp_path / "run" / "sim.npz"
    )
    assert code == 0 and err == ""
    changed = _short_steps(tmp_path, 10.0)
    code, _, err = _run(
        capsys, "verify", changed, "--plan", tmp_path / "run" / "plan.json", "--sim", tmp_path / "run" / "sim.npz"
    )
    assert code == 0 and "changed since it was simulated" in err


def _tiny_plan(tmp_path):
    path = tmp_path / "plan.json"
    waypoints = np.array([[START_A], [GOAL_A]], dtype=float)
    mccd.write_plan(path, mccd.Plan(waypoints=waypoints, scenario="tiny", cost=mccd.plan_cost(waypoints)))
    return path


def test_unstable_cluster_refused_unless_force(capsys, tmp_path):
    data = tiny()
    data["controller"] = {"g1": 1.0, "g2": 1.0, "g3": 1.0, "g4": 1.0}
    scenario = write(tmp_path, data, "unstable.toml")
    plan = _tiny_plan(tmp_path)
    sim = tmp_path / "sim.npz"
    code, out, err = _run(capsys, "simulate", scenario, "--plan", plan, "--out", sim)
    assert code == 2 and out == "" and not sim.exists()
    assert "a: the closed loop is unstable by Theorem 3" in err and "use --force" in err
    # commands without --force say why and give no hint they cannot follow
    for command in (["check", scenario], ["plan", scenario, "--out", tmp_path / "p.json"]):
        code, _, err = _run(capsys, *command)
        assert code == 2 and "fail Theorem 3" in err and "--force" not in err
    code, out, err = _run(capsys, "simulate", scenario, "--plan", plan, "--out", sim, "--force")
    assert code == 1 and "audit FAILED" in out and sim.is_file() and mccd.load_npz(sim).forced
    code, out, err = _run(capsys, "verify", scenario, "--plan", plan, "--sim", sim)
    assert code == 1 and "audit FAILED" in out
    assert "forced past a stability refusal" in err and "fail Theorem 3" in err
    code, _, err = _run(capsys, "run", scenario, "--out", tmp_path / "run")
    assert code == 2 and "cluster 'a': the closed loop is unstable by Theorem 3" in err and "use --force" in err
    assert not (tmp_path / "run" / "plan.json").exists()  # refused before planning
    code, out, _ = _run(capsys, "run", scenario, "--out", tmp_path / "run", "--force", "--no-report")
    assert code == 1 and "audit FAILED" in out
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["simulation"]["forced"] is True


def test_dt_beyond_rk4_stability_is_refused_unless_force(capsys, tmp_path):
    scenario = write(tmp_path, tiny(), "tiny.toml")
    plan = _tiny_plan(tmp_path)
    code, _, err = _run(capsys, "simulate", scenario, "--plan", plan, "--out", tmp_path / "s.npz", "--dt", "0.1")
    assert code == 2 and "dt = 0.1 s is too large" in err and "use --force" in err
    code, out, _ = _run(
        capsys, "simulate", scenario, "--plan", plan, "--out", tmp_path / "s.npz", "--dt", "0.01", "--decimation", "20"
    )
    assert code == 0 and "2000 RK4 steps of 0.01 s" in out and "101 samples stored" in out


def test_run_exit_codes_for_no_plan_and_limits(capsys, tmp_path):
    data = tiny()
    data["nfz"] = [{"name": "wall", "vertices": [[44.0, 0.0], [46.0, 0.0], [46.0, 100.0], [44.0, 100.0]]}]
    walled = write(tmp_path, data, "walled.toml")
    code, out, _ = _run(capsys, "run", walled, "--out", tmp_path / "walled", "--no-report")
    assert code == 3 and "no plan" in out
    summary = json.loads((tmp_path / "walled" / "summary.json").read_text())
    assert summary["status"] == "no_solution" and summary["exit_code"] == 3 and "audit" not in summary
    assert not (tmp_path / "walled" / "plan.json").exists() and not (tmp_path / "walled" / "sim.npz").exists()
    code, _, _ = _run(
        capsys,
        "run",
        SCENARIOS / "paper_case1.toml",
        "--out",
        tmp_path / "limit",
        "--time-limit",
        "0.005",
        "--no-report",
    )
    assert code == 4
    assert json.loads((tmp_path / "limit" / "summary.json").read_text())["status"] == "time_limit"


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", str(CASE2), "--out", "x.npz"],
        ["simulate", str(CASE2), "--plan", "p.json"],
        ["run", str(CASE2)],
        ["run", str(CASE2), "--out", "d", "--decimation", "0"],
        ["run", str(CASE2), "--out", "d", "--dt", "-0.01"],
        ["run", str(CASE2), "--out", "d", "--moves", "6"],
        ["simulate", str(CASE2), "--plan", "/nonexistent.json", "--out", "x.npz"],
    ],
)
def test_bad_arguments_exit_2(capsys, argv):
    code, _, _ = _run(capsys, *argv)
    assert code == 2


def test_no_command_writes_over_its_own_input(capsys, tmp_path):
    """plan, simulate and run refuse (exit 2, before any work) an output that is one of their inputs,
    by any name; the inputs stay byte for byte as they were."""
    scenario = write(tmp_path, tiny())
    plan_path = tmp_path / "plan.json"
    assert _run(capsys, "plan", scenario, "--out", plan_path)[0] == 0
    (tmp_path / "alias.toml").symlink_to(scenario)
    (tmp_path / "hard.json").hardlink_to(plan_path)
    before = {p: p.read_bytes() for p in (scenario, plan_path)}
    attempts = [
        ("plan", scenario, "--out", scenario),
        ("plan", scenario, "--out", tmp_path / "alias.toml"),
        ("simulate", scenario, "--plan", plan_path, "--out", tmp_path / "hard.json"),
        ("simulate", scenario, "--plan", plan_path, "--out", scenario),
    ]
    for argv in attempts:
        code, out, err = _run(capsys, *argv)
        assert code == mccd.ExitCode.BAD_INPUT and "refusing to overwrite" in err, (argv, out, err)
        assert "solved" not in out and "hint" not in err  # refused before planning; --force does not apply
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "summary.json").write_bytes(scenario.read_bytes())
    code, _, err = _run(capsys, "run", run_dir / "summary.json", "--out", run_dir)
    assert code == mccd.ExitCode.BAD_INPUT and "refusing to overwrite" in err
    assert (run_dir / "summary.json").read_bytes() == scenario.read_bytes()
    assert not (run_dir / "plan.json").exists()
    assert {p: p.read_bytes() for p in (scenario, plan_path)} == before


def test_simulate_exits_1_when_the_flight_fails_its_audit(capsys, tmp_path):
    # issue 26: --timing speed --cruise-speed 20 on paper case 2 left delta ~40 times over, exit 0
    code, _, _ = _run(capsys, "plan", CASE2, "--out", tmp_path / "plan.json")
    assert code == 0
    sim = tmp_path / "fast.npz"
    argv = ["simulate", CASE2, "--plan", tmp_path / "plan.json", "--out", sim, "--timing", "speed", "--cruise-speed"]
    code, out, err = _run(capsys, *argv, "20")
    assert code == mccd.ExitCode.NOT_VALID and err == "", out + err
    assert "audit FAILED" in out and "deviation <= delta" in out and sim.is_file()  # written all the same
    deviations = _deviations(out)
    delta = [c.delta for c in mccd.load_scenario(CASE2).clusters]
    assert all(d > limit for d, limit in zip(deviations, delta, strict=True))
    code, verify_out, _ = _run(capsys, "verify", CASE2, "--plan", tmp_path / "plan.json", "--sim", sim)
    assert code == mccd.ExitCode.NOT_VALID and _deviations(verify_out) == deviations  # the same verdict
    code, out, err = _run(capsys, *argv, "20", "--no-audit")
    assert code == 0 and "not audited (--no-audit)" in out and "audit FAILED" not in out
    assert "cluster 'cluster1': max deviation" in out
