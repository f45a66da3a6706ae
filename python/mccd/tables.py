"""The rows of the tables that ``mccd check``, ``mccd run`` and the run report show, as text.

The terminal (`mccd.cli.printing`, rich tables) and the HTML report (`mccd.report`) both build their
tables from these columns and rows, so the two always show the same numbers the same way.
"""

from __future__ import annotations

import numpy as np

from mccd.audit import AuditCheck, AuditCheckKind, AuditResult
from mccd.scenario import Scenario

__all__ = ["AUDIT_COLUMNS", "MARGINS_COLUMNS", "audit_notes", "audit_row", "audit_rows", "margins_rows"]

#: The margins table: one row per cluster (docs/deformation.md#theorem-1-margins; Theorem 3).
MARGINS_COLUMNS = (
    "cluster",
    "N",
    "d_s",
    "d_b",
    "delta_max",
    "delta",
    "lambda_min",
    "A Hurwitz (max Re)",
    "Thm 3 (max Re)",
)

#: The audit table: one row per cluster and check (`mccd.audit`).
AUDIT_COLUMNS = ("cluster", "check", "worst", "limit", "margin", "at t (s)", "result", "first failure t (s)")


# d_b (the followers' distance to the leading triangle's edges) and the followers' matrix A have
# nothing to measure without followers: they are not inf and -inf, they do not exist.
_NO_FOLLOWERS = "no followers"


def margins_rows(scenario: Scenario) -> list[tuple[str, ...]]:
    """Per cluster: name, N, d_s, d_b, delta_max, delta (m), lambda_min, A Hurwitz and Theorem 3 verdicts
    ("no followers" for d_b and A of a cluster without followers)."""
    rows: list[tuple[str, ...]] = []
    for c in scenario.clusters:
        m, w, s = c.margins, c.weights, c.stability
        rows.append(
            (
                c.name,
                str(c.num_uavs),
                f"{m.d_s:.4f}",
                _NO_FOLLOWERS if not c.num_followers else f"{m.d_b:.4f}",
                f"{m.delta_max:.4f}",
                f"{m.delta:.4f}",
                f"{m.lambda_min:.4f}",
                _NO_FOLLOWERS
                if not c.num_followers
                else f"{'yes' if w.hurwitz else 'NO'} ({w.max_real_eigenvalue:.3g})",
                f"{'stable' if s.stable else 'UNSTABLE'} ({s.max_real_part:.3g})",
            )
        )
    return rows


def audit_row(c: AuditCheck) -> tuple[str, ...]:
    """One check: cluster, check, worst value, limit, margin (with their unit), when, verdict, first failure.

    A distance the simulation capped at its cutoff is ">= cutoff", and its margin ">= cutoff - limit"
    (see `audit_notes`); the containment check of a cluster without followers says so."""
    if c.no_followers:
        return (c.cluster_name, c.short_label, "no followers", c.amount(c.limit, 4), "-", "-", "pass", "")
    return (
        c.cluster_name,
        c.short_label,
        c.amount(c.value, 4, at_least=c.capped),
        c.amount(c.limit, 4),
        c.amount(c.margin, 4, at_least=c.capped),
        "-" if c.capped or not np.isfinite(c.value) else f"{c.worst_time:.4g}",
        "pass" if c.passed else "FAIL",
        "" if c.passed else f"{c.first_failure_time:.4g} ({c.failed_steps} steps)",
    )


def audit_rows(result: AuditResult) -> list[tuple[str, ...]]:
    """Every check of the audit, in report order (`audit_row`)."""
    return [audit_row(c) for c in result.checks]


def audit_notes(result: AuditResult) -> list[str]:
    """What the audit table's numbers mean, where a number alone does not say it."""
    notes = ["margin: how far the worst value stays from its limit, on the passing side (negative: failed)"]
    cutoffs = sorted({c.value for c in result.checks if c.capped})
    if cutoffs:
        shown = " and ".join(f"{x:.4g} m" for x in cutoffs)
        notes.append(
            f"'>= {cutoffs[0]:.4g} m': the distance never fell below {shown}, the simulation's distance cutoff (it "
            "records no larger distance): the smallest distance is at least that, and the margin at least the "
            "cutoff less the limit"
        )
    if any(c.kind == AuditCheckKind.CONTAINMENT and not c.no_followers for c in result.checks):
        notes.append(
            "in leading triangle: the smallest barycentric coordinate of a follower in its leaders' triangle "
            "(no unit; above 0 is inside)"
        )
    return notes
