#include "mccd/planning/joint_astar.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "mccd/core/errors.hpp"
#include "mccd/planning/heuristics.hpp"
#include "mccd/planning/independence_detection.hpp"
#include "mccd/planning/infeasibility.hpp"
#include "search/joint_environment.hpp"
#include "search/search_core.hpp"
#include "subproblem.hpp"

namespace mccd {

namespace {

using search::JointEnvironment;
using search::SearchCore;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Incumbent searches (PlannerSettings::incumbents) run when the joint search has generated
// PlannerSettings::incumbent_probe nodes, then SearchCore::kProbeGrowth times as many, ... (a
// count, so that the same input gives the same plan). Each search still missing gets
// kIncumbentShare of the time spent so far (at least kIncumbentMinimumS): at most about a
// quarter of the run.
constexpr double kIncumbentShare = 0.125;
constexpr double kIncumbentMinimumS = 0.1;

// An incumbent search's limits: kIncumbentShare of the time spent so far, at most what is left of
// the budget, and what is left of the memory. The expansion limit is the joint search's own: a
// cheap plan found past it is still worth having. It is optimal (W = 1) whatever the joint search's
// W: a weighted 4-move search can return a plan up to W times the 4-move optimum, worse than the
// optimum it should offer, and on some inputs it wanders longer than the optimal one.
PlannerSettings incumbent_settings(const PlannerSettings& settings, double elapsed_s, double used_mb) {
  PlannerSettings sub = side_search_settings(
      settings, std::min(std::max(kIncumbentShare * elapsed_s, kIncumbentMinimumS), settings.time_limit_s - elapsed_s),
      settings.max_memory_mb - used_mb, -1);
  sub.suboptimality = 1;
  return sub;
}

// At each probe of a long joint search, tries the cheap plans not found yet: the sum-cost plan by
// independence detection and, with 8 moves, the 4-move plan. Both are plans of the joint search's
// lattice (docs/planning.md#incumbents).
void add_incumbents(SearchCore& search, const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                    const std::vector<Vec2>& goal, const PlannerSettings& settings, const ProgressCallback& progress,
                    const SearchBudget& budget, PlanStats& side) {
  auto found = std::make_shared<std::array<bool, 2>>(std::array<bool, 2>{false, settings.moves != MoveSet::Eight});
  search.on_probe(settings.incumbent_probe, [&, found](SearchCore& s) {
    for (int which = 0; which < 2; ++which) {
      if ((*found)[which]) continue;
      PlannerSettings sub = incumbent_settings(settings, budget.elapsed_s(), s.memory_used_mb());
      if (sub.time_limit_s <= 0 || sub.max_memory_mb <= 0) return;
      if (which == 0) sub.cost = CostKind::Sum;
      if (which == 1) sub.moves = MoveSet::Four;
      const PlanResult r = which == 0 ? plan_independent_groups(checker, grid, start, goal, sub, progress)
                                      : plan_astar(checker, grid, start, goal, sub, progress);
      side.add_side_search(r.stats);
      if (!r.has_plan()) continue;
      (*found)[which] = true;
      s.offer_incumbent(r.waypoints, r.cost);
    }
  });
}

// A plan that cannot exist, with its reason and the effort spent finding that out.
PlanResult no_solution(Diagnosis diagnosis, const PlanStats& side, const SearchBudget& budget) {
  PlanResult result;
  result.status = PlanStatus::NoSolution;
  result.diagnosis = std::move(diagnosis);
  result.stats = side;
  result.stats.lower_bound = kInf;
  result.stats.time_s = budget.elapsed_s();
  return result;
}

// A cluster that cannot reach its goal even alone makes the joint problem infeasible. The
// per-cluster searches share a quarter of the budget; hitting it leaves the question open.
Diagnosis diagnose_clusters(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                            const std::vector<Vec2>& goal, const PlannerSettings& settings,
                            const ProgressCallback& progress, const SearchBudget& budget, PlanStats& side) {
  const double diagnosis_end = settings.time_limit_s / 4;  // all clusters together, from the start
  for (int j = 0; j < checker.num_clusters(); ++j) {
    const PlannerSettings alone =
        side_search_settings(settings, diagnosis_end - budget.elapsed_s(), settings.max_memory_mb,
                             settings.max_expansions < 0 ? -1 : settings.max_expansions / 4);
    if (alone.time_limit_s <= 0) break;
    const Subproblem one = subproblem(checker, start, goal, {j});
    const PlanResult sub = plan_astar(one.checker, grid, one.start, one.goal, alone, progress);
    side.add_side_search(sub.stats);
    if (sub.status != PlanStatus::NoSolution) continue;
    return {DiagnosisReason::ClusterUnreachable, j,
            checker.problem().cluster_name(j) +
                " cannot reach its goal even alone: no sequence of certified steps (deformation bound, "
                "no-fly-zone clearance, airspace) leads there"};
  }
  return {};
}

// Anytime (PlannerSettings::anytime): restarting weighted A* (Richter, Thayer and Ruml 2010).
// Each restart halves W - 1 (below kAnytimeLastWeight it is 1: optimal); the best plan so far
// prunes it, and every restart's proven bound bounds the same optimum, so the largest is kept.
constexpr double kAnytimeLastWeight = 1.01;
constexpr double kProvenGap = 1e-12;  // relative: a bound this close to the cost is rounding

double next_weight(double w) {
  const double next = 1 + (w - 1) / 2;
  return next < kAnytimeLastWeight ? 1.0 : next;
}

void improve_anytime(PlanResult& result, JointEnvironment& environment, const Grid& grid,
                     const std::vector<Cell>& start, const std::vector<Cell>& goal, const PlannerSettings& settings,
                     SearchBudget& budget) {
  result.stats.time_s = budget.elapsed_s();
  record_final_solution(result);  // the first plan's time and cost, in the cost trace
  for (double w = settings.suboptimality; w > 1 && result.stats.lower_bound < result.objective * (1 - kProvenGap);) {
    w = next_weight(w);
    PlannerSettings restart = settings;
    restart.suboptimality = w;
    if (settings.max_expansions >= 0) {  // the limit is the whole run's
      restart.max_expansions = settings.max_expansions - result.stats.expanded;
      if (restart.max_expansions <= 0) break;
    }
    environment.clear_intermediates();
    SearchCore search(environment, grid, goal, restart, budget);
    search.offer_incumbent(result.waypoints, result.objective);
    PlanResult r = search.run(start);
    const double bound = std::max(result.stats.lower_bound, search.stats().lower_bound);
    result.stats.merge(search.stats());
    result.stats.lower_bound = std::min(bound, result.objective);
    if (r.has_plan() && r.objective < result.objective) {
      result.waypoints = std::move(r.waypoints);
      result.objective = r.objective;
      result.cost = r.cost;
      result.cost_trace.push_back({budget.elapsed_s(), result.cost});
    }
    if (r.status != PlanStatus::Solved) break;  // a limit: the plan so far is the answer
  }
}

}  // namespace

PlanResult plan_astar(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                      const std::vector<Vec2>& goal, const PlannerSettings& settings,
                      const ProgressCallback& progress) {
  SearchBudget budget(SearchBudget::Clock::now(), settings.time_limit_s, settings.max_memory_mb, progress);
  const auto [start_cells, goal_cells] =
      search::validated_endpoints(settings, grid, checker.num_clusters(), start, goal);

  PlanStats side;  // the diagnosis and incumbent searches' effort, added to the result's
  if (settings.diagnose) {
    Diagnosis d = diagnose_before_search(checker, start, goal);
    if (d.found()) return no_solution(std::move(d), side, budget);
  }
  JointEnvironment environment(checker, grid, goal_cells, settings);
  if (settings.diagnose && environment.heuristic_model().has_leader_fields()) {
    Diagnosis d = diagnose_leaders(checker, environment.heuristic_model(), start_cells);
    if (d.found()) return no_solution(std::move(d), side, budget);
  }
  if (settings.diagnose && checker.num_clusters() > 1) {
    Diagnosis d = diagnose_clusters(checker, grid, start, goal, settings, progress, budget, side);
    if (d.found()) return no_solution(std::move(d), side, budget);
  }
  PlanResult result;
  {  // the first search's nodes are freed before any anytime restart
    SearchCore search(environment, grid, goal_cells, settings, budget);
    if (settings.incumbents && settings.cost == CostKind::Joint)
      add_incumbents(search, checker, grid, start, goal, settings, progress, budget, side);
    result = search.run(start_cells);
    result.stats = search.stats();
  }
  result.stats.merge(side);
  if (settings.anytime && result.status == PlanStatus::Solved)
    improve_anytime(result, environment, grid, start_cells, goal_cells, settings, budget);
  result.stats.time_s = budget.elapsed_s();
  record_final_solution(result);
  return result;
}

}  // namespace mccd
