"""The A*'s memory limit holds for the whole process, not only for its own accounting: a planner
call's peak RSS growth, measured in a fresh worker process (the peak mark reset after the scenario
is loaded), stays within the limit + 10 % (issue 14; benchmarks/bench_memory.py measures every
bundled scenario)."""

from __future__ import annotations

import pytest

from mccd.bench.dispatch import execute_runs
from mccd.bench.runs import RunSpec
from scenario_helpers import SCENARIOS

#: The limit + 10 %.
SLACK = 1.10


@pytest.mark.parametrize(
    ("scenario", "moves", "limit_mb"),
    [
        ("two_clusters_diagonal_box", 8, 24.0),
        ("two_clusters_diagonal_box", 8, 96.0),
        ("four_clusters_square_swap", 4, 24.0),
    ],
)
def test_peak_rss_growth_stays_within_the_memory_limit(scenario, moves, limit_mb):
    path = SCENARIOS / f"{scenario}.toml"
    spec = RunSpec(0, scenario, str(path), f"astar-{moves}", 60.0, None, (60.0,), max_memory_mb=limit_mb)
    record = execute_runs([spec], jobs=1, progress=False)[0]
    assert not record.error
    assert record.status == "memory_limit"  # the limit is what ended the run
    # The planner's own accounting: checked between node expansions, so it may pass the limit by a little.
    assert limit_mb * 0.5 < record.planner_peak_mb <= SLACK * limit_mb
    assert 0 < record.memory_mb <= SLACK * limit_mb, f"RSS grew {record.memory_mb:.1f} MB under a {limit_mb} MB limit"
