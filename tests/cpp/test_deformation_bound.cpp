#include <doctest/doctest.h>

#include <vector>

#include "mccd/geometry/exact_polynomial.hpp"
#include "mccd/safety/deformation_bound.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {

// The condition at one beta in exact rational arithmetic, in the form of the definition
// (Q = D D0^-1; sigma_min(Q) >= c iff s >= 2 c^2 and det^2 - c^2 s + c^4 >= 0; det Q > 0).
bool holds_at(const Triangle& initial, const Triangle& from, const Triangle& to, double lambda_min,
              const Rational& beta) {
  auto at = [&](int l, int axis) { return (1 - beta) * Rational(from[l][axis]) + beta * Rational(to[l][axis]); };
  const Rational a = Rational(initial[1].x()) - Rational(initial[0].x()),
                 b = Rational(initial[2].x()) - Rational(initial[0].x());
  const Rational c0 = Rational(initial[1].y()) - Rational(initial[0].y()),
                 d = Rational(initial[2].y()) - Rational(initial[0].y());
  const Rational det0 = a * d - b * c0;
  const Rational inv[2][2] = {{d / det0, -b / det0}, {-c0 / det0, a / det0}};
  const Rational D[2][2] = {{at(1, 0) - at(0, 0), at(2, 0) - at(0, 0)}, {at(1, 1) - at(0, 1), at(2, 1) - at(0, 1)}};
  Rational Q[2][2];
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < 2; ++k) Q[r][k] = D[r][0] * inv[0][k] + D[r][1] * inv[1][k];
  const Rational det = Q[0][0] * Q[1][1] - Q[0][1] * Q[1][0];
  const Rational s = Q[0][0] * Q[0][0] + Q[0][1] * Q[0][1] + Q[1][0] * Q[1][0] + Q[1][1] * Q[1][1];
  const Rational c = Rational(lambda_min);
  return det > 0 && s >= 2 * c * c && det * det - c * c * s + c * c * c * c >= 0;
}

Triangle scaled(const Triangle& t, double k) { return {t[0], t[0] + k * (t[1] - t[0]), t[0] + k * (t[2] - t[0])}; }

}  // namespace

namespace {
struct GridTrial {
  int valid = 0, invalid = 0;
};
// Steps of paper case 1's cluster on its 10 m grid, shifted by `offset`, checked against the exact
// oracle: every rejection's witness is a proven violation, every acceptance holds at 129 exact betas,
// and the verdict does not depend on the direction or on whether a witness is asked for.
GridTrial grid_trial(const Vec2& offset, std::uint64_t seed, int trials) {
  const Triangle start = translated({Vec2(10, 10), Vec2(40, 30), Vec2(10, 50)}, offset);
  const DeformationBound bound(start, 0.5);
  test::Rng rng(seed);
  GridTrial out;
  for (int trial = 0; trial < trials; ++trial) {
    Triangle from = start, to;
    for (int l = 0; l < 3; ++l) {
      from[l] += 10 * Vec2(std::round(rng.uniform(-1.5, 1.5)), std::round(rng.uniform(-1.5, 1.5)));
      to[l] = from[l] + 10 * Vec2(std::round(rng.uniform(-1.5, 1.5)), std::round(rng.uniform(-1.5, 1.5)));
    }
    const DeformationVerdict v = bound.decide(from.data(), to.data(), true);
    REQUIRE(v.decided);
    CHECK(bound.decide(from.data(), to.data(), false).holds == v.holds);
    CHECK(bound.decide(to.data(), from.data(), true).holds == v.holds);
    if (v.holds) {
      ++out.valid;
      for (int i = 0; i <= 128; ++i) CHECK(holds_at(start, from, to, 0.5, Rational(i) / 128));
    } else {
      ++out.invalid;
      CHECK(v.witness >= 0);
      CHECK(v.witness <= 1);
      CHECK_FALSE(holds_at(start, from, to, 0.5, Rational(v.witness)));
    }
  }
  return out;
}
}  // namespace

TEST_CASE("deformation: grid steps shifted off the grid (rounded coordinates) are decided exactly too") {
  // The shift rounds every coordinate, so the touches become near-touches a few ulps either side:
  // long double and dyadic arithmetic decide them.
  set_decision_stage_counting(true);
  reset_decision_stage_counts();
  const GridTrial t = grid_trial(Vec2(0.1, -73.8356), 5, 1000);
  set_decision_stage_counting(false);
  CHECK(t.valid > 100);
  CHECK(t.invalid > 100);
  CHECK(decision_stage_counts().exact_ends > 5);
  reset_decision_stage_counts();
}

TEST_CASE("deformation: a tangential touch at an end (a double root there) is decided by the exact ends") {
  // From a triangle exactly at the bound, leaving it tangentially: P = det N has a double root at
  // beta = 0, so splitting off one end root is not enough; the exact polynomial is divided by beta^2.
  const Triangle start{Vec2(10, 10), Vec2(40, 30), Vec2(10, 50)};
  const DeformationBound bound(start, 0.5);
  const Triangle from{Vec2(10, 30), Vec2(20, 10), Vec2(30, 30)}, to{Vec2(10, 40), Vec2(10, 20), Vec2(30, 30)};
  set_decision_stage_counting(true);
  reset_decision_stage_counts();
  CHECK(bound.decide(from.data(), to.data(), true).holds);
  CHECK(bound.decide(to.data(), from.data(), false).holds);
  set_decision_stage_counting(false);
  CHECK(decision_stage_counts().exact_ends == 2);
  reset_decision_stage_counts();
}

TEST_CASE("deformation: every verdict is the exact truth, on grid steps full of exact touches") {
  // Paper case 1's cluster on its 10 m grid with lambda_min = 1/2: a leader step of 10 m often
  // halves an edge exactly, so many steps touch the bound.
  set_decision_stage_counting(true);
  reset_decision_stage_counts();
  const GridTrial t = grid_trial(Vec2(0, 0), 3, 1500);
  const int valid = t.valid, invalid = t.invalid;
  set_decision_stage_counting(false);
  const DecisionStageCounts counts = decision_stage_counts();
  reset_decision_stage_counts();
  CHECK(valid > 200);
  CHECK(invalid > 200);
  CHECK(counts.filter > 1000);
  CHECK(counts.exact_ends > 10);  // the touches: decided exactly, not by a tolerance
}

TEST_CASE("deformation: no tolerance below lambda_min, and exact touches at both ends") {
  const Triangle start{Vec2(10, 10), Vec2(40, 30), Vec2(10, 50)};
  const DeformationBound bound(start, 0.5);
  // Exactly at the bound (the edges halved): valid, as a configuration and as a step.
  const Triangle half = scaled(start, 0.5);
  CHECK(bound.decide(half.data(), half.data(), true).holds);
  CHECK(bound.decide(start.data(), half.data(), true).holds);
  CHECK(bound.decide(half.data(), start.data(), true).holds);
  // 1e-7 below it: the old relative tolerance of 1e-6 accepted this; it is a violation at the end.
  const Triangle below = scaled(start, 0.5 * (1 - 1e-7));
  const DeformationVerdict v = bound.decide(start.data(), below.data(), true);
  CHECK_FALSE(v.holds);
  CHECK(v.decided);
  CHECK_FALSE(holds_at(start, start, below, 0.5, Rational(v.witness)));
  CHECK(v.witness > 0.99);
  // lambda_min = 1: the reference configuration and exact translations hold (N = 0 throughout);
  // a rotation by 90 degrees does not (the chord between two rotations shrinks the triangle).
  const DeformationBound rigid(start, 1.0);
  const Triangle moved = translated(start, Vec2(20, -10));
  CHECK(rigid.decide(start.data(), start.data(), true).holds);
  CHECK(rigid.decide(start.data(), moved.data(), true).holds);
  const Triangle turned{Vec2(10, 10), Vec2(-10, 40), Vec2(-30, 10)};
  CHECK(rigid.decide(turned.data(), turned.data(), true).holds);  // a rotation of the start, exactly
  CHECK_FALSE(rigid.decide(start.data(), turned.data(), true).holds);
  // A mirrored start fails at beta = 0.
  const Triangle mirrored{start[0], start[2], start[1]};
  const DeformationVerdict m = bound.decide(mirrored.data(), start.data(), true);
  CHECK_FALSE(m.holds);
  CHECK(m.witness == 0.0);
  // Non-finite input: rejected, undecided.
  Triangle nan_step = start;
  nan_step[1].x() = std::nan("");
  CHECK_FALSE(bound.decide(start.data(), nan_step.data(), true).holds);
  CHECK_FALSE(bound.decide(start.data(), nan_step.data(), true).decided);
}

TEST_CASE("deformation: an interior double touch is decided by the exact roots") {
  // The chord between two rotations shrinks the triangle mid-step: with D0 = 4 I and the leaders'
  // edge matrices [[3, -4], [4, 3]] and [[3, 4], [-4, 3]] (both sigma = 5/4), Q(1/2) = (3/4) I. With
  // lambda_min = 3/4 (exact in doubles) lambda1 touches the bound exactly at beta = 1/2, a double
  // root of both T and P, and is above it elsewhere.
  const Triangle ref{Vec2(0, 0), Vec2(4, 0), Vec2(0, 4)};
  const Triangle plus{Vec2(0, 0), Vec2(3, 4), Vec2(-4, 3)}, minus{Vec2(0, 0), Vec2(3, -4), Vec2(4, 3)};
  set_decision_stage_counting(true);
  reset_decision_stage_counts();
  const DeformationBound touch(ref, 0.75);
  CHECK(touch.decide(plus.data(), minus.data(), true).holds);
  CHECK(decision_stage_counts().exact_roots == 1);
  const DeformationBound above(ref, 0.75 * (1 + 1e-15));  // a hair above the touch: fails at 1/2
  const DeformationVerdict v = above.decide(plus.data(), minus.data(), true);
  CHECK_FALSE(v.holds);
  CHECK(v.witness == doctest::Approx(0.5).epsilon(1e-6));
  set_decision_stage_counting(false);
  reset_decision_stage_counts();
}

TEST_CASE("deformation: underflow never hides a violation (review of issue 26)") {
  // Q = [[c, d], [d, c]] has sigma_min = c - d < c for any d > 0: with d = 1e-170 the products of
  // d underflow, and fma's remainder rounded to 0 once made those doubles look exact.
  for (const double c : {1.0, 0.5})
    for (const double d : {1e-200, 1e-170, 1e-160}) {
      const DeformationBound bound({Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}, c);
      const Triangle config{Vec2(0, 0), Vec2(c, d), Vec2(d, c)};
      const Triangle moved = translated(config, Vec2(2, 3));
      CHECK_FALSE(bound.decide(config.data(), config.data(), true).holds);
      CHECK_FALSE(bound.decide(config.data(), moved.data(), false).holds);
    }
  // An intermediate that underflows (c^2 near the smallest subnormal), then a product by 1e17: the
  // tracked bound's floor must grow with it. sigma_min = x / 1.5 < c.
  const double c = std::sqrt(1.4) * std::ldexp(1.0, -537), x = std::sqrt(3.1) * std::ldexp(1.0, -537);
  const DeformationBound tiny({Vec2(0, 0), Vec2(1.5, 0), Vec2(0, 1)}, c);
  const Triangle config{Vec2(0, 0), Vec2(x, 0), Vec2(0, 1e17)};
  CHECK_FALSE(tiny.decide(config.data(), config.data(), true).holds);
  // The same violation at every scale: a step whose det N is -0.0195 (scale-free) at beta = 1/4.
  for (const int e : {0, -300, -510, -530, -540}) {
    const double s = std::ldexp(1.0, e);
    const Triangle ref{Vec2(0, 0), Vec2(s, 0), Vec2(0, s)};
    const Triangle to{Vec2(0, 0), Vec2(-0.25 * s, -0.5 * s), Vec2(2 * s, -s)};
    const DeformationBound bound(ref, 0.5);
    CHECK_FALSE(bound.decide(ref.data(), to.data(), true).holds);
    CHECK_FALSE(bound.decide(to.data(), ref.data(), false).holds);
  }
}
