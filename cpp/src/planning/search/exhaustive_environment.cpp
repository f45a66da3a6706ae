#include "exhaustive_environment.hpp"

#include <algorithm>
#include <cmath>

namespace mccd::search {

ExhaustiveEnvironment::ExhaustiveEnvironment(const StepChecker& checker, const Grid& grid,
                                             const PlannerSettings& settings)
    : checker_(checker),
      grid_(grid),
      cost_(settings.cost),
      leader_moves_(leader_moves(settings.moves)),
      moves_(cluster_moves(grid, settings.moves)) {}

const std::vector<std::uint16_t>& ExhaustiveEnvironment::valid_moves(PlanStats& stats, int j, const Cell* cells) {
  std::pair<int, std::array<Cell, 6>> key{j, {}};
  std::copy(cells, cells + 6, key.second.begin());
  auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  std::vector<std::uint16_t> valid;
  Triangle from, to;
  for (int l = 0; l < 3; ++l) from[l] = position(cells, l);
  for (std::size_t mi = 0; mi < moves_.size(); ++mi) {
    bool inside = true;
    for (int l = 0; l < 3 && inside; ++l) {
      const auto& d = leader_moves_[moves_[mi].leader[static_cast<std::size_t>(l)]];
      const int x = cells[2 * l] + d[0], y = cells[2 * l + 1] + d[1];
      inside = x >= 0 && x < grid_.nx && y >= 0 && y < grid_.ny;
      if (inside) to[l] = grid_.point(x, y);
    }
    if (!inside) continue;
    ++stats.step_checks;
    if (checker_.cluster_step_valid(j, from.data(), to.data())) valid.push_back(static_cast<std::uint16_t>(mi));
  }
  memo_bytes_ += static_cast<double>(sizeof(key) + valid.capacity() * sizeof(std::uint16_t) + 64);
  return memo_.emplace(key, std::move(valid)).first->second;
}

Deferred ExhaustiveEnvironment::expand(SearchCore& core, int node, double, double) {
  PlanStats& stats = core.counters();
  const int width = core.width(), m = width / 6;
  const std::vector<Cell> from_cells(core.state(node), core.state(node) + width);  // the pool may move
  const double g = core.g(node);
  std::vector<const std::vector<std::uint16_t>*> lists(static_cast<std::size_t>(m));
  for (int j = 0; j < m; ++j) {
    lists[j] = &valid_moves(stats, j, from_cells.data() + 6 * j);
    if (lists[j]->empty()) return {};
  }
  std::vector<Vec2> from(static_cast<std::size_t>(3 * m)), to(from.size());
  for (int l = 0; l < 3 * m; ++l) from[l] = position(from_cells.data(), l);
  std::vector<Cell> child(from_cells);
  std::vector<std::size_t> pick(static_cast<std::size_t>(m), 0);
  for (;;) {
    if (core.interrupted()) return {};
    double squared = 0, length = 0;
    for (int j = 0; j < m; ++j) {
      const ClusterMove& mv = moves_[(*lists[j])[pick[j]]];
      squared += mv.squared;
      length += mv.length;
      for (int l = 0; l < 3; ++l) {
        const auto& d = leader_moves_[mv.leader[static_cast<std::size_t>(l)]];
        const int at = 6 * j + 2 * l;
        child[at] = static_cast<Cell>(from_cells[at] + d[0]);
        child[at + 1] = static_cast<Cell>(from_cells[at + 1] + d[1]);
      }
    }
    const double g_child = g + (cost_ == CostKind::Joint ? std::sqrt(squared) : length);
    const int found = squared == 0 ? -1 : core.find(child.data());
    if (squared > 0 && (found < 0 || g_child < core.g(found))) {
      for (int l = 0; l < 3 * m; ++l) to[l] = position(child.data(), l);
      bool pairs = true;
      for (int a = 0; a < m && pairs; ++a)
        for (int b = a + 1; b < m && pairs; ++b) {
          ++stats.step_checks;
          pairs = checker_.pair_ok(a, b, &from[3 * a], &to[3 * a], &from[3 * b], &to[3 * b]);
        }
      if (pairs) core.add_child(node, g_child, 0.0, core.key_of(g_child, g), child.data(), found);
    }
    int j = 0;  // the next combination, cluster 0's move fastest
    while (j < m && ++pick[j] == lists[j]->size()) pick[j++] = 0;
    if (j == m) return {};
  }
}

}  // namespace mccd::search
