#pragma once
// The reference environment (exhaustive_search.hpp): every certified joint step, h = 0.
#include <array>
#include <map>
#include <utility>
#include <vector>

#include "cluster_moves.hpp"
#include "mccd/safety/step_checker.hpp"
#include "search_core.hpp"

namespace mccd::search {

class ExhaustiveEnvironment final : public Environment {
 public:
  ExhaustiveEnvironment(const StepChecker& checker, const Grid& grid, const PlannerSettings& settings);

  double heuristic(const Cell*) override { return 0; }
  // Every child at once: nothing is left for a later expansion.
  Deferred expand(SearchCore& core, int node, double lo, double hi) override;
  std::optional<Deferred> expand_intermediate(SearchCore&, const Entry&, double) override {
    return std::nullopt;  // it makes no intermediate nodes
  }
  double memory_bytes() const override { return memo_bytes_; }

 private:
  // The moves of cluster j from `cells` that stay on the grid and pass its own conditions.
  const std::vector<std::uint16_t>& valid_moves(PlanStats& stats, int j, const Cell* cells);
  Vec2 position(const Cell* cells, int leader) const { return grid_.point(cells[2 * leader], cells[2 * leader + 1]); }

  const StepChecker& checker_;
  const Grid& grid_;
  CostKind cost_;
  std::vector<std::array<int, 2>> leader_moves_;
  std::vector<ClusterMove> moves_;
  std::map<std::pair<int, std::array<Cell, 6>>, std::vector<std::uint16_t>> memo_;
  double memo_bytes_ = 0;
};

}  // namespace mccd::search
