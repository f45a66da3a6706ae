#pragma once
/// Optimal A* over the joint configuration of all leaders on the grid (docs/planning.md, paper §5).
///
/// Search nodes are joint states (6m grid coordinates). A step moves every leader by one of
/// leader_moves(settings.moves) (not all staying); it is accepted only when the StepChecker
/// certifies it for every beta (docs/safety.md). The result is optimal for settings.cost.
///
/// Structure (docs/planning.md#code-structure): a search core (cpp/src/planning/search/search_core)
/// over the joint environment (joint_environment: the accelerations below), with the diagnosis,
/// incumbent and anytime searches around it here.
///
/// Accelerations, each optional and each keeping the optimum (tests compare the costs):
/// * operator decomposition (OD) at cluster level: a full node's expansion assigns cluster 0's
///   move, then cluster 1's, ... through intermediate nodes, so only 9^3 (or 5^3) children are
///   made per node instead of 9^(3m). Intermediate nodes carry an admissible f (the P44 cost is
///   not additive, so Standley's additive intermediate g would be wrong): with S_a the squared
///   step length assigned so far and R the largest squared length the unassigned leaders can
///   still add, the step costs sqrt(S_a + S_r) >= sqrt(S_a + R) - sqrt(R) + sqrt(S_r), and a
///   consistent h gives h(q_mixed) <= sqrt(S_r) + h(q'); so f_int = g + sqrt(S_a + R) - sqrt(R) +
///   h(q_mixed) never exceeds the f of a completion. Intermediate nodes are never merged (the
///   pending pair checks depend on the parent's positions).
/// * per-cluster move cache: a cluster's own conditions (airspace, deformation, NFZs) depend on
///   that cluster's positions and move only, so each verdict is computed once per (cluster,
///   positions, move); cross-cluster checks run only for pairs of per-cluster-valid moves, and
///   the StepChecker's bounding boxes accept far pairs at once.
///
/// Tie-breaking (so the same input gives the same plan, byte for byte): the open list pops the
/// smallest f; among equal f the larger g (deeper node); then the node generated first. Moves are
/// enumerated cluster by cluster, leader by leader, in leader_moves() order.
#include <vector>

#include "mccd/planning/grid.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd {

/// Plans from `start` to `goal` (3m leader positions each, on grid nodes). Throws
/// InvalidInputError for malformed input (sizes, off-grid points, bad settings); a problem
/// without a plan, or a limit that is hit, is reported through PlanResult::status.
PlanResult plan_astar(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                      const std::vector<Vec2>& goal, const PlannerSettings& settings,
                      const ProgressCallback& progress = {});

}  // namespace mccd
