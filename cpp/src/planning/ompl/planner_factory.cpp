#include "planner_factory.hpp"

#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <memory>

#include "mccd/core/errors.hpp"

namespace mccd::ompl_detail {

namespace og = ompl::geometric;

namespace {
template <class Planner>
ompl::base::PlannerPtr with_range(const ompl::base::SpaceInformationPtr& si, double range) {
  auto planner = std::make_shared<Planner>(si);
  if (range > 0) planner->setRange(range);
  return planner;
}
}  // namespace

// OMPL's defaults otherwise (goal bias 0.05, rewiring factor 1.1, k-nearest, ...): the benchmark
// compares the planners as OMPL ships them.
PlannerChoice make_planner(const std::string& name, const ompl::base::SpaceInformationPtr& si, double range) {
  // RRT*, Informed RRT* and BIT* report every improvement through OMPL's intermediate-solution
  // callback; PRM* and AIT* (OMPL 1.5) do not, so their "best cost" property is probed.
  if (name == "rrtstar") return {with_range<og::RRTstar>(si, range), CostProbeThread::None, true};
  if (name == "informed-rrtstar") return {with_range<og::InformedRRTstar>(si, range), CostProbeThread::None, true};
  if (name == "prmstar") return {std::make_shared<og::PRMstar>(si), CostProbeThread::Helper, true};
  // OMPL's BIT* defaults to k-nearest connections, which OMPL names "kBITstar".
  if (name == "bitstar") return {std::make_shared<og::BITstar>(si, "kBITstar"), CostProbeThread::None, true};
  if (name == "aitstar") return {std::make_shared<og::AITstar>(si), CostProbeThread::Solver, true};
  if (name == "rrtconnect") return {with_range<og::RRTConnect>(si, range), CostProbeThread::None, false};
  throw InvalidInputError("ompl: unknown planner '" + name + "'");
}

}  // namespace mccd::ompl_detail
