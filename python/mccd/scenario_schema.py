"""The scenario file format: strict pydantic v2 models of the TOML tables, and its errors.

Strict means: unknown keys, strings or booleans where numbers belong, floats where integers
belong, NaN and infinities are all rejected, each with its field path
(``cluster[1].leaders.goal[2]``, 0-based array positions). `mccd.scenario` adds the semantic
checks and the loaded `Scenario`; ``scenarios/README.md`` documents every key.
"""

from __future__ import annotations

import difflib
import typing
from dataclasses import dataclass
from enum import StrEnum
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationInfo, field_validator, model_validator
from pydantic_core import ErrorDetails

from mccd import _core
from mccd._core import ErrorCode

__all__ = [
    "MAX_COORDINATE",
    "MAX_FOLLOWERS",
    "PAPER_GAINS",
    "TIMING_KEYS_ADDED",
    "AirspaceSpec",
    "ClusterSpec",
    "ControllerSpec",
    "FollowersSpec",
    "GridSpec",
    "Issue",
    "LeadersSpec",
    "NfzSpec",
    "PlannerSpec",
    "ScenarioError",
    "ScenarioSpec",
    "TimingMode",
    "TimingSpec",
    "format_path",
    "schema_issues",
]

#: Most followers one cluster may have (A is a dense (K, K) matrix in the core).
MAX_FOLLOWERS = 1000
# Defaults of the format that the C++ core defines: the paper's gains, step duration, altitude.
_GAINS = _core.ControllerGains()
#: The paper's outer-loop gains g1..g4 (docs/simulation.md#outer-loop), the C++ ControllerGains defaults.
PAPER_GAINS = (_GAINS.g1, _GAINS.g2, _GAINS.g3, _GAINS.g4)


# --------------------------------------------------------------------------------------------
# Errors


@dataclass(frozen=True)
class Issue:
    """One problem found in a scenario: field path, code (`mccd.ErrorCode`) and message."""

    path: str
    code: ErrorCode
    message: str

    def format(self, source: str) -> str:
        """``source: path: message`` (the path is omitted when empty)."""
        return f"{source}: {self.path}: {self.message}" if self.path else f"{source}: {self.message}"


class ScenarioError(_core.InvalidInputError):
    """A scenario file is invalid. ``issues`` lists every problem found; ``source`` names the file.

    ``code`` and ``field`` are those of the first issue (``field``: its path in the file).
    """

    def __init__(self, source: str, issues: list[Issue]):
        self.source = source
        self.issues = list(issues)
        lines = [issue.format(source) for issue in self.issues]
        if len(lines) > 1:
            lines.insert(0, f"{source}: {len(lines)} errors")
        first = self.issues[0] if self.issues else Issue("", ErrorCode.INVALID_ARGUMENT, "")
        super().__init__("\n".join(lines), first.code, field=first.path or None)

    def __reduce__(self) -> tuple[type[ScenarioError], tuple[str, list[Issue]]]:
        """Pickles by source and issues (e.g. to a worker process and back)."""
        return (type(self), (self.source, self.issues))


# --------------------------------------------------------------------------------------------
# Schema (phase 1)

#: Largest |coordinate| or length (m) a file may hold; keeps every square and product finite.
MAX_COORDINATE = 1e9

Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
Length = Annotated[float, Field(gt=0, le=MAX_COORDINATE)]
Point = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
TrianglePoints = Annotated[list[Point], Field(min_length=3, max_length=3)]
# UAV numbers are range-checked by the core (with the follower named); here only kept in int32.
UavNumber = Annotated[int, Field(ge=-(2**31) + 2, le=2**31 - 1)]
Triple = Annotated[list[UavNumber], Field(min_length=3, max_length=3)]
PositiveFloat = Annotated[float, Field(gt=0)]
PositiveInt = Annotated[int, Field(gt=0)]


def _number_or_list(value: Any) -> str:
    return "<list>" if isinstance(value, list) else "<number>"


# Tags start with "<" so that format_path can drop them from error locations.
StepDuration = Annotated[
    Annotated[PositiveFloat, Tag("<number>")] | Annotated[list[PositiveFloat], Field(min_length=1), Tag("<list>")],
    Discriminator(_number_or_list),
]


class _Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)


class _WithAddedKeys(_Strict):
    """A table that gained keys after scenario files existed: ``mccd.scenario_hash`` leaves them
    out while at their defaults, so an older file keeps its hash (and its simulations theirs)."""

    ADDED_KEYS: typing.ClassVar[tuple[str, ...]] = ()

    def added_keys_at_default(self) -> set[str]:
        """The keys of ``ADDED_KEYS`` whose value is the default."""
        fields = type(self).model_fields
        return {key for key in self.ADDED_KEYS if getattr(self, key) == fields[key].get_default()}


class AirspaceSpec(_Strict):
    """``[airspace]``: the rectangle ``[xmin, xmax] x [ymin, ymax]`` (m) at altitude ``z`` (m)."""

    xmin: Coordinate = Field(description="West edge of the airspace rectangle (m).")
    xmax: Coordinate = Field(description="East edge of the airspace rectangle (m); must be greater than xmin.")
    ymin: Coordinate = Field(description="South edge of the airspace rectangle (m).")
    ymax: Coordinate = Field(description="North edge of the airspace rectangle (m); must be greater than ymin.")
    z: Length = Field(
        _core.SimSetup.DEFAULT_ALTITUDE, description="Flight altitude of every UAV (m), the paper's z_HT."
    )

    @model_validator(mode="after")
    def _ordered(self) -> AirspaceSpec:
        if not self.xmin < self.xmax:
            raise ValueError(f"xmin = {self.xmin:g} must be < xmax = {self.xmax:g}")
        if not self.ymin < self.ymax:
            raise ValueError(f"ymin = {self.ymin:g} must be < ymax = {self.ymax:g}")
        return self


class GridSpec(_Strict):
    """``[grid]``: nodes ``(x0 + i dx, y0 + j dy)`` for integers ``i, j`` (m)."""

    x0: Coordinate = Field(
        0.0, description="x of one grid node, the grid's origin (m); it may lie outside the airspace."
    )
    y0: Coordinate = Field(
        0.0, description="y of one grid node, the grid's origin (m); it may lie outside the airspace."
    )
    dx: Length = Field(description="Grid spacing along x (m).")
    dy: Length = Field(description="Grid spacing along y (m).")


class NfzSpec(_Strict):
    """``[[nfz]]``: a convex no-fly zone, vertices (m) in either orientation."""

    name: Annotated[str, Field(min_length=1)] = Field(description="Unique name of the no-fly zone, used in messages.")
    vertices: list[Point] = Field(
        description="Vertices [x, y] (m) of a convex polygon, at least 3, clockwise or counter-clockwise; "
        "they need not be grid nodes."
    )


class LeadersSpec(_Strict):
    """``leaders``: the leading triangle at the start and at the goal, (3, 2) each (m)."""

    start: TrianglePoints = Field(
        description="Leaders 1, 2 and 3 at the start (m): the initial leading triangle, on grid nodes inside the "
        "airspace."
    )
    goal: TrianglePoints = Field(
        description="Leaders 1, 2 and 3 at the goal (m), on grid nodes inside the airspace; the triangle must not be "
        "a mirror image of the start one, nor squeezed below lambda_min."
    )


class FollowersSpec(_Strict):
    """``followers``: initial positions (K, 2) (m) and in-neighbours (K, 3), 1-based UAV numbers."""

    positions: Annotated[list[Point], Field(max_length=MAX_FOLLOWERS)] = Field(
        default=[],
        description="Initial position [x, y] (m) of each follower: UAVs 4, 5, ... in this order, each strictly "
        "inside the initial leading triangle.",
    )
    in_neighbours: Annotated[list[Triple], Field(max_length=MAX_FOLLOWERS)] = Field(
        default=[],
        description="The three in-neighbours of each follower, one row per follower in the order of positions, as "
        "1-based UAV numbers of the same cluster (1-3 are the leaders); their initial triangle must contain the "
        "follower strictly inside, and every follower must be reached from a leader through these links.",
    )

    @model_validator(mode="after")
    def _same_length(self) -> FollowersSpec:
        if len(self.positions) != len(self.in_neighbours):
            raise ValueError(
                f"{len(self.positions)} positions but {len(self.in_neighbours)} in_neighbours rows; "
                "each follower needs exactly one row of three in-neighbours"
            )
        return self


class ClusterSpec(_Strict):
    """``[[cluster]]``: one cluster; give ``lambda_min``, ``delta`` or both
    (``docs/deformation.md#theorem-1-margins``)."""

    name: Annotated[str, Field(min_length=1)] = Field(
        description="Unique name of the cluster, used in messages and in the files written."
    )
    eps: Length = Field(description="Radius of each UAV's body (m).")
    lambda_min: Annotated[float, Field(gt=0, le=1)] | None = Field(
        default=None,
        description="Lower bound on lambda1, the cluster's smallest stretch, at every instant of every step "
        "(Theorem 1); unset: derived from delta. Give lambda_min, delta or both.",
    )
    delta: Length | None = Field(
        default=None,
        description="Largest deviation (m) a UAV may have from its desired position (Theorem 1); unset: derived "
        "from lambda_min. Give lambda_min, delta or both.",
    )
    leaders: LeadersSpec = Field(description="The leading triangle at the start and at the goal.")
    followers: FollowersSpec = Field(
        FollowersSpec(), description="The followers and their in-neighbours; a cluster may have none."
    )

    @model_validator(mode="after")
    def _margin_given(self) -> ClusterSpec:
        if self.lambda_min is None and self.delta is None:
            raise ValueError("give lambda_min, delta or both (docs/deformation.md#theorem-1-margins)")
        return self


class TimingMode(StrEnum):
    """How the step durations of a plan are chosen (``[timing] mode``, ``--timing``); see `mccd.timing`."""

    FIXED = "fixed"
    SPEED = "speed"
    AUTO = "auto"


#: The ``[timing]`` keys that came after ``step_duration``: while at their defaults they are left out
#: of `mccd.scenario_hash`, so that a scenario keeps the hash it had before they existed.
TIMING_KEYS_ADDED = (
    "mode",
    "cruise_speed",
    "safety_factor",
    "min_step_duration",
    "max_step_duration",
    "max_flight_time",
    "max_simulations",
)


class TimingSpec(_WithAddedKeys):
    """``[timing]``: how long each step of the plan lasts (docs/simulation.md#timing-of-a-step): fixed
    durations, from a cruise speed, or the shortest whose simulated deviation stays within a fraction
    of delta (`mccd.timing`)."""

    ADDED_KEYS: typing.ClassVar[tuple[str, ...]] = TIMING_KEYS_ADDED

    mode: Annotated[TimingMode, Field(strict=False)] = Field(
        default=TimingMode.FIXED,
        description="How the step durations are chosen: `fixed` (the `step_duration` values), `speed` (each "
        "step lasts in proportion to its leaders' travel, from `cruise_speed`) or `auto` (the shortest durations "
        "for which the simulated deviation of every cluster stays within `safety_factor * delta`).",
    )
    step_duration: StepDuration = Field(
        default=_core.SimSetup.DEFAULT_STEP_DURATION,
        description="Fixed mode: duration T_k of each step (s), one number for every step or a list with one "
        "entry per step of the plan.",
    )
    cruise_speed: PositiveFloat | None = Field(
        default=None,
        validate_default=True,
        description="Speed mode, required there: the peak desired speed (m/s) of the fastest UAV of each step; a "
        "step whose longest leader displacement is `L` m lasts `1.875 L / cruise_speed` s (the quintic's peak "
        "speed is 1.875 times its average), at least `min_step_duration`.",
    )
    safety_factor: Annotated[float, Field(gt=0, le=1)] = Field(
        default=0.5,
        description="Auto mode: the largest deviation allowed, as a fraction of each cluster's `delta`.",
    )
    min_step_duration: PositiveFloat = Field(
        default=1.0,
        description="Speed and auto modes: the shortest step (s); a step in which no leader moves lasts exactly this.",
    )
    max_step_duration: PositiveFloat = Field(
        default=120.0,
        validate_default=True,
        description="Auto mode: the longest step (s) the search may choose; at least `min_step_duration`.",
    )
    max_flight_time: PositiveFloat | None = Field(
        default=None,
        description="Auto mode: the longest total flight (s) accepted; unset: no limit beyond `max_step_duration` "
        "per step.",
    )
    max_simulations: PositiveInt = Field(
        default=200,
        description="Auto mode: the search's budget of simulations (the confirming simulation at the requested dt "
        "not counted); when it runs out, the shortest timing found so far is kept.",
    )

    @field_validator("cruise_speed")
    @classmethod
    def _cruise_speed(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is None and info.data.get("mode") == TimingMode.SPEED:
            raise ValueError("speed mode needs a cruise_speed (m/s)")
        return value

    @field_validator("max_step_duration")
    @classmethod
    def _max_step(cls, value: float, info: ValidationInfo) -> float:
        low = info.data.get("min_step_duration")
        if low is not None and not value >= low:
            raise ValueError(f"max_step_duration = {value:g} s must be >= min_step_duration = {low:g} s")
        return value


class ControllerSpec(_Strict):
    """``[controller]``: outer-loop gains g1..g4 (P56-P57) and yaw gains (P51)."""

    g1: PositiveFloat = Field(
        default=_GAINS.g1, description="Outer-loop gain on the jerk error (1/s); default: the paper's."
    )
    g2: PositiveFloat = Field(
        default=_GAINS.g2, description="Outer-loop gain on the acceleration error (1/s^2); default: the paper's."
    )
    g3: PositiveFloat = Field(
        default=_GAINS.g3, description="Outer-loop gain on the velocity error (1/s^3); default: the paper's."
    )
    g4: PositiveFloat = Field(
        default=_GAINS.g4, description="Outer-loop gain on the position error (1/s^4); default: the paper's."
    )
    k_psi: PositiveFloat = Field(
        default=_GAINS.k_psi,
        description="Yaw-loop gain on the yaw error (1/s^2); the paper gives none, the default makes the yaw loop "
        "critically damped.",
    )
    k_psi_dot: PositiveFloat = Field(default=_GAINS.k_psi_dot, description="Yaw-loop gain on the yaw-rate error (1/s).")

    @property
    def gains(self) -> tuple[float, float, float, float]:
        """(g1, g2, g3, g4)."""
        return (self.g1, self.g2, self.g3, self.g4)


class PlannerSpec(_WithAddedKeys):
    """``[planner]``: grid moves (8 or 4) and resource limits; ``max_expansions`` unset = no limit.

    The moves default is the C++ planner's; the limits are the file format's own: a scenario run
    without them is bounded (the C++ PlannerSettings have none by default).
    """

    ADDED_KEYS: typing.ClassVar[tuple[str, ...]] = ("suboptimality", "anytime")

    moves: int = Field(
        default=_core.PlannerSettings().moves,
        description="Grid moves of each leader per step: 8 (to any neighbour node) or 4 (along one axis); "
        "--moves overrides it.",
        json_schema_extra={"enum": list(_core.MOVE_COUNTS)},
    )
    time_limit_s: PositiveFloat = Field(
        default=600.0,
        description="Wall-clock limit of the planner (s); --time-limit overrides it. The OMPL planners use it only "
        "when the file sets it.",
    )
    max_expansions: PositiveInt | None = Field(
        default=None, description="Limit on the A* node expansions; unset: no limit. --max-expansions overrides it."
    )
    max_memory_mb: PositiveFloat = Field(
        default=4096.0, description="Limit on the planner's memory (MB); --max-memory-mb overrides it."
    )
    suboptimality: Annotated[float, Field(ge=1, allow_inf_nan=False)] = Field(
        default=_core.PlannerSettings().suboptimality,
        description="The A* returns a plan within this factor of the optimum (1: optimal; weighted A*); "
        "--suboptimality overrides it.",
    )
    anytime: bool = Field(
        default=_core.PlannerSettings().anytime,
        description="With suboptimality > 1: after the first plan, the A* searches again with the factor halved "
        "towards 1, each search pruned by the best plan, until the optimum is proven or the time limit ends it; "
        "--[no-]anytime overrides it.",
    )

    @field_validator("moves")
    @classmethod
    def _moves(cls, value: int) -> int:
        if value not in _core.MOVE_COUNTS:
            raise ValueError(f"moves must be {' or '.join(map(str, _core.MOVE_COUNTS))}, got {value}")
        return value


class ScenarioSpec(_Strict):
    """The whole scenario file, as written."""

    name: Annotated[str, Field(min_length=1)] = Field(
        description="Scenario name, written into the plans, simulations and run summaries made from it."
    )
    description: str = Field(default="", description="Free text about the scenario.")
    seed: Annotated[int, Field(ge=0)] = Field(
        0, description="The one seed of every random choice made from this file (mccd generate-followers)."
    )
    airspace: AirspaceSpec = Field(description="Where the UAVs may fly.")
    grid: GridSpec = Field(description="The planning grid; leaders start, stop and end on its nodes.")
    nfz: list[NfzSpec] = Field(default=[], description="No-fly zones: zero or more convex polygons.")
    cluster: Annotated[list[ClusterSpec], Field(min_length=1)] = Field(description="The clusters: one or more.")
    timing: TimingSpec = Field(default=TimingSpec(), description="How long each step of a plan lasts.")
    controller: ControllerSpec = Field(default=ControllerSpec(), description="The gains of every UAV's controller.")
    planner: PlannerSpec = Field(default=PlannerSpec(), description="The planner's moves and limits.")


def format_path(loc: tuple[Any, ...]) -> str:
    """pydantic location -> ``cluster[1].leaders.goal[2]`` (union tags dropped)."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif isinstance(part, str) and part.startswith("<"):
            continue
        else:
            out += f".{part}" if out else str(part)
    return out


def _model_at(loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The schema model that holds the field at ``loc`` (for "did you mean" hints)."""
    model: type[BaseModel] | None = ScenarioSpec
    for part in loc:
        if isinstance(part, int) or (isinstance(part, str) and part.startswith("<")):
            continue
        if model is None or part not in model.model_fields:
            return None
        model = _find_model(model.model_fields[part].annotation)
    return model


def _find_model(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _find_model(arg)
        if found is not None:
            return found
    return None


def _schema_issue(error: ErrorDetails) -> Issue:
    loc = tuple(error["loc"])
    path = format_path(loc)
    kind = error["type"]
    if kind == "extra_forbidden":
        model = _model_at(loc[:-1])
        known = sorted(model.model_fields) if model is not None else []
        hint = difflib.get_close_matches(str(loc[-1]), known, n=1)
        message = "unknown key" + (f"; did you mean '{hint[0]}'?" if hint else "")
        if known:
            message += f" (known keys: {', '.join(known)})"
        return Issue(path, ErrorCode.SCHEMA, message)
    message = error["msg"]
    if message.startswith("Value error, "):
        message = message[len("Value error, ") :]
    if kind not in ("missing", "value_error") and "input" in error:
        shown = repr(error["input"])
        message += f", got {shown if len(shown) <= 60 else shown[:57] + '...'}"
    return Issue(path, ErrorCode.SCHEMA, message)


def schema_issues(errors: list[ErrorDetails]) -> list[Issue]:
    """pydantic ``ValidationError.errors()`` -> one `Issue` per error, with field path and hint."""
    return [_schema_issue(e) for e in errors]
