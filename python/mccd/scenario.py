"""Scenario files: loading, the semantic checks and the loaded `Scenario`.

A scenario file is validated in two phases, each reporting *all* of its errors at once in
one `ScenarioError` (an `mccd.InvalidInputError`, hence also a `ValueError`):

1. the schema (pydantic v2, strict: unknown keys, strings or booleans for numbers, NaN and
   infinities are all rejected, every error with its field path);
2. the semantics, once the schema holds: grid size and coverage, leading triangles, the
   communication graph, the margins (``docs/deformation.md``), the NFZ polygons and the safety
   of the start and goal configurations (``docs/safety.md#start-and-goal``), all computed by
   ``mccd._core``. ``docs/scenario-format.md`` lists every rule.

Field paths use the file's own keys with 0-based array positions, e.g.
``cluster[1].leaders.goal[2]``; UAV numbers inside messages are 1-based (leaders 1..3).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from mccd import _core
from mccd._core import ErrorCode
from mccd.file_input import InputFileError, read_input
from mccd.scenario_schema import (
    MAX_COORDINATE,
    MAX_FOLLOWERS,
    PAPER_GAINS,
    AirspaceSpec,
    ClusterSpec,
    ControllerSpec,
    FollowersSpec,
    GridSpec,
    Issue,
    LeadersSpec,
    NfzSpec,
    PlannerSpec,
    ScenarioError,
    ScenarioSpec,
    TimingMode,
    TimingSpec,
    format_path,
    schema_issues,
)

__all__ = [
    # the file format, re-exported from mccd.scenario_schema
    "MAX_COORDINATE",
    # loading
    "MAX_FILE_BYTES",
    "MAX_FOLLOWERS",
    "MAX_GRID_NODES",
    "PAPER_GAINS",
    "STDIN",
    "STDIN_SOURCE",
    "AirspaceSpec",
    "ClusterData",
    "ClusterSpec",
    "ControllerSpec",
    "FollowersSpec",
    "GridInfo",
    "GridSpec",
    "Issue",
    "LeadersSpec",
    "NfzSpec",
    "PlannerSpec",
    "Scenario",
    "ScenarioError",
    "ScenarioSpec",
    "TimingMode",
    "TimingSpec",
    "format_path",
    "load_scenario",
    "parse_scenario",
    "read_scenario_data",
    "scenario_from_dict",
    "scenario_source",
    "validate_spec",
]

#: Largest grid (nodes over the airspace) a scenario may declare.
MAX_GRID_NODES = 10**7
#: Largest scenario file the loader reads (bytes); standard input included.
MAX_FILE_BYTES = 10 * 1024 * 1024
#: The scenario path that means standard input, and how messages name it then.
STDIN = "-"
STDIN_SOURCE = "<stdin>"

# Relative tolerances of the loader's own geometric tests.
_GRID_TOL = 1e-9  # a node this many steps outside the airspace still counts as inside it


# --------------------------------------------------------------------------------------------
# Loaded scenario


@dataclass(frozen=True)
class GridInfo:
    """The grid nodes inside the airspace: ``x0 + i dx`` for ``i_range[0] <= i <= i_range[1]``."""

    x0: float
    y0: float
    dx: float
    dy: float
    i_range: tuple[int, int]
    j_range: tuple[int, int]

    @property
    def shape(self) -> tuple[int, int]:
        """(nx, ny): node counts along x and y."""
        return (self.i_range[1] - self.i_range[0] + 1, self.j_range[1] - self.j_range[0] + 1)

    @property
    def num_nodes(self) -> int:
        """nx * ny."""
        nx, ny = self.shape
        return nx * ny

    def to_core(self) -> _core.Grid:
        """These nodes as the planners' ``_core.Grid`` (node (0, 0) is the first inside the airspace)."""
        nx, ny = self.shape
        return _core.Grid(
            self.x0 + self.i_range[0] * self.dx, self.y0 + self.j_range[0] * self.dy, self.dx, self.dy, nx, ny
        )


@dataclass(frozen=True, eq=False)
class ClusterData:
    """One validated cluster. Arrays are read-only; UAV indices here are 0-based."""

    index: int
    name: str
    eps: float
    positions: np.ndarray  # (N, 2) initial positions, leaders first (m)
    in_neighbours: np.ndarray  # (N-3, 3) int, 0-based
    start: np.ndarray  # (3, 2) leading triangle at the start (m)
    goal: np.ndarray  # (3, 2) leading triangle at the goal (m)
    weights: _core.CommunicationWeights
    margins: _core.ClusterMargins
    stability: _core.Theorem3Result  # Theorem 3 with the scenario's gains

    @property
    def num_uavs(self) -> int:
        """N = 3 + number of followers."""
        return int(self.positions.shape[0])

    @property
    def num_followers(self) -> int:
        """N - 3."""
        return self.num_uavs - 3

    @property
    def delta(self) -> float:
        """Allowed deviation from the desired position (m), ``docs/deformation.md#theorem-1-margins``."""
        return float(self.margins.delta)

    @property
    def lambda_min(self) -> float:
        """Lower bound on lambda1 during every step, ``docs/deformation.md#theorem-1-margins``."""
        return float(self.margins.lambda_min)


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario: the schema object plus numpy arrays and ``mccd._core`` objects."""

    spec: ScenarioSpec
    source: str
    grid: GridInfo
    clusters: tuple[ClusterData, ...]
    nfzs: tuple[_core.ConvexPolygon, ...]  # in file order
    airspace: _core.Airspace
    start: np.ndarray  # (m, 3, 2) all leading triangles at the start (m)
    goal: np.ndarray  # (m, 3, 2) all leading triangles at the goal (m)

    @property
    def name(self) -> str:
        """Scenario name (``name`` in the file)."""
        return self.spec.name

    @property
    def seed(self) -> int:
        """The scenario's seed for every random choice downstream."""
        return self.spec.seed

    @property
    def num_clusters(self) -> int:
        """m."""
        return len(self.clusters)

    @property
    def margins(self) -> list[_core.ClusterMargins]:
        """``ClusterMargins`` of every cluster, in file order."""
        return [c.margins for c in self.clusters]

    def positions(self, cluster: int) -> np.ndarray:
        """(N, 2) initial positions of cluster ``cluster`` (0-based)."""
        return self.clusters[cluster].positions

    def in_neighbours(self, cluster: int) -> np.ndarray:
        """(N-3, 3) 0-based in-neighbours of cluster ``cluster`` (0-based)."""
        return self.clusters[cluster].in_neighbours

    def safety_problem(self, mode: str = _core.CheckMode.CERTIFIED) -> _core.SafetyProblem:
        """The ``_core.SafetyProblem`` of this scenario (``docs/safety.md``); ``mode`` is "certified" or "paper"."""
        clusters = [
            _core.ClusterSafety(c.start, c.margins.lambda_min, c.margins.delta, c.eps, c.name) for c in self.clusters
        ]
        return _core.SafetyProblem(self.airspace, clusters, list(self.nfzs), mode)

    def step_checker(self, mode: str = _core.CheckMode.CERTIFIED) -> _core.StepChecker:
        """A ``_core.StepChecker`` over :meth:`safety_problem`."""
        return _core.StepChecker(self.safety_problem(mode))

    def condition_subject(self, condition: _core.ConditionResult) -> str:
        """Names what a ``ConditionResult`` is about, e.g. "cluster 'a' and nfz 'blob'"."""
        subject = f"cluster '{self.clusters[condition.cluster].name}'"
        if condition.kind == _core.ConditionKind.NFZ and 0 <= condition.other < len(self.spec.nfz):
            subject += f" and nfz '{self.spec.nfz[condition.other].name}'"
        elif condition.kind == _core.ConditionKind.CLUSTER_PAIR and 0 <= condition.other < len(self.clusters):
            subject = f"clusters '{self.clusters[condition.cluster].name}' and '{self.clusters[condition.other].name}'"
        return subject

    def step_durations(self, num_steps: int) -> np.ndarray:
        """(num_steps,) durations T_k (s) of ``[timing] step_duration``: the ``fixed`` mode's (the other
        modes are `mccd.timing`'s). Throws InvalidInputError when the file lists a different count."""
        value = self.spec.timing.step_duration
        if isinstance(value, list):
            if len(value) != num_steps:
                raise _core.InvalidInputError(
                    f"{self.source}: timing.step_duration lists {len(value)} durations "
                    f"but the plan has {num_steps} steps",
                    ErrorCode.PLAN_MISMATCH,
                    field="timing.step_duration",
                )
            return np.array(value, dtype=float)
        return np.full(num_steps, float(value))


# --------------------------------------------------------------------------------------------
# Loading


def scenario_source(path: str | Path) -> str:
    """How messages name the scenario at ``path``: ``<stdin>`` for `STDIN`, else the path."""
    return STDIN_SOURCE if str(path) == STDIN else str(path)


def read_scenario_data(path: str | Path) -> dict[str, Any]:
    """The parsed (not yet validated) TOML mapping of the file at ``path``; ``"-"`` (`STDIN`) reads
    standard input, named ``<stdin>`` in messages. At most MAX_FILE_BYTES are read, and only from a
    regular file or standard input (`mccd.file_input`). Throws ScenarioError."""
    source = scenario_source(path)
    try:
        raw = read_input(path, limit=MAX_FILE_BYTES, source=source)
    except InputFileError as exc:
        raise ScenarioError(source, [Issue("", exc.code, exc.reason)]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(source, [Issue("", ErrorCode.TOML, f"not UTF-8 text: {exc}")]) from None
    return _parse_toml(text, source)


def validate_spec(data: dict[str, Any], source: str = "<dict>") -> ScenarioSpec:
    """Phase 1 only: the schema. Throws ScenarioError listing every schema error."""
    try:
        return ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(source, schema_issues(list(exc.errors()))) from None


def load_scenario(path: str | Path, *, allow_unstable: bool = False) -> Scenario:
    """Reads, validates and returns the scenario at ``path`` (``"-"``: standard input, see
    `read_scenario_data`). Throws ScenarioError (all problems).

    ``allow_unstable`` accepts gains that fail Theorem 3 (the verdict stays on each cluster's
    ``stability``), for simulating an unstable closed loop on purpose.
    """
    return scenario_from_dict(read_scenario_data(path), scenario_source(path), allow_unstable=allow_unstable)


def parse_scenario(text: str, source: str = "<string>", *, allow_unstable: bool = False) -> Scenario:
    """Validates TOML ``text`` (``source`` names it in messages). Throws ScenarioError."""
    return scenario_from_dict(_parse_toml(text, source), source, allow_unstable=allow_unstable)


def scenario_from_dict(data: dict[str, Any], source: str = "<dict>", *, allow_unstable: bool = False) -> Scenario:
    """Validates an already-parsed scenario mapping (schema, then semantics). Throws ScenarioError.

    ``allow_unstable``: see :func:`load_scenario`.
    """
    spec = validate_spec(data, source)
    issues: list[Issue] = []
    scenario = _build(spec, source, issues, allow_unstable)
    if issues or scenario is None:
        raise ScenarioError(source, issues)
    return scenario


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, [Issue("", ErrorCode.TOML, f"invalid TOML: {exc}")]) from None
    except RecursionError:  # tomllib recurses once per level of nested arrays and inline tables
        raise ScenarioError(source, [Issue("", ErrorCode.TOML, "invalid TOML: nested too deeply")]) from None


# --------------------------------------------------------------------------------------------
# Semantics (phase 2)


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


def _fmt_point(p: np.ndarray) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def _grid_range(lo: float, hi: float, origin: float, step: float) -> tuple[int, int]:
    """Exact integer range of ``i`` with ``lo <= origin + i step <= hi`` (within _GRID_TOL steps)."""
    tol = Fraction(_GRID_TOL)
    a = (Fraction(lo) - Fraction(origin)) / Fraction(step)
    b = (Fraction(hi) - Fraction(origin)) / Fraction(step)
    return math.ceil(a - tol), math.floor(b + tol)


def _check_grid(spec: ScenarioSpec, issues: list[Issue]) -> GridInfo | None:
    a, g = spec.airspace, spec.grid
    i_range = _grid_range(a.xmin, a.xmax, g.x0, g.dx)
    j_range = _grid_range(a.ymin, a.ymax, g.y0, g.dy)
    nx, ny = i_range[1] - i_range[0] + 1, j_range[1] - j_range[0] + 1
    if nx < 1 or ny < 1:
        axis = "x" if nx < 1 else "y"
        issues.append(Issue("grid", ErrorCode.GRID_EMPTY, f"no grid node lies inside the airspace along {axis}"))
        return None
    if nx * ny > MAX_GRID_NODES:
        issues.append(
            Issue(
                "grid",
                ErrorCode.GRID_SIZE,
                f"the grid has {nx * ny} nodes ({nx} x {ny}) over the airspace, more than the limit "
                f"{MAX_GRID_NODES}; use a larger dx/dy or a smaller airspace",
            )
        )
        return None
    info = GridInfo(g.x0, g.y0, g.dx, g.dy, i_range, j_range)
    try:
        info.to_core()  # the planners' own limits on a grid
    except _core.InvalidInputError as exc:
        issues.append(Issue("grid", ErrorCode.GRID_SIZE, f"{exc}; use a larger dx/dy or a smaller airspace"))
        return None
    return info


def _check_names(spec: ScenarioSpec, issues: list[Issue]) -> None:
    for key, names in (("cluster", [c.name for c in spec.cluster]), ("nfz", [n.name for n in spec.nfz])):
        seen: dict[str, int] = {}
        for index, name in enumerate(names):
            if name in seen:
                issues.append(
                    Issue(
                        f"{key}[{index}].name",
                        ErrorCode.DUPLICATE_NAME,
                        f"name '{name}' is already used by {key}[{seen[name]}]",
                    )
                )
            seen.setdefault(name, index)


def _check_nfzs(spec: ScenarioSpec, issues: list[Issue]) -> list[_core.ConvexPolygon] | None:
    polygons = []
    for index, nfz in enumerate(spec.nfz):
        try:
            vertices = np.array(nfz.vertices, dtype=float).reshape(-1, 2)
            polygons.append(_core.ConvexPolygon(vertices, f"nfz '{nfz.name}'"))
        except _core.InvalidInputError as exc:
            vertex = f"[{exc.index}]" if exc.index is not None else ""
            issues.append(Issue(f"nfz[{index}].vertices{vertex}", exc.code, str(exc)))
    return polygons if len(polygons) == len(spec.nfz) else None


def _check_leaders_placement(
    path: str, name: str, which: str, points: np.ndarray, spec: ScenarioSpec, grid: GridInfo | None, issues: list[Issue]
) -> bool:
    """Every leader inside the airspace and on a grid node (the core's rules: Airspace.clearance,
    Grid.cell_of). Returns True when all are."""
    a = spec.airspace
    airspace = _core.Airspace(a.xmin, a.xmax, a.ymin, a.ymax)
    nodes = grid.to_core() if grid is not None else None
    ok = True
    for leader, p in enumerate(points):
        where = f"{path}[{leader}]"
        label = f"cluster '{name}': leader {leader + 1} {which} {_fmt_point(p)}"
        if not airspace.clearance(p) >= 0:
            issues.append(
                Issue(
                    where,
                    ErrorCode.LEADER_OUTSIDE_AIRSPACE,
                    f"{label} is outside the airspace [{a.xmin:g}, {a.xmax:g}] x [{a.ymin:g}, {a.ymax:g}]",
                )
            )
            ok = False
            continue
        if grid is None or nodes is None:
            continue
        try:
            nodes.cell_of(p)
        except _core.InvalidInputError:  # inside the airspace, so inside the grid: not on a node
            k = np.round([(p[0] - grid.x0) / grid.dx, (p[1] - grid.y0) / grid.dy])
            near = np.array([grid.x0, grid.y0]) + k * np.array([grid.dx, grid.dy])
            issues.append(
                Issue(
                    where, ErrorCode.LEADER_OFF_GRID, f"{label} is not on a grid node; nearest node {_fmt_point(near)}"
                )
            )
            ok = False
    return ok


def _cluster_path(base: str, exc: _core.InvalidInputError) -> str:
    """The scenario path of a core error about the cluster at ``base`` (``cluster[j]``), from the field,
    row and UAV the core names: its rules are on the file's own keys."""
    if exc.field == "in_neighbours":
        return f"{base}.followers.in_neighbours" + (f"[{exc.index}]" if exc.index is not None else "")
    if exc.field == "positions" and exc.uav is not None:
        return f"{base}.leaders.start[{exc.uav}]" if exc.uav < 3 else f"{base}.followers.positions[{exc.uav - 3}]"
    if exc.field in ("eps", "lambda_min", "delta"):
        return f"{base}.{exc.field}"
    return base


def _check_cluster(
    index: int,
    cluster: ClusterSpec,
    spec: ScenarioSpec,
    grid: GridInfo | None,
    issues: list[Issue],
    allow_unstable: bool = False,
) -> ClusterData | None:
    """All per-cluster semantic checks; returns the cluster when none failed (Theorem 3 is not
    one of them with ``allow_unstable``)."""
    base = f"cluster[{index}]"
    name = cluster.name
    count = len(issues)
    start = np.array(cluster.leaders.start, dtype=float)
    goal = np.array(cluster.leaders.goal, dtype=float)
    _check_leaders_placement(f"{base}.leaders.start", name, "start", start, spec, grid, issues)
    _check_leaders_placement(f"{base}.leaders.goal", name, "goal", goal, spec, grid, issues)

    start_degenerate = _core.is_degenerate_triangle(start)
    goal_degenerate = _core.is_degenerate_triangle(goal)
    for degenerate, which, points in ((start_degenerate, "start", start), (goal_degenerate, "goal", goal)):
        if degenerate:
            (ax, ay), (bx, by) = points[1] - points[0], points[2] - points[0]
            area = abs(ax * by - ay * bx) / 2
            issues.append(
                Issue(
                    f"{base}.leaders.{which}",
                    ErrorCode.DEGENERATE_TRIANGLE,
                    f"cluster '{name}': the {which} leading triangle "
                    f"{', '.join(_fmt_point(p) for p in points)} is degenerate "
                    f"(area {area:.3g} m^2)",
                )
            )
    if start_degenerate:
        return None  # nothing below is defined without an invertible D0

    follower_positions = np.array(cluster.followers.positions, dtype=float).reshape(-1, 2)
    positions = np.vstack([start, follower_positions])
    in_neighbours = np.array(cluster.followers.in_neighbours, dtype=np.int64).reshape(-1, 3) - 1

    weights = None
    try:
        weights = _core.communication_weights(positions, in_neighbours, name)
    except _core.InvalidInputError as exc:
        issues.append(Issue(_cluster_path(base, exc), exc.code, str(exc)))

    margins = None
    try:
        margins = _core.compute_margins(positions, cluster.eps, cluster.lambda_min, cluster.delta, name)
    except _core.InvalidInputError as exc:
        issues.append(Issue(_cluster_path(base, exc), exc.code, str(exc)))

    if not goal_degenerate:
        q, _ = _core.affine_map(start, goal)
        try:
            _core.polar_decomposition(q)  # the core's rule: det Q > 0, no fold
        except _core.InvalidInputError as exc:
            if exc.code != ErrorCode.FOLDED_DEFORMATION:
                raise
            issues.append(
                Issue(
                    f"{base}.leaders.goal",
                    ErrorCode.MIRRORED_GOAL,
                    f"cluster '{name}': the goal triangle is a mirror image of the start "
                    f"(det Q = {float(np.linalg.det(q)):.6g} <= 0); a fold of the swarm is never valid",
                )
            )
        else:
            if margins is not None and not _goal_within_deformation_bound(spec, cluster, start, goal, margins):
                issues.append(
                    Issue(
                        f"{base}.leaders.goal",
                        ErrorCode.GOAL_DEFORMATION,
                        f"cluster '{name}': the goal triangle deforms the start one to "
                        + _deformation_shortfall(float(_core.singular_values(q)[0]), margins.lambda_min),
                    )
                )

    stability = None
    if weights is not None:
        stability = _core.theorem3(weights.eigenvalues_A, controller_gains(spec))
        if not stability.stable and not allow_unstable:
            issues.append(
                Issue(
                    "controller",
                    ErrorCode.THEOREM3,
                    f"cluster '{name}': the gains fail Theorem 3 for eigenvalue mu = "
                    f"{stability.worst_mu:.6g} of A (a root has real part "
                    f"{stability.max_real_part:.6g} >= 0)",
                )
            )

    if len(issues) > count or weights is None or margins is None or stability is None:
        return None
    return ClusterData(
        index=index,
        name=name,
        eps=cluster.eps,
        positions=_frozen(positions),
        in_neighbours=_frozen(in_neighbours),
        start=_frozen(start),
        goal=_frozen(goal),
        weights=weights,
        margins=margins,
        stability=stability,
    )


def _deformation_shortfall(lambda1: float, lambda_min: float) -> str:
    """The message's "lambda1 = ... < lambda_min = ...", with all the digits and a hint when the two differ
    only by the rounding of the coordinates (the bound is exact: docs/safety.md#exact-decisions)."""
    if abs(lambda1 - lambda_min) > 1e-9 * lambda_min:
        return f"lambda1 = {lambda1:.6g} < lambda_min = {lambda_min:.6g}"
    return (
        f"lambda1 a hair below lambda_min = {lambda_min!r} (floating point gives {lambda1!r}): the coordinates' "
        "rounding changed an edge, and the deformation bound is decided exactly; give the goal exactly the start's "
        "edges (a translation by an offset that keeps every coordinate exact, such as a multiple of 0.5), or a "
        "lambda_min a little lower"
    )


def _goal_within_deformation_bound(
    spec: ScenarioSpec, cluster: ClusterSpec, start: np.ndarray, goal: np.ndarray, margins: _core.ClusterMargins
) -> bool:
    """The certifier's deformation condition (``docs/safety.md#deformation-bound``) on the goal triangle alone."""
    a = spec.airspace
    alone = _core.ClusterSafety(start, margins.lambda_min, margins.delta, cluster.eps, cluster.name)
    checker = _core.StepChecker(_core.SafetyProblem(_core.Airspace(a.xmin, a.xmax, a.ymin, a.ymax), [alone]))
    certificate = checker.certify_configuration(goal[None])
    return all(c.satisfied for c in certificate.conditions if c.kind == _core.ConditionKind.DEFORMATION)


def controller_gains(spec: ScenarioSpec) -> _core.ControllerGains:
    """The scenario's ``[controller]`` as a ``_core.ControllerGains``."""
    c = spec.controller
    return _core.ControllerGains(c.g1, c.g2, c.g3, c.g4, c.k_psi, c.k_psi_dot)


def _check_configurations(scenario: Scenario, issues: list[Issue]) -> None:
    """Start and goal configurations must satisfy every condition of a valid step
    (``docs/safety.md#start-and-goal``)."""
    checker = scenario.step_checker()
    for which, config, code in (
        ("start", scenario.start, ErrorCode.START_CLEARANCE),
        ("goal", scenario.goal, ErrorCode.GOAL_CLEARANCE),
    ):
        certificate = checker.certify_configuration(config)
        if certificate.valid:
            continue
        for condition in certificate.conditions:
            if condition.satisfied:
                continue
            cluster = scenario.clusters[condition.cluster]
            issues.append(
                Issue(
                    f"cluster[{cluster.index}].leaders.{which}",
                    code,
                    f"the {which} configuration violates the {condition.kind} condition for "
                    f"{scenario.condition_subject(condition)}: {condition.describe()} "
                    f"(margin {condition.margin:.6g})",
                )
            )


def _check_domain(spec: ScenarioSpec, issues: list[Issue]) -> None:
    """Coordinates beyond the certifier's stated domain (docs/safety.md#domain-of-the-guarantee)."""
    limit = _core.CERTIFIER_MAX_COORDINATE
    values = [(f"airspace.{k}", getattr(spec.airspace, k)) for k in ("xmin", "xmax", "ymin", "ymax")]
    for index, nfz in enumerate(spec.nfz):
        values += [(f"nfz[{index}].vertices[{v}]", max(abs(x) for x in p)) for v, p in enumerate(nfz.vertices)]
    for where, value in values:
        if abs(value) > limit:
            issues.append(
                Issue(
                    where,
                    ErrorCode.OUT_OF_RANGE,
                    f"coordinate magnitude {abs(value):g} m is beyond the certifier's domain of {limit:g} m "
                    "(docs/safety.md#domain-of-the-guarantee)",
                )
            )


def _build(spec: ScenarioSpec, source: str, issues: list[Issue], allow_unstable: bool = False) -> Scenario | None:
    _check_domain(spec, issues)
    grid = _check_grid(spec, issues)
    _check_names(spec, issues)
    nfzs = _check_nfzs(spec, issues)
    checked = [_check_cluster(j, c, spec, grid, issues, allow_unstable) for j, c in enumerate(spec.cluster)]
    clusters = [c for c in checked if c is not None]
    if issues or grid is None or nfzs is None or len(clusters) != len(checked):
        return None
    a = spec.airspace
    scenario = Scenario(
        spec=spec,
        source=source,
        grid=grid,
        clusters=tuple(clusters),
        nfzs=tuple(nfzs),
        airspace=_core.Airspace(a.xmin, a.xmax, a.ymin, a.ymax),
        start=_frozen(np.stack([c.start for c in clusters])),
        goal=_frozen(np.stack([c.goal for c in clusters])),
    )
    _check_configurations(scenario, issues)
    return None if issues else scenario
