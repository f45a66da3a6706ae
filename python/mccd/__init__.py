"""mccd: multi-cluster continuum deformation of UAV swarms — certified safety, planning, simulation.

The numerics live in the compiled ``mccd._core`` (re-exported here); the Python layer adds the
scenario schema, follower layouts, plan files, plan verification, simulation runs and their safety
audit, and the ``mccd`` command line. Errors are `MccdError` subclasses with an `ErrorCode` and a
location; statuses and kinds are string enums (``result.status == "solved"``).
"""

import enum
import importlib
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mccd._core import (
    CERTIFIER_MAX_COORDINATE,
    DEGENERATE_TRIANGLE_TOLERANCE,
    HAVE_OMPL,
    MOVE_COUNTS,
    OMPL_VERSION,
    Airspace,
    CheckMode,
    ClusterLayout,
    ClusterMargins,
    ClusterSafety,
    CommunicationWeights,
    ConditionKind,
    ConditionResult,
    ControllerGains,
    ConvexPolygon,
    CostKind,
    Diagnosis,
    DiagnosisReason,
    ErrorCode,
    Grid,
    HeuristicKind,
    InvalidInputError,
    MccdError,
    NotAvailableError,
    NumericalError,
    OmplPlanner,
    OmplSampler,
    OmplSettings,
    PlanLowerBounds,
    PlannerSettings,
    PlanResult,
    PlanStats,
    PlanStatus,
    SafetyProblem,
    SimSettings,
    SimSetup,
    StepCertificate,
    StepChecker,
    Theorem3Result,
    affine_map,
    barycentric,
    communication_weights,
    compute_margins,
    convex_polygon_distance,
    decision_stage_counts,
    degenerate_triangles,
    delta_from_lambda_min,
    is_anytime,
    is_degenerate_triangle,
    lambda_min_from_delta,
    min_follower_edge_distance,
    min_pairwise_distance,
    path_cost,
    plan_astar,
    plan_independent_groups,
    plan_lower_bounds,
    plan_ompl,
    polar_decomposition,
    reset_decision_stage_counts,
    sample_ompl_states,
    set_decision_stage_counting,
    simplify_path_ompl,
    singular_values,
    theorem3,
)
from mccd._core import __version__ as __version__

# Eager: the function `audit` has its submodule's name, which a later first import of the
# submodule would bind over a lazily set attribute.
from mccd.audit import CHECK_KINDS, AuditCheck, AuditCheckKind, AuditResult, audit, audit_steps

if TYPE_CHECKING:
    # The pure-Python layer, imported on first use (`__getattr__` below): `import mccd` and the
    # command line's start-up load only what they run. This block is the list's one source: it is
    # read back at import time, and it gives type checkers the names.
    from mccd.exit_codes import ExitCode
    from mccd.generator import GeneratorError, GeneratorParams, GoalShape, generate_scenario, scenario_toml
    from mccd.layout import generate_followers, layout_margin
    from mccd.pipeline import RunOutcome, RunStatus, run_pipeline
    from mccd.plan_io import (
        PLAN_FORMAT,
        Plan,
        PlanError,
        PlanSearch,
        plan_cost,
        plan_from_dict,
        plan_to_dict,
        read_plan,
        write_plan,
    )
    from mccd.planning import available_planners, lower_bound, optimality_gap, plan, plan_result_to_plan, planner_grid
    from mccd.refinement import Refinement, RefineSettings, default_seeds, refine, refine_plan
    from mccd.run_dir import Run, load_run
    from mccd.scenario import (
        MAX_GRID_NODES,
        PAPER_GAINS,
        ClusterData,
        GridInfo,
        Issue,
        Scenario,
        ScenarioError,
        ScenarioSpec,
        load_scenario,
        parse_scenario,
        scenario_from_dict,
        validate_spec,
    )
    from mccd.simulation import (
        SIM_FORMAT,
        SimFileError,
        SimOutput,
        controller_gains,
        load_npz,
        plan_hash,
        save_npz,
        scenario_hash,
        sim_setup,
        simulate,
    )
    from mccd.timing import StepTiming, TimingMode, step_timing
    from mccd.verify import PlanVerification, PlanViolation, verify_plan


__all__ = [
    # compiled core: errors and enums
    "ErrorCode",
    "InvalidInputError",
    "MccdError",
    "NotAvailableError",
    "NumericalError",
    "CheckMode",
    "ConditionKind",
    "CostKind",
    "DiagnosisReason",
    "HeuristicKind",
    "OmplPlanner",
    "OmplSampler",
    "PlanStatus",
    # compiled core: build, geometry, deformation, safety
    "CERTIFIER_MAX_COORDINATE",
    "DEGENERATE_TRIANGLE_TOLERANCE",
    "HAVE_OMPL",
    "MOVE_COUNTS",
    "OMPL_VERSION",
    "__version__",
    "Airspace",
    "ClusterLayout",
    "ClusterMargins",
    "ClusterSafety",
    "CommunicationWeights",
    "ConditionResult",
    "ConvexPolygon",
    "SafetyProblem",
    "StepCertificate",
    "StepChecker",
    "affine_map",
    "barycentric",
    "communication_weights",
    "compute_margins",
    "convex_polygon_distance",
    "decision_stage_counts",
    "degenerate_triangles",
    "delta_from_lambda_min",
    "is_degenerate_triangle",
    "lambda_min_from_delta",
    "min_follower_edge_distance",
    "min_pairwise_distance",
    "polar_decomposition",
    "reset_decision_stage_counts",
    "set_decision_stage_counting",
    "singular_values",
    # compiled core: planners, dynamics, simulation
    "Diagnosis",
    "Grid",
    "OmplSettings",
    "PlanLowerBounds",
    "PlanResult",
    "PlanStats",
    "PlannerSettings",
    "is_anytime",
    "path_cost",
    "plan_astar",
    "plan_independent_groups",
    "plan_lower_bounds",
    "plan_ompl",
    "sample_ompl_states",
    "simplify_path_ompl",
    "ControllerGains",
    "SimSettings",
    "SimSetup",
    "Theorem3Result",
    "theorem3",
    # scenarios
    "MAX_GRID_NODES",
    "PAPER_GAINS",
    "ClusterData",
    "GridInfo",
    "Issue",
    "Scenario",
    "ScenarioError",
    "ScenarioSpec",
    "load_scenario",
    "parse_scenario",
    "scenario_from_dict",
    "validate_spec",
    # layouts
    "generate_followers",
    "layout_margin",
    # random scenarios
    "GeneratorError",
    "GeneratorParams",
    "GoalShape",
    "generate_scenario",
    "scenario_toml",
    # plans
    "PLAN_FORMAT",
    "Plan",
    "PlanError",
    "PlanSearch",
    "plan_cost",
    "plan_from_dict",
    "plan_to_dict",
    "read_plan",
    "write_plan",
    "PlanVerification",
    "PlanViolation",
    "verify_plan",
    # planning
    "available_planners",
    "lower_bound",
    "optimality_gap",
    "plan",
    "plan_result_to_plan",
    "planner_grid",
    # refinement off the grid
    "RefineSettings",
    "Refinement",
    "default_seeds",
    "refine",
    "refine_plan",
    # simulation, audit, the whole pipeline
    "SIM_FORMAT",
    "SimFileError",
    "SimOutput",
    "controller_gains",
    "load_npz",
    "plan_hash",
    "save_npz",
    "scenario_hash",
    "sim_setup",
    "simulate",
    "StepTiming",
    "TimingMode",
    "step_timing",
    "CHECK_KINDS",
    "AuditCheck",
    "AuditCheckKind",
    "AuditResult",
    "audit",
    "audit_steps",
    "ExitCode",
    "RunOutcome",
    "RunStatus",
    "run_pipeline",
    "Run",
    "load_run",
]


def _guard_compiled_functions() -> None:
    """The compiled functions re-exported above, with pybind11's argument TypeError raised as
    InvalidInputError (`mccd._boundary`): functions are wrapped, classes guarded in place (their
    constructors, methods and property setters), so the stubs still describe them."""
    from mccd._boundary import guard, guard_class

    namespace = globals()
    for name in __all__:
        value = namespace.get(name)
        if getattr(value, "__module__", None) != _core.__name__ or not callable(value):
            continue
        if not isinstance(value, type):
            namespace[name] = guard(value, name)
    # bindings/stubgen.py sets this to describe the classes as pybind11 built them (their
    # signatures); the guard changes no signature, only the error type.
    if os.environ.get("MCCD_STUBGEN") == "1":
        return
    for value in vars(_core).values():
        if isinstance(value, type) and not issubclass(value, (BaseException, enum.Enum)):
            guard_class(value)


from mccd import _core  # noqa: E402

_guard_compiled_functions()


def _lazy_exports() -> dict[str, str]:
    """Each lazily exported name and its submodule, from the `if TYPE_CHECKING:` block above."""
    import ast

    for node in ast.parse(Path(__file__).read_text(encoding="utf-8")).body:
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            return {
                alias.asname or alias.name: statement.module
                for statement in node.body
                if isinstance(statement, ast.ImportFrom) and statement.module is not None
                for alias in statement.names
            }
    return {}


_LAZY_EXPORTS = _lazy_exports()


def __getattr__(name: str) -> Any:
    module = _LAZY_EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mccd' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY_EXPORTS))
