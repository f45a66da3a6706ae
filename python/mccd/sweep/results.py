"""A sweep's results on disk: one JSON file per finished point, and the tables built from them.

``DIR/points/<first point id>-<count>.json`` holds the rows of one finished task (a batch of
points, `mccd.sweep.engine`), written atomically the moment they arrive, so a sweep killed at any
moment keeps every finished point and never a half-written one; rerunning it skips them
(`stored_rows`). One file per task, not per point: with tiny points, a file write per point costs
the client process a core's worth of the 2-core speed-up. ``results.parquet`` and ``results.csv``
(one row per point, in sweep order, `ROW_COLUMNS` after the axis columns) are rebuilt from those
files, also atomically.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mccd.atomic_write import atomic_binary, write_text

__all__ = [
    "POINTS_DIR",
    "RESULTS_CSV",
    "RESULTS_PARQUET",
    "ROW_COLUMNS",
    "ROW_FORMAT",
    "axis_cell",
    "stored_rows",
    "write_rows",
    "write_tables",
]

POINTS_DIR = "points"
#: What a stored row's columns mean, recorded in each points file. Files of another version (before
#: 2, ``lower_bound`` and ``gap`` were the search's lattice values, beside a refined plan's cost) are
#: not read back: a rerun runs those points again instead of mixing two meanings in one column.
ROW_FORMAT = 2
RESULTS_PARQUET = "results.parquet"
RESULTS_CSV = "results.csv"

#: The columns of a results row after the point's id, index and axis values, in table order.
ROW_COLUMNS = (
    "status",
    "message",
    "plan_status",
    "plan_cost",
    "lower_bound",
    "gap",
    "steps",
    "refined",
    "search_objective",
    "search_lower_bound",
    "search_gap",
    "search_steps",
    "plan_time_s",
    "expansions",
    "generated",
    "peak_memory_mb",
    "certified",
    "audit_passed",
    "max_deviation_ratio",
    "deviation_ratios",
    "clusters",
    "nfz",
    "wall_s",
    "run_dir",
    "host",
    "mccd_version",
    "ompl_version",
)


def write_rows(out: Path, rows: Sequence[dict[str, Any]]) -> None:
    """Stores the rows of one finished task (atomically)."""
    if not rows:
        return
    directory = out / POINTS_DIR
    directory.mkdir(parents=True, exist_ok=True)
    clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()} for r in rows]
    name = f"{rows[0]['point_id']}-{len(rows)}.json"
    stored = {"row_format": ROW_FORMAT, "rows": clean}
    write_text(directory / name, json.dumps(stored, sort_keys=True, allow_nan=False) + "\n")


def stored_rows(out: Path) -> dict[str, dict[str, Any]]:
    """The rows stored so far, by point id. Unreadable files (none are expected: writes are atomic)
    and files of another `ROW_FORMAT` are skipped."""
    rows: dict[str, dict[str, Any]] = {}
    directory = out / POINTS_DIR
    if not directory.is_dir():
        return rows
    for path in sorted(directory.glob("*.json")):
        try:
            stored = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if not isinstance(stored, dict) or stored.get("row_format") != ROW_FORMAT:
            continue
        for row in stored.get("rows", []):
            if isinstance(row, dict) and isinstance(row.get("point_id"), str):
                rows[row["point_id"]] = row
    return rows


def axis_cell(value: Any) -> Any:
    """An axis value as a table cell: a list (``generate.size``) as its JSON text, the rest as is."""
    return json.dumps(value) if isinstance(value, list) else value


def table_rows(rows: Sequence[dict[str, Any]], axes: Sequence[str]) -> list[dict[str, Any]]:
    """``rows`` with every column present, in table order (id, index, axes, `ROW_COLUMNS`)."""
    ordered = sorted(rows, key=lambda r: int(r["index"]))
    return [
        {"point_id": r.get("point_id"), "index": r.get("index")}
        | {a: axis_cell(r.get(a)) for a in axes}
        | {c: r.get(c) for c in ROW_COLUMNS}
        for r in ordered
    ]


def write_tables(out: Path, rows: Sequence[dict[str, Any]], axes: Sequence[str]) -> None:
    """Writes results.parquet and results.csv (atomically) from ``rows``."""
    import pyarrow as pa
    import pyarrow.csv
    import pyarrow.parquet

    ordered = table_rows(rows, axes)
    table = pa.Table.from_pylist(ordered, schema=_schema(ordered, axes))
    with atomic_binary(out / RESULTS_PARQUET) as handle:
        pyarrow.parquet.write_table(table, handle)
    flat = table.set_column(
        table.schema.get_field_index("deviation_ratios"),
        "deviation_ratios",
        pa.array([None if r["deviation_ratios"] is None else json.dumps(r["deviation_ratios"]) for r in ordered]),
    )
    with atomic_binary(out / RESULTS_CSV) as handle:
        pyarrow.csv.write_csv(flat, handle)


def _schema(rows: list[dict[str, Any]], axes: Sequence[str]) -> Any:
    """Column types fixed by name (an all-missing column keeps its type); axes as their values infer."""
    import pyarrow as pa

    fixed = {
        "point_id": pa.string(),
        "index": pa.int64(),
        "status": pa.string(),
        "message": pa.string(),
        "plan_status": pa.string(),
        "plan_cost": pa.float64(),
        "lower_bound": pa.float64(),
        "gap": pa.float64(),
        "steps": pa.int64(),
        "refined": pa.bool_(),
        "search_objective": pa.float64(),
        "search_lower_bound": pa.float64(),
        "search_gap": pa.float64(),
        "search_steps": pa.int64(),
        "plan_time_s": pa.float64(),
        "expansions": pa.int64(),
        "generated": pa.int64(),
        "peak_memory_mb": pa.float64(),
        "certified": pa.bool_(),
        "audit_passed": pa.bool_(),
        "max_deviation_ratio": pa.float64(),
        "deviation_ratios": pa.list_(pa.float64()),
        "clusters": pa.int64(),
        "nfz": pa.int64(),
        "wall_s": pa.float64(),
        "run_dir": pa.string(),
        "host": pa.string(),
        "mccd_version": pa.string(),
        "ompl_version": pa.string(),
    }
    fields = []
    for name in ["point_id", "index", *axes, *ROW_COLUMNS]:
        if name in fixed:
            fields.append(pa.field(name, fixed[name]))
        else:
            values = [r[name] for r in rows]
            fields.append(pa.field(name, pa.array(values).type if any(v is not None for v in values) else pa.string()))
    return pa.schema(fields)
