"""Messages that help (issue 26): what to try when a limit leaves no plan, OMPL's own terms,
the simulate stage's time under auto timing, units and meaning in the audit table, clusters
without followers, and where a cruise speed comes from."""

from __future__ import annotations

import json
import re
from types import SimpleNamespace

import numpy as np
import pytest

import mccd
from mccd._core import PlanStatus
from mccd.cli import main
from mccd.cli.printing import no_plan_hint
from mccd.tables import audit_notes, audit_rows, margins_rows
from scenario_helpers import GOAL_A, SCENARIOS, START_A, tiny, write

CASE2 = SCENARIOS / "paper_case2.toml"
needs_ompl = pytest.mark.skipif(not mccd.HAVE_OMPL, reason="this build has no OMPL")


def _cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _no_followers() -> dict:
    data = tiny()
    del data["cluster"][0]["followers"]
    return data


# --------------------------------------------------------------------------------------------
# A limit without a plan


def _ended(status: PlanStatus, seconds: float = 30.0) -> SimpleNamespace:
    """What no_plan_hint reads of a PlanResult."""
    return SimpleNamespace(has_plan=False, status=status, stats=SimpleNamespace(time_s=seconds))


def test_a_time_limit_without_a_plan_names_what_to_try():
    hint = no_plan_hint(_ended(PlanStatus.TIME_LIMIT), planner="astar", cost="joint", suboptimality=1.0, command="run")
    assert hint is not None and hint.startswith("hint: no plan within the time limit (30 s); try ")
    if mccd.HAVE_OMPL:
        assert "--planner ompl-rrtconnect" in hint and "ompl-bitstar" in hint
    assert "--suboptimality 1.5" in hint and "--time-limit" in hint and "planner.time_limit_s" in hint


def test_the_hint_names_only_what_fits():
    # OMPL optimises the joint cost only; a weighted A* gets a larger W; an OMPL planner no W
    summed = no_plan_hint(_ended(PlanStatus.TIME_LIMIT), planner="astar", cost="sum", suboptimality=1.0, command="plan")
    assert summed is not None and "ompl" not in summed and "--suboptimality 1.5" in summed
    weighted = no_plan_hint(
        _ended(PlanStatus.TIME_LIMIT), planner="astar", cost="joint", suboptimality=2, command="plan"
    )
    assert weighted is not None and "a larger --suboptimality than 2" in weighted
    if mccd.HAVE_OMPL:
        ompl = no_plan_hint(
            _ended(PlanStatus.TIME_LIMIT), planner="ompl-rrtstar", cost="joint", suboptimality=1.0, command="plan"
        )
        assert ompl is not None and "--planner ompl-rrtconnect" in ompl and "--suboptimality" not in ompl
    # mccd run has no --max-memory-mb: the scenario's key; mccd plan has both
    memory = _ended(PlanStatus.MEMORY_LIMIT)
    run = no_plan_hint(memory, planner="astar", cost="joint", suboptimality=1.0, command="run")
    plan = no_plan_hint(memory, planner="astar", cost="joint", suboptimality=1.0, command="plan")
    assert run is not None and "planner.max_memory_mb" in run and "--max-memory-mb" not in run
    assert plan is not None and "--max-memory-mb" in plan
    # no hint when there is a plan, or when no plan exists (a proof, not a limit)
    for status in (PlanStatus.SOLVED, PlanStatus.NO_SOLUTION):
        assert no_plan_hint(_ended(status), planner="astar", cost="joint", suboptimality=1.0, command="run") is None
    solved = SimpleNamespace(has_plan=True, status=PlanStatus.TIME_LIMIT, stats=SimpleNamespace(time_s=1.0))
    assert no_plan_hint(solved, planner="astar", cost="joint", suboptimality=1.0, command="run") is None


def test_plan_and_run_print_the_hint_when_a_limit_leaves_no_plan(capsys, tmp_path):
    code, out, err = _cli(capsys, "plan", CASE2, "--out", tmp_path / "p.json", "--max-expansions", "1")
    assert code == mccd.ExitCode.LIMIT and "hint: no plan within the expansion limit; try " in out
    assert "--max-expansions, or the scenario's planner.max_expansions" in out and "--suboptimality 1.5" in out
    code, _, err = _cli(capsys, "plan", CASE2, "--out", tmp_path / "p.json", "--max-expansions", "1", "--json")
    assert code == mccd.ExitCode.LIMIT and "hint: no plan within the expansion limit" in err
    data = tiny()
    data["planner"] = {"max_expansions": 1}
    code, out, _ = _cli(capsys, "run", write(tmp_path, data), "--out", tmp_path / "run", "--no-incumbents")
    assert code == mccd.ExitCode.LIMIT and "hint: no plan within the expansion limit" in out
    assert "(planner.max_expansions)" in out


# --------------------------------------------------------------------------------------------
# OMPL's terms


@needs_ompl
def test_an_ompl_run_reports_vertices_and_certificates(capsys, tmp_path):
    argv = ("run", write(tmp_path, tiny()), "--out", tmp_path / "run", "--planner", "ompl-rrtconnect", "--no-report")
    code, out, _ = _cli(capsys, *argv)
    assert code == 0
    line = next(x for x in out.splitlines() if x.startswith("plan: solved"))
    assert line.startswith("plan: solved (ompl-rrtconnect, seed 1): first plan at ")
    assert "graph vertices" in line and "segment and" in line and "configuration certificates" in line
    assert "expanded" not in line


# --------------------------------------------------------------------------------------------
# The simulate stage under auto timing


def test_auto_timing_counts_its_confirming_simulation_as_the_simulate_stage(capsys, tmp_path):
    argv = ("run", write(tmp_path, tiny()), "--out", tmp_path / "run", "--timing", "auto", "--no-report")
    code, out, _ = _cli(capsys, *argv)
    assert code == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    stages = summary["timings_s"]
    # the stage contains the simulation the core timed (it was ~1e-6 s: the lap of nothing)
    assert stages["simulate"] >= summary["simulation"]["wall_time_s"] > 0
    assert stages["timing"] + stages["simulate"] == pytest.approx(summary["timing"]["wall_time_s"], abs=0.01)
    printed = re.search(r"simulate (\d+\.\d+) s", out)
    assert printed is not None and float(printed.group(1)) == pytest.approx(stages["simulate"], abs=6e-4)


# --------------------------------------------------------------------------------------------
# The audit table


def _audit(data: dict) -> mccd.AuditResult:
    scenario = mccd.scenario_from_dict(data)
    return mccd.audit(mccd.simulate(scenario, np.array([[START_A], [GOAL_A]]), progress=False), scenario)


def test_audit_rows_give_their_unit_and_a_capped_distance_says_what_it_means():
    result = _audit(tiny())
    rows = {row[1]: row for row in audit_rows(result)}
    deviation = rows["deviation <= delta"]
    assert all(cell.endswith(" m") for cell in deviation[2:5]), deviation
    within = rows["UAV-UAV >= 2 eps"]  # far apart: capped at the simulation's distance cutoff
    check = next(c for c in result.checks if c.kind == mccd.AuditCheckKind.DISTANCE_WITHIN)
    assert check.capped
    assert within[2] == f">= {check.value:.4g} m" and within[3] == "1 m" and within[4] == f">= {check.margin:.4g} m"
    notes = audit_notes(result)
    assert any(n.startswith(f"'>= {check.value:.4g} m': the distance never fell below") for n in notes)
    assert any("barycentric coordinate" in n and "no unit" in n for n in notes)
    assert any(n.startswith("margin: ") for n in notes)
    assert f"margin >= {check.margin:.6g} m" in check.describe() and "distance cutoff" in check.describe()


def test_a_cluster_without_followers_says_no_followers():
    scenario = mccd.scenario_from_dict(_no_followers())
    row = margins_rows(scenario)[0]
    assert row[3] == "no followers" and row[7] == "no followers"  # d_b and A: not "inf", "yes (-inf)"
    assert "inf" not in " ".join(row)
    containment = next(r for r in audit_rows(_audit(_no_followers())) if r[1] == "in leading triangle")
    assert containment[2] == "no followers" and "inf" not in " ".join(containment)


def test_mccd_check_shows_no_followers(capsys, tmp_path):
    code, out, _ = _cli(capsys, "check", write(tmp_path, _no_followers()))
    assert code == 0 and "no followers" in out and "-inf" not in out and " inf " not in out


# --------------------------------------------------------------------------------------------
# A cruise speed


def test_speed_timing_without_a_cruise_speed_names_the_option(capsys, tmp_path):
    scenario = write(tmp_path, tiny())
    plan = tmp_path / "plan.json"
    mccd.write_plan(plan, mccd.Plan(np.array([[START_A], [GOAL_A]]), scenario="tiny"))
    for argv in (
        ("simulate", scenario, "--plan", plan, "--out", tmp_path / "s.npz", "--timing", "speed", "--force"),
        ("run", scenario, "--out", tmp_path / "run", "--timing", "speed", "--no-report"),
    ):
        code, _, err = _cli(capsys, *argv)
        assert code == mccd.ExitCode.BAD_INPUT, err
        assert "timing.cruise_speed: speed mode needs a cruise_speed (m/s): give one with --cruise-speed" in err
    # in the file itself, --cruise-speed cannot help (the file does not load): not named
    data = tiny()
    data["timing"] = {"mode": "speed"}
    code, _, err = _cli(capsys, "check", write(tmp_path, data, "speed.toml"))
    assert code == mccd.ExitCode.BAD_INPUT and "timing.cruise_speed" in err and "--cruise-speed" not in err
