"""The files of a run directory (``mccd run SCENARIO --out DIR``), and loading an earlier run back.

A run directory is self-contained: ``scenario.toml`` is the validated scenario that was run (every
default written out, so it reloads to the same content hash), next to ``plan.json``, ``sim.npz``
and ``summary.json``, and what is rendered from them: ``report.html``, ``flight.html`` and
``figures/``. `load_run` reads them back and checks that they belong together, so a report
or an export of a run never mixes files of two runs.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from mccd._core import ErrorCode, InvalidInputError, PlanStatus
from mccd.exit_codes import ExitCode, for_plan_status
from mccd.file_input import InputFileError, read_input
from mccd.plan_io import Plan, read_plan
from mccd.scenario import Scenario, load_scenario
from mccd.simulation import SimOutput, load_npz, plan_hash, scenario_hash
from mccd.toml_format import dumps_toml

__all__ = [
    "ANIMATION_FILE",
    "FIGURES_DIR",
    "FIGURE_NAMES",
    "FLIGHT_VIEW_FILE",
    "PLAN_FILE",
    "READABLE_RUN_FORMATS",
    "RENDER_STAGES",
    "REPORT_FILE",
    "RUN_FORMAT",
    "SCENARIO_FILE",
    "SIM_FILE",
    "SUMMARY_FILE",
    "Run",
    "RunDurations",
    "RunStatus",
    "load_run",
    "scenario_text",
]

#: The ``format`` of ``summary.json``.
#: The summary.json format written. /2 (issue 26): the plan record describes the plan in plan.json and keeps
#: what the search returned under ``search``; /1 directories (the search's stats beside the plan) still load.
RUN_FORMAT = "mccd-run/2"
READABLE_RUN_FORMATS = ("mccd-run/1", RUN_FORMAT)
SCENARIO_FILE = "scenario.toml"
PLAN_FILE = "plan.json"
SIM_FILE = "sim.npz"
SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.html"
#: The standalone interactive view (`mccd.interactive`); the report embeds the same view.
FLIGHT_VIEW_FILE = "flight.html"
#: Figures are ``FIGURES_DIR/<name>.<format>`` for each of `FIGURE_NAMES` (`mccd.plots`).
FIGURES_DIR = "figures"
FIGURE_NAMES = ("paths", "positions", "deviation", "lambdas", "clearances")
ANIMATION_FILE = "flight.gif"
#: The rendering stages (`mccd.render`), in order, as they appear in a run's ``timings_s``.
RENDER_STAGES = ("figures", "animation", "interactive", "report")

_MAX_SUMMARY_BYTES = 16 * 1024 * 1024
#: Where ``summary.json`` records the step durations the run chose (`mccd.StepTiming.to_dict`).
_DURATIONS_FIELD = "timing.durations_s"
# sim.npz and summary.json record the same float64 durations; this only absorbs JSON's round trip.
_DURATIONS_RTOL = 1e-12


def scenario_text(scenario: Scenario) -> str:
    """TOML of the validated scenario with every default written out; it reloads to the same
    `scenario_hash`."""
    return dumps_toml(scenario.spec.model_dump(mode="json", exclude_none=True))


class RunStatus(StrEnum):
    """How a run ended: OK, a verdict that failed, or (when no plan was found) the planner's status."""

    OK = "ok"
    NOT_CERTIFIED = "not_certified"
    AUDIT_FAILED = "audit_failed"
    NOT_CERTIFIED_AND_AUDIT_FAILED = "not_certified_and_audit_failed"
    NO_SOLUTION = PlanStatus.NO_SOLUTION.value
    TIME_LIMIT = PlanStatus.TIME_LIMIT.value
    EXPANSION_LIMIT = PlanStatus.EXPANSION_LIMIT.value
    MEMORY_LIMIT = PlanStatus.MEMORY_LIMIT.value

    @property
    def exit_code(self) -> ExitCode:
        """The ``mccd run`` exit code of this status."""
        if self == RunStatus.OK:
            return ExitCode.OK
        if self in (RunStatus.NOT_CERTIFIED, RunStatus.AUDIT_FAILED, RunStatus.NOT_CERTIFIED_AND_AUDIT_FAILED):
            return ExitCode.NOT_VALID
        return for_plan_status(self.value)


@dataclass(frozen=True, eq=False)
class RunDurations:
    """The step durations a run flew, and the file they were read from."""

    durations: np.ndarray  # (K - 1,) s
    source: str  # SIM_FILE or SUMMARY_FILE


@dataclass(frozen=True, eq=False)
class Run:
    """An earlier run read back: its scenario, summary and (when the run got that far) plan and simulation."""

    directory: Path
    scenario: Scenario
    summary: dict[str, Any]
    plan: Plan | None
    sim: SimOutput | None

    @property
    def status(self) -> str:
        """The run's `RunStatus` value, as summary.json records it."""
        return str(self.summary["status"])

    def step_durations(self) -> RunDurations:
        """The (K - 1,) step durations (s) the run flew: those of ``sim.npz``, else those that
        ``summary.json`` records (``timing.durations_s``, whatever the timing mode was).

        Never the scenario's ``[timing]``: a run may have been made with another timing
        (``--timing auto``), and a trajectory with other durations is another flight. Raises
        InvalidInputError (code ``run-directory``) when the run has no plan, when neither file holds
        the durations, or when the two disagree."""
        if self.plan is None:
            raise _error(self.directory, f"the run has no {PLAN_FILE} (status '{self.status}')", PLAN_FILE)
        num_steps = self.plan.num_steps
        recorded = _recorded_durations(self.directory, self.summary, num_steps)
        if self.sim is None:
            if recorded is None:
                raise _error(
                    self.directory,
                    f"the step durations of the flight cannot be recovered: the run has no {SIM_FILE}, and "
                    f"{SUMMARY_FILE} records no {_DURATIONS_FIELD} (the scenario's [timing] need not be the "
                    "timing the run flew); run the scenario again with mccd run",
                    _DURATIONS_FIELD,
                )
            return RunDurations(recorded, SUMMARY_FILE)
        flown = np.asarray(self.sim.step_durations, dtype=float)[:num_steps]  # one placeholder without steps
        if recorded is not None and not np.allclose(recorded, flown, rtol=_DURATIONS_RTOL, atol=0.0):
            raise _error(
                self.directory,
                f"{SUMMARY_FILE}'s {_DURATIONS_FIELD} is not the timing {SIM_FILE} flew",
                _DURATIONS_FIELD,
            )
        return RunDurations(flown, SIM_FILE)


def _error(directory: Path, message: str, field: str | None = None) -> InvalidInputError:
    return InvalidInputError(f"{directory}: {message}", ErrorCode.RUN_DIRECTORY, field=field)


def _recorded_durations(directory: Path, summary: dict[str, Any], num_steps: int) -> np.ndarray | None:
    """``summary.json``'s ``timing.durations_s`` for a plan of ``num_steps`` steps; None when it
    records none; InvalidInputError when it is not ``num_steps`` durations > 0 (s)."""
    timing = summary.get("timing")
    if not isinstance(timing, dict) or timing.get("durations_s") is None:
        return None
    values = timing["durations_s"]
    good = isinstance(values, list) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0 for v in values
    )
    if not good or len(values) != num_steps:
        raise _error(
            directory,
            f"{SUMMARY_FILE}'s {_DURATIONS_FIELD} must be {num_steps} finite durations > 0 s (one per step of "
            f"{PLAN_FILE}), got {str(values)[:80]}",
            _DURATIONS_FIELD,
        )
    return np.array(values, dtype=float)


def _read_summary(directory: Path) -> dict[str, Any]:
    path = directory / SUMMARY_FILE
    try:
        summary = json.loads(read_input(path, limit=_MAX_SUMMARY_BYTES).decode("utf-8"))
    except InputFileError as exc:
        if not path.exists() and not path.is_symlink():
            message = f"not a run directory (no {SUMMARY_FILE}; make one with mccd run)"
        else:
            message = f"cannot read {SUMMARY_FILE}: {exc.reason}"
        raise _error(directory, message, SUMMARY_FILE) from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise _error(directory, f"cannot read {SUMMARY_FILE}: {exc}", SUMMARY_FILE) from None
    if not isinstance(summary, dict) or summary.get("format") not in READABLE_RUN_FORMATS:
        found = summary.get("format") if isinstance(summary, dict) else None
        allowed = " or ".join(f"'{f}'" for f in READABLE_RUN_FORMATS)
        raise _error(directory, f"{SUMMARY_FILE} format must be {allowed}, got {found!r}", "format")
    for key in ("scenario", "status"):
        if key not in summary:
            raise _error(directory, f"{SUMMARY_FILE} has no '{key}'", key)
    return summary


def load_run(directory: str | Path) -> Run:
    """Reads the run in ``directory``. Raises InvalidInputError (code ``run-directory``) for a
    missing or inconsistent file, and the file's own error (ScenarioError, PlanError, SimFileError)
    for a broken one."""
    directory = Path(directory)
    if not directory.is_dir():
        raise _error(directory, "is not a directory")
    summary = _read_summary(directory)
    if not (directory / SCENARIO_FILE).is_file():
        raise _error(
            directory, f"no {SCENARIO_FILE} (runs made before mccd wrote it cannot be reloaded)", SCENARIO_FILE
        )
    scenario = load_scenario(directory / SCENARIO_FILE, allow_unstable=True)
    recorded = summary["scenario"].get("hash") if isinstance(summary["scenario"], dict) else None
    if recorded != scenario_hash(scenario):
        raise _error(directory, f"{SCENARIO_FILE} is not the scenario {SUMMARY_FILE} was written for", SCENARIO_FILE)

    plan = read_plan(directory / PLAN_FILE) if (directory / PLAN_FILE).is_file() else None
    sim = load_npz(directory / SIM_FILE) if (directory / SIM_FILE).is_file() else None
    if plan is None and sim is not None:
        raise _error(directory, f"{SIM_FILE} without {PLAN_FILE}", PLAN_FILE)
    if sim is not None and plan is not None:
        if sim.scenario_hash != recorded:
            raise _error(directory, f"{SIM_FILE} simulates another scenario", SIM_FILE)
        if sim.plan_hash != plan_hash(plan):
            raise _error(directory, f"{SIM_FILE} simulates another plan than {PLAN_FILE}", SIM_FILE)
    run = Run(directory=directory, scenario=scenario, summary=summary, plan=plan, sim=sim)
    if plan is not None and sim is not None:
        run.step_durations()  # summary.json's timing is the one sim.npz flew
    return run
