#include "subproblem.hpp"

namespace mccd {

namespace {
std::vector<Vec2> leaders_of(const std::vector<Vec2>& all, const std::vector<int>& clusters) {
  std::vector<Vec2> out;
  for (int j : clusters) out.insert(out.end(), all.begin() + 3 * j, all.begin() + 3 * j + 3);
  return out;
}
}  // namespace

Subproblem subproblem(const StepChecker& checker, const std::vector<Vec2>& start, const std::vector<Vec2>& goal,
                      const std::vector<int>& clusters) {
  return {StepChecker(checker.problem().restricted_to(clusters)), leaders_of(start, clusters),
          leaders_of(goal, clusters)};
}

PlannerSettings side_search_settings(const PlannerSettings& settings, double time_limit_s, double max_memory_mb,
                                     long long max_expansions) {
  PlannerSettings sub = settings;
  sub.diagnose = false;
  sub.incumbents = false;
  sub.anytime = false;
  sub.time_limit_s = time_limit_s;
  sub.max_memory_mb = max_memory_mb;
  sub.max_expansions = max_expansions;
  return sub;
}

}  // namespace mccd
