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

__all__ = ["SweepBase", "SweepPoint", "build_points", "point_scenario"]


@dataclass(frozen=True)
class SweepBase:
    """The base every point starts from: a scenario file's parsed TOML, or generator parameters."""

    source: str  # how messages name it
    scenario_data: dict[str, Any] | None = None
    generate: dict[str, AxisValue] | None = None
    digest: str = ""

    @staticmethod
    def of(spec: SweepSpec, sweep_file: Path) -> SweepBase:
        """The sweep's base, checked: raises SweepError (field ``base.scenario`` or ``base.generate``)
        when the base file cannot be read or is not a valid scenario, or the generator's parameters are invalid."""
        if spec.base.scenario is not None:
            path = (sweep_file.parent / spec.base.scenario).resolve()
            try:
                raw = path.read_bytes()
                scenario_from_dict(tomllib.loads(raw.decode("utf-8")), str(path), allow_unstable=True)
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, InvalidInputError) as exc:
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
                raise SweepError(
                    str(sweep_file), [Issue("base.scenario", ErrorCode.INVALID_ARGUMENT, f"{path}: {reason}")]
                ) from None
            return SweepBase(
                source=str(path),
                scenario_data=tomllib.loads(raw.decode("utf-8")),
                digest=hashlib.sha256(raw).hexdigest(),
            )
        params = dict(spec.base.generate or {})
        from mccd.generator import params_from

        try:
            params_from(**params)
        except InvalidInputError as exc:
            raise SweepError(str(sweep_file), [Issue("base.generate", exc.code, str(exc))]) from None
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


def point_scenario(base: SweepBase, point: SweepPoint) -> Scenario:
    """The scenario of ``point``: the base with the point's scenario (and generator) values.
    Raises the scenario's InvalidInputError when the values make it invalid."""
    if base.generate is not None:
        from mccd.generator import generate_scenario

        params = {**base.generate}
        params.update({k[len(GENERATE_PREFIX) :]: v for k, v in point.values.items() if axis_kind(k) == "generate"})
        generated = generate_scenario(**params)  # GeneratorError (bad input) when it cannot be made
        data = generated.spec.model_dump(mode="json", exclude_defaults=True)
    else:
        data = copy.deepcopy(base.scenario_data or {})
    for name, value in point.values.items():
        if axis_kind(name) == "scenario":
            _set_path(data, name[len(SCENARIO_PREFIX) :].split("."), value)
    return scenario_from_dict(data, f"{base.source} (point {point.index}: {_describe(point)})")


def _describe(point: SweepPoint) -> str:
    return ", ".join(f"{k} = {v}" for k, v in point.values.items()) or "the base"
