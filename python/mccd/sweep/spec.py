"""The sweep file (``mccd sweep SWEEP.toml``): a base scenario, the axes to vary, what to run.

A sweep file is TOML, validated as strictly as a scenario (`mccd.scenario_schema`), every error
at once, each naming the file and the field::

    name = "moves_and_budget"
    [base]
    scenario = "../paper_case1.toml"   # relative to the sweep file
    [axes]
    moves = [4, 8]
    time_limit = [5.0, 30.0]
    "scenario.cluster.delta" = [0.1, 0.2]   # every cluster's delta
    [run]
    stop_after = "plan"

Axis names (`axis_kind` decides which kind a name is):

* the run options of ``mccd plan`` (`RUN_OPTIONS`): ``planner``, ``moves``, ``cost``,
  ``time_limit``, ``suboptimality``;
* ``scenario.<path>``: a field of the base scenario file, dotted as in the file
  (``scenario.timing.step_duration``, ``scenario.planner.max_memory_mb``); a path through
  ``cluster`` sets the field of every cluster;
* ``generate.<field>``: a field of the generator's parameters, when the base is generated.

The points are the product of the axes' values, or the explicit ``points`` list (one table of
axis values per point); not both.
"""

from __future__ import annotations

import itertools
import json
import tomllib
import typing
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from mccd._core import ErrorCode
from mccd.scenario_schema import Issue, ScenarioError, ScenarioSpec, schema_issues

__all__ = [
    "RUN_OPTIONS",
    "AxisValue",
    "Stage",
    "SweepError",
    "SweepSpec",
    "axis_kind",
    "load_sweep",
    "parse_sweep",
]

#: The most points one sweep may have: a typo in a range must not queue a billion runs.
MAX_POINTS = 100_000

#: Axis names that are run options of ``mccd plan`` (the keyword of `mccd.planning.plan` each sets).
RUN_OPTIONS = {
    "planner": "planner",
    "moves": "moves",
    "cost": "cost",
    "time_limit": "time_limit",
    "suboptimality": "suboptimality",
}
SCENARIO_PREFIX = "scenario."
GENERATE_PREFIX = "generate."
#: Run options that a scenario field also sets: a sweep may vary one of each pair, not both.
SCENARIO_TWINS = {
    "moves": "scenario.planner.moves",
    "time_limit": "scenario.planner.time_limit_s",
    "suboptimality": "scenario.planner.suboptimality",
}
#: The smallest worker memory a sweep may ask for (MB): below it a worker cannot even import mccd.
MIN_WORKER_MEMORY_MB = 256.0
#: The share of a worker's memory a point's planner may use (its max_memory_mb is capped at it): the
#: planner then stops with its memory_limit status, and its best plan, before the nanny kills the worker.
PLANNER_MEMORY_SHARE = 0.6

#: One value of an axis: a number, a string, a flag, or a list of numbers (e.g. ``generate.size``).
AxisValue = bool | int | float | str | list[int | float]


class Stage(StrEnum):
    """Where a point's pipeline stops: after planning, or after simulating and auditing the flight."""

    PLAN = "plan"
    AUDIT = "audit"


class SweepError(ScenarioError):
    """A sweep file is invalid: ``issues`` lists every problem, each with its field path."""


class _Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)


class IntRange(_Strict):
    """``{start = 0, stop = 10, step = 1}``: the integers start, start + step, ... below stop."""

    start: int = Field(default=0, description="First value.")
    stop: int = Field(description="Values stay below it.")
    step: Annotated[int, Field(gt=0)] = Field(default=1, description="Increment (> 0).")

    def values(self) -> list[int]:
        return list(range(self.start, self.stop, self.step))

    def __len__(self) -> int:  # without building the list: a typo'd stop must not allocate billions
        return len(range(self.start, self.stop, self.step))

    @model_validator(mode="after")
    def _not_empty(self) -> IntRange:
        if len(self) == 0:
            raise ValueError(f"the range from {self.start} to below {self.stop} by {self.step} holds no value")
        return self


AxisValues = Annotated[list[AxisValue], Field(min_length=1)] | IntRange


class BaseSpec(_Strict):
    """``[base]``: the scenario every point starts from: a file, or generator parameters."""

    scenario: str | None = Field(default=None, description="Scenario file, relative to the sweep file.")
    generate: dict[str, AxisValue] | None = Field(
        default=None, description="Parameters of the scenario generator (mccd new)."
    )

    @model_validator(mode="after")
    def _one_base(self) -> BaseSpec:
        if (self.scenario is None) == (self.generate is None):
            raise ValueError("give exactly one of base.scenario (a file) and base.generate (generator parameters)")
        return self


class RunSpec(_Strict):
    """``[run]``: what each point runs and its limits."""

    stop_after: Annotated[Stage, Field(strict=False)] = Field(
        default=Stage.AUDIT, description="'plan': plan only; 'audit': plan, simulate and audit the flight."
    )
    time_limit_s: Annotated[float, Field(gt=0)] | None = Field(
        default=None,
        description="Planner time limit of every point (s) unless a time_limit or scenario.planner.time_limit_s "
        "axis sets it; unset: the scenario's.",
    )
    max_memory_mb: Annotated[float, Field(ge=MIN_WORKER_MEMORY_MB)] = Field(
        default=4096.0,
        description="Memory of each local worker process (MiB): its nanny kills a worker that grows past it, and "
        f"the point is recorded as 'crashed'. Each point's planner gets at most {PLANNER_MEMORY_SHARE:g} of it, so "
        "that it ends with its own memory_limit status first.",
    )
    point_timeout_s: Annotated[float, Field(gt=0)] = Field(
        default=3600.0,
        description="Wall-time limit of one point, every stage included (s): a worker still on a point after it "
        "is ended, and the point is recorded as 'crashed'.",
    )


class SweepSpec(_Strict):
    """A whole sweep file."""

    name: Annotated[str, Field(min_length=1)] = Field(description="Name of the study.")
    description: str = Field(default="", description="Free text.")
    base: BaseSpec = Field(description="The scenario every point starts from.")
    axes: dict[str, AxisValues] = Field(default={}, description="Axis name -> values; the points are their product.")
    points: list[dict[str, AxisValue]] | None = Field(
        default=None, description="An explicit list of points (axis name -> value) instead of the product."
    )
    run: RunSpec = Field(default=RunSpec(), description="What each point runs.")

    @model_validator(mode="after")
    def _axes(self) -> SweepSpec:
        if self.points is not None and self.axes:
            raise ValueError("give either axes (their product is the set of points) or points, not both")
        if self.point_count() > MAX_POINTS:
            raise ValueError(f"the sweep has {self.point_count()} points, more than the {MAX_POINTS} allowed")
        names = set(self.axis_names())
        for option, field in SCENARIO_TWINS.items():
            if option in names and field in names:
                raise ValueError(f"axes '{option}' and '{field}' set the same thing: keep one")
        points = self.point_values()  # once: a product of 100,000 points is not built per check
        for name in names:
            kinds = {_value_kind(p[name]) for p in points if name in p}
            if len(kinds) > 1:
                raise ValueError(f"axis '{name}' mixes value types ({', '.join(sorted(kinds))}): give it one type")
        seen: dict[str, int] = {}
        for i, values in enumerate(points):
            key = json.dumps(values, sort_keys=True)
            if key in seen:
                raise ValueError(
                    f"points {seen[key]} and {i} are the same ({key}); for repetitions, add a seed axis "
                    "(scenario.seed, generate.seed)"
                )
            seen[key] = i
        return self

    def point_count(self) -> int:
        if self.points is not None:
            return len(self.points)
        count = 1
        for values in self.axes.values():
            count *= len(values)
        return count

    def axis_names(self) -> list[str]:
        """The axes in file order (with explicit points: in order of first use)."""
        if self.points is None:
            return list(self.axes)
        return list(dict.fromkeys(k for p in self.points for k in p))

    def point_values(self) -> list[dict[str, AxisValue]]:
        """Every point's axis values, in sweep order (the last axis varies fastest)."""
        if self.points is not None:
            return [dict(p) for p in self.points]
        names = list(self.axes)
        lists = [v.values() if isinstance(v, IntRange) else list(v) for v in self.axes.values()]
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*lists)]


def _value_kind(value: AxisValue) -> str:
    """'number' (ints and floats alike), 'flag', 'text' or 'list'."""
    if isinstance(value, bool):
        return "flag"
    if isinstance(value, int | float):
        return "number"
    return "text" if isinstance(value, str) else "list"


def axis_kind(name: str) -> str:
    """'run', 'scenario' or 'generate': which part of a point an axis sets."""
    if name.startswith(SCENARIO_PREFIX):
        return "scenario"
    if name.startswith(GENERATE_PREFIX):
        return "generate"
    return "run"


def _axis_problem(name: str, generated: bool) -> str | None:
    kind = axis_kind(name)
    if kind == "run":
        if name not in RUN_OPTIONS:
            return (
                f"axis '{name}' is not a run option ({', '.join(RUN_OPTIONS)}), nor 'scenario.<field>' "
                "nor 'generate.<field>'"
            )
        return None
    if kind == "generate":
        if not generated:
            return f"axis '{name}' sets a generator parameter, but the base is a scenario file"
        from mccd.generator import GeneratorParams

        field = name[len(GENERATE_PREFIX) :]
        if field not in GeneratorParams.model_fields:
            known = ", ".join(GeneratorParams.model_fields)
            return f"axis '{name}': the generator has no parameter '{field}' ({known})"
        return None
    return _scenario_path_problem(name)


def _scenario_path_problem(name: str) -> str | None:
    """None when ``scenario.a.b`` names a field of the scenario format (through lists of tables)."""
    model: type[BaseModel] | None = ScenarioSpec
    for part in name[len(SCENARIO_PREFIX) :].split("."):
        fields = model.model_fields if model is not None else {}
        if part not in fields:
            return f"axis '{name}': '{part}' is not a field of the scenario format there (docs/scenario-format.md)"
        model = _table_model(fields[part].annotation)
    if model is not None:
        return f"axis '{name}' names a whole table; name one of its fields"
    return None


def _table_model(annotation: Any) -> type[BaseModel] | None:
    """The table model a field holds (a list of tables, or an optional table, counts as its table), else None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        if (inner := _table_model(arg)) is not None:
            return inner
    return None


def _error(source: str, issues: list[Issue]) -> SweepError:
    return SweepError(source, issues)


def _axis_issues(data: dict[str, Any]) -> list[Issue]:
    """One issue per unknown axis name, found in the raw file (so they come with the schema's errors)."""
    base = data.get("base")
    generated = isinstance(base, dict) and "generate" in base
    names: list[tuple[str, str]] = []
    axes, points = data.get("axes"), data.get("points")
    if isinstance(axes, dict):
        names += [(f"axes.{name}", name) for name in axes]
    if isinstance(points, list):
        seen: set[str] = set()
        for i, point in enumerate(points):
            if isinstance(point, dict):
                names += [(f"points[{i}].{name}", name) for name in point if name not in seen]
                seen |= set(point)
    return [
        Issue(path, ErrorCode.INVALID_ARGUMENT, problem)
        for path, name in names
        if (problem := _axis_problem(str(name), generated)) is not None
    ]


def parse_sweep(text: str, source: str = "<string>") -> SweepSpec:
    """Validates a sweep file's TOML text; raises SweepError (an InvalidInputError) listing every problem."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _error(source, [Issue("", ErrorCode.TOML, f"not valid TOML: {exc}")]) from None
    except RecursionError:  # a nesting bomb
        raise _error(source, [Issue("", ErrorCode.TOML, "the file is nested too deeply to read")]) from None
    return _validate(data, source)


def load_sweep(path: str | Path) -> SweepSpec:
    """Reads the sweep file at ``path`` as the scenario loader reads a scenario file (`read_scenario_data`:
    size limit, UTF-8, TOML) and validates it; raises SweepError listing every problem."""
    from mccd.scenario import read_scenario_data

    try:
        data = read_scenario_data(path)
    except ScenarioError as exc:
        raise _error(exc.source, exc.issues) from None
    return _validate(data, str(path))


def _validate(data: dict[str, Any], source: str) -> SweepSpec:
    issues = _axis_issues(data)
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise _error(source, schema_issues(list(exc.errors())) + issues) from None
    if issues:
        raise _error(source, issues)
    return spec
