"""Publication figures of a run: one function per figure, ``f(run) -> matplotlib.figure.Figure``.

``run`` is a `mccd.run_dir.Run` (``mccd.load_run(DIR)``). The figures (`FIGURES`, in report order):

- ``paths``: the airspace, its no-fly zones, the start and goal leading triangles, the planned
  leader paths and formation snapshots at a few times (the paper's Figs. 7 and 10);
- ``positions``: x and y of every UAV against time (Figs. 8, 12);
- ``deviation``: every follower's deviation against its cluster's ``delta`` (Figs. 9, 13);
- ``lambdas``: ``lambda1`` and ``lambda2`` of the desired deformation against ``lambda_min`` (Fig. 11);
- ``clearances``: every distance check of the audit (no-fly zones, other clusters, within the
  cluster) and containment, against the audit's limits.

Limits and verdicts are the audit's (`mccd.audit.audit`), never restated: a failed check is drawn
in red on the figure of its quantity (its limit, its first failure time and its name). A run
without a simulation (no plan was found) has the ``paths`` figure only, showing the scenario.

Figures are built with `matplotlib.figure.Figure` (no pyplot, no global state) in one fixed style,
and `save_figures` writes them as PNG and SVG through `mccd.atomic_write`. Same run, same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import wraps
from io import BytesIO
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon, Rectangle
from matplotlib.typing import RcKeyType

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import write_bytes
from mccd.audit import STEP_ARRAYS, AuditCheck, AuditCheckKind, audit
from mccd.progress import Progress, progress_steps
from mccd.run_dir import FIGURE_NAMES, FIGURES_DIR, SIM_FILE, Run
from mccd.simulation import SimOutput
from mccd.style import (
    AIRSPACE_EDGE,
    FAIL_COLOUR,
    GOAL_LINE,
    LEADER_WAYPOINT_MARKERS,
    LIMIT_COLOUR,
    NFZ_EDGE,
    NFZ_FACE,
    PATH_LINE,
    TRIANGLE_LINE,
    cluster_colour,
)

__all__ = [
    "DEFAULT_DPI",
    "DEFAULT_FORMATS",
    "FIGURES",
    "FIGURE_FORMATS",
    "FigureInfo",
    "clearance_figure",
    "deviation_figure",
    "figure_bytes",
    "figure_names",
    "lambda_figure",
    "paths_figure",
    "positions_figure",
    "render_figures",
    "save_figures",
]

#: Resolution of the PNG files (dots per inch); at 7 in wide a figure is 1050 px wide.
DEFAULT_DPI = 150
#: The formats `save_figures` can write, and those it writes by default.
FIGURE_FORMATS = ("png", "svg", "pdf")
DEFAULT_FORMATS = ("png", "svg")

_WIDTH = 7.0  # in: a two-column figure of a paper
_FORBIDDEN = "#EFEFEF"  # the side of a limit where a check fails
_FORBIDDEN_FAILED = "#F9D6D6"
_KEY_COLOUR = "#444444"  # legend entries that explain a style, not a cluster
# Dates and creator fields make files differ between identical runs; leave them out.
_METADATA: dict[str, dict[str, str | None]] = {
    "png": {},
    "svg": {"Date": None},
    "pdf": {"CreationDate": None, "ModDate": None},
}
_RC: dict[RcKeyType, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.titlelocation": "left",
    "axes.labelsize": 9.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "axes.axisbelow": True,
    "grid.color": "#E3E3E3",
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.2,
    "mathtext.default": "regular",
    "savefig.facecolor": "white",
    "svg.hashsalt": "mccd",  # fixed SVG element ids: the same run gives the same file
}

_P = ParamSpec("_P")
_R = TypeVar("_R")


@contextmanager
def _style() -> Iterator[None]:
    """matplotlib's defaults plus the figures' style, whatever the caller's rcParams."""
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        matplotlib.rcParams.update(_RC)
        yield


def _styled(function: Callable[_P, _R]) -> Callable[_P, _R]:
    """Builds the figure inside `_style` (matplotlib reads rcParams when an artist is made)."""

    @wraps(function)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        with _style():
            return function(*args, **kwargs)

    return wrapper


# --------------------------------------------------------------------------------------------
# What the figures share


def _plain(user_text: str) -> str:
    """Names as matplotlib shows them literally: ``$`` would start mathtext, a leading ``_`` hides a
    legend entry."""
    text = user_text.replace("$", r"\$")
    return f" {text}" if text.startswith("_") else text


def _require_sim(run: Run, figure: str) -> SimOutput:
    if run.sim is None:
        raise _core.InvalidInputError(
            f"{run.directory}: the run has no simulation ({SIM_FILE}); the '{figure}' figure needs one",
            ErrorCode.RUN_DIRECTORY,
            field=SIM_FILE,
        )
    return run.sim


def _waypoint_times(run: Run) -> np.ndarray:
    """(K,) times of the plan's waypoints (s), with the durations the run flew; [0] without a plan."""
    if run.plan is None or run.plan.num_steps == 0:
        return np.zeros(1)
    return np.concatenate([[0.0], np.cumsum(run.step_durations().durations)])


def _mark_waypoints(ax: Axes, times: np.ndarray) -> None:
    """Faint vertical lines at the waypoint times, where one step ends and the next begins."""
    for t in times[1:-1]:
        ax.axvline(t, color="#BBBBBB", lw=0.5, ls=":", zorder=0)


def _grid(fig: Figure, panels: int, *, sharex: bool = True) -> list[Axes]:
    """``panels`` axes in one or two columns; unused cells are hidden."""
    ncols = 1 if panels == 1 else 2
    nrows = math.ceil(panels / ncols)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=sharex)
    flat: list[Axes] = list(axes.flat)
    for ax in flat[panels:]:
        ax.set_visible(False)
    for ax in flat[max(panels - ncols, 0) : panels]:
        ax.set_xlabel("time (s)")
    return flat[:panels]


def _lines(ax: Axes, t: np.ndarray, values: np.ndarray, **style: object) -> None:
    """One line per column of ``values`` (T, n) against ``t`` (T,), as one collection (fast)."""
    if values.shape[1] == 0:
        return
    segments = np.stack([np.broadcast_to(t, values.T.shape), values.T], axis=-1)
    ax.add_collection(LineCollection(list(segments), **style))  # type: ignore[arg-type]
    ax.autoscale_view()


def _forbidden_side(ax: Axes, check: AuditCheck) -> None:
    """Shades where the check fails (red when it did); call once the y limits are final."""
    lo, hi = ax.get_ylim()
    colour = _FORBIDDEN if check.passed else _FORBIDDEN_FAILED
    if check.upper_bound:
        ax.axhspan(check.limit, max(hi, check.limit), color=colour, lw=0, zorder=0)
    else:
        ax.axhspan(min(lo, check.limit), check.limit, color=colour, lw=0, zorder=0)
    ax.set_ylim(lo, hi)


def _limit_line(ax: Axes, check: AuditCheck, label: str) -> None:
    """The check's limit: dark and dashed when it held, red and solid when it failed."""
    if check.passed:
        ax.axhline(check.limit, color=LIMIT_COLOUR, lw=1.0, ls="--", label=label)
    else:
        ax.axhline(check.limit, color=FAIL_COLOUR, lw=1.6, label=f"{label}: FAILED")


def _first_failures(ax: Axes, checks: Sequence[AuditCheck], duration: float) -> None:
    """For each failed check: a red line at its first failure time, with the check named."""
    failed = [c for c in checks if not c.passed and c.first_failure_time is not None]
    for row, c in enumerate(sorted(failed, key=lambda c: c.first_failure_time or 0.0)):
        t = float(c.first_failure_time or 0.0)
        ax.axvline(t, color=FAIL_COLOUR, lw=1.0, ls="-.")
        right = duration > 0 and t > 0.6 * duration
        ax.text(
            t,
            0.95 - 0.2 * row,
            f" FAILED: {c.short_label} ({_plain(c.cluster_name)}) \n first at t = {t:.4g} s ",
            transform=ax.get_xaxis_transform(),
            ha="right" if right else "left",
            va="top",
            color=FAIL_COLOUR,
            fontsize=7.5,
            fontweight="bold",
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85, "pad": 1.0},
            in_layout=False,
            zorder=6,
        )


def _failure_title(ax: Axes, text: str, checks: Sequence[AuditCheck]) -> None:
    if all(c.passed for c in checks):
        ax.set_title(text)
    else:
        ax.set_title(f"{text}: FAILED", color=FAIL_COLOUR, fontweight="bold")


# --------------------------------------------------------------------------------------------
# Leader paths and formations (Figs. 7, 10)


def _draw_airspace(ax: Axes, run: Run, *, names: bool) -> None:
    """Airspace bounds and no-fly zones, equal axes."""
    a = run.scenario.spec.airspace
    ax.add_patch(Rectangle((a.xmin, a.ymin), a.xmax - a.xmin, a.ymax - a.ymin, fill=False, ec=AIRSPACE_EDGE, lw=0.9))
    for nfz in run.scenario.spec.nfz:
        vertices = np.asarray(nfz.vertices, dtype=float)
        ax.add_patch(Polygon(vertices, closed=True, fc=NFZ_FACE, ec=NFZ_EDGE, lw=0.8, hatch="///", zorder=1))
        if names:
            cx, cy = vertices.mean(axis=0)
            ax.text(cx, cy, _plain(nfz.name), ha="center", va="center", fontsize=7, style="italic", color="#333333")
    pad = 0.03 * max(a.xmax - a.xmin, a.ymax - a.ymin)
    ax.set_xlim(a.xmin - pad, a.xmax + pad)
    ax.set_ylim(a.ymin - pad, a.ymax + pad)
    ax.set_aspect("equal")
    ax.grid(False)


def _draw_paths(ax: Axes, run: Run, *, alpha: float = 1.0) -> None:
    if run.plan is None:
        return
    w = run.plan.waypoints
    for j in range(w.shape[1]):
        for l, marker in enumerate(LEADER_WAYPOINT_MARKERS):
            ax.plot(
                w[:, j, l, 0],
                w[:, j, l, 1],
                color=cluster_colour(j),
                ls=PATH_LINE,
                lw=1.0,
                marker=marker,
                ms=3.5,
                mfc="white",  # hollow: filled markers are UAVs
                mew=0.8,
                alpha=alpha,
                zorder=2,
            )


def _goal_formation(run: Run, j: int) -> np.ndarray:
    """(N, 2) the cluster's formation at the goal: its initial layout under the start -> goal map
    (docs/deformation.md#the-affine-map)."""
    c = run.scenario.clusters[j]
    q, d = _core.affine_map(c.start, c.goal)
    return np.asarray(c.positions @ q.T + d.reshape(1, 2))


def _draw_formation(
    ax: Axes, points: np.ndarray, j: int, *, fill: bool, ls: str = TRIANGLE_LINE, size: float = 4.0
) -> None:
    """A cluster's UAVs (N, 2), leaders first, and its leading triangle."""
    colour = cluster_colour(j)
    ax.add_patch(
        Polygon(points[:3], closed=True, fc=colour if fill else "none", alpha=0.15 if fill else 1.0, lw=0, zorder=2)
    )
    ax.add_patch(Polygon(points[:3], closed=True, fill=False, ec=colour, lw=1.1, ls=ls, zorder=3))
    ax.scatter(points[3:, 0], points[3:, 1], s=size, color=colour, lw=0, zorder=4)
    ax.scatter(points[:3, 0], points[:3, 1], s=3 * size, color=colour, marker="^", lw=0, zorder=4)


def _snapshot_times(sim: SimOutput, times: Sequence[float] | None, count: int) -> list[int]:
    """Indices of the stored samples nearest to ``times`` (default: ``count`` evenly spaced inner times)."""
    t = sim.sample_time
    wanted = np.linspace(0.0, float(t[-1]), count + 2)[1:-1] if times is None else np.asarray(times, dtype=float)
    return [int(np.abs(t - x).argmin()) for x in wanted]


@_styled
def paths_figure(run: Run, *, times: Sequence[float] | None = None, snapshots: int = 4) -> Figure:
    """The airspace, no-fly zones, start (solid) and goal (dashed) leading triangles and formations,
    the planned leader paths (dotted, a hollow marker per leader at the waypoints), and (with a
    simulation) the formations flown at ``times`` (s; default ``snapshots`` evenly spaced times),
    paper Figs. 7 and 10. Line styles are `mccd.style`'s, one meaning each."""
    scenario, sim = run.scenario, run.sim
    samples = _snapshot_times(sim, times, snapshots) if sim is not None else []
    if samples:
        ncols = 1 if len(samples) == 1 else 2
        nrows = math.ceil(len(samples) / ncols)
        fig = Figure(figsize=(_WIDTH, 0.6 + max(3.9, 1.95 * nrows)), layout="constrained")
        grid = fig.add_gridspec(nrows, 2 + ncols)
        main = fig.add_subplot(grid[:, :2])
        snaps = [fig.add_subplot(grid[k // ncols, 2 + k % ncols]) for k in range(len(samples))]
    else:
        fig = Figure(figsize=(5.0, 5.2), layout="constrained")
        main, snaps = fig.add_subplot(), []

    _draw_airspace(main, run, names=True)
    _draw_paths(main, run)
    for j, c in enumerate(scenario.clusters):
        _draw_formation(main, c.positions, j, fill=True)
        _draw_formation(main, _goal_formation(run, j), j, fill=False, ls=GOAL_LINE)
    main.set_xlabel("x (m)")
    main.set_ylabel("y (m)")
    main.set_title(f"{_plain(scenario.name)}: {'leader paths' if run.plan is not None else 'no plan'}")

    if sim is not None:
        offsets = sim.cluster_offsets
        for ax, k in zip(snaps, samples, strict=True):
            _draw_airspace(ax, run, names=False)
            _draw_paths(ax, run, alpha=0.2)
            for j in range(sim.num_clusters):
                _draw_formation(ax, sim.positions[k, offsets[j] : offsets[j + 1], :2], j, fill=True, size=2.0)
            ax.set_title(f"t = {sim.sample_time[k]:.4g} s", fontsize=8.5)
            ax.tick_params(labelleft=False, labelbottom=False)  # the main panel has the scale

    handles: list[Patch | Line2D] = [
        Patch(fc=cluster_colour(j), label=_plain(c.name)) for j, c in enumerate(scenario.clusters)
    ]
    # What each marker and line style stands for (each style one thing, in every panel).
    key: list[Any] = [
        Line2D([], [], color=_KEY_COLOUR, marker="^", ls="none", ms=4, mew=0, label="leader"),
        Line2D([], [], color=_KEY_COLOUR, marker="o", ls="none", ms=2.5, mew=0, label="follower"),
        Line2D(
            [],
            [],
            color=_KEY_COLOUR,
            lw=1.1,
            ls=TRIANGLE_LINE,
            label="leading triangle" + (" (start, at t)" if samples else " (start)"),
        ),
        Line2D([], [], color=_KEY_COLOUR, lw=1.1, ls=GOAL_LINE, label="goal leading triangle"),
    ]
    labels = [str(h.get_label()) for h in handles + key]
    if run.plan is not None:
        # One entry: the dotted line with leader 1's, 2's and 3's waypoint marker.
        key.append(
            tuple(
                Line2D([], [], color=_KEY_COLOUR, lw=1.0, ls=PATH_LINE, marker=m, ms=3.5, mfc="white", mew=0.8)
                for m in LEADER_WAYPOINT_MARKERS
            )
        )
        labels.append("planned path of leader 1, 2, 3")
    if scenario.spec.nfz:
        key.append(Patch(fc=NFZ_FACE, ec=NFZ_EDGE, hatch="///", label="no-fly zone"))
        labels.append("no-fly zone")
    fig.legend(
        handles + key,
        labels,
        loc="outside lower center",
        ncols=min(len(labels), 4),
        handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)},
        handlelength=3.0,
    )

    result = audit(sim, scenario) if sim is not None else None
    if result is not None and not result.passed:
        first = result.failures_by_time[0]
        more = len(result.failures) - 1
        when = f"from t = {first.first_failure_time:.4g} s"
        fig.suptitle(
            f"audit FAILED: {first.short_label} ({_plain(first.cluster_name)}) {when}"
            + (f" and {more} more check(s)" if more else ""),
            color=FAIL_COLOUR,
            fontsize=8.5,
            fontweight="bold",
        )
    return fig


# --------------------------------------------------------------------------------------------
# Positions (Figs. 8, 12)


@_styled
def positions_figure(run: Run) -> Figure:
    """x and y of every UAV against time, one row per cluster (leaders thick), paper Figs. 8 and 12."""
    sim = _require_sim(run, "positions")
    m = sim.num_clusters
    fig = Figure(figsize=(_WIDTH, 0.7 + 1.75 * m), layout="constrained")
    axes = fig.subplots(m, 2, sharex=True, squeeze=False)
    t, offsets = sim.sample_time, sim.cluster_offsets
    waypoints = _waypoint_times(run)
    for j, name in enumerate(sim.cluster_names):
        colour = cluster_colour(j)
        for axis, label in enumerate(("x", "y")):
            ax = axes[j, axis]
            values = sim.positions[:, offsets[j] : offsets[j + 1], axis]
            _lines(ax, t, values[:, 3:], colors=colour, linewidths=0.6, alpha=0.45)
            _lines(ax, t, values[:, :3], colors=colour, linewidths=1.5)
            _mark_waypoints(ax, waypoints)
            ax.set_ylabel(f"{label} (m)")
            ax.set_title(f"{_plain(name)}: {label}")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
        ax.set_xlim(float(t[0]), float(t[-1]))
    fig.legend(
        handles=[
            Line2D([], [], color=_KEY_COLOUR, lw=1.5, label="leaders"),
            Line2D([], [], color=_KEY_COLOUR, lw=0.6, alpha=0.6, label="followers"),
            Line2D([], [], color="#BBBBBB", lw=0.5, ls=":", label="waypoint times"),
        ],
        loc="outside lower center",
        ncols=3,
    )
    return fig


# --------------------------------------------------------------------------------------------
# Deviation (Figs. 9, 13)


@_styled
def deviation_figure(run: Run, *, log: bool = True) -> Figure:
    """Every follower's deviation from its global desired position against time, the cluster's
    largest deviation at every integration step (what the audit judges, leaders included) and
    ``delta``, one panel per cluster (paper Figs. 9 and 13). ``log``: logarithmic y axis."""
    sim = _require_sim(run, "deviation")
    result = audit(sim, run.scenario)
    m = sim.num_clusters
    nrows = math.ceil(m / (1 if m == 1 else 2))
    fig = Figure(figsize=(_WIDTH, 0.4 + 2.4 * nrows), layout="constrained")
    axes = _grid(fig, m)
    followers = np.asarray(sim.follower_uavs)
    waypoints = _waypoint_times(run)
    for j, ax in enumerate(axes):
        check = result.check(AuditCheckKind.DEVIATION, j)
        lo, hi = sim.cluster_offsets[j], sim.cluster_offsets[j + 1]
        columns = followers[(followers >= lo) & (followers < hi)]
        colour = cluster_colour(j)
        _lines(ax, sim.sample_time, sim.deviation[:, columns], colors=colour, linewidths=0.6, alpha=0.5)
        worst = sim.arrays[STEP_ARRAYS[AuditCheckKind.DEVIATION]][:, j]
        ax.plot(sim.step_time, worst, color=colour, lw=1.4)
        _limit_line(ax, check, "delta")
        _mark_waypoints(ax, waypoints)
        top = max(check.limit, float(np.nanmax(worst)) if np.isfinite(worst).any() else check.limit)
        if log:
            ax.set_yscale("log", nonpositive="mask")
            ax.set_ylim(check.limit * 1e-3, top * 3.0)
        else:
            ax.set_ylim(0.0, top * 1.15)
        ax.set_xlim(float(sim.step_time[0]), float(sim.step_time[-1]))
        _forbidden_side(ax, check)
        _first_failures(ax, [check], sim.duration)
        _failure_title(ax, rf"{_plain(sim.cluster_names[j])} ($\delta$ = {check.limit:.4g} m)", [check])
        ax.set_ylabel("deviation (m)")
    handles = [
        Line2D([], [], color=_KEY_COLOUR, lw=0.6, alpha=0.6, label="each follower"),
        Line2D([], [], color=_KEY_COLOUR, lw=1.4, label="largest in the cluster (leaders too), every step"),
        Line2D([], [], color=LIMIT_COLOUR, lw=1.0, ls="--", label=r"$\delta$"),
    ]
    if not all(result.check(AuditCheckKind.DEVIATION, j).passed for j in range(m)):
        handles.append(Line2D([], [], color=FAIL_COLOUR, lw=1.6, label=r"$\delta$ exceeded (audit failed)"))
        handles.append(Line2D([], [], color=FAIL_COLOUR, lw=1.0, ls="-.", label="first failure"))
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 3))
    return fig


# --------------------------------------------------------------------------------------------
# lambda1, lambda2 (Fig. 11)


@_styled
def lambda_figure(run: Run) -> Figure:
    """``lambda1`` and ``lambda2`` (singular values of the desired Q(t),
    docs/deformation.md#polar-decomposition) against time, with the cluster's ``lambda_min``, one
    panel per cluster (paper Fig. 11)."""
    sim = _require_sim(run, "lambdas")
    m = sim.num_clusters
    nrows = math.ceil(m / (1 if m == 1 else 2))
    fig = Figure(figsize=(_WIDTH, 0.4 + 2.2 * nrows), layout="constrained")
    axes = _grid(fig, m)
    waypoints = _waypoint_times(run)
    for j, ax in enumerate(axes):
        colour = cluster_colour(j)
        lambda_min = run.scenario.clusters[j].lambda_min
        ax.plot(sim.step_time, sim.lambda1[:, j], color=colour, lw=1.4, label=r"$\lambda_1$")
        ax.plot(sim.step_time, sim.lambda2[:, j], color=colour, lw=1.4, ls="--", label=r"$\lambda_2$")
        ax.axhline(lambda_min, color=LIMIT_COLOUR, lw=1.0, ls="--", label=rf"$\lambda_{{min}}$ = {lambda_min:.4g}")
        _mark_waypoints(ax, waypoints)
        low = min(lambda_min, float(np.nanmin(sim.lambda1[:, j])))
        high = max(1.0, float(np.nanmax(sim.lambda2[:, j])))
        span = high - low
        ax.set_ylim(low - 0.1 * span - 0.05, high + 0.1 * span + 0.05)
        lo, hi = ax.get_ylim()
        ax.axhspan(lo, lambda_min, color=_FORBIDDEN, lw=0, zorder=0)
        ax.set_ylim(lo, hi)
        ax.set_xlim(float(sim.step_time[0]), float(sim.step_time[-1]))
        ax.set_title(f"{_plain(sim.cluster_names[j])}: deformation")
        ax.set_ylabel("singular value of Q")
        ax.legend(loc="lower right", ncols=3)
    return fig


# --------------------------------------------------------------------------------------------
# Clearances (the audit's distance checks and containment)

# (check, panel title, y label, what a panel without a line means when there is nothing to measure)
_CLEARANCE_PANELS = (
    (AuditCheckKind.NFZ, "no-fly zones: closest UAV centre", "distance (m)", "no no-fly zones"),
    (AuditCheckKind.DISTANCE_ACROSS, "other clusters: closest UAV", "distance (m)", "one cluster: no other cluster"),
    (AuditCheckKind.DISTANCE_WITHIN, "within the cluster: closest UAV pair", "distance (m)", ""),
    (AuditCheckKind.CONTAINMENT, "followers in the leading triangle", "smallest barycentric coord.", "no followers"),
)


@_styled
def clearance_figure(run: Run) -> Figure:
    """Per audit check (no-fly zones, other clusters, within the cluster, containment): each
    cluster's value at every integration step against the audit's limit for it."""
    sim = _require_sim(run, "clearances")
    result = audit(sim, run.scenario)
    fig = Figure(figsize=(_WIDTH, 8.0), layout="constrained")
    axes = fig.subplots(len(_CLEARANCE_PANELS), 1, sharex=True, squeeze=False)[:, 0]
    t = sim.step_time
    waypoints = _waypoint_times(run)
    cutoff = float(sim.distance_cutoff)
    for ax, (kind, title, ylabel, empty) in zip(axes, _CLEARANCE_PANELS, strict=True):
        values = np.asarray(sim.arrays[STEP_ARRAYS[kind]], dtype=float)
        checks = [result.check(kind, j) for j in range(sim.num_clusters)]
        capped = kind in (AuditCheckKind.DISTANCE_WITHIN, AuditCheckKind.DISTANCE_ACROSS)
        # A series that never drops below the cutoff only says "at least the cutoff": no line.
        shown = [j for j in range(sim.num_clusters) if np.isfinite(values[:, j]).any() and not checks[j].capped]
        for j in shown:
            series = np.where(np.isfinite(values[:, j]), values[:, j], np.nan)
            ax.plot(t, series, color=cluster_colour(j), lw=1.2, label=_plain(sim.cluster_names[j]))
        limits: dict[float, list[AuditCheck]] = {}
        for c in checks:
            limits.setdefault(c.limit, []).append(c)
        for limit, group in limits.items():
            failed = [c for c in group if not c.passed]
            names = "" if len(limits) == 1 else f" ({', '.join(_plain(c.cluster_name) for c in group)})"
            _limit_line(ax, failed[0] if failed else group[0], f"limit {limit:.4g} ({group[0].condition}){names}")
        if capped and any(np.any(values[:, j] >= cutoff) for j in range(sim.num_clusters)):
            ax.axhline(cutoff, color="#999999", lw=0.8, ls=":", label=f"recorded up to {cutoff:.4g} m")
        if not shown:
            # No line: nothing to measure (no NFZ, no other cluster, no follower) or never within the cutoff.
            nothing = not capped or (kind == AuditCheckKind.DISTANCE_ACROSS and sim.num_clusters == 1)
            note = empty if nothing else f"never closer than {cutoff:.4g} m (distances are recorded up to that)"
            ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center", va="center", color="#666666")
        finite = values[:, shown][np.isfinite(values[:, shown])] if shown else np.zeros(0)
        low = min([c.limit for c in checks] + ([float(finite.min())] if finite.size else []))
        high = max([c.limit for c in checks] + ([float(finite.max())] if finite.size else []) + [0.0])
        if capped:
            high = max(high, cutoff)
        span = max(high - min(low, 0.0), 1e-9)
        ax.set_ylim(min(low, 0.0) - 0.05 * span, high + 0.08 * span)
        for c in checks:
            _forbidden_side(ax, c)
        _mark_waypoints(ax, waypoints)
        _first_failures(ax, checks, sim.duration)
        _failure_title(ax, title, checks)
        ax.set_ylabel(ylabel)
        # Beside the panel, not on it: inside, it would cover a curve wherever one runs.
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(float(t[0]), float(t[-1]))
    return fig


# --------------------------------------------------------------------------------------------
# The list of figures and writing them


@dataclass(frozen=True)
class FigureInfo:
    """One figure of a run: its file name (without extension), title, caption and function."""

    name: str
    title: str
    caption: str
    function: Callable[[Run], Figure]
    needs_simulation: bool


#: Every figure, in report order, by file name (`mccd.run_dir.FIGURE_NAMES`).
FIGURES: dict[str, FigureInfo] = {
    f.name: f
    for f in (
        FigureInfo(
            "paths",
            "Leader paths and formations",
            "The airspace and its no-fly zones; each cluster's start (solid) and goal (dashed) leading "
            "triangle and formation, its leaders' planned paths (dotted; a hollow circle, square or diamond "
            "at the waypoints of leader 1, 2 or 3) and, on the right, the formations flown at four times "
            "(solid) (paper Figs. 7 and 10).",
            paths_figure,
            False,
        ),
        FigureInfo(
            "positions",
            "Positions against time",
            "x and y of every UAV of each cluster against time; leaders thick, followers thin, dotted "
            "lines at the waypoint times (paper Figs. 8 and 12).",
            positions_figure,
            True,
        ),
        FigureInfo(
            "deviation",
            "Deviation from the desired formation",
            "Each follower's distance to its global desired position, and the cluster's largest deviation "
            "at every integration step (what the audit judges), against the cluster's delta; the shaded "
            "side of delta fails (paper Figs. 9 and 13).",
            deviation_figure,
            True,
        ),
        FigureInfo(
            "lambdas",
            "Deformation: lambda1 and lambda2",
            "The singular values lambda1 <= lambda2 of each cluster's desired deformation Q(t) against "
            "the cluster's lambda_min (paper Fig. 11).",
            lambda_figure,
            True,
        ),
        FigureInfo(
            "clearances",
            "Clearances against the audit's limits",
            "Each cluster's smallest distance to a no-fly zone, to another cluster's UAVs and between its "
            "own UAVs, and its followers' smallest barycentric coordinate, at every integration step, "
            "against the audit's limits; the shaded side of a limit fails.",
            clearance_figure,
            True,
        ),
    )
}
assert tuple(FIGURES) == FIGURE_NAMES, "mccd.run_dir.FIGURE_NAMES lists the figures of mccd.plots"


def figure_names(run: Run) -> tuple[str, ...]:
    """The figures this run has: all of them with a simulation, else ``paths`` only."""
    return tuple(name for name, f in FIGURES.items() if run.sim is not None or not f.needs_simulation)


def figure_bytes(fig: Figure, fmt: str = "png", *, dpi: float = DEFAULT_DPI) -> bytes:
    """The figure as a file of format ``fmt`` (`FIGURE_FORMATS`), without dates: same figure, same
    bytes. A figure with a layout engine is laid out once, and keeps that layout for every format."""
    _check_formats([fmt])
    _freeze_layout(fig)
    buffer = BytesIO()
    with _style():
        fig.savefig(buffer, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
    return buffer.getvalue()


def _freeze_layout(fig: Figure) -> None:
    """Lays the figure out once (when it has a layout engine) and keeps that layout: with an engine,
    matplotlib lays out and draws the figure twice per file, and the layout of a figure saved before
    differs slightly. The engine is then removed, not set to "none": matplotlib's placeholder for
    "none" still costs a draw per file."""
    if fig.get_layout_engine() is None:
        return
    with _style():
        fig.draw_without_rendering()
    fig.set_layout_engine(None)
    if fig.get_layout_engine() is not None:  # an rcParams default layout came back instead
        fig.set_layout_engine("none")


def _check_formats(formats: Sequence[str]) -> None:
    for fmt in formats:
        if fmt not in FIGURE_FORMATS:
            raise _core.InvalidInputError(
                f"figure format must be one of {', '.join(FIGURE_FORMATS)}, got {fmt!r}",
                ErrorCode.INVALID_ARGUMENT,
                field="formats",
            )


def _rendered(
    run: Run, formats: Sequence[str], dpi: float, progress: Progress
) -> Iterator[tuple[str, dict[str, bytes]]]:
    """(name, {format: file bytes}) for every figure of the run, one at a time."""
    _check_formats(formats)
    names = figure_names(run)
    with progress_steps(progress, len(names), "rendering figures") as step:
        for name in names:
            fig = FIGURES[name].function(run)
            yield name, {fmt: figure_bytes(fig, fmt, dpi=dpi) for fmt in formats}
            step()


def render_figures(
    run: Run, *, formats: Sequence[str] = ("png",), dpi: float = DEFAULT_DPI, progress: Progress = True
) -> dict[str, dict[str, bytes]]:
    """Every figure of the run (`figure_names`) in each format, as file bytes: ``{name: {format: bytes}}``."""
    return dict(_rendered(run, formats, dpi, progress))


def save_figures(
    run: Run,
    directory: str | Path | None = None,
    *,
    formats: Sequence[str] = DEFAULT_FORMATS,
    dpi: float = DEFAULT_DPI,
    progress: Progress = True,
) -> list[Path]:
    """Writes ``directory/figures/<name>.<format>`` for every figure of the run (`figure_names`) and
    format, atomically; ``directory`` defaults to the run's. Returns the paths written, figure by
    figure. ``progress``: True shows a bar on a terminal, a callable gets the fraction done."""
    _check_formats(formats)
    out = Path(run.directory if directory is None else directory) / FIGURES_DIR
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, files in _rendered(run, formats, dpi, progress):
        for fmt, data in files.items():
            path = out / f"{name}.{fmt}"
            write_bytes(path, data)
            paths.append(path)
    return paths
