#include "mccd/planning/exhaustive_search.hpp"

#include "search/exhaustive_environment.hpp"
#include "search/search_core.hpp"

namespace mccd {

PlanResult plan_exhaustive(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                           const std::vector<Vec2>& goal, const PlannerSettings& settings,
                           const ProgressCallback& progress) {
  SearchBudget budget(SearchBudget::Clock::now(), settings.time_limit_s, settings.max_memory_mb, progress);
  search::GridEndpoints cells = search::validated_endpoints(settings, grid, checker.num_clusters(), start, goal);
  PlannerSettings uniform = settings;
  uniform.suboptimality = 1;  // h = 0: a weight would only reorder, not bound
  search::ExhaustiveEnvironment environment(checker, grid, uniform);
  search::SearchCore core(environment, grid, std::move(cells.goal), uniform, budget);
  PlanResult result = core.run(cells.start);
  result.stats = core.stats();
  result.stats.time_s = budget.elapsed_s();
  record_final_solution(result);
  return result;
}

}  // namespace mccd
