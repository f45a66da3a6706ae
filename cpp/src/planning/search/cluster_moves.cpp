#include "cluster_moves.hpp"

#include <cmath>

namespace mccd::search {

std::vector<ClusterMove> cluster_moves(const Grid& grid, MoveSet set) {
  const auto& lm = leader_moves(set);
  const int n = static_cast<int>(lm.size());
  std::vector<ClusterMove> out;
  out.reserve(static_cast<std::size_t>(n * n * n));
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        ClusterMove mv;
        const int ids[3] = {a, b, c};
        for (int l = 0; l < 3; ++l) {
          mv.leader[static_cast<std::size_t>(l)] = static_cast<std::uint8_t>(ids[l]);
          const auto& d = lm[static_cast<std::size_t>(ids[l])];
          const double sx = d[0] * grid.dx, sy = d[1] * grid.dy;
          mv.squared += sx * sx + sy * sy;
          mv.length += std::sqrt(sx * sx + sy * sy);
        }
        out.push_back(mv);
      }
  return out;
}

}  // namespace mccd::search
