"""Step timing (docs/simulation.md#timing-of-a-step): how long each step of a plan lasts, in one of three modes.

- ``fixed`` (the default): the scenario's ``[timing] step_duration``, one value or one per step.
- ``speed``: each step lasts in proportion to its *travel*, the longest displacement of any leader
  of any cluster in the step, ``T_k = max(min_step_duration, 1.875 L_k / cruise_speed)``.
  Why the longest leader displacement: the step's duration is common to all clusters, a leader
  moves on a straight segment with the quintic ``beta`` (peak speed ``1.875 L / T``,
  docs/simulation.md#timing-of-a-step), and
  a follower's desired position is a fixed convex combination of its leaders' (P14), so no UAV's
  desired displacement, and hence speed, exceeds the fastest leader's. ``cruise_speed`` is therefore
  the **peak** desired speed of the fastest UAV of each step (its average speed over the step is
  ``cruise_speed / 1.875``): a speed limit of a vehicle, and what the controller has to track, bound
  the peak, and an average would let the swarm fly 1.875 times faster than the number given. A
  step in which no leader moves (or one that would be shorter) lasts ``min_step_duration``.
- ``auto``: the shortest durations for which the simulated deviation of every cluster stays within
  ``safety_factor * delta`` (docs/simulation.md#audit), within ``[min_step_duration, max_step_duration]`` per step
  and ``max_flight_time`` in all. Found by simulation (`mccd.simulate`), in two phases:

  1. **one common scale** on a base profile: ``T_k = c (L_k / L_max)^(1/4)`` (clipped to the
     bounds; a step without travel at the minimum), ``c`` found by bisection (about 10
     simulations). The base shape comes from the controller: followers have no feed-forward of
     the 4th derivative (docs/simulation.md#outer-loop, ``mu4 = 0``), so their tracking error is driven by the snap of
     the desired trajectory, whose peak is ``360 L / T^4``; ``T ∝ L^(1/4)`` gives every step the
     same peak snap.
  2. **per-step refinement**: each step in turn is shortened by bisection while the others are
     held, until ``max_simulations`` is spent. Every candidate is judged on a simulation of the
     *whole* flight, so the transients that carry over from one step into the next (the slowest
     closed-loop pole of the paper's gains has a 2.3 s time constant, a quarter to a half of an
     auto step) are accounted for exactly, and every profile the search keeps meets the target.

  Why both: a common scale costs few simulations and cannot be misled by the interaction between
  steps, but the first step (the swarm starts at rest), steps after a stay and short steps keep
  slack that only a per-step search removes (on the paper cases, 17-20 % of the flight, for about
  70 more simulations: about a second). The per-step search alone would need a feasible start,
  and a step shortened greedily early can take slack that a later step needs; starting from the
  common scale gives it one, and bounds the damage of the greedy order.

  The search integrates at ``SEARCH_COARSENING`` (2) times the requested dt when the core accepts
  it, aims 0.1 % below the target and keeps only the per-step arrays; the answer is then
  confirmed by a simulation at the requested dt and decimation, which `StepTiming` keeps and whose
  deviation it reports. If the confirmation misses the target (the coarse dt misjudged it), the
  search is repeated at the requested dt. When no timing within the bounds meets the target, `step_timing` raises
  ``InvalidInputError`` with code ``timing-not-found``, saying what was reached.

Speed and auto durations are rounded up to whole numbers of integration steps (`on_dt_grid`), so
every waypoint time is a time of the audit's per-step arrays. (Accuracy does not need it: the
simulation splits an RK4 step at a waypoint time inside it, so fixed durations off the dt grid
are flown as accurately, and as given.)

Timing does not change what ``mccd verify`` certifies: the certificate is about the geometry of
the straight joint steps for every ``beta`` in [0, 1] (docs/safety.md#a-valid-step), whatever the time it takes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from pydantic import ValidationError

from mccd import _core
from mccd._core import ErrorCode
from mccd.audit import audit
from mccd.plan_io import Plan
from mccd.scenario import Scenario, ScenarioError, TimingMode, TimingSpec
from mccd.scenario_schema import schema_issues
from mccd.simulation import DEFAULT_DECIMATION, GainsLike, PlanLike, Progress, SimOutput, simulate

__all__ = [
    "PEAK_SPEED_FACTOR",
    "SEARCH_COARSENING",
    "StepTiming",
    "TimingMode",
    "durations_without_search",
    "on_dt_grid",
    "speed_durations",
    "step_timing",
    "step_travel",
    "timing_spec",
]

#: Peak of the quintic's ``beta'`` (at ``s = 1/2``): a leader moving ``L`` m in ``T`` s peaks at
#: ``PEAK_SPEED_FACTOR * L / T`` m/s (1.875, docs/simulation.md#timing-of-a-step), read from the core's quintic.
PEAK_SPEED_FACTOR = float(_core.quintic(np.array([0.5]))[0, 1])

# Where a cruise speed can come from when an override asks for speed mode.
_CRUISE_SPEED_FROM = (
    "give one with --cruise-speed M/S (mccd simulate, mccd run; cruise_speed= in Python) or in the scenario's "
    "[timing] cruise_speed"
)
# The base profile of the auto search: T ∝ L^(1/4) equalises the peak snap 360 L / T^4.
_SNAP_EXPONENT = 0.25
# Bisections stop when the feasible and the infeasible bound are within this ratio of each other.
_REL_TOL = 0.01
#: The auto search integrates at this multiple of the requested dt by default (on the paper cases its
#: deviations agree with the requested dt's to about 1e-4, relative; the confirming simulation uses
#: the requested dt).
SEARCH_COARSENING = 2
# The coarse search aims this much (relative) below the target: its deviations differ from the
# requested dt's by about 1e-4 (relative) on the paper cases, and a miss costs a second search.
_COARSE_MARGIN = 1e-3
_TIDY_DECIMALS = 9  # durations are rounded to 1e-9 s (see _tidy)
# A duration within this many dt steps of a whole number of steps counts as that number.
_GRID_SLACK = 1e-9
# The search keeps only the per-step arrays (the deviation); no stored samples are needed.
_SEARCH_DECIMATION = 1_000_000


@dataclass(frozen=True, eq=False)
class StepTiming:
    """The step durations chosen for a plan, and how they were found.

    ``durations`` (K - 1,) s and ``travel`` (K - 1,) m (the longest leader displacement of each
    step) are read-only. For ``auto``: ``deviation_fraction`` (m,) is each cluster's largest
    deviation / delta in the confirming simulation ``simulation`` (at the requested dt), made with
    ``durations``; ``num_simulations`` counts the search's simulations and the confirming ones;
    ``scale_flight_time`` is the flight after the common-scale phase, before the per-step one.
    """

    spec: TimingSpec  # the [timing] in effect, overrides applied
    durations: np.ndarray
    travel: np.ndarray
    cluster_names: tuple[str, ...]
    wall_time_s: float  # time to choose the timing (auto: the search and the confirming simulation)
    deviation_fraction: np.ndarray | None = None
    num_simulations: int = 0
    search_dt: float | None = None  # s, the search's integration step
    scale_flight_time: float | None = None  # s
    audit_passed: bool | None = None  # the audit of the confirming simulation
    simulation: SimOutput | None = field(default=None, repr=False)
    simulation_time_s: float = 0.0  # s of wall_time_s that made `simulation` (auto: the confirming simulation)

    @property
    def mode(self) -> TimingMode:
        """fixed, speed or auto."""
        return self.spec.mode

    @property
    def flight_time(self) -> float:
        """Sum of the durations (s): the time from the start to the last waypoint."""
        return float(self.durations.sum())

    @property
    def num_steps(self) -> int:
        """K - 1."""
        return int(self.durations.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (``summary.json``'s ``timing``): the mode, its parameters, the durations and,
        for auto, what the search reached."""
        spec = self.spec
        out: dict[str, Any] = {
            "mode": str(spec.mode),
            "num_steps": self.num_steps,
            "flight_time_s": self.flight_time,
            "durations_s": self.durations.tolist(),
            "travel_m": self.travel.tolist(),
            "wall_time_s": self.wall_time_s,
        }
        if spec.mode == TimingMode.SPEED:
            out.update(cruise_speed_m_s=spec.cruise_speed, min_step_duration_s=spec.min_step_duration)
        if spec.mode == TimingMode.AUTO:
            fractions = self.deviation_fraction if self.deviation_fraction is not None else np.zeros(0)
            out.update(
                safety_factor=spec.safety_factor,
                deviation_fraction=dict(zip(self.cluster_names, fractions.tolist(), strict=True)),
                num_simulations=self.num_simulations,
                search_dt_s=self.search_dt,
                scale_flight_time_s=self.scale_flight_time,
                audit_passed=self.audit_passed,
                bounds={
                    "min_step_duration_s": spec.min_step_duration,
                    "max_step_duration_s": spec.max_step_duration,
                    "max_flight_time_s": spec.max_flight_time,
                    "max_simulations": spec.max_simulations,
                },
            )
        return out


# --------------------------------------------------------------------------------------------
# The modes without simulation


def step_travel(waypoints: ArrayLike) -> np.ndarray:
    """(K - 1,) the longest displacement (m) of any leader of any cluster in each step of (K, m, 3, 2)
    waypoints. No UAV's desired displacement in a step exceeds it (followers: convex combinations)."""
    w = np.asarray(waypoints, dtype=float)
    if w.shape[0] < 2:
        return np.zeros(0)
    return np.asarray(np.linalg.norm(np.diff(w, axis=0), axis=-1).max(axis=(1, 2)), dtype=float)


def speed_durations(waypoints: ArrayLike, cruise_speed: float, min_step_duration: float) -> np.ndarray:
    """(K - 1,) ``max(min_step_duration, PEAK_SPEED_FACTOR * travel / cruise_speed)`` (s): the fastest
    UAV of each step peaks at ``cruise_speed`` (m/s), unless the step is held to the minimum."""
    return np.maximum(float(min_step_duration), PEAK_SPEED_FACTOR * step_travel(waypoints) / float(cruise_speed))


def timing_spec(
    scenario: Scenario,
    *,
    mode: str | None = None,
    cruise_speed: float | None = None,
    safety_factor: float | None = None,
) -> TimingSpec:
    """The scenario's ``[timing]`` with the given overrides (None: the scenario's), validated by the
    schema's rules. Raises ScenarioError naming the field, e.g. ``timing.cruise_speed``."""
    overrides = {"mode": mode, "cruise_speed": cruise_speed, "safety_factor": safety_factor}
    overrides = {key: value for key, value in overrides.items() if value is not None}
    if not overrides:
        return scenario.spec.timing
    data = scenario.spec.timing.model_dump()
    data.update(overrides)
    try:
        return TimingSpec.model_validate(data)
    except ValidationError as exc:
        issues = schema_issues([{**e, "loc": ("timing", *e["loc"])} for e in exc.errors()])
        # An override (--timing speed) asked for what the scenario does not give: say where to give it.
        issues = [
            replace(issue, message=f"{issue.message}: {_CRUISE_SPEED_FROM}")
            if issue.path == "timing.cruise_speed" and "cruise_speed" not in overrides
            else issue
            for issue in issues
        ]
        names = ", ".join(f"{key} = {value!r}" for key, value in overrides.items())
        raise ScenarioError(f"{scenario.source} (with {names})", issues) from None


def durations_without_search(
    scenario: Scenario, plan: PlanLike, spec: TimingSpec | None = None, *, dt: float | None = None
) -> np.ndarray:
    """(K - 1,) durations of a mode that needs no simulation (``spec``: the scenario's ``[timing]``
    unless given): ``fixed``, the ``step_duration`` values as given; ``speed``, `speed_durations`
    rounded up to whole integration steps of ``dt`` (default ``SimSettings().dt``; see
    `on_dt_grid`). Raises InvalidInputError for ``auto``."""
    spec = scenario.spec.timing if spec is None else spec
    waypoints = _waypoints(plan)
    num_steps = waypoints.shape[0] - 1
    if spec.mode == TimingMode.AUTO:
        raise _core.InvalidInputError(
            f"{scenario.source}: timing.mode = 'auto' needs a search by simulation: use mccd.step_timing "
            "(or mccd.simulate, which runs it) and pass its durations",
            ErrorCode.INVALID_ARGUMENT,
            field="timing.mode",
        )
    if num_steps == 0:
        return np.zeros(0)
    if spec.mode == TimingMode.SPEED:
        assert spec.cruise_speed is not None  # the schema requires it in speed mode
        exact = speed_durations(waypoints, spec.cruise_speed, spec.min_step_duration)
        return on_dt_grid(exact, _core.SimSettings().dt if dt is None else dt)
    return scenario.step_durations(num_steps)


def on_dt_grid(durations: ArrayLike, dt: float) -> np.ndarray:
    """``durations`` (s) rounded up to whole numbers of ``dt`` steps.

    The simulation integrates each RK4 step with the trajectory piece of the step's midpoint
    (`mccd._core.simulate`), so a waypoint time inside an integration step costs first-order accuracy:
    on the paper case 2 with steps of about 5 s, 20 % of delta in the deviation at dt = 0.02 s.
    Waypoint times on the dt grid keep RK4's fourth order. Rounding up only slows a step down.
    """
    d = np.asarray(durations, dtype=float)
    return _tidy(np.ceil(d / dt - _GRID_SLACK) * dt)


def _tidy(durations: np.ndarray) -> np.ndarray:
    """Durations rounded to 1e-9 s, so 3.8 s is not written 3.8000000000000003; far below any dt, and
    the core picks an integration step's trajectory piece at its midpoint, half a step from a waypoint."""
    return np.round(durations, _TIDY_DECIMALS)


def _waypoints(plan: PlanLike) -> np.ndarray:
    waypoints = plan.waypoints if isinstance(plan, (Plan, _core.PlanResult)) else plan
    return np.asarray(waypoints, dtype=float)


# --------------------------------------------------------------------------------------------
# Timing


def step_timing(
    scenario: Scenario,
    plan: PlanLike,
    *,
    mode: str | None = None,
    cruise_speed: float | None = None,
    safety_factor: float | None = None,
    dt: float | None = None,
    decimation: int = DEFAULT_DECIMATION,
    extra_time: float | None = None,
    distance_cutoff: float | None = None,
    force: bool = False,
    gains: GainsLike | None = None,
    max_result_mb: float | None = None,
    progress: Progress = False,
    coarsen: int = SEARCH_COARSENING,
    per_step: bool = True,
) -> StepTiming:
    """The step durations of ``plan`` in ``scenario`` (module docstring), in ``mode`` (None: the
    scenario's ``[timing] mode``); ``cruise_speed`` and ``safety_factor`` override the scenario's.

    The simulation settings (``dt`` ... ``progress``) are those of the flight to be timed, as for
    `mccd.simulate`: speed and auto durations are whole numbers of ``dt`` steps, and auto confirms
    its answer with these settings and returns that simulation as ``StepTiming.simulation``.
    ``coarsen``: the auto search integrates at ``coarsen * dt`` (1 when the core refuses that dt,
    or with ``force``); ``per_step=False`` stops auto after its common scale. The confirming
    simulation is audited (``audit_passed``); a check other than the deviation failing there (an
    uncertified plan cutting a corner) is no timing matter and is left to the caller's audit.
    Raises ScenarioError for an invalid override, InvalidInputError with code ``timing-not-found``
    when auto finds no timing within the bounds, and what `mccd.simulate` raises.
    """
    start = time.perf_counter()
    spec = timing_spec(scenario, mode=mode, cruise_speed=cruise_speed, safety_factor=safety_factor)
    waypoints = _waypoints(plan)
    names = tuple(c.name for c in scenario.clusters)
    travel = step_travel(waypoints)
    requested_dt = float(_core.SimSettings().dt if dt is None else dt)
    if spec.mode != TimingMode.AUTO:
        durations = durations_without_search(scenario, waypoints, spec, dt=requested_dt)
        return StepTiming(spec, _frozen(durations), _frozen(travel), names, time.perf_counter() - start)
    if int(coarsen) < 1:
        raise _core.InvalidInputError(f"coarsen must be >= 1, got {coarsen}", ErrorCode.OUT_OF_RANGE, field="coarsen")

    settings: dict[str, Any] = {
        "extra_time": extra_time,
        "distance_cutoff": distance_cutoff,
        "force": force,
        "gains": gains,
        "max_result_mb": max_result_mb,
    }
    factor = 1 if force else _accepted_coarsening(scenario, waypoints, requested_dt, int(coarsen), gains)
    count = 0
    while True:
        target = spec.safety_factor * (1 - _COARSE_MARGIN if factor > 1 else 1.0)
        search = _Search(scenario, waypoints, spec, travel, target, factor * requested_dt, settings, count)
        found = search.run(per_step)
        confirming = time.perf_counter()
        sim = simulate(
            scenario,
            waypoints,
            step_durations=found,
            dt=requested_dt,
            decimation=decimation,
            progress=progress,
            **settings,
        )
        confirming = time.perf_counter() - confirming
        count = search.count + 1
        fractions = _fractions(sim, scenario)
        confirmed = bool(np.all(fractions <= spec.safety_factor))
        if confirmed or factor == 1:
            break
        factor = 1  # the coarse dt misjudged the deviation: search again at the requested one
    if not confirmed:
        raise _not_found(
            scenario,
            spec,
            f"the timing found by the search (flight {found.sum():.6g} s) misses the target at dt = "
            f"{requested_dt:g} s: {_describe(names, fractions)}",
            "timing.safety_factor",
        )
    return StepTiming(
        spec,
        _frozen(found),
        _frozen(travel),
        names,
        time.perf_counter() - start,
        deviation_fraction=_frozen(fractions),
        num_simulations=count,
        search_dt=search.dt,
        scale_flight_time=search.scale_flight_time,
        audit_passed=audit(sim, scenario).passed,
        simulation=sim,
        simulation_time_s=confirming,
    )


def _accepted_coarsening(
    scenario: Scenario, waypoints: np.ndarray, dt: float, coarsen: int, gains: GainsLike | None
) -> int:
    """``coarsen`` if the core accepts ``coarsen * dt`` for this scenario's closed loop, else 1. Asks the
    core (its RK4 stability check) with a plan of the start alone, which integrates nothing."""
    if coarsen == 1:
        return 1
    try:
        simulate(scenario, waypoints[:1], step_durations=[1.0], dt=coarsen * dt, gains=gains, progress=False)
    except _core.InvalidInputError as exc:
        if exc.code != ErrorCode.DT_TOO_LARGE:
            raise
        return 1
    return coarsen


class _Search:
    """The auto search over simulations at ``dt``: a common scale, then per-step bisections, on
    durations that are whole numbers of ``dt`` steps."""

    def __init__(
        self,
        scenario: Scenario,
        waypoints: np.ndarray,
        spec: TimingSpec,
        travel: np.ndarray,
        target: float,
        dt: float,
        settings: dict[str, Any],
        count: int = 0,
    ):
        self.scenario, self.waypoints, self.spec, self.travel = scenario, waypoints, spec, travel
        self.target, self.dt, self.settings = target, dt, settings
        self.count = count
        self.budget = count + spec.max_simulations
        self.scale_flight_time: float | None = None
        self.reached = np.full(scenario.num_clusters, math.inf)  # fractions of the last feasible profile
        self.last = self.reached  # fractions of the last simulation

    def fractions(self, steps: np.ndarray) -> np.ndarray:
        """(m,) max deviation / delta of a whole flight of ``steps`` (K - 1,) dt steps per plan step
        (inf where the closed loop broke down)."""
        self.count += 1
        try:
            sim = simulate(
                self.scenario,
                self.waypoints,
                step_durations=steps * self.dt,
                dt=self.dt,
                decimation=_SEARCH_DECIMATION,
                progress=False,
                **self.settings,
            )
        except _core.NumericalError:  # too fast: the swarm left the controller's domain
            return np.full(self.scenario.num_clusters, math.inf)
        return _fractions(sim, self.scenario)

    def feasible(self, steps: np.ndarray) -> bool:
        fractions = self.last = self.fractions(steps)
        ok = bool(np.all(fractions <= self.target))
        if ok:
            self.reached = fractions
        return ok

    @property
    def spent(self) -> bool:
        return self.count >= self.budget

    def run(self, per_step: bool) -> np.ndarray:
        """The shortest durations (s) found; every profile kept met the target on a simulation.
        Raises InvalidInputError (timing-not-found) when not even the longest allowed steps do."""
        spec, names = self.spec, tuple(c.name for c in self.scenario.clusters)
        num_steps = self.travel.shape[0]
        if num_steps == 0:
            return np.zeros(0)
        # Bounds in whole dt steps, inside [min_step_duration, max_step_duration].
        low = math.ceil(spec.min_step_duration / self.dt - _GRID_SLACK)
        high = max(low, math.floor(spec.max_step_duration / self.dt + _GRID_SLACK))
        if spec.max_flight_time is not None and num_steps * low * self.dt > spec.max_flight_time:
            raise _not_found(
                self.scenario,
                spec,
                f"{num_steps} steps of at least min_step_duration = {spec.min_step_duration:g} s take "
                f"{num_steps * low * self.dt:.6g} s, more than max_flight_time = {spec.max_flight_time:g} s",
                "timing.max_flight_time",
            )
        moving = self.travel > 0
        shape = np.where(moving, (self.travel / max(float(self.travel.max()), 1e-300)) ** _SNAP_EXPONENT, 0.0)

        def profile(scale: float) -> np.ndarray:
            return np.where(moving, np.clip(np.ceil(scale * shape - _GRID_SLACK), low, high), low)

        # Phase 1: one common scale, by bisection between the longest profile (which must meet the
        # target) and the shortest.
        best = profile(high)
        if moving.any() and not self.feasible(best):
            raise _not_found(
                self.scenario,
                spec,
                f"even with the longest steps allowed (max_step_duration = {spec.max_step_duration:g} s, flight "
                f"{best.sum() * self.dt:.6g} s) the deviation reaches {_describe(names, self.last)}",
                "timing.max_step_duration",
            )
        lo, hi = float(low), float(high)
        while moving.any() and hi / lo > 1 + _REL_TOL and not self.spent:
            mid = math.sqrt(lo * hi)
            candidate = profile(mid)
            if np.array_equal(candidate, best):
                hi = mid
            elif self.feasible(candidate):
                best, hi = candidate, mid
            else:
                lo = mid
        self.scale_flight_time = float(best.sum() * self.dt)
        # Phase 2: each step in turn, shortened while the whole flight still meets the target (with
        # one moving step, phase 1 has already done that).
        for k in np.flatnonzero(moving) if per_step and moving.sum() > 1 else ():
            lo_k, hi_k = low, int(best[k])
            while hi_k - lo_k > 1 and hi_k > (1 + _REL_TOL) * lo_k and not self.spent:
                mid_k = round(math.sqrt(lo_k * hi_k))
                candidate = best.copy()
                candidate[k] = mid_k
                if self.feasible(candidate):
                    best, hi_k = candidate, mid_k
                else:
                    lo_k = mid_k
        durations = _tidy(best * self.dt)
        if spec.max_flight_time is not None and durations.sum() > spec.max_flight_time:
            raise _not_found(
                self.scenario,
                spec,
                f"the shortest timing found flies {durations.sum():.6g} s, more than max_flight_time = "
                f"{spec.max_flight_time:g} s (deviation {_describe(names, self.reached)})",
                "timing.max_flight_time",
            )
        return np.asarray(durations, dtype=float)


def _fractions(sim: SimOutput, scenario: Scenario) -> np.ndarray:
    """(m,) max deviation / delta per cluster (NaN counts as inf: it fails)."""
    delta = np.array([c.delta for c in scenario.clusters])
    worst = np.asarray(sim.max_deviation, dtype=float).max(axis=0) / delta
    return np.where(np.isnan(worst), math.inf, worst)


def _describe(names: tuple[str, ...], fractions: np.ndarray) -> str:
    return ", ".join(f"'{n}' {f:.4g} delta" for n, f in zip(names, fractions, strict=True))


def _not_found(scenario: Scenario, spec: TimingSpec, reason: str, field: str) -> _core.InvalidInputError:
    return _core.InvalidInputError(
        f"{scenario.source}: auto timing: no timing within the bounds keeps every cluster's deviation within "
        f"safety_factor * delta = {spec.safety_factor:g} delta: {reason}",
        ErrorCode.TIMING_NOT_FOUND,
        field=field,
    )


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array
