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

A point that raises gives an ``error`` row; a worker that dies (segfault, memory kill, the point's
watchdog) makes Dask raise ``KilledWorker`` for its task. A batch that dies is split into one task
per point; a single point is run once more (it may only have been waiting on that worker), and a
point whose worker dies again while it runs alone is recorded as ``crashed``. The local cluster
(`mccd.sweep.cluster`) gives up on a task at its first worker death, so the retries are ours; a
remote scheduler uses its own settings. A task that did not run for a reason outside its points
(cancelled, a lost connection) gives ``error`` rows that are not stored: a rerun runs them. Rows
are stored as they arrive (`mccd.sweep.results`); a rerun skips stored points.
"""

from __future__ import annotations

import statistics
import time
import uuid
from collections import deque
from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mccd._core import ErrorCode, InvalidInputError
from mccd.atomic_write import refuse_to_overwrite_inputs, refuse_unwritable, write_text
from mccd.progress import progress_bar
from mccd.sweep.cluster import dask_client
from mccd.sweep.points import SweepBase, SweepPoint, build_points, check_points
from mccd.sweep.results import stored_rows, write_rows, write_tables
from mccd.sweep.run_point import OK, PointTask, SweepStatus, run_points, warm_up
from mccd.sweep.spec import PLANNER_MEMORY_SHARE, SweepSpec, load_sweep

__all__ = ["MANIFEST", "SweepOutcome", "batch_size", "run_sweep"]

MANIFEST = "sweep.json"
#: Seconds between rewrites of the results tables while points arrive (they are rewritten at the end too).
TABLE_INTERVAL_S = 5.0
#: Reruns of a point whose worker died before it is recorded as crashed.
CRASH_RETRIES = 1
#: Work per task that batching aims at (s), and the most points in one task.
TASK_TARGET_S = 0.5
MAX_BATCH = 64
#: Tasks in flight per worker thread, and how often the engine asks the scheduler for the threads (s).
IN_FLIGHT_PER_WORKER = 2
THREADS_REFRESH_S = 2.0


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
        return sum(1 for r in self.rows if r.get("status") != OK)


#: How long to wait for a remote scheduler's first worker (s).
WORKER_WAIT_S = 120.0


def _failure_row(point: SweepPoint, status: SweepStatus, message: str) -> dict[str, Any]:
    return {
        "point_id": point.point_id,
        "index": point.index,
        **point.values,
        "status": status.value,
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
    local cluster of ``workers`` single-threaded processes (default `local_workers`). ``progress``:
    a bar of the points on stderr, only on a terminal (`mccd.progress.bars_drawn`). Raises the
    sweep file's SweepError (every problem listed) before anything runs, and InvalidInputError for
    a bad ``workers``, ``out``, or a scheduler without workers.
    """
    started = time.perf_counter()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInputError(
            f"workers must be an integer >= 1, got {workers!r}", ErrorCode.OUT_OF_RANGE, field="workers"
        )
    refuse_unwritable([Path(out) / MANIFEST], given=out, makes_directories=True)  # before the points are made
    path = Path(sweep)
    spec = load_sweep(path)
    base = SweepBase.of(spec, path)
    points = build_points(spec, base)
    check_points(base, points, path)
    out = Path(out).resolve()  # the run directories' path must mean the same in every worker
    _check_out(out, [path, Path(base.source) if spec.base.scenario is not None else None])
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / MANIFEST, _manifest(spec, base, points))
    stored = stored_rows(out)
    # A stored row keeps its results; its position and values are this sweep's (an edited axis list
    # moves points).
    rows = {p.point_id: {**stored[p.point_id], "index": p.index, **p.values} for p in points if p.point_id in stored}
    todo = [p for p in points if p.point_id not in rows]
    outcome = SweepOutcome(spec=spec, out=out, rows=[], skipped=len(rows))
    axes = spec.axis_names()
    if todo:
        memory = spec.run.max_memory_mb
        tasks = [
            PointTask(
                base,
                p,
                spec.run.stop_after,
                spec.run.time_limit_s,
                str(out / "runs"),
                planner_memory_mb=PLANNER_MEMORY_SHARE * memory,
                timeout_s=spec.run.point_timeout_s,
            )
            for p in todo
        ]
        with dask_client(scheduler, workers, memory) as (client, label):
            try:
                client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                raise InvalidInputError(
                    f"the Dask scheduler at {scheduler} has no worker after {WORKER_WAIT_S:g} s; start workers "
                    "(dask worker ADDRESS --nthreads 1) or check the address",
                    ErrorCode.INVALID_ARGUMENT,
                    field="scheduler",
                ) from None
            client.run(warm_up)  # every worker imports the pipeline now, not during its first point
            outcome.workers = len(client.nthreads())
            outcome.scheduler = label
            outcome.timings["startup_s"] = time.perf_counter() - started
            executing = tables_at = time.perf_counter()
            failed = sum(1 for r in rows.values() if r.get("status") != OK)
            batches = _execute(client, tasks, progress, initial=len(rows), total=len(points), failed=failed)
            # closing: an interrupt between two batches ends the generator (and its tasks) here,
            # while the client is still open, not when it is collected.
            with closing(batches):
                for batch in batches:
                    write_rows(out, [r for r in batch if not r.pop(TRANSIENT, False)])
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


#: Marks a row that says the point did not run for a reason outside it (a cancelled task, a lost
#: connection): shown in this run's tables but not stored, so that a rerun runs the point.
TRANSIENT = "_transient"


def _execute(client: Any, tasks: list[PointTask], progress: bool, *, initial: int, total: int, failed: int) -> Any:
    """Yields each finished task's rows (a crashed or unrunnable point's too)."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    queue = deque(tasks)
    in_flight: dict[str, tuple[Any, list[PointTask], int]] = {}  # task key -> (future, batch, attempt)
    pending = as_completed()
    durations: list[float] = []
    token = uuid.uuid4().hex[:8]  # two sweeps of the same points on one scheduler must not share tasks

    def submit(batch: list[PointTask], attempt: int) -> None:
        key = f"mccd-points-{token}-{batch[0].point.point_id}-{len(batch)}-{attempt}"
        future = client.submit(run_points, batch, key=key, pure=False)
        in_flight[future.key] = (future, batch, attempt)
        pending.add(future)

    threads, asked_at = 1, -float("inf")

    def refill() -> None:
        nonlocal threads, asked_at
        if time.monotonic() - asked_at > THREADS_REFRESH_S:  # workers come and go; asking costs a round trip
            threads, asked_at = max(sum(client.nthreads().values()), 1), time.monotonic()
        slots = IN_FLIGHT_PER_WORKER * threads
        while queue and len(in_flight) < slots:
            # Near the end, smaller batches: no worker idles while another runs a long last batch.
            n = min(batch_size(durations), -(-len(queue) // slots))
            submit([queue.popleft() for _ in range(n)], 0)

    refill()
    with progress_bar(progress, total=total, initial=initial, unit="point", dynamic_ncols=True) as bar:
        try:
            for future in pending:
                _, batch, attempt = in_flight.pop(future.key)
                try:
                    rows = future.result()
                except KilledWorker:
                    if len(batch) > 1:  # find the culprit: every point of the batch on its own
                        for task in batch:
                            submit([task], attempt)
                        continue
                    if attempt < CRASH_RETRIES:  # it may only have been waiting on that worker
                        submit(batch, attempt + 1)
                        continue
                    message = (
                        f"its worker process died while running it alone, {attempt + 1} times (a crash, the "
                        "memory limit or point_timeout_s)"
                    )
                    rows = [_failure_row(batch[0].point, SweepStatus.CRASHED, message)]
                except Exception as exc:  # the task did not run: cancelled, connection lost, not picklable
                    rows = [
                        _failure_row(t.point, SweepStatus.ERROR, f"not run: {type(exc).__name__}: {exc}") for t in batch
                    ]
                    for row in rows:
                        row[TRANSIENT] = True
                finally:
                    future.release()  # its result is no longer needed on the worker
                refill()
                durations += [float(r["wall_s"]) for r in rows if r.get("wall_s") is not None]
                failed += sum(1 for r in rows if r.get("status") != OK)
                bar.update(len(rows))
                bar.set_postfix_str(f"failed {failed}, remaining {total - bar.n}", refresh=False)
                yield rows
        finally:
            client.cancel([f for f, _, _ in in_flight.values()])
