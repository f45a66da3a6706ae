#pragma once
// Joint leader configurations <-> OMPL states of R^{6m}: coordinate 2 i + c of the state is
// coordinate c (x, y) of leader i (leader l of cluster j is i = 3 j + l, as in StepChecker).
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <vector>

#include "mccd/core/types.hpp"

namespace mccd::ompl_detail {

namespace ob = ompl::base;

inline void to_config(const ob::State* state, std::vector<Vec2>& config) {
  const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (std::size_t i = 0; i < config.size(); ++i) config[i] = Vec2(v[2 * i], v[2 * i + 1]);
}

inline void from_config(const std::vector<Vec2>& config, ob::State* state) {
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (std::size_t i = 0; i < config.size(); ++i) {
    v[2 * i] = config[i].x();
    v[2 * i + 1] = config[i].y();
  }
}

}  // namespace mccd::ompl_detail
