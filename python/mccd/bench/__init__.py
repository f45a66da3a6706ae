"""The planner benchmark behind ``mccd bench`` and ``benchmarks/bench_planners.py``: grid A* (8 and 4
moves) against OMPL's sampling planners, every run in its own fresh worker process pinned to a core.

Importing this package loads nothing; the pieces are modules: `mccd.bench.benchmark` (run and write a
benchmark), `mccd.bench.cli` (its command-line options), `mccd.bench.runs` / `worker` /
`fresh_process` / `dispatch` (one run, the worker process, starting it pinned to a core, running
many on Dask), `mccd.bench.summary` / `report` / `plots` / `arena_log` (the output files),
`mccd.bench.merge` (combining output directories), `mccd.bench.files` (table writers).
"""
