"""The safety audit of a simulation (docs/simulation.md#audit; ``mccd verify --sim``).

At every integration step (the per-step arrays, not the decimated samples), per cluster ``j``:

- ``deviation``: the largest ``||r_i(t) - r_i,HT(t)||`` stays at or below ``delta^j``;
- ``distance_within``: the smallest UAV-UAV centre distance in the cluster is at least ``2 eps^j``;
- ``distance_across``: the smallest centre distance to a UAV of another cluster is at least
  ``eps^j + max_k eps^k`` over the other clusters (``2 eps`` when all clusters share ``eps``);
- ``nfz``: every UAV centre is at least ``eps^j`` from every no-fly zone (its body is clear);
- ``containment``: every follower stays strictly inside its actual leading triangle (smallest
  barycentric coordinate > 0).

Each check reports its worst value over the run, the limit, the margin, when the worst value
happened and the first time it failed. NaN values fail. Vectorised over steps and clusters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from mccd import _core
from mccd._core import ErrorCode

if TYPE_CHECKING:  # only for annotations: mccd.simulation imports this module's users
    from mccd.scenario import Scenario
    from mccd.simulation import SimOutput

__all__ = [
    "CHECK_KINDS",
    "CHECK_SENSE",
    "STEP_ARRAYS",
    "AuditCheck",
    "AuditCheckKind",
    "AuditResult",
    "StepLimit",
    "audit",
    "audit_steps",
    "scenario_limits",
    "step_limits",
]


class AuditCheckKind(StrEnum):
    """The audit's checks, in report order."""

    DEVIATION = "deviation"
    DISTANCE_WITHIN = "distance_within"
    DISTANCE_ACROSS = "distance_across"
    NFZ = "nfz"
    CONTAINMENT = "containment"


#: The audit's checks, in report order.
CHECK_KINDS = tuple(AuditCheckKind)

# (what is measured, the pass condition, a short label for tables)
_LABELS = {
    AuditCheckKind.DEVIATION: ("max deviation", "<= delta", "deviation <= delta"),
    AuditCheckKind.DISTANCE_WITHIN: ("min UAV-UAV distance in the cluster", ">= 2 eps", "UAV-UAV >= 2 eps"),
    AuditCheckKind.DISTANCE_ACROSS: (
        "min distance to other clusters' UAVs",
        ">= eps + eps'",
        "other clusters >= 2 eps",
    ),
    AuditCheckKind.NFZ: ("min UAV centre-NFZ distance", ">= eps", "NFZ clearance >= eps"),
    AuditCheckKind.CONTAINMENT: ("min follower barycentric coordinate", "> 0", "in leading triangle"),
}

# The unit of each check's value, limit and margin ("" for the barycentric coordinate, a ratio).
_UNITS = {
    AuditCheckKind.DEVIATION: "m",
    AuditCheckKind.DISTANCE_WITHIN: "m",
    AuditCheckKind.DISTANCE_ACROSS: "m",
    AuditCheckKind.NFZ: "m",
    AuditCheckKind.CONTAINMENT: "",
}

#: The per-step (S + 1, m) array of a `mccd.simulation.SimOutput` that each check reads.
STEP_ARRAYS = {
    AuditCheckKind.DEVIATION: "max_deviation",
    AuditCheckKind.DISTANCE_WITHIN: "min_distance_within",
    AuditCheckKind.DISTANCE_ACROSS: "min_distance_across",
    AuditCheckKind.NFZ: "min_nfz_distance",
    AuditCheckKind.CONTAINMENT: "min_barycentric",
}


#: Which side of its limit each check passes on: "max" ``value <= limit``, "min" ``value >= limit``,
#: "min_strict" ``value > limit``.
CHECK_SENSE: dict[AuditCheckKind, Literal["max", "min", "min_strict"]] = {
    AuditCheckKind.DEVIATION: "max",
    AuditCheckKind.DISTANCE_WITHIN: "min",
    AuditCheckKind.DISTANCE_ACROSS: "min",
    AuditCheckKind.NFZ: "min",
    AuditCheckKind.CONTAINMENT: "min_strict",
}


@dataclass(frozen=True, eq=False)
class StepLimit:
    """The limit of one check for each cluster and the side of it that passes.

    ``sense``: "max" passes ``value <= limit``, "min" passes ``value >= limit``, "min_strict" passes
    ``value > limit``; NaN fails. `fails` and `margin` take values whose last axis is the clusters,
    or any values with their own ``limit`` broadcast against them (one per UAV, say).
    """

    kind: AuditCheckKind
    limit: np.ndarray  # (m,)
    sense: Literal["max", "min", "min_strict"]

    @property
    def short_label(self) -> str:
        """A table label, e.g. "deviation <= delta"."""
        return _LABELS[self.kind][2]

    def fails(self, values: ArrayLike, limit: ArrayLike | None = None) -> np.ndarray:
        """Where ``values`` fail the check (bool, the shape of ``values``)."""
        v = np.asarray(values, dtype=float)
        lim = self.limit if limit is None else np.asarray(limit, dtype=float)
        if self.sense == "max":
            return np.asarray(~(v <= lim))
        return np.asarray(~(v > lim) if self.sense == "min_strict" else ~(v >= lim))

    def margin(self, values: ArrayLike, limit: ArrayLike | None = None) -> np.ndarray:
        """Distance of ``values`` to the limit, positive on the passing side (``limit - value`` for
        "max", ``value - limit`` otherwise)."""
        v = np.asarray(values, dtype=float)
        lim = self.limit if limit is None else np.asarray(limit, dtype=float)
        return np.asarray(lim - v if self.sense == "max" else v - lim)


def step_limits(delta: ArrayLike, eps: ArrayLike) -> tuple[StepLimit, ...]:
    """The limit of every check per cluster, in `CHECK_KINDS` order, from ``delta^j`` and ``eps^j`` (m,)."""
    delta = np.atleast_1d(np.asarray(delta, dtype=float))
    eps = np.atleast_1d(np.asarray(eps, dtype=float))
    m = delta.shape[0]
    # Across clusters: bodies of radius eps^j and eps^k; with one cluster there is no other.
    if m > 1:
        others = np.array([np.max(np.delete(eps, j)) for j in range(m)])
        across_limit = eps + others
    else:
        across_limit = 2.0 * eps
    limit = {
        AuditCheckKind.DEVIATION: delta,
        AuditCheckKind.DISTANCE_WITHIN: 2.0 * eps,
        AuditCheckKind.DISTANCE_ACROSS: across_limit,
        AuditCheckKind.NFZ: eps,
        AuditCheckKind.CONTAINMENT: np.zeros(m),
    }
    return tuple(StepLimit(kind, limit[kind], CHECK_SENSE[kind]) for kind in CHECK_KINDS)


def scenario_limits(scenario: Scenario) -> dict[AuditCheckKind, StepLimit]:
    """`step_limits` of the scenario's clusters, by check."""
    limits = step_limits([c.delta for c in scenario.clusters], [c.eps for c in scenario.clusters])
    return {limit.kind: limit for limit in limits}


@dataclass(frozen=True)
class AuditCheck:
    """One check of one cluster over the whole run.

    ``value`` is the worst value (the largest deviation, the smallest distance or barycentric
    coordinate); ``margin`` is positive when the check passed (``limit - value`` for the deviation,
    ``value - limit`` otherwise). ``capped``: the value is the simulation's distance cutoff, so the
    true smallest distance is at least that.
    """

    kind: AuditCheckKind
    cluster: int
    cluster_name: str
    value: float
    limit: float
    passed: bool
    margin: float
    worst_time: float  # s
    first_failure_time: float | None  # s; None when passed
    failed_steps: int  # recorded steps (of S + 1) at which the check fails
    capped: bool = False

    @property
    def label(self) -> str:
        """What is checked, e.g. "max deviation"."""
        return _LABELS[self.kind][0]

    @property
    def condition(self) -> str:
        """The pass condition, e.g. "<= delta"."""
        return _LABELS[self.kind][1]

    @property
    def short_label(self) -> str:
        """A table label, e.g. "deviation <= delta"."""
        return _LABELS[self.kind][2]

    @property
    def unit(self) -> str:
        """The unit of ``value``, ``limit`` and ``margin``: "m", or "" for the barycentric coordinate."""
        return _UNITS[self.kind]

    @property
    def no_followers(self) -> bool:
        """The containment check of a cluster without followers: nothing to check (its value is inf)."""
        return self.kind == AuditCheckKind.CONTAINMENT and self.value == math.inf

    def amount(self, x: float, digits: int = 6, *, at_least: bool = False) -> str:
        """``x`` with the check's unit, e.g. "0.2472 m"; ``at_least``: ">= " before it (a capped distance)."""
        unit = f" {self.unit}" if self.unit else ""
        return f"{'>= ' if at_least else ''}{x:.{digits}g}{unit}"

    @property
    def upper_bound(self) -> bool:
        """The limit bounds the value from above (it fails above the limit), else from below."""
        return CHECK_SENSE[self.kind] == "max"

    def describe(self) -> str:
        """One line for people."""
        if self.no_followers:
            return f"cluster '{self.cluster_name}': {self.label}: no followers, nothing to check"
        value, margin = self.amount(self.value, at_least=self.capped), self.amount(self.margin, at_least=self.capped)
        when = (
            f"never below the simulation's distance cutoff {self.amount(self.value)}"
            if self.capped
            else f"worst at t = {self.worst_time:.6g} s"
        )
        text = (
            f"cluster '{self.cluster_name}': {self.label} {value} (limit {self.condition} = "
            f"{self.amount(self.limit)}, margin {margin}, {when})"
        )
        if not self.passed:
            text += f": FAILED first at t = {self.first_failure_time:.6g} s ({self.failed_steps} step(s))"
        return text

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (non-finite numbers as None)."""
        return {
            "kind": self.kind,
            "cluster": self.cluster_name,
            "passed": self.passed,
            "value": _finite(self.value),
            "limit": _finite(self.limit),
            "margin": _finite(self.margin),
            "capped": self.capped,
            "worst_time_s": _finite(self.worst_time),
            "first_failure_time_s": _finite(self.first_failure_time),
            "failed_steps": self.failed_steps,
        }


@dataclass(frozen=True, eq=False)
class AuditResult:
    """All checks of a simulation, cluster by cluster in `CHECK_KINDS` order."""

    checks: tuple[AuditCheck, ...]
    cluster_names: tuple[str, ...]
    num_steps: int  # S; the audit looked at S + 1 recorded steps
    duration: float  # s

    @property
    def passed(self) -> bool:
        """Every check of every cluster passed."""
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> tuple[AuditCheck, ...]:
        """The failed checks, in report order."""
        return tuple(c for c in self.checks if not c.passed)

    @property
    def failures_by_time(self) -> tuple[AuditCheck, ...]:
        """The failed checks, earliest failure first."""
        return tuple(sorted(self.failures, key=_failure_time))

    @property
    def first_failure(self) -> AuditCheck | None:
        """The failed check that failed earliest (None when all passed)."""
        failures = self.failures
        return min(failures, key=_failure_time) if failures else None

    def check(self, kind: str, cluster: int | str) -> AuditCheck:
        """The check ``kind`` of ``cluster`` (0-based index or name)."""
        for c in self.checks:
            if c.kind == kind and (c.cluster == cluster or c.cluster_name == cluster):
                return c
        raise KeyError(f"no check {kind!r} for cluster {cluster!r}")

    def for_cluster(self, cluster: int | str) -> tuple[AuditCheck, ...]:
        """The checks of one cluster (0-based index or name)."""
        return tuple(c for c in self.checks if c.cluster == cluster or c.cluster_name == cluster)

    @property
    def max_deviation(self) -> np.ndarray:
        """(m,) largest deviation of each cluster (m)."""
        return np.array([self.check(AuditCheckKind.DEVIATION, j).value for j in range(len(self.cluster_names))])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: verdict, and per cluster the deviation against delta and every check."""
        clusters = []
        for j, name in enumerate(self.cluster_names):
            dev = self.check(AuditCheckKind.DEVIATION, j)
            clusters.append(
                {
                    "name": name,
                    "passed": all(c.passed for c in self.for_cluster(j)),
                    "max_deviation": _finite(dev.value),
                    "delta": _finite(dev.limit),
                    "deviation_ratio": _finite(dev.value / dev.limit) if dev.limit > 0 else None,
                    "checks": [c.to_dict() for c in self.for_cluster(j)],
                }
            )
        return {"passed": self.passed, "num_steps": self.num_steps, "duration_s": self.duration, "clusters": clusters}


def _failure_time(check: AuditCheck) -> float:
    """When a check first failed (inf for one that passed): the order of failure reports."""
    return math.inf if check.first_failure_time is None else check.first_failure_time


def _finite(x: float | None) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def audit_steps(
    step_time: ArrayLike,
    *,
    max_deviation: ArrayLike,
    min_distance_within: ArrayLike,
    min_distance_across: ArrayLike,
    min_nfz_distance: ArrayLike,
    min_barycentric: ArrayLike,
    delta: ArrayLike,
    eps: ArrayLike,
    cluster_names: tuple[str, ...] | list[str] | None = None,
    distance_cutoff: float = math.inf,
) -> AuditResult:
    """Audits per-step records: ``step_time`` (S + 1,) and five (S + 1, m) arrays; ``delta``, ``eps`` (m,).

    ``distance_cutoff`` is the simulation's (distances at or above it were recorded as it); it must
    be at least every distance limit, else the audit cannot tell and raises InvalidInputError.
    """
    t = np.asarray(step_time, dtype=float)
    delta = np.atleast_1d(np.asarray(delta, dtype=float))
    eps = np.atleast_1d(np.asarray(eps, dtype=float))
    m = delta.shape[0]
    if t.ndim != 1 or t.shape[0] < 1:
        raise _core.InvalidInputError(
            f"step_time must be a non-empty 1-D array, got shape {t.shape}", ErrorCode.BAD_SHAPE, field="step_time"
        )
    if delta.shape != (m,) or eps.shape != (m,) or m < 1:
        raise _core.InvalidInputError(
            f"delta and eps must have the same shape (m,), got {delta.shape} and {eps.shape}",
            ErrorCode.BAD_SHAPE,
            field="delta",
        )
    names = tuple(cluster_names) if cluster_names is not None else tuple(f"cluster {j + 1}" for j in range(m))
    if len(names) != m:
        raise _core.InvalidInputError(
            f"{len(names)} cluster names for {m} clusters", ErrorCode.BAD_SHAPE, field="cluster_names"
        )

    limits = step_limits(delta, eps)
    distances = (AuditCheckKind.DISTANCE_WITHIN, AuditCheckKind.DISTANCE_ACROSS)
    needed = float(max(np.max(limit.limit) for limit in limits if limit.kind in distances))
    if not distance_cutoff >= needed:
        raise _core.InvalidInputError(
            f"the simulation's distance_cutoff = {distance_cutoff:g} m is below the audit's distance limit "
            f"{needed:g} m: simulate again with a larger distance_cutoff",
            ErrorCode.OUT_OF_RANGE,
            field="distance_cutoff",
        )

    records = dict(
        zip(
            CHECK_KINDS,
            (max_deviation, min_distance_within, min_distance_across, min_nfz_distance, min_barycentric),
            strict=True,
        )
    )
    columns = np.arange(m)
    per_kind = []
    for step_limit in limits:
        kind, limit = step_limit.kind, step_limit.limit
        values = np.asarray(records[kind], dtype=float)
        if values.shape != (t.shape[0], m):
            raise _core.InvalidInputError(
                f"{kind}: expected shape ({t.shape[0]}, {m}), got {values.shape}", ErrorCode.BAD_SHAPE, field=kind
            )
        nan = np.isnan(values)
        fail = step_limit.fails(values)
        if step_limit.sense == "max":
            worst_row = np.where(nan, np.inf, values).argmax(axis=0)
        else:
            worst_row = np.where(nan, -np.inf, values).argmin(axis=0)
        worst = values[worst_row, columns]
        margin = step_limit.margin(worst)
        failed = np.asarray(fail.any(axis=0))
        first_row = fail.argmax(axis=0)
        count = fail.sum(axis=0)
        capped = np.asarray(worst >= distance_cutoff) if kind in distances else np.zeros(m, dtype=bool)
        per_kind.append((kind, worst, limit, failed, margin, t[worst_row], t[first_row], count, capped))

    checks = []
    for j in range(m):
        for kind, worst, limit, failed, margin, worst_t, first_t, count, capped in per_kind:
            checks.append(
                AuditCheck(
                    kind=kind,
                    cluster=j,
                    cluster_name=names[j],
                    value=float(worst[j]),
                    limit=float(limit[j]),
                    passed=not bool(failed[j]),
                    margin=float(margin[j]),
                    worst_time=float(worst_t[j]),
                    first_failure_time=float(first_t[j]) if failed[j] else None,
                    failed_steps=int(count[j]),
                    capped=bool(capped[j]),
                )
            )
    return AuditResult(checks=tuple(checks), cluster_names=names, num_steps=int(t.shape[0]) - 1, duration=float(t[-1]))


def audit(sim: SimOutput, scenario: Scenario) -> AuditResult:
    """Audits a `mccd.simulation.SimOutput` against the scenario's ``delta^j`` and ``eps^j``.

    Raises InvalidInputError when the simulation's clusters do not match the scenario's.
    """
    expected_sizes = [c.num_uavs for c in scenario.clusters]
    expected_names = [c.name for c in scenario.clusters]
    sizes = [int(n) for n in np.diff(sim.cluster_offsets)]
    if sizes != expected_sizes or list(sim.cluster_names) != expected_names:
        raise _core.InvalidInputError(
            f"the simulation has clusters {list(sim.cluster_names)} with {sizes} UAVs, but scenario "
            f"'{scenario.name}' has {expected_names} with {expected_sizes}",
            ErrorCode.SIM_MISMATCH,
        )
    return audit_steps(
        sim.step_time,
        **{array: sim.arrays[array] for array in STEP_ARRAYS.values()},
        delta=[c.delta for c in scenario.clusters],
        eps=[c.eps for c in scenario.clusters],
        cluster_names=tuple(expected_names),
        distance_cutoff=float(sim.distance_cutoff),
    )
