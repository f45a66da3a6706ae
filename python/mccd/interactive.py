"""The interactive view of a run: one self-contained plotly HTML, no server and no network.

Over the airspace, its bounds and no-fly zones, the planned leader paths and the start and goal
leading triangles, a time slider (and play button) moves every UAV and every leading triangle
through the flight. Hovering a UAV shows its number in its cluster, the cluster and its deviation
from its desired position at that time; a UAV whose deviation exceeds the audit's ``delta`` has a
red outline. The flight is shown at `MAX_FRAMES` times at most (evenly spread over the stored
samples, the last one included), which keeps the file small: plotly.js (about 4.8 MB) plus
roughly 1 kB per frame and 30 UAVs. A run without a simulation shows the scenario, and the plan
when there is one, without a slider.

`flight_view_html` returns the HTML (plotly.js inline); `write_flight_view` writes
``DIR/flight.html`` (`mccd.run_dir.FLIGHT_VIEW_FILE`). plotly is imported only when called.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np

from mccd import _core
from mccd.atomic_write import write_text
from mccd.audit import AuditCheckKind, audit
from mccd.run_dir import FLIGHT_VIEW_FILE, Run
from mccd.style import (
    AIRSPACE_EDGE,
    FAIL_COLOUR,
    GOAL_LINE,
    LEADER_WAYPOINT_MARKERS,
    NFZ_EDGE,
    NFZ_FACE,
    PATH_LINE,
    TRIANGLE_LINE,
    cluster_colour,
)

__all__ = ["DIV_ID", "MAX_FRAMES", "flight_view", "flight_view_html", "write_flight_view"]

#: Most frames (times) the view holds.
MAX_FRAMES = 150
#: The id of the view's ``<div>``: fixed, so that the same run gives the same file.
DIV_ID = "mccd-flight-view"
_FRAME_MS = 60  # play speed: 150 frames in 9 s
_AXIS = {"gridcolor": "#E5E5E5", "zeroline": False, "linecolor": "#444444", "ticks": "outside"}
_DECIMALS = 3  # mm: positions and deviations are rounded to this in the file
# plotly's names for mccd.style's line styles and (hollow) waypoint markers
_DASH = {"solid": "solid", "dashed": "dash", "dotted": "dot"}
_OPEN_MARKER = {"o": "circle-open", "s": "square-open", "D": "diamond-open"}
_KEY_COLOUR = "#444444"  # the legend's key to the styles: not a cluster's colour
_KEY_RANK = 2000  # after the clusters (plotly's default legendrank is 1000)


def _frames(sample_time: np.ndarray) -> np.ndarray:
    """Indices of at most MAX_FRAMES samples, evenly spread, first and last included."""
    count = min(int(sample_time.shape[0]), MAX_FRAMES)
    return np.unique(np.linspace(0, sample_time.shape[0] - 1, count).round().astype(int))


def _closed(points: np.ndarray) -> tuple[list[float], list[float]]:
    """x and y of a closed polygon through ``points`` (n, 2)."""
    ring = np.vstack([points, points[:1]]).round(_DECIMALS)
    return ring[:, 0].tolist(), ring[:, 1].tolist()


def _static_traces(run: Run) -> list[dict[str, Any]]:
    """Airspace, no-fly zones, planned leader paths, start and goal triangles."""
    a = run.scenario.spec.airspace
    traces: list[dict[str, Any]] = [
        {
            "type": "scatter",
            "x": [a.xmin, a.xmax, a.xmax, a.xmin, a.xmin],
            "y": [a.ymin, a.ymin, a.ymax, a.ymax, a.ymin],
            "mode": "lines",
            "line": {"color": AIRSPACE_EDGE, "width": 1},
            "name": "airspace",
            "hoverinfo": "skip",
            "showlegend": False,
        }
    ]
    for nfz in run.scenario.spec.nfz:
        x, y = _closed(np.asarray(nfz.vertices, dtype=float))
        traces.append(
            {
                "type": "scatter",
                "x": x,
                "y": y,
                "mode": "lines",
                "fill": "toself",
                "fillcolor": NFZ_FACE,
                "line": {"color": NFZ_EDGE, "width": 1},
                "name": _text(nfz.name),
                "legendgroup": "nfz",
                "hovertemplate": "no-fly zone %{fullData.name}<extra></extra>",
                "showlegend": False,
            }
        )
    for j, c in enumerate(run.scenario.clusters):
        colour = cluster_colour(j)
        for label, triangle, dash in (("start", c.start, TRIANGLE_LINE), ("goal", c.goal, GOAL_LINE)):
            x, y = _closed(np.asarray(triangle))
            traces.append(
                {
                    "type": "scatter",
                    "x": x,
                    "y": y,
                    "mode": "lines",
                    "line": {"color": colour, "width": 1, "dash": _DASH[dash]},
                    "opacity": 0.6,
                    "name": _text(f"{c.name} {label}"),
                    "legendgroup": c.name,
                    "hoverinfo": "skip",
                    "showlegend": False,
                }
            )
        if run.plan is not None:
            w = run.plan.waypoints[:, j].round(_DECIMALS)  # (K, 3, 2)
            for l in range(3):
                traces.append(
                    {
                        "type": "scatter",
                        "x": w[:, l, 0].tolist(),
                        "y": w[:, l, 1].tolist(),
                        "mode": "lines+markers",
                        "line": {"color": colour, "width": 1, "dash": _DASH[PATH_LINE]},
                        "marker": {"size": 6, "color": colour, "symbol": _OPEN_MARKER[LEADER_WAYPOINT_MARKERS[l]]},
                        "opacity": 0.45,
                        "name": _text(f"{c.name} leader {l + 1} path"),
                        "legendgroup": c.name,
                        "hovertemplate": "%{fullData.name}<br>(%{x}, %{y}) m<extra></extra>",
                        "showlegend": False,
                    }
                )
    return traces


def _key_traces(run: Run) -> list[dict[str, Any]]:
    """Legend entries without data that say what each marker and line style means (in grey)."""
    line = {"color": _KEY_COLOUR, "width": 1.5}
    entries: list[tuple[str, dict[str, Any]]] = [
        ("leader", {"mode": "markers", "marker": {"color": _KEY_COLOUR, "size": 10, "symbol": "triangle-up"}}),
        ("follower", {"mode": "markers", "marker": {"color": _KEY_COLOUR, "size": 6}}),
        ("leading triangle (start, flown)", {"mode": "lines", "line": {**line, "dash": _DASH[TRIANGLE_LINE]}}),
        ("goal triangle", {"mode": "lines", "line": {**line, "dash": _DASH[GOAL_LINE]}}),
    ]
    if run.plan is not None:
        entries += [
            (
                f"leader {l + 1} path (planned)",
                {
                    "mode": "lines+markers",
                    "line": {**line, "width": 1, "dash": _DASH[PATH_LINE]},
                    "marker": {"color": _KEY_COLOUR, "size": 6, "symbol": _OPEN_MARKER[marker]},
                },
            )
            for l, marker in enumerate(LEADER_WAYPOINT_MARKERS)
        ]
    if run.scenario.spec.nfz:
        entries.append(
            ("no-fly zone", {"mode": "lines", "fill": "toself", "fillcolor": NFZ_FACE, "line": {"color": NFZ_EDGE}})
        )
    return [
        {
            "type": "scatter",
            "x": [None],
            "y": [None],
            "name": name,
            "legendrank": _KEY_RANK,
            "hoverinfo": "skip",
            **style,
        }
        for name, style in entries
    ]


def _initial_traces(run: Run) -> list[dict[str, Any]]:
    """Without a simulation: each cluster at its start, as the dynamic traces would show it."""
    traces = []
    for j, c in enumerate(run.scenario.clusters):
        traces += _cluster_traces(j, c.name, c.positions, None, np.inf, full=True)
    return traces


def _cluster_traces(
    j: int, name: str, points: np.ndarray, deviation: np.ndarray | None, delta: float, *, full: bool
) -> list[dict[str, Any]]:
    """A cluster at one time: its leading triangle and its UAVs (N, 2), leaders first, with their
    deviations (N,) (None: not flown). Without ``full``, only what changes from frame to frame."""
    x, y = _closed(points[:3])
    xy = points.round(_DECIMALS)
    triangle: dict[str, Any] = {"type": "scatter", "x": x, "y": y}
    uavs: dict[str, Any] = {"type": "scatter", "x": xy[:, 0].tolist(), "y": xy[:, 1].tolist()}
    if deviation is not None:
        over = ~(deviation <= delta)
        uavs["customdata"] = deviation.round(_DECIMALS + 1).tolist()
        uavs["marker"] = {"line": {"color": "white", "width": 0.5}}
        if over.any():  # a red outline on the UAVs beyond delta
            uavs["marker"]["line"] = {
                "color": [FAIL_COLOUR if o else "white" for o in over],
                "width": [2.5 if o else 0.5 for o in over],
            }
    if not full:
        return [triangle, uavs]
    colour = cluster_colour(j)
    n = points.shape[0]
    triangle.update(
        mode="lines",
        fill="toself",
        fillcolor=_transparent(colour, 0.15),
        line={"color": colour, "width": 1.5},
        name=_text(f"{name} leading triangle"),
        legendgroup=name,
        hoverinfo="skip",
        showlegend=False,
    )
    hover = "" if deviation is None else "<br>deviation %{customdata:.4f} m"
    uavs.update(
        mode="markers",
        text=[str(i) for i in range(1, n + 1)],
        name=_text(name),
        legendgroup=name,
        hovertemplate=f"UAV %{{text}} of %{{fullData.name}}<br>(%{{x:.2f}}, %{{y:.2f}}) m{hover}<extra></extra>",
    )
    uavs["marker"] = {
        "color": colour,
        "size": [10] * 3 + [6] * (n - 3),
        "symbol": ["triangle-up"] * 3 + ["circle"] * (n - 3),
        **uavs.get("marker", {"line": {"color": "white", "width": 0.5}}),
    }
    return [triangle, uavs]


def _text(user_text: str) -> str:
    """Names as plotly shows them: its labels read HTML tags and entities, names are plain text."""
    return html.escape(user_text, quote=False)


def _transparent(colour: str, alpha: float) -> str:
    r, g, b = (int(colour[k : k + 2], 16) for k in (1, 3, 5))
    return f"rgba({r}, {g}, {b}, {alpha})"


def flight_view(run: Run) -> dict[str, Any]:
    """The view as a plotly figure dictionary (``data``, ``layout``, ``frames``)."""
    scenario, sim = run.scenario, run.sim
    static = _static_traces(run)
    a = scenario.spec.airspace
    pad = 0.03 * max(a.xmax - a.xmin, a.ymax - a.ymin)
    title = _text(f"{scenario.name}: {run.status}")
    layout: dict[str, Any] = {
        "title": {"text": title, "x": 0.02},
        "paper_bgcolor": "white",
        "plot_bgcolor": "white",
        "font": {"family": "DejaVu Sans, Arial, sans-serif", "size": 12},
        "height": 680,
        "margin": {"l": 60, "r": 20, "t": 60, "b": 40},
        "xaxis": {"title": {"text": "x (m)"}, "range": [a.xmin - pad, a.xmax + pad], "constrain": "domain", **_AXIS},
        "yaxis": {"title": {"text": "y (m)"}, "range": [a.ymin - pad, a.ymax + pad], "scaleanchor": "x", **_AXIS},
        # Beside the map, top right: below it, the legend would cover the slider's "t = ... s".
        "legend": {"orientation": "v", "x": 1.02, "xanchor": "left", "y": 1.0, "yanchor": "top"},
        "hovermode": "closest",
    }
    if sim is None:
        return {"data": static + _initial_traces(run) + _key_traces(run), "layout": layout, "frames": []}

    result = audit(sim, scenario)
    deltas = [result.check(AuditCheckKind.DEVIATION, j).limit for j in range(sim.num_clusters)]
    offsets = sim.cluster_offsets
    dynamic = list(range(len(static), len(static) + 2 * sim.num_clusters))

    def at(k: int, full: bool) -> list[dict[str, Any]]:
        data = []
        for j, name in enumerate(sim.cluster_names):
            lo, hi = offsets[j], offsets[j + 1]
            data += _cluster_traces(j, name, sim.positions[k, lo:hi, :2], sim.deviation[k, lo:hi], deltas[j], full=full)
        return data

    indices = _frames(sim.sample_time)
    times = [f"{sim.sample_time[k]:.6g}" for k in indices]
    frames = [{"name": name, "data": at(k, False), "traces": dynamic} for name, k in zip(times, indices, strict=True)]
    if not result.passed:
        layout["title"]["text"] += " (audit FAILED)"
        layout["title"]["font"] = {"color": FAIL_COLOUR}
    steps = [
        {
            "label": f"{float(name):.1f}",
            "method": "animate",
            "args": [
                [name],
                {"mode": "immediate", "frame": {"duration": 0, "redraw": False}, "transition": {"duration": 0}},
            ],
        }
        for name in times
    ]
    play = {"frame": {"duration": _FRAME_MS, "redraw": False}, "fromcurrent": True, "transition": {"duration": 0}}
    pause = {"mode": "immediate", "frame": {"duration": 0, "redraw": False}, "transition": {"duration": 0}}
    layout["sliders"] = [
        {"active": 0, "currentvalue": {"prefix": "t = ", "suffix": " s"}, "pad": {"t": 40}, "steps": steps}
    ]
    layout["updatemenus"] = [
        {
            "type": "buttons",
            "direction": "left",
            "x": 0.0,
            "y": 0.0,
            "xanchor": "right",
            "yanchor": "top",
            "pad": {"t": 48, "r": 10},
            "showactive": False,
            "buttons": [
                {"label": "play", "method": "animate", "args": [None, play]},
                {"label": "pause", "method": "animate", "args": [[None], pause]},
            ],
        }
    ]
    return {"data": static + at(int(indices[0]), True) + _key_traces(run), "layout": layout, "frames": frames}


def flight_view_html(run: Run, *, full_html: bool, view: dict[str, Any] | None = None) -> str:
    """The view as HTML with plotly.js inline: a whole page (``full_html``) or a ``<div>`` to embed
    in one (`mccd.report` does). ``view``: `flight_view` of the run, when the caller has it already.
    Raises NotAvailableError when plotly is not installed."""
    try:
        import plotly.io as pio  # type: ignore[import-untyped]  # plotly ships no type information
    except ImportError as exc:
        raise _core.NotAvailableError(f"the interactive view needs plotly ({exc}): pip install plotly") from None
    return str(
        pio.to_html(
            flight_view(run) if view is None else view,
            full_html=full_html,
            include_plotlyjs=True,
            div_id=DIV_ID,
            validate=False,
            auto_play=False,
            config={"displaylogo": False, "responsive": True},
        )
    )


def write_flight_view(run: Run, path: str | Path | None = None) -> Path:
    """Writes the view as a standalone page to ``path`` (default ``DIR/flight.html``), atomically."""
    out = Path(run.directory / FLIGHT_VIEW_FILE if path is None else path)
    write_text(out, flight_view_html(run, full_html=True))
    return out
