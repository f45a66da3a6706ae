"""Small hand-made scenarios for the Python-layer tests (not collected by pytest)."""

from __future__ import annotations

import copy
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import tomli_w

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
#: Set by `make test-sanitize`: the module runs under ASan, several times slower, and ASan's
#: quarantine keeps freed memory resident, so wall-clock budgets and RSS growth mean nothing there.
SANITIZED = os.environ.get("MCCD_SANITIZED") == "1"

# One cluster translating +40 m in x; one follower at (18, 18); explicit delta so that the
# clearances are small (NFZ: delta + eps = 0.7 m).
START_A = [[10.0, 10.0], [40.0, 10.0], [10.0, 40.0]]
GOAL_A = [[50.0, 10.0], [80.0, 10.0], [50.0, 40.0]]

_TINY: dict[str, Any] = {
    "name": "tiny",
    "seed": 0,
    "airspace": {"xmin": 0.0, "xmax": 100.0, "ymin": 0.0, "ymax": 100.0},
    "grid": {"x0": 0.0, "y0": 0.0, "dx": 10.0, "dy": 10.0},
    "cluster": [
        {
            "name": "a",
            "eps": 0.5,
            "lambda_min": 0.5,
            "delta": 0.2,
            "leaders": {"start": START_A, "goal": GOAL_A},
            "followers": {"positions": [[18.0, 18.0]], "in_neighbours": [[1, 2, 3]]},
        }
    ],
}

# An NFZ in the middle of the straight start -> goal sweep of cluster "a", clear of both ends.
MID_NFZ = {"name": "pillar", "vertices": [[44.0, 12.0], [46.0, 12.0], [46.0, 14.0], [44.0, 14.0]]}


def tiny() -> dict[str, Any]:
    """A fresh copy of the valid one-cluster scenario mapping."""
    return copy.deepcopy(_TINY)


def tiny_with_pillar() -> dict[str, Any]:
    """``tiny`` plus the mid-sweep NFZ."""
    data = tiny()
    data["nfz"] = [copy.deepcopy(MID_NFZ)]
    return data


def tiny_failing_audit() -> dict[str, Any]:
    """``tiny`` with 2 s steps: the plan is certified, but the follower lags far beyond delta = 0.2 m
    (the audit's deviation check fails)."""
    data = tiny()
    data["timing"] = {"step_duration": 2.0}
    return data


def tiny_walled() -> dict[str, Any]:
    """``tiny`` behind a wall across the airspace: no plan exists (a run has a scenario and a summary only)."""
    data = tiny()
    data["nfz"] = [{"name": "wall", "vertices": [[44.0, 0.0], [46.0, 0.0], [46.0, 100.0], [44.0, 100.0]]}]
    return data


def write(tmp_path: Path, data: dict[str, Any], name: str = "scenario.toml") -> Path:
    """Writes ``data`` as TOML into ``tmp_path / name`` and returns the path."""
    path = tmp_path / name
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    return path


def shifted(triangle: list[list[float]], dx: float, dy: float) -> list[list[float]]:
    """The triangle translated by (dx, dy)."""
    return [[x + dx, y + dy] for x, y in triangle]


def set_at(path: tuple[Any, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    """A mutation of a scenario mapping that sets the item at ``path`` (keys and indices) to ``value``."""

    def mutate(data: dict[str, Any]) -> None:
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return mutate
