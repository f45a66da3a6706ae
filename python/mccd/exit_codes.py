"""The exit codes of the ``mccd`` command line, and which outcome gets which.

`MEANING` says what each code means (``mccd --help`` prints it); ``docs/command-line.md#exit-codes``
explains them per command.
"""

from __future__ import annotations

from enum import IntEnum

from mccd._core import PlanStatus

__all__ = ["MEANING", "ExitCode", "for_plan_status"]


class ExitCode(IntEnum):
    """Process exit codes of ``mccd``."""

    OK = 0
    NOT_VALID = 1
    BAD_INPUT = 2
    NO_SOLUTION = 3
    LIMIT = 4
    INTERRUPTED = 130


#: What each exit code means.
MEANING = {
    ExitCode.OK: "success",
    ExitCode.NOT_VALID: "the plan is not certified or the simulation fails its audit (verify, simulate, run)",
    ExitCode.BAD_INPUT: "bad input (the message names the file and field), or a usage error",
    ExitCode.NO_SOLUTION: "no plan exists (plan, run)",
    ExitCode.LIMIT: "a planner limit was hit before any plan was found: time, expansions or memory (plan, run)",
    ExitCode.INTERRUPTED: "interrupted (Ctrl-C)",
}

_BY_PLAN_STATUS = {
    PlanStatus.SOLVED: ExitCode.OK,
    PlanStatus.NO_SOLUTION: ExitCode.NO_SOLUTION,
    PlanStatus.TIME_LIMIT: ExitCode.LIMIT,
    PlanStatus.EXPANSION_LIMIT: ExitCode.LIMIT,
    PlanStatus.MEMORY_LIMIT: ExitCode.LIMIT,
}


def for_plan_status(status: PlanStatus | str) -> ExitCode:
    """The exit code of a planner run that ended with ``status``."""
    return _BY_PLAN_STATUS[PlanStatus(status)]
