"""Plan files, JSON format ``mccd-plan/1`` (``docs/command-line.md#plan-file``), and the path cost
of a plan's waypoints.

``waypoints[k][j][l]`` is leader ``l`` of cluster ``j`` at waypoint ``k`` (x, y in metres);
``waypoints[0]`` is the start and the last one the goal. Unknown keys are allowed and kept.
"""

from __future__ import annotations

import json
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
    "PlanStats",
    "plan_cost",
    "plan_from_dict",
    "plan_to_dict",
    "read_plan",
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


#: ``stats``: the planner's counters (``_core.PlanStats.FIELDS``, each optional); extra keys allowed.
_STAT_FIELDS: dict[str, Any] = {name: _stat_field(kind) for name, kind, _doc in _core.PlanStats.FIELDS}
PlanStats = create_model(
    "PlanStats", __config__=ConfigDict(strict=True, extra="allow", allow_inf_nan=False), **_STAT_FIELDS
)


class _Refinement(BaseModel):
    """``refinement``: how a refined plan was found (``mccd.refinement``)."""

    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False)
    input_planner: str
    input_cost: Annotated[float, Field(ge=0)]
    iterations: Annotated[int, Field(ge=0)]
    time_s: Annotated[float, Field(ge=0)] = 0.0


class _PlanFile(BaseModel):
    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False)
    format: Literal["mccd-plan/1"]
    scenario: str = ""
    planner: str = "unknown"
    moves: int | None = None
    status: str = "solved"
    cost: Annotated[float, Field(ge=0)] | None = None
    lower_bound: Annotated[float, Field(ge=0)] | None = None
    gap: Annotated[float, Field(ge=0)] | None = None
    refined: bool = False
    refinement: _Refinement | None = None
    waypoints: Annotated[list[Configuration], Field(min_length=1)]
    stats: PlanStats = PlanStats()  # type: ignore[valid-type]  # a model built from the C++ field list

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

    @field_validator("waypoints")
    @classmethod
    def _same_cluster_count(cls, value: list[Any]) -> list[Any]:
        counts = {len(w) for w in value}
        if len(counts) > 1:
            raise ValueError(f"waypoints disagree on the number of clusters: {sorted(counts)}")
        return value


@dataclass(frozen=True, eq=False)
class Plan:
    """A plan: ``waypoints`` (K, m, 3, 2) in metres plus its metadata.

    ``cost`` is the P44 path cost the planner reported (None when unknown); ``lower_bound`` a proven
    lower bound on the P44 cost of every certified plan (``mccd.plan_lower_bounds``) and ``gap`` =
    cost / lower_bound - 1, how far from optimal the plan can be at most (None when unknown).
    ``refinement`` (when the plan was refined, ``mccd.refinement``): ``input_planner``,
    ``input_cost``, ``iterations``, ``time_s``. ``extra`` holds the file's unknown top-level keys,
    written back unchanged.
    """

    waypoints: np.ndarray
    scenario: str = ""
    planner: str = "unknown"
    moves: int | None = None
    status: str = "solved"
    cost: float | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    lower_bound: float | None = None
    gap: float | None = None
    refinement: dict[str, Any] | None = None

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
    return Plan(
        waypoints=np.array(parsed.waypoints, dtype=float),
        scenario=parsed.scenario,
        planner=parsed.planner,
        moves=parsed.moves,
        status=parsed.status,
        cost=parsed.cost,
        stats=cast(BaseModel, parsed.stats).model_dump(exclude_unset=True),
        extra=dict(parsed.model_extra or {}),
        lower_bound=parsed.lower_bound,
        gap=parsed.gap,
        refinement=None if parsed.refinement is None else parsed.refinement.model_dump(),
    )


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The JSON-ready mapping of ``plan`` (the documented key order, then the extra keys)."""
    # The counters in the C++ declaration order, then any extra keys: equal plans give equal bytes.
    known = [name for name, _kind, _doc in _core.PlanStats.FIELDS if name in plan.stats]
    stats = {name: plan.stats[name] for name in known + sorted(set(plan.stats) - set(known))}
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
        "waypoints": plan.waypoints.tolist(),
        "stats": stats,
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
