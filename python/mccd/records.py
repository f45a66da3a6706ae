"""JSON-ready records of results, shared by ``summary.json`` (`mccd.pipeline`) and the command
line's ``--json`` output (`mccd.cli`), so that both describe a scenario, a planner run or a
simulation with the same keys.

Every record is plain JSON data once passed through `clean` (non-finite floats become None).
The documents built from them are described in ``docs/command-line.md#json-output``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mccd import _core
from mccd.plan_io import Plan, search_to_dict
from mccd.planning import OMPL_PREFIX, search_record
from mccd.scenario import ClusterData, Scenario, ScenarioError
from mccd.simulation import SimOutput, scenario_hash

__all__ = [
    "clean",
    "cluster_record",
    "error_record",
    "plan_record",
    "scenario_record",
    "simulation_record",
]


def clean(value: Any) -> Any:
    """JSON-ready copy: non-finite floats become None, numpy scalars Python numbers, tuples lists."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def scenario_record(scenario: Scenario) -> dict[str, Any]:
    """Which scenario: its name, where it was read from and its content hash (`scenario_hash`)."""
    return {"name": scenario.name, "source": scenario.source, "hash": scenario_hash(scenario)}


def cluster_record(cluster: ClusterData) -> dict[str, Any]:
    """What ``mccd check`` prints for one cluster: size, Theorem 1 margins, Hurwitz and Theorem 3."""
    m, w, s = cluster.margins, cluster.weights, cluster.stability
    return {
        "name": cluster.name,
        "num_uavs": cluster.num_uavs,
        "margins": {
            "d_s": m.d_s,
            "d_b": m.d_b,  # None (infinite) without followers
            "delta_max": m.delta_max,
            "delta": m.delta,
            "lambda_min": m.lambda_min,
            "eps": m.eps,
        },
        "hurwitz": w.hurwitz,
        "max_real_eigenvalue": w.max_real_eigenvalue,
        "theorem3": {
            "stable": s.stable,
            "max_real_part": s.max_real_part,
            "worst_mu": {"real": s.worst_mu.real, "imag": s.worst_mu.imag},
        },
    }


def plan_record(
    result: _core.PlanResult,
    plan: Plan | None,
    *,
    planner: str,
    moves: int | None,
    cost_kind: str,
    file: str | None,
    seed: int | None = None,
) -> dict[str, Any]:
    """A planner run and the plan it gave. The top level describes the plan written to ``file``
    (refined or not): its cost, steps, proven lower bound and gap, refinement; all None (and
    ``file`` None) when there is no plan, with the diagnosis of why. ``search`` is what the search
    returned (`mccd.plan_io.PlanSearch`, the plan file's own ``search``) with its ``cost_trace``
    and the planner library's ``notes``."""
    diagnosis = result.diagnosis
    diagnosed = plan is None and diagnosis.reason != _core.DiagnosisReason.NONE
    search = None if plan is None else plan.search
    if search is None:
        search = search_record(result, cost_kind=cost_kind, seed=seed)
    return {
        "status": result.status,
        "planner": planner,
        "moves": None if planner.startswith(OMPL_PREFIX) else moves,
        "cost": None if plan is None else plan.cost,
        "steps": None if plan is None else plan.num_steps,
        "lower_bound": None if plan is None else plan.lower_bound,
        "gap": None if plan is None else plan.gap,
        "refined": plan is not None and plan.refined,
        "refinement": None if plan is None else plan.refinement,
        "file": None if plan is None else file,
        "diagnosis": diagnosis.message if plan is None else None,  # the message; "" when not diagnosed
        "diagnosis_reason": str(diagnosis.reason) if diagnosed else None,
        "diagnosis_cluster": diagnosis.cluster if diagnosed and diagnosis.cluster >= 0 else None,
        "search": {
            **search_to_dict(search),
            "cost_trace": result.cost_trace.tolist(),  # [seconds since the start, best P44 cost then]
            "notes": list(result.notes),
        },
    }


def simulation_record(sim: SimOutput, file: str | None) -> dict[str, Any]:
    """A simulation: run facts, where it is stored, and per cluster the extremes the audit does not judge."""
    extremes = {
        "min_lambda1": sim.lambda1.min(axis=0),
        "max_lambda2": sim.lambda2.max(axis=0),
        "min_thrust": sim.min_thrust.min(axis=0),
        "max_thrust": sim.max_thrust.max(axis=0),
        "max_tilt_deg": np.degrees(sim.max_tilt.max(axis=0)),
    }
    clusters = [
        {"name": name, **{key: float(v[j]) for key, v in extremes.items()}} for j, name in enumerate(sim.cluster_names)
    ]
    return {
        "file": file,
        "dt": sim.dt,
        "decimation": sim.decimation,
        "num_uavs": sim.num_uavs,
        "num_steps": sim.num_steps,
        "num_samples": sim.num_samples,
        "duration_s": sim.duration,
        "wall_time_s": sim.wall_time_s,
        "real_time_factor": sim.real_time_factor,
        "uav_steps_per_second": sim.uav_steps_per_second,
        "plan_hash": sim.plan_hash,
        "forced": sim.forced,
        "step_durations_s": sim.step_durations.tolist(),
        "clusters": clusters,
    }


def error_record(exc: BaseException) -> dict[str, Any]:
    """An error as data: its kind (exception class), message, `mccd.ErrorCode` and the location of
    the input that broke the rule; a scenario's every issue (``issues``, empty for other errors)."""
    if isinstance(exc, _core.MccdError):
        code: str = exc.code
        location = {"field": exc.field, "cluster": exc.cluster, "uav": exc.uav, "index": exc.index}
    else:  # OSError and the like: the file that could not be read or written
        code = _core.ErrorCode.IO
        location = {"field": None, "cluster": None, "uav": None, "index": None}
    record: dict[str, Any] = {"kind": type(exc).__name__, "message": str(exc), "code": str(code), **location}
    issues = exc.issues if isinstance(exc, ScenarioError) else []
    record["source"] = exc.source if isinstance(exc, ScenarioError) else None
    record["issues"] = [{"path": i.path, "code": str(i.code), "message": i.message} for i in issues]
    return record
