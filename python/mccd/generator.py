"""Random scenarios behind ``mccd new`` and `generate_scenario` (``docs/scenario-format.md#generated-scenarios``).

`generate_scenario` turns one validated `GeneratorParams` into a `Scenario` whose start and goal
configurations are certified (``docs/safety.md#start-and-goal``), i.e. one that ``mccd check``
accepts; it is *solvable-looking*, not proven solvable. The same parameters give the same scenario,
and `scenario_toml` the same bytes (for one numpy build, as `mccd.generate_followers`). The steps,
each drawing from one ``numpy.random.default_rng(seed)`` in this order:

1. *Shapes.* Each cluster's start triangle is drawn from the lattice triangles whose vertices are
   grid nodes of a ``triangle_cells`` x ``triangle_cells`` square that they span, with every angle at
   least `MIN_ANGLE_DEG`. Its followers are `mccd.generate_followers`' layout of the triangle's
   congruence class (seed ``follower_seed``), carried over by the exact symmetry of the square
   lattice that maps the class's representative onto it: one layout per class, cached, and Theorem 1
   margins identical across the class.
2. *Starts*, then *goals*, then *no-fly zones*, each placed by rejection sampling: a bounded number
   of candidate positions (``max_attempts``; drawn without repetition among the grid translations),
   each accepted only when ``mccd._core``'s certifier finds the configuration valid with what is
   already placed, the very test the scenario loader applies. Goals are the start triangle
   translated, rotated by a multiple of 90 degrees or also deformed within the deformation bound
   (`GoalShape`). NFZs are convex polygons inscribed in random ellipses, inside the airspace,
   pairwise disjoint. When one finds no room the placement starts over, ``restarts`` times at most.
3. The scenario mapping is validated by `mccd.scenario_from_dict`, the loader itself.

A request that cannot be met raises `GeneratorError` (a `ValueError`): at once when an area bound
shows that it cannot fit (`_Placer.check_area`), otherwise when the last try runs out of attempts.
"""

from __future__ import annotations

import functools
import itertools
import math
import shlex
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator

from mccd import _core
from mccd._core import ErrorCode
from mccd.layout import generate_followers, max_followers_bound
from mccd.scenario import MAX_FOLLOWERS, Scenario, ScenarioError, scenario_from_dict
from mccd.scenario_schema import MAX_COORDINATE, format_path
from mccd.toml_format import dumps_toml

__all__ = [
    "MAX_CLUSTERS",
    "MAX_NFZS",
    "MAX_TRIANGLE_CELLS",
    "MIN_ANGLE_DEG",
    "GeneratorError",
    "GeneratorParams",
    "GoalShape",
    "generate_scenario",
    "params_from",
    "scenario_toml",
]

#: Most clusters one request may ask for: far beyond what the joint planners handle.
MAX_CLUSTERS = 1000
#: Most no-fly zones one request may ask for.
MAX_NFZS = 1000
#: Largest ``triangle_cells``: the lattice triangles of the square are enumerated, (c + 1)^6 of them.
MAX_TRIANGLE_CELLS = 5
#: Smallest angle (degrees) of a generated leading triangle. It keeps the reference triangles well
#: conditioned (edge-matrix condition number at most 4 for triangle_cells <= 5), so that a rigid goal
#: at lambda_min = 1 is decided by the certifier's tolerance, not by rounding
#: (docs/safety.md#deformation-bound), and leaves room for followers.
MIN_ANGLE_DEG = 30.0
#: Decimals of follower coordinates (m), as `mccd.generate_followers` rounds them.
FOLLOWER_DECIMALS = 4
#: Decimals of NFZ vertex coordinates (m).
NFZ_DECIMALS = 2
#: Vertex counts of a generated NFZ: 3 to 8.
NFZ_VERTICES = (3, 8)


class GeneratorError(_core.InvalidInputError):
    """A generator request that is invalid, or that cannot be met (too much for the airspace).

    ``code`` is ``invalid-argument`` for a parameter out of its range, ``out-of-range`` for a request
    the airspace cannot hold; ``field`` names the parameter to change.
    """


class GoalShape(StrEnum):
    """How a cluster's goal triangle is made from its start triangle."""

    #: The start triangle translated: the cluster can fly there rigidly.
    TRANSLATED = "translated"
    #: Translated and rotated by a random multiple of 90 degrees (lambda1 = 1 at the goal).
    ROTATED = "rotated"
    #: Rotated, then each vertex moved by up to one grid cell in x and y: uniformly among the distinct
    #: triangles so made that stay within the deformation bound lambda_min (the rotated triangle when
    #: none does).
    DEFORMED = "deformed"


_Metres = Annotated[float, Field(gt=0, le=MAX_COORDINATE)]
_Cells = Annotated[float, Field(gt=0, le=MAX_COORDINATE)]


class GeneratorParams(BaseModel):
    """Everything `generate_scenario` needs; strict like the scenario schema (unknown keys, strings
    for numbers, NaN refused), frozen. The CLI options of ``mccd new`` are these fields, with dashes.
    ``size`` comes after ``spacing`` and ``triangle_cells`` because its check uses them."""

    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)

    clusters: Annotated[int, Field(ge=1, le=MAX_CLUSTERS)] = Field(description="Number of clusters.")
    nfz: Annotated[int, Field(ge=0, le=MAX_NFZS)] = Field(0, description="Number of no-fly zones.")
    spacing: _Metres = Field(10.0, description="Grid spacing (m), the same along x and y; default: the paper's.")
    triangle_cells: Annotated[int, Field(ge=1, le=MAX_TRIANGLE_CELLS)] = Field(
        2, description="Leading triangles have grid-node vertices spanning a square of this many cells."
    )
    size: Annotated[tuple[_Metres, _Metres], Field(strict=False)] = Field(
        description="Width and height (m) of the airspace [0, W] x [0, H]; at least one triangle across."
    )
    seed: Annotated[int, Field(ge=0, lt=2**63)] = Field(
        0, description="Seed of every random choice of the placement; written as the scenario's seed."
    )
    lambda_min: Annotated[float, Field(gt=0, le=1)] = Field(
        0.5, description="Every cluster's lambda_min (Theorem 1); default: the paper's."
    )
    delta: _Metres | None = Field(
        None,
        description="Every cluster's delta (m), written beside lambda_min (they must satisfy Theorem 1 with "
        "the layout's delta_max); unset: derived from lambda_min.",
    )
    followers: Annotated[int, Field(ge=0, le=MAX_FOLLOWERS)] = Field(
        0, description="Followers per cluster, laid out by mccd.generate_followers."
    )
    eps: _Metres = Field(0.5, description="Radius of every UAV's body (m); default: the paper's.")
    goal_shape: Annotated[GoalShape, Field(strict=False)] = Field(
        GoalShape.ROTATED, description="How each goal triangle is made from the start triangle."
    )
    nfz_size: Annotated[tuple[_Cells, _Cells], Field(strict=False)] = Field(
        (0.5, 1.5), description="Range of the semi-axes of the ellipse each NFZ is inscribed in (grid cells)."
    )
    max_attempts: Annotated[int, Field(ge=1, le=10**7)] = Field(
        1000, description="Candidate positions tried per cluster start, cluster goal and NFZ in one try."
    )
    restarts: Annotated[int, Field(ge=0, le=10**4)] = Field(
        10,
        description="Times the placement starts over (new positions, the same triangles) when a cluster or NFZ "
        "finds no room, before giving up.",
    )
    follower_seed: Annotated[int, Field(ge=0, lt=2**63)] = Field(
        0,
        description="Seed of the follower layouts: one triangle shape gets one layout whatever the placement "
        "seed, so a sweep over seeds reuses it.",
    )
    name: Annotated[str, Field(min_length=1)] | None = Field(
        None, description="Scenario name; unset: random_c<clusters>_nfz<nfz>_seed<seed>."
    )

    @field_validator("size")
    @classmethod
    def _size(cls, value: tuple[float, float], info: ValidationInfo) -> tuple[float, float]:
        spacing, cells = info.data.get("spacing"), info.data.get("triangle_cells")
        if spacing is None or cells is None:
            return value  # reported at their own fields
        nodes = _node_counts(value, spacing)
        for axis, count in zip("xy", nodes, strict=True):
            if count - 1 < cells:
                raise ValueError(
                    f"the airspace {value[0]:g} x {value[1]:g} m spans {count - 1} grid cell(s) of {spacing:g} m "
                    f"along {axis}, fewer than one triangle's {cells} (triangle_cells); enlarge it or use a "
                    "smaller spacing"
                )
        try:
            _core.Grid(0.0, 0.0, spacing, spacing, nodes[0], nodes[1])  # the planners' limits on a grid
        except _core.InvalidInputError as exc:
            raise ValueError(f"{exc}; use a larger spacing or a smaller airspace") from None
        return value

    @field_validator("nfz_size")
    @classmethod
    def _nfz_size(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not value[0] <= value[1]:
            raise ValueError(f"({value[0]:g}, {value[1]:g}) must have low <= high")
        return value

    @property
    def scenario_name(self) -> str:
        """``name``, or the default made of clusters, nfz and seed."""
        return self.name or f"random_c{self.clusters}_nfz{self.nfz}_seed{self.seed}"

    def command_line(self) -> str:
        """The ``mccd new`` command that makes this scenario, every parameter given (without --out)."""
        words = ["mccd new"]
        for key, value in self.model_dump().items():
            if value is None:
                continue
            if isinstance(value, tuple):
                text = ",".join(_number(v) for v in value)
            elif isinstance(value, StrEnum):
                text = value.value
            elif isinstance(value, (int, float)):
                text = _number(value)
            else:
                text = shlex.quote(str(value))
            words.append(f"--{key.replace('_', '-')} {text}")
        return " ".join(words)


def _node_counts(size: tuple[float, float], spacing: float) -> tuple[int, int]:
    """Grid nodes ``k * spacing``, k = 0, 1, ..., along x and y that the airspace [0, W] x [0, H]
    holds, as the generator computes their coordinates (float k times spacing): none beyond an edge."""
    counts = []
    for extent in size:
        last = math.floor(extent / spacing)
        while last * spacing > extent:
            last -= 1
        while (last + 1) * spacing <= extent:
            last += 1
        counts.append(last + 1)
    return counts[0], counts[1]


def _number(value: float) -> str:
    """A number as the command line takes it back: 100.0 -> "100", 0.25 -> "0.25" (repr otherwise)."""
    if isinstance(value, int) or float(value).is_integer():
        return str(int(value))
    return repr(float(value))


def params_from(params: GeneratorParams | None = None, /, **fields: Any) -> GeneratorParams:
    """``params`` with ``fields`` replaced, or a new `GeneratorParams` from ``fields``, validated.
    Throws GeneratorError naming every bad field."""
    data = {**(params.model_dump() if params is not None else {}), **fields}
    try:
        return GeneratorParams.model_validate(data)
    except ValidationError as exc:
        raise _params_error(exc) from None


def _params_error(exc: ValidationError) -> GeneratorError:
    known = ", ".join(GeneratorParams.model_fields)
    lines = []
    for error in exc.errors():
        path = format_path(tuple(error["loc"]))
        if error["type"] == "extra_forbidden":
            lines.append(f"unknown generator parameter '{path}' (known: {known})")
            continue
        message = error["msg"].removeprefix("Value error, ")
        if error["type"] not in ("missing", "value_error") and "input" in error:
            message += f", got {error['input']!r}"
        lines.append(f"{path}: {message}" if path else message)
    first = exc.errors()[0]["loc"] if exc.errors() else ()
    return GeneratorError(
        "invalid generator parameters: " + "; ".join(lines),
        ErrorCode.INVALID_ARGUMENT,
        field=format_path(tuple(first)) or None,
    )


# --------------------------------------------------------------------------------------------
# Triangle shapes and their follower layouts

# The 8 symmetries of the square lattice (rotations by multiples of 90 degrees, then reflections):
# integer matrices, exact on floats, so a mapped layout keeps its distances bit for bit.
_ROTATIONS = tuple(np.array(m) for m in ([[1, 0], [0, 1]], [[0, -1], [1, 0]], [[-1, 0], [0, -1]], [[0, 1], [-1, 0]]))
_SYMMETRIES = _ROTATIONS + tuple(r @ np.array([[1, 0], [0, -1]]) for r in _ROTATIONS)


@dataclass(frozen=True, eq=False)
class _Shape:
    """A leading triangle as integer offsets (3, 2) in grid cells, its smallest corner at (0, 0),
    and how its class representative ``key`` maps onto it: ``offsets[perm[k]] = (key[k] + shift) @ matrix``."""

    offsets: np.ndarray
    key: tuple[int, ...]
    matrix: np.ndarray
    perm: tuple[int, ...]
    shift: np.ndarray

    @property
    def area(self) -> float:
        """Area in square cells."""
        (ax, ay), (bx, by) = self.offsets[1] - self.offsets[0], self.offsets[2] - self.offsets[0]
        return abs(float(ax * by - ay * bx)) / 2


def _smallest_angle(t: np.ndarray) -> float:
    """Smallest interior angle (degrees) of the integer triangle ``t``; 0 when degenerate."""
    (ax, ay), (bx, by) = t[1] - t[0], t[2] - t[0]
    if ax * by - ay * bx == 0:
        return 0.0
    angles = []
    for k in range(3):
        u, v = t[(k + 1) % 3] - t[k], t[(k + 2) % 3] - t[k]
        angles.append(math.degrees(math.acos(float(u @ v) / math.hypot(*u) / math.hypot(*v))))
    return min(angles)


def _canonical(offsets: np.ndarray) -> _Shape:
    """The class representative of ``offsets`` under the lattice symmetries and leader relabelling."""
    best: tuple[tuple[int, ...], np.ndarray, tuple[int, ...], np.ndarray] | None = None
    for matrix in _SYMMETRIES:
        for perm in itertools.permutations(range(3)):
            mapped = (offsets @ matrix.T)[list(perm)]
            shift = mapped.min(axis=0)
            key = tuple(int(v) for v in (mapped - shift).ravel())
            if best is None or key < best[0]:
                best = (key, matrix, perm, shift)
    assert best is not None
    key, matrix, perm, shift = best
    # mapped = offsets[perm] @ matrix.T, so offsets[perm] = (key + shift) @ matrix (matrix orthogonal).
    return _Shape(offsets, key, matrix, perm, shift)


@functools.cache
def _shapes(cells: int) -> tuple[_Shape, ...]:
    """Every leading triangle the generator draws from (ordered leaders, every orientation)."""
    nodes = [np.array(p) for p in itertools.product(range(cells + 1), repeat=2)]
    shapes = []
    for triple in itertools.permutations(nodes, 3):
        t = np.array(triple)
        if t.min(axis=0).tolist() != [0, 0] or int(t.max()) != cells:
            continue
        if _smallest_angle(t) >= MIN_ANGLE_DEG:
            shapes.append(_canonical(t))
    return tuple(shapes)


@functools.lru_cache(maxsize=512)
def _class_layout(
    key: tuple[int, ...], spacing: float, count: int, eps: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """`mccd.generate_followers`' layout (positions (K, 2) m, 1-based in_neighbours (K, 3)) of the
    class representative ``key`` scaled by ``spacing``."""
    leaders = np.array(key, dtype=float).reshape(3, 2) * spacing
    positions, in_neighbours = generate_followers(leaders, count, eps, seed, decimals=FOLLOWER_DECIMALS)
    positions.setflags(write=False)
    in_neighbours.setflags(write=False)
    return positions, in_neighbours


def _layout(shape: _Shape, params: GeneratorParams) -> tuple[np.ndarray, np.ndarray]:
    """Followers of ``shape`` (positions (K, 2) in metres with the shape's (0, 0) corner at the origin,
    1-based in_neighbours (K, 3)): the class layout carried over by the shape's symmetry. Throws
    InvalidInputError, before any layout is made, when `mccd.layout.max_followers_bound` shows that
    the triangle cannot hold the followers with the margin Theorem 1 will ask."""
    # That margin (the inverse of P37): with delta given, (delta + eps) / (delta_max + eps) <=
    # lambda_min; with delta derived, delta = lambda_min (delta_max + eps) - eps > 0.
    delta = params.delta if params.delta is not None else 0.0
    needed = max((delta + params.eps) / params.lambda_min - params.eps, 0.0)
    leaders = np.array(shape.key, dtype=float).reshape(3, 2) * params.spacing
    most = max_followers_bound(leaders, params.eps, needed)
    if params.followers > most:
        raise _core.InvalidInputError(
            f"a triangle of {shape.area * params.spacing**2:g} m^2 holds at most {most} follower(s) with the "
            f"delta_max > {needed:.4g} m that lambda_min = {params.lambda_min:g}"
            + (f" with delta = {params.delta:g} m" if params.delta is not None else "")
            + f" needs (each follower needs a disk "
            f"of radius {params.eps + needed:.4g} m inside it)",
            ErrorCode.DELTA_MAX_NOT_POSITIVE,
            field="followers",
        )
    positions, in_neighbours = _class_layout(
        shape.key, params.spacing, params.followers, params.eps, params.follower_seed
    )
    mapped = (positions + shape.shift * params.spacing) @ shape.matrix
    leader_number = np.array([0, *(p + 1 for p in shape.perm)])  # representative's leader k -> shape's
    renumbered = np.where(in_neighbours <= 3, leader_number[np.minimum(in_neighbours, 3)], in_neighbours)
    return mapped, renumbered


# Every move of the three vertices of a triangle by up to one cell in x and y: (729, 3, 2).
_VERTEX_MOVES = np.array(list(itertools.product(itertools.product((-1, 0, 1), repeat=2), repeat=3)))


@functools.lru_cache(maxsize=4096)
def _deformed_goals(
    start: tuple[int, ...], goal: tuple[int, ...], spacing: float, lambda_min: float, nodes: tuple[int, int]
) -> tuple[np.ndarray, ...]:
    """The goal triangles (offsets in cells, smallest corner at (0, 0)) that move the vertices of
    ``goal`` by up to one cell each, fit in ``nodes``, differ from ``goal``, and that the certifier
    finds within the deformation bound ``lambda_min`` of ``start`` (the loader's goal-deformation
    test; the condition depends on the two triangles' shapes and lambda_min only, so the placeholder
    delta and eps of the cluster do not enter it)."""
    reference = np.array(goal).reshape(3, 2)
    moved = reference + _VERTEX_MOVES
    moved = moved - moved.min(axis=1, keepdims=True)
    keep = np.all(moved.max(axis=1) <= np.array(nodes) - 1, axis=1) & np.any(moved != reference, axis=(1, 2))
    airspace = _core.Airspace(0.0, (nodes[0] - 1) * spacing, 0.0, (nodes[1] - 1) * spacing)
    cluster = _core.ClusterSafety(np.array(start, dtype=float).reshape(3, 2) * spacing, lambda_min, 1.0, 1.0)
    checker = _core.StepChecker(_core.SafetyProblem(airspace, [cluster]))
    found: dict[tuple[int, ...], np.ndarray] = {}  # distinct triangles, in the order of the moves
    for candidate in moved[keep]:
        key = tuple(int(v) for v in candidate.ravel())
        if key not in found and checker.is_valid_configuration((candidate * spacing)[None]):
            found[key] = candidate
    return tuple(found.values())


# --------------------------------------------------------------------------------------------
# Placement


@dataclass
class _Cluster:
    name: str
    shape: _Shape
    followers: np.ndarray  # (K, 2) m, relative to the shape's (0, 0) corner
    in_neighbours: np.ndarray  # (K, 3) 1-based
    start: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (3, 2) m
    goal: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (3, 2) m
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (K, 2) m, placed followers
    margins: _core.ClusterMargins | None = None

    @property
    def radius(self) -> float:
        """delta + eps: how far the cluster's triangle must keep from an NFZ (half a pair's clearance)."""
        assert self.margins is not None
        return float(self.margins.delta + self.margins.eps)

    def safety(self) -> _core.ClusterSafety:
        assert self.margins is not None
        return _core.ClusterSafety(self.start, self.margins.lambda_min, self.margins.delta, self.margins.eps, self.name)


@dataclass
class _Stats:
    """Candidate positions tried, per stage (for tests and measurements)."""

    start_attempts: list[int] = field(default_factory=list)
    goal_attempts: list[int] = field(default_factory=list)
    nfz_attempts: list[int] = field(default_factory=list)
    layouts: int = 0  # distinct triangle classes, each one follower layout
    restarts: int = 0


def _box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return points.min(axis=0), points.max(axis=0)


def _box_gap(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> float:
    """Distance between two axis-aligned boxes: a lower bound on the distance between what they hold."""
    gap = np.maximum(0.0, np.maximum(b[0] - a[1], a[0] - b[1]))
    return float(np.hypot(gap[0], gap[1]))


class _Placer:
    def __init__(self, params: GeneratorParams):
        self.params = params
        self.rng = np.random.default_rng(params.seed)
        width, height = params.size
        self.airspace = _core.Airspace(0.0, width, 0.0, height)
        self.nodes = _node_counts(params.size, params.spacing)
        self.clusters: list[_Cluster] = []
        self.nfzs: list[tuple[np.ndarray, _core.ConvexPolygon]] = []
        # Bounding boxes (low, high) of the placed start and goal triangles, and radii, for `_near`.
        self.boxes = {which: np.zeros((params.clusters, 2, 2)) for which in ("start", "goal")}
        self.placed = {"start": 0, "goal": 0}
        self.radii = np.zeros(params.clusters)
        self.nfz_boxes = np.zeros((params.nfz, 2, 2))
        self.stats = _Stats()

    # -- messages

    def _where(self) -> str:
        width, height = self.params.size
        return f"a {width:g} x {height:g} m airspace"

    def reset(self) -> None:
        """Forgets every placement (the shapes and layouts stay) for a new try."""
        for cluster in self.clusters:
            cluster.start = cluster.goal = np.zeros((0, 2))
        self.placed = {"start": 0, "goal": 0}
        self.nfzs = []

    def no_room(self, failure: _NoRoom, tries: int) -> GeneratorError:
        """The error of the try that got furthest."""
        p = self.params
        detail = f"{failure.detail}" + (f" (the best of {tries} tries)" if tries > 1 else "")
        if failure.what == "nfz":
            return GeneratorError(
                f"cannot place {p.nfz} no-fly zones in {self._where()} clear of the clusters' starts and goals: "
                f"{detail}; enlarge the airspace (size) or ask for fewer or smaller no-fly zones (nfz, nfz_size)",
                ErrorCode.OUT_OF_RANGE,
                field="nfz",
            )
        return self._too_many_clusters(detail)

    def _too_many_clusters(self, detail: str) -> GeneratorError:
        return GeneratorError(
            f"cannot place {self.params.clusters} clusters in {self._where()}: {detail}; "
            "enlarge the airspace (size) or ask for fewer clusters",
            ErrorCode.OUT_OF_RANGE,
            field="clusters",
        )

    # -- shapes and capacity

    def check_area(self, shapes: Sequence[_Shape], radii: Sequence[float]) -> None:
        """Refuses at once what cannot fit. Triangles at distance >= r_i + r_j from each other have
        disjoint r-neighbourhoods, of area A + P r + pi r^2 (Steiner's formula), all inside the
        rectangle of grid nodes grown by max r: their total cannot exceed its area. The NFZs, disjoint
        from each other and from those neighbourhoods and inside the airspace, add their smallest
        possible area (`_smallest_nfz_area`) to the same sum over the airspace grown by max r."""
        p = self.params
        s = p.spacing
        need = 0.0
        for shape, r in zip(shapes, radii, strict=True):
            t = shape.offsets * s
            perimeter = sum(float(np.hypot(*(t[(k + 1) % 3] - t[k]))) for k in range(3))
            need += shape.area * s * s + perimeter * r + math.pi * r * r
        grow = 2 * max(radii)
        have = ((self.nodes[0] - 1) * s + grow) * ((self.nodes[1] - 1) * s + grow)
        clearance = f"each with the clearance it needs around it (at least {min(radii):.3g} m)"
        if need > have:
            raise self._too_many_clusters(
                f"their leading triangles, {clearance}, cover at least {need:.0f} m^2, more than the {have:.0f} m^2 "
                "available"
            )
        nfz_area = p.nfz * _smallest_nfz_area(p)
        have = (p.size[0] + grow) * (p.size[1] + grow)
        if need + nfz_area > have:
            raise GeneratorError(
                f"cannot place {p.nfz} no-fly zones in {self._where()} with {p.clusters} clusters: the no-fly zones "
                f"cover at least {nfz_area:.0f} m^2 and the leading triangles, {clearance}, {need:.0f} m^2, more than "
                f"the {have:.0f} m^2 available; enlarge the airspace (size) or ask for fewer or smaller no-fly zones "
                "(nfz, nfz_size)",
                ErrorCode.OUT_OF_RANGE,
                field="nfz",
            )

    def _no_triangle(self, failed: dict[tuple[int, ...], str]) -> GeneratorError:
        p = self.params
        asked = [f"{p.followers} follower(s)", f"lambda_min = {p.lambda_min:g}"]
        remedies = ["larger triangles (triangle_cells, spacing)", "a larger lambda_min"]
        if p.delta is not None:
            asked.append(f"delta = {p.delta:g} m")
            remedies.insert(0, "a smaller delta")
        if p.followers:
            remedies.insert(0, "fewer followers")
        example = next(iter(failed.values()))
        return GeneratorError(
            f"no leading triangle spanning {p.triangle_cells} cell(s) of {p.spacing:g} m satisfies Theorem 1 with "
            f"{', '.join(asked)} (for example {example}); ask for {', '.join(remedies[:-1])} or {remedies[-1]}",
            ErrorCode.OUT_OF_RANGE,
            field="followers" if p.followers else "delta" if p.delta is not None else "lambda_min",
        )

    def choose_shapes(self) -> None:
        p = self.params
        catalogue = _shapes(p.triangle_cells)
        smallest = min(catalogue, key=lambda sh: sh.area)
        self.check_area([smallest] * p.clusters, [p.eps] * p.clusters)  # a derived delta is > 0
        failed: dict[tuple[int, ...], str] = {}
        for j in range(p.clusters):
            while True:
                options = [sh for sh in catalogue if sh.key not in failed]
                if not options:
                    raise self._no_triangle(failed)
                shape = options[int(self.rng.integers(len(options)))]
                try:
                    followers, in_neighbours = _layout(shape, p)
                    # The margins where the triangle is placed differ from these by rounding only.
                    leaders = shape.offsets * p.spacing
                    name = "triangle " + ", ".join(f"({x:g}, {y:g})" for x, y in leaders)
                    margins = _core.compute_margins(np.vstack([leaders, followers]), p.eps, p.lambda_min, p.delta, name)
                except _core.InvalidInputError as exc:
                    failed[shape.key] = str(exc)
                    continue
                break
            self.clusters.append(_Cluster(f"c{j + 1}", shape, followers, in_neighbours, margins=margins))
        self.stats.layouts = len({c.shape.key for c in self.clusters})

    # -- clusters

    def _translations(self, offsets: np.ndarray) -> tuple[np.ndarray, int]:
        """Candidate grid translations (cells) of ``offsets``, at most max_attempts of them, drawn
        without repetition; and how many there are in all."""
        extent = offsets.max(axis=0)
        nx, ny = self.nodes[0] - int(extent[0]), self.nodes[1] - int(extent[1])
        total = max(nx, 0) * max(ny, 0)
        if total == 0:
            return np.zeros((0, 2), dtype=np.int64), 0
        picks = self.rng.choice(total, size=min(total, self.params.max_attempts), replace=False)
        return np.stack([picks // ny, picks % ny], axis=1), total

    def _near(self, box: tuple[np.ndarray, np.ndarray], radius: float, which: str) -> list[_Cluster]:
        """The placed clusters whose ``which`` ("start", "goal") triangle could be within ``radius`` +
        their own radius of ``box``: the only ones the certifier needs to see, since the distance of
        two boxes bounds that of what they hold from below. One grid spacing of slack leaves every
        near-tie to the certifier."""
        count = self.placed[which]
        low, high = self.boxes[which][:count, 0], self.boxes[which][:count, 1]
        gap = np.maximum(0.0, np.maximum(low - box[1], box[0] - high))
        reach = radius + self.radii[:count] + self.params.spacing
        return [self.clusters[k] for k in np.flatnonzero(np.hypot(gap[:, 0], gap[:, 1]) < reach)]

    def _accept(self, cluster: int, which: str) -> None:
        """Records the ``which`` triangle of cluster ``cluster`` (placed in order) for `_near`."""
        assert self.placed[which] == cluster
        low, high = _box(getattr(self.clusters[cluster], which))
        self.boxes[which][cluster] = (low, high)
        self.radii[cluster] = self.clusters[cluster].radius
        self.placed[which] += 1

    def _certified(self, clusters: Sequence[_Cluster], which: str, nfzs: Sequence[_core.ConvexPolygon] = ()) -> bool:
        """The certifier's verdict on the ``which`` configuration of ``clusters`` (the loader's test)."""
        problem = _core.SafetyProblem(self.airspace, [c.safety() for c in clusters], list(nfzs))
        configuration = np.stack([getattr(c, which) for c in clusters])
        return bool(_core.StepChecker(problem).is_valid_configuration(configuration))

    def place_starts(self) -> None:
        p = self.params
        s = p.spacing
        for j, cluster in enumerate(self.clusters):
            candidates, total = self._translations(cluster.shape.offsets)
            placed, tried = False, 0
            for t in candidates:
                tried += 1
                cluster.start = (cluster.shape.offsets + t) * s
                cluster.positions = np.round(cluster.followers + t * s, FOLLOWER_DECIMALS)
                cluster.margins = _core.compute_margins(
                    np.vstack([cluster.start, cluster.positions]), p.eps, p.lambda_min, p.delta, cluster.name
                )
                near = self._near(_box(cluster.start), cluster.radius, "start")
                if self._certified([*near, cluster], "start"):
                    placed = True
                    self._accept(j, "start")
                    break
            self.stats.start_attempts.append(tried)
            if not placed:
                cluster.start = np.zeros((0, 2))
                raise _NoRoom(
                    j,
                    "clusters",
                    f"the start of cluster {j + 1} fits nowhere after {_tries(len(candidates), total)}, only {j} fit",
                )

    def _goal_offsets(self, cluster: _Cluster) -> np.ndarray:
        """The goal triangle's offsets (cells), smallest corner at (0, 0) (GoalShape)."""
        p = self.params
        offsets = cluster.shape.offsets
        if p.goal_shape != GoalShape.TRANSLATED:
            offsets = offsets @ _ROTATIONS[int(self.rng.integers(4))].T
            offsets = offsets - offsets.min(axis=0)
        if p.goal_shape != GoalShape.DEFORMED:
            return offsets
        valid = _deformed_goals(
            tuple(cluster.shape.offsets.ravel()), tuple(offsets.ravel()), p.spacing, p.lambda_min, self.nodes
        )
        return valid[int(self.rng.integers(len(valid)))] if valid else offsets

    def place_goals(self) -> None:
        s = self.params.spacing
        for j, cluster in enumerate(self.clusters):
            offsets = self._goal_offsets(cluster)
            candidates, total = self._translations(offsets)
            placed, tried = False, 0
            for t in candidates:
                tried += 1
                cluster.goal = (offsets + t) * s
                if np.array_equal(cluster.goal, cluster.start):
                    continue  # a cluster that need not move is no task
                near = self._near(_box(cluster.goal), cluster.radius, "goal")
                if self._certified([*near, cluster], "goal"):
                    placed = True
                    self._accept(j, "goal")
                    break
            self.stats.goal_attempts.append(tried)
            if not placed:
                cluster.goal = np.zeros((0, 2))
                raise _NoRoom(
                    self.params.clusters + j,
                    "clusters",
                    f"the goal of cluster {j + 1} fits nowhere after {_tries(len(candidates), total)}, "
                    f"only {j} goals fit",
                )

    # -- no-fly zones

    def _polygon(self) -> np.ndarray:  # keep `_smallest_nfz_area` in step with it
        """Vertices (k, 2) of a convex polygon inscribed in a random ellipse, centred on the origin."""
        p = self.params
        count = int(self.rng.integers(NFZ_VERTICES[0], NFZ_VERTICES[1] + 1))
        a, b = self.rng.uniform(p.nfz_size[0], p.nfz_size[1], size=2) * p.spacing
        turn = self.rng.uniform(0.0, math.pi)
        # One vertex in each of `count` equal sectors, away from the sector's edges: the gaps between
        # consecutive angles stay in [pi/count, 3 pi/count], so no sliver and no near-collinear triple.
        angles = (
            self.rng.uniform(0.0, 2 * math.pi)
            + 2 * math.pi * (np.arange(count) + 0.25 + 0.5 * self.rng.random(count)) / count
        )
        local = np.stack([a * np.cos(angles), b * np.sin(angles)], axis=1)
        rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
        return np.asarray(local @ rotation.T)

    def place_nfzs(self) -> None:
        """NFZs (`_polygon`) placed one by one, uniformly inside the airspace, each accepted when it
        is a valid convex polygon for the loader, disjoint from the other NFZs, and the certifier
        still finds the start and goal configurations valid with it."""
        p = self.params
        width, height = p.size
        for n in range(p.nfz):
            name = f"nfz{n + 1}"
            placed, tried = False, 0
            while not placed and tried < p.max_attempts:
                tried += 1
                local = self._polygon()
                low, high = local.min(axis=0), local.max(axis=0)
                if high[0] - low[0] > width or high[1] - low[1] > height:
                    continue
                offset = self.rng.uniform(-low, np.array([width, height]) - high)
                vertices = np.round(local + offset, NFZ_DECIMALS)
                if vertices.min() < 0 or np.any(vertices.max(axis=0) > np.array([width, height])):
                    continue
                try:
                    polygon = _core.ConvexPolygon(vertices, f"nfz '{name}'")  # the loader's polygon rules
                except _core.InvalidInputError:
                    continue
                box = _box(vertices)
                boxes = self.nfz_boxes[:n]
                touching = np.flatnonzero(
                    np.all((boxes[:, 0] <= box[1]) & (box[0] <= boxes[:, 1]), axis=1)  # overlapping boxes
                )
                if any(_core.convex_polygon_distance(vertices, self.nfzs[k][0]) <= 0.0 for k in touching):
                    continue  # NFZs are kept apart: each is one convex obstacle
                if all(
                    not near or self._certified(near, which, [polygon])
                    for which in ("start", "goal")
                    for near in [self._near(box, 0.0, which)]
                ):
                    placed = True
            self.stats.nfz_attempts.append(tried)
            if not placed:
                raise _NoRoom(2 * p.clusters + n, "nfz", f"after {p.max_attempts} attempts only {n} fit")
            self.nfzs.append((vertices, polygon))
            self.nfz_boxes[n] = box

    # -- the scenario

    def scenario_data(self) -> dict[str, Any]:
        p = self.params
        width, height = p.size
        clusters = []
        for c in self.clusters:
            entry: dict[str, Any] = {"name": c.name, "eps": p.eps, "lambda_min": p.lambda_min}
            if p.delta is not None:
                entry["delta"] = p.delta
            entry["leaders"] = {"start": c.start.tolist(), "goal": c.goal.tolist()}
            if p.followers:
                entry["followers"] = {"positions": c.positions.tolist(), "in_neighbours": c.in_neighbours.tolist()}
            clusters.append(entry)
        description = (
            f"Random scenario made by `{p.command_line()}`: {p.clusters} cluster(s) of {3 + p.followers} UAVs and "
            f"{p.nfz} convex no-fly zone(s), with certified start and goal configurations (not proven solvable)."
        )
        return {
            "name": p.scenario_name,
            "description": description,
            "seed": p.seed,
            "airspace": {"xmin": 0.0, "xmax": float(width), "ymin": 0.0, "ymax": float(height)},
            "grid": {"x0": 0.0, "y0": 0.0, "dx": p.spacing, "dy": p.spacing},
            "nfz": [{"name": f"nfz{n + 1}", "vertices": v.tolist()} for n, (v, _) in enumerate(self.nfzs)],
            "cluster": clusters,
        }


def _smallest_nfz_area(params: GeneratorParams) -> float:
    """A lower bound on the area (m^2) of an NFZ of `_Placer._polygon`. A polygon whose vertices sit
    at parameter angles t_i on the ellipse (a cos t, b sin t) has area (a b / 2) sum sin(g_i) over
    the gaps g_i between consecutive angles (the affine image of the unit circle's inscribed
    polygon). The gaps lie in [pi/k, 3 pi/k] and sum to 2 pi; sin is concave there, so the sum is
    least at a vertex of that polytope, smallest for k = 3: gaps (pi/3, 2 pi/3, pi), sum sqrt(3).
    Rounding the vertices to NFZ_DECIMALS is covered by taking 90 % of it."""
    semi_axis = params.nfz_size[0] * params.spacing
    return 0.9 * semi_axis * semi_axis * math.sqrt(3) / 2


def _tries(tried: int, total: int) -> str:
    if tried == total:
        return f"trying all {total} grid positions of its triangle"
    return f"{tried} attempts (of {total} grid positions)"


class _NoRoom(Exception):
    """One try of the placement ended: ``progress`` objects (starts, goals, NFZs) were placed."""

    def __init__(self, progress: int, what: str, detail: str):
        super().__init__(detail)
        self.progress, self.what, self.detail = progress, what, detail


def _generate(params: GeneratorParams) -> tuple[Scenario, _Stats]:
    """The scenario and the attempts it took."""
    placer = _Placer(params)
    placer.choose_shapes()
    placer.check_area([c.shape for c in placer.clusters], [c.radius for c in placer.clusters])
    best: _NoRoom | None = None
    while True:
        try:
            placer.place_starts()
            placer.place_goals()
            placer.place_nfzs()
            break
        except _NoRoom as failure:
            best = failure if best is None or failure.progress > best.progress else best
            if placer.stats.restarts == params.restarts:
                raise placer.no_room(best, params.restarts + 1) from None
            placer.stats.restarts += 1
            placer.reset()
    data = placer.scenario_data()
    try:
        scenario = scenario_from_dict(data, f"<generated {params.scenario_name}>")
    except ScenarioError as exc:  # every rule was checked while placing: this is a bug
        raise _core.NumericalError(
            f"the generated scenario fails validation (please report this with the parameters): {exc}",
            ErrorCode.NUMERICAL,
        ) from exc
    return scenario, placer.stats


def generate_scenario(params: GeneratorParams | None = None, /, **fields: Any) -> Scenario:
    """A random scenario whose start and goal configurations are certified (``mccd check`` accepts it).

    Give a `GeneratorParams`, keyword arguments (its fields), or both (the keywords replace the
    params' fields): ``generate_scenario(clusters=4, nfz=2, size=(100, 100), seed=7)``. The same
    parameters give the same scenario (`scenario_toml`: the same bytes). Throws GeneratorError (a
    `ValueError`) for bad parameters and for a request the airspace cannot hold.
    """
    return _generate(params_from(params, **fields))[0]


def scenario_toml(scenario: Scenario) -> str:
    """TOML text of ``scenario``: every key whose value is not the schema's default (the defaults
    are the schema's, so they are not restated); it reloads to the same spec."""
    return dumps_toml(scenario.spec.model_dump(mode="json", exclude_defaults=True))
