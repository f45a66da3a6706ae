// The core's tables and errors: every named enum's table, error codes and locations, the field
// lists that drive the bindings (PlanStats, SimResult), and restricting a safety problem.
#include <doctest/doctest.h>

#include <set>
#include <string>

#include "mccd/core/errors.hpp"
#include "mccd/deformation/communication.hpp"
#include "mccd/geometry/convex_polygon.hpp"
#include "mccd/planning/ompl_planner.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"
#include "mccd/sim/sim_result.hpp"

using namespace mccd;

namespace {

// Every enumerator 0..N-1 appears once, in declaration order, with a distinct name that parses back.
template <class E>
void check_table(int expected_size) {
  const auto& items = EnumNames<E>::items;
  REQUIRE(static_cast<int>(items.size()) == expected_size);
  std::set<std::string> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    CAPTURE(items[i].second);
    CHECK(static_cast<std::size_t>(items[i].first) == i);
    CHECK(names.insert(items[i].second).second);
    CHECK(to_string(items[i].first) == items[i].second);
    CHECK(parse_enum<E>(items[i].second) == items[i].first);
  }
}

}  // namespace

TEST_CASE("every named enum's table lists each enumerator once, in order, and parses back") {
  check_table<ErrorCode>(static_cast<int>(ErrorCode::Unspecified) + 1);
  check_table<PlanStatus>(static_cast<int>(PlanStatus::MemoryLimit) + 1);
  check_table<CostKind>(static_cast<int>(CostKind::Sum) + 1);
  check_table<HeuristicKind>(static_cast<int>(HeuristicKind::Max) + 1);
  check_table<DiagnosisReason>(static_cast<int>(DiagnosisReason::Exhausted) + 1);
  check_table<CheckMode>(static_cast<int>(CheckMode::Paper) + 1);
  check_table<ConditionKind>(static_cast<int>(ConditionKind::ClusterPair) + 1);
  check_table<OmplPlanner>(static_cast<int>(OmplPlanner::RrtConnect) + 1);
  check_table<Dim>(static_cast<int>(Dim::Three) + 1);
  CHECK_THROWS_WITH_AS(parse_enum<CostKind>("p44"), "cost must be 'joint' or 'sum', got 'p44'", InvalidInputError);
  try {
    parse_enum<HeuristicKind>("zero", "settings.heuristic");
    FAIL("no exception");
  } catch (const InvalidInputError& e) {
    CHECK(e.code() == ErrorCode::UnknownName);
    CHECK(e.where().field == "settings.heuristic");
  }
}

TEST_CASE("errors carry their code and where the input broke the rule") {
  PointsRM positions(4, 2);
  positions << 0, 0, 10, 0, 0, 10, 2, 2;
  Eigen::MatrixXi nb(1, 3);
  nb << 0, 1, 7;  // UAV 8 of a cluster of 4
  try {
    communication_weights(positions, nb, "c1");
    FAIL("no exception");
  } catch (const InvalidInputError& e) {
    CHECK(e.code() == ErrorCode::NeighbourOutOfRange);
    CHECK(e.where().field == "in_neighbours");
    CHECK(e.where().index == 0);  // the follower's row
    CHECK(e.where().uav == 3);    // UAV 4, the first follower
    CHECK(e.where().cluster == -1);
  }
  try {
    make_convex_polygon({Vec2(0, 0), Vec2(2, 0), Vec2(1, 0.2), Vec2(2, 2), Vec2(0, 2)}, "nfz");
    FAIL("no exception");
  } catch (const InvalidInputError& e) {
    CHECK(e.code() == ErrorCode::PolygonNotConvex);
    CHECK(e.where().field == "vertices");
    CHECK(e.where().index == 2);  // the reflex vertex, in the caller's order
  }
  // The location of a cluster comes from the problem that knows the index.
  SafetyProblem p;
  p.airspace = {0, 10, 0, 10};
  p.clusters = {{{Vec2(1, 1), Vec2(3, 1), Vec2(1, 3)}, 0.5, 0.1, 0.2, "a"},
                {{Vec2(5, 5), Vec2(7, 5), Vec2(5, 7)}, 0.5, -0.1, 0.2, "b"}};
  try {
    p.validate();
    FAIL("no exception");
  } catch (const InvalidInputError& e) {
    CHECK(e.code() == ErrorCode::OutOfRange);
    CHECK(e.where().field == "delta");
    CHECK(e.where().cluster == 1);
  }
  CHECK(NumericalError("x").code() == ErrorCode::Numerical);
  CHECK(NotAvailableError("x").code() == ErrorCode::NotAvailable);
}

TEST_CASE("PlanStats: one field list drives as_dict, the bindings and merge()") {
  int fields = 0;
  PlanStats::visit_fields([&](const char*, auto, StatMerge, const char* doc) {
    ++fields;
    CHECK(std::string(doc).size() > 5);
  });
  CHECK(fields == 15);
  PlanStats a, b;
  a.expanded = 3;
  a.peak_memory_mb = 5;
  a.time_s = 1;
  b.expanded = 4;
  b.configuration_checks = 2;
  b.peak_memory_mb = 2;
  b.time_s = 7;
  a.merge(b);
  CHECK(a.expanded == 7);              // Sum
  CHECK(a.configuration_checks == 2);  // Sum
  CHECK(a.peak_memory_mb == 5);        // Max
  CHECK(a.time_s == 1);                // Keep: the caller's own clock
  // A side search's whole effort goes to the side_* fields, never to the search's own counters.
  PlanStats side;
  side.expanded = 10;
  side.step_checks = 20;
  side.side_expanded = 1;
  side.time_s = 0.5;
  side.peak_memory_mb = 9;
  a.add_side_search(side);
  a.add_side_search(side);
  CHECK(a.expanded == 7);
  CHECK(a.side_expanded == 22);
  CHECK(a.side_step_checks == 40);
  CHECK(a.side_time_s == 1.0);
  CHECK(a.peak_memory_mb == 9);
}

TEST_CASE("SimResult: the array list gives every array's shape") {
  SimResult r;
  r.num_uavs = 7;
  r.num_followers = 1;
  r.num_clusters = 2;
  r.num_steps = 9;
  r.num_samples = 3;
  std::set<std::string> names;
  SimResult::visit_arrays([&](const char* name, auto, const ArrayShape& shape, const char*) {
    CHECK(names.insert(name).second);
    CHECK(shape.rank >= 1);
    CHECK(shape.rank <= 3);
  });
  CHECK(names.size() == 20);
  CHECK(r.size_of(shape_of(Dim::Samples, Dim::Uavs, Dim::Three)) == 63);
  CHECK(r.size_of(shape_of(Dim::StepRows, Dim::Clusters)) == 20);
  CHECK(r.size_of(shape_of(Dim::ClusterBounds)) == 3);
}

TEST_CASE("a safety problem restricted to some clusters keeps their names, the airspace and the NFZs") {
  SafetyProblem p;
  p.airspace = {0, 10, 0, 10};
  p.clusters = {{{Vec2(1, 1), Vec2(3, 1), Vec2(1, 3)}, 0.5, 0.1, 0.2, ""},
                {{Vec2(5, 5), Vec2(7, 5), Vec2(5, 7)}, 0.6, 0.1, 0.2, "b"},
                {{Vec2(1, 6), Vec2(3, 6), Vec2(1, 8)}, 0.7, 0.1, 0.2, "c"}};
  p.nfzs = {make_convex_polygon({Vec2(8, 0), Vec2(9, 0), Vec2(9, 1)}, "nfz")};
  const SafetyProblem sub = p.restricted_to({2, 0});
  REQUIRE(sub.clusters.size() == 2);
  CHECK(sub.clusters[0].name == "c");
  CHECK(sub.clusters[1].name == "cluster 1");  // the unnamed cluster keeps its display name
  CHECK(sub.clusters[0].lambda_min == 0.7);
  CHECK(sub.nfzs.size() == 1);
  CHECK(sub.airspace.xmax == 10);
  CHECK_THROWS_AS(p.restricted_to({3}), InvalidInputError);
}
