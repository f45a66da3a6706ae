"""Simulating a plan (``mccd simulate``, ``docs/simulation.md``) and the simulation file (``.npz``).

`simulate` builds the ``_core.SimSetup`` from a scenario and a plan (initial layouts and
in-neighbours, the scenario's step durations, altitude, gains and no-fly zones), runs the C++
simulation (fixed-step RK4 over all UAVs, GIL released) with an optional progress bar, and returns
a `SimOutput`: the recorded numpy arrays plus what is needed to audit and reproduce them.

`save_npz` / `load_npz` write and read every array of a `SimOutput` and a JSON metadata record
(format ``mccd-sim/1``: scenario name and hash, plan hash, dt, decimation, ...), numpy only, without
pickles.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import ArrayLike

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import atomic_binary
from mccd.file_input import InputFileError, open_input
from mccd.plan_io import Plan
from mccd.scenario import Scenario, TimingMode
from mccd.scenario import controller_gains as scenario_gains

__all__ = [
    "ARRAY_FIELDS",
    "DEFAULT_DECIMATION",
    "INPUT_ARRAYS",
    "RECORDED_ARRAYS",
    "SIM_FORMAT",
    "SimFileError",
    "SimOutput",
    "controller_gains",
    "default_distance_cutoff",
    "load_npz",
    "plan_hash",
    "save_npz",
    "scenario_hash",
    "sim_setup",
    "simulate",
]

#: The ``format`` of the metadata record of simulation files.
SIM_FORMAT = "mccd-sim/1"
#: Default number of integration steps between stored samples (0.1 s at the default dt).
DEFAULT_DECIMATION = _core.SimSettings().decimation

Progress = bool | Callable[[float], None] | None
#: What can be simulated: a plan file's Plan, a planner's result, or waypoints (K, m, 3, 2).
PlanLike = Plan | _core.PlanResult | ArrayLike
#: Gains that replace a scenario's: ControllerGains, or (g1, g2, g3, g4[, k_psi, k_psi_dot]).
GainsLike = _core.ControllerGains | Sequence[float]

#: What the C++ simulation records: (name, axes, "int" or "float", meaning), ``_core.SimResult.ARRAYS``.
RECORDED_ARRAYS: tuple[tuple[str, tuple[str, ...], str, str], ...] = _core.SimResult.ARRAYS
#: What a `SimOutput` adds: the plan it flew and Theorem 3 per cluster (same layout).
INPUT_ARRAYS: tuple[tuple[str, tuple[str, ...], str, str], ...] = (
    ("waypoints", ("K", "m", "3", "2"), "float", "the plan's leader waypoints (m)"),
    ("step_durations", ("K - 1",), "float", "duration of each step (s); one value for a plan of one waypoint"),
    ("stable", ("m",), "bool", "Theorem 3 verdict per cluster"),
    ("max_real_part", ("m",), "float", "largest real part of the Theorem 3 roots per cluster (1/s)"),
)
#: Names of the numpy arrays of a `SimOutput` (the keys of a ``.npz`` besides ``metadata``).
ARRAY_FIELDS = tuple(name for name, _axes, _kind, _doc in INPUT_ARRAYS + RECORDED_ARRAYS)
_KINDS = {name: kind for name, _axes, kind, _doc in INPUT_ARRAYS + RECORDED_ARRAYS}
_DTYPES: dict[str, type] = {"int": np.int64, "float": np.float64, "bool": np.bool_}
#: Largest simulation file `load_npz` reads: the largest result a simulation may record (SimSettings'
#: max_result_mb), with room for the inputs and the zip structure.
MAX_SIM_FILE_BYTES = int(2 * _core.SimSettings().max_result_mb * 1024 * 1024)
#: Every .npz (a zip archive) starts with a local file header.
_ZIP_MAGIC = b"PK\x03\x04"


class SimFileError(_core.InvalidInputError):
    """A simulation file is unreadable or inconsistent; the message names the file (code ``sim-file``)."""

    def __init__(self, message: str, *, field: str | None = None):
        super().__init__(message, ErrorCode.SIM_FILE, field=field)


@dataclass(frozen=True, eq=False)
class SimOutput:
    """What a simulation recorded, with its provenance.

    UAVs are numbered cluster by cluster (cluster ``j`` is ``cluster_offsets[j]`` up to
    ``cluster_offsets[j + 1]``, leaders first); F followers; m clusters; S integration steps of
    ``dt`` (per-step arrays have S + 1 rows, t = 0 included); T stored samples (every
    ``decimation``-th step and the last). ``arrays`` holds every array of `ARRAY_FIELDS`, read-only;
    each is also an attribute (``sim.positions``); `RECORDED_ARRAYS` and `INPUT_ARRAYS` give their
    shapes and meaning.
    """

    # provenance
    scenario: str  # scenario name
    scenario_hash: str  # see scenario_hash()
    plan_hash: str  # see plan_hash()
    dt: float  # s
    decimation: int
    extra_time: float  # s simulated after the last waypoint
    distance_cutoff: float  # m, UAV-UAV distances at or above it are recorded as it
    forced: bool  # simulated although Theorem 3 or the dt check refused
    wall_time_s: float  # time the C++ simulation took
    cluster_names: tuple[str, ...]
    arrays: Mapping[str, np.ndarray]

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]  # type: ignore[no-any-return]
        raise AttributeError(f"'SimOutput' has no attribute '{name}'")

    @property
    def num_uavs(self) -> int:
        """N."""
        return int(self.cluster_offsets[-1])

    @property
    def num_clusters(self) -> int:
        """m."""
        return len(self.cluster_names)

    @property
    def num_followers(self) -> int:
        """F."""
        return int(self.follower_uavs.shape[0])

    @property
    def num_steps(self) -> int:
        """S, integration steps."""
        return int(self.step_time.shape[0]) - 1

    @property
    def num_samples(self) -> int:
        """T, stored samples."""
        return int(self.sample_time.shape[0])

    @property
    def duration(self) -> float:
        """Simulated time (s)."""
        return float(self.step_time[-1])

    @property
    def cluster_sizes(self) -> np.ndarray:
        """(m,) UAVs per cluster."""
        return np.diff(self.cluster_offsets)

    @property
    def uav_steps_per_second(self) -> float:
        """N S / wall time (inf for an instantaneous run)."""
        work = float(self.num_uavs) * self.num_steps
        return work / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    @property
    def real_time_factor(self) -> float:
        """Simulated time / wall time."""
        return self.duration / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def metadata(self) -> dict[str, Any]:
        """The JSON-ready provenance record (what `save_npz` stores besides the arrays)."""
        out: dict[str, Any] = {"format": SIM_FORMAT}
        out.update({name: getattr(self, name) for name in _META_FIELDS})
        out["cluster_names"] = list(self.cluster_names)
        return out


_META_FIELDS = (
    "scenario",
    "scenario_hash",
    "plan_hash",
    "dt",
    "decimation",
    "extra_time",
    "distance_cutoff",
    "forced",
    "wall_time_s",
)


# --------------------------------------------------------------------------------------------
# Fingerprints


def plan_hash(waypoints: PlanLike) -> str:
    """SHA-256 (hex) of a plan's waypoints (K, m, 3, 2) as little-endian float64, shape included.

    Identifies the plan a simulation was made from, whatever its file's metadata.
    """
    w = np.ascontiguousarray(_waypoints_of(waypoints), dtype="<f8")
    digest = hashlib.sha256(f"mccd-waypoints/1 {w.shape}".encode())
    digest.update(w.tobytes())
    return digest.hexdigest()


def scenario_hash(scenario: Scenario) -> str:
    """SHA-256 (hex) of the scenario's validated content (its schema object as JSON).

    The ``[timing]`` and ``[planner]`` keys added after scenario files existed (their ``ADDED_KEYS``)
    are left out while at their defaults: a scenario written before they existed keeps its hash, and
    its simulations theirs.
    """
    spec = scenario.spec
    exclude = {"timing": spec.timing.added_keys_at_default(), "planner": spec.planner.added_keys_at_default()}
    return hashlib.sha256(spec.model_dump_json(exclude=exclude).encode()).hexdigest()


def _waypoints_of(plan: PlanLike) -> np.ndarray:
    """The (K, m, 3, 2) waypoints of a Plan, a PlanResult or an array."""
    waypoints = plan.waypoints if isinstance(plan, (Plan, _core.PlanResult)) else plan
    return np.asarray(waypoints, dtype=float)


# --------------------------------------------------------------------------------------------
# Simulation


def controller_gains(scenario: Scenario) -> _core.ControllerGains:
    """The scenario's ``[controller]`` as a ``_core.ControllerGains``."""
    return scenario_gains(scenario.spec)


def sim_setup(
    scenario: Scenario,
    plan: PlanLike,
    gains: GainsLike | None = None,
    *,
    step_durations: ArrayLike | None = None,
) -> _core.SimSetup:
    """The ``_core.SimSetup`` of ``plan`` (a Plan, a PlanResult or (K, m, 3, 2) waypoints) in ``scenario``.

    ``gains`` (a ``_core.ControllerGains`` or (g1, g2, g3, g4)) replaces the scenario's.
    ``step_durations`` (K - 1,) (s) replaces the scenario's timing; unset, the scenario's ``[timing]``
    gives them when its mode needs no simulation (``fixed``, ``speed``; `mccd.timing`). ``auto`` needs
    a search: pass its ``mccd.step_timing(...).durations``, or call `simulate`, which runs it.
    """
    waypoints = _waypoints_of(plan)
    m = scenario.num_clusters
    if waypoints.ndim != 4 or waypoints.shape[0] < 1 or waypoints.shape[1:] != (m, 3, 2):
        raise _core.InvalidInputError(
            f"plan waypoints have shape {waypoints.shape}, expected (K, {m}, 3, 2) for scenario '{scenario.name}'",
            ErrorCode.PLAN_MISMATCH,
            field="waypoints",
        )
    durations = _durations(scenario, waypoints, step_durations)
    if gains is None:
        gains = controller_gains(scenario)
    elif not isinstance(gains, _core.ControllerGains):
        g = scenario.spec.controller
        values = [float(v) for v in gains]
        if len(values) == 4:
            values += [g.k_psi, g.k_psi_dot]
        if len(values) != 6:
            raise _core.InvalidInputError(
                f"gains must be (g1, g2, g3, g4[, k_psi, k_psi_dot]), got {len(values)} values",
                ErrorCode.BAD_SHAPE,
                field="gains",
            )
        gains = _core.ControllerGains(*values)
    clusters = [_core.ClusterLayout(c.positions, c.in_neighbours, c.name) for c in scenario.clusters]
    return _core.SimSetup(
        clusters,
        np.ascontiguousarray(waypoints),
        np.asarray(durations, dtype=float),
        float(scenario.spec.airspace.z),
        gains,
        list(scenario.nfzs),
    )


def _durations(scenario: Scenario, waypoints: np.ndarray, step_durations: ArrayLike | None) -> np.ndarray:
    """The (K - 1,) durations to fly (one placeholder for a plan of one waypoint, which has no step)."""
    num_steps = waypoints.shape[0] - 1
    if step_durations is None:
        from mccd.timing import durations_without_search  # mccd.timing simulates, so imports this module

        durations = durations_without_search(scenario, waypoints)
    else:
        durations = np.asarray(step_durations, dtype=float)
        if durations.shape != (num_steps,) and not (num_steps == 0 and durations.shape == (1,)):
            raise _core.InvalidInputError(
                f"step_durations has shape {durations.shape}, expected ({num_steps},): one per step of the plan",
                ErrorCode.BAD_SHAPE,
                field="step_durations",
            )
    return durations if num_steps > 0 else np.array([1.0])


def default_distance_cutoff(scenario: Scenario) -> float:
    """The C++ default (3 m), raised to 4 eps for large bodies: the audit needs it above 2 eps."""
    max_eps = max(c.eps for c in scenario.clusters)
    return max(float(_core.SimSettings().distance_cutoff), 4.0 * max_eps)


def simulate(
    scenario: Scenario,
    plan: PlanLike,
    *,
    dt: float | None = None,
    decimation: int = DEFAULT_DECIMATION,
    extra_time: float | None = None,
    distance_cutoff: float | None = None,
    force: bool = False,
    gains: GainsLike | None = None,
    max_result_mb: float | None = None,
    step_durations: ArrayLike | None = None,
    progress: Progress = True,
) -> SimOutput:
    """Simulates ``plan`` (a Plan, a PlanResult or (K, m, 3, 2) waypoints) in ``scenario``
    (``docs/simulation.md``).

    Unset settings are ``SimSettings()``'s (``dt`` 0.02 s, no extra time); ``distance_cutoff`` is
    `default_distance_cutoff`. ``step_durations`` (K - 1,) (s) replaces the scenario's timing; unset,
    the scenario's ``[timing]`` mode chooses them (`mccd.step_timing` with these settings; ``auto``
    runs its search and returns its confirming simulation). ``progress``: True shows a tqdm bar on stderr
    (only on a terminal: `mccd.progress.bars_drawn`), a callable receives the fraction done (0..1]
    about every 1 %, False/None shows nothing.
    Raises InvalidInputError for a plan that does not fit the scenario and, unless ``force``, for a
    cluster that Theorem 3 finds unstable or a dt beyond RK4's stability limit; NumericalError
    when the closed loop reaches a singular state.
    """
    waypoints = _waypoints_of(plan)
    if step_durations is None and scenario.spec.timing.mode != TimingMode.FIXED:
        from mccd.timing import step_timing  # mccd.timing simulates, so imports this module

        timing = step_timing(
            scenario,
            waypoints,
            dt=dt,
            decimation=decimation,
            extra_time=extra_time,
            distance_cutoff=distance_cutoff,
            force=force,
            gains=gains,
            max_result_mb=max_result_mb,
            progress=progress,
        )
        if timing.simulation is not None:  # auto: its confirming simulation, made with these settings
            return timing.simulation
        step_durations = timing.durations
    setup = sim_setup(scenario, waypoints, gains, step_durations=step_durations)
    defaults = _core.SimSettings()
    cutoff = default_distance_cutoff(scenario) if distance_cutoff is None else float(distance_cutoff)
    max_eps = max(c.eps for c in scenario.clusters)
    if not cutoff >= 2.0 * max_eps:
        raise _core.InvalidInputError(
            f"distance_cutoff = {cutoff:g} m must be at least 2 eps = {2.0 * max_eps:g} m for the audit",
            ErrorCode.OUT_OF_RANGE,
            field="distance_cutoff",
        )
    settings = _core.SimSettings(
        dt=defaults.dt if dt is None else float(dt),
        decimation=int(decimation),
        extra_time=defaults.extra_time if extra_time is None else float(extra_time),
        distance_cutoff=cutoff,
        force=bool(force),
        max_result_mb=defaults.max_result_mb if max_result_mb is None else float(max_result_mb),
    )
    callback, close = _progress_callback(progress, scenario.name)
    try:
        start = time.perf_counter()
        result = _core.simulate(setup, settings, callback)
        wall = time.perf_counter() - start
    finally:
        close()
    stability = result.stability
    arrays = {
        "waypoints": _frozen(waypoints),
        "step_durations": _frozen(np.asarray(setup.step_durations, dtype=float)),
        "stable": _frozen(np.array([s.stable for s in stability], dtype=bool)),
        "max_real_part": _frozen(np.array([s.max_real_part for s in stability], dtype=float)),
    }
    arrays.update({name: getattr(result, name) for name, _axes, _kind, _doc in RECORDED_ARRAYS})
    return SimOutput(
        scenario=scenario.name,
        scenario_hash=scenario_hash(scenario),
        plan_hash=plan_hash(waypoints),
        dt=float(result.dt),
        decimation=settings.decimation,
        extra_time=settings.extra_time,
        distance_cutoff=float(result.distance_cutoff),
        forced=settings.force,
        wall_time_s=wall,
        cluster_names=tuple(result.cluster_names),
        arrays=arrays,
    )


def _progress_callback(progress: Progress, name: str) -> tuple[Callable[[float], None] | None, Callable[[], None]]:
    """(callback for _core.simulate, close)."""
    if progress is None or progress is False:
        return None, lambda: None
    if callable(progress):
        return progress, lambda: None
    from mccd.progress import progress_bar  # it imports this module

    bar = progress_bar(
        total=100,
        desc=f"simulating {name}",
        unit="%",
        leave=False,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]",
    )

    def update(fraction: float) -> None:
        done = round(100 * fraction)
        if done > bar.n:
            bar.update(done - bar.n)

    return update, bar.close


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


# --------------------------------------------------------------------------------------------
# Files


def save_npz(path: str | Path, out: SimOutput, *, compress: bool = False) -> None:
    """Writes every array of ``out`` and its metadata (JSON, key ``metadata``) to ``path``, atomically.

    ``path`` is used as given (numpy would append ``.npz``).
    """
    # Any: numpy's stubs would match a ** of arrays against savez's own keyword arguments.
    arrays: dict[str, Any] = {name: np.asarray(out.arrays[name]) for name in ARRAY_FIELDS}
    arrays["metadata"] = np.array(json.dumps(out.metadata(), allow_nan=False))
    save = np.savez_compressed if compress else np.savez
    with atomic_binary(path) as handle:
        save(handle, **arrays)


def _check_archive_sizes(handle: BinaryIO, source: str) -> None:
    """Refuses a zip bomb before anything is decompressed: the members' declared sizes (which
    zipfile enforces while reading) must add up to at most MAX_SIM_FILE_BYTES, and each array's
    header may not claim more bytes than its member holds (numpy allocates what the header says)."""
    with zipfile.ZipFile(handle) as archive:
        members = archive.infolist()
        total = sum(info.file_size for info in members)
        if total > MAX_SIM_FILE_BYTES:
            raise SimFileError(
                f"{source}: not a simulation file (its members decompress to {total} bytes, more than the "
                f"limit of {MAX_SIM_FILE_BYTES})"
            )
        for info in members:
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                read_header = (
                    np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
                )
                shape, _fortran, dtype = read_header(member)
                claimed = math.prod(shape) * dtype.itemsize
                if claimed > info.file_size:
                    raise SimFileError(
                        f"{source}: not a simulation file (array '{info.filename}' claims {claimed} bytes in a "
                        f"member of {info.file_size})"
                    )


def load_npz(path: str | Path) -> SimOutput:
    """Reads a simulation file written by `save_npz`. Raises SimFileError (bad file or content)."""
    source = str(path)
    try:
        handle = open_input(path, limit=MAX_SIM_FILE_BYTES)
    except InputFileError as exc:
        raise SimFileError(str(exc)) from None
    with handle:
        if handle.read(len(_ZIP_MAGIC)) != _ZIP_MAGIC:
            # np.load would read any other bytes as a pickle and blame allow_pickle.
            raise SimFileError(f"{source}: not a simulation file (not an .npz archive)")
        handle.seek(0)
        try:
            _check_archive_sizes(handle, source)
            handle.seek(0)
            with np.load(handle, allow_pickle=False) as data:
                contents = {key: data[key] for key in data.files}
        except InputFileError as exc:  # grew past the limit while read
            raise SimFileError(str(exc)) from None
        except OSError as exc:
            raise SimFileError(f"{source}: cannot read the simulation file: {exc}") from None
        except Exception as exc:  # zipfile.BadZipFile, a pickled or malformed member, and friends
            raise SimFileError(f"{source}: not a simulation file ({type(exc).__name__}: {exc})") from None
    if "metadata" not in contents:
        raise SimFileError(f"{source}: not a simulation file (no 'metadata' record)", field="metadata")
    try:
        meta = json.loads(str(contents.pop("metadata")))
    except (json.JSONDecodeError, ValueError) as exc:
        raise SimFileError(f"{source}: metadata is not valid JSON: {exc}", field="metadata") from None
    if not isinstance(meta, dict) or meta.get("format") != SIM_FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise SimFileError(f"{source}: metadata format must be '{SIM_FORMAT}', got {found!r}", field="metadata")
    missing = [name for name in ARRAY_FIELDS if name not in contents]
    missing += [name for name in (*_META_FIELDS, "cluster_names") if name not in meta]
    if missing:
        raise SimFileError(f"{source}: missing {', '.join(missing)}", field=missing[0])
    arrays = {}
    for name in ARRAY_FIELDS:
        try:
            arrays[name] = _frozen(np.asarray(contents[name]).astype(_DTYPES[_KINDS[name]], casting="same_kind"))
        except TypeError as exc:
            raise SimFileError(
                f"{source}: array '{name}' has dtype {contents[name].dtype}: {exc}", field=name
            ) from None
    try:
        out = SimOutput(
            scenario=str(meta["scenario"]),
            scenario_hash=str(meta["scenario_hash"]),
            plan_hash=str(meta["plan_hash"]),
            dt=float(meta["dt"]),
            decimation=int(meta["decimation"]),
            extra_time=float(meta["extra_time"]),
            distance_cutoff=float(meta["distance_cutoff"]),
            forced=bool(meta["forced"]),
            wall_time_s=float(meta["wall_time_s"]),
            cluster_names=tuple(str(n) for n in meta["cluster_names"]),
            arrays=arrays,
        )
    except (TypeError, ValueError) as exc:
        raise SimFileError(f"{source}: bad metadata: {exc}", field="metadata") from None
    _check_shapes(out, source)
    return out


def _axis_sizes(out: SimOutput) -> dict[str, int]:
    """The length of every axis name of `RECORDED_ARRAYS` and `INPUT_ARRAYS` in ``out`` (-1 when the
    array that defines it is malformed, so that its shape check fails)."""

    def length(name: str) -> int:
        array = out.arrays[name]
        return int(array.shape[0]) if array.ndim >= 1 else -1

    m = out.num_clusters
    offsets = out.arrays["cluster_offsets"]
    waypoints = length("waypoints")
    return {
        "m": m,
        "m + 1": m + 1,
        "N": int(offsets[-1]) if offsets.ndim == 1 and offsets.size else -1,
        "F": length("follower_uavs"),
        "T": length("sample_time"),
        "S + 1": length("step_time"),
        "K": waypoints,
        "K - 1": max(waypoints - 1, 1),  # a plan of one waypoint holds one (unused) duration
        "3": 3,
        "2": 2,
    }


def _check_shapes(out: SimOutput, source: str) -> None:
    """The arrays of a loaded file agree with each other (SimFileError otherwise)."""
    sizes = _axis_sizes(out)
    bad = []
    for name, axes, _kind, _doc in INPUT_ARRAYS + RECORDED_ARRAYS:
        expected = tuple(sizes[axis] for axis in axes)
        if out.arrays[name].shape != expected:
            shown = "(" + ", ".join(axes) + (",)" if len(axes) == 1 else ")")
            bad.append(f"{name} {out.arrays[name].shape} (expected {shown} = {expected})")
    if sizes["T"] < 1 or sizes["S + 1"] < 1:
        bad.append("sample_time and step_time must be non-empty 1-D arrays")
    if bad:
        raise SimFileError(f"{source}: inconsistent arrays: {'; '.join(bad)}")
    if plan_hash(out.waypoints) != out.plan_hash:
        raise SimFileError(f"{source}: plan_hash does not match the stored waypoints", field="plan_hash")
