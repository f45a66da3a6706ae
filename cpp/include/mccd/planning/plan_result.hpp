#pragma once
/// Planner settings, statuses and results shared by every planner (the grid A* and OMPL).
#include <array>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mccd/core/enum_names.hpp"
#include "mccd/core/types.hpp"
#include "mccd/planning/grid.hpp"

namespace mccd {

/// What a plan's cost measures (docs/planning.md#step-cost: --cost joint|sum).
enum class CostKind {
  Joint,  ///< P44: Euclidean length of each step in the joint 6m-dimensional leader space
  Sum,    ///< sum of the leaders' own path lengths (additive over leaders and clusters)
};
template <>
struct EnumNames<CostKind> {
  static constexpr const char* what = "cost";
  static constexpr std::array<std::pair<CostKind, const char*>, 2> items{
      {{CostKind::Joint, "joint"}, {CostKind::Sum, "sum"}}};
};

/// Which admissible heuristic the A* uses.
enum class HeuristicKind {
  Euclidean,  ///< P42: ||q - q_goal|| (joint) or sum of leader distances (sum)
  Lattice,    ///< exact cost-to-go on the free lattice (see heuristics.hpp)
  Max,        ///< max(lattice, obstacle-aware leader distances): the default
};
template <>
struct EnumNames<HeuristicKind> {
  static constexpr const char* what = "heuristic";
  static constexpr std::array<std::pair<HeuristicKind, const char*>, 3> items{
      {{HeuristicKind::Euclidean, "euclidean"}, {HeuristicKind::Lattice, "lattice"}, {HeuristicKind::Max, "max"}}};
};

/// Settings of the grid A*. Every acceleration can be switched off; the cost is the same.
struct PlannerSettings {
  MoveSet moves = MoveSet::Eight;
  CostKind cost = CostKind::Joint;
  HeuristicKind heuristic = HeuristicKind::Max;
  double time_limit_s = std::numeric_limits<double>::infinity();   ///< wall-clock budget of the search
  long long max_expansions = -1;                                   ///< full-node expansions; -1: none
  double max_memory_mb = std::numeric_limits<double>::infinity();  ///< planner's own data structures
  bool operator_decomposition = true;                              ///< assign one cluster's move per intermediate node
  bool move_cache = true;                                          ///< cache each cluster's own move validity
  bool diagnose = true;  ///< run the infeasibility diagnosis (at most a quarter of time_limit_s) first
  /// Partial expansion generates (and certifies) only children with f <= F + window, F the f at
  /// which the node is taken from the open list; the node returns for the rest. In units of
  /// min(dx, dy); a large value generates every child at once (plain A*).
  double partial_expansion_window = 0.5;
  /// W >= 1: the returned plan's cost is at most W times the optimum (weighted A*: a child of a
  /// node with cost g is ordered by g + W (f - g); docs/planning.md#bounded-suboptimality). 1: optimal.
  double suboptimality = 1;
  /// With suboptimality W > 1: once the weighted search has its plan, search again with W halved
  /// towards 1 (1 + (W - 1) / 2, ..., then 1), each search pruned by the best plan so far, until one
  /// proves the optimum or a limit ends the run (restarting weighted A*; docs/planning.md#anytime).
  /// The result is the best plan, still within W of the optimum, with the best proven lower bound.
  bool anytime = false;
  /// Joint cost only: when the search runs long, plans from cheap searches (the sum-cost plan by
  /// independence detection; with 8 moves, the 4-move plan) become upper bounds that prune the
  /// search, and the answer when a limit ends it (status = the limit, with the plan and its proven
  /// lower bound).
  bool incumbents = true;
  /// The incumbent searches first run when the joint search has generated this many nodes, then
  /// 4x as many, ... (a count, not a time, so that the same input gives the same plan; the paper
  /// cases and three_clusters_crossing finish before 200000).
  long long incumbent_probe = 200000;
  /// Throws InvalidInputError naming the field.
  void validate() const;
};

/// How a planner run ended. A limit or infeasibility is a status, never an exception.
enum class PlanStatus { Solved, NoSolution, TimeLimit, ExpansionLimit, MemoryLimit };
template <>
struct EnumNames<PlanStatus> {
  static constexpr const char* what = "status";
  static constexpr std::array<std::pair<PlanStatus, const char*>, 5> items{
      {{PlanStatus::Solved, "solved"},
       {PlanStatus::NoSolution, "no_solution"},
       {PlanStatus::TimeLimit, "time_limit"},
       {PlanStatus::ExpansionLimit, "expansion_limit"},
       {PlanStatus::MemoryLimit, "memory_limit"}}};
};

/// How a counter of two runs combines (PlanStats::merge, e.g. over independence-detection groups).
enum class StatMerge {
  Sum,   ///< effort counters add up
  Max,   ///< peaks: the larger one
  Keep,  ///< times of the whole call: set by the caller, not merged
};

/// Effort counters of one run. visit_fields() is the one list of the fields: the bindings, as_dict(),
/// plan files and merge() all read it.
struct PlanStats {
  long long expanded = 0;
  long long intermediate_expanded = 0;
  long long reexpanded = 0;
  long long generated = 0;
  long long reopened = 0;
  long long step_checks = 0;
  long long cache_hits = 0;
  long long configuration_checks = 0;
  double peak_memory_mb = 0;
  double time_s = 0;
  double first_solution_s = std::numeric_limits<double>::quiet_NaN();
  double lower_bound = std::numeric_limits<double>::quiet_NaN();
  long long side_expanded = 0;
  long long side_step_checks = 0;
  double side_time_s = 0;

  /// Calls v(name, member pointer, StatMerge, doc) for every field, in declaration order.
  template <class Visitor>
  static void visit_fields(Visitor&& v) {
    v("expanded", &PlanStats::expanded, StatMerge::Sum, "full nodes expanded");
    v("intermediate_expanded", &PlanStats::intermediate_expanded, StatMerge::Sum,
      "operator-decomposition node expansions (partial ones included)");
    v("reexpanded", &PlanStats::reexpanded, StatMerge::Sum,
      "later partial expansions of full nodes (the next f layer)");
    v("generated", &PlanStats::generated, StatMerge::Sum,
      "nodes pushed to the open list (OMPL: graph vertices; 0 for AIT*)");
    v("reopened", &PlanStats::reopened, StatMerge::Sum, "closed full nodes reached again with a smaller cost");
    v("step_checks", &PlanStats::step_checks, StatMerge::Sum,
      "certified checks computed (per-cluster steps and cluster pairs)");
    v("cache_hits", &PlanStats::cache_hits, StatMerge::Sum, "per-cluster move verdicts answered by the cache");
    v("configuration_checks", &PlanStats::configuration_checks, StatMerge::Sum,
      "single-configuration validity checks (OMPL state validity)");
    v("peak_memory_mb", &PlanStats::peak_memory_mb, StatMerge::Max,
      "peak of the planner's own data structures (MB; OMPL: growth of the process's RSS)");
    v("time_s", &PlanStats::time_s, StatMerge::Keep, "wall time of the whole call (s)");
    v("first_solution_s", &PlanStats::first_solution_s, StatMerge::Keep,
      "seconds from the call's start to the first plan; NaN when none");
    v("lower_bound", &PlanStats::lower_bound, StatMerge::Keep,
      "proven lower bound on the optimum of the planner's own problem (grid A*: its moves and cost) when the "
      "run ended; inf when no plan exists; NaN when not known (OMPL)");
    v("side_expanded", &PlanStats::side_expanded, StatMerge::Sum,
      "nodes expanded by the A*'s side searches (infeasibility diagnosis, incumbents); not in expanded");
    v("side_step_checks", &PlanStats::side_step_checks, StatMerge::Sum,
      "certified checks of the side searches; not in step_checks");
    v("side_time_s", &PlanStats::side_time_s, StatMerge::Sum, "wall time of the side searches (s), within time_s");
  }

  /// Adds `other`'s counters to these (StatMerge::Sum), keeps the larger peaks (Max).
  void merge(const PlanStats& other);
  /// Counts a side search's whole effort (its own and its side searches') in the side_* fields.
  void add_side_search(const PlanStats& sub);
};

/// The best cost known at one moment of a run (anytime curves).
struct CostSample {
  double time_s = 0;  ///< seconds since the call started
  double cost = 0;    ///< P44 cost of the best plan known then
};

/// Why a problem has no plan.
enum class DiagnosisReason {
  None,                ///< no diagnosis (solved, a limit, or not diagnosed)
  StartInvalid,        ///< the start configuration breaks a condition of a valid step
  GoalInvalid,         ///< the goal configuration breaks a condition of a valid step
  GoalDeformation,     ///< the goal triangle is outside the deformation bound of the initial one
  LeaderUnreachable,   ///< a leader cannot reach its goal even alone (NFZ clearance, airspace)
  ClusterUnreachable,  ///< a cluster cannot reach its goal even alone
  Exhausted,           ///< the whole reachable space was searched
};
template <>
struct EnumNames<DiagnosisReason> {
  static constexpr const char* what = "diagnosis reason";
  static constexpr std::array<std::pair<DiagnosisReason, const char*>, 7> items{
      {{DiagnosisReason::None, ""},
       {DiagnosisReason::StartInvalid, "start_invalid"},
       {DiagnosisReason::GoalInvalid, "goal_invalid"},
       {DiagnosisReason::GoalDeformation, "goal_deformation"},
       {DiagnosisReason::LeaderUnreachable, "leader_unreachable"},
       {DiagnosisReason::ClusterUnreachable, "cluster_unreachable"},
       {DiagnosisReason::Exhausted, "exhausted"}}};
};

/// Why a problem has no plan, when the diagnosis can tell before (or instead of) searching.
struct Diagnosis {
  DiagnosisReason reason = DiagnosisReason::None;
  int cluster = -1;     ///< 0-based, -1 when not about one cluster
  std::string message;  ///< human-readable, names the cluster and the condition
  bool found() const { return reason != DiagnosisReason::None; }
};

/// The outcome of a planner run.
struct PlanResult {
  PlanStatus status = PlanStatus::NoSolution;
  std::vector<std::vector<Vec2>> waypoints;  ///< K joint configurations of 3m leaders each (start ... goal)
  double cost = 0;                           ///< P44 cost of the waypoints (always joint, whatever was optimised)
  double objective = 0;                      ///< the cost that was optimised (joint or sum)
  PlanStats stats;
  Diagnosis diagnosis;                 ///< set when status == NoSolution
  std::vector<CostSample> cost_trace;  ///< every improvement of the best cost, time-ordered (A*: one sample)
  double unsimplified_cost = std::numeric_limits<double>::quiet_NaN();  ///< before path simplification; NaN if none ran
  std::vector<std::string> notes;  ///< warnings the planner library reported during the run
  /// A plan is there: the run solved, or a limit ended it with the best certified plan it had.
  bool has_plan() const { return !waypoints.empty(); }
};

/// Ends a run's cost trace: when `result` has a plan that the trace does not show yet, adds it at
/// stats.time_s; sets stats.first_solution_s from the trace's first sample.
void record_final_solution(PlanResult& result);

/// Called about every 0.25 s with the running statistics; return false to stop (TimeLimit status).
using ProgressCallback = std::function<bool(const PlanStats&)>;

/// P44 cost of a joint path: sum over steps of the Euclidean step length in R^{6m}.
double joint_path_cost(const std::vector<std::vector<Vec2>>& waypoints);
/// Sum over leaders of their own path lengths.
double sum_path_cost(const std::vector<std::vector<Vec2>>& waypoints);
/// joint_path_cost or sum_path_cost by `kind`.
double path_cost(const std::vector<std::vector<Vec2>>& waypoints, CostKind kind);

}  // namespace mccd
