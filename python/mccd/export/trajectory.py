"""What every exporter reads from a run: the UAVs' stable names, the desired trajectory with the
run's own timing, and samples of the desired or the simulated flight.

Time zero is the plan's start (waypoint 0). The step durations are those the run flew
(`mccd.run_dir.Run.step_durations`: its ``sim.npz``, else the timing its ``summary.json`` records),
so a run made with any timing exports the timing it flew, and `Flight.durations_from` says which
file they came from. A run that records neither is refused, never exported with the scenario's
``[timing]``, which need not be the run's.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from mccd import _core
from mccd._core import ErrorCode, InvalidInputError
from mccd.run_dir import PLAN_FILE, SIM_FILE, Run

__all__ = [
    "DEFAULT_RATE",
    "MAX_SAMPLES",
    "Flight",
    "Samples",
    "Source",
    "sample_times",
    "uav_names",
]

#: Samples per second of the desired trajectory unless a rate is given: the rate at which `mccd run`
#: stores the simulation (its dt times its decimation), so both sources line up by default.
DEFAULT_RATE = 1.0 / (_core.SimSettings().dt * _core.SimSettings().decimation)
#: The most samples (times x UAVs) one export writes; past it a rate is a typo, not a wish.
MAX_SAMPLES = 20_000_000

_NOT_NAME = re.compile(r"[^A-Za-z0-9_]")


class Source(StrEnum):
    """What a sampled export writes: the desired trajectory (the reference a flight stack should
    fly) or the simulation (one model's response to it, with its tracking error)."""

    DESIRED = "desired"
    SIM = "sim"


def uav_names(cluster_names: list[str] | tuple[str, ...], cluster_sizes: list[int] | tuple[int, ...]) -> list[str]:
    """``<cluster>_L1..L3`` for the leaders and ``<cluster>_F4...`` for the followers, numbered as
    the scenario file numbers a cluster's UAVs (1-based, leaders first).

    The cluster part keeps letters, digits and underscores (any other character becomes ``_``, a
    leading digit gets a ``c``), so a name is a file name, a ROS name and a YAML key as it is;
    clusters whose names clash after that are told apart by their 1-based position (or, should that
    clash again, all named ``cluster<position>``).
    """
    stems = [_NOT_NAME.sub("_", name) or "cluster" for name in cluster_names]
    stems = [f"c{stem}" if stem[0].isdigit() else stem for stem in stems]
    if len(set(stems)) != len(stems):
        stems = [f"{stem}_{j + 1}" if stems.count(stem) > 1 else stem for j, stem in enumerate(stems)]
    if len(set(stems)) != len(stems):  # a suffixed name met another cluster's own: number them all
        stems = [f"cluster{j + 1}" for j in range(len(stems))]
    return [
        f"{stem}_{'L' if i < 3 else 'F'}{i + 1}"
        for stem, size in zip(stems, cluster_sizes, strict=True)
        for i in range(size)
    ]


def sample_times(duration: float, rate: float) -> np.ndarray:
    """0, 1/rate, 2/rate, ... up to ``duration``, which is always the last sample (the goal)."""
    if not (math.isfinite(rate) and rate > 0):
        raise InvalidInputError(
            f"rate must be a finite number > 0 Hz, got {rate!r}", ErrorCode.OUT_OF_RANGE, field="rate"
        )
    count = math.floor(duration * rate + 1e-9) + 1
    times = np.arange(count, dtype=float) / rate
    if duration - times[-1] > 1e-9 / rate:
        times = np.append(times, duration)
    return times


@dataclass(frozen=True, eq=False)
class Samples:
    """A sampled flight: ``times`` (T,) s from the plan's start, ``positions`` and ``velocities``
    (T, N, 3) in m and m/s, ``yaw`` (T, N) rad; ``note`` says where a value did not come from the
    source itself."""

    source: Source
    rate: float  # Hz
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    yaw: np.ndarray
    note: str


@dataclass(frozen=True, eq=False)
class Flight:
    """A run made ready for export. UAVs are numbered cluster by cluster, leaders first, as in the
    simulation; ``names[i]`` is UAV ``i``'s stable name (`uav_names`)."""

    run: Run
    names: tuple[str, ...]
    cluster_of: np.ndarray  # (N,) cluster of each UAV
    index_in_cluster: np.ndarray  # (N,) 0-based; 0-2 are the leaders
    waypoints: np.ndarray  # (K, m, 3, 2) the plan's leader waypoints (m)
    durations: np.ndarray  # (K - 1,) step durations (s)
    durations_from: str  # SIM_FILE or SUMMARY_FILE
    altitude: float  # m, the constant flight altitude z
    desired: _core.DesiredTrajectory

    @classmethod
    def from_run(cls, run: Run) -> Flight:
        """The flight of ``run``; InvalidInputError (code run-directory) when the run has no plan, or
        when its step durations cannot be recovered (`mccd.run_dir.Run.step_durations`)."""
        if run.plan is None:
            raise InvalidInputError(
                f"{run.directory}: the run has no {PLAN_FILE} (status '{run.status}'); there is nothing to export",
                ErrorCode.RUN_DIRECTORY,
                field=PLAN_FILE,
            )
        scenario = run.scenario
        waypoints = np.asarray(run.plan.waypoints, dtype=float)
        num_steps = waypoints.shape[0] - 1
        flown = run.step_durations()
        durations, durations_from = flown.durations, flown.source
        sizes = [c.num_uavs for c in scenario.clusters]
        altitude = float(scenario.spec.airspace.z)
        desired = _core.DesiredTrajectory(
            [c.positions for c in scenario.clusters],
            np.ascontiguousarray(waypoints),
            durations if num_steps > 0 else np.array([1.0]),
            altitude,
        )
        return cls(
            run=run,
            names=tuple(uav_names([c.name for c in scenario.clusters], sizes)),
            cluster_of=np.repeat(np.arange(len(sizes)), sizes),
            index_in_cluster=np.concatenate([np.arange(n) for n in sizes]),
            waypoints=waypoints,
            durations=durations,
            durations_from=durations_from,
            altitude=altitude,
            desired=desired,
        )

    @property
    def num_uavs(self) -> int:
        """N."""
        return len(self.names)

    @property
    def num_steps(self) -> int:
        """K - 1."""
        return int(self.waypoints.shape[0]) - 1

    @property
    def duration(self) -> float:
        """Time of the last waypoint (s)."""
        return float(self.desired.duration)

    @property
    def waypoint_times(self) -> np.ndarray:
        """(K,) time of each waypoint (s)."""
        return np.asarray(self.desired.waypoint_times, dtype=float)

    def leaders(self) -> list[tuple[int, int, int]]:
        """(UAV, cluster, leader 0-2) of every leader, in UAV order."""
        return [
            (i, int(self.cluster_of[i]), int(self.index_in_cluster[i]))
            for i in range(self.num_uavs)
            if self.index_in_cluster[i] < 3
        ]

    def sample(self, source: Source | str, rate: float | None = None) -> Samples:
        """The flight sampled from ``source``: the desired trajectory at ``rate`` Hz (`DEFAULT_RATE`
        unless given), or the simulation at its stored samples (it has no rate of its own to resample
        to, so a rate is refused rather than interpolated)."""
        source = _source(source)
        if source is Source.SIM:
            return self._sim_samples(rate)
        rate = DEFAULT_RATE if rate is None else float(rate)
        times = sample_times(self.duration, rate)
        _check_size(times.shape[0], self.num_uavs, "rate")
        values = self.desired.samples(times, 1)
        return Samples(
            source=source,
            rate=rate,
            times=times,
            positions=values[:, 0],
            velocities=values[:, 1],
            yaw=np.zeros((times.shape[0], self.num_uavs)),
            note="yaw is the desired yaw, 0 rad (facing +x) throughout "
            "(docs/simulation.md#feedback-linearisation: psi_d = 0)",
        )

    def _sim_samples(self, rate: float | None) -> Samples:
        sim = self.run.sim
        if sim is None:
            raise InvalidInputError(
                f"{self.run.directory}: the run has no {SIM_FILE}; use the desired trajectory (source 'desired')",
                ErrorCode.RUN_DIRECTORY,
                field=SIM_FILE,
            )
        stored = 1.0 / (sim.dt * sim.decimation)
        if rate is not None:
            raise InvalidInputError(
                f"a rate applies to the desired trajectory only; the simulation is written at its stored samples "
                f"({stored:g} Hz: dt {sim.dt:g} s, every {sim.decimation}th step; mccd run --decimation changes it)",
                ErrorCode.INVALID_ARGUMENT,
                field="rate",
            )
        times = np.asarray(sim.sample_time, dtype=float)
        return Samples(
            source=Source.SIM,
            rate=stored,
            times=times,
            positions=np.asarray(sim.positions, dtype=float),
            velocities=np.asarray(sim.velocities, dtype=float),
            yaw=np.zeros((times.shape[0], self.num_uavs)),
            note=(
                f"{SIM_FILE} does not record yaw; written as 0 rad, the desired yaw the simulated yaw loop holds "
                "from its start at 0"
            ),
        )


def _source(source: Source | str) -> Source:
    try:
        return Source(source)
    except ValueError:
        names = ", ".join(s.value for s in Source)
        raise InvalidInputError(
            f"source must be one of {names}, got {source!r}", ErrorCode.UNKNOWN_NAME, field="source"
        ) from None


def _check_size(num_times: int, num_uavs: int, field: str) -> None:
    if num_times * num_uavs > MAX_SAMPLES:
        raise InvalidInputError(
            f"{num_times} samples of {num_uavs} UAVs would write {num_times * num_uavs} rows, more than "
            f"{MAX_SAMPLES}; lower the rate",
            ErrorCode.OUT_OF_RANGE,
            field=field,
        )
