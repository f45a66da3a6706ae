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

Ctrl-C is this process's alone: the cluster's threads and worker processes are started with
SIGINT blocked (a terminal sends it to the whole process group, and a worker would print its
tracebacks), and a Ctrl-C that comes while the cluster starts waits until it has started, since
Dask cannot close a half-started cluster. When the block ends with an exception (Ctrl-C
included), the work in flight is abandoned: the worker processes and what they started are
killed, not waited for, so the command exits at once and leaves no process behind.
"""

from __future__ import annotations

import logging
import multiprocessing.resource_tracker
import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from typing import Any

__all__ = ["dask_client", "interrupts_deferred", "local_workers"]


def local_workers() -> int:
    """Worker processes of the local cluster by default: one per core this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@contextmanager
def interrupts_deferred() -> Iterator[None]:
    """A Ctrl-C while the block runs raises KeyboardInterrupt only as the block ends (unless the
    block raised). Threads started in the block, and the processes they start, keep SIGINT blocked
    (a thread inherits its creator's signal mask, a process its forking thread's, across exec too).

    Blocking SIGINT in this thread is not enough to defer it: the kernel then hands it to another
    thread (numpy's BLAS threads take signals), and Python raises KeyboardInterrupt here all the
    same. So the main thread's handler only notes it, meanwhile."""
    if not hasattr(signal, "pthread_sigmask"):  # not POSIX: nothing to block
        yield
        return
    # multiprocessing unblocks SIGINT in the thread that first starts its resource tracker: start
    # it now, so that no thread of the cluster does.
    multiprocessing.resource_tracker.ensure_running()
    caught: list[int] = []
    handler = None
    if threading.current_thread() is threading.main_thread():  # only its handlers run
        handler = signal.getsignal(signal.SIGINT)
        if handler is signal.default_int_handler:  # not when SIGINT is ignored, or someone else's
            signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
        else:
            handler = None
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a SIGINT pending here is handled at once
        if handler is not None:
            signal.signal(signal.SIGINT, handler)
    if caught:
        raise KeyboardInterrupt


@contextmanager
def dask_client(address: str | None, workers: int | None, memory_mb: float | None) -> Iterator[tuple[Any, str]]:
    """``with dask_client(address, workers, memory_mb) as (client, label)``: a Dask client on the
    scheduler at ``address``, or on a new local cluster of ``workers`` processes (default
    `local_workers`) with ``memory_mb`` each (None: no limit), closed on exit; ``label`` names it.
    An exception in the block (Ctrl-C included) kills the local cluster's workers (module docstring)."""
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
    cluster = client = None
    abandoned = False
    try:
        with dask.config.set(settings):
            with interrupts_deferred():
                cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    memory_limit=0 if memory_mb is None else f"{memory_mb}MiB",  # the planner's unit
                    dashboard_address=":0",  # no fixed port: another cluster may hold 8787
                    scheduler_kwargs={"dashboard": False},
                    worker_dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                client = Client(cluster)
            yield client, f"local cluster ({n} worker process{'es' if n != 1 else ''})"
    except BaseException:
        abandoned = True
        raise
    finally:
        # A second Ctrl-C must not cut the shutdown short; Dask's complaints about the workers
        # killed (lost connections) are no news.
        with interrupts_deferred(), _quiet() if abandoned else nullcontext():
            if abandoned and cluster is not None:
                _kill_workers(cluster)
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()


@contextmanager
def _quiet() -> Iterator[None]:
    """No log record is emitted while the block runs (a moment: the shutdown of an abandoned
    cluster). Dask's loggers have levels of their own, and the cluster resets its handlers' levels
    as it closes, so only `logging.disable` silences them all."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(previous)


def _kill_workers(cluster: Any) -> None:
    """Kills the local cluster's worker processes and every process they started, after telling
    their nannies not to restart them. Dask's own close would wait for the running tasks."""
    import psutil

    nannies = list(cluster.workers.values())

    async def no_restarts() -> None:
        for nanny in nannies:
            nanny.close_gracefully(reason="mccd: the work was abandoned")

    cluster.sync(no_restarts)
    workers, descendants = [], []
    for nanny in nannies:
        try:
            worker = psutil.Process(nanny.pid)
            descendants += worker.children(recursive=True)
            workers.append(worker)
        except (psutil.NoSuchProcess, ValueError, TypeError):  # gone already, or never started (pid None)
            continue
    for process in [*workers, *descendants]:
        try:
            process.kill()
        except psutil.NoSuchProcess:
            pass
    # Only the workers are waited for: they are this process's children. The others are dead once
    # killed (SIGKILL), and whoever adopted them reaps them.
    psutil.wait_procs(workers, timeout=5)
