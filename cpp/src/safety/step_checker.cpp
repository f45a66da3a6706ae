#include "mccd/safety/step_checker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mccd/core/errors.hpp"
#include "mccd/deformation/affine_map.hpp"
#include "mccd/geometry/distance.hpp"
#include "mccd/geometry/moving_segment.hpp"
#include "mccd/safety/certified_minimum.hpp"

namespace mccd {

namespace {

constexpr double kMarginTolerance = 1e-7;
// The margins are slacks evaluated in floating point: a few dozen roundings of values of magnitude
// at most `scale` (coordinates, the clearance, Q's entries). margin_lower is lowered by this many
// units of 2^-53 of that scale so that it stays below the exact slack; the adversarial suite
// checks it against exact arithmetic (tests/python/certifier_oracle.py, margin_errors).
constexpr double kMarginRoundingUlps = 64.0;

double max_abs_coordinate(const Vec2* points, int count) {
  double m = 0;
  for (int i = 0; i < count; ++i) m = std::max({m, std::abs(points[i].x()), std::abs(points[i].y())});
  return m;
}

void swept_box(const Vec2* from3, const Vec2* to3, Vec2& lo, Vec2& hi) {
  lo = from3[0].cwiseMin(to3[0]);
  hi = from3[0].cwiseMax(to3[0]);
  for (int l = 1; l < 3; ++l) {
    lo = lo.cwiseMin(from3[l]).cwiseMin(to3[l]);
    hi = hi.cwiseMax(from3[l]).cwiseMax(to3[l]);
  }
}

// True when the boxes are proven at least r apart (false for any non-finite corner).
bool boxes_apart(const Vec2& lo1, const Vec2& hi1, const Vec2& lo2, const Vec2& hi2, double r) {
  if (!(lo1.allFinite() && hi1.allFinite() && lo2.allFinite() && hi2.allFinite())) return false;
  const Vec2 gap = (lo2 - hi1).cwiseMax(lo1 - hi2).cwiseMax(Vec2::Zero());
  if (norm_at_least(gap, r, false)) return true;
  if (gap.x() < 0.5 * r && gap.y() < 0.5 * r) return false;  // |gap| < 0.71 r: no touch (overlaps land here)
  // A gap within rounding of r may be an exact touch: it counts as one when its differences were exact.
  bool exact = true;
  for (int a = 0; a < 2; ++a) {
    difference(lo2[a], hi1[a], &exact);
    difference(lo1[a], hi2[a], &exact);
  }
  return exact && norm_at_least(gap, r, true);
}

// Lexicographic order of two point lists: true when b < a. Steps are certified in the order
// where from <= to, so a step and its reverse get the same verdict (docs/safety.md#direction).
bool precedes(const Vec2* b, const Vec2* a, int n) {
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 2; ++d)
      if (b[i][d] != a[i][d]) return b[i][d] < a[i][d];
  return false;
}

Mat2 jacobian(const Vec2* p3, const Mat2& D0_inv) {
  Mat2 D;
  D.col(0) = p3[1] - p3[0];
  D.col(1) = p3[2] - p3[0];
  return D * D0_inv;
}

// sigma_min with the sign of det Q: continuous along a step and Lipschitz with ||dQ||_2.
double signed_sigma_min(const Mat2& Q) {
  const double s = singular_values(Q)[0];
  return Q.determinant() < 0 ? -s : s;
}

Triangle triangle_at(const Vec2* from3, const Vec2* to3, double beta) {
  return {from3[0] + beta * (to3[0] - from3[0]), from3[1] + beta * (to3[1] - from3[1]),
          from3[2] + beta * (to3[2] - from3[2])};
}

// True when p lies in the closed triangle t (either orientation).
bool in_closed_triangle(const Vec2& p, const Triangle& t) {
  const double a = orient(t[0], t[1], p), b = orient(t[1], t[2], p), c = orient(t[2], t[0], p);
  return (a >= 0 && b >= 0 && c >= 0) || (a <= 0 && b <= 0 && c <= 0);
}

double point_triangle_distance(const Vec2& p, const Triangle& t) {
  if (in_closed_triangle(p, t)) return 0.0;
  return std::sqrt(std::min({point_segment_distance_sq(p, t[0], t[1]), point_segment_distance_sq(p, t[1], t[2]),
                             point_segment_distance_sq(p, t[2], t[0])}));
}

// Records a failure, keeping the earliest witness.
struct Failure {
  bool failed = false;
  bool decided = true;
  double beta = 2.0;
  void add(double b, bool dec) {
    if (!failed || b < beta) {
      beta = b;
      decided = dec;
    }
    failed = true;
  }
  bool report(double* witness, bool* dec) const {
    if (!failed) return true;
    if (witness != nullptr) *witness = beta;
    if (dec != nullptr) *dec = decided;
    return false;
  }
};

// Both endpoints of every vertex-edge pair of two moving convex polygons, as moving segments in
// the vertex's frame. Returns false at the first failure unless `exhaustive`.
bool moving_pairs_clear(const Vec2* pa0, const Vec2* pa1, int na, const Vec2* pb0, const Vec2* pb1, int nb, double r,
                        bool exhaustive, Failure& fail) {
  for (int i = 0; i < na; ++i) {
    for (int k = 0; k < nb; ++k) {
      const int k2 = (k + 1) % nb;
      // Both ends in the vertex's frame, each from its own configuration (one rounding each).
      const ClearanceCertificate c = moving_segment_clears_origin_ends(
          pb0[k] - pa0[i], pb1[k] - pa1[i], pb0[k2] - pa0[i], pb1[k2] - pa1[i], r, exhaustive);
      if (!c.holds) {
        fail.add(c.witness, c.decided);
        if (!exhaustive) return false;
      }
    }
  }
  return !fail.failed;
}

// The certified distance test between two convex polygons whose vertices move linearly:
// distance >= r for every beta iff they are disjoint at beta = 0 and every vertex-edge pair
// (both ways) keeps distance >= r. Disjoint convex polygons attain their distance at such a
// pair, and the distance is continuous in beta, so a dip below r shows up in some pair first.
bool moving_polygons_clear(const Vec2* pa0, const Vec2* pa1, int na, const Vec2* pb0, const Vec2* pb1, int nb, double r,
                           bool exhaustive, Failure& fail) {
  if (convex_polygons_overlap(pa0, na, pb0, nb)) {
    fail.add(0.0, true);
    if (!exhaustive) return false;
  }
  if (!moving_pairs_clear(pa0, pa1, na, pb0, pb1, nb, r, exhaustive, fail) && !exhaustive) return false;
  moving_pairs_clear(pb0, pb1, nb, pa0, pa1, na, r, exhaustive, fail);
  return !fail.failed;
}

// First beta at which a linearly moving point leaves the airspace, or -1.
double airspace_exit(const Airspace& box, const Vec2& p0, const Vec2& p1) {
  if (!(box.clearance(p0) >= 0)) return 0.0;  // NaN: not inside
  if (box.clearance(p1) >= 0) return -1.0;
  if (!std::isfinite(box.clearance(p1))) return 1.0;
  // p0 inside, p1 outside: the first wall crossing.
  double beta = 1.0;
  const Vec2 u = p1 - p0;
  const double lo[2] = {box.xmin, box.ymin}, hi[2] = {box.xmax, box.ymax};
  for (int a = 0; a < 2; ++a) {
    if (p1[a] < lo[a]) beta = std::min(beta, (lo[a] - p0[a]) / u[a]);
    if (p1[a] > hi[a]) beta = std::min(beta, (hi[a] - p0[a]) / u[a]);
  }
  // Step just past the wall so the witness is outside.
  while (beta < 1.0 && box.clearance(p0 + beta * u) >= 0) beta = std::min(1.0, beta + 1e-12);
  return std::isfinite(beta) ? beta : 1.0;
}

// Whether two moving convex polygons keep distance >= r for every beta: the certified test of
// the verdicts (swept boxes first), at a clearance chosen by the caller. On failure *witness is a
// beta of a failing sub-interval (the first one met, not necessarily the earliest).
bool polygons_keep_clearance(const Vec2* pa0, const Vec2* pa1, int na, const Vec2* pb0, const Vec2* pb1, int nb,
                             double r, double* witness) {
  Vec2 lo1 = pa0[0], hi1 = pa0[0], lo2 = pb0[0], hi2 = pb0[0];
  for (int i = 0; i < na; ++i) {
    lo1 = lo1.cwiseMin(pa0[i]).cwiseMin(pa1[i]);
    hi1 = hi1.cwiseMax(pa0[i]).cwiseMax(pa1[i]);
  }
  for (int i = 0; i < nb; ++i) {
    lo2 = lo2.cwiseMin(pb0[i]).cwiseMin(pb1[i]);
    hi2 = hi2.cwiseMax(pb0[i]).cwiseMax(pb1[i]);
  }
  if (boxes_apart(lo1, hi1, lo2, hi2, r)) return true;
  Failure fail;
  moving_polygons_clear(pa0, pa1, na, pb0, pb1, nb, r, false, fail);
  if (fail.failed && witness != nullptr) *witness = fail.beta;
  return !fail.failed;
}

// The margin of a clearance condition, slack(beta) = distance(beta) - r, by bisection on the
// clearance tested with the certified test itself: the largest clearance proven to hold is a
// lower bound on the smallest distance, as sound as a verdict (the Lipschitz search it replaces
// needed up to 10^5 distance evaluations per condition, ~1000x the verdict's time). Every failing
// test's witness is evaluated, so `value` is a distance actually reached (an upper bound on the
// minimum). `holds_at_r`: the verdict at r itself, already known.
template <class Slack, class Keeps>
MinimumBound clearance_margin(const Slack& slack, const Keeps& keeps, double r, bool holds_at_r, double tolerance) {
  MinimumBound best;
  const double s0 = slack(0.0), s1 = slack(1.0);
  best.value = s0 <= s1 ? s0 : s1;
  best.argmin = s0 <= s1 ? 0.0 : 1.0;
  // distance >= 0 always; the verdict proved distance >= r when it held.
  double lo = holds_at_r ? r : 0.0, hi = best.value + r;
  for (int it = 0; it < 80 && hi - lo > tolerance * (1.0 + hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    double witness = -1.0;
    if (keeps(mid, &witness)) {
      lo = mid;
      continue;
    }
    hi = mid;
    if (witness >= 0.0 && witness <= 1.0) {
      const double v = slack(witness);
      if (v < best.value) {
        best.value = v;
        best.argmin = witness;
      }
      hi = std::min(hi, std::max(lo, v + r));
    }
  }
  best.lower = std::min(lo - r, best.value);
  return best;
}

}  // namespace

StepChecker::StepChecker(SafetyProblem problem) : problem_(std::move(problem)) {
  problem_.validate();
  clusters_.reserve(problem_.clusters.size());
  deformation_.reserve(problem_.clusters.size());
  for (const ClusterSafety& c : problem_.clusters) {
    ClusterData d;
    d.D0_inv = edge_matrix(c.initial_leaders).inverse();
    d.c = c.lambda_min;
    d.nfz_clearance = c.delta + c.eps;
    clusters_.push_back(d);
    deformation_.emplace_back(c.initial_leaders, c.lambda_min);
  }
}

double StepChecker::pair_clearance(int j1, int j2) const {
  const ClusterSafety& a = problem_.clusters[static_cast<std::size_t>(j1)];
  const ClusterSafety& b = problem_.clusters[static_cast<std::size_t>(j2)];
  return a.delta + b.delta + a.eps + b.eps;
}

bool StepChecker::airspace_ok(const Vec2* from3, const Vec2* to3, double* witness) const {
  double first = 2.0;
  for (int l = 0; l < 3; ++l) {
    const double b = airspace_exit(problem_.airspace, from3[l], to3[l]);
    if (b >= 0) first = std::min(first, b);
  }
  if (first > 1.0) return true;
  if (witness != nullptr) *witness = first;
  return false;
}

bool StepChecker::deformation_ok(int j, const Vec2* from3, const Vec2* to3, double* witness, bool* decided) const {
  const ClusterData& cd = clusters_[static_cast<std::size_t>(j)];
  if (decided != nullptr) *decided = true;
  if (problem_.mode == CheckMode::Paper) {
    if (precedes(to3, from3, 3)) {  // canonical direction; map the witness back
      const bool ok = deformation_ok(j, to3, from3, witness, decided);
      if (!ok && witness != nullptr) *witness = 1.0 - *witness;
      return ok;
    }
    const Mat2 Q0 = jacobian(from3, cd.D0_inv);
    const Mat2 Q1 = jacobian(to3, cd.D0_inv);
    double w = -1;
    if (!(Q0.determinant() > 0) || !(singular_values(Q0)[0] >= cd.c))
      w = 0.0;
    else if (!(Q1.determinant() > 0) || !(singular_values(Q1)[0] >= cd.c))
      w = 1.0;
    if (w < 0) return true;
    if (witness != nullptr) *witness = w;
    return false;
  }
  // Exact whichever stage decides (deformation_bound.hpp), so no canonical direction is needed.
  const DeformationVerdict v = deformation_[static_cast<std::size_t>(j)].decide(from3, to3, witness != nullptr);
  if (v.holds) return true;
  if (witness != nullptr) *witness = v.witness;
  if (decided != nullptr) *decided = v.decided;
  return false;
}

bool StepChecker::nfz_ok(int j, int nfz, const Vec2* from3, const Vec2* to3, double* witness, bool* decided) const {
  if (precedes(to3, from3, 3)) {  // canonical direction; map the witness back
    const bool ok = nfz_ok(j, nfz, to3, from3, witness, decided);
    if (!ok && witness != nullptr) *witness = 1.0 - *witness;
    return ok;
  }
  const ClusterData& cd = clusters_[static_cast<std::size_t>(j)];
  const ConvexPolygon& poly = problem_.nfzs[static_cast<std::size_t>(nfz)];
  const int k = static_cast<int>(poly.vertices.size());
  const Vec2* q = poly.vertices.data();
  if (decided != nullptr) *decided = true;
  if (problem_.mode == CheckMode::Paper) {
    // P30: no NFZ vertex in the (closed) leading triangle, at the two waypoints only.
    for (int w = 0; w < 2; ++w) {
      const Triangle t = w == 0 ? Triangle{from3[0], from3[1], from3[2]} : Triangle{to3[0], to3[1], to3[2]};
      for (int i = 0; i < k; ++i)
        if (in_closed_triangle(q[i], t)) {
          if (witness != nullptr) *witness = w;
          return false;
        }
    }
    return true;
  }
  const double r = cd.nfz_clearance;
  Vec2 lo, hi;
  swept_box(from3, to3, lo, hi);
  if (boxes_apart(lo, hi, poly.lower, poly.upper, r)) return true;
  Failure fail;
  moving_polygons_clear(from3, to3, 3, q, q, k, r, witness != nullptr, fail);
  return fail.report(witness, decided);
}

bool StepChecker::pair_ok(int j1, int j2, const Vec2* from1, const Vec2* to1, const Vec2* from2, const Vec2* to2,
                          double* witness, bool* decided) const {
  // Canonical direction over both clusters' points; map the witness back.
  if (precedes(to1, from1, 3) || (!precedes(from1, to1, 3) && precedes(to2, from2, 3))) {
    const bool ok = pair_ok(j1, j2, to1, from1, to2, from2, witness, decided);
    if (!ok && witness != nullptr) *witness = 1.0 - *witness;
    return ok;
  }
  const double r = pair_clearance(j1, j2);
  if (decided != nullptr) *decided = true;
  if (problem_.mode == CheckMode::Paper) {
    // P29 (privacy, for the leaders: followers stay inside their own triangle) and P39 (leader
    // separation), at the two waypoints only.
    for (int w = 0; w < 2; ++w) {
      const Vec2* a = w == 0 ? from1 : to1;
      const Vec2* b = w == 0 ? from2 : to2;
      const Triangle ta{a[0], a[1], a[2]}, tb{b[0], b[1], b[2]};
      bool ok = true;
      for (int l = 0; l < 3 && ok; ++l) {
        ok = !in_closed_triangle(b[l], ta) && !in_closed_triangle(a[l], tb);
        for (int l2 = 0; l2 < 3 && ok; ++l2) ok = (a[l] - b[l2]).norm() >= r;  // NaN: not ok
      }
      if (!ok) {
        if (witness != nullptr) *witness = w;
        return false;
      }
    }
    return true;
  }
  Vec2 lo1, hi1, lo2, hi2;
  swept_box(from1, to1, lo1, hi1);
  swept_box(from2, to2, lo2, hi2);
  if (boxes_apart(lo1, hi1, lo2, hi2, r)) return true;
  Failure fail;
  moving_polygons_clear(from1, to1, 3, from2, to2, 3, r, witness != nullptr, fail);
  return fail.report(witness, decided);
}

bool StepChecker::cluster_step_valid(int j, const Vec2* from3, const Vec2* to3) const {
  if (!airspace_ok(from3, to3) || !deformation_ok(j, from3, to3)) return false;
  for (int o = 0; o < num_nfzs(); ++o)
    if (!nfz_ok(j, o, from3, to3)) return false;
  return true;
}

bool StepChecker::is_valid_step(const Vec2* from, const Vec2* to) const {
  const int m = num_clusters();
  for (int j = 0; j < m; ++j)
    if (!cluster_step_valid(j, from + 3 * j, to + 3 * j)) return false;
  for (int j1 = 0; j1 < m; ++j1)
    for (int j2 = j1 + 1; j2 < m; ++j2)
      if (!pair_ok(j1, j2, from + 3 * j1, to + 3 * j1, from + 3 * j2, to + 3 * j2)) return false;
  return true;
}

ConditionResult StepChecker::certify_condition(ConditionKind kind, int j, int other, const Vec2* from,
                                               const Vec2* to) const {
  ConditionResult r;
  r.kind = kind;
  r.cluster = j;
  r.other = other;
  const Vec2* f = from + 3 * j;
  const Vec2* t = to + 3 * j;
  double witness = -1;
  bool decided = true;
  switch (kind) {
    case ConditionKind::Airspace:
      r.satisfied = airspace_ok(f, t, &witness);
      r.description = problem_.cluster_name(j) + ": leaders inside the airspace";
      break;
    case ConditionKind::Deformation:
      r.satisfied = deformation_ok(j, f, t, &witness, &decided);
      r.description =
          problem_.cluster_name(j) + ": deformation bound lambda1 >= " + fmt(problem_.clusters[j].lambda_min);
      break;
    case ConditionKind::NoFlyZone:
      r.satisfied = nfz_ok(j, other, f, t, &witness, &decided);
      r.description = problem_.cluster_name(j) + " vs nfz " + std::to_string(other + 1) +
                      ": clearance >= " + fmt(clusters_[j].nfz_clearance) + " m";
      break;
    case ConditionKind::ClusterPair:
      r.satisfied = pair_ok(j, other, f, t, from + 3 * other, to + 3 * other, &witness, &decided);
      r.description = problem_.cluster_name(j) + " vs " + problem_.cluster_name(other) +
                      ": clearance >= " + fmt(pair_clearance(j, other)) + " m";
      break;
  }
  if (!r.satisfied) {
    r.violation_beta = witness;
    r.decided = decided;
    if (!decided) r.description += " (undecided: not proven within the rounding error bound)";
  }
  const double rounding = fill_margins(r, from, to);
  // Verdict and margins must agree, failing closed: a condition proven satisfied whose margin
  // search finds a slack below 0 by more than the margins' own rounding (or a non-finite one) is
  // not trusted. Within that rounding the proof stands (an exact touch: slack 0 evaluated as
  // -1e-16): the slack is proven >= 0, so 0 is a proven lower bound and the margin is shown as
  // at least 0. A rejected condition's lower bound is at most 0 (true for a violation, and still a
  // lower bound when undecided).
  if (r.satisfied && !(r.margin >= -rounding && std::isfinite(r.margin) && std::isfinite(r.margin_lower))) {
    r.satisfied = false;
    r.decided = false;
    r.violation_beta = std::clamp(r.beta_at_min, 0.0, 1.0);
    r.description += " (undecided: the margin search found slack < 0)";
  }
  if (r.satisfied) {
    r.margin = std::max(r.margin, 0.0);
    r.margin_lower = std::clamp(r.margin_lower, 0.0, r.margin);
  } else if (!(r.margin_lower <= 0)) {
    r.margin_lower = 0.0;
  }
  return r;
}

double StepChecker::fill_margins(ConditionResult& r, const Vec2* from, const Vec2* to) const {
  const int j = r.cluster;
  const Vec2* f = from + 3 * j;
  const Vec2* t = to + 3 * j;
  const bool paper = problem_.mode == CheckMode::Paper;
  // The magnitude the slack is computed from (kMarginRoundingUlps), set per kind below.
  double scale = 1.0 + std::max(max_abs_coordinate(f, 3), max_abs_coordinate(t, 3));
  auto set_exact = [&r](double v0, double v1) {
    r.margin = r.margin_lower = std::min(v0, v1);
    r.beta_at_min = v0 <= v1 ? 0.0 : 1.0;
  };
  auto set_bound = [&r](const MinimumBound& mb) {
    r.margin = mb.value;
    r.margin_lower = mb.lower;
    r.beta_at_min = mb.argmin;
  };
  switch (r.kind) {
    case ConditionKind::Airspace: {
      // The clearance of a linearly moving point is concave in beta: its minimum is at an end.
      double v0 = INFINITY, v1 = INFINITY;
      for (int l = 0; l < 3; ++l) {
        v0 = std::min(v0, problem_.airspace.clearance(f[l]));
        v1 = std::min(v1, problem_.airspace.clearance(t[l]));
      }
      set_exact(v0, v1);
      break;
    }
    case ConditionKind::Deformation: {
      const ClusterData& cd = clusters_[j];
      const Mat2 Q0 = jacobian(f, cd.D0_inv), E = jacobian(t, cd.D0_inv) - Q0;
      // Q = (leader differences) D0^-1: its entries carry the coordinates' rounding times |D0^-1|,
      // and sigma_min that of |Q| (singular_values has no cancellation beyond it). Scale-free (no
      // "1 +" on the coordinates): a tiny triangle must not get a large allowance.
      const double coordinates = std::max(max_abs_coordinate(f, 3), max_abs_coordinate(t, 3));
      scale = 1.0 + 8.0 * coordinates * cd.D0_inv.cwiseAbs().maxCoeff() + Q0.cwiseAbs().sum() + E.cwiseAbs().sum();
      auto g = [&](double b) { return signed_sigma_min(Q0 + b * E) - cd.c; };
      if (paper)
        set_exact(g(0.0), g(1.0));
      else
        set_bound(certified_minimum(g, singular_values(E)[1], kMarginTolerance));
      break;
    }
    case ConditionKind::NoFlyZone: {
      const ConvexPolygon& poly = problem_.nfzs[static_cast<std::size_t>(r.other)];
      const int k = static_cast<int>(poly.vertices.size());
      if (paper) {
        auto vertex_slack = [&](double b) {
          const Triangle tri = triangle_at(f, t, b);
          double v = INFINITY;
          for (const Vec2& q : poly.vertices) v = std::min(v, point_triangle_distance(q, tri));
          return v;
        };
        set_exact(vertex_slack(0.0), vertex_slack(1.0));
        break;
      }
      const double clearance = clusters_[j].nfz_clearance;
      scale = std::max(scale, 1.0 + max_abs_coordinate(poly.vertices.data(), k)) + clearance;
      auto g = [&](double b) {
        const Triangle tri = triangle_at(f, t, b);
        return convex_polygon_distance(tri.data(), 3, poly.vertices.data(), k) - clearance;
      };
      const Vec2* q = poly.vertices.data();
      auto keeps = [&](double rr, double* w) { return polygons_keep_clearance(f, t, 3, q, q, k, rr, w); };
      set_bound(clearance_margin(g, keeps, clearance, r.satisfied, kMarginTolerance));
      break;
    }
    case ConditionKind::ClusterPair: {
      const Vec2* f2 = from + 3 * r.other;
      const Vec2* t2 = to + 3 * r.other;
      const double clearance = pair_clearance(j, r.other);
      scale = std::max({scale, 1.0 + max_abs_coordinate(f2, 3), 1.0 + max_abs_coordinate(t2, 3)}) + clearance;
      if (paper) {
        auto slack = [&](double b) {
          const Triangle ta = triangle_at(f, t, b), tb = triangle_at(f2, t2, b);
          double v = INFINITY;
          for (int l = 0; l < 3; ++l) {
            v = std::min({v, point_triangle_distance(tb[l], ta), point_triangle_distance(ta[l], tb)});
            for (int l2 = 0; l2 < 3; ++l2) v = std::min(v, (ta[l] - tb[l2]).norm() - clearance);
          }
          return v;
        };
        set_exact(slack(0.0), slack(1.0));
        break;
      }
      auto g = [&](double b) {
        const Triangle ta = triangle_at(f, t, b), tb = triangle_at(f2, t2, b);
        return convex_polygon_distance(ta.data(), 3, tb.data(), 3) - clearance;
      };
      auto keeps = [&](double rr, double* w) { return polygons_keep_clearance(f, t, 3, f2, t2, 3, rr, w); };
      set_bound(clearance_margin(g, keeps, clearance, r.satisfied, kMarginTolerance));
      break;
    }
  }
  const double rounding = kMarginRoundingUlps * std::numeric_limits<double>::epsilon() / 2 * scale;
  r.margin_lower -= rounding;
  return rounding;
}

StepCertificate StepChecker::certify_step(const Vec2* from, const Vec2* to) const {
  const int m = num_clusters();
  if (precedes(to, from, 3 * m)) {  // canonical direction: certify the reverse step, map beta back
    StepCertificate cert = certify_step(to, from);
    for (ConditionResult& c : cert.conditions) {
      c.beta_at_min = 1.0 - c.beta_at_min;
      if (!c.satisfied) c.violation_beta = 1.0 - c.violation_beta;
    }
    cert.first_violation = -1;
    for (std::size_t i = 0; i < cert.conditions.size(); ++i) {
      const ConditionResult& c = cert.conditions[i];
      if (!c.satisfied &&
          (cert.first_violation < 0 || c.violation_beta < cert.conditions[cert.first_violation].violation_beta))
        cert.first_violation = static_cast<int>(i);
    }
    return cert;
  }
  StepCertificate cert;
  for (int j = 0; j < m; ++j) {
    cert.conditions.push_back(certify_condition(ConditionKind::Airspace, j, -1, from, to));
    cert.conditions.push_back(certify_condition(ConditionKind::Deformation, j, -1, from, to));
  }
  for (int j = 0; j < m; ++j)
    for (int o = 0; o < num_nfzs(); ++o)
      cert.conditions.push_back(certify_condition(ConditionKind::NoFlyZone, j, o, from, to));
  for (int j1 = 0; j1 < m; ++j1)
    for (int j2 = j1 + 1; j2 < m; ++j2)
      cert.conditions.push_back(certify_condition(ConditionKind::ClusterPair, j1, j2, from, to));
  for (std::size_t i = 0; i < cert.conditions.size(); ++i) {
    const ConditionResult& c = cert.conditions[i];
    if (c.satisfied) continue;
    cert.valid = false;
    if (cert.first_violation < 0 || c.violation_beta < cert.conditions[cert.first_violation].violation_beta)
      cert.first_violation = static_cast<int>(i);
  }
  return cert;
}

}  // namespace mccd

namespace mccd {

std::string certificate_inconsistency(const StepCertificate& cert) {
  bool all_satisfied = true;
  for (const ConditionResult& c : cert.conditions) {
    all_satisfied = all_satisfied && c.satisfied;
    if (c.satisfied) {
      if (!c.decided) return c.description + ": satisfied but marked undecided";
      if (!(c.margin >= 0) || !std::isfinite(c.margin))
        return c.description + ": satisfied with margin " + fmt(c.margin);
      if (!(c.margin_lower <= c.margin)) return c.description + ": margin_lower above margin";
    } else if (!(c.margin_lower <= 0)) {
      return c.description + ": violated with margin_lower " + fmt(c.margin_lower) + " > 0";
    }
  }
  if (cert.valid != all_satisfied)
    return "valid = " + std::string(cert.valid ? "true" : "false") + " disagrees with the conditions";
  if (cert.valid != (cert.first_violation < 0)) return "first_violation disagrees with valid";
  return {};
}

}  // namespace mccd
