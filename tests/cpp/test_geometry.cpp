#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "mccd/core/errors.hpp"
#include "mccd/geometry/convex_polygon.hpp"
#include "mccd/geometry/distance.hpp"
#include "mccd/geometry/moving_segment.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {
double moving_segment_distance(const Vec2& a0, const Vec2& da, const Vec2& b0, const Vec2& db, double beta) {
  return std::sqrt(point_segment_distance_sq(Vec2::Zero(), a0 + beta * da, b0 + beta * db));
}
}  // namespace

TEST_CASE("convex polygon validation") {
  CHECK_THROWS_AS(make_convex_polygon({Vec2(0, 0), Vec2(1, 0)}, "nfz"), InvalidInputError);
  CHECK_THROWS_WITH_AS(make_convex_polygon({Vec2(0, 0), Vec2(2, 0), Vec2(1, 0.2), Vec2(1, 2)}, "nfz"),
                       doctest::Contains("not convex"), InvalidInputError);
  CHECK_THROWS_WITH_AS(make_convex_polygon({Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}, "nfz"),
                       doctest::Contains("self-intersecting"), InvalidInputError);
  CHECK_THROWS_WITH_AS(make_convex_polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(1, 1)}, "nfz"),
                       doctest::Contains("collinear"), InvalidInputError);
  CHECK_THROWS_WITH_AS(make_convex_polygon({Vec2(0, 0), Vec2(NAN, 0), Vec2(1, 1)}, "nfz"),
                       doctest::Contains("not finite"), InvalidInputError);
  // A pentagram turns the same way at every vertex but winds twice.
  std::vector<Vec2> star;
  for (int i = 0; i < 5; ++i) star.emplace_back(std::cos(i * 4 * M_PI / 5), std::sin(i * 4 * M_PI / 5));
  CHECK_THROWS_WITH_AS(make_convex_polygon(star, "nfz"), doctest::Contains("self-intersecting"), InvalidInputError);
  // Clockwise input is normalised to counter-clockwise.
  const ConvexPolygon p = make_convex_polygon({Vec2(0, 0), Vec2(0, 1), Vec2(1, 1), Vec2(1, 0)}, "nfz");
  CHECK(orient(p.vertices[0], p.vertices[1], p.vertices[2]) > 0);
  CHECK(p.lower == Vec2(0, 0));
  CHECK(p.upper == Vec2(1, 1));
}

TEST_CASE("convex polygon validation: a small polygon far from the origin has an area") {
  // issue 12: the zero-area threshold scaled with coordinate^2 and rejected these valid NFZs.
  const Vec2 far(5e6, 5e6);
  const ConvexPolygon p = make_convex_polygon({far, far + Vec2(3, 0), far + Vec2(3, 3), far + Vec2(0, 3)}, "nfz");
  CHECK(p.vertices.size() == 4);
  const Vec2 farther(1e9, -1e9);
  CHECK_NOTHROW(make_convex_polygon({farther, farther + Vec2(300, 0), farther + Vec2(0, 300)}, "nfz"));
  // Still flat when it is flat relative to its own size.
  CHECK_THROWS_AS(make_convex_polygon({far, far + Vec2(3, 0), far + Vec2(6, 1e-13)}, "nfz"), InvalidInputError);
}

TEST_CASE("convex polygon validation is linear: 100,000 vertices in well under a second") {
  // issue 12: the pairwise edge test made a 100,000-vertex NFZ take more than 120 s.
  constexpr int n = 100000;
  std::vector<Vec2> circle;
  for (int i = 0; i < n; ++i) circle.emplace_back(1000 * std::cos(2 * M_PI * i / n), 1000 * std::sin(2 * M_PI * i / n));
  const auto start = std::chrono::steady_clock::now();
  const ConvexPolygon p = make_convex_polygon(circle, "nfz");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(p.vertices.size() == static_cast<std::size_t>(n));
  CHECK(seconds < 1.0);
  // A large star still winds more than once, a large polygon with one dent is still refused.
  std::vector<Vec2> star;
  for (int i = 0; i < 2001; ++i) star.emplace_back(std::cos(i * 4 * M_PI / 2001), std::sin(i * 4 * M_PI / 2001));
  CHECK_THROWS_WITH_AS(make_convex_polygon(star, "nfz"), doctest::Contains("self-intersecting"), InvalidInputError);
  std::vector<Vec2> dented = circle;
  dented[n / 2] *= 0.5;
  CHECK_THROWS_WITH_AS(make_convex_polygon(dented, "nfz"), doctest::Contains("not convex"), InvalidInputError);
}

TEST_CASE("static convex polygon distance") {
  const Vec2 sq[4] = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  const Vec2 tri[3] = {Vec2(3, 0), Vec2(4, 0), Vec2(3, 1)};
  CHECK(convex_polygon_distance(sq, 4, tri, 3) == doctest::Approx(2.0));
  const Vec2 inside[3] = {Vec2(0.2, 0.2), Vec2(0.4, 0.2), Vec2(0.2, 0.4)};  // contained: no edge crosses
  CHECK(convex_polygon_distance(sq, 4, inside, 3) == 0.0);
  const Vec2 cross_tri[3] = {Vec2(0.5, -1), Vec2(0.6, 2), Vec2(0.4, 2)};  // crosses, no vertex inside
  CHECK(convex_polygon_distance(sq, 4, cross_tri, 3) == 0.0);
}

TEST_CASE("moving segment clearance: certified verdicts never contradict dense sampling") {
  test::Rng rng(11);
  int proven = 0, refuted = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Vec2 a0 = rng.point(-3, 3), b0 = rng.point(-3, 3), da = rng.point(-4, 4), db = rng.point(-4, 4);
    const double r = rng.uniform(0.1, 1.5);
    const ClearanceCertificate c = moving_segment_clears_origin(a0, da, b0, db, r);
    const double sampled =
        test::sampled_min([&](double b) { return moving_segment_distance(a0, da, b0, db, b); }, 4001);
    if (c.holds) {
      ++proven;
      CHECK(sampled >= r - 1e-12);
    } else {
      ++refuted;
      // The witness is the earliest failure located to 1e-9 in beta: at or just before the
      // distance drops below r.
      if (c.decided) CHECK(moving_segment_distance(a0, da, b0, db, c.witness) < r + 1e-7);
    }
  }
  CHECK(proven > 500);
  CHECK(refuted > 500);
}

TEST_CASE("moving segment: a sweep through the origin between samples is caught") {
  // The segment [(-1, y), (1, y)] with y going from 5 to -5 crosses the origin at beta = 0.5
  // and is at distance >= r everywhere except on a window of width 2 r / 10 around it.
  const double r = 0.01;
  const ClearanceCertificate c = moving_segment_clears_origin(Vec2(-1, 5), Vec2(0, -10), Vec2(1, 5), Vec2(0, -10), r);
  CHECK_FALSE(c.holds);
  CHECK(c.decided);
  CHECK(std::abs(c.witness - 0.5) < 0.002);
  // Far away: the bounding box accepts at once.
  CHECK(moving_segment_clears_origin(Vec2(10, 10), Vec2(1, 0), Vec2(11, 10), Vec2(1, 0), 1.0).holds);
}

TEST_CASE("moving segment: a clearance whose square underflows is not waved through (review of issue 26)") {
  // The origin projects inside the segment [(1, 0), (-1e30, 1e-140)] at distance ~1e-170 < r = 1e-163;
  // r * r underflows to 0, which once made the bounding-box test accept any gap (0 >= 0).
  const Vec2 a(1, 0), b(-1e30, 1e-140);
  CHECK_FALSE(moving_segment_clears_origin_ends(a, a, b, b, 1e-163).holds);
  // norm_at_least decides an exact gap exactly (a grid touch is accepted), keeps a margin for a
  // rounded one, and refuses what it cannot square.
  CHECK(norm_at_least(Vec2(3, 4), 5.0, true));
  CHECK_FALSE(norm_at_least(Vec2(3, 4), 5.0, false));  // a rounded gap exactly at 5: not proven
  CHECK(norm_at_least(Vec2(3, 4), 4.999, false));
  CHECK_FALSE(norm_at_least(Vec2(3, 4), std::nextafter(5.0, 6.0), true));
  CHECK_FALSE(norm_at_least(Vec2(0.1, 0.2), std::sqrt(0.05), true));  // squares round: the margin decides
  CHECK_FALSE(norm_at_least(Vec2(0, 0), 1e-163, true));
  CHECK_FALSE(norm_at_least(Vec2(1e160, 0), 1e200, true));
  CHECK(norm_at_least(Vec2(1e200, 0), 1e160, false));
  CHECK_FALSE(norm_at_least(Vec2(std::nan(""), 1), 0.5, true));
  bool exact = true;
  CHECK(difference(40.0, 10.0, &exact) == 30.0);
  CHECK(exact);
  difference(1.0, 1e-30, &exact);
  CHECK_FALSE(exact);
}
