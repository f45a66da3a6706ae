#include <doctest/doctest.h>

#include <cmath>

#include "mccd/core/errors.hpp"
#include "mccd/geometry/convex_polygon.hpp"
#include "mccd/geometry/distance.hpp"
#include "mccd/planning/lower_bound.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {
std::vector<Vec2> square(double cx, double cy, double h) {
  return {Vec2(cx - h, cy - h), Vec2(cx + h, cy - h), Vec2(cx + h, cy + h), Vec2(cx - h, cy + h)};
}
}  // namespace

TEST_CASE("shortest path around convex obstacles: closed forms") {
  // No obstacle: the straight line.
  CHECK(shortest_path_avoiding(Vec2(0, 0), Vec2(3, 4), {}) == doctest::Approx(5.0));
  // A square across the line: over two of its corners.
  const double around = std::sqrt(2.0) + 2.0 + std::sqrt(2.0);
  CHECK(shortest_path_avoiding(Vec2(-2, 0), Vec2(2, 0), {square(0, 0, 1)}) == doctest::Approx(around));
  // Touching the square's top edge is allowed (only the interior is avoided).
  CHECK(shortest_path_avoiding(Vec2(-2, 1), Vec2(2, 1), {square(0, 0, 1)}) == doctest::Approx(4.0));
  // Two squares sharing an edge act as their union, the box [-1, 1] x [-0.5, 0.5]: over its corners.
  CHECK(shortest_path_avoiding(Vec2(-2, 0), Vec2(2, 0), {square(-0.5, 0, 0.5), square(0.5, 0, 0.5)}) ==
        doctest::Approx(2 * std::hypot(1.0, 0.5) + 2.0).epsilon(1e-12));
  // A goal enclosed by obstacles is unreachable.
  const std::vector<std::vector<Vec2>> ring{{Vec2(-3, -3), Vec2(3, -3), Vec2(3, -2), Vec2(-3, -2)},
                                            {Vec2(-3, 2), Vec2(3, 2), Vec2(3, 3), Vec2(-3, 3)},
                                            {Vec2(-3, -3), Vec2(-2, -3), Vec2(-2, 3), Vec2(-3, 3)},
                                            {Vec2(2, -3), Vec2(3, -3), Vec2(3, 3), Vec2(2, 3)}};
  CHECK(std::isinf(shortest_path_avoiding(Vec2(0, 0), Vec2(10, 0), ring)));
}

TEST_CASE("inscribed offset: every vertex at exactly r from the NFZ, convex and counter-clockwise") {
  const ConvexPolygon nfz = make_convex_polygon({Vec2(0, 0), Vec2(4, 0), Vec2(5, 3), Vec2(1, 2)});
  const std::vector<Vec2> c = inscribed_offset(nfz, 0.75);
  REQUIRE(c.size() == 8);
  for (const Vec2& p : c) CHECK(convex_polygon_distance(&p, 1, nfz.vertices.data(), 4) == doctest::Approx(0.75));
  const ConvexPolygon as_polygon = make_convex_polygon(c);  // throws unless convex
  CHECK(as_polygon.vertices.size() == 8);
}

TEST_CASE("plan lower bounds: straight line below obstacle-aware, joint and sum, bad input") {
  SafetyProblem p;
  p.airspace = {-20, 20, -20, 20};
  p.clusters.push_back({Triangle{Vec2(-10, -1), Vec2(-8, -1), Vec2(-10, 1)}, 0.5, 0.25, 0.5, ""});
  p.nfzs.push_back(make_convex_polygon(square(0, 0, 2)));
  const std::vector<Vec2> start{Vec2(-10, -1), Vec2(-8, -1), Vec2(-10, 1)};
  std::vector<Vec2> goal;
  for (const Vec2& s : start) goal.push_back(s + Vec2(20, 0));
  const PlanLowerBounds joint = plan_lower_bounds(p, start, goal);
  CHECK(joint.straight_line == doctest::Approx(std::sqrt(3.0) * 20));
  CHECK(joint.obstacle_aware > joint.straight_line + 0.1);  // every leader must go around
  CHECK(joint.best() == joint.obstacle_aware);
  double sq = 0, sum = 0;
  for (double d : joint.leader_distance) {
    CHECK(d > 20.0);
    sq += d * d;
    sum += d;
  }
  CHECK(joint.obstacle_aware <= std::sqrt(sq));
  CHECK(joint.obstacle_aware == doctest::Approx(std::sqrt(sq)).epsilon(1e-11));
  const PlanLowerBounds summed = plan_lower_bounds(p, start, goal, true);
  CHECK(summed.straight_line == doctest::Approx(60.0));
  CHECK(summed.obstacle_aware == doctest::Approx(sum).epsilon(1e-11));
  CHECK_THROWS_AS(plan_lower_bounds(p, start, {}), InvalidInputError);
  std::vector<Vec2> bad = goal;
  bad[1].x() = NAN;
  CHECK_THROWS_AS(plan_lower_bounds(p, start, bad), InvalidInputError);
}
