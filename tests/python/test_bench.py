"""mccd.bench: budgets read from cost traces, aggregation, the OMPL benchmark log, and a tiny benchmark."""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import asdict
from datetime import datetime

import numpy as np
import pytest

import mccd
from mccd.bench.arena_log import (
    PROGRESS_PROPERTIES,
    RUN_PROPERTIES,
    STATUS_ENUM,
    ArenaExperiment,
    progress_times,
    write_arena_log,
)
from mccd.bench.benchmark import run_benchmark
from mccd.bench.budgets import best_cost_at, read_at_budget
from mccd.bench.planners import astar_moves, base_planner, is_anytime, resolve_planners, variant
from mccd.bench.runs import RunRecord, RunSpec, budget_rows, build_runs
from mccd.bench.summary import reference_costs, summarize
from mccd.cli import main
from scenario_helpers import SCENARIOS

PAPER2 = SCENARIOS / "paper_case2.toml"

# --------------------------------------------------------------------------------------------
# budgets


def _read(trace, first, budget, *, run_budget=10.0, solved=True, cost=None):
    final = cost if cost is not None else (trace[-1][1] if trace else math.nan)
    return read_at_budget(
        run_budget_s=run_budget, solved=solved, cost=final, first_solution_s=first, cost_trace=trace, budget_s=budget
    )


def test_budget_without_a_solution_is_unsolved():
    value = _read([], math.nan, 1.0, solved=False)
    assert not value.solved and math.isnan(value.cost) and math.isnan(value.first_solution_s) and value.derived
    assert np.all(np.isinf(best_cost_at(np.zeros((0, 2)), [0.5, 1.0])))


def test_solution_exactly_at_the_budget_counts():
    trace = [[1.0, 50.0], [3.0, 40.0]]
    assert _read(trace, 1.0, 1.0).solved and _read(trace, 1.0, 1.0).cost == 50.0
    assert not _read(trace, 1.0, 0.999).solved


def test_improvement_after_the_budget_is_not_seen():
    trace = [[0.5, 60.0], [2.0, 40.0], [5.0, 30.0]]
    assert [_read(trace, 0.5, b).cost for b in (0.7, 2.0, 4.99)] == [60.0, 40.0, 40.0]
    assert best_cost_at(trace, [0.1, 0.5, 1.0, 5.0, 100.0]).tolist() == [math.inf, 60.0, 60.0, 30.0, 30.0]


def test_a_run_at_its_own_budget_gives_its_final_result():
    # The final cost stands even if the last improvement was logged a hair after the budget.
    value = _read([[0.5, 60.0], [10.001, 40.0]], 0.5, 10.0, cost=40.0)
    assert value.solved and value.cost == 40.0 and not value.derived
    unsolved = _read([], math.nan, 10.0, solved=False, cost=math.nan)
    assert not unsolved.solved and not unsolved.derived


def test_best_so_far_never_increases():
    assert best_cost_at([[1.0, 50.0], [2.0, 55.0]], [3.0]).tolist() == [50.0]


# --------------------------------------------------------------------------------------------
# the grid of runs and the aggregation


def test_grid_runs_anytime_planners_once_per_seed_at_the_largest_budget():
    specs = build_runs({"s": "s.toml"}, ["astar-8", "ompl-rrtstar", "ompl-rrtconnect"], [10.0, 1.0], 3)
    by = {p: [s for s in specs if s.planner == p] for p in ("astar-8", "ompl-rrtstar", "ompl-rrtconnect")}
    assert [(s.budget_s, s.seed, s.read_budgets) for s in by["astar-8"]] == [(1.0, None, (1.0,)), (10.0, None, (10.0,))]
    assert [(s.budget_s, s.seed, s.read_budgets) for s in by["ompl-rrtstar"]] == [
        (10.0, seed, (1.0, 10.0)) for seed in (1, 2, 3)
    ]
    assert len(by["ompl-rrtconnect"]) == 6 and {s.seed for s in by["ompl-rrtconnect"]} == {1, 2, 3}
    assert [s.run_id for s in specs] == list(range(len(specs)))


def _record(
    run_id, planner, budget, seed, read, *, cost=None, first=math.nan, trace=(), status=None, certified=True, **extra
):
    spec = RunSpec(run_id, "s", "s.toml", planner, budget, seed, tuple(read))
    solved = cost is not None
    return RunRecord(
        spec=spec,
        status=status or ("solved" if solved else "time_limit"),
        solved=solved,
        cost=cost if solved else math.nan,
        first_solution_s=first,
        time_s=budget,
        cost_trace=[list(row) for row in trace],
        certified=certified if solved else None,
        clusters=2,
        stats={"step_checks": 100 * (run_id + 1), "expanded": 1, "generated": 2},
        memory_mb=1.0 + run_id,
        planner_peak_mb=0.5,
        **extra,
    )


def _synthetic_records():
    return [
        _record(0, "astar-8", 1.0, None, [1.0], cost=100.0, first=0.2, trace=[(0.2, 100.0)]),
        _record(1, "astar-8", 10.0, None, [10.0], cost=100.0, first=0.3, trace=[(0.3, 100.0)]),
        _record(2, "ompl-rrtstar", 10.0, 1, [1.0, 10.0], cost=95.0, first=0.5, trace=[(0.5, 130.0), (4.0, 95.0)]),
        _record(3, "ompl-rrtstar", 10.0, 2, [1.0, 10.0], cost=110.0, first=2.0, trace=[(2.0, 120.0), (6.0, 110.0)]),
        _record(4, "ompl-rrtstar", 10.0, 3, [1.0, 10.0]),
        _record(5, "ompl-rrtstar", 10.0, 4, [1.0, 10.0], status="error", error="worker exited with code -11"),
        _record(
            6,
            "ompl-rrtconnect",
            10.0,
            1,
            [10.0],
            cost=105.0,
            first=0.01,
            trace=[(0.01, 140.0), (0.2, 105.0)],
            unsimplified_cost=140.0,
            certified=False,
            certification="step 3: clearance",
        ),
    ]


def test_rows_read_anytime_runs_at_every_budget():
    rows = [row for record in _synthetic_records() for row in budget_rows(record)]
    rrtstar_1s = [r for r in rows if r["planner"] == "ompl-rrtstar" and r["budget_s"] == 1.0]
    assert [(r["solved"], r["cost"], r["status"], r["derived"]) for r in rrtstar_1s[:3]] == [
        (True, 130.0, "solved", True),
        (False, rrtstar_1s[1]["cost"], "time_limit", True),
        (False, rrtstar_1s[2]["cost"], "time_limit", True),
    ]
    assert rrtstar_1s[3]["status"] == "error"
    assert all(r["step_checks"] is None and r["memory_mb"] is None for r in rrtstar_1s)  # of the whole run
    at_10 = [r for r in rows if r["planner"] == "ompl-rrtstar" and r["budget_s"] == 10.0]
    assert [r["cost"] for r in at_10[:2]] == [95.0, 110.0] and at_10[0]["step_checks"] == 300


def test_summary_medians_success_ratio_and_flags():
    rows = [row for record in _synthetic_records() for row in budget_rows(record)]
    assert reference_costs(rows) == {"s": 100.0}
    summary = {(s.planner, s.budget_s): s for s in summarize(rows)}
    assert list(summary) == [
        ("astar-8", 1.0),
        ("astar-8", 10.0),
        ("ompl-rrtstar", 1.0),
        ("ompl-rrtstar", 10.0),
        ("ompl-rrtconnect", 10.0),
    ]
    star = summary[("ompl-rrtstar", 10.0)]
    assert (star.runs, star.solved, star.success_rate, star.errors) == (4, 2, 0.5, 1)
    assert star.cost_median == pytest.approx(102.5) and star.cost_min == 95.0
    assert (star.cost_q25, star.cost_q75) == pytest.approx((98.75, 106.25))
    assert star.first_solution_median_s == pytest.approx(1.25)
    assert star.cost_ratio == pytest.approx(1.025)
    assert star.below_optimum and star.below_optimum_pct == pytest.approx(5.0)
    assert star.step_checks_median == pytest.approx(400.0) and not star.derived  # runs 2 and 3 (4 unsolved: 500)
    early = summary[("ompl-rrtstar", 1.0)]
    assert early.derived and (early.solved, early.cost_median, early.below_optimum) == (1, 130.0, False)
    assert early.step_checks_median is None and early.memory_median_mb is None
    connect = summary[("ompl-rrtconnect", 10.0)]
    assert connect.certification_failures == 1 and not connect.below_optimum
    astar = summary[("astar-8", 10.0)]
    assert astar.cost_ratio == 1.0 and not astar.below_optimum and astar.success_rate == 1.0


def test_overview_has_one_line_per_planner_with_each_budget():
    from mccd.bench.report import overview_table

    rows = [row for record in _synthetic_records() for row in budget_rows(record)]
    lines = overview_table(summarize(rows)).splitlines()
    body = {line.split(" | ")[1]: line for line in lines if line.startswith("| s |")}
    assert list(body) == ["astar-8", "ompl-rrtstar", "ompl-rrtconnect"]
    assert body["ompl-rrtstar"] == "| s | ompl-rrtstar | 1/4, 1.300 | 2/4, 1.025 | 95.00 (5.0 % below A*) |"
    assert body["ompl-rrtconnect"] == "| s | ompl-rrtconnect |  | 1/1, 1.050 | 105.00 |"


def test_summary_without_an_astar_solution_has_no_ratio():
    rows = budget_rows(_record(0, "astar-8", 1.0, None, [1.0], status="time_limit"))
    rows += budget_rows(_record(1, "ompl-rrtstar", 1.0, 1, [1.0], cost=50.0, first=0.1, trace=[(0.1, 50.0)]))
    star = summarize(rows)[1]
    assert star.reference_cost is None and star.cost_ratio is None and not star.below_optimum


# --------------------------------------------------------------------------------------------
# the OMPL benchmark log, read back by a parser that follows ompl_benchmark_statistics.py


def _value(text):
    return None if text in ("", "nan", "inf") else text


def _multiline(lines):
    assert next(lines).startswith("<<<|")
    body = []
    for line in lines:
        if line.startswith("|>>>"):
            return "\n".join(body)
        body.append(line)
    raise AssertionError("missing |>>>")


def parse_ompl_log(text):
    """The log as readBenchmarkLog reads it: experiment fields, enums, planners with runs and progress."""
    lines = iter(text.splitlines())
    version = next(lines).split()
    assert version[:2] == ["OMPL", "version"]
    exp = {"version": version[-1], "name": next(lines).split()[-1]}
    count, *rest = next(lines).split()
    assert rest == ["experiment", "properties"]
    for _ in range(int(count)):
        name_type, value = next(lines).split(" = ")
        *name, kind = name_type.split(" ")
        exp["".join(name).replace("-", "_")] = (value, kind)
    exp["host"] = next(lines).split()[-1]
    assert next(lines).startswith("Starting at ")
    exp["setup"], exp["cpuinfo"] = _multiline(lines), _multiline(lines)
    for key, words in (
        ("seed", ["is", "the", "random", "seed"]),
        ("timelimit", ["seconds", "per", "run"]),
        ("memorylimit", ["MB", "per", "run"]),
        ("runcount", ["runs", "per", "planner"]),
        ("totaltime", ["seconds", "spent", "to", "collect", "the", "data"]),
    ):
        tokens = next(lines).split()
        assert tokens[1:] == words
        exp[key] = float(tokens[0])
    tokens = next(lines).split()
    assert tokens[1:] == ["enum", "type"]
    enums = [next(lines).split("|") for _ in range(int(tokens[0]))]
    planners = {}
    for _ in range(int(next(lines).split()[0])):
        name = next(lines)
        common = [next(lines) for _ in range(int(next(lines).split()[0]))]
        properties = ["_".join(next(lines).split()[:-1]) for _ in range(int(next(lines).split()[0]))]
        runs = [[_value(x) for x in next(lines).split("; ")[:-1]] for _ in range(int(next(lines).split()[0]))]
        planner = {"common": common, "properties": properties, "runs": runs, "progress": None}
        line = next(lines).strip()
        if line != ".":
            names = ["_".join(next(lines).split()[:-1]) for _ in range(int(line.split()[0]))]
            series = [
                [[_value(x) for x in sample.split(",")[:-1]] for sample in next(lines).split(";")[:-1]]
                for _ in range(int(next(lines).split()[0]))
            ]
            planner["progress"] = {"properties": names, "runs": series}
            assert next(lines).strip() == "."
        planners[name] = planner
    assert next(lines, None) is None
    return exp, enums, planners


def test_arena_log_round_trips(tmp_path):
    records = _synthetic_records()
    experiment = ArenaExperiment(
        scenario="s",
        scenario_path="/x/s.toml",
        clusters=2,
        budgets=[1.0, 10.0],
        seeds=[1, 2, 3, 4],
        ompl_version="1.5.2",
        host="box",
        started=datetime.now(),
        setup="line one\nline two",
        cpu_info="cpu\n2 cores",
        memory_limit_mb=8192.0,
    )
    path = write_arena_log(tmp_path / "s.log", experiment, records)
    exp, enums, planners = parse_ompl_log(path.read_text())
    assert (exp["version"], exp["name"], exp["host"], exp["timelimit"], exp["runcount"]) == (
        "1.5.2",
        "mccd-s",
        "box",
        10.0,
        4,
    )
    assert exp["dimension"] == ("12", "INTEGER") and exp["budgets"] == ("1,10", "TEXT")
    assert exp["setup"] == "line one\nline two"
    assert enums == [["status", *STATUS_ENUM]]
    assert list(planners) == ["astar-8 [1 s]", "astar-8 [10 s]", "ompl-rrtstar", "ompl-rrtconnect [10 s]"]
    names = ["_".join(p.split()[:-1]) for p in sorted(RUN_PROPERTIES)]
    for planner in planners.values():
        assert planner["properties"] == names and all(len(run) == len(names) for run in planner["runs"])
        assert planner["progress"]["properties"] == ["_".join(p.split()[:-1]) for p in PROGRESS_PROPERTIES]
        assert len(planner["progress"]["runs"]) == len(planner["runs"])
    star = planners["ompl-rrtstar"]
    column = {name: [run[i] for run in star["runs"]] for i, name in enumerate(names)}
    assert [float(c) if c else None for c in column["best_cost"]] == [95.0, 110.0, None, None]
    assert column["solved"] == ["1", "1", "0", "0"] and column["seed"] == ["1", "2", "3", "4"]
    assert column["status"] == ["6", "6", "4", "7"] and column["mccd_status"][3] == "error"
    connect = planners["ompl-rrtconnect [10 s]"]["runs"][0]
    assert float(connect[names.index("solution_length")]) == 140.0
    assert float(connect[names.index("simplified_solution_length")]) == 105.0
    assert connect[names.index("certified")] == "0"
    first_run = star["progress"]["runs"][0]
    times = progress_times(10.0)
    assert [float(s[1]) for s in first_run] == times.tolist()
    expected = best_cost_at(records[2].cost_trace, times)
    assert [float(s[0]) if s[0] else math.inf for s in first_run] == expected.tolist()


# --------------------------------------------------------------------------------------------
# input validation


def test_bad_input_names_the_value(tmp_path):
    with pytest.raises(mccd.InvalidInputError, match=r"nope.toml"):
        run_benchmark([tmp_path / "nope.toml"], planners="astar-8", out=tmp_path)
    with pytest.raises(mccd.InvalidInputError, match="'dijkstra'"):
        run_benchmark([PAPER2], planners="dijkstra", out=tmp_path)
    with pytest.raises(mccd.InvalidInputError, match="-1"):
        run_benchmark([PAPER2], planners="astar-8", budgets=[1, -1], out=tmp_path)
    with pytest.raises(mccd.InvalidInputError, match="seeds = 0"):
        run_benchmark([PAPER2], planners="astar-8", seeds=0, out=tmp_path)
    with pytest.raises(mccd.InvalidInputError, match="jobs = 1000"):
        run_benchmark([PAPER2], planners="astar-8", jobs=1000, out=tmp_path)


def test_missing_ompl_planner_is_not_available(monkeypatch):
    monkeypatch.setattr(mccd.planning, "available_planners", lambda: ["astar"])
    with pytest.raises(mccd.NotAvailableError, match=r"ompl-bitstar.*available: astar-8, astar-4"):
        resolve_planners("astar,ompl-bitstar")
    # Without OMPL there is no PathSimplifier and no sampler to choose.
    assert resolve_planners("all") == ["astar-8", "astar-4", "astar-8+refine"]
    for name in ("astar-8+simplify", "ompl-rrtconnect+uniform"):
        with pytest.raises(mccd.NotAvailableError, match=rf"'{re.escape(name)}' is not available"):
            resolve_planners(name)


def test_variant_names():
    assert [base_planner(n) for n in ("astar-8+refine", "ompl-informed-rrtstar+uniform", "astar-4")] == [
        "astar-8",
        "ompl-informed-rrtstar",
        "astar-4",
    ]
    assert [variant(n) for n in ("astar-8+refine", "astar-8+simplify", "ompl-prmstar+uniform", "astar-8")] == [
        "refine",
        "simplify",
        "uniform",
        None,
    ]
    assert astar_moves("astar-8+refine") == 8 and astar_moves("ompl-prmstar+uniform") is None
    assert is_anytime("ompl-prmstar+uniform") and not is_anytime("astar-8+refine")
    for bad in ("astar-4+refine", "astar-8+uniform", "ompl-rrtstar+refine", "ompl-nope+uniform", "astar-8+"):
        with pytest.raises(mccd.InvalidInputError, match=rf"unknown planner '{re.escape(bad)}'"):
            resolve_planners(bad)
    if mccd.HAVE_OMPL:
        names = resolve_planners("all")
        assert names[:4] == ["astar-8", "astar-4", "astar-8+refine", "astar-8+simplify"]
        assert not any(n.endswith("+uniform") for n in names)
        assert resolve_planners("ompl-rrtconnect+uniform,ompl-rrtconnect") == [
            "ompl-rrtconnect+uniform",
            "ompl-rrtconnect",
        ]
        # Anytime planners run once per seed with the largest budget, whatever the sampler.
        specs = build_runs({"s": "s.toml"}, ["ompl-rrtstar+uniform", "astar-8+refine"], [1.0, 10.0], 2)
        assert [(s.planner, s.budget_s, s.read_budgets) for s in specs] == [
            ("ompl-rrtstar+uniform", 10.0, (1.0, 10.0)),
            ("ompl-rrtstar+uniform", 10.0, (1.0, 10.0)),
            ("astar-8+refine", 1.0, (1.0,)),
            ("astar-8+refine", 10.0, (10.0,)),
        ]


# --------------------------------------------------------------------------------------------
# a tiny benchmark, end to end


def _planners():
    if mccd.HAVE_OMPL:
        return ["astar-8", "astar-8+refine", "astar-8+simplify", "ompl-rrtconnect", "ompl-rrtconnect+uniform"]
    return ["astar-8", "astar-8+refine"]


@pytest.fixture(scope="module")
def tiny_benchmark(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    return out, run_benchmark(
        [PAPER2], planners=_planners(), budgets=[1, 0.3], seeds=2, jobs=1, out=out, progress=False
    )


def test_tiny_benchmark_writes_every_file(tiny_benchmark):
    out, result = tiny_benchmark
    names = {
        "runs.csv",
        "runs.json",
        "summary.csv",
        "summary.json",
        "summary.md",
        "cost_vs_time_paper_case2.png",
        "paper_case2.log",
    }
    assert {p.name for p in result.files} == names
    assert all((out / name).stat().st_size > 0 for name in names)
    with open(out / "runs.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == len(result.rows)
    runs = json.loads((out / "runs.json").read_text())
    assert runs["machine"]["cpu_count"] and "cpu_model" in runs["machine"] and "ompl_version" in runs["machine"]
    assert len(runs["records"]) == len(result.records)
    assert len(json.loads((out / "summary.json").read_text())["summary"]) == len(result.summary)
    assert "## paper_case2" in (out / "summary.md").read_text()
    _, _, planners = parse_ompl_log((out / "paper_case2.log").read_text())
    assert sum(len(p["runs"]) for p in planners.values()) == len(result.records)


def test_tiny_benchmark_rows_are_consistent(tiny_benchmark):
    _, result = tiny_benchmark
    astar = [r for r in result.rows if r["planner"] == "astar-8"]
    assert [r["budget_s"] for r in astar] == [0.3, 1.0]
    expected = mccd.plan(mccd.load_scenario(PAPER2), moves=8)
    assert all(r["solved"] and r["cost"] == expected.cost and r["certified"] for r in astar)
    assert all(r["status"] != "error" for r in result.rows)
    assert all(r["memory_mb"] >= 0 and r["core"] is not None for r in result.rows)
    summary = {(s.planner, s.budget_s): s for s in result.summary}
    assert summary[("astar-8", 1.0)].cost_ratio == 1.0


def test_tiny_benchmark_refinement_rows_shorten_the_astar_plan(tiny_benchmark):
    _, result = tiny_benchmark
    grid = mccd.plan(mccd.load_scenario(PAPER2), moves=8).cost
    names = [n for n in _planners() if n.startswith("astar-8+")]
    rows = [r for r in result.rows if r["planner"] in names]
    assert {r["planner"] for r in rows} == set(names) and len(rows) == 2 * len(names)
    for row in rows:
        # Certified by verify_plan in the worker, shorter than the grid optimum it started from
        # (paper_case2's A* plan is 10 % above its lower bound), timed with the A*.
        assert row["solved"] and row["certified"] and row["unsimplified_cost"] == grid
        assert row["cost"] < 0.95 * grid
        assert 0 < row["post_process_s"] <= row["time_s"]
    summary = {(s.planner, s.budget_s): s for s in result.summary}
    assert "s after the A* plan" in _notes_of(summary[("astar-8+refine", 1.0)])


def _notes_of(row):
    from mccd.bench.summary import markdown_table

    return markdown_table([row]).splitlines()[-1]


@pytest.mark.skipif(not mccd.HAVE_OMPL, reason="built without OMPL")
def test_tiny_benchmark_ompl_rows_are_certified(tiny_benchmark):
    _, result = tiny_benchmark
    for planner in ("ompl-rrtconnect", "ompl-rrtconnect+uniform"):
        ompl = [r for r in result.rows if r["planner"] == planner]
        assert len(ompl) == 4 and {r["seed"] for r in ompl} == {1, 2}
        assert all(r["certified"] for r in ompl if r["solved"])
        assert all(not r["derived"] for r in ompl)  # RRT-Connect runs for each budget
    # The sampler reaches the planner: same seed, different samples, different paths.
    by = {(r["planner"], r["seed"], r["budget_s"]): r["cost"] for r in result.rows}
    assert by[("ompl-rrtconnect", 1, 1.0)] != by[("ompl-rrtconnect+uniform", 1, 1.0)]


def test_cli_bench_exit_codes(tmp_path, capsys):
    code = main(
        [
            "bench",
            str(PAPER2),
            "--planners",
            "astar-8",
            "--budgets",
            "0.3",
            "--seeds",
            "1",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    out, _err = capsys.readouterr()
    assert code == 0 and "| astar-8 | 0.3 |" in out and (tmp_path / "summary.md").exists()
    assert main(["bench", str(PAPER2), "--budgets", "0,1", "--out", str(tmp_path)]) == 2
    assert "time budget 0.0 s" in capsys.readouterr().err
    assert main(["bench", str(tmp_path / "missing.toml"), "--out", str(tmp_path)]) == 2
    assert "missing.toml" in capsys.readouterr().err


def test_merge_combines_scenario_runs_and_refuses_mismatches(tmp_path, tiny_benchmark):
    from mccd.bench.merge import merge_results

    paper_dir, paper = tiny_benchmark
    channel_dir = tmp_path / "channel"
    channel = run_benchmark(
        [SCENARIOS / "narrow_channel.toml"],
        planners="astar-8",
        budgets=[1, 0.3],
        seeds=2,
        jobs=1,
        out=channel_dir,
        progress=False,
    )
    merged = merge_results([paper_dir, channel_dir], tmp_path / "merged")
    assert len(merged.records) == len(paper.records) + len(channel.records)
    assert [asdict(r) for r in merged.summary] == [asdict(r) for r in paper.summary + channel.summary]
    assert set(merged.meta["settings"]["scenarios"]) == {"paper_case2", "narrow_channel"}
    for name in ("summary.md", "runs.json", "cost_vs_time_narrow_channel.png", "paper_case2.log"):
        assert (tmp_path / "merged" / name).is_file()
    with pytest.raises(mccd.InvalidInputError, match="in two of the inputs"):
        merge_results([paper_dir, paper_dir], tmp_path / "twice")
    other = run_benchmark(
        [SCENARIOS / "narrow_channel.toml"],
        planners="astar-8",
        budgets=[2],
        seeds=1,
        jobs=1,
        out=tmp_path / "other",
        progress=False,
    )
    assert other.records
    with pytest.raises(mccd.InvalidInputError, match="budgets"):
        merge_results([paper_dir, tmp_path / "other"], tmp_path / "mixed")
    with pytest.raises(mccd.InvalidInputError, match=r"no runs.json"):
        merge_results([tmp_path], tmp_path / "none")


def test_merge_adds_a_planner_run_later_on_the_same_scenario(tmp_path, tiny_benchmark):
    from mccd.bench.merge import merge_results

    paper_dir, paper = tiny_benchmark
    assert "astar-4" not in {r.spec.planner for r in paper.records}
    later = run_benchmark(
        [PAPER2], planners="astar-4", budgets=[1, 0.3], seeds=1, jobs=1, out=tmp_path / "later", progress=False
    )
    merged = merge_results([paper_dir, tmp_path / "later"], tmp_path / "merged")
    rows = {(s.planner, s.budget_s): s for s in merged.summary}
    four = mccd.plan(mccd.load_scenario(PAPER2), moves=4).cost
    eight = mccd.plan(mccd.load_scenario(PAPER2), moves=8).cost
    # the later planner is measured against the A* optimum of the earlier input
    assert rows[("astar-4", 1.0)].cost_ratio == pytest.approx(four / eight)
    assert [s.planner for s in merged.summary][-2:] == ["astar-4", "astar-4"]
    assert len(merged.records) == len(paper.records) + len(later.records)
    with pytest.raises(mccd.InvalidInputError, match="'astar-4' on scenario 'paper_case2' is also in"):
        merge_results([paper_dir, tmp_path / "later", tmp_path / "later"], tmp_path / "twice")
    copy = tmp_path / "copy" / PAPER2.name
    copy.parent.mkdir()
    copy.write_text(PAPER2.read_text())
    run_benchmark(
        [copy], planners="astar-4", budgets=[1, 0.3], seeds=1, jobs=1, out=tmp_path / "elsewhere", progress=False
    )
    with pytest.raises(mccd.InvalidInputError, match=r"scenario 'paper_case2' is .* in an earlier input"):
        merge_results([paper_dir, tmp_path / "elsewhere"], tmp_path / "mixed")


def test_parallel_runs_on_dask_match_the_sequential_ones_each_on_its_own_core():
    """jobs = 2: the runs are Dask tasks, each worker owning one core; the records equal jobs = 1's."""
    from mccd.bench.dispatch import execute_runs
    from mccd.bench.fresh_process import usable_cores
    from mccd.bench.runs import RunSpec

    specs = [
        RunSpec(i, "paper_case2", str(PAPER2), f"astar-{moves}", budget, None, (budget,))
        for i, (moves, budget) in enumerate([(8, 20.0), (4, 20.0), (8, 10.0), (4, 10.0)])
    ]
    sequential = execute_runs(specs, jobs=1, progress=False)
    parallel = execute_runs(specs, jobs=2, progress=False)
    assert [r.spec.run_id for r in parallel] == [0, 1, 2, 3]  # in the specs' order
    assert [(r.status, r.cost, r.steps) for r in parallel] == [(r.status, r.cost, r.steps) for r in sequential]
    assert all(r.status == "solved" and not r.error for r in parallel)
    assert {r.core for r in parallel} == set(usable_cores(2))  # both cores used, never another
