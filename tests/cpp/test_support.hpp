#pragma once
// Small helpers shared by the C++ tests: seeded random numbers and dense-sampling oracles.
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "mccd/core/types.hpp"
#include "mccd/geometry/distance.hpp"

namespace mccd::test {

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vec2 point(double lo, double hi) { return Vec2(uniform(lo, hi), uniform(lo, hi)); }
};

/// The long suite (MCCD_LONG=1, docs/testing.md): the randomised tests run more instances.
inline bool long_mode() {
  const char* value = std::getenv("MCCD_LONG");
  return value != nullptr && std::strcmp(value, "1") == 0;
}

inline Triangle lerp(const Triangle& a, const Triangle& b, double beta) {
  return {(1 - beta) * a[0] + beta * b[0], (1 - beta) * a[1] + beta * b[1], (1 - beta) * a[2] + beta * b[2]};
}

/// Dense-sampling oracle: smallest triangle-polygon distance over n evenly spaced betas.
template <class PolyAt>
double sampled_min(PolyAt&& distance_at, int n = 10001) {
  double best = 1e300;
  for (int i = 0; i < n; ++i) best = std::min(best, distance_at(static_cast<double>(i) / (n - 1)));
  return best;
}

}  // namespace mccd::test
