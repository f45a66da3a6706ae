#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "mccd/geometry/exact_polynomial.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {

// (x - r) as a rational polynomial.
RationalPolynomial factor(const Rational& r) { return linear_polynomial(-r, 1); }

RationalPolynomial product(const std::vector<Rational>& roots, const Rational& k) {
  RationalPolynomial p = linear_polynomial(k, 0);
  for (const Rational& r : roots) p = p * factor(r);
  return p;
}

constexpr double kResolution = 1.0 / 17179869184.0;  // 2^-34, the witness's promised distance

}  // namespace

TEST_CASE("exact sign: touches that no floating-point test can decide") {
  const Rational third = Rational(1) / 3, half = Rational(1) / 2;
  CHECK(exact_nonnegative(RationalPolynomial{}).holds);                    // identically zero
  CHECK(exact_nonnegative(product({third, third}, 1)).holds);              // double root inside, not dyadic
  CHECK(exact_nonnegative(product({half, half}, 1)).holds);                // double root at a bisection point
  CHECK(exact_nonnegative(product({0, 1}, -1)).holds);                     // x (1 - x): roots at both ends
  CHECK(exact_nonnegative(product({1, 1, 0}, 1)).holds);                   // (x - 1)^2 x
  CHECK(exact_nonnegative(product({third, third, half, half}, 1)).holds);  // two double roots
  CHECK(exact_nonnegative(linear_polynomial(Rational(1) / 1000000000, 0)).holds);

  const ExactSign constant = exact_nonnegative(linear_polynomial(-1, 0));
  CHECK_FALSE(constant.holds);
  CHECK(constant.witness == 0.0);
  // (x - 1/3)^2 (1/2 - x) < 0 just after 1/2: the witness is there, proven negative.
  const RationalPolynomial after_half = product({third, third, half}, -1);
  const ExactSign a = exact_nonnegative(after_half);
  CHECK_FALSE(a.holds);
  CHECK(a.decided);
  CHECK(a.witness > 0.5);
  CHECK(a.witness <= 0.5 + kResolution);
  CHECK(after_half(Rational(a.witness)) < 0);
  // -x^2 is 0 at 0 and negative right after it.
  const ExactSign b = exact_nonnegative(product({0, 0}, -1));
  CHECK_FALSE(b.holds);
  CHECK(b.witness > 0);
  CHECK(b.witness <= kResolution);
  // -(x - 1/3)^3: negative after 1/3, not a dyadic number.
  const RationalPolynomial cube = product({third, third, third}, -1);
  const ExactSign c = exact_nonnegative(cube);
  CHECK_FALSE(c.holds);
  CHECK(c.witness > 1.0 / 3);
  CHECK(c.witness <= 1.0 / 3 + kResolution);
  CHECK(cube(Rational(c.witness)) < 0);
  // A dip of depth 1e-30 between two close roots.
  const Rational r1 = Rational(1) / 7, r2 = r1 + Rational(1) / 1000000000000000LL;
  const RationalPolynomial dip = product({r1, r2}, 1);
  const ExactSign d = exact_nonnegative(dip);
  CHECK_FALSE(d.holds);
  CHECK(dip(Rational(d.witness)) < 0);
}

TEST_CASE("exact sign agrees with the sign read off the roots, on random factored polynomials") {
  // p = k prod (x - r_i) with dyadic and non-dyadic roots in [-0.5, 1.5], repeated ones among them.
  // The truth: p's sign on each interval between roots is k times the signs of the factors.
  test::Rng rng(11);
  int holds = 0, fails = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const int degree = 1 + static_cast<int>(rng.uniform(0, 4));
    std::vector<Rational> roots;
    for (int i = 0; i < degree; ++i) {
      if (i > 0 && rng.uniform(0, 1) < 0.35) {
        roots.push_back(roots.back());  // a repeated root
        continue;
      }
      const int num = static_cast<int>(rng.uniform(-8, 25)), den = rng.uniform(0, 1) < 0.5 ? 16 : 15;
      roots.push_back(Rational(num) / den);
    }
    const Rational k = rng.uniform(0, 1) < 0.5 ? Rational(-3) / 2 : Rational(2);
    const RationalPolynomial p = product(roots, k);
    // Points where the sign may change, then the sign on every piece of [0, 1].
    std::vector<Rational> cuts{0, 1};
    for (const Rational& r : roots)
      if (r > 0 && r < 1) cuts.push_back(r);
    std::sort(cuts.begin(), cuts.end());
    bool truth = true;
    Rational first_negative = 2;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      if (cuts[i] == cuts[i + 1]) continue;
      const Rational mid = (cuts[i] + cuts[i + 1]) / 2;
      if (p(mid) < 0 && truth) {
        truth = false;
        first_negative = cuts[i];
      }
    }
    if (p(0) < 0 || p(1) < 0) {
      truth = false;
      if (p(0) < 0) first_negative = 0;
    }
    const ExactSign s = exact_nonnegative(p);
    REQUIRE(s.decided);
    CHECK(s.holds == truth);
    if (!s.holds) {
      ++fails;
      CHECK(p(Rational(s.witness)) < 0);
      CHECK(Rational(s.witness) >= first_negative);
      if (first_negative < 2) CHECK(Rational(s.witness) - first_negative <= Rational(kResolution) * 2);
      CHECK_FALSE(exact_nonnegative(p, false).holds);  // the quick verdict agrees
    } else {
      ++holds;
      CHECK(exact_nonnegative(p, false).holds);
    }
  }
  CHECK(holds > 200);
  CHECK(fails > 200);
}

TEST_CASE("rational polynomials: products above degree 4 are refused") {
  const RationalPolynomial q = product({0, 0, 0}, 1);
  CHECK_THROWS_AS(q * q, std::logic_error);
  CHECK((q * linear_polynomial(0, 1)).degree() == 4);
}
