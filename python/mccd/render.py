"""Rendering a run: its figures, animation, interactive view and report, in that order (the report
embeds the others). ``mccd run`` renders what it just computed (`mccd.pipeline`); ``mccd report
DIR`` renders an earlier run again from its files (`rerender`), giving the same files.

matplotlib, Pillow, plotly and Jinja2 are imported here only when a run is rendered.
"""

from __future__ import annotations

import time
from pathlib import Path

from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable, write_text
from mccd.progress import Progress
from mccd.run_dir import (
    ANIMATION_FILE,
    FIGURE_NAMES,
    FIGURES_DIR,
    FLIGHT_VIEW_FILE,
    PLAN_FILE,
    RENDER_STAGES,
    REPORT_FILE,
    SCENARIO_FILE,
    SIM_FILE,
    SUMMARY_FILE,
    Run,
)

__all__ = ["RENDER_STAGES", "render_run", "rendered_files", "rerender"]


def rendered_files(directory: Path) -> list[Path]:
    """Every file rendering may write into a run directory (existing figure files included)."""
    figures = [f for name in FIGURE_NAMES for f in (directory / FIGURES_DIR).glob(f"{name}.*")]
    return [directory / REPORT_FILE, directory / FLIGHT_VIEW_FILE, directory / ANIMATION_FILE, *figures]


def render_run(
    run: Run, *, animation: bool = True, progress: Progress = True, timings: dict[str, float] | None = None
) -> list[Path]:
    """Writes the figures (PNG and SVG), the animation (``animation`` and the run has a simulation),
    the interactive view and the report of ``run`` into its directory; returns the paths written.
    ``timings`` receives the seconds of each stage of `RENDER_STAGES` that ran, each with the import
    of the libraries it alone uses (matplotlib, plotly, Jinja2)."""
    stages = {} if timings is None else timings
    clock = time.perf_counter()

    def lap(stage: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        stages[stage] = now - clock
        clock = now

    from mccd.plots import save_figures

    written = save_figures(run, progress=progress)
    pngs = {p.stem: p.read_bytes() for p in written if p.suffix == ".png"}
    lap("figures")
    if animation and run.sim is not None:
        from mccd.animation import write_animation

        written.append(write_animation(run, progress=progress))
        lap("animation")
    from mccd.interactive import flight_view, flight_view_html

    view = flight_view(run)
    write_text(run.directory / FLIGHT_VIEW_FILE, flight_view_html(run, full_html=True, view=view))
    embedded = flight_view_html(run, full_html=False, view=view)
    written.append(run.directory / FLIGHT_VIEW_FILE)
    lap("interactive")
    from mccd.report import write_report

    written.append(write_report(run, figures=pngs, flight_view=embedded, progress=progress))
    lap("report")
    return written


def rerender(run: Run, *, animation: bool = True, progress: Progress = True) -> list[Path]:
    """`render_run` of an earlier run (``mccd report DIR``), refusing to write over its own files."""
    directory = run.directory
    refuse_to_overwrite_inputs(
        rendered_files(directory),
        [directory / name for name in (SCENARIO_FILE, PLAN_FILE, SIM_FILE, SUMMARY_FILE)],
        field="directory",
    )
    figure = directory / FIGURES_DIR / f"{FIGURE_NAMES[0]}.png"  # the figures' directory, made if missing
    refuse_unwritable([*rendered_files(directory), figure], given=directory, makes_directories=True, field="directory")
    return render_run(run, animation=animation, progress=progress)
