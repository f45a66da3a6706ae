"""A sweep's points: their axis values, stable ids, and the scenario each one runs.

A point's id is a digest of everything its result depends on: the base scenario's content (the
file's bytes, or the generator's parameters), the ``[run]`` settings and the point's axis values.
Rerunning a sweep skips the ids already stored, so an edited base file or run setting reruns every
point instead of mixing old results with new ones.
"""

from __future__ import annotations

import copy
import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mccd._core import ErrorCode, InvalidInputError
from mccd.scenario import Scenario, scenario_from_dict
from mccd.scenario_schema import Issue
from mccd.sweep.spec import GENERATE_PREFIX, SCENARIO_PREFIX, AxisValue, SweepError, SweepSpec, axis_kind

__all__ = ["SweepBase", "SweepPoint", "build_points", "check_points", "point_scenario"]


@dataclass(frozen=True)
class SweepBase:
    """The base every point starts from: a scenario file's parsed TOML, or generator parameters."""

    source: str  # how messages name it
    scenario_data: dict[str, Any] | None = None
    generate: dict[str, AxisValue] | None = None
    digest: str = ""

    @staticmethod
    def of(spec: SweepSpec, sweep_file: Path) -> SweepBase:
        """The sweep's base: raises SweepError (field ``base.scenario``) when the base file cannot
        be read or is not a valid scenario (generator parameters are checked per point:
        `check_points`)."""
        if spec.base.scenario is not None:
            path = (sweep_file.parent / spec.base.scenario).resolve()
            try:
                raw = path.read_bytes()
                data = tomllib.loads(raw.decode("utf-8"))
                scenario_from_dict(data, str(path), allow_unstable=True)
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError, InvalidInputError) as exc:
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc) or type(exc).__name__
                raise SweepError(
                    str(sweep_file), [Issue("base.scenario", ErrorCode.INVALID_ARGUMENT, f"{path}: {reason}")]
                ) from None
            return SweepBase(source=str(path), scenario_data=data, digest=hashlib.sha256(raw).hexdigest())
        params = dict(spec.base.generate or {})
        return SweepBase(source="generated scenario", generate=params, digest=_digest({"generate": params}))


@dataclass(frozen=True)
class SweepPoint:
    """One point: its position in the sweep, its id and its axis values."""

    index: int
    point_id: str
    values: dict[str, AxisValue] = field(default_factory=dict)

    def run_options(self) -> dict[str, AxisValue]:
        """The values of the run-option axes (`mccd.sweep.spec.RUN_OPTIONS`)."""
        return {k: v for k, v in self.values.items() if axis_kind(k) == "run"}


def _digest(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


#: The most per-point problems `check_points` lists.
MAX_LISTED = 20


def check_points(base: SweepBase, points: list[SweepPoint], sweep_file: Path) -> None:
    """Raises SweepError listing the points whose values the schema refuses, before anything runs:
    each point's generator parameters (a cheap pydantic check), and each scenario-axis value once
    on the base. What only building the scenario can tell (a placement the generator cannot make, a
    start that is not certified) is the point's own ``bad_input`` row."""
    from mccd.scenario import validate_spec

    issues: list[Issue] = []
    if base.generate is not None:
        from mccd.generator import params_from

        for point in points:
            try:
                params_from(**_generator_params(base, point))
            except InvalidInputError as exc:
                issues.append(Issue(f"points[{point.index}]", exc.code, f"{_describe(point)}: {exc}"))
    checked: set[tuple[str, str]] = set()
    for point in points:
        for name, value in point.values.items():
            if axis_kind(name) != "scenario" or (name, repr(value)) in checked:
                continue
            checked.add((name, repr(value)))
            data = _base_data(base)
            if data is None:
                continue  # a generated base: its scenario exists only once the point runs
            _set_path(data, name[len(SCENARIO_PREFIX) :].split("."), value)
            try:
                validate_spec(data, name)
            except InvalidInputError as exc:
                issues.append(Issue(f"axes.{name}", exc.code, f"value {value!r}: {exc}"))
    if issues:
        listed = issues[:MAX_LISTED]
        if len(issues) > MAX_LISTED:
            listed.append(Issue("", ErrorCode.INVALID_ARGUMENT, f"and {len(issues) - MAX_LISTED} more"))
        raise SweepError(str(sweep_file), listed)


def _generator_params(base: SweepBase, point: SweepPoint) -> dict[str, Any]:
    params: dict[str, Any] = {**(base.generate or {})}
    params.update({k[len(GENERATE_PREFIX) :]: v for k, v in point.values.items() if axis_kind(k) == "generate"})
    return params


def _base_data(base: SweepBase) -> dict[str, Any] | None:
    """A copy of the base file's data to set a point's values in (None for a generated base)."""
    return copy.deepcopy(base.scenario_data) if base.scenario_data is not None else None


def build_points(spec: SweepSpec, base: SweepBase) -> list[SweepPoint]:
    """Every point of the sweep, in sweep order, with its id."""
    run = spec.run.model_dump(mode="json")
    return [
        SweepPoint(index=i, point_id=_digest({"base": base.digest, "run": run, "values": values})[:16], values=values)
        for i, values in enumerate(spec.point_values())
    ]


def _set_path(data: dict[str, Any], path: list[str], value: AxisValue) -> None:
    """Sets ``data[path]``; a list of tables on the way gets the value in every table."""
    head, rest = path[0], path[1:]
    if not rest:
        data[head] = value
        return
    node = data.setdefault(head, {})
    for table in node if isinstance(node, list) else [node]:
        if isinstance(table, dict):
            _set_path(table, rest, value)


def point_scenario(base: SweepBase, point: SweepPoint, *, planner_memory_mb: float | None = None) -> Scenario:
    """The scenario of ``point``: the base with the point's scenario (and generator) values, and the
    planner's memory capped at ``planner_memory_mb`` unless a ``scenario.planner.max_memory_mb``
    axis sets it. Raises the scenario's (or the generator's) InvalidInputError when the values make
    it invalid. Unstable gains are accepted: planning does not need them, and the pipeline refuses
    them (Theorem 3) before it simulates."""
    if base.generate is not None:
        from mccd.generator import generate_scenario

        generated = generate_scenario(**_generator_params(base, point))  # GeneratorError: cannot be made
        data = generated.spec.model_dump(mode="json", exclude_defaults=True)
    else:
        data = _base_data(base) or {}
    for name, value in point.values.items():
        if axis_kind(name) == "scenario":
            _set_path(data, name[len(SCENARIO_PREFIX) :].split("."), value)
    if planner_memory_mb is not None and "scenario.planner.max_memory_mb" not in point.values:
        from mccd.scenario_schema import PlannerSpec

        table = data.setdefault("planner", {})
        current = table.get("max_memory_mb", PlannerSpec.model_fields["max_memory_mb"].default)
        if isinstance(current, int | float) and not isinstance(current, bool):
            table["max_memory_mb"] = min(float(current), planner_memory_mb)
    return scenario_from_dict(data, f"{base.source} (point {point.index}: {_describe(point)})", allow_unstable=True)


def _describe(point: SweepPoint) -> str:
    return ", ".join(f"{k} = {v}" for k, v in point.values.items()) or "the base"
