"""A sweep's summary: ``summary.md`` (status counts, each metric against each axis) and one figure
per axis (``plots/<axis>.png``: every metric's median with its 25-75 % spread, and the success rate).

Axes whose name ends in ``seed`` are the repetitions: each point of the figures and tables pools
them. The other axes but the one plotted split the points into series.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mccd.atomic_write import atomic_binary, write_text
from mccd.sweep.results import axis_cell
from mccd.sweep.run_point import OK
from mccd.sweep.spec import SweepSpec

__all__ = ["METRICS", "SUMMARY_FILE", "axis_table", "write_summary"]

SUMMARY_FILE = "summary.md"
PLOTS_DIR = "plots"
#: The metrics summarised against each axis: column -> (label, over the successful points only).
#: Planning time and expansions count every point the planner ran on (a limit's time is the limit:
#: leaving those out would make the hardest settings look fast); costs and deviations only exist
#: for the points that succeeded.
METRICS = {
    "plan_time_s": ("planning time (s)", False),
    "plan_cost": ("plan cost (P44, m)", True),
    "expansions": ("A* expansions", False),
    "max_deviation_ratio": ("max deviation / delta", True),
}


def _is_seed(axis: str) -> bool:
    return axis.split(".")[-1].endswith("seed")


Rows = list[dict[str, Any]]


def _groups(rows: Sequence[dict[str, Any]], axis: str, others: Sequence[str]) -> dict[tuple[Any, ...], dict[Any, Rows]]:
    """Series (values of ``others``) -> axis value -> rows."""
    series: dict[tuple[Any, ...], dict[Any, Rows]] = defaultdict(lambda: defaultdict(list))
    for row in rows:
        series[tuple(axis_cell(row.get(o)) for o in others)][axis_cell(row.get(axis))].append(row)
    return series


def _stats(rows: list[dict[str, Any]], metric: str) -> tuple[float, float, float] | None:
    ok_only = METRICS[metric][1]
    values = np.array(
        [r[metric] for r in rows if r.get(metric) is not None and (r.get("status") == OK or not ok_only)], float
    )
    if values.size == 0:
        return None
    q25, q50, q75 = np.percentile(values, [25, 50, 75])
    return float(q50), float(q25), float(q75)


def _success(rows: list[dict[str, Any]]) -> float:
    return sum(1 for r in rows if r.get("status") == OK) / len(rows)


def _fmt(x: Any) -> str:
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def axis_table(rows: Sequence[dict[str, Any]], axes: Sequence[str], axis: str) -> list[str]:
    """Markdown lines: per series and value of ``axis``: points, success rate, each metric's median [25 %, 75 %]."""
    others = [a for a in axes if a != axis and not _is_seed(a)]
    header = [*others, axis, "points", "success"] + list(METRICS)
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, by_value in sorted(_groups(rows, axis, others).items(), key=lambda kv: str(kv[0])):
        for value in sorted(by_value, key=_sort_key):
            group = by_value[value]
            cells = [*map(_fmt, key), _fmt(value), str(len(group)), f"{100 * _success(group):.0f} %"]
            for metric in METRICS:
                s = _stats(group, metric)
                cells.append("" if s is None else f"{s[0]:.4g} [{s[1]:.4g}, {s[2]:.4g}]")
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def _sort_key(value: Any) -> tuple[int, Any]:
    return (0, value) if isinstance(value, int | float) and not isinstance(value, bool) else (1, str(value))


def write_summary(out: Path, spec: SweepSpec, rows: Sequence[dict[str, Any]]) -> None:
    """Writes summary.md and plots/<axis>.png (atomically) for the sweep's rows."""
    axes = spec.axis_names()
    counts = Counter(str(r.get("status")) for r in rows)
    lines = [f"# Sweep '{spec.name}'", ""]
    if spec.description:
        lines += [spec.description, ""]
    lines += [
        f"{len(rows)} point(s); stop after: {spec.run.stop_after}.",
        "",
        "| status | points |",
        "|---|---|",
        *(f"| {status} | {n} |" for status, n in counts.most_common()),
        "",
        "Metrics: median [25 %, 75 %]; seeds are pooled. Planning time and expansions are over every point the "
        "planner ran on (a time limit counts as its limit), cost and deviation over the successful points.",
        "",
    ]
    failures = [r for r in rows if r.get("status") != OK and r.get("message")]
    plotted = [a for a in axes if not _is_seed(a)]
    for axis in plotted:
        lines += [f"## Against {axis}", "", f"![{axis}]({PLOTS_DIR}/{_file_name(axis)})", ""]
        lines += axis_table(rows, axes, axis) + [""]
        _plot_axis(out, rows, axes, axis)
    if failures:
        lines += ["## Failures (first 20)", ""]
        lines += [f"- point {r['index']} ({r['status']}): {str(r['message']).splitlines()[0]}" for r in failures[:20]]
        lines.append("")
    write_text(out / SUMMARY_FILE, "\n".join(lines))


def _file_name(axis: str) -> str:
    return axis.replace(".", "_") + ".png"


def _plot_axis(out: Path, rows: Sequence[dict[str, Any]], axes: Sequence[str], axis: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    others = [a for a in axes if a != axis and not _is_seed(a)]
    panels = [*(m for m in METRICS if any(r.get(m) is not None for r in rows)), "success"]  # no empty panels
    fig, axs = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.4), squeeze=False)
    for key, by_value in sorted(_groups(rows, axis, others).items(), key=lambda kv: str(kv[0])):
        values = sorted(by_value, key=_sort_key)
        numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        x = np.array(values, float) if numeric else np.arange(len(values), dtype=float)
        label = ", ".join(f"{o} = {v}" for o, v in zip(others, key, strict=True)) or None
        for ax, metric in zip(axs[0], panels, strict=True):
            if metric == "success":
                ax.plot(x, [100 * _success(by_value[v]) for v in values], marker="o", label=label)
                continue
            stats = [_stats(by_value[v], metric) for v in values]
            keep = [i for i, s in enumerate(stats) if s is not None]
            if not keep:
                continue
            med = np.array([stats[i][0] for i in keep])  # type: ignore[index]
            lo = np.array([stats[i][1] for i in keep])  # type: ignore[index]
            hi = np.array([stats[i][2] for i in keep])  # type: ignore[index]
            (line,) = ax.plot(x[keep], med, marker="o", label=label)
            ax.fill_between(x[keep], lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
        if not numeric:
            for ax in axs[0]:
                ax.set_xticks(np.arange(len(values)), [str(v) for v in values])
    for ax, metric in zip(axs[0], panels, strict=True):
        values = [float(r[metric]) for r in rows if metric in METRICS and r.get(metric) is not None]
        if values and min(values) > 0 and max(values) > 100 * min(values):
            ax.set_yscale("log")  # a scaling curve spans decades
        ax.set_xlabel(axis)
        ax.set_title(METRICS[metric][0] if metric in METRICS else "success rate (%)", fontsize=10)
        ax.grid(alpha=0.3)
    if others:
        axs[0][-1].legend(fontsize=7)
    fig.tight_layout()
    (out / PLOTS_DIR).mkdir(exist_ok=True)
    with atomic_binary(out / PLOTS_DIR / _file_name(axis)) as handle:
        fig.savefig(handle, format="png", dpi=110)
    plt.close(fig)
