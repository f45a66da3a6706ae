#pragma once
/// Certified sign tests for polynomials of degree <= 4 on [0, 1] via Bernstein coefficients
/// and de Casteljau subdivision (docs/safety.md#bernstein-bounds).
#include <array>
#include <limits>

namespace mccd {

/// Largest degree handled by the certificates below.
constexpr int kMaxDegree = 4;

/// Power-basis coefficients: p(x) = c[0] + c[1] x + ... + c[degree] x^degree.
struct Polynomial {
  std::array<double, kMaxDegree + 1> c{};
  int degree = 0;
  double operator()(double x) const;
};

/// Bernstein coefficients of p on [0, 1] (same degree).
std::array<double, kMaxDegree + 1> to_bernstein(const Polynomial& p);

/// A product or quotient that underflows is off by up to half the smallest subnormal, an absolute
/// error that a later product can scale up: so every product and quotient adds this to its `mag`
/// (u times it is that half-subnormal), and the relative bound below then covers underflow too.
/// (Sums of doubles are exact in the subnormal range: nothing to add.)
constexpr double kMagUnderflow = std::numeric_limits<double>::min();

/// A computed value with the magnitude that bounds its rounding error: `mag` is the same
/// expression evaluated on the inputs' absolute values with every - turned into +, plus
/// kMagUnderflow at each product and quotient. For an expression of +, -, * and divisions by exact
/// constants with at most kErrorDepth roundings on any path, |v - exact| <= rounding_error_bound(mag)
/// (the standard gamma_k bound).
struct Tracked {
  double v = 0;
  double mag = 0;
};
inline Tracked tracked_input(double x) { return {x, x < 0 ? -x : x}; }
inline Tracked operator+(Tracked a, Tracked b) { return {a.v + b.v, a.mag + b.mag}; }
inline Tracked operator-(Tracked a, Tracked b) { return {a.v - b.v, a.mag + b.mag}; }
inline Tracked operator*(Tracked a, Tracked b) { return {a.v * b.v, a.mag * b.mag + kMagUnderflow}; }
inline Tracked operator*(double k, Tracked a) { return {k * a.v, (k < 0 ? -k : k) * a.mag + kMagUnderflow}; }
/// Division by an exact positive constant.
inline Tracked divided(Tracked a, double k) { return {a.v / k, a.mag / k + kMagUnderflow}; }

/// Roundings allowed on any path of a tracked expression (the deepest in mccd is ~20).
constexpr int kErrorDepth = 24;
/// Absolute error floor: products of tiny values underflow gradually (absolute error < 1e-307).
constexpr double kUnderflowFloor = 1e-290;
/// gamma_kErrorDepth * mag, widened for the rounding of mag itself, plus an absolute floor that
/// covers gradual underflow. Non-finite mag gives +inf (nothing is then proven).
/// (Inline: the filters call it on every check.)
inline double rounding_error_bound(double mag) {
  constexpr double u = std::numeric_limits<double>::epsilon() / 2;
  constexpr double gamma = kErrorDepth * u / (1 - kErrorDepth * u);
  // mag is itself rounded (a tracked +/* expression of non-negative terms): widen by (1 + gamma)^2.
  const double e = gamma * (1 + 2.5 * gamma) * mag + kUnderflowFloor;
  return e < std::numeric_limits<double>::infinity() ? e : std::numeric_limits<double>::infinity();  // NaN: inf
}

using TrackedCoeffs = std::array<Tracked, kMaxDegree + 1>;

/// Binomial coefficients C(n, k) for n <= kMaxDegree (exact in double).
inline constexpr double kBinomial[kMaxDegree + 1][kMaxDegree + 1] = {
    {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};

/// Bernstein coefficients of the product of two polynomials given by Bernstein coefficients of
/// degrees DP and DQ (DP + DQ <= kMaxDegree). Exact formula, tracked rounding. The degrees are
/// template arguments so that the loops unroll and the binomial factors of 1 and the divisions by
/// 1, 2 and 4 fold away (exact operations: the result is bit for bit that of the loop as written;
/// the hot path of every certified check, docs/safety.md#bernstein-bounds).
template <int DP, int DQ>
TrackedCoeffs bernstein_product(const TrackedCoeffs& p, const TrackedCoeffs& q) {
  static_assert(DP >= 0 && DQ >= 0 && DP + DQ <= kMaxDegree, "degree above kMaxDegree");
  constexpr int n = DP + DQ;
  TrackedCoeffs out{};
  for (int k = 0; k <= n; ++k) {
    Tracked s{0, 0};
    for (int i = (k - DQ > 0 ? k - DQ : 0); i <= (k < DP ? k : DP); ++i)
      s = s + (kBinomial[DP][i] * kBinomial[DQ][k - i]) * (p[i] * q[k - i]);
    out[k] = divided(s, kBinomial[n][k]);
  }
  return out;
}

/// Bernstein coefficients on [0, 1] with one bound on the rounding error of all of them.
struct BernsteinBound {
  std::array<double, kMaxDegree + 1> b{};
  int degree = 0;
  double err = 0;  ///< |b[k] - exact b[k]| <= err for every k
};
BernsteinBound to_bound(const TrackedCoeffs& t, int degree);

/// Whether coefficient i of p lies within the rounding tolerance the sign tests below use (so it
/// can be proven neither positive nor negative).
bool within_rounding(const BernsteinBound& p, int i);

/// Splits off an end: p = p(0) (1 - x)^n [left] + p(1) x^n [right] + x^left (1 - x)^right R(x),
/// n = p.degree, and returns R's Bernstein coefficients (degree n - left - right, which must be
/// >= 0) with an error bound covering p's and the rounding of the split. Exact in real arithmetic
/// (right: r_i = b_i n / (n - i); left: r_i = b_(i+1) n / (i + 1); both: b_(i+1) n (n - 1) /
/// ((i + 1) (n - 1 - i))). So when the split-off end values are >= 0, R >= 0 on [0, 1] proves
/// p >= 0, and when they are 0, p has R's sign inside (0, 1) (docs/safety.md#exact-decisions).
BernsteinBound split_off_ends(const BernsteinBound& p, bool left, bool right);

/// Outcome of a certified sign test.
struct SignCertificate {
  bool holds = false;   ///< true: the property is proven for every x in [0, 1]
  double witness = -1;  ///< when !holds: an x where it fails (or, if undecided, is not proven)
  bool decided = true;  ///< false when subdivision reached its depth limit (grazing contact)
  bool finite = true;   ///< false: a coefficient or its error bound was not finite (undecided)
};

/// Certifies p(x) >= 0 for all x in [0, 1]. Bernstein coefficients bound p from both sides on
/// each sub-interval; a coefficient is trusted as positive only above its error bound plus a
/// relative allowance for the subdivision, so round-off can reject a grazing case but never
/// accept a violation, and a violation is reported only where p is proven negative. The witness
/// of a failure is the left-most sub-interval end found with p < 0, located to 1e-9; with
/// want_witness = false the search stops at the first failure found (same verdict, faster).
/// Any non-finite coefficient or bound makes the answer "not proven, undecided".
SignCertificate certify_nonnegative(const BernsteinBound& p, bool want_witness = true);
/// Power-basis input whose coefficients are taken as exact (tests, small tools).
SignCertificate certify_nonnegative(const Polynomial& p, bool want_witness = true);

/// Certifies: for all x in [0, 1], g(x) >= 0 or n(x) < 0 or m(x) < 0. This is the "a point
/// can only be too close to a segment's interior while its projection lies on it" test used by
/// the moving-segment clearance (g: quartic, n and m: quadratics). Same soundness as above.
SignCertificate certify_nonnegative_where_both(const BernsteinBound& g, const BernsteinBound& n,
                                               const BernsteinBound& m, bool want_witness = true);
SignCertificate certify_nonnegative_where_both(const Polynomial& g, const Polynomial& n, const Polynomial& m,
                                               bool want_witness = true);

}  // namespace mccd
