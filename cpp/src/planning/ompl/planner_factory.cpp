#include "planner_factory.hpp"

#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <memory>
#include <utility>

namespace mccd::ompl_detail {

namespace og = ompl::geometric;

namespace {
template <class Planner>
ompl::base::PlannerPtr with_range(const ompl::base::SpaceInformationPtr& si, double range) {
  auto planner = std::make_shared<Planner>(si);
  if (range > 0) planner->setRange(range);
  return planner;
}

// PRM* keeps its best cost in a protected member; its "best cost" progress property prints it
// with only 6 decimals, which would make the exact final cost look like a late improvement.
class PRMstarWithBestCost final : public og::PRMstar {
 public:
  using og::PRMstar::PRMstar;
  double best_cost() const { return bestCost_.value(); }
};

// A planner that reports its improvements through the intermediate-solution callback.
PlannerChoice reporting(ompl::base::PlannerPtr planner) {
  return {std::move(planner), {}, CostProbeThread::None, true};
}
}  // namespace

// OMPL's defaults otherwise (goal bias 0.05, rewiring factor 1.1, k-nearest, ...): the benchmark
// compares the planners as OMPL ships them.
PlannerChoice make_planner(OmplPlanner which, const ompl::base::SpaceInformationPtr& si, double range) {
  // RRT*, Informed RRT* and BIT* report every improvement through OMPL's intermediate-solution
  // callback; PRM* and AIT* (OMPL 1.5) do not, so their best cost is probed.
  switch (which) {
    case OmplPlanner::RrtStar: return reporting(with_range<og::RRTstar>(si, range));
    case OmplPlanner::InformedRrtStar: return reporting(with_range<og::InformedRRTstar>(si, range));
    case OmplPlanner::PrmStar: {
      // PRM* finds solutions on its second thread, which also writes the best cost.
      auto planner = std::make_shared<PRMstarWithBestCost>(si);
      return {planner, [p = planner.get()] { return p->best_cost(); }, CostProbeThread::Helper, true,
              [p = planner.get()] { return static_cast<std::size_t>(p->milestoneCount()); }};
    }
    // OMPL's BIT* defaults to k-nearest connections, which OMPL names "kBITstar".
    case OmplPlanner::BitStar: return reporting(std::make_shared<og::BITstar>(si, "kBITstar"));
    case OmplPlanner::AitStar: {
      // AITstar::getPlannerData (OMPL 1.5 to 2.0) keeps every vertex it reports in a function-static
      // set for the life of the process (with the search graph and the SpaceInformation behind it):
      // a leak per call, so the graph size is not reported for AIT*.
      auto planner = std::make_shared<og::AITstar>(si);
      return {planner, [p = planner.get()] { return p->bestCost().value(); }, CostProbeThread::Solver, false};
    }
    case OmplPlanner::RrtConnect: return reporting(with_range<og::RRTConnect>(si, range));
  }
  return {};  // unreachable: every enumerator is handled above
}

}  // namespace mccd::ompl_detail
