"""The look shared by every picture of a run: the figures (`mccd.plots`), the animation
(`mccd.animation`), the interactive view (`mccd.interactive`) and the report (`mccd.report`).

A colour per cluster, the colour of a failure, and what each line style and marker stands for,
defined here once; the renderers read them, so that a cluster, a goal or a path looks the same
in every picture. No plotting imports here.
"""

from __future__ import annotations

__all__ = [
    "AIRSPACE_EDGE",
    "CLUSTER_COLOURS",
    "FAIL_COLOUR",
    "GOAL_LINE",
    "LEADER_WAYPOINT_MARKERS",
    "LIMIT_COLOUR",
    "NFZ_EDGE",
    "NFZ_FACE",
    "OK_COLOUR",
    "PATH_LINE",
    "TRIANGLE_LINE",
    "WARN_COLOUR",
    "cluster_colour",
    "rgb",
]

#: The colour of each cluster, in order (hex RGB). Okabe-Ito's colour-blind-safe palette without
#: its vermillion, then brown, olive and grey: red is kept for failures only.
CLUSTER_COLOURS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#8C564B", "#BCBD22", "#7F7F7F")
#: A failed check: its limit, its first failure time, its verdict; in the animation, whatever is
#: violated at that moment. Nothing else is drawn in it.
FAIL_COLOUR = "#D62728"
#: A verdict that holds.
OK_COLOUR = "#1A7F37"
#: A verdict that cannot be shown (an incomplete run directory: the report's amber banner).
WARN_COLOUR = "#B06000"
#: A limit that holds.
LIMIT_COLOUR = "#333333"
#: No-fly zones.
NFZ_FACE = "#C8C8C8"
NFZ_EDGE = "#555555"
#: The airspace's bounds (a thin solid line: dashed and dotted lines mean the goal and the paths).
AIRSPACE_EDGE = "#222222"

# Line styles of the maps (paths figure, animation, interactive view), one meaning each, in
# matplotlib's names (`mccd.interactive` maps them to plotly's).
#: A leading triangle where the cluster is: at the start, or at the time a panel or frame shows.
TRIANGLE_LINE = "solid"
#: The goal leading triangle.
GOAL_LINE = "dashed"
#: A planned leader path (straight between waypoints).
PATH_LINE = "dotted"
#: The waypoint markers of the planned paths of leaders 1, 2 and 3 (matplotlib's names), drawn
#: hollow: filled markers are UAVs (a triangle a leader, a dot a follower).
LEADER_WAYPOINT_MARKERS = ("o", "s", "D")


def cluster_colour(cluster: int) -> str:
    """The colour of cluster ``cluster`` (0-based); the palette repeats after eight clusters."""
    return CLUSTER_COLOURS[cluster % len(CLUSTER_COLOURS)]


def rgb(colour: str) -> tuple[int, int, int]:
    """``"#RRGGBB"`` as (R, G, B) integers in 0..255."""
    return int(colour[1:3], 16), int(colour[3:5], 16), int(colour[5:7], 16)
