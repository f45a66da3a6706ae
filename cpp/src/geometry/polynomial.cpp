#include "mccd/geometry/polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mccd {

namespace {

using Coeffs = std::array<double, kMaxDegree + 1>;

// Depth 40 halves [0, 1] down to ~1e-12: deeper than any physical contact matters.
constexpr int kMaxDepth = 40;
// De Casteljau subdivision: each split computes a child coefficient in at most `degree` rounds of
// w = 0.5 (w_i + w_i+1); each round adds at most u |w| <= u M (M the root's largest |coefficient|:
// every exact sub-interval coefficient is a convex combination of the root's) and carries the
// earlier errors with weights summing to 1. So kMaxDepth levels of a quartic add at most
// 40 * 4 * u * M = 1.78e-14 M to the root's own error bound; this allowance is 2.2x that. (It was
// 1e-12, 56x, which left a near-collapse far above a small lambda_min undecided, issue 12.)
constexpr double kRelTol = 4e-14;
// Failures are located to this width in beta.
constexpr double kWitnessResolution = 1e-9;
// Sub-intervals visited at most; a search that needs more is reported undecided (rejected).
constexpr int kNodeBudget = 4096;

constexpr const auto& kBinom = kBinomial;

double scale_of(const Coeffs& b, int degree) {
  double s = 0;
  for (int i = 0; i <= degree; ++i) s = std::max(s, std::abs(b[i]));
  return s;
}

// Splits Bernstein coefficients on [lo, hi] at the midpoint (de Casteljau).
void split(const Coeffs& b, int degree, Coeffs& left, Coeffs& right) {
  Coeffs w = b;
  for (int r = 0; r <= degree; ++r) {
    left[r] = w[0];
    right[degree - r] = w[degree - r];
    for (int i = 0; i < degree - r; ++i) w[i] = 0.5 * (w[i] + w[i + 1]);
  }
}

// Bernstein bound on a sub-interval: p >= min coefficient, trusted only above the error bound.
// Written so that NaN fails: a coefficient not proven > tol means "not certified".
bool certified_nonnegative(const Coeffs& b, int degree, double tol) {
  for (int i = 0; i <= degree; ++i)
    if (!(b[i] > tol)) return false;
  return true;
}

// Every coefficient proven negative (so the polynomial is < 0 on the sub-interval).
bool all_below(const Coeffs& b, int degree, double tol) {
  for (int i = 0; i <= degree; ++i)
    if (!(b[i] < -tol)) return false;
  return true;
}

bool all_finite(const BernsteinBound& p) {
  if (!std::isfinite(p.err)) return false;
  for (int i = 0; i <= p.degree; ++i)
    if (!std::isfinite(p.b[i])) return false;
  return true;
}

double tolerance_of(const BernsteinBound& p) { return p.err + kRelTol * scale_of(p.b, p.degree); }

struct Piece {
  int dg;
  double tol_g;
  bool gated;  // false: the test is plain g >= 0
  int dn, dm;
  double tol_n, tol_m;
};

// Depth-first, left first, over sub-intervals that are not certified yet. A failure at an
// interval's left end is the earliest one (everything to its left is certified) and ends the
// search; a failure at a right end is remembered while the interval is refined towards the
// earliest failure. Undecided leaves (depth limit) do not stop the search: a proven failure
// elsewhere is the better answer.
struct Search {
  const Piece& pc;
  double proven_right = 2.0;  // smallest right-end failure seen
  double undecided = -1.0;    // first undecided leaf
  bool proven_left = false;
  double left_witness = 0.0;
  int budget = kNodeBudget;
  bool want_witness = true;  // false: any failure ends the search (the verdict is all that is asked)

  bool done() const { return proven_left || budget < 0 || (!want_witness && (proven_right <= 1.0 || undecided >= 0)); }

  // Proven failure at an interval end: g proven < 0 while the gates are proven >= 0.
  bool failing(const Coeffs& g, const Coeffs& n, const Coeffs& m, int i) const {
    const int ig = i == 0 ? 0 : pc.dg, in = i == 0 ? 0 : pc.dn, im = i == 0 ? 0 : pc.dm;
    return g[ig] < -pc.tol_g && (!pc.gated || (n[in] >= pc.tol_n && m[im] >= pc.tol_m));
  }

  void visit(const Coeffs& g, const Coeffs& n, const Coeffs& m, double lo, double hi, int depth) {
    if (done() || --budget < 0) return;
    if (certified_nonnegative(g, pc.dg, pc.tol_g)) return;
    if (pc.gated && (all_below(n, pc.dn, pc.tol_n) || all_below(m, pc.dm, pc.tol_m))) return;
    if (failing(g, n, m, 0)) {
      proven_left = true;
      left_witness = lo;
      return;
    }
    if (failing(g, n, m, 1)) {
      proven_right = std::min(proven_right, hi);
      if (hi - lo < kWitnessResolution) return;
    }
    if (depth >= kMaxDepth) {
      if (undecided < 0) undecided = 0.5 * (lo + hi);
      return;
    }
    Coeffs gl, gr, nl{}, nr{}, ml{}, mr{};
    split(g, pc.dg, gl, gr);
    if (pc.gated) {
      split(n, pc.dn, nl, nr);
      split(m, pc.dm, ml, mr);
    }
    const double mid = 0.5 * (lo + hi);
    visit(gl, nl, ml, lo, mid, depth + 1);
    visit(gr, nr, mr, mid, hi, depth + 1);
  }

  SignCertificate result() const {
    if (proven_left) return {false, left_witness, true, true};
    if (proven_right <= 1.0) return {false, proven_right, true, true};
    if (undecided >= 0 || budget < 0) return {false, undecided >= 0 ? undecided : 0.5, false, true};
    return {true, -1, true, true};
  }
};

constexpr SignCertificate kNotFinite{false, 0.0, false, false};

BernsteinBound exact_bound(const Polynomial& p) {
  BernsteinBound b;
  b.b = to_bernstein(p);
  b.degree = p.degree;
  return b;
}

}  // namespace

BernsteinBound to_bound(const TrackedCoeffs& t, int degree) {
  BernsteinBound b;
  b.degree = degree;
  double mag = 0;
  for (int i = 0; i <= degree; ++i) {
    b.b[i] = t[i].v;
    mag = std::max(mag, t[i].mag);
  }
  b.err = rounding_error_bound(mag);
  return b;
}

double Polynomial::operator()(double x) const {
  double v = 0;
  for (int i = degree; i >= 0; --i) v = v * x + c[i];
  return v;
}

Coeffs to_bernstein(const Polynomial& p) {
  Coeffs b{};
  const int n = p.degree;
  for (int k = 0; k <= n; ++k) {
    double s = 0;
    for (int i = 0; i <= k; ++i) s += kBinom[k][i] / kBinom[n][i] * p.c[i];
    b[k] = s;
  }
  return b;
}

bool within_rounding(const BernsteinBound& p, int i) {
  const double tol = tolerance_of(p);
  return !(p.b[i] > tol) && !(p.b[i] < -tol);
}

BernsteinBound split_off_ends(const BernsteinBound& p, bool left, bool right) {
  const int n = p.degree;
  BernsteinBound r;
  r.degree = n - (left ? 1 : 0) - (right ? 1 : 0);
  double factor_max = 0, mag = 0;
  for (int i = 0; i <= r.degree; ++i) {
    const int k = left ? i + 1 : i;  // the coefficient of p that becomes r_i
    double factor = 1;
    if (left && right)
      factor = static_cast<double>(n * (n - 1)) / static_cast<double>(k * (n - k));
    else if (left)
      factor = static_cast<double>(n) / static_cast<double>(k);
    else if (right)
      factor = static_cast<double>(n) / static_cast<double>(n - k);
    r.b[i] = p.b[k] * factor;
    factor_max = std::max(factor_max, factor);
    mag = std::max(mag, std::abs(r.b[i]));
  }
  // p's error scaled by the factors (each rounded once: n (n-1) / (k (n-k)) is not always exact),
  // and one rounding of each product.
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;
  r.err = p.err * factor_max * (1 + 4 * u) + 4 * u * mag + kUnderflowFloor;
  return r;
}

SignCertificate certify_nonnegative(const BernsteinBound& p, bool want_witness) {
  if (!all_finite(p)) return kNotFinite;
  const Piece pc{p.degree, tolerance_of(p), false, 0, 0, 0, 0};
  // An end value within the error bound stays so in every subdivision (it is the same
  // coefficient): undecided at once instead of 40 halvings towards it.
  for (const int end : {0, p.degree})
    if (!(p.b[end] > pc.tol_g) && !(p.b[end] < -pc.tol_g)) {
      const int other = end == 0 ? p.degree : 0;
      if (p.b[other] < -pc.tol_g) return {false, other == 0 ? 0.0 : 1.0, true, true};  // proven at the other end
      return {false, end == 0 ? 0.0 : 1.0, false, true};
    }
  Search search{pc};
  search.want_witness = want_witness;
  const Coeffs none{};
  search.visit(p.b, none, none, 0.0, 1.0, 0);
  return search.result();
}

SignCertificate certify_nonnegative(const Polynomial& p, bool want_witness) {
  return certify_nonnegative(exact_bound(p), want_witness);
}

SignCertificate certify_nonnegative_where_both(const BernsteinBound& g, const BernsteinBound& n,
                                               const BernsteinBound& m, bool want_witness) {
  if (!all_finite(g) || !all_finite(n) || !all_finite(m)) return kNotFinite;
  const Piece pc{g.degree, tolerance_of(g), true, n.degree, m.degree, tolerance_of(n), tolerance_of(m)};
  Search search{pc};
  search.want_witness = want_witness;
  search.visit(g.b, n.b, m.b, 0.0, 1.0, 0);
  return search.result();
}

SignCertificate certify_nonnegative_where_both(const Polynomial& g, const Polynomial& n, const Polynomial& m,
                                               bool want_witness) {
  return certify_nonnegative_where_both(exact_bound(g), exact_bound(n), exact_bound(m), want_witness);
}

}  // namespace mccd
