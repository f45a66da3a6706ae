#pragma once
// The moves of one cluster on the grid: every combination of its three leaders' moves.
#include <array>
#include <cstdint>
#include <vector>

#include "mccd/planning/grid.hpp"

namespace mccd::search {

struct ClusterMove {
  std::array<std::uint8_t, 3> leader{};  // each leader's move in leader_moves()
  double squared = 0;                    // squared Euclidean length of the move in R^6 (m^2)
  double length = 0;                     // sum of the three leaders' lengths (m)
};

// Every combination of three leader moves in leader_moves() order, the third leader's fastest.
std::vector<ClusterMove> cluster_moves(const Grid& grid, MoveSet set);

}  // namespace mccd::search
