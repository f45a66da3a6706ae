#pragma once
// Searches inside a search (the diagnosis's single clusters, independence detection's groups,
// the incumbent searches): one place says how part of a problem is cut out and what a side
// search keeps of its caller's settings.
#include <vector>

#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd {

struct Subproblem {
  StepChecker checker;
  std::vector<Vec2> start, goal;  // 3 leaders per cluster, in the order of `clusters`
};

// The clusters `clusters` (increasing) of a problem alone: their conditions, start and goal.
Subproblem subproblem(const StepChecker& checker, const std::vector<Vec2>& start, const std::vector<Vec2>& goal,
                      const std::vector<int>& clusters);

// The settings of a side search: the caller's, without diagnosis, incumbent searches or anytime
// restarts of its own (a side search's caller wants its first answer), with these limits
// (max_expansions < 0: none).
PlannerSettings side_search_settings(const PlannerSettings& settings, double time_limit_s, double max_memory_mb,
                                     long long max_expansions);

}  // namespace mccd
