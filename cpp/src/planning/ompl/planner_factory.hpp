#pragma once
// One OMPL planner by mccd's name for it, configured as the benchmark documents.
#include <ompl/base/Planner.h>

#include <functional>

#include "mccd/planning/ompl_planner.hpp"

namespace mccd::ompl_detail {

/// Whether and where a planner's "best cost" progress property is read (for planners that do not
/// call OMPL's intermediate-solution callback). It must be read from the thread that writes it:
/// the one that runs solve() (single-threaded planners), or PRM*'s solution-checking thread.
enum class CostProbeThread { Solver, Helper, None };

struct PlannerChoice {
  ompl::base::PlannerPtr planner;
  /// The planner's exact best cost (NaN/inf when none yet), for planners without the
  /// intermediate-solution callback; read only from `probe`'s thread. Empty otherwise.
  std::function<double()> best_cost;
  CostProbeThread probe = CostProbeThread::None;
  bool reports_graph = true;  ///< getPlannerData is safe to call (see AIT* in planner_factory.cpp)
  /// The graph's vertex count without copying the graph (empty: getPlannerData, if reports_graph). PRM*'s
  /// graph copy took 0.3-0.9 s after a 1 s budget on narrow_channel.
  std::function<std::size_t()> vertex_count;
};

/// The OMPL planner `which`; `range` > 0 sets the RRT family's edge length.
PlannerChoice make_planner(OmplPlanner which, const ompl::base::SpaceInformationPtr& si, double range);

}  // namespace mccd::ompl_detail
