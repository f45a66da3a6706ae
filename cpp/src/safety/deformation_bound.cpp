#include "mccd/safety/deformation_bound.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "mccd/geometry/dyadic.hpp"
#include "mccd/geometry/error_free.hpp"
#include "mccd/geometry/exact_polynomial.hpp"

namespace mccd {

namespace {

std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_counts[4];

DeformationVerdict counted(DeformationVerdict v) {
  if (g_counting.load(std::memory_order_relaxed))
    g_counts[static_cast<int>(v.stage)].fetch_add(1, std::memory_order_relaxed);
  return v;
}

DeformationVerdict fails(double beta, DecisionStage stage) { return {false, beta, true, stage}; }
DeformationVerdict undecided(DecisionStage stage) { return {false, 0.5, false, stage}; }

// The leaders' edges of one configuration: x1, y1 (p2 - p1) and x2, y2 (p3 - p1), one rounding each.
struct Edges {
  double x1, y1, x2, y2;
  explicit Edges(const Vec2* p)
      : x1(p[1].x() - p[0].x()), y1(p[1].y() - p[0].y()), x2(p[2].x() - p[0].x()), y2(p[2].y() - p[0].y()) {}
  double max_abs() const { return std::max({std::abs(x1), std::abs(y1), std::abs(x2), std::abs(y2)}); }
};

// Bernstein coefficients (degree 2) of a quadratic.
struct Quadratic {
  double b0, b1, b2;
};

// Degree-4 Bernstein coefficients of p q - r r for quadratics p, q, r.
inline void determinant_quartic(const Quadratic& p, const Quadratic& q, const Quadratic& r, double out[5]) {
  out[0] = p.b0 * q.b0 - r.b0 * r.b0;
  out[1] = 0.5 * (p.b0 * q.b1 + p.b1 * q.b0) - r.b0 * r.b1;
  out[2] = (p.b0 * q.b2 + 4.0 * p.b1 * q.b1 + p.b2 * q.b0) / 6.0 - (2.0 * r.b0 * r.b2 + 4.0 * r.b1 * r.b1) / 6.0;
  out[3] = 0.5 * (p.b1 * q.b2 + p.b2 * q.b1) - r.b1 * r.b2;
  out[4] = p.b2 * q.b2 - r.b2 * r.b2;
}

// The exact edges of one configuration (differences of doubles, no rounding).
struct ExactEdges {
  Dyadic x1, y1, x2, y2;
  explicit ExactEdges(const Vec2* p)
      : x1(Dyadic(p[1].x()) - Dyadic(p[0].x())),
        y1(Dyadic(p[1].y()) - Dyadic(p[0].y())),
        x2(Dyadic(p[2].x()) - Dyadic(p[0].x())),
        y2(Dyadic(p[2].y()) - Dyadic(p[0].y())) {}
};

// Floating point with more precision than double where the platform has it (x86's 80-bit long
// double: 64-bit significands), with the Tracked model's error bound at that precision.
struct Wide {
  long double v = 0, mag = 0;
};
inline Wide wide(long double x) { return {x, x < 0 ? -x : x}; }
inline Wide operator+(Wide a, Wide b) { return {a.v + b.v, a.mag + b.mag}; }
inline Wide operator-(Wide a, Wide b) { return {a.v - b.v, a.mag + b.mag}; }
// Products add the underflow allowance as Tracked's do (kMagUnderflow); where long double is 80-bit
// the values here never come near its range's ends, elsewhere (long double = double) they may.
inline Wide operator*(Wide a, Wide b) { return {a.v * b.v, a.mag * b.mag + std::numeric_limits<long double>::min()}; }
int wide_sign(Wide a) {
  constexpr long double u = std::numeric_limits<long double>::epsilon() / 2;
  constexpr long double gamma = kErrorDepth * u / (1 - kErrorDepth * u);
  const long double err = gamma * (1 + 2.5L * gamma) * a.mag + std::numeric_limits<long double>::min();
  if (!(err < std::numeric_limits<long double>::infinity())) return 2;  // not decided
  return a.v > err ? 1 : (a.v < -err ? -1 : 2);
}

// Double arithmetic that records whether every operation was exact (geometry/error_free.hpp):
// grid coordinates and a dyadic lambda_min make every value a small dyadic number, so the float
// result is exact and its sign, zero included, is decided.
struct ExactDoubles {
  bool exact = true;
  double mul(double a, double b) {
    const double p = a * b;
    exact = exact && product_exact(a, b, p);
    return p;
  }
  double add(double a, double b) {
    const double s = a + b;
    exact = exact && sum_error(a, b, s) == 0;
    return s;
  }
  double sub(double a, double b) { return add(a, -b); }
};

int sign_of(double x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

// The exact end values' signs of one configuration: det D (times sign det D0), tr N and det N.
struct EndSigns {
  int det = 0, t = 0, p = 0;
};

bool equal(const Dyadic& a, const Dyadic& b) { return (a - b).sign() == 0; }

Rational rational(double x) { return Rational(x); }

// The outcome of settling one polynomial in the exact-ends stage.
struct Settled {
  enum { Holds, Fails, Unknown } state = Unknown;
  double witness = -1;
};

// Number types for the exact power-basis coefficients of T and P: doubles whose every operation
// is checked to be exact (grid coordinates), and dyadic numbers (exact always).
struct CheckedDoubles {
  using Num = double;
  ExactDoubles x;
  Num from(double v) { return v; }
  Num add(Num a, Num b) { return x.add(a, b); }
  Num sub(Num a, Num b) { return x.sub(a, b); }
  Num mul(Num a, Num b) { return x.mul(a, b); }
  int sign(Num a) const { return sign_of(a); }
  bool exact() const { return x.exact; }
};
struct DyadicNumbers {
  using Num = Dyadic;
  Num from(double v) { return Dyadic(v); }
  Num add(const Num& a, const Num& b) { return a + b; }
  Num sub(const Num& a, const Num& b) { return a - b; }
  Num mul(const Num& a, const Num& b) { return a * b; }
  int sign(const Num& a) const { return a.sign(); }
  bool exact() const { return true; }
};

// T (degree 2) and P (degree 4) over the step, power basis in beta, from the exact edges and c^2 G.
template <class Ops>
void exact_coefficients(Ops& o, const Vec2* f, const Vec2* t, const typename Ops::Num* cg, typename Ops::Num* tc,
                        typename Ops::Num* pc) {
  using Num = typename Ops::Num;
  auto linear = [&](int l, int axis, Num out[2]) {
    out[0] = o.sub(o.from(f[l][axis]), o.from(f[0][axis]));
    out[1] = o.sub(o.sub(o.from(t[l][axis]), o.from(t[0][axis])), out[0]);
  };
  Num x1[2], y1[2], x2[2], y2[2];
  linear(1, 0, x1);
  linear(1, 1, y1);
  linear(2, 0, x2);
  linear(2, 1, y2);
  // u v + w z - k for linear u, v, w, z.
  auto entry = [&](const Num u[2], const Num v[2], const Num w[2], const Num z[2], const Num& k, Num out[3]) {
    out[0] = o.sub(o.add(o.mul(u[0], v[0]), o.mul(w[0], z[0])), k);
    out[1] = o.add(o.add(o.mul(u[0], v[1]), o.mul(u[1], v[0])), o.add(o.mul(w[0], z[1]), o.mul(w[1], z[0])));
    out[2] = o.add(o.mul(u[1], v[1]), o.mul(w[1], z[1]));
  };
  Num n11[3], n22[3], n12[3];
  entry(x1, x1, y1, y1, cg[0], n11);
  entry(x2, x2, y2, y2, cg[1], n22);
  entry(x1, x2, y1, y2, cg[2], n12);
  for (int i = 0; i < 3; ++i) tc[i] = o.add(n11[i], n22[i]);
  for (int k = 0; k <= 4; ++k) {
    Num sum = o.from(0.0);
    for (int i = std::max(0, k - 2); i <= std::min(2, k); ++i)
      sum = o.add(sum, o.sub(o.mul(n11[i], n22[k - i]), o.mul(n12[i], n12[k - i])));
    pc[k] = sum;
  }
}

// Divides out the exact roots at 0 and 1 of c (degree n, power basis): c = beta^a (1 - beta)^b R,
// R(0) != 0 != R(1), and R has c's sign inside (0, 1). Returns R's degree, -1 for the zero polynomial.
template <class Ops>
int strip_end_roots(Ops& o, typename Ops::Num* c, int n) {
  while (n >= 0 && o.sign(c[n]) == 0) --n;
  if (n < 0) return -1;
  int shift = 0;
  while (o.sign(c[shift]) == 0) ++shift;
  for (int i = 0; i + shift <= n; ++i) c[i] = c[i + shift];
  n -= shift;
  for (;;) {
    typename Ops::Num at_one = c[0];
    for (int i = 1; i <= n; ++i) at_one = o.add(at_one, c[i]);
    if (n == 0 || o.sign(at_one) != 0) return n;
    // c = (1 - beta) q: q_0 = c_0, q_k = c_k + q_(k-1).
    for (int k = 1; k < n; ++k) c[k] = o.add(c[k], c[k - 1]);
    --n;
  }
}

// v 2^-shift as a double (a power of 2, so signs are kept); the Dyadic one is truncated (GMP's
// mpz_get_d_2exp): relative error below 2^-52, two roundings' worth in the Tracked model.
double scaled(double v, long shift) { return std::ldexp(v, static_cast<int>(-shift)); }
double scaled(const Dyadic& v, long shift) {
  if (v.sign() == 0) return 0.0;
  long k = 0;
  const double d = mpz_get_d_2exp(&k, v.m.backend().data());
  return std::ldexp(d, static_cast<int>(std::max(-2000L, std::min(2000L, k + v.e - shift))));
}
long magnitude_exponent(double v) { return std::ilogb(v); }
long magnitude_exponent(const Dyadic& v) { return static_cast<long>(boost::multiprecision::msb(abs(v.m))) + v.e; }

// The verdict on R >= 0 (R exact, power basis, degree n, R(0) != 0) from its Bernstein
// coefficients in floating point: R scaled by a power of 2 so that its largest coefficient is near
// 1, each coefficient converted (at most two roundings), then b_k = sum_i C(k,i) c_i / C(n,i) in
// the Tracked model (at most 8 roundings on any path).
template <class Ops>
Settled settle_stripped(const Ops& o, const typename Ops::Num* c, int n, bool want_witness) {
  if (n < 0) return {Settled::Holds, -1};
  long top = magnitude_exponent(c[0]);
  for (int i = 1; i <= n; ++i)
    if (o.sign(c[i]) != 0) top = std::max(top, magnitude_exponent(c[i]));
  TrackedCoeffs power{}, bern{};
  for (int i = 0; i <= n; ++i) power[i] = tracked_input(scaled(c[i], top));
  for (int k = 0; k <= n; ++k) {
    Tracked sum{0, 0};
    for (int i = 0; i <= k; ++i) {
      const Tracked term = kBinomial[k][i] * power[i];
      sum = sum + divided(term, kBinomial[n][i]);
    }
    bern[k] = sum;
  }
  const SignCertificate cert = certify_nonnegative(to_bound(bern, n), want_witness);
  if (cert.holds) return {Settled::Holds, -1};
  if (cert.decided && cert.finite && cert.witness > 0 && cert.witness < 1) return {Settled::Fails, cert.witness};
  return {};
}

}  // namespace

struct DeformationBound::ExactReference {
  Dyadic cg[3];              // c^2 G, entries (1,1), (2,2), (1,2)
  Wide cg_wide[3];           // the same in long double, with rounding magnitudes
  bool cg_is_double = true;  // every cg entry is exactly the double cg_[k].v
  EndSigns end_signs(const Vec2* p, const Tracked* cg_double, int det0_sign) const;
};

EndSigns DeformationBound::ExactReference::end_signs(const Vec2* p, const Tracked* cg_double, int det0_sign) const {
  // 1. long double with an error bound.
  {
    auto edge = [&](int l, int axis) { return wide(static_cast<long double>(p[l][axis]) - p[0][axis]); };
    const Wide x1 = edge(1, 0), y1 = edge(1, 1), x2 = edge(2, 0), y2 = edge(2, 1);
    const Wide n11 = x1 * x1 + y1 * y1 - cg_wide[0], n22 = x2 * x2 + y2 * y2 - cg_wide[1],
               n12 = x1 * x2 + y1 * y2 - cg_wide[2];
    const EndSigns s{wide_sign(x1 * y2 - x2 * y1) * det0_sign, wide_sign(n11 + n22), wide_sign(n11 * n22 - n12 * n12)};
    if (s.det != 2 && s.det != -2 && s.t != 2 && s.p != 2) return s;
  }
  // 2. doubles, when no operation rounds.
  if (cg_is_double) {
    ExactDoubles x;
    auto edge = [&](int l, int axis) { return x.sub(p[l][axis], p[0][axis]); };
    const double x1 = edge(1, 0), y1 = edge(1, 1), x2 = edge(2, 0), y2 = edge(2, 1);
    const double n11 = x.sub(x.add(x.mul(x1, x1), x.mul(y1, y1)), cg_double[0].v);
    const double n22 = x.sub(x.add(x.mul(x2, x2), x.mul(y2, y2)), cg_double[1].v);
    const double n12 = x.sub(x.add(x.mul(x1, x2), x.mul(y1, y2)), cg_double[2].v);
    const EndSigns s{sign_of(x.sub(x.mul(x1, y2), x.mul(x2, y1))) * det0_sign, sign_of(x.add(n11, n22)),
                     sign_of(x.sub(x.mul(n11, n22), x.mul(n12, n12)))};
    if (x.exact) return s;
  }
  // 3. dyadic numbers: exact always.
  const ExactEdges e(p);
  const Dyadic n11 = e.x1 * e.x1 + e.y1 * e.y1 - cg[0], n22 = e.x2 * e.x2 + e.y2 * e.y2 - cg[1],
               n12 = e.x1 * e.x2 + e.y1 * e.y2 - cg[2];
  return {(e.x1 * e.y2 - e.x2 * e.y1).sign() * det0_sign, (n11 + n22).sign(), (n11 * n22 - n12 * n12).sign()};
}

struct DeformationBound::Polynomials {
  BernsteinBound t, p, det0;  // tr N (degree 2), det N (degree 4), det D(0) (degree 0)
};

void set_decision_stage_counting(bool on) { g_counting.store(on, std::memory_order_relaxed); }

DecisionStageCounts decision_stage_counts() {
  return {g_counts[0].load(std::memory_order_relaxed), g_counts[1].load(std::memory_order_relaxed),
          g_counts[2].load(std::memory_order_relaxed), g_counts[3].load(std::memory_order_relaxed)};
}

void reset_decision_stage_counts() {
  for (auto& c : g_counts) c.store(0, std::memory_order_relaxed);
}

DeformationBound::DeformationBound(const Triangle& initial_leaders, double lambda_min)
    : initial_(initial_leaders), c_(lambda_min) {
  const Edges e(initial_leaders.data());
  const Tracked x1 = tracked_input(e.x1), y1 = tracked_input(e.y1), x2 = tracked_input(e.x2), y2 = tracked_input(e.y2);
  const Tracked c_sq = tracked_input(c_) * tracked_input(c_);
  cg_[0] = c_sq * (x1 * x1 + y1 * y1);
  cg_[1] = c_sq * (x2 * x2 + y2 * y2);
  cg_[2] = c_sq * (x1 * x2 + y1 * y2);
  cg_mag_ = std::max({cg_[0].mag, cg_[1].mag, cg_[2].mag});
  const ExactEdges g(initial_leaders.data());
  const Dyadic c(c_);
  const Dyadic c2 = c * c;
  auto exact = std::make_shared<ExactReference>();
  exact->cg[0] = c2 * (g.x1 * g.x1 + g.y1 * g.y1);
  exact->cg[1] = c2 * (g.x2 * g.x2 + g.y2 * g.y2);
  exact->cg[2] = c2 * (g.x1 * g.x2 + g.y1 * g.y2);
  const Wide c_wide = wide(c_), gx1 = wide(static_cast<long double>(initial_leaders[1].x()) - initial_leaders[0].x()),
             gy1 = wide(static_cast<long double>(initial_leaders[1].y()) - initial_leaders[0].y()),
             gx2 = wide(static_cast<long double>(initial_leaders[2].x()) - initial_leaders[0].x()),
             gy2 = wide(static_cast<long double>(initial_leaders[2].y()) - initial_leaders[0].y());
  const Wide c2_wide = c_wide * c_wide;
  exact->cg_wide[0] = c2_wide * (gx1 * gx1 + gy1 * gy1);
  exact->cg_wide[1] = c2_wide * (gx2 * gx2 + gy2 * gy2);
  exact->cg_wide[2] = c2_wide * (gx1 * gx2 + gy1 * gy2);
  for (int k = 0; k < 3; ++k)
    exact->cg_is_double = exact->cg_is_double && std::isfinite(cg_[k].v) && equal(exact->cg[k], Dyadic(cg_[k].v));
  det0_sign_ = (g.x1 * g.y2 - g.x2 * g.y1).sign();
  exact_ = std::move(exact);
}

DeformationVerdict DeformationBound::decide(const Vec2* from3, const Vec2* to3, bool want_witness) const {
  for (int l = 0; l < 3; ++l)
    if (!(from3[l].allFinite() && to3[l].allFinite())) return counted({false, 0.0, false, DecisionStage::Filter});
  // Stage 1: plain floating point. |each edge| <= m, so every entry of N has magnitude at most
  // n = 2 m^2 + |c^2 G|, T's coefficients 2 n and P's 2 n^2 (each Bernstein coefficient of a
  // product is a weighted average of products, weights summing to 1): the error bounds of the
  // Tracked model (polynomial.hpp) with these magnitudes, whatever the values.
  const Edges a(from3), b(to3);
  const double m = std::max(a.max_abs(), b.max_abs());
  const double n = 2 * m * m + cg_mag_;
  const Quadratic n11{a.x1 * a.x1 + a.y1 * a.y1 - cg_[0].v, a.x1 * b.x1 + a.y1 * b.y1 - cg_[0].v,
                      b.x1 * b.x1 + b.y1 * b.y1 - cg_[0].v};
  const Quadratic n22{a.x2 * a.x2 + a.y2 * a.y2 - cg_[1].v, a.x2 * b.x2 + a.y2 * b.y2 - cg_[1].v,
                      b.x2 * b.x2 + b.y2 * b.y2 - cg_[1].v};
  const Quadratic n12{a.x1 * a.x2 + a.y1 * a.y2 - cg_[2].v,
                      0.5 * (a.x1 * b.x2 + b.x1 * a.x2 + a.y1 * b.y2 + b.y1 * a.y2) - cg_[2].v,
                      b.x1 * b.x2 + b.y1 * b.y2 - cg_[2].v};
  const double t[3] = {n11.b0 + n22.b0, n11.b1 + n22.b1, n11.b2 + n22.b2};
  double p[5];
  determinant_quartic(n11, n22, n12, p);
  const double det0 = (a.x1 * a.y2 - a.x2 * a.y1) * det0_sign_;
  const double err_t = rounding_error_bound(2 * n), err_p = rounding_error_bound(2 * n * n),
               err_det = rounding_error_bound(2 * m * m);
  if (!std::isfinite(err_p)) return counted(exact_roots(from3, to3, want_witness));  // overflow
  if (det0 < -err_det || t[0] < -err_t || p[0] < -err_p) return counted(fails(0.0, DecisionStage::Filter));
  const bool t_ok = t[0] > err_t && t[1] > err_t && t[2] > err_t;
  const bool p_ok = p[0] > err_p && p[1] > err_p && p[2] > err_p && p[3] > err_p && p[4] > err_p;
  if (det0 > err_det && t_ok && p_ok) return counted({true, -1.0, true, DecisionStage::Filter});
  if (!want_witness && (t[2] < -err_t || p[4] < -err_p)) return counted(fails(1.0, DecisionStage::Filter));

  const Polynomials polys = tracked_polynomials(from3, to3);
  DeformationVerdict v = tracked(polys, want_witness);
  if (v.decided) return counted(v);
  v = exact_ends(polys, from3, to3, want_witness);
  if (v.decided) return counted(v);
  return counted(exact_roots(from3, to3, want_witness));
}

DeformationBound::Polynomials DeformationBound::tracked_polynomials(const Vec2* from3, const Vec2* to3) const {
  const Edges a(from3), b(to3);
  auto linear = [](double v0, double v1) -> TrackedCoeffs { return {tracked_input(v0), tracked_input(v1)}; };
  const TrackedCoeffs x1 = linear(a.x1, b.x1), y1 = linear(a.y1, b.y1), x2 = linear(a.x2, b.x2),
                      y2 = linear(a.y2, b.y2);
  auto entry = [](const TrackedCoeffs& u, const TrackedCoeffs& v, const TrackedCoeffs& w, const TrackedCoeffs& z,
                  const Tracked& cg) {
    const TrackedCoeffs uv = bernstein_product<1, 1>(u, v), wz = bernstein_product<1, 1>(w, z);
    TrackedCoeffs out{};
    for (int i = 0; i <= 2; ++i) out[i] = uv[i] + wz[i] - cg;
    return out;
  };
  const TrackedCoeffs n11 = entry(x1, x1, y1, y1, cg_[0]), n22 = entry(x2, x2, y2, y2, cg_[1]),
                      n12 = entry(x1, x2, y1, y2, cg_[2]);
  TrackedCoeffs t{}, p{};
  for (int i = 0; i <= 2; ++i) t[i] = n11[i] + n22[i];
  const TrackedCoeffs main = bernstein_product<2, 2>(n11, n22), off = bernstein_product<2, 2>(n12, n12);
  for (int i = 0; i <= 4; ++i) p[i] = main[i] - off[i];
  return {to_bound(t, 2), to_bound(p, 4), to_bound({x1[0] * y2[0] - x2[0] * y1[0], {}, {}, {}, {}}, 0)};
}

DeformationVerdict DeformationBound::tracked(const Polynomials& polys, bool want_witness) const {
  // Stage 2: per-value rounding magnitudes and Bernstein subdivision (geometry/polynomial.hpp).
  const SignCertificate ct = certify_nonnegative(polys.t, want_witness);
  const SignCertificate cp = certify_nonnegative(polys.p, want_witness);
  // A proven failure decides, the earliest of the proven ones when asked for.
  const bool t_fails = !ct.holds && ct.decided && ct.finite, p_fails = !cp.holds && cp.decided && cp.finite;
  if (t_fails || p_fails)
    return fails(t_fails && p_fails ? std::min(ct.witness, cp.witness) : (t_fails ? ct.witness : cp.witness),
                 DecisionStage::Tracked);
  if (!ct.holds || !cp.holds) return undecided(DecisionStage::Tracked);
  // N >= 0 with c > 0 throughout: det Q never vanishes, and its sign is that of det D(0) det D0.
  const double signed_det0 = polys.det0.b[0] * det0_sign_;
  if (signed_det0 > polys.det0.err) return {true, -1.0, true, DecisionStage::Tracked};
  if (signed_det0 < -polys.det0.err) return fails(0.0, DecisionStage::Tracked);
  return undecided(DecisionStage::Tracked);
}

DeformationVerdict DeformationBound::exact_ends(const Polynomials& polys, const Vec2* from3, const Vec2* to3,
                                                bool want_witness) const {
  // Stage 3: the end values exactly, then the ends split off (polynomial.hpp's split_off_ends).
  const EndSigns s0 = exact_->end_signs(from3, cg_, det0_sign_);
  if (s0.det <= 0 || s0.t < 0 || s0.p < 0) return fails(0.0, DecisionStage::ExactEnds);
  // A translation keeps N constant: the step is valid exactly when its start is. The edges are
  // equal exactly when their roundings and rounding errors are (TwoSum's error is exact).
  auto same_edge = [&](int l, int axis) {
    const double a = from3[l][axis], b = -from3[0][axis], c = to3[l][axis], d = -to3[0][axis];
    const double s1 = a + b, s2 = c + d;
    return s1 == s2 && sum_error(a, b, s1) == sum_error(c, d, s2);
  };
  if (same_edge(1, 0) && same_edge(1, 1) && same_edge(2, 0) && same_edge(2, 1))
    return {true, -1.0, true, DecisionStage::ExactEnds};
  const EndSigns s1 = exact_->end_signs(to3, cg_, det0_sign_);
  const int t0 = s0.t, p0 = s0.p, t1 = s1.t, p1 = s1.p;
  if (t1 < 0 || p1 < 0)  // the earliest failure may be inside: the exact roots find it
    return want_witness ? undecided(DecisionStage::ExactEnds) : fails(1.0, DecisionStage::ExactEnds);

  // Both ends satisfy the bound exactly. Split off the ends that floating point could not resolve.
  DeformationVerdict verdict;
  auto settle = [&](const BernsteinBound& b, int sign0, int sign1) {
    Settled s;
    const SignCertificate whole = certify_nonnegative(b, want_witness);
    if (whole.holds) return Settled{Settled::Holds, -1};
    const bool left = within_rounding(b, 0), right = within_rounding(b, b.degree);
    if (!left && !right) return s;
    const SignCertificate rest = certify_nonnegative(split_off_ends(b, left, right), want_witness);
    if (rest.holds) return Settled{Settled::Holds, -1};
    // With the split-off ends exactly 0, b has R's sign inside (0, 1).
    const bool proven = !rest.holds && rest.decided && rest.finite && rest.witness > 0 && rest.witness < 1;
    if (proven && (!left || sign0 == 0) && (!right || sign1 == 0)) return Settled{Settled::Fails, rest.witness};
    return s;
  };
  const Settled st = settle(polys.t, t0, t1), sp = settle(polys.p, p0, p1);
  if (st.state == Settled::Fails || sp.state == Settled::Fails) {
    const double w =
        std::min(st.state == Settled::Fails ? st.witness : 2.0, sp.state == Settled::Fails ? sp.witness : 2.0);
    return fails(w, DecisionStage::ExactEnds);
  }
  if (st.state == Settled::Holds && sp.state == Settled::Holds) return {true, -1.0, true, DecisionStage::ExactEnds};
  // A root of higher multiplicity at an end (a tangential touch): the whole polynomials exactly, in
  // checked doubles when no operation rounds, else in dyadic numbers; their end roots divided out.
  auto settle_exactly = [&](auto& ops, const auto* cg_num) {
    using Num = typename std::decay_t<decltype(ops)>::Num;
    Num tc[3], pc[5];
    exact_coefficients(ops, from3, to3, cg_num, tc, pc);
    if (!ops.exact()) return false;
    const int dt = strip_end_roots(ops, tc, 2), dp = strip_end_roots(ops, pc, 4);
    if (!ops.exact()) return false;
    // Both ends were checked non-negative; a stripped polynomial negative at an end is negative
    // just inside it: a violation (the exact roots give its earliest witness when one is asked for).
    for (const auto& [c, d] : {std::pair<const Num*, int>{tc, dt}, std::pair<const Num*, int>{pc, dp}}) {
      if (d < 0) continue;
      Num at_one = c[0];
      for (int i = 1; i <= d; ++i) at_one = ops.add(at_one, c[i]);
      if (ops.sign(c[0]) >= 0 && ops.sign(at_one) >= 0) continue;
      if (want_witness) return false;
      verdict = fails(ops.sign(c[0]) < 0 ? 0.0 : 1.0, DecisionStage::ExactEnds);
      return true;
    }
    const Settled et = settle_stripped(ops, tc, dt, want_witness), ep = settle_stripped(ops, pc, dp, want_witness);
    if (et.state == Settled::Unknown || ep.state == Settled::Unknown) return false;
    if (et.state == Settled::Holds && ep.state == Settled::Holds)
      verdict = {true, -1.0, true, DecisionStage::ExactEnds};
    else
      verdict =
          fails(std::min(et.state == Settled::Fails ? et.witness : 2.0, ep.state == Settled::Fails ? ep.witness : 2.0),
                DecisionStage::ExactEnds);
    return true;
  };
  CheckedDoubles doubles;
  const double cg_double[3] = {cg_[0].v, cg_[1].v, cg_[2].v};
  if (exact_->cg_is_double && settle_exactly(doubles, cg_double)) return verdict;
  DyadicNumbers dyadics;
  if (settle_exactly(dyadics, exact_->cg)) return verdict;
  return undecided(DecisionStage::ExactEnds);
}

DeformationVerdict DeformationBound::exact_roots(const Vec2* from3, const Vec2* to3, bool want_witness) const {
  // Stage 4: the same polynomials with rational coefficients, in the power basis of beta.
  auto edge = [&](int l, int axis) {
    const Rational e0 = rational(from3[l][axis]) - rational(from3[0][axis]);
    const Rational e1 = rational(to3[l][axis]) - rational(to3[0][axis]);
    return linear_polynomial(e0, e1 - e0);
  };
  const RationalPolynomial x1 = edge(1, 0), y1 = edge(1, 1), x2 = edge(2, 0), y2 = edge(2, 1);
  auto initial_edge = [&](int l, int axis) { return rational(initial_[l][axis]) - rational(initial_[0][axis]); };
  const Rational gx1 = initial_edge(1, 0), gy1 = initial_edge(1, 1), gx2 = initial_edge(2, 0), gy2 = initial_edge(2, 1);
  const Rational c_sq = rational(c_) * rational(c_);
  auto constant = [](const Rational& v) { return linear_polynomial(v, 0); };
  const RationalPolynomial n11 = x1 * x1 + y1 * y1 - constant(c_sq * (gx1 * gx1 + gy1 * gy1));
  const RationalPolynomial n22 = x2 * x2 + y2 * y2 - constant(c_sq * (gx2 * gx2 + gy2 * gy2));
  const RationalPolynomial n12 = x1 * x2 + y1 * y2 - constant(c_sq * (gx1 * gx2 + gy1 * gy2));
  const Rational det0 = x1.c[0] * y2.c[0] - x2.c[0] * y1.c[0];
  if (!(det0_sign_ > 0 ? det0 > 0 : det0 < 0)) return fails(0.0, DecisionStage::ExactRoots);
  const ExactSign st = exact_nonnegative(n11 + n22, want_witness);
  const ExactSign sp = exact_nonnegative(n11 * n22 - n12 * n12, want_witness);
  if (!st.decided || !sp.decided) return undecided(DecisionStage::ExactRoots);
  if (st.holds && sp.holds) return {true, -1.0, true, DecisionStage::ExactRoots};
  return fails(!st.holds && !sp.holds ? std::min(st.witness, sp.witness) : (st.holds ? sp.witness : st.witness),
               DecisionStage::ExactRoots);
}

}  // namespace mccd
