#pragma once
/// Exact sign decisions for polynomials of degree <= 4 on [0, 1] with rational coefficients, the
/// last stage of the certifier's filtered predicates (docs/safety.md#exact-decisions).
///
/// The floating-point stages decide every case whose answer is not within their rounding error of
/// the threshold. What is left are the exact touches: a polynomial that vanishes at an end, has a
/// double root inside, or is identically zero (a rigid translation with lambda_min = 1). Bernstein
/// subdivision cannot prove p >= 0 at a double root in any arithmetic, so this stage counts roots
/// instead: Sturm sequences of the square-free part, in exact rational arithmetic (GMP's mpq
/// through Boost.Multiprecision; every double is a rational, so the inputs are exact). It costs
/// tens of microseconds and runs only where nothing cheaper decides.
#include <array>
#include <boost/multiprecision/gmp.hpp>

namespace mccd {

using Rational = boost::multiprecision::mpq_rational;

/// p(x) = c[0] + c[1] x + ... + c[4] x^4 with exact rational coefficients.
struct RationalPolynomial {
  std::array<Rational, 5> c{};
  /// Degree of the highest non-zero coefficient; -1 for the zero polynomial.
  int degree() const;
  Rational operator()(const Rational& x) const;
};

/// a + b x.
RationalPolynomial linear_polynomial(const Rational& a, const Rational& b);
RationalPolynomial operator+(const RationalPolynomial& p, const RationalPolynomial& q);
RationalPolynomial operator-(const RationalPolynomial& p, const RationalPolynomial& q);
/// Throws std::logic_error when the product's degree exceeds 4.
RationalPolynomial operator*(const RationalPolynomial& p, const RationalPolynomial& q);
RationalPolynomial operator*(const Rational& k, const RationalPolynomial& p);

/// The exact verdict on p >= 0 over [0, 1].
struct ExactSign {
  bool holds = true;    ///< p(x) >= 0 for every x in [0, 1], proven exactly
  double witness = -1;  ///< when !holds: an x in [0, 1] with p(x) < 0 (exactly, whenever that x is a double)
  bool decided = true;  ///< false only when the root isolation exceeded its bisection budget (rejected)
};

/// Decides p(x) >= 0 on [0, 1] exactly. When it fails, the witness lies in the left-most interval
/// where p < 0, within 2^-34 of its left end when want_witness (otherwise wherever the sign was
/// first seen negative).
ExactSign exact_nonnegative(const RationalPolynomial& p, bool want_witness = true);

}  // namespace mccd
