"""Executing benchmark runs: ``jobs`` at once on a local Dask cluster (`mccd.sweep.cluster`), each
run in its own fresh process pinned to a core no other running run has (`mccd.bench.fresh_process`).

Each of the ``jobs`` single-threaded Dask workers owns one core (worker i, the i-th usable core)
and runs its tasks one at a time, so at most one run is pinned to a core at any moment; the
worker itself only waits for its run's process. Longest budgets go first (Dask's task priority):
fewer idle cores at the end. One job needs no cluster: the runs go one after the other from here.
"""

from __future__ import annotations

import tempfile
import uuid
from collections.abc import Callable, Sequence
from pathlib import Path

from mccd.bench.fresh_process import error_record, run_in_fresh_process, usable_cores
from mccd.bench.runs import RunRecord, RunSpec

__all__ = ["execute_runs"]


def _run_on_own_core(spec: RunSpec, cores: list[int | None], scratch: str) -> RunRecord:
    """A Dask task: runs ``spec`` pinned to the core of the worker running it (its name is its index)."""
    from distributed import get_worker

    return run_in_fresh_process(spec, cores[int(get_worker().name)], Path(scratch))


def execute_runs(
    specs: Sequence[RunSpec], jobs: int = 1, progress: bool = True, on_done: Callable[[RunRecord], None] | None = None
) -> list[RunRecord]:
    """The records of ``specs`` (in their order), ``jobs`` fresh processes at a time, with a
    progress bar (`mccd.progress.progress_bar`: only on a terminal)."""
    from mccd.progress import progress_bar

    cores = usable_cores(jobs)
    order = sorted(specs, key=lambda s: -s.budget_s)
    records: dict[int, RunRecord] = {}
    with (
        tempfile.TemporaryDirectory(prefix="mccd-bench-") as tmp,
        progress_bar(progress, total=len(order), unit="run", dynamic_ncols=True) as bar,
    ):

        def done(record: RunRecord) -> None:
            records[record.spec.run_id] = record
            bar.set_postfix_str(
                f"{record.spec.scenario} {record.spec.planner} {record.spec.budget_s:g}s {record.status}", refresh=False
            )
            bar.update(1)
            if on_done is not None:
                on_done(record)

        if jobs == 1:
            for spec in order:
                done(run_in_fresh_process(spec, cores[0], Path(tmp)))
        else:
            _on_dask(order, cores, tmp, done)
    return [records[spec.run_id] for spec in specs]


def _on_dask(order: list[RunSpec], cores: list[int | None], scratch: str, done: Callable[[RunRecord], None]) -> None:
    from distributed import as_completed

    from mccd.sweep.cluster import dask_client

    with dask_client(None, len(cores), None) as (client, _):
        token = uuid.uuid4().hex[:8]  # keys of its own: another benchmark may share a scheduler
        futures = [
            client.submit(
                _run_on_own_core, spec, cores, scratch, key=f"mccd-bench-run-{token}-{spec.run_id}", priority=-i
            )
            for i, spec in enumerate(order)
        ]
        by_key = {f.key: spec for f, spec in zip(futures, order, strict=True)}
        try:
            for future in as_completed(futures):
                try:
                    record = future.result()
                except Exception as exc:  # the Dask worker itself died (KilledWorker) or the task never ran
                    record = error_record(by_key[future.key], None, f"not run: {type(exc).__name__}: {exc}")
                done(record)
        finally:  # Ctrl-C: the queued runs never start (running processes get the signal too)
            client.cancel([f for f in futures if not f.done()])
