#pragma once
/// The planning lattice: a uniform grid over the airspace and the per-leader moves (SPEC §5).
#include <array>
#include <string>
#include <vector>

#include "mccd/core/types.hpp"

namespace mccd {

/// Grid nodes (x0 + i dx, y0 + k dy), 0 <= i < nx, 0 <= k < ny.
struct Grid {
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
  int nx = 0, ny = 0;
  /// Throws InvalidInputError unless spacings are positive, values finite and 1 <= nx, ny <= 32767.
  void validate() const;
  Vec2 point(int i, int k) const { return Vec2(x0 + i * dx, y0 + k * dy); }
  /// Indices of the node at p, or throws InvalidInputError naming `what` when p is off-grid
  /// (relative tolerance 1e-9 of the spacing) or outside the grid.
  std::array<int, 2> cell_of(const Vec2& p, const std::string& what) const;
};

/// Which per-leader moves a step may use.
enum class MoveSet {
  Eight,  ///< hx, hy in {-1, 0, 1} (P33; staying included)
  Four,   ///< additionally at most one of hx, hy non-zero
};
MoveSet parse_move_set(int moves);  ///< 8 or 4; throws InvalidInputError otherwise

/// Per-leader moves in a fixed order (the order is part of the documented tie-breaking).
const std::vector<std::array<int, 2>>& leader_moves(MoveSet moves);

}  // namespace mccd
