"""The bundled scenarios the benchmarks run (files under ``scenarios/``), in report order."""

from __future__ import annotations

__all__ = ["INFEASIBLE_SCENARIOS", "PLANNER_SCENARIOS"]

#: Every solvable bundled scenario, from the paper's two cases to eight clusters (R^12 to R^48).
PLANNER_SCENARIOS = (
    "paper_case1",
    "paper_case2",
    "three_clusters_crossing",
    "four_clusters_square_swap",
    "narrow_channel",
    "eight_sparse_clusters",
    "eight_sparse_clusters_uneven",
    "two_clusters_diagonal_box",
)

#: Scenarios without a plan, which the A* must diagnose.
INFEASIBLE_SCENARIOS = ("infeasible_walled_goal", "infeasible_deformation")
