#include "mccd/geometry/exact_polynomial.hpp"

#include <stdexcept>
#include <vector>

namespace mccd {

namespace {

// Coefficients c[i] of x^i with no trailing zeros; empty is the zero polynomial.
using Poly = std::vector<Rational>;

// Bisections allowed while isolating roots. Distinct roots of these polynomials lie at least
// 2^-(a few hundred) apart (their coefficients have a few hundred bits), so the budget is never
// reached by an input from doubles; if it were, the answer is "undecided" (rejected).
constexpr int kBisectionBudget = 20000;
// The witness of a failure is moved to within 2^-34 (about 6e-11) of the failing interval's left end.
constexpr int kWitnessBits = 34;

void trim(Poly& p) {
  while (!p.empty() && p.back() == 0) p.pop_back();
}

Rational eval(const Poly& p, const Rational& x) {
  Rational v = 0;
  for (auto it = p.rbegin(); it != p.rend(); ++it) v = v * x + *it;
  return v;
}

int sign_at(const Poly& p, const Rational& x) {
  const Rational v = eval(p, x);
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

Poly derivative(const Poly& p) {
  Poly d;
  for (std::size_t i = 1; i < p.size(); ++i) d.push_back(Rational(static_cast<long long>(i)) * p[i]);
  trim(d);
  return d;
}

// Long division of a by b (b non-zero): a = q b + r with deg r < deg b.
void divide(Poly a, const Poly& b, Poly* quotient, Poly* remainder) {
  Poly q(a.size() >= b.size() ? a.size() - b.size() + 1 : 0);
  while (!a.empty() && a.size() >= b.size()) {
    const std::size_t shift = a.size() - b.size();
    const Rational k = a.back() / b.back();
    q[shift] = k;
    for (std::size_t i = 0; i < b.size(); ++i) a[i + shift] -= k * b[i];
    a.pop_back();  // the leading term cancels exactly
    trim(a);
  }
  trim(q);
  if (quotient != nullptr) *quotient = std::move(q);
  if (remainder != nullptr) *remainder = std::move(a);
}

Poly gcd(Poly a, Poly b) {
  while (!b.empty()) {
    Poly r;
    divide(a, b, nullptr, &r);
    a = std::move(b);
    b = std::move(r);
  }
  return a;
}

// The Sturm sequence of a square-free polynomial: S, S', then minus the remainders.
struct Sturm {
  std::vector<Poly> chain;
  explicit Sturm(const Poly& s) {
    chain.push_back(s);
    Poly d = derivative(s);
    while (!d.empty()) {
      chain.push_back(d);
      Poly r;
      divide(chain[chain.size() - 2], chain.back(), nullptr, &r);
      for (Rational& c : r) c = -c;
      d = std::move(r);
    }
  }
  // Sign changes of the sequence at x, zeros skipped.
  int variations(const Rational& x) const {
    int changes = 0, last = 0;
    for (const Poly& p : chain) {
      const int s = sign_at(p, x);
      if (s == 0) continue;
      if (last != 0 && s != last) ++changes;
      last = s;
    }
    return changes;
  }
  // Distinct roots in the half-open interval (a, b] (Sturm's theorem, valid at roots too: the
  // sequence's variation at a root equals that just to its right).
  int roots_in(const Rational& a, const Rational& b) const { return variations(a) - variations(b); }
};

// One root of the square-free part: exactly at `hi` (exact), or the only root in (lo, hi) with
// S(hi) != 0 (isolated).
struct Root {
  Rational lo, hi;
  bool exact = false;
};

struct Isolation {
  const Sturm& sturm;
  std::vector<Root> roots;
  int budget = kBisectionBudget;

  // Roots in (a, b], `count` of them, in increasing order.
  bool isolate(const Rational& a, const Rational& b, int count) {
    if (count == 0) return true;
    if (--budget < 0) return false;
    if (count == 1) {
      roots.push_back({a, b, sign_at(sturm.chain[0], b) == 0});
      if (roots.back().exact) roots.back().lo = b;
      return true;
    }
    const Rational m = (a + b) / 2;
    const int left = sturm.roots_in(a, m);
    return isolate(a, m, left) && isolate(m, b, count - left);
  }
};

}  // namespace

int RationalPolynomial::degree() const {
  for (int i = 4; i >= 0; --i)
    if (c[static_cast<std::size_t>(i)] != 0) return i;
  return -1;
}

Rational RationalPolynomial::operator()(const Rational& x) const {
  Rational v = 0;
  for (int i = 4; i >= 0; --i) v = v * x + c[static_cast<std::size_t>(i)];
  return v;
}

RationalPolynomial linear_polynomial(const Rational& a, const Rational& b) {
  RationalPolynomial p;
  p.c[0] = a;
  p.c[1] = b;
  return p;
}

RationalPolynomial operator+(const RationalPolynomial& p, const RationalPolynomial& q) {
  RationalPolynomial r;
  for (std::size_t i = 0; i < 5; ++i) r.c[i] = p.c[i] + q.c[i];
  return r;
}

RationalPolynomial operator-(const RationalPolynomial& p, const RationalPolynomial& q) {
  RationalPolynomial r;
  for (std::size_t i = 0; i < 5; ++i) r.c[i] = p.c[i] - q.c[i];
  return r;
}

RationalPolynomial operator*(const RationalPolynomial& p, const RationalPolynomial& q) {
  const int dp = p.degree(), dq = q.degree();
  RationalPolynomial r;
  if (dp < 0 || dq < 0) return r;
  if (dp + dq > 4) throw std::logic_error("RationalPolynomial: product of degree above 4");
  for (int i = 0; i <= dp; ++i)
    for (int j = 0; j <= dq; ++j)
      r.c[static_cast<std::size_t>(i + j)] += p.c[static_cast<std::size_t>(i)] * q.c[static_cast<std::size_t>(j)];
  return r;
}

RationalPolynomial operator*(const Rational& k, const RationalPolynomial& p) {
  RationalPolynomial r;
  for (std::size_t i = 0; i < 5; ++i) r.c[i] = k * p.c[i];
  return r;
}

ExactSign exact_nonnegative(const RationalPolynomial& polynomial, bool want_witness) {
  Poly p(polynomial.c.begin(), polynomial.c.end());
  trim(p);
  if (p.empty()) return {};  // identically zero: p >= 0 holds with equality
  if (p.size() == 1) return p[0] > 0 ? ExactSign{} : ExactSign{false, 0.0, true};
  // The square-free part has the same distinct roots; p keeps one sign between consecutive ones.
  Poly s;
  divide(p, gcd(p, derivative(p)), &s, nullptr);
  const Sturm sturm(s);
  Isolation iso{sturm, {}};
  const Rational zero = 0, one = 1;
  // The roots in [0, 1], left to right: 0 itself (outside the half-open intervals Sturm counts), then (0, 1].
  const bool root_at_zero = sign_at(s, zero) == 0;
  if (root_at_zero) iso.roots.push_back({zero, zero, true});
  if (!iso.isolate(zero, one, sturm.roots_in(zero, one))) return {false, 0.5, false};

  // One sample point in each interval of [0, 1] between roots, left to right: 0 unless it is a
  // root, then a point just right of each root that is not 1. p is non-zero at every sample.
  auto failing = [&](const Rational& x) { return eval(p, x) < 0; };
  const Rational resolution = one / Rational(1LL << kWitnessBits);
  // A failure just right of the root x, given that (x, x + d] holds no root: x + d, moved left.
  auto right_of = [&](const Rational& x, Rational d) {
    if (want_witness)
      while (d > resolution) d /= 2;
    return ExactSign{false, (x + d).convert_to<double>(), true};
  };
  if (!root_at_zero && failing(zero)) return {false, 0.0, true};
  for (std::size_t i = 0; i < iso.roots.size(); ++i) {
    Root root = iso.roots[i];
    if (root.exact) {
      if (root.hi == one) break;
      // The first x + d, halving d, with no root in (x, x + d]: beyond x, before the next root.
      const Rational x = root.hi;
      Rational d = (i + 1 < iso.roots.size() ? iso.roots[i + 1].hi : one) - x;
      while (sturm.roots_in(x, x + d) != 0) d /= 2;
      if (failing(x + d)) return right_of(x, d);
      continue;
    }
    if (!failing(root.hi)) continue;
    if (!want_witness) return {false, root.hi.convert_to<double>(), true};
    // Narrow (lo, hi) around the root; hi stays in the failing interval (no root in (root, hi]).
    while (root.hi - root.lo > resolution) {
      const Rational m = (root.lo + root.hi) / 2;
      if (sign_at(s, m) == 0) return right_of(m, root.hi - m);  // the root is m itself
      if (sturm.roots_in(root.lo, m) == 0)
        root.lo = m;
      else
        root.hi = m;
    }
    return {false, root.hi.convert_to<double>(), true};
  }
  return {};
}

}  // namespace mccd
