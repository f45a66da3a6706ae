"""One benchmark run in its own fresh Python process (``mccd.bench.worker``), pinned to one core.

A fresh process per run keeps runs independent: OMPL's seeded RNG is repeatable only in a fresh
process, and each run's peak RSS is its own. A process that crashes or overruns its budget becomes
a record with status "error"; the benchmark goes on. `mccd.bench.dispatch` runs many of them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

from mccd import _core
from mccd._core import ErrorCode
from mccd.bench.runs import RunRecord, RunSpec

__all__ = ["WORKER_ENV", "error_record", "run_in_fresh_process", "usable_cores", "worker_timeout_s"]

#: Thread pools of numerical libraries off: every run is single-threaded (PRM*'s own second thread aside).
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def usable_cores(jobs: int) -> list[int | None]:
    """``jobs`` distinct cores this process may run on; raises InvalidInputError when there are fewer."""
    if not hasattr(os, "sched_getaffinity"):  # pragma: no cover - not Linux: no pinning
        if jobs > (os.cpu_count() or 1):
            raise _core.InvalidInputError(
                f"jobs = {jobs} is more than the {os.cpu_count()} cores", ErrorCode.OUT_OF_RANGE, field="jobs"
            )
        return [None] * jobs
    cores = sorted(os.sched_getaffinity(0))
    if jobs > len(cores):
        raise _core.InvalidInputError(
            f"jobs = {jobs} is more than the {len(cores)} core(s) this process may use",
            ErrorCode.OUT_OF_RANGE,
            field="jobs",
        )
    return list(cores[:jobs])


def worker_timeout_s(spec: RunSpec) -> float:
    """Wall time after which a worker is killed: twice the budget plus a minute of start-up and checking."""
    return 2.0 * spec.budget_s + 60.0


def error_record(spec: RunSpec, core: int | None, message: str) -> RunRecord:
    return RunRecord(spec=spec, status="error", error=message, core=core)


def run_in_fresh_process(spec: RunSpec, core: int | None, scratch: Path) -> RunRecord:
    """Runs ``spec`` in a new Python process (``mccd.bench.worker``) pinned to ``core``."""
    spec_path, record_path = scratch / f"spec_{spec.run_id}.json", scratch / f"record_{spec.run_id}.json"
    spec_path.write_text(json.dumps(asdict(spec)), encoding="utf-8")
    command = [
        sys.executable,
        "-m",
        "mccd.bench.worker",
        str(spec_path),
        str(record_path),
        "none" if core is None else str(core),
    ]
    try:
        done = subprocess.run(
            command,
            capture_output=True,
            text=True,
            env={**os.environ, **WORKER_ENV},
            timeout=worker_timeout_s(spec),
            check=False,
        )
    except subprocess.TimeoutExpired:
        return error_record(spec, core, f"worker killed after {worker_timeout_s(spec):g} s")
    if done.returncode != 0 or not record_path.exists():
        tail = " | ".join(done.stderr.strip().splitlines()[-3:])
        return error_record(spec, core, f"worker exited with code {done.returncode}: {tail}")
    return RunRecord.from_dict(json.loads(record_path.read_text(encoding="utf-8")))
