"""mccd sweep: the sweep file, the Dask engine (local cluster and a real scheduler with real worker
processes), resumption, crashes, and the results it writes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.csv
import pyarrow.parquet
import pytest

import mccd
from mccd.sweep import SweepError, load_sweep, run_sweep
from mccd.sweep.results import POINTS_DIR, stored_rows
from mccd.sweep.run_point import CRASH_HOOK_ENV

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

#: Deterministic columns: what any two runs of the same point agree on.
STABLE = ("point_id", "index", "moves", "scenario.timing.step_duration", "status", "plan_cost", "expansions", "steps")


def sweep_file(tmp_path: Path, body: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(body, encoding="utf-8")
    return path


def tiny(tmp_path: Path, *, stop_after: str = "plan", extra_axes: str = "") -> Path:
    """Four quick points on paper case 2: moves x step duration."""
    return sweep_file(
        tmp_path,
        f"""
name = "tiny"
[base]
scenario = "{SCENARIOS / "paper_case2.toml"}"
[axes]
moves = [4, 8]
"scenario.timing.step_duration" = [20.0, 30.0]
{extra_axes}
[run]
stop_after = "{stop_after}"
time_limit_s = 20
max_memory_mb = 2048
""",
    )


def stable(rows: list[dict]) -> list[tuple]:
    return [tuple(r.get(c) for c in STABLE) for r in rows]


# ------------------------------------------------------------------------------------- sweep file


def test_a_bad_sweep_file_lists_every_error_with_its_field(tmp_path: Path) -> None:
    path = sweep_file(
        tmp_path,
        """
name = ""
[base]
[axes]
moves = [4, 8]
speed = [1, 2]
"scenario.timing.no_such_field" = [1.0]
"scenario.cluster" = [1]
"generate.clusters" = [1, 2]
[run]
stop_after = "fly"
""",
    )
    with pytest.raises(SweepError) as info:
        load_sweep(path)
    message = str(info.value)
    assert str(path) in message
    for expected in (
        "name",
        "base",
        "stop_after",
        "axis 'speed' is not a run option",
        "'no_such_field' is not a field of the scenario format",
        "axis 'scenario.cluster' names a whole table",
        "axis 'generate.clusters' sets a generator parameter, but the base is a scenario file",
    ):
        assert expected in message, expected
    assert len(info.value.issues) >= 7
    assert isinstance(info.value, ValueError)  # an InvalidInputError: mccd.MccdError and ValueError


def test_axes_and_points_are_exclusive_and_the_product_is_bounded(tmp_path: Path) -> None:
    base = f'name = "x"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n'
    both = sweep_file(tmp_path, base + "[axes]\nmoves = [4]\n[[points]]\nmoves = 8\n")
    with pytest.raises(SweepError, match="not both"):
        load_sweep(both)
    huge = sweep_file(
        tmp_path,
        f'name = "x"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n[axes]\n'
        '"scenario.seed" = {stop = 1000}\n"scenario.timing.step_duration" = {start = 1, stop = 1000}\n',
        "huge.toml",
    )
    with pytest.raises(SweepError, match="more than the 100000 allowed"):
        load_sweep(huge)


@pytest.mark.parametrize(
    ("axes", "expected"),
    [
        ("moves = [8, 8]", "points 0 and 1 are the same"),
        ('moves = [8, "eight"]', "axis 'moves' mixes value types"),
        ('"scenario.seed" = {start = 5, stop = 5}', "holds no value"),
        ('moves = [8]\n"scenario.planner.moves" = [4]', "set the same thing"),
        ('"scenario.seed" = {stop = 1000000000000}', "more than the 100000 allowed"),  # counted, not listed
    ],
)
def test_points_that_cannot_be_told_apart_or_typed_are_refused(tmp_path: Path, axes: str, expected: str) -> None:
    path = sweep_file(tmp_path, f'name = "x"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n[axes]\n{axes}\n')
    with pytest.raises(SweepError, match=expected):
        load_sweep(path)


def test_the_points_are_the_product_in_order_or_the_explicit_list(tmp_path: Path) -> None:
    spec = load_sweep(tiny(tmp_path))
    assert spec.point_values() == [
        {"moves": 4, "scenario.timing.step_duration": 20.0},
        {"moves": 4, "scenario.timing.step_duration": 30.0},
        {"moves": 8, "scenario.timing.step_duration": 20.0},
        {"moves": 8, "scenario.timing.step_duration": 30.0},
    ]
    listed = sweep_file(
        tmp_path,
        f'name = "x"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n'
        '[[points]]\nmoves = 8\n[[points]]\nmoves = 4\n"scenario.seed" = 3\n',
        "listed.toml",
    )
    spec = load_sweep(listed)
    assert spec.point_values() == [{"moves": 8}, {"moves": 4, "scenario.seed": 3}]
    assert spec.axis_names() == ["moves", "scenario.seed"]


# ------------------------------------------------------------------------------------- engine


def test_a_local_sweep_writes_every_row_the_tables_and_the_summary(tmp_path: Path) -> None:
    out = tmp_path / "out"
    outcome = run_sweep(tiny(tmp_path), out, workers=2, progress=False)
    assert (outcome.ran, outcome.skipped, outcome.workers) == (4, 0, 2)
    assert [r["status"] for r in outcome.rows] == ["ok"] * 4
    by_moves = {r["moves"]: r for r in outcome.rows}
    assert by_moves[4]["plan_cost"] > by_moves[8]["plan_cost"] > 0  # the 8-move lattice holds the 4-move plans
    for r in outcome.rows:  # plan only: the final plan is the A*'s, optimal on its lattice
        assert r["refined"] is False and r["steps"] == r["search_steps"]
        assert r["search_lower_bound"] == pytest.approx(r["search_objective"]) == pytest.approx(r["plan_cost"])
        assert r["search_gap"] == pytest.approx(0.0, abs=1e-12)
        assert r["lower_bound"] == pytest.approx(190.2704, abs=1e-4)  # the continuous bound
        assert r["lower_bound"] <= r["plan_cost"]
        assert r["gap"] == pytest.approx(r["plan_cost"] / r["lower_bound"] - 1)
    table = pyarrow.parquet.read_table(out / "results.parquet").to_pylist()
    assert stable(table) == stable(outcome.rows)
    csv = pyarrow.csv.read_csv(out / "results.csv").to_pylist()
    assert [r["point_id"] for r in csv] == [r["point_id"] for r in outcome.rows]
    summary = (out / "summary.md").read_text(encoding="utf-8")
    assert "| ok | 4 |" in summary and "## Against moves" in summary
    assert (out / "plots" / "moves.png").stat().st_size > 1000
    manifest = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    assert [p["point_id"] for p in manifest["points"]] == [r["point_id"] for r in outcome.rows]


def test_the_audit_stage_flies_each_point_and_records_the_deviation(tmp_path: Path) -> None:
    path = sweep_file(
        tmp_path,
        f"""
name = "fly"
[base]
scenario = "{SCENARIOS / "paper_case2.toml"}"
[[points]]
moves = 8
[run]
stop_after = "audit"
""",
    )
    outcome = run_sweep(path, tmp_path / "out", workers=1, progress=False)
    (flown,) = outcome.rows
    assert flown["status"] == "ok" and flown["certified"] is True and flown["audit_passed"] is True
    assert len(flown["deviation_ratios"]) == 2
    assert 0 < flown["max_deviation_ratio"] == max(flown["deviation_ratios"]) < 1
    assert (Path(flown["run_dir"]) / "sim.npz").is_file()
    assert Path(flown["run_dir"]).is_absolute()


def test_every_row_is_read_from_the_final_plan_and_its_bound_is_below_its_cost(tmp_path: Path) -> None:
    """Issue 26: paper case 2 x {astar, ompl-rrtconnect} x delta {0.1, 0.2}, flown. The A* rows gave
    the refined plan's cost beside the lattice plan's bound (210.71 > 190.27), gap and steps; the
    OMPL rows no bound at all. Now every row is its flown plan.json, and in every row, for every
    planner and cost, each bound is at most the cost it bounds."""
    points = [
        *(
            f'[[points]]\nplanner = "{planner}"\n"scenario.cluster.delta" = {delta}\ncost = "joint"\n'
            for planner in ("astar", "ompl-rrtconnect")
            for delta in (0.1, 0.2)
        ),
        '[[points]]\nplanner = "astar"\n"scenario.cluster.delta" = 0.1\ncost = "sum"\n',
    ]
    path = sweep_file(
        tmp_path,
        f"""
name = "final_plans"
[base]
scenario = "{SCENARIOS / "paper_case2.toml"}"
{"".join(points)}
[run]
stop_after = "audit"
time_limit_s = 10
""",
    )
    outcome = run_sweep(path, tmp_path / "out", workers=1, progress=False)
    table = pyarrow.csv.read_csv(tmp_path / "out" / "results.csv").to_pylist()
    assert [r["status"] for r in table] == ["ok"] * 5, [r["message"] for r in table]
    for row in table:
        plan = mccd.read_plan(Path(row["run_dir"]) / "plan.json")  # the plan that flew
        assert plan.search is not None
        assert row["plan_cost"] == pytest.approx(plan.cost, rel=1e-12) and row["steps"] == plan.num_steps
        assert row["lower_bound"] == pytest.approx(plan.lower_bound, rel=1e-12)
        assert row["gap"] == pytest.approx(plan.gap, rel=1e-9, abs=1e-15) and row["refined"] == plan.refined
        assert row["lower_bound"] <= row["plan_cost"]  # the continuous bound bounds every certified plan
        assert row["search_steps"] == plan.search.steps and row["search_objective"] == pytest.approx(
            plan.search.objective
        )
        if row["search_lower_bound"] is not None:  # the search's own bound, in its own cost
            assert row["search_lower_bound"] <= row["search_objective"] * (1 + 1e-12)
    by = {(r["planner"], r["scenario.cluster.delta"], r["cost"]): r for r in table}
    astar = by[("astar", 0.1, "joint")]  # the reported case: refined to 2 steps from the lattice's 9
    assert astar["refined"] is True and astar["steps"] == 2 and astar["search_steps"] == 9
    assert astar["search_lower_bound"] == pytest.approx(210.7107, abs=1e-4)  # of the lattice, not of this plan
    assert astar["search_lower_bound"] > astar["plan_cost"]
    assert astar["lower_bound"] == pytest.approx(190.2678, abs=1e-4) and 0 <= astar["gap"] < 1e-4
    for delta in (0.1, 0.2):
        ompl = by[("ompl-rrtconnect", delta, "joint")]
        assert ompl["lower_bound"] is not None and ompl["gap"] is not None  # from its plan file
        assert ompl["search_lower_bound"] is None and ompl["search_gap"] is None  # a sampling planner proves none
    summed = by[("astar", 0.1, "sum")]  # not refined: the sum-cost plan flies; its bound is on the sum cost
    assert summed["refined"] is False and summed["steps"] == summed["search_steps"]
    assert summed["search_objective"] > summed["plan_cost"]  # the sum cost is at least the joint cost
    assert outcome.rows[0]["point_id"] == table[0]["point_id"]


def test_a_generated_base_with_list_values_and_an_impossible_point(tmp_path: Path) -> None:
    """generate.size takes lists (JSON text in the tables); 40 clusters in 100 m x 100 m cannot be
    placed: that point is bad_input, the others run."""
    path = sweep_file(
        tmp_path,
        """
name = "generated"
[base.generate]
nfz = 0
[axes]
"generate.clusters" = [1, 40]
"generate.size" = [[100.0, 100.0], [120.0, 120.0]]
moves = [8]
[run]
stop_after = "plan"
time_limit_s = 20
""",
    )
    outcome = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    statuses = {(r["generate.clusters"], tuple(r["generate.size"])): r["status"] for r in outcome.rows}
    assert statuses == {(1, (100.0, 100.0)): "ok", (1, (120.0, 120.0)): "ok"} | {
        (40, (100.0, 100.0)): "bad_input",
        (40, (120.0, 120.0)): "bad_input",
    }
    assert all("cannot place 40 clusters" in r["message"] for r in outcome.rows if r["status"] == "bad_input")
    csv = pyarrow.csv.read_csv(tmp_path / "out" / "results.csv").to_pylist()
    assert [json.loads(r["generate.size"]) for r in csv] == [r["generate.size"] for r in outcome.rows]
    summary = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert "## Against generate.size" in summary and "[120.0, 120.0]" in summary


def test_values_the_schema_refuses_are_reported_before_anything_runs(tmp_path: Path) -> None:
    bad_value = sweep_file(
        tmp_path,
        f'name = "x"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n[axes]\n'
        '"scenario.timing.step_duration" = [20.0, -1.0]\n"scenario.cluster.eps" = [0.5, 0.0]\n',
    )
    with pytest.raises(SweepError) as info:
        run_sweep(bad_value, tmp_path / "out", progress=False)
    paths = sorted(i.path for i in info.value.issues)
    assert paths == ["axes.scenario.cluster.eps", "axes.scenario.timing.step_duration"]
    assert not (tmp_path / "out").exists()  # refused before anything was written
    bad_params = sweep_file(
        tmp_path,
        '[base.generate]\nsize = [100.0, 100.0]\n[axes]\n"generate.clusters" = [1, 0]\n',
        "params.toml",
    )
    bad_params.write_text('name = "x"\n' + bad_params.read_text())
    with pytest.raises(SweepError, match=r"points\[1\].*clusters"):
        run_sweep(bad_params, tmp_path / "out2", progress=False)


def test_an_axis_time_limit_is_not_overridden_by_the_run_table(tmp_path: Path) -> None:
    path = sweep_file(
        tmp_path,
        f"""
name = "limits"
[base]
scenario = "{SCENARIOS / "paper_case1.toml"}"
[axes]
"scenario.planner.time_limit_s" = [0.3]
moves = [4]
[run]
stop_after = "plan"
time_limit_s = 60
""",
    )
    (row,) = run_sweep(path, tmp_path / "out", workers=1, progress=False).rows
    assert row["status"] == "time_limit" and row["plan_time_s"] < 5  # 0.3 s, not the run table's 60 s


def test_a_segfaulting_point_is_recorded_and_the_sweep_completes(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv(CRASH_HOOK_ENV, "1")  # the workers inherit it: point 1 dies of SIGSEGV
    outcome = run_sweep(tiny(tmp_path), tmp_path / "out", workers=2, progress=False)
    assert [r["status"] for r in outcome.rows] == ["ok", "crashed", "ok", "ok"]
    assert "died" in outcome.rows[1]["message"]
    assert outcome.rows[1]["moves"] == 4  # the crashed row keeps its axis values
    assert outcome.failed == 1


def test_a_rerun_skips_the_stored_points_and_an_edit_reruns_them(tmp_path: Path) -> None:
    path, out = tiny(tmp_path), tmp_path / "out"
    first = run_sweep(path, out, workers=1, progress=False)
    files = sorted((out / POINTS_DIR).glob("*.json"))
    assert len(files) >= 2  # the first task holds one point; the next ones are batched
    lost = len(json.loads(files[-1].read_text())["rows"])
    files[-1].unlink()  # as if that task never finished
    again = run_sweep(path, out, workers=1, progress=False)
    assert (again.ran, again.skipped) == (lost, 4 - lost)
    assert stable(again.rows) == stable(first.rows)
    # Reordering an axis moves the stored points: they keep their results, at their new index.
    path.write_text(path.read_text().replace("moves = [4, 8]", "moves = [8, 4]"))
    moved = run_sweep(path, out, workers=1, progress=False)
    assert (moved.ran, moved.skipped) == (0, 4)
    assert [(r["index"], r["moves"]) for r in moved.rows] == [(0, 8), (1, 8), (2, 4), (3, 4)]
    table = pyarrow.parquet.read_table(out / "results.parquet").to_pylist()
    assert [(r["index"], r["moves"]) for r in table] == [(0, 8), (1, 8), (2, 4), (3, 4)]
    path.write_text(path.read_text().replace("time_limit_s = 20", "time_limit_s = 21"))  # another sweep
    edited = run_sweep(path, out, workers=1, progress=False)
    assert (edited.ran, edited.skipped) == (4, 0)
    # Rows stored by an mccd whose columns meant something else (no row_format: lower_bound was the
    # search's lattice bound) are not mixed into the tables: those points run again.
    for stored in (out / POINTS_DIR).glob("*.json"):
        data = json.loads(stored.read_text())
        del data["row_format"]
        stored.write_text(json.dumps(data))
    assert stored_rows(out) == {}
    rerun = run_sweep(path, out, workers=1, progress=False)
    assert (rerun.ran, rerun.skipped) == (4, 0)


def test_a_crash_inside_a_batch_is_pinned_on_its_point(tmp_path: Path, monkeypatch) -> None:
    """40 tiny points: after the first ones, tasks hold batches; the batch with point 30 dies, its
    points rerun one by one, and only point 30 (which dies again, twice) is crashed."""
    monkeypatch.setenv(CRASH_HOOK_ENV, "30")
    path = sweep_file(
        tmp_path,
        f"""
name = "batches"
[base]
scenario = "{SCENARIOS / "paper_case2.toml"}"
[axes]
moves = [8]
"scenario.seed" = {{stop = 40}}
[run]
stop_after = "plan"
""",
    )
    outcome = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert [r["index"] for r in outcome.rows if r["status"] != "ok"] == [30]
    assert outcome.rows[30]["status"] == "crashed" and "alone, 2 times" in outcome.rows[30]["message"]
    stored = [json.loads(f.read_text())["rows"] for f in (tmp_path / "out" / POINTS_DIR).glob("*.json")]
    assert max(len(rows) for rows in stored) > 1  # batching happened
    assert sorted(r["index"] for rows in stored for r in rows) == list(range(40))  # each point once


def test_bad_worker_counts_are_refused(tmp_path: Path) -> None:
    for workers in (0, -1, True, 1.5):
        with pytest.raises(mccd.InvalidInputError, match="workers must be an integer >= 1"):
            run_sweep(tiny(tmp_path), tmp_path / "out", workers=workers, progress=False)


def _slow_sweep(tmp_path: Path, points: int) -> Path:
    """Points that each plan paper case 1 with 8 moves (about a second each)."""
    return sweep_file(
        tmp_path,
        f"""
name = "slow"
[base]
scenario = "{SCENARIOS / "paper_case1.toml"}"
[axes]
moves = [8]
"scenario.timing.step_duration" = {{start = 10, stop = {10 + points}}}
[run]
stop_after = "plan"
""",
        "slow.toml",
    )


def test_resume_after_killing_the_sweep_runs_only_the_missing_points(tmp_path: Path) -> None:
    path, out, total = _slow_sweep(tmp_path, 12), tmp_path / "out", 12
    process = subprocess.Popen(
        [sys.executable, "-m", "mccd", "sweep", str(path), "--out", str(out), "--workers", "1", "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its workers are killed with it
    )
    deadline = time.monotonic() + 120
    while len(stored_rows(out)) < 2 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done = len(stored_rows(out))
    assert 2 <= done < total, done
    outcome = run_sweep(path, out, workers=2, progress=False)
    assert (outcome.ran, outcome.skipped) == (total - done, done)
    assert [r["status"] for r in outcome.rows] == ["ok"] * total
    assert len({r["plan_cost"] for r in outcome.rows}) == 1  # step timing does not change the plan


@pytest.fixture
def dask_cluster(tmp_path: Path):
    """A real Dask scheduler and two real single-threaded worker processes on localhost."""
    scheduler_file = tmp_path / "scheduler.json"
    processes = [
        subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(scheduler_file),
             "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--dashboard-address", ":0"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        address = None
        while address is None and time.monotonic() < deadline:  # the file may be half-written at first
            try:
                address = json.loads(scheduler_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)
        assert address is not None, "the scheduler did not start"
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(scheduler_file),
                     "--nthreads", "1", "--no-dashboard", "--memory-limit", "2GB"],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )  # fmt: skip
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in processes:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_a_real_scheduler_gives_the_local_clusters_table(tmp_path: Path, dask_cluster: str) -> None:
    path = tiny(tmp_path)
    remote = run_sweep(path, tmp_path / "remote", scheduler=dask_cluster, progress=False)
    assert remote.workers == 2 and remote.scheduler == dask_cluster
    local = run_sweep(path, tmp_path / "local", progress=False)
    assert stable(remote.rows) == stable(local.rows)
    assert [r["status"] for r in remote.rows] == ["ok"] * 4
    remote_table = pyarrow.parquet.read_table(tmp_path / "remote" / "results.parquet").to_pylist()
    local_table = pyarrow.parquet.read_table(tmp_path / "local" / "results.parquet").to_pylist()
    assert stable(remote_table) == stable(local_table)


# ------------------------------------------------------------------------------------- CLI


def test_a_directory_of_other_files_is_refused_and_an_input_never_overwritten(tmp_path: Path) -> None:
    path = tiny(tmp_path)  # tmp_path holds sweep.toml: not a sweep's directory
    with pytest.raises(mccd.InvalidInputError, match="not a sweep's") as info:
        run_sweep(path, tmp_path, progress=False)
    assert info.value.field == "out"
    (tmp_path / "d").mkdir()
    named = sweep_file(tmp_path / "d", path.read_text(), name="summary.md")  # named as an output
    (tmp_path / "d" / "sweep.json").write_text("{}")  # as if an earlier sweep's directory
    with pytest.raises(mccd.InvalidInputError, match="refusing to overwrite"):
        run_sweep(named, tmp_path / "d", progress=False)
    assert named.read_text() == path.read_text()


def test_the_cli_runs_a_sweep_and_refuses_a_bad_file(tmp_path: Path) -> None:
    good = subprocess.run(
        [sys.executable, "-m", "mccd", "sweep", str(tiny(tmp_path)), "--out", str(tmp_path / "o"), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert good.returncode == 0, good.stderr
    assert "sweep 'tiny': 4 point(s), 4 run now, 0 stored before; 4 ok" in good.stdout
    bad = sweep_file(tmp_path, 'name = "b"\n[base]\nscenario = "x.toml"\n[axes]\nspeed = [1]\n', "bad.toml")
    refused = subprocess.run(
        [sys.executable, "-m", "mccd", "sweep", str(bad), "--out", str(tmp_path / "b")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert refused.returncode == 2
    assert "axes.speed" in refused.stderr and "Traceback" not in refused.stderr
    zero = subprocess.run(
        [sys.executable, "-m", "mccd", "sweep", str(bad), "--out", str(tmp_path / "b"), "--workers", "0"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert zero.returncode == 2 and "--workers must be >= 1" in zero.stderr


def test_batches_hold_about_half_a_second_of_points_by_their_median_time() -> None:
    from mccd.sweep.engine import MAX_BATCH, TASK_TARGET_S, batch_size

    assert batch_size([]) == 1  # nothing measured yet: one point per task
    assert batch_size([0.01] * 5) == round(TASK_TARGET_S / 0.01)
    assert batch_size([0.01, 0.01, 100.0]) == round(TASK_TARGET_S / 0.01)  # the median, not the mean
    assert batch_size([2.0]) == 1
    assert batch_size([1e-7]) == MAX_BATCH


@pytest.mark.parametrize("path", sorted((SCENARIOS / "sweeps").glob("*.toml")), ids=lambda p: p.stem)
def test_the_shipped_studies_are_valid(path: Path) -> None:
    from mccd.sweep.points import SweepBase, build_points, check_points

    spec = load_sweep(path)
    base = SweepBase.of(spec, path)
    points = build_points(spec, base)
    check_points(base, points, path)  # every point's values pass the schema and the generator's model
    assert len(points) == spec.point_count() >= 80
