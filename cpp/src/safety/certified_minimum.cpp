#include "mccd/safety/certified_minimum.hpp"

#include <algorithm>
#include <queue>
#include <vector>

namespace mccd {

namespace {
struct Interval {
  double lo, hi, centre_value, bound;
  bool operator<(const Interval& o) const { return bound > o.bound; }  // min-heap on bound
};
}  // namespace

MinimumBound certified_minimum(const std::function<double(double)>& f, double lipschitz, double tolerance,
                               int max_evaluations) {
  MinimumBound best;
  const double f0 = f(0.0), f1 = f(1.0);
  best.value = f0 <= f1 ? f0 : f1;
  best.argmin = f0 <= f1 ? 0.0 : 1.0;
  const double L = std::max(lipschitz, 0.0);
  if (L == 0.0) {  // constant along the step
    best.lower = best.value;
    return best;
  }
  std::priority_queue<Interval> heap;
  auto push = [&](double lo, double hi) {
    const double c = 0.5 * (lo + hi);
    const double v = f(c);
    if (v < best.value) {
      best.value = v;
      best.argmin = c;
    }
    heap.push({lo, hi, v, v - L * (hi - lo) / 2});
  };
  push(0.0, 1.0);
  int evaluations = 3;
  while (!heap.empty()) {
    const Interval top = heap.top();
    if (best.value - top.bound <= tolerance || evaluations >= max_evaluations) break;
    heap.pop();
    const double mid = 0.5 * (top.lo + top.hi);
    push(top.lo, mid);
    push(mid, top.hi);
    evaluations += 2;
  }
  best.lower = heap.empty() ? best.value : std::min(best.value, heap.top().bound);
  return best;
}

}  // namespace mccd
