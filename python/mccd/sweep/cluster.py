"""The Dask cluster that sweeps and benchmarks run on: a running scheduler, or a local cluster.

The local cluster has one single-threaded worker process per usable core (or as many as asked),
each with a memory limit (MiB) that its nanny enforces: a worker that outgrows it is killed and
restarted. Nothing is spilled to disk and no worker pauses: a point's memory is its own, and a
paused worker would only stall the sweep. It gives up on a task at the first death of its worker
(``allowed-failures`` 0: the callers decide whether to retry; a task that was only waiting on that
worker dies with it, which is why they retry). Tasks are handed to workers as they free up
(``worker-saturation`` 1), and the workers do not run Dask's statistical profiler (it would take
its samples from the points' cores). Dask sets the
workers' BLAS and OpenMP thread pools to one thread (``distributed.nanny.pre-spawn-environ``).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["dask_client", "local_workers"]


def local_workers() -> int:
    """Worker processes of the local cluster by default: one per core this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@contextmanager
def dask_client(address: str | None, workers: int | None, memory_mb: float | None) -> Iterator[tuple[Any, str]]:
    """``with dask_client(address, workers, memory_mb) as (client, label)``: a Dask client on the
    scheduler at ``address``, or on a new local cluster of ``workers`` processes (default
    `local_workers`) with ``memory_mb`` each (None: no limit), closed on exit; ``label`` names it."""
    import dask
    from distributed import Client, LocalCluster

    if address is not None:
        with Client(address, timeout="30s") as client:
            yield client, address
        return
    n = workers if workers is not None else local_workers()
    settings = {
        "distributed.scheduler.allowed-failures": 0,
        "distributed.scheduler.worker-saturation": 1.0,
        # The workers' statistical profiler samples every 10 ms: with one worker per core that is
        # time taken from the points (about 15 % with tiny points on 2 cores).
        "distributed.worker.profile.enabled": False,
        "distributed.worker.memory.target": False,
        "distributed.worker.memory.spill": False,
        "distributed.worker.memory.pause": False,
    }
    with (
        dask.config.set(settings),
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            memory_limit=0 if memory_mb is None else f"{memory_mb}MiB",  # the planner's unit
            dashboard_address=":0",  # no fixed port: another cluster may hold 8787
            scheduler_kwargs={"dashboard": False},
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client, f"local cluster ({n} worker process{'es' if n != 1 else ''})"
