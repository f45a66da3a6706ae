#pragma once
/// Uniform-cost search over the fully expanded joint graph: the reference the A* is tested
/// against (docs/planning.md#reference-search). A step is every combination of leader moves
/// (settings.moves, not all staying) that the StepChecker certifies: each cluster's own
/// conditions, then every pair of clusters. No heuristic, no operator decomposition, no partial
/// expansion, no incumbents, no diagnosis: the search core of plan_astar over its simplest
/// environment, with the same limits and result. Exponential in the number of clusters (9^3m
/// children per node with 8 moves): for tiny problems.
#include <vector>

#include "mccd/planning/grid.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd {

/// Plans from `start` to `goal` (3m leader positions each, on grid nodes) with settings.moves,
/// settings.cost and the settings' limits (the other settings do not apply). Throws
/// InvalidInputError for malformed input; no plan, or a limit hit, is a PlanResult::status.
PlanResult plan_exhaustive(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                           const std::vector<Vec2>& goal, const PlannerSettings& settings,
                           const ProgressCallback& progress = {});

}  // namespace mccd
