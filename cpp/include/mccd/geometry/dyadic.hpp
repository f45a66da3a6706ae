#pragma once
/// Exact dyadic numbers m 2^e (m a GMP integer): every finite double is one, and +, - and * of
/// them are exact with no division, so polynomials in doubles evaluate exactly. The certifier's
/// exact stage uses them for end values (docs/safety.md#exact-decisions); they cost about 50 ns an
/// operation, against 700 ns for a normalised rational.
#include <boost/multiprecision/gmp.hpp>

namespace mccd {

struct Dyadic {
  boost::multiprecision::mpz_int m = 0;
  long e = 0;

  Dyadic() = default;
  /// Exact: x = f 2^k with |f| in [0.5, 1), so f 2^53 is an integer. x must be finite.
  explicit Dyadic(double x);

  int sign() const { return m.sign(); }
};

Dyadic operator*(const Dyadic& a, const Dyadic& b);
Dyadic operator+(const Dyadic& a, const Dyadic& b);
Dyadic operator-(const Dyadic& a, const Dyadic& b);

}  // namespace mccd
