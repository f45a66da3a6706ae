#include "mccd/planning/independence_detection.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>

#include "mccd/core/errors.hpp"
#include "mccd/planning/infeasibility.hpp"
#include "mccd/planning/joint_astar.hpp"
#include "subproblem.hpp"

namespace mccd {

namespace {

using Clock = std::chrono::steady_clock;

struct Group {
  std::vector<int> clusters;                 // sorted
  std::vector<std::vector<Vec2>> waypoints;  // 3 |clusters| leaders each
  double lower_bound = 0;                    // its search's proven bound on its optimum
};

// Leader positions of cluster `local` of the group at time k (staying at the goal after the end).
const Vec2* at(const Group& g, int local, std::size_t k) {
  const auto& w = g.waypoints[std::min(k, g.waypoints.size() - 1)];
  return w.data() + 3 * local;
}

}  // namespace

PlanResult plan_independent_groups(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                                   const std::vector<Vec2>& goal, const PlannerSettings& settings,
                                   const ProgressCallback& progress) {
  const auto t0 = Clock::now();
  settings.validate();
  require(settings.cost == CostKind::Sum, ErrorCode::CostNotSupported,
          "independence detection is exact only for the additive cost 'sum', not for the joint P44 cost", at("cost"));
  const int m = checker.num_clusters();
  require(start.size() == static_cast<std::size_t>(3 * m) && goal.size() == static_cast<std::size_t>(3 * m),
          ErrorCode::BadShape, "start and goal must hold 3 leader positions per cluster",
          at(start.size() == static_cast<std::size_t>(3 * m) ? "goal" : "start"));
  // Checked on the whole problem: the groups' own searches would name clusters by their place in a group.
  grid.validate();
  grid.cells_of(start, "start");
  grid.cells_of(goal, "goal");
  PlanResult result;
  if (settings.diagnose) {
    Diagnosis d = diagnose_before_search(checker, start, goal);
    if (d.found()) {
      result.diagnosis = std::move(d);
      result.stats.lower_bound = std::numeric_limits<double>::infinity();
      return result;
    }
  }
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto solve = [&](Group& g) -> PlanResult {
    PlannerSettings s = settings;
    s.time_limit_s = settings.time_limit_s - elapsed();
    if (s.time_limit_s <= 0) {
      PlanResult r;
      r.status = PlanStatus::TimeLimit;
      return r;
    }
    const Subproblem sub = subproblem(checker, start, goal, g.clusters);
    PlanResult r = plan_astar(sub.checker, grid, sub.start, sub.goal, s, progress);
    result.stats.merge(r.stats);
    if (r.diagnosis.cluster >= 0) r.diagnosis.cluster = g.clusters[static_cast<std::size_t>(r.diagnosis.cluster)];
    if (r.status == PlanStatus::Solved) g.waypoints = r.waypoints;
    g.lower_bound = r.stats.lower_bound;
    return r;
  };

  std::vector<Group> groups;
  for (int j = 0; j < m; ++j) groups.push_back({{j}, {}});
  for (Group& g : groups) {
    const PlanResult r = solve(g);
    if (r.status != PlanStatus::Solved) {
      result.status = r.status;
      result.diagnosis = r.diagnosis;
      if (r.status == PlanStatus::NoSolution) result.stats.lower_bound = r.stats.lower_bound;  // inf: none exists
      result.stats.time_s = elapsed();
      return result;
    }
  }
  for (;;) {
    // First conflict in time between two groups, if any.
    std::size_t horizon = 0;
    for (const Group& g : groups) horizon = std::max(horizon, g.waypoints.size());
    int ga = -1, gb = -1;
    for (std::size_t k = 1; k < horizon && ga < 0; ++k)
      for (std::size_t a = 0; a < groups.size() && ga < 0; ++a)
        for (std::size_t b = a + 1; b < groups.size() && ga < 0; ++b)
          for (std::size_t ia = 0; ia < groups[a].clusters.size() && ga < 0; ++ia)
            for (std::size_t ib = 0; ib < groups[b].clusters.size() && ga < 0; ++ib) {
              const int ja = groups[a].clusters[ia], jb = groups[b].clusters[ib];
              ++result.stats.step_checks;
              const bool ok = checker.pair_ok(
                  ja, jb, at(groups[a], static_cast<int>(ia), k - 1), at(groups[a], static_cast<int>(ia), k),
                  at(groups[b], static_cast<int>(ib), k - 1), at(groups[b], static_cast<int>(ib), k));
              if (!ok) {
                ga = static_cast<int>(a);
                gb = static_cast<int>(b);
              }
            }
    if (ga < 0) {
      // Conflict-free: assemble the joint plan in cluster order.
      std::vector<int> local(static_cast<std::size_t>(m)), owner(static_cast<std::size_t>(m));
      for (std::size_t g = 0; g < groups.size(); ++g)
        for (std::size_t i = 0; i < groups[g].clusters.size(); ++i) {
          owner[groups[g].clusters[i]] = static_cast<int>(g);
          local[groups[g].clusters[i]] = static_cast<int>(i);
        }
      for (std::size_t k = 0; k < horizon; ++k) {
        std::vector<Vec2> cfg;
        for (int j = 0; j < m; ++j) {
          const Vec2* p = at(groups[owner[j]], local[j], k);
          cfg.insert(cfg.end(), p, p + 3);
        }
        result.waypoints.push_back(std::move(cfg));
      }
      result.status = PlanStatus::Solved;
      result.cost = joint_path_cost(result.waypoints);
      result.objective = sum_path_cost(result.waypoints);
      // A joint plan restricted to a group is a plan of that group alone: the sum cost is additive.
      result.stats.lower_bound = 0;
      for (const Group& g : groups) result.stats.lower_bound += g.lower_bound;
      result.stats.time_s = elapsed();
      record_final_solution(result);
      return result;
    }
    Group merged;
    std::merge(groups[ga].clusters.begin(), groups[ga].clusters.end(), groups[gb].clusters.begin(),
               groups[gb].clusters.end(), std::back_inserter(merged.clusters));
    groups.erase(groups.begin() + gb);  // gb > ga
    groups[ga] = merged;
    const PlanResult r = solve(groups[ga]);
    if (r.status != PlanStatus::Solved) {
      result.status = r.status;
      result.diagnosis = r.diagnosis;
      if (r.status == PlanStatus::NoSolution) result.stats.lower_bound = r.stats.lower_bound;  // inf: none exists
      if (r.status == PlanStatus::NoSolution && result.diagnosis.reason == DiagnosisReason::Exhausted) {
        result.diagnosis.message = "no plan exists for the interacting clusters of one group (independence detection)";
      }
      result.stats.time_s = elapsed();
      return result;
    }
  }
}

}  // namespace mccd
