#include <doctest/doctest.h>

// The OMPL planner; registered only in a build with OMPL (tests/cpp/CMakeLists.txt).
#include <cmath>

#include "mccd/core/errors.hpp"
#include "mccd/planning/ompl_planner.hpp"

using namespace mccd;

namespace {

// A 40 m square airspace holding the given clusters (lambda_min 0.5, delta 0.2 m, eps 0.3 m).
SafetyProblem square_airspace(const std::vector<std::pair<Triangle, const char*>>& clusters) {
  SafetyProblem problem;
  problem.airspace = {0, 40, 0, 40};
  for (const auto& [leaders, name] : clusters) problem.clusters.push_back({leaders, 0.5, 0.2, 0.3, name});
  return problem;
}

// Two clusters in a 40 m square; each translates by 10 m along x. Far apart, so the straight
// joint segment from start to goal is valid (checked in the test).
struct OpenProblem {
  SafetyProblem problem;
  std::vector<Vec2> start, goal;
  OpenProblem() {
    const Triangle a{Vec2(5, 5), Vec2(9, 5), Vec2(5, 9)};
    const Triangle b{Vec2(5, 28), Vec2(9, 28), Vec2(5, 32)};
    problem = square_airspace({{a, "low"}, {b, "high"}});
    for (const Triangle& t : {a, b})
      for (const Vec2& p : t) {
        start.push_back(p);
        goal.push_back(p + Vec2(10, 0));
      }
  }
};

// One cluster whose goal is walled in by four NFZs: start and goal valid, no plan exists.
struct WalledGoal {
  SafetyProblem problem;
  std::vector<Vec2> start, goal;
  WalledGoal() {
    const Triangle t{Vec2(2, 2), Vec2(5, 2), Vec2(2, 5)};
    problem = square_airspace({{t, "walled"}});
    auto box = [](double x0, double y0, double x1, double y1) {
      return make_convex_polygon({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)}, "wall");
    };
    problem.nfzs = {box(20, 20, 36, 21), box(20, 35, 36, 36), box(20, 21, 21, 35), box(35, 21, 36, 35)};
    start = {t[0], t[1], t[2]};
    goal = {Vec2(25, 25), Vec2(28, 25), Vec2(25, 28)};
  }
};

double straight_length(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double sq = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sq += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sq);
}

void check_plan(const StepChecker& checker, const PlanResult& r, const std::vector<Vec2>& start,
                const std::vector<Vec2>& goal) {
  REQUIRE(r.waypoints.size() >= 2);
  CHECK(r.waypoints.front() == start);
  CHECK(r.waypoints.back() == goal);
  for (std::size_t k = 1; k < r.waypoints.size(); ++k)
    CHECK(checker.is_valid_step(r.waypoints[k - 1].data(), r.waypoints[k].data()));
  CHECK(r.cost == doctest::Approx(joint_path_cost(r.waypoints)).epsilon(1e-12));
  REQUIRE(!r.cost_trace.empty());
  CHECK(r.cost_trace.back().cost == r.cost);
  for (std::size_t i = 1; i < r.cost_trace.size(); ++i) {
    CHECK(r.cost_trace[i].time_s >= r.cost_trace[i - 1].time_s);
    CHECK(r.cost_trace[i].cost < r.cost_trace[i - 1].cost);
  }
  CHECK(r.stats.first_solution_s == r.cost_trace.front().time_s);
  CHECK(r.stats.step_checks > 0);
}

}  // namespace

TEST_CASE("every OMPL planner finds the straight joint segment within 1 percent") {
  const OpenProblem p;
  const StepChecker checker(p.problem);
  REQUIRE(checker.is_valid_step(p.start.data(), p.goal.data()));
  const double optimum = straight_length(p.start, p.goal);
  for (const auto& [planner, name] : EnumNames<OmplPlanner>::items) {
    CAPTURE(name);
    OmplSettings s;
    s.planner = planner;
    s.time_limit_s = 5;
    s.optimality_tolerance = 0.005;  // stop once provably within 0.5 %
    const PlanResult r = plan_ompl(checker, p.start, p.goal, s);
    REQUIRE(r.status == PlanStatus::Solved);
    check_plan(checker, r, p.start, p.goal);
    CHECK(r.cost <= 1.01 * optimum);
    CHECK(r.cost >= optimum * (1 - 1e-12));
  }
}

TEST_CASE("an OMPL run is repeatable from its seed") {
  const WalledGoal walled;  // use the walled scene with a reachable goal outside the walls
  std::vector<Vec2> goal = {Vec2(30, 5), Vec2(33, 5), Vec2(30, 8)};
  const StepChecker checker(walled.problem);
  OmplSettings s;
  s.planner = OmplPlanner::RrtConnect;
  s.simplify = false;  // RRT-Connect stops at its first plan: no timing in the result
  s.seed = 7;
  const PlanResult a = plan_ompl(checker, walled.start, goal, s);
  const PlanResult b = plan_ompl(checker, walled.start, goal, s);
  REQUIRE(a.status == PlanStatus::Solved);
  check_plan(checker, a, walled.start, goal);
  CHECK(a.waypoints == b.waypoints);
  s.seed = 8;
  const PlanResult c = plan_ompl(checker, walled.start, goal, s);
  REQUIRE(c.status == PlanStatus::Solved);
  CHECK(c.waypoints != a.waypoints);
}

TEST_CASE("an unreachable goal ends at the budget with a status, for every planner") {
  const WalledGoal p;
  const StepChecker checker(p.problem);
  REQUIRE(checker.is_valid_configuration(p.goal.data()));
  for (const auto& [planner, name] : EnumNames<OmplPlanner>::items) {
    CAPTURE(name);
    OmplSettings s;
    s.planner = planner;
    s.time_limit_s = 0.5;
    const PlanResult r = plan_ompl(checker, p.start, p.goal, s);
    CHECK(r.status == PlanStatus::TimeLimit);
    CHECK(r.waypoints.empty());
    CHECK(r.cost_trace.empty());
    CHECK(std::isnan(r.stats.first_solution_s));
  }
}

TEST_CASE("OMPL: invalid start or goal is diagnosed, malformed input throws") {
  const WalledGoal p;
  const StepChecker checker(p.problem);
  std::vector<Vec2> in_wall = {Vec2(22, 20.5), Vec2(25, 20.5), Vec2(22, 23.5)};
  OmplSettings bit;
  bit.planner = OmplPlanner::BitStar;
  const PlanResult r = plan_ompl(checker, p.start, in_wall, bit);
  CHECK(r.status == PlanStatus::NoSolution);
  CHECK(r.diagnosis.reason == DiagnosisReason::GoalInvalid);
  const std::vector<Vec2> short_start(p.start.begin(), p.start.begin() + 2);
  CHECK_THROWS_WITH_AS(plan_ompl(checker, short_start, p.goal, OmplSettings{}), doctest::Contains("3 leader"),
                       InvalidInputError);
  std::vector<Vec2> nan_goal = p.goal;
  nan_goal[1].x() = NAN;
  CHECK_THROWS_WITH_AS(plan_ompl(checker, p.start, nan_goal, OmplSettings{}), doctest::Contains("non-finite"),
                       InvalidInputError);
}

TEST_CASE("OMPL: the progress callback can stop a run, and the memory limit is reported") {
  const WalledGoal p;
  const StepChecker checker(p.problem);
  OmplSettings s;
  s.planner = OmplPlanner::PrmStar;
  s.time_limit_s = 20;
  int calls = 0;
  // "Stop" at the first report: a run that went on would report again every 0.25 s for 20 s.
  const PlanResult stopped = plan_ompl(checker, p.start, p.goal, s, [&calls](const PlanStats&) {
    ++calls;
    return false;
  });
  CHECK(stopped.status == PlanStatus::TimeLimit);
  CHECK(calls == 1);

  s.max_memory_mb = 2;  // the roadmap of an unsolvable problem grows until the limit
  const PlanResult limited = plan_ompl(checker, p.start, p.goal, s);
  CHECK(limited.status == PlanStatus::MemoryLimit);
  CHECK(limited.stats.peak_memory_mb > 2);
  CHECK(limited.stats.time_s < 20);
}

TEST_CASE("the deformation sampler draws triangles within the deformation bound, the uniform one does not") {
  const OpenProblem p;
  const StepChecker checker(p.problem);
  const auto deformed = sample_ompl_states(checker, p.start, p.goal, OmplSampler::Deformation, 2000, 5);
  const auto uniform = sample_ompl_states(checker, p.start, p.goal, OmplSampler::Uniform, 2000, 5);
  REQUIRE(deformed.size() == 2000);
  int deformed_within = 0, uniform_within = 0;
  for (std::size_t n = 0; n < deformed.size(); ++n)
    for (int j = 0; j < checker.num_clusters(); ++j) {
      const Vec2* d = deformed[n].data() + 3 * j;
      deformed_within += checker.deformation_ok(j, d, d) ? 1 : 0;
      CHECK(checker.airspace_ok(d, d));
      const Vec2* u = uniform[n].data() + 3 * j;
      uniform_within += checker.deformation_ok(j, u, u) ? 1 : 0;
    }
  // Nine samples in ten are deformed copies, within the bound; the tenth is uniform.
  CHECK(deformed_within >= 0.88 * 4000);
  CHECK(uniform_within < 0.5 * 4000);
  CHECK(sample_ompl_states(checker, p.start, p.goal, OmplSampler::Deformation, 3, 5) ==
        std::vector<std::vector<Vec2>>(deformed.begin(), deformed.begin() + 3));
  CHECK_THROWS_AS(sample_ompl_states(checker, p.start, p.goal, OmplSampler::Deformation, -1, 5), InvalidInputError);
}

TEST_CASE("OMPL's path simplifier shortens a certified detour and keeps it certified") {
  const OpenProblem p;
  const StepChecker checker(p.problem);
  // start -> a detour 6 m up -> goal: two certified steps, longer than the straight one.
  std::vector<Vec2> up = p.start;
  for (Vec2& v : up) v += Vec2(5, 6);
  const std::vector<std::vector<Vec2>> detour{p.start, up, p.goal};
  for (std::size_t k = 1; k < detour.size(); ++k)
    REQUIRE(checker.is_valid_step(detour[k - 1].data(), detour[k].data()));
  const auto simplified = simplify_path_ompl(checker, detour, 0.5, 1);
  REQUIRE(simplified.size() >= 2);
  CHECK(simplified.front() == p.start);
  CHECK(simplified.back() == p.goal);
  for (std::size_t k = 1; k < simplified.size(); ++k)
    CHECK(checker.is_valid_step(simplified[k - 1].data(), simplified[k].data()));
  CHECK(joint_path_cost(simplified) < joint_path_cost(detour));
  CHECK(joint_path_cost(simplified) == doctest::Approx(straight_length(p.start, p.goal)).epsilon(1e-9));
  // An input that is not certified is refused, not repaired.
  std::vector<Vec2> outside = p.start;
  outside[0] = Vec2(-5, 5);
  CHECK_THROWS_AS(simplify_path_ompl(checker, {p.start, outside, p.goal}, 0.5, 1), InvalidInputError);
}
