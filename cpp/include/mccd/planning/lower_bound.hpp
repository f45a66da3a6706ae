#pragma once
/// Proven lower bounds on the cost of every certified plan, whatever planner made it
/// (docs/planning.md#lower-bounds). A plan's joint cost is sum_t ||q_t - q_(t-1)||_2 over its
/// steps, q in R^(6m) (the leaders' coordinates); its sum cost is the sum of the leaders' path
/// lengths.
///
/// * Straight line: sum_t ||q_t - q_(t-1)|| >= ||q_goal - q_start|| (triangle inequality).
/// * Obstacle-aware: in a certified plan every leader of cluster j keeps distance >= r_j =
///   delta_j + eps_j from every NFZ at every instant (it is a vertex of its leading triangle), so
///   its path avoids the open offset O = {x : dist(x, NFZ) < r_j}. The polygon
///   C = conv{v + r_j n_e : v a vertex of the NFZ, e an edge at v, n_e its outward unit normal}
///   has its points in the closed offset (a convex set holding each v + r_j n_e), so int C is
///   inside int(closed offset) = O: the path avoids int C. Its length is therefore at least d_l,
///   the shortest path from the leader's start to its goal in the plane minus the union of those
///   interiors: a visibility-graph path through the vertices of the C's. For the joint cost, with
///   per-step leader displacements v_(t,l): sum_t ||v_t||_2 >= ||(sum_t |v_(t,l)|)_l||_2 >= ||d||_2
///   (Minkowski's inequality, then each leader's path length >= d_l). For the sum cost, sum_l d_l.
///   Every float decision is taken in the direction that can only shorten a path (a segment is
///   blocked only when it enters an interior by more than a tolerance), and the result is scaled
///   by (1 - 1e-12) to absorb the rounding of the sums: the bound stays a lower bound.
#include <vector>

#include "mccd/core/types.hpp"
#include "mccd/safety/safety_problem.hpp"

namespace mccd {

struct PlanLowerBounds {
  double straight_line = 0;             ///< ||goal - start|| in R^(6m) (joint) or the sum of leader distances
  double obstacle_aware = 0;            ///< ||d||_2 (joint) or sum_l d_l (sum); +inf when a goal is unreachable
  std::vector<double> leader_distance;  ///< d_l per leader (3m values, m)
  /// The tighter of the two.
  double best() const { return obstacle_aware > straight_line ? obstacle_aware : straight_line; }
};

/// Lower bounds for `problem`'s leaders moving from `start` to `goal` (3m points each).
/// `sum_cost`: bounds on the sum of leader path lengths instead of the joint cost.
/// Throws InvalidInputError when the sizes do not match the problem or a point is not finite.
PlanLowerBounds plan_lower_bounds(const SafetyProblem& problem, const std::vector<Vec2>& start,
                                  const std::vector<Vec2>& goal, bool sum_cost = false);

/// The shortest path length from a to b in the plane avoiding the interiors of `obstacles`
/// (convex, counter-clockwise), taking every float decision towards a shorter path (see above);
/// +inf when b cannot be reached. Exposed for the tests (brute force on small cases).
double shortest_path_avoiding(const Vec2& a, const Vec2& b, const std::vector<std::vector<Vec2>>& obstacles);

/// The convex polygon C of the header comment for an NFZ and clearance r (counter-clockwise).
std::vector<Vec2> inscribed_offset(const ConvexPolygon& nfz, double r);

}  // namespace mccd
