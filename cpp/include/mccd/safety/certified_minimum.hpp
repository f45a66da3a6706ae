#pragma once
/// Certified minimisation of a Lipschitz function on [0, 1], for reporting margins.
#include <functional>

namespace mccd {

/// min over [0, 1] of f, enclosed: lower <= min f <= value = f(argmin).
struct MinimumBound {
  double lower = 0;   ///< certified lower bound (uses the Lipschitz constant)
  double value = 0;   ///< smallest value found
  double argmin = 0;  ///< where `value` was found
};

/// Best-first branch and bound (Piyavskii-style): an interval of width w whose centre has value v
/// cannot go below v - L w / 2. Stops when value - lower <= tolerance or after max_evaluations
/// (the bound stays certified, only looser). `lipschitz` must bound |f(x) - f(y)| / |x - y|.
MinimumBound certified_minimum(const std::function<double(double)>& f, double lipschitz, double tolerance = 1e-7,
                               int max_evaluations = 100000);

}  // namespace mccd
