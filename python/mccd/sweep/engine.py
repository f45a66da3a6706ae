"""Running a sweep on Dask distributed: an embedded local cluster by default, or any running scheduler.

Points run (`mccd.sweep.run_point`) as Dask tasks on single-threaded worker processes: a local
cluster (`mccd.sweep.cluster`) with one worker per usable core, each with a memory limit (its
nanny kills a worker that outgrows it), or, with ``scheduler``, an existing cluster (``dask
scheduler`` + ``dask worker --nthreads 1``, or dask-jobqueue).

Tiny points would spend more time in Dask than in mccd, so a task runs a batch of points: the
first tasks hold one point each, and once points have finished, a batch holds as many as take
about `TASK_TARGET_S` by their median time (at most `MAX_BATCH`). Only a few tasks per worker are
in flight at a time, so a sweep of 100,000 points does not flood the scheduler, and the batch size
follows the points' cost as the sweep goes.

A point that raises gives an ``error`` row; a worker that dies (segfault, memory kill) makes Dask
raise ``KilledWorker`` for its task. A batch that dies is split into one task per point; a single
point is run once more (it may only have been waiting on that worker), and a point whose worker
dies again is recorded as ``crashed``. The local cluster (`mccd.sweep.cluster`) gives up on a
task at its first worker death, so the retry is ours; a remote scheduler uses its own settings. Rows are stored as they
arrive (`mccd.sweep.results`); a rerun skips stored points.
"""

from __future__ import annotations

import statistics
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mccd._core import ErrorCode, InvalidInputError
from mccd.atomic_write import refuse_to_overwrite_inputs, write_text
from mccd.sweep.cluster import dask_client
from mccd.sweep.points import SweepBase, SweepPoint, build_points
from mccd.sweep.results import stored_rows, write_rows, write_tables
from mccd.sweep.run_point import PointTask, SweepStatus, run_points, warm_up
from mccd.sweep.spec import SweepSpec, load_sweep

__all__ = ["MANIFEST", "SweepOutcome", "batch_size", "run_sweep"]

MANIFEST = "sweep.json"
#: Seconds between rewrites of the results tables while points arrive (they are rewritten at the end too).
TABLE_INTERVAL_S = 5.0
#: Reruns of a point whose worker died before it is recorded as crashed.
CRASH_RETRIES = 1
#: Work per task that batching aims at (s), and the most points in one task.
TASK_TARGET_S = 0.5
MAX_BATCH = 64
#: Tasks in flight per worker.
IN_FLIGHT_PER_WORKER = 2


@dataclass
class SweepOutcome:
    """What `run_sweep` did: the sweep, every point's row (sweep order), and the counts of this run."""

    spec: SweepSpec
    out: Path
    rows: list[dict[str, Any]]
    ran: int = 0  # points run now
    skipped: int = 0  # points already stored
    wall_s: float = 0.0
    workers: int = 0
    scheduler: str = ""
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if r.get("status") != "ok")


def _crashed_row(point: SweepPoint, message: str) -> dict[str, Any]:
    return {
        "point_id": point.point_id,
        "index": point.index,
        **point.values,
        "status": SweepStatus.CRASHED.value,
        "message": message,
    }


def run_sweep(
    sweep: str | Path,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepOutcome:
    """Runs every point of the sweep file ``sweep`` not yet stored in ``out``; returns the outcome.

    ``scheduler``: the address of a running Dask scheduler (``tcp://host:8786``); None starts a
    local cluster of ``workers`` single-threaded processes (default `local_workers`). Raises the
    sweep file's SweepError (every problem listed) before anything runs.
    """
    started = time.perf_counter()
    path = Path(sweep)
    spec = load_sweep(path)
    base = SweepBase.of(spec, path)
    points = build_points(spec, base)
    out = Path(out)
    _check_out(out, [path, Path(base.source) if spec.base.scenario is not None else None])
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / MANIFEST, _manifest(spec, base, points))
    stored = stored_rows(out)
    todo = [p for p in points if p.point_id not in stored]
    rows = {p.point_id: stored[p.point_id] for p in points if p.point_id in stored}
    outcome = SweepOutcome(spec=spec, out=out, rows=[], skipped=len(rows))
    axes = spec.axis_names()
    if todo:
        tasks = [PointTask(base, p, spec.run.stop_after, spec.run.time_limit_s, str(out / "runs")) for p in todo]
        with dask_client(scheduler, workers, spec.run.max_memory_mb) as (client, label):
            client.run(warm_up)  # every worker imports the pipeline now, not during its first point
            outcome.workers = len(client.scheduler_info()["workers"])
            outcome.scheduler = label
            outcome.timings["startup_s"] = time.perf_counter() - started
            executing = tables_at = time.perf_counter()
            batches = _execute(client, tasks, progress, initial=len(rows), total=len(points), workers=outcome.workers)
            for batch in batches:
                write_rows(out, batch)
                for row in batch:
                    rows[row["point_id"]] = row
                    outcome.ran += 1
                    if on_row is not None:
                        on_row(row)
                if time.perf_counter() - tables_at > TABLE_INTERVAL_S:
                    write_tables(out, list(rows.values()), axes)
                    tables_at = time.perf_counter()
            outcome.timings["execute_s"] = time.perf_counter() - executing
    outcome.rows = [rows[p.point_id] for p in points]
    write_tables(out, outcome.rows, axes)
    from mccd.sweep.summary import write_summary

    write_summary(out, spec, outcome.rows)
    outcome.wall_s = time.perf_counter() - started
    return outcome


def _check_out(out: Path, inputs: list[Path | None]) -> None:
    """Raises InvalidInputError (field out) when ``out`` is a directory with files but no sweep's
    manifest (a mistyped --out must not mix a sweep into someone's files), or when an output would
    replace an input."""
    from mccd.sweep.results import RESULTS_CSV, RESULTS_PARQUET
    from mccd.sweep.summary import SUMMARY_FILE

    if out.is_dir() and not (out / MANIFEST).exists() and any(out.iterdir()):
        raise InvalidInputError(
            f"{out}: the output directory holds files but no {MANIFEST} (it is not a sweep's); choose a new or "
            "empty directory, or the directory of an earlier run of this sweep to resume it",
            ErrorCode.RUN_DIRECTORY,
            field="out",
        )
    outputs = [out / name for name in (MANIFEST, RESULTS_PARQUET, RESULTS_CSV, SUMMARY_FILE)]
    refuse_to_overwrite_inputs(outputs, inputs)


def _manifest(spec: SweepSpec, base: SweepBase, points: list[SweepPoint]) -> str:
    import json

    document = {
        "format": "mccd-sweep/1",
        "sweep": spec.model_dump(mode="json"),
        "base": base.source,
        "points": [{"point_id": p.point_id, "index": p.index, "values": p.values} for p in points],
    }
    return json.dumps(document, indent=2, sort_keys=False) + "\n"


def batch_size(durations: list[float]) -> int:
    """Points per task: one until some have finished, then about TASK_TARGET_S of them by their median time."""
    if not durations:
        return 1
    per_point = statistics.median(durations[-100:])
    return max(1, min(MAX_BATCH, int(TASK_TARGET_S / max(per_point, 1e-4))))


def _execute(client: Any, tasks: list[PointTask], progress: bool, *, initial: int, total: int, workers: int) -> Any:
    """Yields each finished task's rows (a crashed or unrunnable point's too)."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker
    from tqdm import tqdm

    queue = deque(tasks)
    in_flight: dict[str, tuple[list[PointTask], int]] = {}  # task key -> (batch, attempt)
    pending = as_completed()
    durations: list[float] = []
    submitted: list[Any] = []
    failed = 0

    def submit(batch: list[PointTask], attempt: int) -> None:
        key = f"mccd-points-{batch[0].point.point_id}-{len(batch)}-{attempt}"
        future = client.submit(run_points, batch, key=key, pure=False)
        submitted.append(future)
        in_flight[future.key] = (batch, attempt)
        pending.add(future)

    def refill() -> None:
        slots = IN_FLIGHT_PER_WORKER * max(workers, 1)
        while queue and len(in_flight) < slots:
            # Near the end, smaller batches: no worker idles while another runs a long last batch.
            n = min(batch_size(durations), -(-len(queue) // slots))
            submit([queue.popleft() for _ in range(n)], 0)

    refill()
    with tqdm(total=total, initial=initial, disable=not progress, unit="point", dynamic_ncols=True) as bar:
        try:
            for future in pending:
                batch, attempt = in_flight.pop(future.key)
                try:
                    rows = future.result()
                except KilledWorker:
                    if len(batch) > 1:  # find the culprit: every point of the batch on its own
                        for task in batch:
                            submit([task], attempt)
                    elif attempt < CRASH_RETRIES:
                        submit(batch, attempt + 1)
                    else:
                        message = f"its worker process died on it {attempt + 1} times (a crash or the memory limit)"
                        rows = [_crashed_row(batch[0].point, message)]
                    if len(batch) > 1 or attempt < CRASH_RETRIES:
                        continue
                except Exception as exc:  # the batch could not run at all (e.g. not picklable)
                    rows = [_crashed_row(t.point, f"{type(exc).__name__}: {exc}") for t in batch]
                    for row in rows:
                        row["status"] = SweepStatus.ERROR.value
                refill()
                durations += [float(r["wall_s"]) for r in rows if r.get("wall_s") is not None]
                failed += sum(1 for r in rows if r.get("status") != "ok")
                bar.update(len(rows))
                bar.set_postfix_str(f"failed {failed}, remaining {total - bar.n}", refresh=False)
                yield rows
        finally:
            client.cancel([f for f in submitted if not f.done()])
