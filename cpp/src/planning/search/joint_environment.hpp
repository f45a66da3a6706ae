#pragma once
// The A*'s environment (docs/planning.md#accelerations; the proofs are in joint_astar.hpp): the
// children of a joint state by operator decomposition and partial expansion, the per-cluster
// move cache and its ordered enumeration, the certified pair checks and the heuristic with its
// table-driven child parts (ClusterSwap).
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cluster_moves.hpp"
#include "mccd/planning/heuristics.hpp"
#include "mccd/safety/step_checker.hpp"
#include "search_core.hpp"

namespace mccd::search {

class JointEnvironment final : public Environment {
 public:
  JointEnvironment(const StepChecker& checker, const Grid& grid, const std::vector<Cell>& goal,
                   const PlannerSettings& settings);

  const Heuristic& heuristic_model() const { return heuristic_; }

  double heuristic(const Cell* cells) override { return heuristic_(cells); }
  Deferred expand(SearchCore& core, int node, double lo, double hi) override;
  std::optional<Deferred> expand_intermediate(SearchCore& core, const Entry& e, double hi) override;
  double memory_bytes() const override;
  // Drops the intermediate nodes (a new SearchCore starts; the move cache stays valid).
  void clear_intermediates();

 private:
  struct ClusterKey {
    std::array<Cell, 6> cells;
    int cluster;
    bool operator==(const ClusterKey& o) const { return cluster == o.cluster && cells == o.cells; }
  };
  struct ClusterKeyHash {
    std::size_t operator()(const ClusterKey& k) const;
  };
  // Per cluster configuration: two bits per move (known, valid) and, built on first use, the
  // moves that stay on the grid with reachable goals, by squared length class, then by the
  // leaders' summed squared obstacle-aware distances (the order of the obstacle bound in a class).
  struct MoveVerdicts {
    std::vector<std::uint64_t> known, valid;
    std::vector<std::uint16_t> order;
    std::vector<std::uint16_t> class_end;  // order[class_end[c - 1] .. class_end[c]) is class c
  };
  struct Intermediate {
    int parent;      // full node whose expansion this continues
    double partial;  // squared length (joint) or summed length (sum) assigned so far
    double f;        // its own f (a lower bound on every completion)
  };

  Deferred expand_level(SearchCore& core, int parent, int level, double partial, double f_node, double lo, double hi);
  void candidate_moves(SearchCore& core, int level, const Cell* old_k, const ClusterSwap& swap, bool last, double g,
                       double partial, double hi, Deferred& next, std::vector<std::uint16_t>& out);
  void build_order(const ClusterSwap& swap, MoveVerdicts& v);
  bool cluster_ok(PlanStats& stats, int j, const Cell* old_cells, std::size_t mi, const Triangle& from3,
                  const Triangle& to3);
  MoveVerdicts& verdicts(int j, const Cell* cells);
  double step_cost(double partial) const;
  double partial_bound(double partial, int assigned) const;
  Vec2 position(const Cell* cells, int leader) const { return grid_.point(cells[2 * leader], cells[2 * leader + 1]); }
  const Cell* inter_state(int i) const { return inter_pool_.data() + static_cast<std::size_t>(i) * width_; }

  const StepChecker& checker_;
  const Grid& grid_;
  PlannerSettings s_;
  int m_, width_;
  Heuristic heuristic_;
  std::vector<ClusterMove> moves_;
  std::vector<double> rest_sq_;  // per assigned count: the largest squared length the others can add
  std::size_t words_ = 0;        // 64-bit words per move bitset

  std::vector<Intermediate> inters_;
  std::vector<Cell> inter_pool_;
  bool fast_joint_ = false;                             // joint cost with lattice parts: use ClusterSwap
  bool has_fields_ = false;                             // obstacle-aware leader distances available
  std::vector<ClusterSwap> swap_;                       // per level: the children's heuristic parts and cells
  std::vector<std::vector<std::uint16_t>> candidates_;  // per level: the moves an expansion looks at
  int leader_move_count_ = 0;
  std::vector<std::uint64_t> picked_;     // candidate_moves(): the moves picked, as bits
  bool ordered_ = false;                  // enumerate moves by obstacle bound (MoveVerdicts::order)
  std::vector<double> class_squared_;     // the distinct squared lengths of cluster moves, increasing
  std::vector<std::uint8_t> move_class_;  // per move: its index in class_squared_
  std::size_t order_bytes_ = 0;           // held by MoveVerdicts::order and class_end
  std::vector<Cell> scratch_;             // per level: the joint state being assembled
  std::vector<Cell> parent_scratch_;      // per level: the expanded full node's state
  std::unordered_map<ClusterKey, MoveVerdicts, ClusterKeyHash> cache_;
};

}  // namespace mccd::search
