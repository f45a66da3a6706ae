// A build without OMPL (make test-no-ompl): plan_ompl and the OMPL helpers raise NotAvailableError. Registered only
// there.
#include <doctest/doctest.h>

#include "mccd/core/build_info.hpp"
#include "mccd/core/errors.hpp"
#include "mccd/planning/ompl_planner.hpp"

using namespace mccd;

TEST_CASE("without OMPL, plan_ompl says so") {
  SafetyProblem problem;
  problem.airspace = {0, 40, 0, 40};
  const Triangle t{Vec2(5, 5), Vec2(9, 5), Vec2(5, 9)};
  problem.clusters.push_back({t, 0.5, 0.2, 0.3, "low"});
  const StepChecker checker(problem);
  const std::vector<Vec2> start{t[0], t[1], t[2]};
  std::vector<Vec2> goal = start;
  for (Vec2& v : goal) v.x() += 10;
  CHECK_FALSE(have_ompl());
  CHECK_THROWS_WITH_AS(plan_ompl(checker, start, goal, OmplSettings{}), doctest::Contains("no OMPL"),
                       NotAvailableError);
  CHECK_THROWS_WITH_AS(sample_ompl_states(checker, start, goal, OmplSampler::Deformation, 3),
                       doctest::Contains("no OMPL"), NotAvailableError);
  CHECK_THROWS_WITH_AS(simplify_path_ompl(checker, {start, goal}), doctest::Contains("no OMPL"), NotAvailableError);
}
