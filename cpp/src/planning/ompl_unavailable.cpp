// plan_ompl() of a build without OMPL (CMake picks this file when OMPL is off or not found).
#include "mccd/core/errors.hpp"
#include "mccd/planning/ompl_planner.hpp"

namespace mccd {

PlanResult plan_ompl(const StepChecker&, const std::vector<Vec2>&, const std::vector<Vec2>&,
                     const OmplSettings& settings, const ProgressCallback&) {
  settings.validate();
  throw NotAvailableError("the OMPL planner '" + to_string(settings.planner) +
                          "' is not available: this build of mccd has no OMPL (install libompl-dev and rebuild with "
                          "-DMCCD_WITH_OMPL=ON); the grid A* ('astar') is");
}

std::vector<std::vector<Vec2>> sample_ompl_states(const StepChecker&, const std::vector<Vec2>&,
                                                  const std::vector<Vec2>&, OmplSampler, int, std::int64_t) {
  throw NotAvailableError("sample_ompl_states: this build of mccd has no OMPL (install libompl-dev and rebuild)");
}

std::vector<std::vector<Vec2>> simplify_path_ompl(const StepChecker&, const std::vector<std::vector<Vec2>>&, double,
                                                  std::int64_t) {
  throw NotAvailableError("simplify_path_ompl: this build of mccd has no OMPL (install libompl-dev and rebuild)");
}

}  // namespace mccd
