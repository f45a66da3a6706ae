#pragma once
/// Admissible, consistent heuristics for the joint grid A* (docs/planning.md#heuristics).
///
/// States are 6m grid coordinates: (i, k) of leader l of cluster j at positions 6j + 2l, +1.
///
/// * Lattice (joint cost): on the free lattice where every coordinate moves by -1, 0 or +1 per
///   step at cost s sqrt(#coordinates moved), s = min(dx, dy), the exact cost-to-go is
///   h* = s sum_{t>=1} sqrt(#{j : n_j >= t}), n_j = |coordinate j - its goal|.
///   Proof: a schedule is a 0/1 matrix (coordinates x steps) with row sums >= n_j. Its column
///   sums are majorised by the conjugate partition of n (Gale-Ryser), and sum_t sqrt(c_t) is
///   Schur-concave, so moving every unfinished coordinate in every step is optimal. Every real
///   step is such a lattice step (8 moves; 4 moves are a subset) at cost >= s sqrt(#moved), and
///   every real path is a lattice path: h* is admissible; being an exact cost-to-go of a
///   relaxation it is consistent. With 4 moves a leader moves one cell along one axis per step
///   (squared length >= s^2), so the same argument applies to the 3m leaders' Manhattan
///   distances n_l instead of the 6m coordinates: a stronger bound for that move set.
/// * Obstacle-aware (joint cost): d_l = shortest path length of leader l alone to its goal
///   through grid nodes and edges that keep distance >= delta + eps from every NFZ (a leader is a
///   vertex of its triangle, so every valid step moves it along such an edge). For a joint path
///   with per-step leader lengths v_t, sum_t ||v_t||_2 >= ||sum_t v_t||_2 >= ||d||_2 (Minkowski;
///   each leader's total length is >= d_l), so h_obs = ||d||_2 is admissible; |d_l(q) - d_l(q')|
///   <= |step of l| makes it consistent. The maximum of consistent heuristics is consistent.
/// * Sum cost: sum_l d_l (obstacle-aware), or sum of octile / Manhattan distances (lattice), or of
///   Euclidean distances: each is a sum of per-leader consistent bounds.
/// A leader whose goal cannot be reached in its own graph gives h = +inf: the state is dead.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mccd/planning/grid.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd {

class Heuristic {
 public:
  /// `goal` holds the 6m goal coordinates. Builds the per-leader distance fields (one Dijkstra
  /// per leader over the grid) when the heuristic kind needs them.
  Heuristic(const StepChecker& checker, const Grid& grid, const std::vector<Cell>& goal,
            const PlannerSettings& settings);

  /// h of a joint state of 6m coordinates (metres); +inf when a leader cannot reach its goal.
  double operator()(const Cell* state) const;

  /// Leader l's obstacle-aware distance to its goal from node (i, k) (metres, +inf unreachable).
  double leader_distance(int leader, int i, int k) const {
    return fields_[static_cast<std::size_t>(leader) * nodes_ + static_cast<std::size_t>(k) * grid_.nx + i];
  }
  bool has_leader_fields() const { return !fields_.empty(); }
  /// Lower bound on (cost of the current step) + h*(after it) for an operator-decomposition
  /// node: leaders before `first_free` have moved (squared step length so far `assigned_sq`),
  /// the rest may still move. A coordinate moving towards its goal lowers h* by at most
  /// s (sqrt(c_t - a_t + 1) - sqrt(c_t - a_t)) (c_t: coordinates at distance >= t, a_t: free ones
  /// at exactly t; the marginal gains within a layer grow, so this is their maximum); moving
  /// away never lowers it. With r free coordinates moving, the step costs >= sqrt(assigned_sq +
  /// s^2 r): the bound is the minimum over r of that plus h* minus the r largest gains.
  double lattice_completion_bound(const Cell* state, int first_free, double assigned_sq) const;
  /// Bytes held by the distance fields.
  std::size_t memory_bytes() const { return fields_.size() * sizeof(float); }

 private:
  friend class ClusterSwap;
  double lattice(const Cell* state) const;
  /// Lattice counts per leader: 2 with 8 moves (its axis distances to its goal), 1 with 4 moves
  /// (a leader moves one cell per step along one axis: their sum, its Manhattan distance).
  int counts_per_leader() const { return settings_.moves == MoveSet::Four ? 1 : 2; }
  /// Leader `leader`'s counts_per_leader() lattice counts at node (i, k), written to out.
  void leader_counts(int leader, int i, int k, int* out) const {
    const int nx = std::abs(i - goal_[2 * leader]), ny = std::abs(k - goal_[2 * leader + 1]);
    if (counts_per_leader() == 1) {
      out[0] = nx + ny;
    } else {
      out[0] = nx;
      out[1] = ny;
    }
  }
  void build_fields(const StepChecker& checker);

  const Grid& grid_;
  std::vector<Cell> goal_;
  PlannerSettings settings_;
  int leaders_ = 0;
  double step_ = 1;               // min(dx, dy)
  std::vector<double> sqrt_int_;  // sqrt(k), k = 0..6m
  std::vector<double> weight_;    // sqrt(k) - sqrt(k - 1), k = 1..6m (weight_[0] = 0)
  std::vector<float> fields_;     // leaders_ x (nx * ny)
  std::size_t nodes_ = 0;         // nx * ny
};

/// Fast heuristic parts of children that differ from a base state only in one cluster's
/// coordinates (the operator-decomposition expansion): the other clusters' part is computed once
/// per expansion, and each of the cluster's leaders' parts once per leader move, so that a child
/// (leader moves a, b, c of leader_moves()) costs three table lookups. Joint cost, lattice and
/// obstacle-aware parts, exactly as Heuristic computes them.
class ClusterSwap {
 public:
  explicit ClusterSwap(const Heuristic& h);
  /// Base state (6m coordinates) and the cluster whose coordinates the children change.
  void prepare(const Cell* base, int cluster);
  /// True when leader l's move a stays on the grid; its new cells are cells(l, a)[0..1].
  bool inside(int l, int a) const { return part(l, a).inside; }
  const Cell* cells(int l, int a) const { return part(l, a).cells; }
  /// Lattice h* of the child whose leaders took moves a, b, c.
  double lattice(int a, int b, int c) const;
  /// Sum of d_l^2 over the cluster's three leaders in that child (+inf when one is cut off).
  double cluster_distance_sq(int a, int b, int c) const {
    return part(0, a).distance_sq + part(1, b).distance_sq + part(2, c).distance_sq;
  }
  double before_sq = 0;  ///< sum of d_l^2 over clusters before `cluster` (+inf when cut off)
  double after_sq = 0;   ///< the same over clusters after it

 private:
  struct LeaderPart {
    Cell cells[2] = {0, 0};
    bool inside = false;
    int counts[2] = {0, 0};  // the leader's lattice counts (1 with 4 moves, 2 with 8)
    // Per count: count << 32 | how many of the other clusters' counts are >= it.
    std::int64_t packed[2] = {0, 0};
    double distance_sq = 0;  // d_l^2 (+inf when cut off)
  };
  const LeaderPart& part(int l, int a) const { return parts_[static_cast<std::size_t>(l * moves_ + a)]; }

  const Heuristic& h_;
  int cluster_ = 0;
  int moves_ = 0;                  // leader moves per leader
  int per_leader_ = 2;             // lattice counts per leader
  std::vector<LeaderPart> parts_;  // 3 x moves_
  std::vector<int> others_;        // the other clusters' counts, decreasing
  std::vector<double> shifted_;    // (3 per_leader_ + 1) x (others + 1): see prepare()
};

}  // namespace mccd
