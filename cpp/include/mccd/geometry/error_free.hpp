#pragma once
/// Error-free checks of one floating-point operation (the certifier's exact-when-nothing-rounds
/// shortcuts: grid coordinates and a dyadic lambda_min make every value a short dyadic number).
#include <cmath>

namespace mccd {

/// The exact rounding error of s = fl(a + b) (Knuth's TwoSum): a + b = s + sum_error(a, b, s)
/// exactly, for any finite a and b, subnormals included (sums of doubles never underflow inexactly).
inline double sum_error(double a, double b, double s) {
  const double bb = s - a;
  return (a - (s - bb)) + (b - bb);
}

/// Whether p = fl(a * b) is exact. fma's remainder is itself exact only above 2^-969; below, it can
/// round to 0 and hide a rounded or flushed product, so anything smaller that is not an exact zero
/// counts as rounded.
inline bool product_exact(double a, double b, double p) {
  return std::fma(a, b, -p) == 0 && (std::abs(p) >= 0x1p-969 || a == 0 || b == 0);
}

}  // namespace mccd
