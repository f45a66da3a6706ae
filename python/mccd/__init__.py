"""mccd: multi-cluster continuum deformation of UAV swarms — certified safety, planning, simulation.

The numerics live in the compiled ``mccd._core`` (re-exported here); the Python layer adds the
scenario schema, follower layouts, plan files, plan verification and the ``mccd`` command line.
"""

from mccd._core import (
    HAVE_OMPL,
    OMPL_VERSION,
    Airspace,
    ClusterMargins,
    ClusterSafety,
    CommunicationWeights,
    ConditionResult,
    ConvexPolygon,
    InvalidInputError,
    MccdError,
    NotAvailableError,
    NumericalError,
    SafetyProblem,
    StepCertificate,
    StepChecker,
    Grid,
    PlannerSettings,
    PlanResult,
    plan_astar,
    affine_map,
    barycentric,
    communication_weights,
    compute_margins,
    convex_polygon_distance,
    delta_from_lambda_min,
    lambda_min_from_delta,
    min_follower_edge_distance,
    min_pairwise_distance,
    polar_decomposition,
    singular_values,
)
from mccd.layout import generate_followers, layout_margin
from mccd.plan_io import PLAN_FORMAT, Plan, PlanError, plan_cost, plan_from_dict, plan_to_dict, read_plan, write_plan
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
from mccd.stability import StabilityVerdict, theorem3_verdict
from mccd.verify import PlanVerification, PlanViolation, verify_plan
from mccd.planning import plan, plan_result_to_plan, planner_grid

__version__ = "0.1.0"

__all__ = [
    # compiled core
    "HAVE_OMPL",
    "OMPL_VERSION",
    "Airspace",
    "ClusterMargins",
    "ClusterSafety",
    "CommunicationWeights",
    "ConditionResult",
    "ConvexPolygon",
    "InvalidInputError",
    "MccdError",
    "NotAvailableError",
    "NumericalError",
    "SafetyProblem",
    "StepCertificate",
    "StepChecker",
    "affine_map",
    "barycentric",
    "communication_weights",
    "compute_margins",
    "convex_polygon_distance",
    "delta_from_lambda_min",
    "lambda_min_from_delta",
    "min_follower_edge_distance",
    "min_pairwise_distance",
    "polar_decomposition",
    "singular_values",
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
    # layouts, stability
    "generate_followers",
    "layout_margin",
    "StabilityVerdict",
    "theorem3_verdict",
    # plans
    "PLAN_FORMAT",
    "Plan",
    "PlanError",
    "plan_cost",
    "plan_from_dict",
    "plan_to_dict",
    "read_plan",
    "write_plan",
    "PlanVerification",
    "PlanViolation",
    "verify_plan",
    # planning
    "Grid",
    "PlannerSettings",
    "PlanResult",
    "plan",
    "plan_astar",
    "plan_result_to_plan",
    "planner_grid",
    "__version__",
]
