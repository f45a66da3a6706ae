#include "mccd/geometry/dyadic.hpp"

#include <cmath>
#include <stdexcept>

namespace mccd {

Dyadic::Dyadic(double x) {
  if (!std::isfinite(x)) throw std::domain_error("Dyadic: not a finite number");
  if (x == 0) return;
  int k = 0;
  const double f = std::frexp(x, &k);
  m = static_cast<long long>(std::ldexp(f, 53));  // exact: 53 significant bits
  e = static_cast<long>(k) - 53;
}

Dyadic operator*(const Dyadic& a, const Dyadic& b) {
  Dyadic r;
  if (a.m == 0 || b.m == 0) return r;
  r.m = a.m * b.m;
  r.e = a.e + b.e;
  return r;
}

namespace {
// a + s b, exactly: the term with the larger exponent is shifted up to the smaller one's.
Dyadic add_signed(const Dyadic& a, const Dyadic& b, int s) {
  if (b.m == 0) return a;
  Dyadic r;
  if (a.m == 0) {
    r.m = s > 0 ? b.m : -b.m;
    r.e = b.e;
    return r;
  }
  if (a.e >= b.e) {
    r.m = a.m << static_cast<unsigned>(a.e - b.e);
    r.m += s > 0 ? b.m : -b.m;
    r.e = b.e;
  } else {
    r.m = b.m << static_cast<unsigned>(b.e - a.e);
    if (s < 0) r.m = -r.m;
    r.m += a.m;
    r.e = a.e;
  }
  return r;
}
}  // namespace

Dyadic operator+(const Dyadic& a, const Dyadic& b) { return add_signed(a, b, 1); }
Dyadic operator-(const Dyadic& a, const Dyadic& b) { return add_signed(a, b, -1); }

}  // namespace mccd
