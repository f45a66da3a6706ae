#include "mccd/planning/plan_result.hpp"

#include <algorithm>
#include <cmath>

#include "mccd/core/errors.hpp"

namespace mccd {

void PlannerSettings::validate() const {
  require(!std::isnan(time_limit_s) && time_limit_s > 0, ErrorCode::OutOfRange,
          "planner: time_limit_s must be > 0, got " + fmt(time_limit_s), at("time_limit_s"));
  require(max_expansions >= -1, ErrorCode::OutOfRange,
          "planner: max_expansions must be >= 0 (or -1 for none), got " + std::to_string(max_expansions),
          at("max_expansions"));
  require(partial_expansion_window >= 0 && !std::isnan(partial_expansion_window), ErrorCode::OutOfRange,
          "planner: partial_expansion_window must be >= 0, got " + fmt(partial_expansion_window),
          at("partial_expansion_window"));
  require(!std::isnan(max_memory_mb) && max_memory_mb > 0, ErrorCode::OutOfRange,
          "planner: max_memory_mb must be > 0, got " + fmt(max_memory_mb), at("max_memory_mb"));
  require(incumbent_probe >= 0, ErrorCode::OutOfRange,
          "planner: incumbent_probe must be >= 0, got " + std::to_string(incumbent_probe), at("incumbent_probe"));
  require(std::isfinite(suboptimality) && suboptimality >= 1, ErrorCode::OutOfRange,
          "planner: suboptimality must be a finite number >= 1 (1: optimal), got " + fmt(suboptimality),
          at("suboptimality"));
}

void PlanStats::merge(const PlanStats& other) {
  visit_fields([&](const char*, auto member, StatMerge how, const char*) {
    if (how == StatMerge::Sum) this->*member += other.*member;
    if (how == StatMerge::Max) this->*member = std::max(this->*member, other.*member);
  });
}

void PlanStats::add_side_search(const PlanStats& sub) {
  side_expanded += sub.expanded + sub.side_expanded;
  side_step_checks += sub.step_checks + sub.side_step_checks;
  side_time_s += sub.time_s;
  peak_memory_mb = std::max(peak_memory_mb, sub.peak_memory_mb);
}

void record_final_solution(PlanResult& result) {
  if (!result.has_plan()) return;
  if (result.cost_trace.empty() || result.cost_trace.back().cost > result.cost)
    result.cost_trace.push_back(CostSample{result.stats.time_s, result.cost});
  result.stats.first_solution_s = result.cost_trace.front().time_s;
}

double joint_path_cost(const std::vector<std::vector<Vec2>>& waypoints) {
  double cost = 0;
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    double sq = 0;
    for (std::size_t l = 0; l < waypoints[k].size(); ++l) sq += (waypoints[k][l] - waypoints[k - 1][l]).squaredNorm();
    cost += std::sqrt(sq);
  }
  return cost;
}

double sum_path_cost(const std::vector<std::vector<Vec2>>& waypoints) {
  double cost = 0;
  for (std::size_t k = 1; k < waypoints.size(); ++k)
    for (std::size_t l = 0; l < waypoints[k].size(); ++l) cost += (waypoints[k][l] - waypoints[k - 1][l]).norm();
  return cost;
}

double path_cost(const std::vector<std::vector<Vec2>>& waypoints, CostKind kind) {
  return kind == CostKind::Joint ? joint_path_cost(waypoints) : sum_path_cost(waypoints);
}

}  // namespace mccd
