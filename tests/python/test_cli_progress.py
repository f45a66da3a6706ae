"""The progress display of plan and run (only on a terminal, --no-progress), and --help that says
each default once."""

from __future__ import annotations

import argparse
import sys

import pytest

import mccd.progress
from mccd import _core
from mccd.cli import main
from mccd.cli import plan as plan_command
from mccd.cli.progress import PlanDisplay, plan_progress, progress_wanted
from mccd.scenario import MAX_FOLLOWERS
from scenario_helpers import SCENARIOS, tiny, write
from tty_helpers import Terminal

CASE2 = SCENARIOS / "paper_case2.toml"


def test_progress_only_on_a_terminal(monkeypatch):
    args = argparse.Namespace(no_progress=False)
    assert progress_wanted(args) is False  # pytest's captured streams are not terminals
    monkeypatch.setattr(sys, "stdout", Terminal(sys.stdout))
    assert progress_wanted(args) is False  # stderr, where it is drawn, is not one either
    monkeypatch.setattr(sys, "stderr", Terminal(sys.stderr))
    assert progress_wanted(args) is True
    assert progress_wanted(argparse.Namespace(no_progress=True)) is False


def test_plan_prints_no_progress_off_a_terminal(capsys, tmp_path):
    code = main(["plan", str(CASE2), "--out", str(tmp_path / "plan.json")])
    out, err = capsys.readouterr()
    assert code == 0 and err == "" and "solved" in out


def test_the_display_shows_the_planner_statistics(capsys, monkeypatch):
    monkeypatch.setattr(mccd.progress, "bars_drawn", lambda: True)  # as on a terminal
    display = PlanDisplay("planning tiny (astar)")
    assert capsys.readouterr().err == ""  # nothing until the planner reports
    stats = _core.PlanStats()
    display(stats)
    display(stats)
    display.close()
    display.close()  # idempotent
    err = capsys.readouterr().err
    assert "planning tiny (astar): " in err and "0 expanded, 0 generated, 0 certificates" in err
    with plan_progress(False, "x") as none:
        assert none is None


def test_plan_feeds_the_display_on_a_terminal(capsys, monkeypatch, tmp_path):
    calls = []
    real_plan = plan_command.plan

    def plan_and_report(*args, progress=None, **kwargs):
        calls.append(progress)
        result = real_plan(*args, progress=progress, **kwargs)
        progress(result.stats)  # as the C++ search does every 0.25 s
        return result

    monkeypatch.setattr(plan_command, "plan", plan_and_report)
    monkeypatch.setattr(plan_command, "progress_wanted", lambda args: True)
    monkeypatch.setattr(mccd.progress, "bars_drawn", lambda: True)  # as on a terminal
    path = write(tmp_path, tiny())
    assert main(["plan", str(path), "--out", str(tmp_path / "plan.json")]) == 0
    out, err = capsys.readouterr()
    assert isinstance(calls[0], PlanDisplay)
    assert "planning tiny (astar): " in err and "expanded" in err and "expanded" in out  # status on stderr


def test_no_progress_option_is_on_every_command_with_a_bar(capsys):
    for command in ("plan", "run", "simulate", "report", "animate", "sweep", "bench"):
        assert main([command, "--help"]) == 0
        assert "--no-progress" in capsys.readouterr().out


def _option_blocks(text: str) -> dict[str, str]:
    """--help text per option: its first line and the lines of its help below."""
    blocks: dict[str, str] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("  -"):
            current = line.split()[0].rstrip(",")
            blocks[current] = line
        elif current is not None and line.startswith(" " * 10):
            blocks[current] += " " + line.strip()
        else:
            current = None
    return blocks


@pytest.mark.parametrize(
    "command", ["check", "plan", "verify", "simulate", "run", "new", "generate-followers", "schema", "sweep", "bench"]
)
def test_help_states_each_default_once(capsys, command):
    assert main([command, "--help"]) == 0
    out = capsys.readouterr().out
    assert "(default: False)" not in out and "(default: None)" not in out
    blocks = _option_blocks(out)
    assert blocks
    for option, text in blocks.items():
        assert text.lower().count("default") <= 1, f"{command} {option}: {text}"


def test_help_documents_stdin_limits_and_exit_codes(capsys):
    assert main(["--help"]) == 0
    top = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert "- to read it from standard input" in top and "4 a planner limit was hit" in top
    assert main(["generate-followers", "--help"]) == 0
    assert f"0 to {MAX_FOLLOWERS}" in capsys.readouterr().out
    assert main(["run", "--help"]) == 0
    assert "--extra-time" in capsys.readouterr().out
