"""Every progress bar of mccd obeys one rule (`mccd.progress.bars_drawn`): drawn on stderr only when
stdout and stderr are both terminals, so none ends up in a log (issue 26)."""

from __future__ import annotations

import ast
import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios
import threading
from pathlib import Path

import pytest

import mccd.progress
from export_helpers import planned_run
from mccd.progress import bars_drawn, progress_bar, progress_steps
from scenario_helpers import SCENARIOS, tiny
from tty_helpers import Terminal

PACKAGE = Path(mccd.progress.__file__).parent


def test_every_bar_of_the_package_is_made_by_progress_bar():
    makers = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            called = node.func if isinstance(node, ast.Call) else None
            name = getattr(called, "id", None) or getattr(called, "attr", None)
            if name in ("tqdm", "trange") or (isinstance(node, ast.ImportFrom) and node.module == "rich.progress"):
                makers.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert makers == ["progress.py:43"], makers  # progress_bar's own call


@pytest.mark.parametrize(("stdout_tty", "stderr_tty"), [(False, False), (True, False), (False, True), (True, True)])
def test_a_bar_is_drawn_only_when_stdout_and_stderr_are_terminals(stdout_tty, stderr_tty, monkeypatch, capsys):
    if stdout_tty:
        monkeypatch.setattr(sys, "stdout", Terminal(sys.stdout))
    if stderr_tty:
        monkeypatch.setattr(sys, "stderr", Terminal(sys.stderr))
    drawn = stdout_tty and stderr_tty
    assert bars_drawn() is drawn
    for wanted in (True, False):
        with progress_bar(wanted, total=3, desc="counting") as bar:
            bar.update(3)
        with progress_steps(wanted, 3, "stepping") as step:
            step()
        err = capsys.readouterr().err
        assert ("counting" in err and "stepping" in err) is (drawn and wanted), err
        assert (err == "") is not (drawn and wanted), err


def _log_of(argv: list[str], tmp_path: Path) -> str:
    """``mccd ARGV > log 2>&1``: what the log holds."""
    log = tmp_path / "log"
    with log.open("w") as handle:
        done = subprocess.run(
            [sys.executable, "-m", "mccd", *argv], stdout=handle, stderr=subprocess.STDOUT, timeout=300, check=False
        )
    text = log.read_text()
    assert done.returncode == 0, text
    return text


def _has_a_bar(text: str) -> bool:
    return "\r" in text or "it/s" in text or "point/s" in text or "run/s" in text or "%|" in text


def test_a_sweep_writes_no_bar_into_its_log(tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        f'name = "s"\n[base]\nscenario = "{SCENARIOS / "paper_case2.toml"}"\n[axes]\nmoves = [4, 8]\n'
        '[run]\nstop_after = "plan"\n'
    )
    log = _log_of(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--workers", "1"], tmp_path)
    assert "sweep 's': 2 point(s)" in log and not _has_a_bar(log), log


@pytest.mark.parametrize("jobs", ["1", "2"])  # runs one after the other, or on the local Dask cluster
def test_a_benchmark_writes_no_bar_into_its_log(jobs, tmp_path):
    argv = ["bench", str(SCENARIOS / "paper_case2.toml"), "--planners", "astar-8", "--budgets", "0.5,1"]
    log = _log_of([*argv, "--seeds", "1", "--jobs", jobs, "--out", str(tmp_path / "bench")], tmp_path)
    assert "| astar-8 |" in log and not _has_a_bar(log), log


def _on_a_terminal(argv: list[str], *, stdout_on_terminal: bool, tmp_path: Path) -> tuple[str, str]:
    """Runs ``mccd ARGV`` with stderr on a pseudo-terminal, and stdout on it too or in a file;
    returns (what the terminal showed, the file)."""
    main, secondary = pty.openpty()
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # tqdm fits its bar to the width
    shown: list[bytes] = []

    def drain() -> None:
        while True:
            try:
                data = os.read(main, 65536)
            except OSError:  # the other end closed
                return
            if not data:
                return
            shown.append(data)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    out_file = tmp_path / "stdout"
    with out_file.open("w") as handle:
        done = subprocess.run(
            [sys.executable, "-m", "mccd", *argv],
            stdout=secondary if stdout_on_terminal else handle,
            stderr=secondary,
            timeout=300,
            check=False,
        )
    os.close(secondary)
    reader.join(timeout=10)
    os.close(main)
    terminal = b"".join(shown).decode(errors="replace")
    assert done.returncode == 0, terminal + out_file.read_text()
    return terminal, out_file.read_text()


def test_animate_draws_its_bar_only_when_stdout_is_a_terminal_too(tmp_path):
    run = planned_run(tmp_path / "run", tiny())
    argv = ["animate", str(run), "--out", str(tmp_path / "a.gif"), "--fps", "4", "--length", "2"]
    terminal, _ = _on_a_terminal(argv, stdout_on_terminal=True, tmp_path=tmp_path)
    assert "animating tiny" in terminal  # the control: on a terminal, the bar is there
    terminal, out = _on_a_terminal(argv, stdout_on_terminal=False, tmp_path=tmp_path)
    assert "animated 'tiny'" in out and "animating" not in terminal, terminal
    terminal, out = _on_a_terminal([*argv, "--no-progress"], stdout_on_terminal=True, tmp_path=tmp_path)
    assert "animated 'tiny'" in terminal and "animating tiny" not in terminal, terminal
