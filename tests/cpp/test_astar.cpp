#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <queue>

#include "mccd/core/errors.hpp"
#include "mccd/planning/exhaustive_search.hpp"
#include "mccd/planning/heuristics.hpp"
#include "mccd/planning/independence_detection.hpp"
#include "mccd/planning/joint_astar.hpp"
#include "mccd/planning/lower_bound.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {

struct Instance {
  SafetyProblem problem;
  Grid grid;
  std::vector<Vec2> start, goal;
};

// The oracles' node cap per cluster count: past it an instance is skipped.
long oracle_cap(int m) { return m == 1 ? 3000 : (m == 2 ? 1500 : 300); }

struct BruteForce {
  double cost = INFINITY;
  bool exhausted = true;  // false when the node cap was hit (instance skipped)
};

// The independent reference: uniform-cost search over the fully expanded joint graph, written
// here on std::map without the library's search core. Successors are every joint move (all
// leaders independently) that the StepChecker accepts: per-cluster conditions for each
// cluster's move, pair conditions for every combination. No heuristic, no decomposition, no cache.
BruteForce reference_uniform_cost(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                                  const std::vector<Vec2>& goal, MoveSet set, long node_cap,
                                  CostKind cost = CostKind::Joint) {
  const auto& lm = leader_moves(set);
  const int m = checker.num_clusters();
  using State = std::vector<int>;
  auto to_state = [&](const std::vector<Vec2>& pts) {
    State s;
    for (const Vec2& p : pts) {
      const auto c = grid.cell_of(p, "p");
      s.push_back(c[0]);
      s.push_back(c[1]);
    }
    return s;
  };
  auto pos = [&](const State& s, int leader) { return grid.point(s[2 * leader], s[2 * leader + 1]); };
  const State s0 = to_state(start), goal_state = to_state(goal);
  std::map<State, double> dist;
  std::map<std::pair<int, State>, std::vector<std::vector<int>>> cluster_lists;  // memo: same set, computed once
  using Item = std::pair<double, State>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[s0] = 0;
  open.push({0, s0});
  long settled = 0;
  BruteForce out;
  while (!open.empty()) {
    auto [d, s] = open.top();
    open.pop();
    if (d > dist[s]) continue;
    if (s == goal_state) {
      out.cost = d;
      return out;
    }
    if (++settled > node_cap) {
      out.exhausted = false;
      return out;
    }
    // Every cluster's moves that keep it on the grid and pass its own conditions.
    std::vector<std::vector<std::vector<int>>> per_cluster(static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) {
      const std::pair<int, State> key{j, State(s.begin() + 6 * j, s.begin() + 6 * j + 6)};
      if (auto it = cluster_lists.find(key); it != cluster_lists.end()) {
        per_cluster[j] = it->second;
        continue;
      }
      const int n = static_cast<int>(lm.size());
      for (int code = 0; code < n * n * n; ++code) {
        std::vector<int> moved(6);
        bool inside = true;
        int c = code;
        for (int l = 0; l < 3; ++l) {
          const auto& mv = lm[static_cast<std::size_t>(c % n)];
          c /= n;
          moved[2 * l] = s[6 * j + 2 * l] + mv[0];
          moved[2 * l + 1] = s[6 * j + 2 * l + 1] + mv[1];
          inside = inside && moved[2 * l] >= 0 && moved[2 * l] < grid.nx && moved[2 * l + 1] >= 0 &&
                   moved[2 * l + 1] < grid.ny;
        }
        if (!inside) continue;
        Triangle f, t;
        for (int l = 0; l < 3; ++l) {
          f[l] = pos(s, 3 * j + l);
          t[l] = grid.point(moved[2 * l], moved[2 * l + 1]);
        }
        if (checker.cluster_step_valid(j, f.data(), t.data())) per_cluster[j].push_back(moved);
      }
      cluster_lists[key] = per_cluster[j];
    }
    // Cartesian product, whole joint step re-checked.
    std::vector<std::size_t> pick(static_cast<std::size_t>(m), 0);
    bool empty = false;
    for (const auto& v : per_cluster) empty = empty || v.empty();
    if (empty) continue;
    std::vector<Vec2> from(static_cast<std::size_t>(3 * m)), to(static_cast<std::size_t>(3 * m));
    for (int l = 0; l < 3 * m; ++l) from[l] = pos(s, l);
    for (;;) {
      State next;
      for (int j = 0; j < m; ++j)
        next.insert(next.end(), per_cluster[j][pick[j]].begin(), per_cluster[j][pick[j]].end());
      if (next != s) {
        for (int l = 0; l < 3 * m; ++l) to[l] = pos(next, l);
        double sq = 0, sum = 0;
        for (int l = 0; l < 3 * m; ++l) {
          sq += (to[l] - from[l]).squaredNorm();
          sum += (to[l] - from[l]).norm();
        }
        const double nd = d + (cost == CostKind::Joint ? std::sqrt(sq) : sum);
        auto it = dist.find(next);
        // The pair checks only for a step that would improve the distance: they cannot lower it.
        bool pairs = it == dist.end() || nd < it->second;
        for (int a = 0; a < m && pairs; ++a)
          for (int b = a + 1; b < m && pairs; ++b)
            pairs = checker.pair_ok(a, b, &from[3 * a], &to[3 * a], &from[3 * b], &to[3 * b]);
        if (pairs) {
          dist[next] = nd;
          open.push({nd, next});
        }
      }
      int j = 0;
      while (j < m && ++pick[j] == per_cluster[j].size()) pick[j++] = 0;
      if (j == m) break;
    }
  }
  return out;
}

// Oracle: the library's exhaustive search (the search core over its reference environment),
// itself checked against reference_uniform_cost below.
BruteForce brute_force(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                       const std::vector<Vec2>& goal, MoveSet set, long node_cap, CostKind cost = CostKind::Joint) {
  PlannerSettings s;
  s.moves = set;
  s.cost = cost;
  s.max_expansions = node_cap;
  const PlanResult r = plan_exhaustive(checker, grid, start, goal, s);
  BruteForce out;
  out.exhausted = r.status == PlanStatus::Solved || r.status == PlanStatus::NoSolution;
  if (r.status == PlanStatus::Solved) out.cost = r.objective;
  return out;
}

// A random tiny instance: grid nx x ny (spacing 1), m clusters, up to 2 NFZs off the grid nodes.
// `wider` adds columns and rows (past the oracle's reach: for tests that compare with the A*);
// `apart` keeps every cluster in its own band of columns, a column away from the next band.
bool random_instance(test::Rng& rng, int m, Instance& out, int wider = 0, bool apart = false) {
  // Tiny grids keep the fully expanded joint graph small enough for the oracle.
  Grid grid;
  grid.nx = (m == 1 ? 3 + static_cast<int>(rng.uniform(0, 2.999)) : 2 * m) + wider;
  grid.ny = (m == 1 ? 3 + static_cast<int>(rng.uniform(0, 1.999)) : 3) + wider;
  SafetyProblem p;
  p.airspace = {0, static_cast<double>(grid.nx - 1), 0, static_cast<double>(grid.ny - 1)};
  auto random_triangle = [&](int col_lo, int col_hi) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      Triangle t;
      for (int l = 0; l < 3; ++l)
        t[l] = grid.point(col_lo + static_cast<int>(rng.uniform(0, col_hi - col_lo + 0.999)),
                          static_cast<int>(rng.uniform(0, grid.ny - 0.001)));
      if (std::abs(orient(t[0], t[1], t[2])) > 0.5) return t;
    }
    return Triangle{grid.point(col_lo, 0), grid.point(col_lo + 1, 0), grid.point(col_lo, 1)};
  };
  const int width = grid.nx / m;
  std::vector<Vec2> start, goal;
  for (int j = 0; j < m; ++j) {
    const int lo = m == 1 ? 0 : j * width, hi = m == 1 ? grid.nx - 1 : j * width + width - (apart ? 2 : 1);
    const Triangle s = random_triangle(lo, hi);
    Triangle g = random_triangle(lo, hi);
    if (m > 1) {
      // The goal: the start shifted anywhere on the grid, one leader nudged by a cell at random.
      Vec2 lo_c = s[0].cwiseMin(s[1]).cwiseMin(s[2]), hi_c = s[0].cwiseMax(s[1]).cwiseMax(s[2]);
      auto pick = [&](double a, double b) { return std::floor(rng.uniform(a, b + 0.999)); };
      // Three clusters: stay near the own band of columns, or the goals rarely fit together.
      double sx_lo = m == 3 ? std::max(-lo_c.x(), -1.0) : -lo_c.x();
      double sx_hi = m == 3 ? std::min(grid.nx - 1 - hi_c.x(), 1.0) : grid.nx - 1 - hi_c.x();
      if (apart) {
        sx_lo = lo - lo_c.x();
        sx_hi = hi - hi_c.x();
      }
      const Vec2 shift(pick(sx_lo, sx_hi), pick(-lo_c.y(), grid.ny - 1 - hi_c.y()));
      for (int l = 0; l < 3; ++l) g[l] = s[l] + shift;
      Vec2& nudged = g[static_cast<int>(rng.uniform(0, 2.999))];
      const Vec2 candidate = nudged + Vec2(pick(-1, 1), pick(-1, 1));
      if (candidate.x() >= (apart ? lo : 0) && candidate.y() >= 0 && candidate.x() <= (apart ? hi : grid.nx - 1) &&
          candidate.y() <= grid.ny - 1)
        nudged = candidate;
    }
    if (orient(s[0], s[1], s[2]) * orient(g[0], g[1], g[2]) < 0) std::swap(g[1], g[2]);
    // Several clusters: a tight deformation bound keeps the joint graph small for the oracle.
    const double lambda_min = m == 1 ? rng.uniform(0.25, 0.7) : rng.uniform(0.75, 0.95);
    p.clusters.push_back({s, lambda_min, 0.03, 0.05, ""});
    start.insert(start.end(), s.begin(), s.end());
    goal.insert(goal.end(), g.begin(), g.end());
  }
  const int nfzs = static_cast<int>(rng.uniform(0, m == 3 ? 1.999 : 2.999));
  for (int o = 0; o < nfzs; ++o) {
    const Vec2 c = rng.point(0.2, 0.8).cwiseProduct(Vec2(grid.nx - 1, grid.ny - 1));
    const double r = rng.uniform(0.1, 0.35);
    p.nfzs.push_back(make_convex_polygon(
        {c + Vec2(-r, -r), c + Vec2(r, -r * 0.5), c + Vec2(r * 0.7, r), c + Vec2(-r, r * 0.8)}, "nfz"));
  }
  const StepChecker checker(p);
  if (!checker.is_valid_configuration(start.data()) || !checker.is_valid_configuration(goal.data())) return false;
  out = {p, grid, start, goal};
  return true;
}

// Calls visit(instance, checker, moves, m, attempt) on random tiny instances, cycling 1, 2, 3
// clusters and both move sets, until it has returned true `wanted` times or `max_attempts`
// instances were drawn; returns how many times it did.
template <class Visit>
int for_each_instance(std::uint64_t seed, int wanted, int max_attempts, Visit&& visit) {
  test::Rng rng(seed);
  int counted = 0;
  for (int attempt = 1; counted < wanted && attempt <= max_attempts; ++attempt) {
    const int m = 1 + attempt % 3;
    Instance in;
    if (!random_instance(rng, m, in)) continue;
    const StepChecker checker(in.problem);
    const MoveSet set = attempt % 2 ? MoveSet::Eight : MoveSet::Four;
    counted += visit(in, checker, set, m, attempt) ? 1 : 0;
  }
  return counted;
}

}  // namespace

TEST_CASE("A* cost equals brute-force uniform-cost search on random tiny instances") {
  // 210 instances; MCCD_LONG=1 (the long suite, docs/testing.md) compares 1,050.
  const int scale = test::long_mode() ? 5 : 1;
  const int want[4] = {0, 150 * scale, 45 * scale, 15 * scale};
  test::Rng rng(424242);
  int compared = 0, infeasible = 0, solved = 0;
  int per_m[4] = {0, 0, 0, 0};
  int attempts = 0;
  while ((per_m[1] < want[1] || per_m[2] < want[2] || per_m[3] < want[3]) && attempts < 30000 * scale) {
    ++attempts;
    const int m = 1 + attempts % 3;
    if (per_m[m] >= want[m]) continue;
    Instance in;
    if (!random_instance(rng, m, in)) continue;
    const StepChecker checker(in.problem);
    const MoveSet set = attempts % 2 ? MoveSet::Eight : MoveSet::Four;
    const BruteForce oracle = brute_force(checker, in.grid, in.start, in.goal, set, oracle_cap(m));
    if (!oracle.exhausted) continue;
    PlannerSettings s;
    s.moves = set;
    const PlanResult r = plan_astar(checker, in.grid, in.start, in.goal, s);
    ++compared;
    ++per_m[m];
    if (std::isinf(oracle.cost)) {
      ++infeasible;
      CHECK(r.status == PlanStatus::NoSolution);
      CHECK(!r.has_plan());
      CHECK(std::isinf(r.stats.lower_bound));
      continue;
    }
    ++solved;
    REQUIRE(r.status == PlanStatus::Solved);
    CHECK(r.objective == doctest::Approx(oracle.cost).epsilon(1e-12));
    CHECK(r.stats.lower_bound == doctest::Approx(oracle.cost).epsilon(1e-12));  // proven optimal
    // The proven lower bounds (lower_bound.hpp) never exceed the optimum.
    const PlanLowerBounds bounds = plan_lower_bounds(in.problem, in.start, in.goal);
    CHECK(bounds.straight_line <= bounds.obstacle_aware);
    CHECK(bounds.best() <= r.objective);
    // Every returned step is re-certified; the plan starts and ends where it must.
    CHECK(r.waypoints.front() == in.start);
    CHECK(r.waypoints.back() == in.goal);
    for (std::size_t k = 1; k < r.waypoints.size(); ++k)
      CHECK(checker.is_valid_step(r.waypoints[k - 1].data(), r.waypoints[k].data()));
    // Each acceleration off (OD, move cache, partial expansion), the weaker heuristics, and plain
    // full expansion (every acceleration off, the weakest heuristic): the same optimal cost.
    for (int variant = 0; variant < 7; ++variant) {
      PlannerSettings v = s;
      v.incumbents = variant != 6;
      v.operator_decomposition = variant != 0 && variant != 4;
      v.move_cache = variant != 1 && variant != 4;
      if (variant == 4 || variant == 5) v.partial_expansion_window = 1e9;  // every child at once
      v.heuristic = variant == 2 || variant == 4 ? HeuristicKind::Euclidean
                                                 : (variant == 3 ? HeuristicKind::Lattice : HeuristicKind::Max);
      v.diagnose = variant != 3;
      const PlanResult rv = plan_astar(checker, in.grid, in.start, in.goal, v);
      REQUIRE(rv.status == PlanStatus::Solved);
      CHECK(rv.objective == doctest::Approx(oracle.cost).epsilon(1e-12));
    }
  }
  MESSAGE("compared " << compared << " instances (" << per_m[1] << ", " << per_m[2] << ", " << per_m[3]
                      << " with 1, 2, 3 clusters): " << solved << " solved, " << infeasible << " infeasible");
  CHECK(compared >= 200 * scale);
  CHECK(per_m[2] >= 40 * scale);
  CHECK(per_m[3] >= 10 * scale);
  CHECK(solved >= 100 * scale);
  CHECK(infeasible >= 5 * scale);
}

TEST_CASE("the exhaustive search equals an independent brute-force uniform-cost search") {
  int solved = 0, infeasible = 0;
  int per_m[4] = {0, 0, 0, 0};
  const int compared = for_each_instance(
      97531, 90, 20000, [&](const Instance& in, const StepChecker& checker, MoveSet set, int m, int attempt) {
        const CostKind cost = (attempt / 2) % 2 ? CostKind::Sum : CostKind::Joint;
        PlannerSettings s;
        s.moves = set;
        s.cost = cost;
        s.max_expansions = m == 3 ? 40 : oracle_cap(m) / 3;  // the small ones: the reference is slower
        const PlanResult r = plan_exhaustive(checker, in.grid, in.start, in.goal, s);
        if (r.status == PlanStatus::ExpansionLimit) return false;
        const BruteForce reference =
            reference_uniform_cost(checker, in.grid, in.start, in.goal, set, 4 * oracle_cap(m), cost);
        REQUIRE(reference.exhausted);
        ++per_m[m];
        if (std::isinf(reference.cost)) {
          ++infeasible;
          CHECK(r.status == PlanStatus::NoSolution);
          CHECK(r.diagnosis.reason == DiagnosisReason::Exhausted);
          CHECK(std::isinf(r.stats.lower_bound));
          return true;
        }
        ++solved;
        REQUIRE(r.status == PlanStatus::Solved);
        CHECK(r.objective == doctest::Approx(reference.cost).epsilon(1e-12));
        CHECK(r.stats.lower_bound == doctest::Approx(reference.cost).epsilon(1e-12));
        CHECK(r.waypoints.front() == in.start);
        CHECK(r.waypoints.back() == in.goal);
        for (std::size_t k = 1; k < r.waypoints.size(); ++k)
          CHECK(checker.is_valid_step(r.waypoints[k - 1].data(), r.waypoints[k].data()));
        return true;
      });
  MESSAGE("compared " << compared << " instances (" << per_m[1] << ", " << per_m[2] << ", " << per_m[3]
                      << " with 1, 2, 3 clusters): " << solved << " solved, " << infeasible << " infeasible");
  CHECK(compared >= 90);
  CHECK(per_m[3] >= 5);
  CHECK(solved >= 40);
  CHECK(infeasible >= 2);
}

TEST_CASE("the exhaustive search reports the limit it hits") {
  test::Rng rng(4242);
  Instance in;
  while (!random_instance(rng, 3, in)) {
  }
  const StepChecker checker(in.problem);
  PlannerSettings s;
  s.max_expansions = 2;
  CHECK(plan_exhaustive(checker, in.grid, in.start, in.goal, s).status == PlanStatus::ExpansionLimit);
  s.max_expansions = -1;
  s.max_memory_mb = 1e-3;
  CHECK(plan_exhaustive(checker, in.grid, in.start, in.goal, s).status == PlanStatus::MemoryLimit);
  std::vector<Vec2> short_start(in.start.begin(), in.start.begin() + 3);
  CHECK_THROWS_AS(plan_exhaustive(checker, in.grid, short_start, in.goal, PlannerSettings{}), InvalidInputError);
}

// Feasible tiny instances with their brute-force optimum (joint cost), cycling 1, 2, 3 clusters
// and both move sets.
template <class Visit>
int for_each_solved_instance(std::uint64_t seed, int wanted, Visit&& visit) {
  return for_each_instance(
      seed, wanted, 40000, [&](const Instance& in, const StepChecker& checker, MoveSet set, int m, int) {
        const BruteForce oracle = brute_force(checker, in.grid, in.start, in.goal, set, oracle_cap(m));
        if (!oracle.exhausted || std::isinf(oracle.cost)) return false;
        visit(in, checker, set, oracle.cost, m);
        return true;
      });
}

void check_plan(const Instance& in, const StepChecker& checker, const PlanResult& r) {
  REQUIRE(r.has_plan());
  CHECK(r.waypoints.front() == in.start);
  CHECK(r.waypoints.back() == in.goal);
  for (std::size_t k = 1; k < r.waypoints.size(); ++k)
    CHECK(checker.is_valid_step(r.waypoints[k - 1].data(), r.waypoints[k].data()));
  CHECK(r.cost == doctest::Approx(joint_path_cost(r.waypoints)).epsilon(1e-12));
}

TEST_CASE("weighted A*: cost at most W x the brute-force optimum, lower bound at most the optimum") {
  const double weights[] = {1.1, 1.5, 3.0};
  long long expanded_optimal = 0, expanded_weighted = 0;
  int above = 0;
  const int compared = for_each_solved_instance(
      777, 200, [&](const Instance& in, const StepChecker& checker, MoveSet set, double optimum, int) {
        PlannerSettings s;
        s.moves = set;
        expanded_optimal += plan_astar(checker, in.grid, in.start, in.goal, s).stats.expanded;
        for (double w : weights) {
          for (bool od : {true, false}) {
            PlannerSettings v = s;
            v.suboptimality = w;
            v.operator_decomposition = od;
            const PlanResult r = plan_astar(checker, in.grid, in.start, in.goal, v);
            REQUIRE(r.status == PlanStatus::Solved);
            check_plan(in, checker, r);
            CHECK(r.objective <= w * optimum * (1 + 1e-12));
            CHECK(r.objective >= optimum * (1 - 1e-12));
            CHECK(r.stats.lower_bound <= optimum * (1 + 1e-12));
            CHECK(r.stats.lower_bound <= r.objective);
            if (w == 3.0 && od) {
              expanded_weighted += r.stats.expanded;
              above += r.objective > optimum * (1 + 1e-9);
            }
          }
        }
      });
  MESSAGE("W = 3: " << above << " of " << compared << " plans above the optimum; expansions " << expanded_weighted
                    << " against " << expanded_optimal << " optimal");
  CHECK(compared >= 200);
  CHECK(expanded_weighted < expanded_optimal);  // the weighting is in effect
}

TEST_CASE("anytime: the restarts end at the brute-force optimum, proven; cut short, within W") {
  int improved = 0;
  const int compared = for_each_solved_instance(
      2468, 60, [&](const Instance& in, const StepChecker& checker, MoveSet set, double optimum, int) {
        PlannerSettings s;
        s.moves = set;
        s.suboptimality = 3.0;
        const PlanResult weighted = plan_astar(checker, in.grid, in.start, in.goal, s);
        s.anytime = true;
        const PlanResult r = plan_astar(checker, in.grid, in.start, in.goal, s);
        REQUIRE(r.status == PlanStatus::Solved);
        check_plan(in, checker, r);
        CHECK(r.objective == doctest::Approx(optimum).epsilon(1e-12));
        CHECK(r.stats.lower_bound == doctest::Approx(optimum).epsilon(1e-12));  // proven
        if (weighted.stats.lower_bound < weighted.objective * (1 - 1e-9))
          CHECK(r.stats.expanded > weighted.stats.expanded);  // the restarts ran
        for (std::size_t k = 1; k < r.cost_trace.size(); ++k) {
          CHECK(r.cost_trace[k].cost < r.cost_trace[k - 1].cost);
          CHECK(r.cost_trace[k].time_s >= r.cost_trace[k - 1].time_s);
        }
        improved += weighted.objective > optimum * (1 + 1e-9);
        // Cut short after the first plan: still within W, the bound still below the optimum.
        s.max_expansions = weighted.stats.expanded + 1;
        const PlanResult cut = plan_astar(checker, in.grid, in.start, in.goal, s);
        REQUIRE(cut.has_plan());
        CHECK(cut.status == PlanStatus::Solved);  // the weighted search's W holds
        CHECK(cut.objective <= 3.0 * optimum * (1 + 1e-12));
        CHECK(cut.stats.lower_bound <= optimum * (1 + 1e-12));
      });
  MESSAGE("anytime: " << improved << " of " << compared << " first plans above the optimum, all improved to it");
  CHECK(compared >= 60);
  CHECK(improved >= 5);
}

TEST_CASE("incumbents: a limit returns the cheap searches' plan with a lower bound below the optimum") {
  // Two and three clusters that never meet, on grids wider than the oracle's, so that
  // independence detection plans them at once while the joint search takes many expansions; the
  // optimum is the A*'s without incumbents (equal to the oracle above).
  test::Rng rng(31337);
  int limited_with_plan = 0, solved_by_pruning = 0, multi = 0, attempts = 0;
  while (multi < 60 && attempts < 4000) {
    ++attempts;
    const int m = 2 + attempts % 2;
    Instance in;
    if (!random_instance(rng, m, in, 2 * m, true)) continue;
    const StepChecker checker(in.problem);
    PlannerSettings s;
    s.moves = attempts % 4 < 2 ? MoveSet::Eight : MoveSet::Four;
    s.incumbents = false;
    s.max_expansions = 400;  // keeps the test quick: longer searches are skipped
    const PlanResult reference = plan_astar(checker, in.grid, in.start, in.goal, s);
    const long long needed = reference.stats.expanded;
    if (reference.status != PlanStatus::Solved || needed < 4) continue;
    const double optimum = reference.objective;
    ++multi;
    s.max_expansions = needed / 2;
    s.incumbent_probe = 0;  // at once: these searches are short
    const PlanResult bare = plan_astar(checker, in.grid, in.start, in.goal, s);
    CHECK(bare.status == PlanStatus::ExpansionLimit);
    CHECK(!bare.has_plan());
    CHECK(bare.stats.lower_bound <= optimum * (1 + 1e-12));  // the open list's smallest f
    s.incumbents = true;
    const PlanResult r = plan_astar(checker, in.grid, in.start, in.goal, s);
    CHECK(r.stats.lower_bound <= optimum * (1 + 1e-12));
    if (!r.has_plan()) continue;
    check_plan(in, checker, r);
    CHECK(r.objective >= optimum * (1 - 1e-12));
    CHECK(r.stats.lower_bound <= r.objective);
    if (r.status == PlanStatus::Solved) {
      // The incumbent pruned the search enough to finish within the limit: proven optimal.
      CHECK(r.objective == doctest::Approx(optimum).epsilon(1e-12));
      ++solved_by_pruning;
    } else {
      CHECK(r.status == PlanStatus::ExpansionLimit);
      ++limited_with_plan;
    }
  }
  MESSAGE("of " << multi << " searches cut to half their expansions, " << solved_by_pruning
                << " finished thanks to the incumbent and " << limited_with_plan << " returned it at the limit");
  CHECK(multi >= 60);
  CHECK(solved_by_pruning >= 30);
  CHECK(limited_with_plan >= 5);
}

TEST_CASE("sum cost: A* and independence detection equal brute-force uniform-cost search") {
  test::Rng rng(99);
  int compared = 0, attempts = 0, multi = 0;
  while ((compared < 60 || multi < 25) && attempts < 20000) {
    ++attempts;
    const int m = 1 + attempts % 3;
    Instance in;
    if (!random_instance(rng, m, in)) continue;
    const StepChecker checker(in.problem);
    const MoveSet set = attempts % 2 ? MoveSet::Eight : MoveSet::Four;
    const BruteForce oracle = brute_force(checker, in.grid, in.start, in.goal, set, oracle_cap(m), CostKind::Sum);
    if (!oracle.exhausted) continue;
    ++compared;
    multi += m > 1;
    PlannerSettings s;
    s.moves = set;
    s.cost = CostKind::Sum;
    const PlanResult joint = plan_astar(checker, in.grid, in.start, in.goal, s);
    const PlanResult id = plan_independent_groups(checker, in.grid, in.start, in.goal, s);
    if (std::isinf(oracle.cost)) {
      CHECK(joint.status == PlanStatus::NoSolution);
      CHECK(id.status == PlanStatus::NoSolution);
      continue;
    }
    REQUIRE(joint.status == PlanStatus::Solved);
    REQUIRE(id.status == PlanStatus::Solved);
    CHECK(joint.objective == doctest::Approx(oracle.cost).epsilon(1e-12));
    CHECK(id.objective == doctest::Approx(oracle.cost).epsilon(1e-12));
    CHECK(id.waypoints.front() == in.start);
    CHECK(id.waypoints.back() == in.goal);
    for (std::size_t k = 1; k < id.waypoints.size(); ++k)
      CHECK(checker.is_valid_step(id.waypoints[k - 1].data(), id.waypoints[k].data()));
  }
  CHECK(compared >= 60);
  CHECK(multi >= 25);
}

TEST_CASE("independence detection refuses the non-additive joint cost") {
  SafetyProblem p;
  p.airspace = {0, 4, 0, 4};
  p.clusters.push_back({Triangle{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}, 0.5, 0.03, 0.05, ""});
  const StepChecker checker(p);
  Grid grid;
  grid.nx = grid.ny = 5;
  const std::vector<Vec2> start{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
  CHECK_THROWS_WITH_AS(plan_independent_groups(checker, grid, start, start, PlannerSettings{}),
                       doctest::Contains("only for the additive"), InvalidInputError);
}

TEST_CASE("ClusterSwap's table-driven child heuristic equals Heuristic on every child") {
  // The sorting network, the closed-form merge and the per-leader tables against the direct
  // computation, for 1 to 5 clusters on both move sets and random (also far-apart) states.
  test::Rng rng(4242);
  int children = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int m = 1 + trial % 5;
    const MoveSet set = trial % 2 ? MoveSet::Eight : MoveSet::Four;
    Grid grid;
    grid.nx = 6 + trial % 17;
    grid.ny = 5 + (trial * 7) % 13;
    grid.dx = 1.5;
    grid.dy = trial % 3 == 0 ? 2.0 : 1.5;
    SafetyProblem problem;
    problem.airspace = {0, (grid.nx - 1) * grid.dx, 0, (grid.ny - 1) * grid.dy};
    for (int j = 0; j < m; ++j)
      problem.clusters.push_back({Triangle{Vec2(0, 0), Vec2(2, 0), Vec2(0, 2)}, 0.5, 0.4, 0.1, ""});
    // A box NFZ in the middle: distance fields with detours and cut-off nodes.
    const Vec2 mid((grid.nx - 1) * grid.dx / 2, (grid.ny - 1) * grid.dy / 2);
    problem.nfzs.push_back(
        make_convex_polygon({mid + Vec2(-1, -1), mid + Vec2(1, -1), mid + Vec2(1, 1), mid + Vec2(-1, 1)}, "nfz"));
    const StepChecker checker(problem);
    auto random_state = [&] {
      std::vector<Cell> cells(static_cast<std::size_t>(6 * m));
      std::uniform_int_distribution<int> ci(0, grid.nx - 1), ck(0, grid.ny - 1);
      for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = static_cast<Cell>(c % 2 ? ck(rng.gen) : ci(rng.gen));
      return cells;
    };
    const std::vector<Cell> goal = random_state();
    std::vector<Cell> base = random_state();
    if (trial % 4 == 0) base = goal;  // counts at zero: the ties and the empty layers
    PlannerSettings s;
    s.moves = set;
    s.heuristic = HeuristicKind::Max;
    const Heuristic h_max(checker, grid, goal, s);
    s.heuristic = HeuristicKind::Lattice;
    const Heuristic h_lattice(checker, grid, goal, s);
    ClusterSwap swap(h_max);
    const int cluster = trial % m;
    swap.prepare(base.data(), cluster);
    const auto& lm = leader_moves(set);
    const int n = static_cast<int>(lm.size());
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c) {
          const int ids[3] = {a, b, c};
          std::vector<Cell> child = base;
          bool inside = true;
          for (int l = 0; l < 3; ++l) {
            const int leader = 3 * cluster + l;
            const int i = base[2 * leader] + lm[ids[l]][0], k = base[2 * leader + 1] + lm[ids[l]][1];
            inside = inside && i >= 0 && k >= 0 && i < grid.nx && k < grid.ny;
            child[2 * leader] = static_cast<Cell>(i);
            child[2 * leader + 1] = static_cast<Cell>(k);
          }
          if (!inside) continue;
          for (int l = 0; l < 3; ++l) CHECK(swap.inside(l, ids[l]));
          ++children;
          CHECK(swap.lattice(a, b, c) == doctest::Approx(h_lattice(child.data())).epsilon(1e-12));
          double d_sq = 0, d_all = 0;
          for (int l = 0; l < 3 * m; ++l) {
            const double d = h_max.leader_distance(l, child[2 * l], child[2 * l + 1]);
            (l / 3 == cluster ? d_sq : d_all) += d * d;
          }
          if (std::isfinite(d_sq)) {
            CHECK(swap.cluster_distance_sq(a, b, c) == doctest::Approx(d_sq).epsilon(1e-12));
          } else {
            CHECK(std::isinf(swap.cluster_distance_sq(a, b, c)));
          }
          if (std::isfinite(d_all)) {
            CHECK(swap.before_sq + swap.after_sq == doctest::Approx(d_all).epsilon(1e-12));
          } else {
            CHECK(std::isinf(swap.before_sq + swap.after_sq));
          }
        }
  }
  CHECK(children > 10000);
}

TEST_CASE("the time limit holds inside one long expansion (operator decomposition off)") {
  // Without operator decomposition and with every child at once, one expansion of three clusters
  // enumerates up to 9^9 children (minutes): the limit must still end the search. How closely it
  // is kept is measured by benchmarks/bench_limits.py; here only that it is, within seconds.
  // Three loose clusters side by side on a 14 x 14 grid, each to go 8 cells up: every move of
  // every leader stays on the grid, and no single step reaches the goal.
  Instance in;
  in.grid.nx = in.grid.ny = 14;
  in.problem.airspace = {0, 13, 0, 13};
  for (int j = 0; j < 3; ++j) {
    const double x = 1 + 4 * j;
    const Triangle s{Vec2(x, 1), Vec2(x + 2, 1), Vec2(x, 3)};
    in.problem.clusters.push_back({s, 0.3, 0.03, 0.05, ""});
    for (const Vec2& p : s) {
      in.start.push_back(p);
      in.goal.push_back(p + Vec2(0, 8));
    }
  }
  const StepChecker checker(in.problem);
  REQUIRE(checker.is_valid_configuration(in.start.data()));
  for (const MoveSet set : {MoveSet::Eight, MoveSet::Four}) {
    PlannerSettings s;
    s.moves = set;
    s.operator_decomposition = false;
    s.partial_expansion_window = 1e9;
    s.incumbents = false;
    s.diagnose = false;
    s.time_limit_s = 0.2;
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = plan_astar(checker, in.grid, in.start, in.goal, s);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(elapsed < 2.0);
    CHECK((r.status == PlanStatus::TimeLimit || r.status == PlanStatus::Solved));
    CHECK(std::isfinite(r.stats.lower_bound));
    MESSAGE("moves " << move_count(set) << ": " << to_string(r.status) << " after " << elapsed << " s, "
                     << r.stats.expanded << " expansions");
  }
}
