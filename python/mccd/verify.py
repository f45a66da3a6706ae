"""Certify a whole plan against its scenario (``mccd verify``, ``docs/safety.md#a-valid-step``).

Every step ``k`` (waypoint ``k`` to ``k+1``) is certified for all ``beta`` in [0, 1] by
``StepChecker.certify_step``; the plan must start at the scenario's start and end at its goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mccd import _core
from mccd._core import ErrorCode
from mccd.plan_io import Plan, plan_cost
from mccd.scenario import Scenario

__all__ = ["ENDPOINT_TOLERANCE", "PAPER_MODE_NOTE", "PlanVerification", "PlanViolation", "verify_plan"]

#: What a plan that passes in paper mode is not (mccd verify says it beside such a verdict).
PAPER_MODE_NOTE = (
    "paper mode checks the paper's conditions at the waypoints only and is NOT a safety certificate; "
    "use --mode certified"
)

#: Largest coordinate difference (m) between the plan's first/last waypoint and the scenario's start/goal.
ENDPOINT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class PlanViolation:
    """One reason a plan is not certified.

    ``kind`` is "start" or "goal" (endpoint mismatch) or a ``ConditionResult.kind``. ``step`` is
    the 0-based step index (waypoint ``step`` to ``step + 1``), None for endpoint mismatches.
    ``cluster``/``other`` are 0-based (``other`` is an NFZ or cluster index, or None).
    """

    kind: str
    step: int | None
    cluster: int | None
    other: int | None
    condition: str
    beta: float | None
    margin: float | None

    def describe(self) -> str:
        """One line for people: step, condition, beta and margin."""
        where = f"step {self.step} (waypoint {self.step} -> {self.step + 1})" if self.step is not None else self.kind
        parts = [f"{where}: {self.condition}"]
        if self.beta is not None:
            parts.append(f"beta = {self.beta:.6g}")
        if self.margin is not None:
            parts.append(f"margin = {self.margin:.6g}")
        return ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field (non-finite numbers as None) and ``message``, the `describe` line."""
        return {
            "kind": self.kind,
            "step": self.step,
            "cluster": self.cluster,
            "other": self.other,
            "condition": self.condition,
            "beta": _finite(self.beta),
            "margin": _finite(self.margin),
            "message": self.describe(),
        }


@dataclass(frozen=True, eq=False)
class PlanVerification:
    """The verdict on a plan; ``certificates[k]`` is step ``k``'s ``StepCertificate``."""

    valid: bool
    num_steps: int
    cost: float  # P44 path cost recomputed from the waypoints (m)
    reported_cost: float | None  # the plan file's ``cost``
    start_error: float  # max |waypoints[0] - start| (m)
    goal_error: float  # max |waypoints[-1] - goal| (m)
    violations: tuple[PlanViolation, ...]  # in plan order: start, then steps, then goal
    certificates: tuple[_core.StepCertificate, ...]
    warnings: tuple[str, ...]

    @property
    def first_violation(self) -> PlanViolation | None:
        """The earliest violation, or None when the plan is certified."""
        return self.violations[0] if self.violations else None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (non-finite numbers as None): verdict, steps, costs, endpoint errors,
        violations in plan order (`PlanViolation.to_dict`) and warnings."""
        return {
            "certified": self.valid,
            "num_steps": self.num_steps,
            "cost": _finite(self.cost),
            "reported_cost": _finite(self.reported_cost),
            "start_error": _finite(self.start_error),
            "goal_error": _finite(self.goal_error),
            "violations": [v.to_dict() for v in self.violations],
            "warnings": list(self.warnings),
        }


def _finite(x: float | None) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _from_condition(scenario: Scenario, step: int | None, condition: _core.ConditionResult) -> PlanViolation:
    text = f"{condition.kind} condition for {scenario.condition_subject(condition)}: {condition.describe()}"
    beta = condition.violation_beta
    if beta is None or not math.isfinite(beta):
        beta = condition.beta_at_min
    return PlanViolation(
        kind=condition.kind,
        step=step,
        cluster=int(condition.cluster),
        other=None if condition.other < 0 else int(condition.other),
        condition=text if step is not None else f"waypoint 0: {text}",
        beta=float(beta) if step is not None else None,
        margin=float(condition.margin),
    )


def verify_plan(scenario: Scenario, plan: Plan, mode: str = _core.CheckMode.CERTIFIED) -> PlanVerification:
    """Certifies every step of ``plan`` and its endpoints against ``scenario``.

    Throws InvalidInputError when the plan's shape does not fit the scenario (bad input, not a
    violation). ``mode`` is passed to ``SafetyProblem`` ("certified" or "paper").
    """
    waypoints = plan.waypoints
    expected = (scenario.num_clusters, 3, 2)
    if waypoints.ndim != 4 or waypoints.shape[1:] != expected:
        raise _core.InvalidInputError(
            f"plan waypoints have shape {waypoints.shape}, expected (K, {expected[0]}, 3, 2) "
            f"for scenario '{scenario.name}' with {expected[0]} clusters",
            ErrorCode.PLAN_MISMATCH,
            field="waypoints",
        )
    checker = scenario.step_checker(mode)
    violations: list[PlanViolation] = []

    start_error = float(np.max(np.abs(waypoints[0] - scenario.start)))
    goal_error = float(np.max(np.abs(waypoints[-1] - scenario.goal)))
    if start_error > ENDPOINT_TOLERANCE:
        violations.append(
            PlanViolation(
                "start",
                None,
                None,
                None,
                f"the first waypoint is not the scenario's start (off by {start_error:.6g} m)",
                None,
                None,
            )
        )

    certificates = []
    if waypoints.shape[0] == 1:
        certificates.append(checker.certify_configuration(waypoints[0]))
    else:
        for k in range(waypoints.shape[0] - 1):
            certificates.append(checker.certify_step(waypoints[k], waypoints[k + 1]))
    for k, certificate in enumerate(certificates):
        first = certificate.first_violation
        if first is not None:  # certificate.valid is False exactly then
            step = k if waypoints.shape[0] > 1 else None
            violations.append(_from_condition(scenario, step, first))

    if goal_error > ENDPOINT_TOLERANCE:
        violations.append(
            PlanViolation(
                "goal",
                None,
                None,
                None,
                f"the last waypoint is not the scenario's goal (off by {goal_error:.6g} m)",
                None,
                None,
            )
        )

    cost = plan_cost(waypoints)
    warnings = []
    if plan.cost is not None and not math.isclose(plan.cost, cost, rel_tol=1e-9, abs_tol=1e-9):
        warnings.append(f"the plan reports cost {plan.cost:.10g} but its waypoints give {cost:.10g} (P44)")
    if plan.scenario and plan.scenario != scenario.name:
        warnings.append(f"the plan was made for scenario '{plan.scenario}', not '{scenario.name}'")

    return PlanVerification(
        valid=not violations,
        num_steps=waypoints.shape[0] - 1,
        cost=cost,
        reported_cost=plan.cost,
        start_error=start_error,
        goal_error=goal_error,
        violations=tuple(violations),
        certificates=tuple(certificates),
        warnings=tuple(warnings),
    )
