"""Plan files, JSON format ``mccd-plan/1`` (``docs/command-line.md#plan-file``), and the path cost
of a plan's waypoints.

``waypoints[k][j][l]`` is leader ``l`` of cluster ``j`` at waypoint ``k`` (x, y in metres);
``waypoints[0]`` is the start and the last one the goal. The top level describes the plan in the
file (its cost, the proven bound and gap, its refinement); ``search`` records what the planner's
search returned before any refinement (`PlanSearch`). Files of the older layout, with the
search's ``stats``, ``objective``, ``cost_kind`` and ``seed`` at the top level, read the same.
Unknown keys are allowed and kept.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, cast

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, field_validator, model_validator

from mccd import _core
from mccd._core import ErrorCode
from mccd.atomic_write import write_text
from mccd.file_input import InputFileError, read_input
from mccd.scenario import format_path

__all__ = [
    "PLAN_FORMAT",
    "Plan",
    "PlanError",
    "PlanSearch",
    "PlanStats",
    "optimality_gap",
    "plan_cost",
    "plan_from_dict",
    "plan_to_dict",
    "read_plan",
    "search_to_dict",
    "write_plan",
]

#: The ``format`` value of plan files this module reads and writes.
PLAN_FORMAT = "mccd-plan/1"
_MAX_PLAN_BYTES = 256 * 1024 * 1024


class PlanError(_core.InvalidInputError):
    """A plan file is invalid; the message names the file and field (code ``plan-file``)."""

    def __init__(self, message: str, *, field: str | None = None):
        super().__init__(message, ErrorCode.PLAN_FILE, field=field)


Point = Annotated[list[float], Field(min_length=2, max_length=2)]
Triangle = Annotated[list[Point], Field(min_length=3, max_length=3)]
Configuration = Annotated[list[Triangle], Field(min_length=1)]


def _stat_field(kind: str) -> tuple[Any, None]:
    """A counter of ``_core.PlanStats.FIELDS`` in a plan file: optional, >= 0; a float may be null
    (the planner's NaN, e.g. no first solution)."""
    number = Annotated[int, Field(ge=0)] if kind == "int" else Annotated[float, Field(ge=0)] | None
    return (number, None)


#: ``search.stats``: the planner's counters (``_core.PlanStats.FIELDS``, each optional); extra keys allowed.
_STAT_FIELDS: dict[str, Any] = {name: _stat_field(kind) for name, kind, _doc in _core.PlanStats.FIELDS}
PlanStats = create_model(
    "PlanStats", __config__=ConfigDict(strict=True, extra="allow", allow_inf_nan=False), **_STAT_FIELDS
)

NonNegative = Annotated[float, Field(ge=0)]
#: The top-level keys of the layout before ``search`` (read, never written): the search's record.
_OLD_SEARCH_KEYS = ("stats", "objective", "cost_kind", "seed")


def _check_cost_kind(value: str) -> str:
    if value not in list(_core.CostKind):
        raise ValueError(f"cost_kind must be {' or '.join(_core.CostKind)}, got {value!r}")
    return value


class _Refinement(BaseModel):
    """``refinement``: how a refined plan was found (``mccd.refinement``)."""

    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False)
    input_planner: str
    input_cost: NonNegative
    iterations: Annotated[int, Field(ge=0)]
    time_s: NonNegative = 0.0


class _Search(BaseModel):
    """``search``: the planner's search and the plan it returned (`PlanSearch`)."""

    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False)
    cost_kind: str = _core.CostKind.JOINT.value
    cost: NonNegative | None = None
    objective: NonNegative | None = None
    lower_bound: NonNegative | None = None
    gap: float | None = None  # a measured ratio: rounding may make an optimum's gap -1e-16
    steps: Annotated[int, Field(ge=0)] | None = None
    seed: int | None = None
    stats: PlanStats = PlanStats()  # type: ignore[valid-type]  # a model built from the C++ field list

    @field_validator("cost_kind")
    @classmethod
    def _kind(cls, value: str) -> str:
        return _check_cost_kind(value)


class _PlanFile(BaseModel):
    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False)
    format: Literal["mccd-plan/1"]
    scenario: str = ""
    planner: str = "unknown"
    moves: int | None = None
    status: str = "solved"
    cost: NonNegative | None = None
    lower_bound: NonNegative | None = None
    gap: NonNegative | None = None
    refined: bool = False
    refinement: _Refinement | None = None
    search: _Search | None = None
    waypoints: Annotated[list[Configuration], Field(min_length=1)]
    # The older layout's search record (`_OLD_SEARCH_KEYS`), validated under its own names.
    stats: PlanStats | None = None  # type: ignore[valid-type]  # a model built from the C++ field list
    objective: NonNegative | None = None
    cost_kind: str | None = None
    seed: int | None = None

    @field_validator("cost_kind")
    @classmethod
    def _kind(cls, value: str | None) -> str | None:
        return None if value is None else _check_cost_kind(value)

    @field_validator("moves")
    @classmethod
    def _moves(cls, value: int | None) -> int | None:
        if value is not None and value not in _core.MOVE_COUNTS:
            raise ValueError(f"moves must be {', '.join(map(str, _core.MOVE_COUNTS))} or null, got {value}")
        return value

    @model_validator(mode="after")
    def _refined_has_its_record(self) -> _PlanFile:
        if self.refined != (self.refinement is not None):
            raise ValueError("refined is true exactly when the plan has a refinement record")
        return self

    @model_validator(mode="after")
    def _one_search_layout(self) -> _PlanFile:
        old = [key for key in _OLD_SEARCH_KEYS if key in self.model_fields_set]
        if self.search is not None and old:
            raise ValueError(
                f"{', '.join(old)}: the older layout of 'search' (the search's record); a file has one or the other"
            )
        return self

    @field_validator("waypoints")
    @classmethod
    def _same_cluster_count(cls, value: list[Any]) -> list[Any]:
        counts = {len(w) for w in value}
        if len(counts) > 1:
            raise ValueError(f"waypoints disagree on the number of clusters: {sorted(counts)}")
        return value


@dataclass(frozen=True)
class PlanSearch:
    """What the planner's search returned, before any refinement: a plan file's ``search``.

    ``cost`` is the P44 cost of the search's plan and ``objective`` its cost of ``cost_kind``, the
    one the search optimised (equal for ``joint``); ``steps`` its number of steps. ``lower_bound``
    is the search's own proven bound on the optimum of its own problem (the A*: its lattice, moves
    and cost kind; ``stats["lower_bound"]``), so it bounds ``objective``, not a refined plan's cost;
    None when none is proven (OMPL planners) or known. ``gap`` = objective / lower_bound - 1.
    ``seed``: the OMPL planner's seed. ``stats``: the counters (``_core.PlanStats.FIELDS``).
    ``extra`` holds the record's unknown keys, written back unchanged. All None when unknown (a
    file of the older layout does not record a refined plan's search steps).
    """

    cost_kind: str = _core.CostKind.JOINT.value
    cost: float | None = None
    objective: float | None = None
    lower_bound: float | None = None
    gap: float | None = None
    steps: int | None = None
    seed: int | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Plan:
    """A plan: ``waypoints`` (K, m, 3, 2) in metres plus its metadata.

    Every number at this level describes these waypoints. ``cost`` is their P44 path cost (None when
    unknown); ``lower_bound`` a proven lower bound on the P44 cost of every certified plan
    (``mccd.plan_lower_bounds``) and ``gap`` = cost / lower_bound - 1, how far from optimal the plan
    can be at most (None when unknown). ``planner``, ``moves`` and ``status`` say which search found
    the plan (its planner, move set, and how it ended), and ``search`` what that search returned
    (`PlanSearch`; None when not recorded). ``refinement`` (when the plan was refined off the
    search's path, ``mccd.refinement``): ``input_planner``, ``input_cost``, ``iterations``,
    ``time_s``, ``seed``. ``extra`` holds the file's unknown top-level keys, written back unchanged.
    """

    waypoints: np.ndarray
    scenario: str = ""
    planner: str = "unknown"
    moves: int | None = None
    status: str = "solved"
    cost: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    lower_bound: float | None = None
    gap: float | None = None
    refinement: dict[str, Any] | None = None
    search: PlanSearch | None = None

    def __post_init__(self) -> None:
        waypoints = np.array(self.waypoints, dtype=float)
        if waypoints.ndim != 4 or waypoints.shape[0] < 1 or waypoints.shape[1] < 1 or waypoints.shape[2:] != (3, 2):
            raise PlanError(f"waypoints must have shape (K >= 1, m >= 1, 3, 2), got {waypoints.shape}")
        if not np.all(np.isfinite(waypoints)):
            raise PlanError("waypoints must be finite")
        waypoints.setflags(write=False)
        object.__setattr__(self, "waypoints", waypoints)

    @property
    def refined(self) -> bool:
        """Whether the waypoints were refined off the planner's path (``mccd.refinement``)."""
        return self.refinement is not None

    @property
    def num_steps(self) -> int:
        """K - 1."""
        return int(self.waypoints.shape[0]) - 1

    @property
    def num_clusters(self) -> int:
        """m."""
        return int(self.waypoints.shape[1])


def plan_cost(waypoints: np.ndarray, kind: str = _core.CostKind.JOINT) -> float:
    """Path cost of ``waypoints`` (K, m, 3, 2) (m): ``_core.path_cost``.

    ``joint`` (P44): sum over steps of the step's Euclidean length in the 6m-dimensional leader
    space. ``sum``: sum of every leader's own path length.
    """
    return _core.path_cost(np.asarray(waypoints, dtype=float), kind)


def optimality_gap(cost: float | None, bound: float | None) -> float | None:
    """cost / bound - 1: the plan is at most this fraction above the optimum (None without a cost or
    a positive finite bound, e.g. when start = goal)."""
    if cost is None or bound is None or not (bound > 0 and math.isfinite(bound) and math.isfinite(cost)):
        return None
    return cost / bound - 1.0


def plan_from_dict(data: Any, source: str = "<dict>") -> Plan:
    """Validates a parsed plan mapping. Throws PlanError naming ``source`` and the field path."""
    try:
        parsed = _PlanFile.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        lines = [
            f"{source}: {format_path(tuple(e['loc'])) or '<root>'}: {e['msg'].removeprefix('Value error, ')}"
            for e in errors
        ]
        raise PlanError("\n".join(lines), field=format_path(tuple(errors[0]["loc"])) or None) from None
    waypoints = np.array(parsed.waypoints, dtype=float)
    refinement = None if parsed.refinement is None else parsed.refinement.model_dump()
    if parsed.search is not None:
        s = parsed.search
        search: PlanSearch | None = PlanSearch(
            cost_kind=s.cost_kind,
            cost=s.cost,
            objective=s.objective,
            lower_bound=s.lower_bound,
            gap=s.gap,
            steps=s.steps,
            seed=s.seed,
            stats=_dump_stats(s.stats),
            extra=dict(s.model_extra or {}),
        )
    else:
        search = _old_layout_search(parsed, refinement, len(waypoints) - 1)
    return Plan(
        waypoints=waypoints,
        scenario=parsed.scenario,
        planner=parsed.planner,
        moves=parsed.moves,
        status=parsed.status,
        cost=parsed.cost,
        extra=dict(parsed.model_extra or {}),
        lower_bound=parsed.lower_bound,
        gap=parsed.gap,
        refinement=refinement,
        search=search,
    )


def _dump_stats(stats: Any) -> dict[str, Any]:
    return cast(BaseModel, stats).model_dump(exclude_unset=True)


def _old_layout_search(parsed: _PlanFile, refinement: dict[str, Any] | None, steps: int) -> PlanSearch | None:
    """The search record of a file written before ``search`` existed: its top-level ``stats``,
    ``objective``, ``cost_kind`` and ``seed`` were the search's (also in a refined plan, whose
    ``cost`` and ``lower_bound`` were the refined plan's); None when it has none of them."""
    if not any(key in parsed.model_fields_set for key in _OLD_SEARCH_KEYS):
        return None
    stats: dict[str, Any] = {} if parsed.stats is None else _dump_stats(parsed.stats)
    bound = stats.get("lower_bound")
    objective = parsed.objective
    return PlanSearch(
        cost_kind=parsed.cost_kind or _core.CostKind.JOINT.value,
        # A refined plan's waypoints are not the search's: its cost is the refinement's input.
        cost=parsed.cost if refinement is None else refinement["input_cost"],
        objective=objective,
        lower_bound=bound,
        gap=optimality_gap(objective, bound),
        steps=steps if refinement is None else None,
        seed=parsed.seed,
        stats=stats,
    )


def search_to_dict(search: PlanSearch) -> dict[str, Any]:
    """The JSON-ready mapping of a plan's ``search`` record (the documented key order, then the extra keys)."""
    # The counters in the C++ declaration order, then any extra keys: equal plans give equal bytes.
    known = [name for name, _kind, _doc in _core.PlanStats.FIELDS if name in search.stats]
    stats = {name: search.stats[name] for name in known + sorted(set(search.stats) - set(known))}
    out: dict[str, Any] = {
        "cost_kind": search.cost_kind,
        "cost": search.cost,
        "objective": search.objective,
        "lower_bound": search.lower_bound,
        "gap": search.gap,
        "steps": search.steps,
        "seed": search.seed,
        "stats": stats,
    }
    for key, value in search.extra.items():
        out.setdefault(key, value)
    return out


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The JSON-ready mapping of ``plan`` (the documented key order, then the extra keys)."""
    out: dict[str, Any] = {
        "format": PLAN_FORMAT,
        "scenario": plan.scenario,
        "planner": plan.planner,
        "moves": plan.moves,
        "status": plan.status,
        "cost": plan.cost,
        "lower_bound": plan.lower_bound,
        "gap": plan.gap,
        "refined": plan.refined,
        "refinement": plan.refinement,
        "search": None if plan.search is None else search_to_dict(plan.search),
        "waypoints": plan.waypoints.tolist(),
    }
    for key, value in plan.extra.items():
        out.setdefault(key, value)
    return out


def read_plan(path: str | Path) -> Plan:
    """Reads and validates the plan file at ``path``. Throws PlanError (a bad file: unreadable, not a
    regular file, too large; or bad content)."""
    source = str(path)
    try:
        text = read_input(path, limit=_MAX_PLAN_BYTES).decode("utf-8")
    except InputFileError as exc:
        raise PlanError(str(exc)) from None
    except UnicodeDecodeError as exc:
        raise PlanError(f"{source}: cannot read the file: {exc}") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ValueError) as exc:
        raise PlanError(f"{source}: invalid JSON: {exc}") from None
    except RecursionError:
        raise PlanError(f"{source}: invalid JSON: nested too deeply") from None
    return plan_from_dict(data, source)


def write_plan(path: str | Path, plan: Plan) -> None:
    """Writes ``plan`` as ``mccd-plan/1`` JSON, one waypoint per line, atomically; byte-identical for
    equal plans."""
    data = plan_to_dict(plan)
    lines = ["{"]
    items = list(data.items())
    for n, (key, value) in enumerate(items):
        comma = "," if n < len(items) - 1 else ""
        if key == "waypoints":
            rows = [json.dumps(w, allow_nan=False) for w in value]
            body = ",\n".join(f"    {row}" for row in rows)
            lines.append(f'  "waypoints": [\n{body}\n  ]{comma}')
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value, allow_nan=False, sort_keys=False)}{comma}")
    lines.append("}")
    write_text(path, "\n".join(lines) + "\n")


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")
