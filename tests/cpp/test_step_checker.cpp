#include <doctest/doctest.h>

#include <cmath>

#include "mccd/core/errors.hpp"
#include "mccd/deformation/affine_map.hpp"
#include "mccd/safety/step_checker.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {

const Triangle kUnit{Vec2(0, 0), Vec2(2, 0), Vec2(0, 2)};

SafetyProblem problem(std::vector<Triangle> initial, std::vector<std::vector<Vec2>> nfzs, CheckMode mode,
                      double lambda_min = 0.5, double delta = 0.25, double eps = 0.5) {
  SafetyProblem p;
  p.airspace = {-50, 50, -50, 50};
  for (const Triangle& t : initial) p.clusters.push_back({t, lambda_min, delta, eps, ""});
  for (std::size_t o = 0; o < nfzs.size(); ++o) p.nfzs.push_back(make_convex_polygon(nfzs[o], "nfz"));
  p.mode = mode;
  return p;
}

std::vector<Vec2> joint(const std::vector<Triangle>& ts) {
  std::vector<Vec2> out;
  for (const Triangle& t : ts) out.insert(out.end(), t.begin(), t.end());
  return out;
}

// Dense-sampling oracle of the whole step: true when no sample violates any condition.
bool sampled_valid(const SafetyProblem& p, const std::vector<Vec2>& from, const std::vector<Vec2>& to, int n) {
  const int m = static_cast<int>(p.clusters.size());
  for (int s = 0; s < n; ++s) {
    const double b = static_cast<double>(s) / (n - 1);
    std::vector<Triangle> ts(static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j)
      for (int l = 0; l < 3; ++l) ts[j][l] = (1 - b) * from[3 * j + l] + b * to[3 * j + l];
    for (int j = 0; j < m; ++j) {
      const ClusterSafety& c = p.clusters[j];
      const Mat2 Q = affine_map(c.initial_leaders, ts[j]).Q;
      if (Q.determinant() <= 0 || singular_values(Q)[0] < c.lambda_min) return false;
      for (int l = 0; l < 3; ++l)
        if (p.airspace.clearance(ts[j][l]) < 0) return false;
      for (const ConvexPolygon& o : p.nfzs)
        if (convex_polygon_distance(ts[j].data(), 3, o.vertices.data(), static_cast<int>(o.vertices.size())) <
            c.delta + c.eps)
          return false;
      for (int k = j + 1; k < m; ++k) {
        const ClusterSafety& c2 = p.clusters[k];
        if (convex_polygon_distance(ts[j].data(), 3, ts[k].data(), 3) < c.delta + c2.delta + c.eps + c2.eps)
          return false;
      }
    }
  }
  return true;
}

}  // namespace

TEST_CASE("negative control, deformation: a rotation whose lambda1 dips only mid-step") {
  // Linear interpolation between a triangle and its 90-degree rotation shrinks it to
  // lambda1 = sqrt(2)/2 at beta = 1/2 although lambda1 = 1 at both waypoints.
  const Triangle rotated{Vec2(0, 0), Vec2(0, 2), Vec2(-2, 0)};
  for (CheckMode mode : {CheckMode::Certified, CheckMode::Paper}) {
    const StepChecker checker(problem({kUnit}, {}, mode, 0.8, 0.1));
    double witness = -1;
    const bool ok = checker.deformation_ok(0, kUnit.data(), rotated.data(), &witness);
    if (mode == CheckMode::Certified) {
      CHECK_FALSE(ok);
      CHECK(witness > 0.05);
      CHECK(witness < 0.95);
      const Mat2 Q = affine_map(kUnit, test::lerp(kUnit, rotated, witness)).Q;
      CHECK(singular_values(Q)[0] < 0.8);
    } else {
      CHECK(ok);  // the paper's waypoint-only condition misses it
    }
  }
  // Same rotation with lambda_min below sqrt(2)/2 is valid.
  const StepChecker loose(problem({kUnit}, {}, CheckMode::Certified, 0.7, 0.1));
  CHECK(loose.deformation_ok(0, kUnit.data(), rotated.data()));
}

TEST_CASE("negative control, deformation: a fold (mirror) is never valid") {
  const Triangle mirrored{Vec2(0, 0), Vec2(0, 2), Vec2(2, 0)};
  const StepChecker checker(problem({kUnit}, {}, CheckMode::Certified, 0.1, 0.1));
  CHECK_FALSE(checker.deformation_ok(0, kUnit.data(), mirrored.data()));
  CHECK_FALSE(checker.deformation_ok(0, mirrored.data(), mirrored.data()));
}

TEST_CASE("negative control, NFZ: an edge sweeps through a thin wall with no wall vertex inside") {
  // The wall x in [4.9, 5.1], y in [-20, 20]: its vertices are never inside the triangle and no
  // leader is inside the wall at either waypoint.
  const std::vector<Vec2> wall{Vec2(4.9, -20), Vec2(5.1, -20), Vec2(5.1, 20), Vec2(4.9, 20)};
  const Triangle to = translated(kUnit, Vec2(8, 0));
  const StepChecker certified(problem({kUnit}, {wall}, CheckMode::Certified));
  const StepChecker paper(problem({kUnit}, {wall}, CheckMode::Paper));
  double witness = -1;
  CHECK_FALSE(certified.nfz_ok(0, 0, kUnit.data(), to.data(), &witness));
  // First contact: right vertex at x = 2 + 8 beta reaches 4.9 - 0.75.
  CHECK(witness == doctest::Approx((4.9 - 0.75 - 2) / 8).epsilon(1e-6));
  CHECK(paper.nfz_ok(0, 0, kUnit.data(), to.data()));
  const StepCertificate cert = certified.certify_step(kUnit.data(), to.data());
  CHECK_FALSE(cert.valid);
  REQUIRE(cert.first_violation >= 0);
  CHECK(cert.conditions[cert.first_violation].kind == ConditionKind::NoFlyZone);
  CHECK(cert.conditions[cert.first_violation].margin < 0);
}

TEST_CASE("negative control, NFZ: a triangle edge cuts an NFZ at a waypoint, no NFZ vertex inside") {
  const std::vector<Vec2> bar{Vec2(0.8, -1), Vec2(1.0, -1), Vec2(1.0, 5), Vec2(0.8, 5)};
  const Triangle big{Vec2(-3, 0), Vec2(3, 0), Vec2(0, 3)};
  const StepChecker certified(problem({big}, {bar}, CheckMode::Certified));
  const StepChecker paper(problem({big}, {bar}, CheckMode::Paper));
  const std::vector<Vec2> cfg = joint({big});
  CHECK(paper.is_valid_configuration(cfg.data()));
  CHECK_FALSE(certified.is_valid_configuration(cfg.data()));
  // And an NFZ that swallows a whole leader.
  const std::vector<Vec2> blob{Vec2(2.8, -0.5), Vec2(3.5, -0.5), Vec2(3.5, 0.5), Vec2(2.8, 0.5)};
  const StepChecker swallow(problem({big}, {blob}, CheckMode::Paper));
  CHECK(swallow.is_valid_configuration(cfg.data()));
  const StepChecker swallow_certified(problem({big}, {blob}, CheckMode::Certified));
  CHECK_FALSE(swallow_certified.is_valid_configuration(cfg.data()));
}

TEST_CASE("negative control, cluster pair: triangles that come close only mid-step") {
  // A moves right along y in [0, 2]; B moves left along y in [2.5, 4.5]. They are 0.5 apart
  // only while they pass (beta near 1/2), far apart at both waypoints.
  const Triangle a0 = kUnit, a1 = translated(kUnit, Vec2(10, 0));
  const Triangle b0 = translated(kUnit, Vec2(10, 2.5)), b1 = translated(kUnit, Vec2(0, 2.5));
  const std::vector<Vec2> from = joint({a0, b0}), to = joint({a1, b1});
  const StepChecker certified(problem({a0, b0}, {}, CheckMode::Certified));
  const StepChecker paper(problem({a0, b0}, {}, CheckMode::Paper));
  CHECK(paper.is_valid_step(from.data(), to.data()));
  CHECK_FALSE(certified.is_valid_step(from.data(), to.data()));
  double witness = -1;
  CHECK_FALSE(certified.pair_ok(0, 1, from.data(), to.data(), from.data() + 3, to.data() + 3, &witness));
  CHECK(witness > 0.2);
  CHECK(witness < 0.6);
  // Symmetry: the same pair with the clusters swapped.
  const std::vector<Vec2> from_s = joint({b0, a0}), to_s = joint({b1, a1});
  const StepChecker swapped(problem({b0, a0}, {}, CheckMode::Certified));
  CHECK_FALSE(swapped.is_valid_step(from_s.data(), to_s.data()));
  const StepCertificate c1 = certified.certify_step(from.data(), to.data());
  const StepCertificate c2 = swapped.certify_step(from_s.data(), to_s.data());
  CHECK(c1.conditions.back().margin == doctest::Approx(c2.conditions.back().margin).epsilon(1e-9));
  CHECK(c1.conditions.back().margin == doctest::Approx(0.5 - 1.5).epsilon(1e-6));
}

TEST_CASE("airspace: a leader leaving the airspace is caught with the exit beta") {
  const StepChecker checker(problem({kUnit}, {}, CheckMode::Certified));
  const Triangle out = translated(kUnit, Vec2(60, 0));
  double witness = -1;
  CHECK_FALSE(checker.airspace_ok(kUnit.data(), out.data(), &witness));
  CHECK(witness == doctest::Approx(48.0 / 60.0).epsilon(1e-9));
}

TEST_CASE("certified valid steps have no violation at 10,001 samples, rejected ones are real or grazing") {
  test::Rng rng(2024);
  const std::vector<Vec2> wall{Vec2(-2, -3), Vec2(3, -4), Vec2(4, 1), Vec2(-1, 2)};
  int valid = 0, invalid = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Triangle a0{rng.point(-12, -6), rng.point(-12, -6), rng.point(-12, -6)};
    const Triangle b0{rng.point(6, 12), rng.point(6, 12), rng.point(6, 12)};
    if (std::abs(orient(a0[0], a0[1], a0[2])) < 2 || std::abs(orient(b0[0], b0[1], b0[2])) < 2) continue;
    const SafetyProblem p = problem({a0, b0}, {wall}, CheckMode::Certified, 0.3, 0.2, 0.4);
    const StepChecker checker(p);
    std::vector<Vec2> from = joint({a0, b0}), to = from;
    for (Vec2& v : to) v += rng.point(-6, 6);
    if (checker.is_valid_step(from.data(), to.data())) {
      ++valid;
      CHECK(sampled_valid(p, from, to, 10001));
    } else {
      ++invalid;
      const StepCertificate cert = checker.certify_step(from.data(), to.data());
      REQUIRE(cert.first_violation >= 0);
      const ConditionResult& v = cert.conditions[cert.first_violation];
      // A rejection is either a real violation (negative margin) or undecided grazing.
      CHECK((v.margin < 0 || !v.decided));
    }
  }
  CHECK(valid > 40);
  CHECK(invalid > 40);
}

TEST_CASE("step checker rejects a bad problem") {
  SafetyProblem p = problem({kUnit}, {}, CheckMode::Certified);
  p.clusters[0].delta = 0;
  CHECK_THROWS_WITH_AS(StepChecker{p}, doctest::Contains("delta must be > 0"), InvalidInputError);
  p = problem({kUnit}, {}, CheckMode::Certified);
  p.airspace.xmax = -100;
  CHECK_THROWS_AS(StepChecker{p}, InvalidInputError);
  CHECK_THROWS_AS(parse_enum<CheckMode>("sampled"), InvalidInputError);
}

TEST_CASE("issue 12: non-finite intermediates fail closed (tiny reference triangle, huge NFZ)") {
  // A 1e-80 m reference triangle: Q ~ 1e80, the deformation quartic overflows (inf - inf = NaN).
  SafetyProblem tiny = problem({Triangle{Vec2(0, 0), Vec2(1e-80, 0), Vec2(0, 1e-80)}}, {}, CheckMode::Certified);
  const StepChecker c1(tiny);
  const std::vector<Vec2> a{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}, folded{Vec2(0, 0), Vec2(1, 0), Vec2(0, -1)};
  for (int dir = 0; dir < 2; ++dir) {
    const auto& f = dir == 0 ? a : folded;
    const auto& t = dir == 0 ? folded : a;
    CHECK_FALSE(c1.is_valid_step(f.data(), t.data()));
    const StepCertificate cert = c1.certify_step(f.data(), t.data());
    CHECK_FALSE(cert.valid);
    CHECK(certificate_inconsistency(cert).empty());
  }
  // An NFZ with vertices at +-1e153 that the triangle ends inside.
  SafetyProblem huge = problem({kUnit}, {{Vec2(-1e153, 10), Vec2(1e153, 10), Vec2(1e153, 1e153), Vec2(-1e153, 1e153)}},
                               CheckMode::Certified);
  huge.airspace = {-1e300, 1e300, -1e300, 1e300};
  const StepChecker c2(huge);
  std::vector<Vec2> b = joint({kUnit}), e = b;
  for (Vec2& p : e) p += Vec2(0, 20);
  CHECK_FALSE(c2.is_valid_step(b.data(), e.data()));
  CHECK_FALSE(c2.is_valid_step(e.data(), b.data()));
  const StepCertificate cert = c2.certify_step(b.data(), e.data());
  CHECK_FALSE(cert.valid);
  CHECK(certificate_inconsistency(cert).empty());
}

TEST_CASE("issue 12: NaN positions are never valid") {
  const StepChecker c(problem({kUnit}, {{Vec2(10, 10), Vec2(12, 10), Vec2(12, 12)}}, CheckMode::Certified));
  std::vector<Vec2> f = joint({kUnit}), t = f;
  t[1] = Vec2(std::nan(""), 0);
  CHECK_FALSE(c.is_valid_step(f.data(), t.data()));
  CHECK_FALSE(c.is_valid_step(t.data(), f.data()));
  CHECK_FALSE(c.certify_step(f.data(), t.data()).valid);
}

TEST_CASE("issue 12: a step and its reverse get the same verdict") {
  test::Rng rng(12);
  const StepChecker c(problem({kUnit, kUnit}, {{Vec2(3, 3), Vec2(5, 3), Vec2(5, 5)}}, CheckMode::Certified));
  int valid = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Vec2> f, t;
    // Each cluster translates rigidly (plus a small jitter), so many steps are valid.
    const Vec2 s0(rng.uniform(-3, 3), rng.uniform(-3, 3)), s1(rng.uniform(-3, 3), rng.uniform(-3, 3));
    const Vec2 m0(rng.uniform(-6, 6), rng.uniform(-6, 6)), m1(rng.uniform(-6, 6), rng.uniform(-6, 6));
    for (int p = 0; p < 6; ++p) {
      f.push_back(kUnit[p % 3] + Vec2(p < 3 ? -4 : 4, 0) + (p < 3 ? s0 : s1));
      t.push_back(f.back() + (p < 3 ? m0 : m1) + Vec2(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)));
    }
    const bool fwd = c.is_valid_step(f.data(), t.data());
    CHECK(fwd == c.is_valid_step(t.data(), f.data()));
    valid += fwd;
    const StepCertificate cf = c.certify_step(f.data(), t.data()), cb = c.certify_step(t.data(), f.data());
    CHECK(cf.valid == cb.valid);
    CHECK((!cf.valid || fwd));  // the certificate never accepts what the predicate rejects
    CHECK(certificate_inconsistency(cf).empty());
  }
  CHECK(valid > 10);
}
