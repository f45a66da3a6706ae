"""The pictures of a run agree: a cluster has one colour, and a line style one meaning, in the
animation (GIF), the figures (matplotlib) and the interactive view (plotly).

Colours are read from what each renderer builds (its artists, its plotly traces, the GIF's
pixels), not from the palette, and compared across renderers.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PathCollection, PolyCollection
from matplotlib.colors import to_hex
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from PIL import Image

import mccd
from mccd import animation, interactive, plots
from mccd.flight_frames import flight_frames
from mccd.style import FAIL_COLOUR, GOAL_LINE, LEADER_WAYPOINT_MARKERS, PATH_LINE, TRIANGLE_LINE, rgb
from scenario_helpers import SCENARIOS

GIF_DPI = 80  # the default: leader markers large enough to have pixels of their own colour


def _flown(tmp_path_factory, scenario: str) -> mccd.Run:
    out = tmp_path_factory.mktemp(scenario)
    outcome = mccd.run_pipeline(SCENARIOS / f"{scenario}.toml", out, report=False, progress=False)
    assert outcome.status == "ok"
    return mccd.load_run(out)


@pytest.fixture(scope="module")
def three(tmp_path_factory) -> mccd.Run:
    """Three clusters (about 1 s): the first three colours of the palette."""
    return _flown(tmp_path_factory, "three_clusters_crossing")


def _hex(colour) -> str:
    return to_hex(colour, keep_alpha=False).lower()


def _gif_scene_colours(run: mccd.Run) -> dict[str, set[str]]:
    """Per cluster name, the colours the animation's artists give its UAVs and leading triangle."""
    scene = animation._Scene(run, flight_frames(run.sim, run.scenario, 2), GIF_DPI)
    offsets = run.sim.cluster_offsets
    leaders = scene._leader_marks.get_facecolors()  # 3 per cluster, in cluster order
    followers = scene._follower_dots.get_facecolors()  # every follower, in cluster order
    follower_uavs = np.asarray(run.sim.follower_uavs)
    triangles = scene._triangles.get_edgecolor()
    colours: dict[str, set[str]] = {}
    for j, name in enumerate(run.sim.cluster_names):
        mine = (follower_uavs >= offsets[j]) & (follower_uavs < offsets[j + 1])
        colours[name] = {_hex(c) for c in leaders[3 * j : 3 * j + 3]} | {_hex(c) for c in followers[mine]}
        colours[name].add(_hex(triangles[j]))
    return colours


def _matplotlib_colours(run: mccd.Run) -> dict[str, set[str]]:
    """Per cluster name, its colours in the paths figure (start formation, legend), the deviation
    figure (its panel's lines) and the clearance figure (its lines)."""
    colours: dict[str, set[str]] = {name: set() for name in run.sim.cluster_names}
    paths = plots.paths_figure(run)
    for handle in paths.legends[0].legend_handles:
        if isinstance(handle, Patch) and handle.get_label() in colours:
            colours[handle.get_label()].add(_hex(handle.get_facecolor()))
    main = paths.axes[0]
    scatters = [c for c in main.collections if isinstance(c, PathCollection)]
    # Per cluster: start followers, start leaders, goal followers, goal leaders (`_draw_formation`).
    for j, name in enumerate(run.sim.cluster_names):
        for collection in scatters[4 * j : 4 * j + 4]:
            colours[name] |= {_hex(c) for c in collection.get_facecolors()}
    deviation = plots.deviation_figure(run)
    for ax in deviation.axes:
        if not ax.get_visible():
            continue
        name = next(n for n in colours if ax.get_title(loc="left").startswith(n))
        worst = [line for line in ax.lines if len(line.get_xdata()) == len(run.sim.step_time)]  # the largest deviation
        colours[name] |= {_hex(line.get_color()) for line in worst}
        for collection in ax.collections:
            if isinstance(collection, LineCollection):
                colours[name] |= {_hex(c) for c in collection.get_colors()}
    for ax in plots.clearance_figure(run).axes:
        for line in ax.lines:
            if line.get_label() in colours:
                colours[line.get_label()].add(_hex(line.get_color()))
    return colours


def _plotly_colours(run: mccd.Run) -> dict[str, set[str]]:
    """Per cluster name, the colours of its UAVs, leading triangle and paths in the plotly view."""
    colours: dict[str, set[str]] = {name: set() for name in run.sim.cluster_names}
    for trace in interactive.flight_view(run)["data"]:
        group = trace.get("legendgroup")
        if group not in colours:
            continue
        for part in ("marker", "line"):
            if part in trace and "color" in trace[part]:
                colours[group].add(_hex(trace[part]["color"]))
    return colours


def test_a_cluster_has_one_colour_in_the_gif_the_figures_and_the_flight_view(three):
    gif, figures, view = _gif_scene_colours(three), _matplotlib_colours(three), _plotly_colours(three)
    names = three.sim.cluster_names
    for name in names:
        assert len(gif[name]) == 1, f"{name}: several colours in the animation {gif[name]}"
        assert len(figures[name]) == 1, f"{name}: several colours in the figures {figures[name]}"
        assert len(view[name]) == 1, f"{name}: several colours in the flight view {view[name]}"
        assert gif[name] == figures[name] == view[name], (
            f"{name}: GIF {gif[name]}, figures {figures[name]}, view {view[name]}"
        )
    # distinct clusters, none of them the failure red
    assert len({next(iter(gif[n])) for n in names}) == len(names)
    assert _hex(FAIL_COLOUR) not in set().union(*gif.values())


def test_the_gif_shows_each_cluster_in_its_colour(three, tmp_path):
    """In the GIF's pixels (not only its artists): every cluster's colour is there, exactly."""
    path = animation.write_animation(three, tmp_path / "flight.gif", fps=2, length_s=1, dpi=GIF_DPI, progress=False)
    with Image.open(path) as image:
        first = np.asarray(image.convert("RGB"), dtype=int)
    for name, colours in _matplotlib_colours(three).items():
        (colour,) = colours
        exact = int(np.all(first == np.array(rgb(colour)), axis=-1).sum())
        assert exact >= 10, f"{name}: {colour} has {exact} pixels in the GIF's first frame"


def test_violations_have_the_failure_colour_in_every_picture():
    assert animation.VIOLATION_RED == rgb(FAIL_COLOUR)


# --------------------------------------------------------------------------------------------
# Line styles: one meaning each, said in the legend; legends beside what they explain


_NAMES = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dashdot"}


def _style(ls: str) -> str:
    return _NAMES.get(ls, ls)


@pytest.fixture(scope="module")
def case2(tmp_path_factory) -> mccd.Run:
    """Paper case 2 (about 0.2 s without a report): the run where the clearance legend covered a curve."""
    return _flown(tmp_path_factory, "paper_case2")


def test_each_line_style_of_the_paths_figure_means_one_thing_and_the_legend_says_which(case2):
    fig = plots.paths_figure(case2)
    main = fig.axes[0]
    # The planned leader paths: all dotted, told apart by a hollow marker per leader.
    paths = [line for line in main.lines if len(line.get_xdata()) == case2.plan.waypoints.shape[0]]
    assert len(paths) == 3 * len(case2.scenario.clusters)
    assert {_style(line.get_linestyle()) for line in paths} == {PATH_LINE}
    for j in range(len(case2.scenario.clusters)):
        assert [line.get_marker() for line in paths[3 * j : 3 * j + 3]] == list(LEADER_WAYPOINT_MARKERS)
    assert {line.get_markerfacecolor() for line in paths} == {"white"}
    # The leading triangles: start solid, goal dashed (outlines: unfilled polygons of three vertices).
    outlines = [p for p in main.patches if isinstance(p, Polygon) and not p.get_fill()]
    assert [_style(p.get_linestyle()) for p in outlines] == [TRIANGLE_LINE, GOAL_LINE] * len(case2.scenario.clusters)
    assert len({TRIANGLE_LINE, GOAL_LINE, PATH_LINE}) == 3
    # The legend: one meaning per line style, and every style drawn is in it.
    meanings: dict[str, set[str]] = {}
    legend = fig.legends[0]
    for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
        parts = handle if isinstance(handle, tuple) else (handle,)
        for part in parts:
            if isinstance(part, Line2D) and part.get_linestyle() not in ("None", "none", ""):
                meanings.setdefault(_style(part.get_linestyle()), set()).add(text.get_text())
    assert all(len(labels) == 1 for labels in meanings.values()), meanings
    assert set(meanings) == {TRIANGLE_LINE, GOAL_LINE, PATH_LINE}
    assert "goal" in next(iter(meanings[GOAL_LINE])) and "path" in next(iter(meanings[PATH_LINE]))


def _overlaps(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


@pytest.mark.parametrize("name", ["clearances", "lambdas", "deviation", "positions"])
def test_no_legend_covers_a_curve(case2, name):
    fig = plots.FIGURES[name].function(case2)
    canvas = FigureCanvasAgg(fig)
    with plots._style():  # drawn as the files are, fonts and layout included
        canvas.draw()
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        box = legend.get_window_extent(renderer)
        for line in ax.lines:
            if line.get_transform() != ax.transData:
                continue  # limits and waypoint times: axhline / axvline across the whole panel
            points = line.get_transform().transform(line.get_xydata())
            inside = (
                (points[:, 0] > box.x0) & (points[:, 0] < box.x1) & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)
            )
            assert not inside.any(), f"{name}, '{ax.get_title(loc='left')}': the legend covers '{line.get_label()}'"
    if name == "clearances":  # beside each panel, clear of anything drawn in it
        for ax in fig.axes:
            assert not _overlaps(ax.get_legend().get_window_extent(renderer), ax.get_window_extent(renderer))


def test_the_gif_and_the_flight_view_use_the_same_line_styles(case2):
    scene = animation._Scene(case2, flight_frames(case2.sim, case2.scenario, 2), 30)
    collections = scene.figure.axes[0].collections

    def same(collection, style: str) -> bool:
        reference = LineCollection([], linestyles=style, linewidths=collection.get_linewidth())
        return collection.get_linestyle() == reference.get_linestyle()

    paths = [c for c in collections if isinstance(c, LineCollection)]
    assert len(paths) == 1 and same(paths[0], PATH_LINE)
    polygons = [c for c in collections if isinstance(c, PolyCollection)]
    goal, moving = polygons  # the goal triangles, then the leading triangles that move
    assert same(goal, GOAL_LINE) and same(moving, TRIANGLE_LINE) and moving is scene._triangles

    plotly_dash = {"solid": "solid", "dashed": "dash", "dotted": "dot"}
    styles: dict[str, set[str]] = {}
    for trace in interactive.flight_view(case2)["data"]:
        name = trace.get("name", "")
        kind = next((k for k in ("start", "goal", "path") if name.endswith((f" {k}", f" {k} (planned)"))), None)
        if kind is not None and "line" in trace:
            styles.setdefault(kind, set()).add(trace["line"].get("dash", "solid"))
    assert styles == {
        "start": {plotly_dash[TRIANGLE_LINE]},
        "goal": {plotly_dash[GOAL_LINE]},
        "path": {plotly_dash[PATH_LINE]},
    }


def test_the_flight_view_has_a_key_to_its_styles_beside_the_map(case2):
    view = interactive.flight_view(case2)
    shown = [t["name"] for t in view["data"] if t.get("showlegend", True)]
    for words in ("leader", "follower", "leading triangle", "goal triangle", "leader 1 path", "no-fly zone"):
        assert any(name.startswith(words) for name in shown), (words, shown)
    legend = view["layout"]["legend"]
    # Right of the plotting area (paper x > 1), vertical: below it, it covered the slider's "t = 0.0 s".
    assert legend["orientation"] == "v" and legend["x"] >= 1.0 and legend["xanchor"] == "left"
