#include "mccd/geometry/moving_segment.hpp"

#include <algorithm>
#include <cmath>

#include "mccd/geometry/distance.hpp"
#include "mccd/geometry/polynomial.hpp"

namespace mccd {

double moving_point_min_distance(const Vec2& a0, const Vec2& da, double* beta_at_min) {
  const double dd = da.squaredNorm();
  const double beta = dd > 0 ? std::clamp(-a0.dot(da) / dd, 0.0, 1.0) : 0.0;
  if (beta_at_min != nullptr) *beta_at_min = beta;
  return (a0 + beta * da).norm();
}

double moving_point_first_within(const Vec2& a0, const Vec2& da, double r) {
  if (moving_point_min_distance(a0, da) >= r) return -1;
  if (a0.squaredNorm() < r * r) return 0;
  // |a0 + beta da|^2 = r^2 has two roots; the smaller one is where the point enters the disc.
  const double qa = da.squaredNorm(), qb = a0.dot(da), qc = a0.squaredNorm() - r * r;
  const double disc = std::max(qb * qb - qa * qc, 0.0);
  const double q = -(qb - std::sqrt(disc));  // qb < 0 here: the point approaches the origin
  const double root = qc / q;                // numerically stable smaller root
  // Nudge just inside so the witness is a proven violation despite round-off in the root.
  double beta = std::clamp(root, 0.0, 1.0);
  for (int i = 0; i < 60 && (a0 + beta * da).squaredNorm() >= r * r; ++i)
    beta = std::min(1.0, beta + 1e-15 + 1e-12 * beta);
  return beta;
}

namespace {

// A linearly moving scalar in the Bernstein basis of degree 1: its values at beta = 0 and 1.
TrackedCoeffs linear(const Tracked& at0, const Tracked& at1) { return {at0, at1, {}, {}, {}}; }

TrackedCoeffs sub(const TrackedCoeffs& a, const TrackedCoeffs& b, int degree) {
  TrackedCoeffs out{};
  for (int i = 0; i <= degree; ++i) out[i] = a[i] - b[i];
  return out;
}
TrackedCoeffs add(const TrackedCoeffs& a, const TrackedCoeffs& b, int degree) {
  TrackedCoeffs out{};
  for (int i = 0; i <= degree; ++i) out[i] = a[i] + b[i];
  return out;
}

const TrackedCoeffs kOnes{{{1, 1}, {1, 1}, {1, 1}, {1, 1}, {1, 1}}};

// A coordinate of a vector computed as one difference of exact inputs (one rounding).
Tracked rounded(double x) { return tracked_input(x); }

}  // namespace

// The filter in front of the tracked test below: the same polynomials in plain doubles, each with
// one a-priori rounding bound from M, the largest |coordinate| of the four end points (the Tracked
// model's bound with every input's magnitude replaced by M: each Bernstein coefficient of a product
// is a weighted average of products, weights summing to 1). Returns false when it cannot decide.
bool filtered_clearance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1, double r, bool want_witness,
                        ClearanceCertificate& out) {
  const double M = std::max(
      {a0.cwiseAbs().maxCoeff(), a1.cwiseAbs().maxCoeff(), b0.cwiseAbs().maxCoeff(), b1.cwiseAbs().maxCoeff()});
  const double r_sq = r * r, M_sq = M * M;
  // Endpoints: |p(beta)|^2 - r^2, Bernstein coefficients |p0|^2, p0.p1, |p1|^2 less r^2.
  const double err_end = rounding_error_bound(2 * M_sq + r_sq);
  SignCertificate first{true, 2.0, true, true};
  for (const Vec2* p : {&a0, &b0}) {
    const Vec2& p0 = *p;
    const Vec2& p1 = p == &a0 ? a1 : b1;
    BernsteinBound d;
    d.degree = 2;
    d.b = {p0.squaredNorm() - r_sq, p0.dot(p1) - r_sq, p1.squaredNorm() - r_sq, 0, 0};
    d.err = err_end;
    const SignCertificate c = certify_nonnegative(d, want_witness);
    if (!c.holds && !(c.decided && c.finite)) return false;
    if (!c.holds) {
      if (!want_witness) {
        out = {false, c.witness, true, true};
        return true;
      }
      if (first.holds || c.witness < first.witness) first = c;
    }
  }
  if (!first.holds) {
    out = {false, first.witness, true, true};
    return true;
  }
  // Interior, as in the tracked test: g = cross(a, e)^2 - r^2 |e|^2 where n = -a.e >= 0 and m = |e|^2 + a.e >= 0.
  const Vec2 e0 = b0 - a0, e1 = b1 - a1;
  const double c0 = cross(a0, e0), c1 = 0.5 * (cross(a0, e1) + cross(a1, e0)), c2 = cross(a1, e1);
  const double l0 = e0.squaredNorm(), l1 = e0.dot(e1), l2 = e1.squaredNorm();
  const double d0 = a0.dot(e0), d1 = 0.5 * (a0.dot(e1) + a1.dot(e0)), d2 = a1.dot(e1);
  BernsteinBound g, n, m;
  g.degree = 4;
  g.b = {c0 * c0 - r_sq * l0, c0 * c1 - r_sq * (0.5 * (l0 + l1)),
         (2 * c0 * c2 + 4 * c1 * c1) / 6 - r_sq * ((l0 + 4 * l1 + l2) / 6), c1 * c2 - r_sq * (0.5 * (l1 + l2)),
         c2 * c2 - r_sq * l2};
  g.err = rounding_error_bound(16 * M_sq * M_sq + 8 * M_sq * r_sq);
  n.degree = m.degree = 2;
  n.b = {-d0, -d1, -d2, 0, 0};
  n.err = rounding_error_bound(4 * M_sq);
  m.b = {l0 + d0, l1 + d1, l2 + d2, 0, 0};
  m.err = rounding_error_bound(12 * M_sq);
  const SignCertificate cert = certify_nonnegative_where_both(g, n, m, want_witness);
  if (!cert.holds && !(cert.decided && cert.finite)) return false;
  out = {cert.holds, cert.witness, true, true};
  return true;
}

ClearanceCertificate moving_segment_clears_origin(const Vec2& a0, const Vec2& da, const Vec2& b0, const Vec2& db,
                                                  double r, bool want_witness) {
  return moving_segment_clears_origin_ends(a0, a0 + da, b0, b0 + db, r, want_witness);
}

ClearanceCertificate moving_segment_clears_origin_ends(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1,
                                                       double r, bool want_witness) {
  // Broad phase: (1-s)a(beta) + s b(beta) is a convex combination of a0, a1, b0, b1. Written so
  // that NaN does not accept.
  if (!(a0.allFinite() && a1.allFinite() && b0.allFinite() && b1.allFinite() && std::isfinite(r)))
    return {false, 0.0, false, false};
  const Vec2 lo = a0.cwiseMin(a1).cwiseMin(b0).cwiseMin(b1);
  const Vec2 hi = a0.cwiseMax(a1).cwiseMax(b0).cwiseMax(b1);
  const Vec2 gap = (lo.cwiseMax(-hi)).cwiseMax(Vec2::Zero());
  if (norm_at_least(gap, r, true))
    return {};  // min/max of the inputs: exact (r * r underflowing to 0 once let any gap pass)

  ClearanceCertificate filtered;
  if (filtered_clearance(a0, a1, b0, b1, r, want_witness, filtered)) return filtered;

  // Every polynomial below is built in the Bernstein basis straight from the two end positions,
  // so beta = 1 is computed exactly as accurately as beta = 0, with a tracked error bound.
  const Tracked r_sq = tracked_input(r) * tracked_input(r);
  const TrackedCoeffs ax = linear(rounded(a0.x()), rounded(a1.x())), ay = linear(rounded(a0.y()), rounded(a1.y()));
  const TrackedCoeffs bx = linear(rounded(b0.x()), rounded(b1.x())), by = linear(rounded(b0.y()), rounded(b1.y()));
  const TrackedCoeffs r_sq_2 = {r_sq, r_sq, r_sq, {}, {}};

  // Endpoints: |a(beta)|^2 - r^2 >= 0 and the same for b (quadratics).
  SignCertificate first{true, 2.0, true, true};
  for (const auto* p : {&ax, &bx}) {
    const TrackedCoeffs& px = *p;
    const TrackedCoeffs& py = p == &ax ? ay : by;
    const TrackedCoeffs d = sub(add(bernstein_product<1, 1>(px, px), bernstein_product<1, 1>(py, py), 2), r_sq_2, 2);
    const SignCertificate c = certify_nonnegative(to_bound(d, 2), want_witness);
    if (!c.holds) {
      if (!want_witness) return {false, c.witness, c.decided, c.finite};
      if (first.holds || c.witness < first.witness) first = c;
    }
  }
  if (!first.holds) return {false, first.witness, first.decided, first.finite};

  // Interior: with e = b - a, the origin projects to t = -a.e / |e|^2 and its squared
  // perpendicular distance is cross(a, b)^2 / |e|^2. A violation needs
  // g = cross(a,b)^2 - r^2 |e|^2 < 0 together with n = -a.e >= 0 and m = |e|^2 + a.e >= 0.
  const TrackedCoeffs ex = sub(bx, ax, 1), ey = sub(by, ay, 1);
  const TrackedCoeffs cross = sub(bernstein_product<1, 1>(ax, ey), bernstein_product<1, 1>(ay, ex), 2);
  const TrackedCoeffs len_sq = add(bernstein_product<1, 1>(ex, ex), bernstein_product<1, 1>(ey, ey), 2);
  const TrackedCoeffs a_dot_e = add(bernstein_product<1, 1>(ax, ex), bernstein_product<1, 1>(ay, ey), 2);
  const TrackedCoeffs g =
      sub(bernstein_product<2, 2>(cross, cross),
          bernstein_product<4, 0>(bernstein_product<2, 2>(len_sq, kOnes), {r_sq, {}, {}, {}, {}}), 4);
  TrackedCoeffs n{}, m{};
  for (int i = 0; i <= 2; ++i) {
    n[i] = Tracked{0, 0} - a_dot_e[i];
    m[i] = len_sq[i] + a_dot_e[i];
  }
  const SignCertificate cert =
      certify_nonnegative_where_both(to_bound(g, 4), to_bound(n, 2), to_bound(m, 2), want_witness);
  return {cert.holds, cert.witness, cert.decided, cert.finite};
}

}  // namespace mccd
