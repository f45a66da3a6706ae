"""The animation of a flight (``mccd animate``): a GIF, or an MP4 when ffmpeg is available.

`write_animation` draws a run's simulated flight at evenly spaced times (`mccd.flight_frames`):
the airspace bounds, the no-fly zones, the planned leader paths and goal triangles (faint), the
leading triangles, leaders and followers, a time stamp and the worst audit margins of the moment.
Whatever the audit finds violated at a frame is drawn in `VIOLATION_RED`, a colour nothing else
uses: the UAVs whose own deviation or containment fails, the whole cluster for a check known per
cluster (distances, no-fly zones) and the leading triangle of a cluster with any failure.

Speed: the figure and its artists are made once, and everything that does not move (axes, ticks,
legend, no-fly zones, paths) is drawn once into a background; each frame restores it, draws the
moving artists with their new data on the Agg canvas and hands its RGBA buffer to the encoder, so
memory does not grow with the number of frames. GIF frames are mapped to one fixed palette
(`mccd.gif_stream`); MP4 frames are piped to ffmpeg (imageio-ffmpeg). The file is written beside
the target and renamed over it when complete (`mccd.atomic_write`), so an error or Ctrl-C leaves
no half-written animation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mccd._core import ErrorCode, InvalidInputError, NotAvailableError
from mccd.atomic_write import atomic_binary, atomic_path, refuse_to_overwrite_inputs, refuse_unwritable
from mccd.audit import CHECK_KINDS, AuditCheckKind
from mccd.flight_frames import FlightFrames, flight_frames
from mccd.progress import Progress, progress_steps
from mccd.run_dir import ANIMATION_FILE, PLAN_FILE, SCENARIO_FILE, SIM_FILE, SUMMARY_FILE, Run
from mccd.style import (
    AIRSPACE_EDGE,
    FAIL_COLOUR,
    GOAL_LINE,
    NFZ_EDGE,
    NFZ_FACE,
    PATH_LINE,
    TRIANGLE_LINE,
    cluster_colour,
    rgb,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DEFAULT_DPI",
    "DEFAULT_FPS",
    "DEFAULT_LENGTH_S",
    "FORMATS",
    "MAX_GIF_FPS",
    "VIOLATION_RED",
    "ffmpeg_exe",
    "frame_count",
    "write_animation",
]

#: Frames per second of the animation.
DEFAULT_FPS: float = 15
#: Seconds the whole flight takes in the animation.
DEFAULT_LENGTH_S: float = 10
#: Pixels per inch of the figure, 6 in high (480 pixels) and 8.8 in wide for a square airspace.
DEFAULT_DPI = 80
#: GIF delays are whole centiseconds, and viewers slow frames shorter than 2 cs down to 10 cs.
MAX_GIF_FPS = 50.0
#: The suffixes `write_animation` writes.
FORMATS = (".gif", ".mp4")
#: The colour of violations, and of nothing else (RGB): the failure colour of every picture.
VIOLATION_RED = rgb(FAIL_COLOUR)

_INSTALL_FFMPEG = (
    "MP4 needs ffmpeg: install imageio-ffmpeg (pip install imageio-ffmpeg, or mccd[video]; it ships an "
    "ffmpeg), or point IMAGEIO_FFMPEG_EXE at an ffmpeg binary; or write a .gif"
)
_FIG_HEIGHT_IN = 6.0
_MAP_HEIGHT_IN = 5.3
_PANEL_WIDTH_IN = 2.5
_MARGIN_IN = 0.45
_MACRO_BLOCK = 16  # H.264 encodes 16 x 16 blocks; both sides of every frame are multiples of it
# Marker diameters (points): the UAV bodies (2 eps) to scale, within these bounds, and at most
# this fraction of the smallest initial UAV-UAV distance so that dense clusters stay readable.
_MIN_MARKER_PT, _MAX_MARKER_PT, _SPACING_FRACTION = 1.5, 7.0, 0.8
_LEADER_SCALE, _VIOLATION_SCALE = 1.7, 1.5
_MARGIN_LABELS = {
    AuditCheckKind.DEVIATION: "deviation",
    AuditCheckKind.DISTANCE_WITHIN: "UAV-UAV",
    AuditCheckKind.DISTANCE_ACROSS: "other clusters",
    AuditCheckKind.NFZ: "no-fly zones",
    AuditCheckKind.CONTAINMENT: "in triangle",
}


def ffmpeg_exe() -> str:
    """The ffmpeg that imageio-ffmpeg finds (``IMAGEIO_FFMPEG_EXE``, its own, the system's).
    Raises NotAvailableError (code ``not-available``) saying what to install when there is none."""
    try:
        import imageio_ffmpeg  # type: ignore[import-untyped]  # no type information
    except ImportError:
        raise NotAvailableError(f"{_INSTALL_FFMPEG} (imageio-ffmpeg is not installed)") from None
    try:
        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError as exc:
        raise NotAvailableError(f"{_INSTALL_FFMPEG} ({exc})") from None


def frame_count(fps: float, length_s: float) -> int:
    """Frames of an animation ``length_s`` seconds long at ``fps`` frames per second (at least 2)."""
    return max(2, round(fps * length_s))


def write_animation(
    run: Run,
    path: str | Path | None = None,
    *,
    fps: float = DEFAULT_FPS,
    length_s: float = DEFAULT_LENGTH_S,
    dpi: int = DEFAULT_DPI,
    progress: Progress = True,
) -> Path:
    """Writes the animation of ``run`` (an `mccd.load_run` result) to ``path`` and returns it.

    ``path``: a ``.gif`` or ``.mp4`` file (default: `ANIMATION_FILE` in the run directory). The
    whole flight takes ``length_s`` seconds at ``fps`` frames per second (at least 2 frames).
    ``progress``: True shows a bar on stderr (only on a terminal: `mccd.progress.bars_drawn`), a
    callable receives the fraction done, False/None shows nothing. Raises InvalidInputError for another suffix, bad
    settings, a run without a simulation or a path that is one of the run's files;
    NotAvailableError for an MP4 without ffmpeg.
    """
    target = Path(run.directory / ANIMATION_FILE if path is None else path)
    suffix = target.suffix.lower()
    if suffix not in FORMATS:
        raise InvalidInputError(
            f"{target}: an animation is a {' or '.join(FORMATS)} file, not '{target.suffix or target.name}'",
            ErrorCode.INVALID_ARGUMENT,
            field="path",
        )
    max_fps = MAX_GIF_FPS if suffix == ".gif" else math.inf
    if not (math.isfinite(fps) and 0 < fps <= max_fps):
        limit = f" and at most {MAX_GIF_FPS:g} for a GIF" if suffix == ".gif" else ""
        raise InvalidInputError(f"fps must be a number > 0{limit}, got {fps}", ErrorCode.OUT_OF_RANGE, field="fps")
    if not (math.isfinite(length_s) and length_s > 0):
        raise InvalidInputError(
            f"length_s must be a number > 0, got {length_s}", ErrorCode.OUT_OF_RANGE, field="length_s"
        )
    if not (isinstance(dpi, int) and 10 <= dpi <= 600):
        raise InvalidInputError(f"dpi must be an integer in [10, 600], got {dpi}", ErrorCode.OUT_OF_RANGE, field="dpi")
    if run.sim is None:
        raise InvalidInputError(
            f"{run.directory}: the run has no simulation ({SIM_FILE}; its status is '{run.status}'), "
            "so there is no flight to animate",
            ErrorCode.RUN_DIRECTORY,
            field=SIM_FILE,
        )
    inputs = [run.directory / name for name in (SCENARIO_FILE, PLAN_FILE, SIM_FILE, SUMMARY_FILE)]
    refuse_to_overwrite_inputs([target], inputs, field="path")
    refuse_unwritable([target], field="path")
    if suffix == ".mp4":
        ffmpeg_exe()  # before any work

    with _interrupts_between_frames() as interrupted:
        frames = flight_frames(run.sim, run.scenario, frame_count(fps, length_s))
        scene = _Scene(run, frames, dpi)
        with (
            _encoder(target, suffix, scene, fps) as encode,
            progress_steps(progress, frames.num_frames, f"animating {run.scenario.name}", "frame") as tick,
        ):
            for f in range(frames.num_frames):
                interrupted()
                encode(scene.render(f))
                tick()
            interrupted()
    return target


@contextmanager
def _interrupts_between_frames() -> Iterator[Callable[[], None]]:
    """Holds Ctrl-C (SIGINT) while a frame is drawn and encoded; the function it gives raises
    KeyboardInterrupt if one came. A Ctrl-C inside matplotlib's C++ drawing code can come out as
    another error ("Invalid affine transformation matrix"), which would reach the user as a
    traceback. Only in the main thread, and only while Python's own handler is installed."""
    import signal
    import threading

    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield lambda: None
        return
    pending: list[int] = []

    def hold(signum: int, _frame: object) -> None:
        pending.append(signum)

    def interrupted() -> None:
        if pending:
            raise KeyboardInterrupt

    signal.signal(signal.SIGINT, hold)
    try:
        yield interrupted
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    interrupted()  # a Ctrl-C after the last frame: the animation is complete, and the user still asked to stop


# --------------------------------------------------------------------------------------------
# Encoders: each takes (H, W, 4) uint8 RGBA frames.


@contextmanager
def _encoder(target: Path, suffix: str, scene: _Scene, fps: float) -> Iterator[Callable[[np.ndarray], None]]:
    if suffix == ".gif":
        with _gif_encoder(target, scene, fps) as encode:
            yield encode
    else:
        with _mp4_encoder(target, scene.size, fps) as encode:
            yield encode


@contextmanager
def _gif_encoder(target: Path, scene: _Scene, fps: float) -> Iterator[Callable[[np.ndarray], None]]:
    from mccd.gif_stream import GifStream, frame_delays, palette_from

    # The palette: the colours of the first frame drawn as it is and with every violation on.
    first = scene.render(0).copy()
    palette = palette_from(np.concatenate([first, scene.render(0, all_violations=True)]), (VIOLATION_RED,))
    delays = frame_delays(scene.frames.num_frames, fps)
    with atomic_binary(target) as handle:
        gif = GifStream(handle, palette)
        yield lambda rgba: gif.add(rgba, int(delays[gif.frames]))
        gif.close()


@contextmanager
def _mp4_encoder(target: Path, size: tuple[int, int], fps: float) -> Iterator[Callable[[np.ndarray], None]]:
    import imageio_ffmpeg

    with atomic_path(target, suffix=".mp4") as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp),
            size,
            pix_fmt_in="rgba",
            fps=fps,
            codec="libx264",
            quality=6,
            macro_block_size=_MACRO_BLOCK,
            ffmpeg_log_level="error",
            output_params=["-movflags", "+faststart"],
        )
        writer.send(None)
        try:
            yield writer.send
        finally:
            writer.close()  # ffmpeg finishes the file (or is killed on Ctrl-C)
        if tmp.stat().st_size == 0:
            raise OSError(f"{target}: ffmpeg wrote no video (see its messages above)")


# --------------------------------------------------------------------------------------------
# The figure


def _figure_size_px(width_in: float, dpi: int) -> tuple[int, int]:
    def px(inches: float) -> int:
        return max(_MACRO_BLOCK, _MACRO_BLOCK * math.ceil(inches * dpi / _MACRO_BLOCK))

    return px(width_in), px(_FIG_HEIGHT_IN)


class _Scene:
    """The figure of one run: artists made once, updated per frame by `render`."""

    def __init__(self, run: Run, frames: FlightFrames, dpi: int):
        import matplotlib as mpl
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch, Rectangle

        assert run.sim is not None
        sim, scenario = run.sim, run.scenario
        self.frames = frames
        a = scenario.airspace
        span_x, span_y = a.xmax - a.xmin, a.ymax - a.ymin
        pad = 0.03 * max(span_x, span_y)
        aspect = float(np.clip(span_x / span_y, 0.5, 2.5))
        map_w = _MAP_HEIGHT_IN * aspect
        width_px, height_px = _figure_size_px(map_w + _PANEL_WIDTH_IN + 2 * _MARGIN_IN, dpi)
        self.size = (width_px, height_px)
        # A hair over the pixel size: Agg truncates the figure's size in pixels to an integer.
        with mpl.rc_context({"font.size": 9, "axes.linewidth": 0.8}):
            fig = Figure(figsize=((width_px + 0.01) / dpi, (height_px + 0.01) / dpi), dpi=dpi, facecolor="white")
            self._canvas = FigureCanvasAgg(fig)
            w_in, h_in = width_px / dpi, height_px / dpi
            ax = fig.add_axes(
                (_MARGIN_IN / w_in, (h_in - _MAP_HEIGHT_IN) / 2 / h_in, map_w / w_in, _MAP_HEIGHT_IN / h_in)
            )
            ax.set_xlim(a.xmin - pad, a.xmax + pad)
            ax.set_ylim(a.ymin - pad, a.ymax + pad)
            ax.set_aspect("equal", adjustable="box")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)", labelpad=1)
            ax.tick_params(labelsize=7, length=2)
            ax.add_patch(Rectangle((a.xmin, a.ymin), span_x, span_y, fill=False, ec=AIRSPACE_EDGE, lw=0.9, zorder=1))
            for nfz in scenario.nfzs:
                ax.fill(*np.asarray(nfz.vertices).T, fc=NFZ_FACE, ec=NFZ_EDGE, lw=0.8, zorder=1)

            m = sim.num_clusters
            colours = [mpl.colors.to_rgba(cluster_colour(j)) for j in range(m)]
            sizes = np.asarray(sim.cluster_sizes)
            # Planned leader paths (straight between waypoints) and goal triangles, faint.
            waypoints = np.asarray(sim.waypoints)  # (K, m, 3, 2)
            paths = waypoints.transpose(1, 2, 0, 3).reshape(3 * m, -1, 2)
            ax.add_collection(
                LineCollection(
                    list(paths), colors=np.repeat(colours, 3, axis=0), lw=0.9, ls=PATH_LINE, alpha=0.5, zorder=2
                )
            )
            ax.add_collection(
                PolyCollection(list(waypoints[-1]), closed=True, fc="none", ec=colours, lw=0.8, ls=GOAL_LINE, zorder=2)
            )
            self._triangles = PolyCollection(
                list(waypoints[0]),
                closed=True,
                fc=[(*c[:3], 0.12) for c in colours],
                ec=colours,
                lw=1.1,
                ls=TRIANGLE_LINE,
            )
            ax.add_collection(self._triangles)
            self._edge_colours = np.array(colours)

            # Markers sized to the bodies, within readable bounds.
            pt_per_m = (_MAP_HEIGHT_IN * 72.0) / (a.ymax - a.ymin + 2 * pad)
            max_eps = max(c.eps for c in scenario.clusters)
            spacing = min(c.margins.d_s for c in scenario.clusters)
            diameter = float(np.clip(2 * max_eps * pt_per_m, _MIN_MARKER_PT, _MAX_MARKER_PT))
            diameter = max(_MIN_MARKER_PT, min(diameter, _SPACING_FRACTION * spacing * pt_per_m))
            offsets = np.asarray(sim.cluster_offsets)
            self._leaders = (offsets[:-1, None] + np.arange(3)).ravel()
            self._followers = np.asarray(sim.follower_uavs, dtype=np.int64)
            uav_colours = np.repeat(colours, sizes, axis=0)
            start = frames.positions(0)
            self._follower_dots = ax.scatter(
                start[self._followers, 0],
                start[self._followers, 1],
                s=diameter**2,
                c=uav_colours[self._followers],
                lw=0,
            )
            self._leader_marks = ax.scatter(
                start[self._leaders, 0],
                start[self._leaders, 1],
                s=(_LEADER_SCALE * diameter) ** 2,
                c=uav_colours[self._leaders],
                marker="^",
                ec="black",
                lw=0.4,
            )
            # Violations: red markers of the same shapes, a little larger, over the others.
            none = np.empty(0)
            self._follower_violations = ax.scatter(
                none, none, s=(_VIOLATION_SCALE * diameter) ** 2, c=FAIL_COLOUR, lw=0
            )
            self._leader_violations = ax.scatter(
                none, none, s=(_VIOLATION_SCALE * _LEADER_SCALE * diameter) ** 2, c=FAIL_COLOUR, marker="^", lw=0
            )

            # The panel: title, time stamp, plan step, legend, worst margins, verdict.
            x0 = (_MARGIN_IN + map_w + 0.35) / w_in

            def y(inches_from_top: float) -> float:
                return 1.0 - inches_from_top / h_in

            # Only the numbers are redrawn per frame (text is most of a frame's drawing time): each
            # is right-aligned against the static text after it.
            x_time, x_step = x0 + 1.15 / w_in, x0 + 0.95 / w_in
            x_right = x0 + (_PANEL_WIDTH_IN - 0.2) / w_in
            fig.text(x0, y(0.35), scenario.name, fontsize=11, weight="bold")
            fig.text(x0, y(0.75), "t =", fontsize=13)
            self._time = fig.text(x_time, y(0.75), "", fontsize=13, ha="right")
            fig.text(x_time, y(0.75), f" s  of {frames.times[-1]:.1f} s", fontsize=9)
            fig.text(x0, y(1.0), "plan step" if frames.num_steps else "a single waypoint", fontsize=9)
            self._step = fig.text(x_step, y(1.0), "", fontsize=9, ha="right")
            if frames.num_steps:
                fig.text(x_step, y(1.0), f" of {frames.num_steps}", fontsize=9)
            legend = [
                Line2D([], [], marker="^", ls="none", mfc=colours[0], mec="black", mew=0.4, label="leader"),
                Line2D([], [], marker="o", ls="none", mfc=colours[0], mec="none", ms=4, label="follower"),
                Patch(fc=(*colours[0][:3], 0.12), ec=colours[0], ls=TRIANGLE_LINE, label="leading triangle"),
                Line2D([], [], color=colours[0], ls=GOAL_LINE, label="goal triangle"),
                Line2D([], [], color=colours[0], ls=PATH_LINE, alpha=0.5, label="planned leader path"),
                *([Patch(fc=NFZ_FACE, ec=NFZ_EDGE, label="no-fly zone")] if scenario.nfzs else []),
                Line2D([], [], color=AIRSPACE_EDGE, lw=0.9, label="airspace"),
            ]
            fig.legend(
                handles=legend,
                loc="upper left",
                bbox_to_anchor=(x0 - 0.01, y(1.2)),
                fontsize=8,
                frameon=False,
                handlelength=1.6,
            )
            fig.text(x0, y(3.0), "worst margin now", fontsize=9, weight="bold")
            self._margins = []
            for k, kind in enumerate(CHECK_KINDS):
                fig.text(x0, y(3.25 + 0.22 * k), _MARGIN_LABELS[kind], fontsize=8)
                self._margins.append(fig.text(x_right, y(3.25 + 0.22 * k), "", fontsize=8, ha="right"))
            passed = not frames.cluster_violation.any()  # the audit's verdict, from the same data
            verdict = "audit passed" if passed else "audit FAILED:\nviolations in red"
            fig.text(x0, y(4.5), verdict, fontsize=9, weight="bold", color="black" if passed else FAIL_COLOUR, va="top")
        self._figure = fig
        # Blitting: everything else is drawn once, into the background that each frame starts from;
        # these are drawn over it in this order.
        self._moving = [
            self._triangles,
            self._follower_dots,
            self._leader_marks,
            self._follower_violations,
            self._leader_violations,
            self._time,
            self._step,
            *self._margins,
        ]
        for artist in self._moving:
            artist.set_animated(True)
        # matplotlib's Agg canvas has no type annotations.
        self._canvas.draw()  # type: ignore[no-untyped-call]
        self._background = self._canvas.copy_from_bbox(fig.bbox)  # type: ignore[no-untyped-call]

    @property
    def figure(self) -> Figure:
        """The matplotlib figure (for a look at a single frame)."""
        return self._figure

    def render(self, f: int, *, all_violations: bool = False) -> np.ndarray:
        """Frame ``f`` drawn: (H, W, 4) uint8 RGBA, a view of the canvas (valid until the next call).
        ``all_violations`` draws every UAV, triangle and margin as violated (to pick the GIF palette)."""
        frames = self.frames
        xy = frames.positions(f)
        self._follower_dots.set_offsets(xy[self._followers])
        self._leader_marks.set_offsets(xy[self._leaders])
        self._triangles.set_verts(list(xy[self._leaders].reshape(-1, 3, 2)))

        bad_uav = np.ones(xy.shape[0], bool) if all_violations else frames.uav_violation[f]
        followers, leaders = self._followers[bad_uav[self._followers]], self._leaders[bad_uav[self._leaders]]
        self._follower_violations.set_offsets(xy[followers])
        self._leader_violations.set_offsets(xy[leaders])
        bad_cluster = np.ones(len(self._edge_colours), bool) if all_violations else frames.cluster_violation[f]
        edges = self._edge_colours.copy()
        edges[bad_cluster] = (*(v / 255 for v in VIOLATION_RED), 1.0)
        self._triangles.set_edgecolor([tuple(c) for c in edges])
        self._triangles.set_linewidth(np.where(bad_cluster, 2.0, 1.1).tolist())

        self._time.set_text(f"{frames.times[f]:.1f}")
        self._step.set_text(f"{frames.step[f]}" if frames.num_steps else "")
        for text, kind in zip(self._margins, CHECK_KINDS, strict=True):
            margins = frames.worst_margin[kind][f]
            nan = np.flatnonzero(np.isnan(margins))
            j = int(nan[0]) if nan.size else int(np.argmin(margins))  # NaN fails: it is the worst
            value = float(margins[j])
            unit = "" if kind == AuditCheckKind.CONTAINMENT else " m"
            if not math.isfinite(value) and value > 0:
                shown = "-"  # nothing to be near (no no-fly zone, no follower)
            elif bool(frames.capped[kind][f, j]):
                shown = f">= {value:.3g}{unit}"
            else:
                shown = f"{value:+.3g}{unit}"
            text.set_text(shown)
            failed = all_violations or bool(frames.check_failed[kind][f].any())
            text.set_color(FAIL_COLOUR if failed else "black")

        self._canvas.restore_region(self._background)  # type: ignore[no-untyped-call]
        for artist in self._moving:
            self._figure.draw_artist(artist)
        return np.asarray(self._canvas.buffer_rgba())  # type: ignore[no-untyped-call]
