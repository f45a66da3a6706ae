"""Ctrl-C stops a long planner run, with or without a progress callback: the planners run with the GIL
released and check for pending signals about every 0.25 s. It stops a sweep or a benchmark on
Dask cleanly, and a command with --json still prints one document (issue 26).

No timing is asserted (interrupt latency is measured by benchmarks/bench_limits.py, and a sweep's by
benchmarks/bench_sweep_interrupt.py): every run here has a budget far longer than the test's guard, so
it ends within the guard only if the interrupt stops it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

import mccd
from mccd.cli import main
from mccd.cli.json_output import INTERRUPTED_FORMAT
from scenario_helpers import SCENARIOS

# Sends SIGINT to itself 0.5 s into a planner run that would otherwise go on for days.
_INTERRUPTED_RUN = """
import os, signal, sys, threading
import mccd
signal.signal(signal.SIGINT, signal.default_int_handler)  # a shell's `&` starts pytest ignoring SIGINT
scenario = mccd.load_scenario(sys.argv[1])
progress = (lambda stats: None) if sys.argv[3] == "callback" else None
moves = int(sys.argv[4]) if sys.argv[4] != "-" else None
threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
try:
    result = mccd.plan(scenario, planner=sys.argv[2], moves=moves, time_limit=1e6, max_memory_mb=1e6,
                       progress=progress)
    print("finished", result.status)
except KeyboardInterrupt:
    print("interrupted")
"""

# (planner, scenario, moves): the 4-move A* needs minutes on the uneven eight clusters; OMPL never
# solves the walled goal.
RUNS = [("astar", "eight_sparse_clusters_uneven", "4")]
if mccd.HAVE_OMPL:
    RUNS += [("ompl-rrtstar", "infeasible_walled_goal", "-"), ("ompl-prmstar", "infeasible_walled_goal", "-")]

#: Far beyond 0.5 s plus one progress period, far below any run's own end.
GUARD_S = 30.0


@pytest.mark.parametrize("with_callback", ["callback", "none"])
@pytest.mark.parametrize("planner, scenario, moves", RUNS)
def test_ctrl_c_stops_a_planner_run(planner, scenario, moves, with_callback):
    done = subprocess.run(
        [sys.executable, "-c", _INTERRUPTED_RUN, str(SCENARIOS / f"{scenario}.toml"), planner, with_callback, moves],
        capture_output=True,
        text=True,
        timeout=GUARD_S,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["interrupted"], done.stdout


# ------------------------------------------------------------------ sweeps and benchmarks (issue 26)
#
# Ctrl-C reaches a command in two ways: a terminal sends SIGINT to the whole foreground process group
# (the command, its Dask workers and what they started), `kill -INT` to the command alone. Either way
# the command exits with 130, prints one line and no traceback, and leaves no process running.


def _group(pgid: int) -> list[psutil.Process]:
    members = []
    for process in psutil.process_iter():
        try:
            if os.getpgid(process.pid) == pgid:
                members.append(process)
        except (OSError, psutil.Error):
            continue
    return members


def _commands(processes: list[psutil.Process]) -> dict[int, str]:
    commands = {}
    for process in processes:
        try:
            commands[process.pid] = " ".join(process.cmdline())
        except psutil.Error:  # gone meanwhile
            continue
    return commands


def _running(processes: list[psutil.Process], known: dict[int, str]) -> list[str]:
    """The processes still running (not zombies), but multiprocessing's resource tracker, which by
    design outlives its parent a moment, until it reads the end of its pipe. ``known``: the
    command lines seen before (an exiting process has none left)."""
    running = []
    for process in processes:
        try:
            if process.status() == psutil.STATUS_ZOMBIE:
                continue
            command = " ".join(process.cmdline()) or known.get(process.pid, "")
        except psutil.Error:  # gone meanwhile
            continue
        if "multiprocessing.resource_tracker" not in command:
            running.append(f"{process.pid}: {command}")
    return running


def _interrupt(argv: list[str], ready, *, to_group: bool) -> tuple[subprocess.Popen, str]:
    """Starts ``mccd ARGV`` in a session of its own, sends SIGINT once ``ready(process)`` holds, and
    returns the process (ended) and its stderr, after checking that it left nothing running."""
    process = subprocess.Popen(
        [sys.executable, "-m", "mccd", *argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + GUARD_S
        while not ready(process) and process.poll() is None:
            assert time.monotonic() < deadline, "the moment to interrupt never came"
            time.sleep(0.02)
        known = _commands(_group(process.pid))
        (os.killpg if to_group else os.kill)(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=GUARD_S)
        assert _running(_group(process.pid), known) == []  # nothing outlives the command
        deadline = time.monotonic() + 10
        while [p for p in _group(process.pid) if p.status() != psutil.STATUS_ZOMBIE]:
            assert time.monotonic() < deadline, _commands(_group(process.pid))  # the tracker, too, ends
            time.sleep(0.1)
        return process, err
    finally:
        for leftover in _group(process.pid):
            leftover.kill()
        if process.poll() is None:
            process.kill()
            process.communicate()


def test_a_ctrl_c_while_the_cluster_starts_is_raised_once_it_has_started():
    """The main thread blocks SIGINT while the cluster starts, but the kernel may hand the signal to
    another thread (numpy's BLAS threads take signals): it must still wait for the block's end."""
    from mccd.sweep.cluster import interrupts_deferred

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal
    release = threading.Event()
    other = threading.Thread(target=release.wait)  # started before the block: takes SIGINT
    other.start()
    finished = False
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts_deferred():
                assert other.ident is not None
                signal.pthread_kill(other.ident, signal.SIGINT)
                time.sleep(0.3)  # where Python would raise it, if the block did not defer it
                finished = True
        assert finished
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        release.set()
        other.join()
        signal.signal(signal.SIGINT, previous)


def _slow_sweep(tmp_path: Path) -> Path:
    """Twelve points that each plan paper case 1 with 8 moves (about a second each)."""
    path = tmp_path / "slow.toml"
    path.write_text(
        f'name = "slow"\n[base]\nscenario = "{SCENARIOS / "paper_case1.toml"}"\n[axes]\nmoves = [8]\n'
        '"scenario.timing.step_duration" = {start = 10, stop = 22}\n[run]\nstop_after = "plan"\n'
    )
    return path


@pytest.mark.parametrize(
    ("moment", "delay_s", "to_group"),
    [
        ("start-up", 0.0, True),  # the sweep file is read: Dask is being imported, the cluster made
        ("start-up", 0.6, True),
        ("start-up", 1.2, True),
        ("start-up", 0.6, False),
        ("points", 0.0, True),  # a point is stored: the workers run points
        ("points", 0.0, False),
    ],
)
def test_ctrl_c_stops_a_sweep_cleanly(moment, delay_s, to_group, tmp_path):
    out = tmp_path / "out"
    marker = (lambda: out / "sweep.json") if moment == "start-up" else (lambda: next((out / "points").glob("*"), None))
    seen: list[float] = []

    def ready(_process: subprocess.Popen) -> bool:
        path = marker()
        if path is None or not path.exists():
            return False
        if not seen:
            seen.append(time.monotonic())
        return time.monotonic() - seen[0] >= delay_s

    argv = ["sweep", str(_slow_sweep(tmp_path)), "--out", str(out), "--workers", "2", "--no-progress"]
    process, err = _interrupt(argv, ready, to_group=to_group)
    assert process.returncode == 130, err
    assert err == "interrupted\n", err  # one line: no traceback, no log line from Dask


@pytest.mark.parametrize("to_group", [True, False])
def test_ctrl_c_stops_a_parallel_benchmark_and_its_runs(to_group, tmp_path):
    """The runs (fresh processes started by the Dask workers) would go on for a minute."""

    def ready(process: subprocess.Popen) -> bool:
        commands = []
        for member in _group(process.pid):
            try:
                commands.append(" ".join(member.cmdline()))
            except psutil.Error:
                continue
        return sum("mccd.bench.worker" in c for c in commands) == 2

    scenario = SCENARIOS / "eight_sparse_clusters_uneven.toml"
    argv = ["bench", str(scenario), "--planners", "astar-4", "--budgets", "60,59", "--jobs", "2", "--no-progress"]
    process, err = _interrupt([*argv, "--out", str(tmp_path / "bench")], ready, to_group=to_group)
    assert process.returncode == 130, err
    assert err == "interrupted\n", err


# ------------------------------------------------------------------------ --json and Ctrl-C


_INTERRUPTED_PLAN_JSON = """
import os, signal, sys, threading
import mccd.cli.plan
from mccd.cli import main
signal.signal(signal.SIGINT, signal.default_int_handler)
real = mccd.cli.plan.plan
def plan(*args, **kwargs):  # Ctrl-C a second into the search
    threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT)).start()
    return real(*args, **kwargs)
mccd.cli.plan.plan = plan
raise SystemExit(main(["plan", sys.argv[1], "--moves", "4", "--out", sys.argv[2], "--json"]))
"""


def test_plan_json_prints_what_was_finished_when_interrupted(tmp_path):
    scenario = SCENARIOS / "eight_sparse_clusters_uneven.toml"
    done = subprocess.run(
        [sys.executable, "-c", _INTERRUPTED_PLAN_JSON, str(scenario), str(tmp_path / "plan.json")],
        capture_output=True,
        text=True,
        timeout=GUARD_S,
    )
    assert done.returncode == 130, done.stderr
    assert done.stderr == "interrupted\n"
    document = json.loads(done.stdout)  # exactly one document
    assert document["format"] == INTERRUPTED_FORMAT and document["status"] == "interrupted"
    assert (document["command"], document["exit_code"]) == ("plan", 130)
    assert document["scenario"]["name"] == "eight_sparse_clusters_uneven"
    assert "plan" not in document  # the search did not finish
    progress = document["planner_progress"]  # the search's statistics at its last report, if it made one
    assert progress is None or progress["generated"] > 0
    assert not (tmp_path / "plan.json").exists()


def _interrupted_json(argv: list[str], capsys) -> dict:
    assert main(argv) == 130
    out, err = capsys.readouterr()
    assert err == "interrupted\n"
    document = json.loads(out)
    assert (document["format"], document["status"], document["exit_code"]) == (INTERRUPTED_FORMAT, "interrupted", 130)
    return document


def _ctrl_c(*args, **kwargs):
    raise KeyboardInterrupt  # what Python's SIGINT handler raises


def test_verify_json_prints_what_was_finished_when_interrupted(tmp_path, monkeypatch, capsys):
    import mccd.cli.verify
    from export_helpers import planned_run
    from scenario_helpers import tiny

    run = planned_run(tmp_path / "run", tiny())
    argv = ["verify", str(run / "scenario.toml"), "--plan", str(run / "plan.json"), "--json"]
    monkeypatch.setattr(mccd.cli.verify, "audit", _ctrl_c)  # Ctrl-C while the simulation is audited
    document = _interrupted_json([*argv, "--sim", str(run / "sim.npz")], capsys)
    assert document["command"] == "verify" and document["scenario"]["name"] == "tiny"
    assert document["plan"]["file"] == str(run / "plan.json")
    assert document["verification"]["certified"] is True
    assert document["simulation"]["file"] == str(run / "sim.npz")
    assert "audit" not in document
    monkeypatch.setattr(mccd.cli.verify, "verify_plan", _ctrl_c)  # Ctrl-C while the plan is certified
    document = _interrupted_json(argv, capsys)
    assert set(document) == {"format", "command", "exit_code", "status", "scenario", "plan"}


def test_check_json_prints_an_interrupted_document_at_any_moment(monkeypatch, capsys):
    import mccd.cli.app
    import mccd.cli.check

    argv = ["check", str(SCENARIOS / "paper_case2.toml"), "--json"]
    monkeypatch.setattr(mccd.cli.check, "check_document", _ctrl_c)
    assert _interrupted_json(argv, capsys)["scenario"]["name"] == "paper_case2"
    monkeypatch.setattr(mccd.cli.app, "parser", _ctrl_c)  # before the command line is parsed
    assert _interrupted_json(argv, capsys)["command"] == "check"


_INTERRUPTED_START = """
import sys
class CtrlC:  # Ctrl-C while the command line's modules load (the first import only)
    fired = False
    def find_spec(self, name, path=None, target=None):
        if name == "mccd.cli.app" and not CtrlC.fired:
            CtrlC.fired = True
            raise KeyboardInterrupt
sys.meta_path.insert(0, CtrlC())
from mccd.cli import main
raise SystemExit(main(sys.argv[1:]))
"""


_CTRL_C_IN_EXEC = """
import sys
import mccd.cli.check
def check_document(scenario):  # Ctrl-C inside code run by exec of a string, as dataclasses make methods
    exec("raise KeyboardInterrupt", {})
mccd.cli.check.check_document = check_document
from mccd.cli import main
raise SystemExit(main(sys.argv[1:]))
"""


def test_python_m_mccd_exits_130_after_a_ctrl_c_in_exec_code(tmp_path):
    """Under `python -m`, CPython would end the process by SIGINT (-2) instead of the exit code."""
    (tmp_path / "ctrl_c_in_exec.py").write_text(_CTRL_C_IN_EXEC)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}
    argv = ["check", str(SCENARIOS / "paper_case2.toml"), "--json"]
    done = subprocess.run([sys.executable, "-m", "ctrl_c_in_exec", *argv], capture_output=True, text=True, env=env)
    assert (done.returncode, done.stderr) == (130, "interrupted\n")


def test_ctrl_c_while_the_command_line_loads_exits_130_without_a_traceback():
    argv = ["check", str(SCENARIOS / "paper_case2.toml"), "--json"]
    done = subprocess.run([sys.executable, "-c", _INTERRUPTED_START, *argv], capture_output=True, text=True)
    assert (done.returncode, done.stderr) == (130, "interrupted\n")
    assert json.loads(done.stdout)["status"] == "interrupted"
