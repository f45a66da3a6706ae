#pragma once
// The path-length objective with an informed sampler that always returns promptly.
//
// OMPL 1.5's AIT* and BIT* ask the objective for an informed sampler allowed UINT_MAX attempts, and
// PathLengthDirectInfSampler then rejects samples without ever checking the termination condition:
// in R^{6m} (48 dimensions for eight clusters) the prolate hyperspheroid of a first solution lies
// almost entirely outside the airspace box, so one call could reject for minutes, past any budget
// and any Ctrl-C (issue 12). Here every call makes at most a bounded number of attempts (as
// Informed RRT* does by default) and none once the run must stop, and a call that finds no informed
// sample still leaves a usable state: a uniform sample of the box, or, once the run must stop, the
// start state (valid by construction, so BIT*'s loop that waits for valid samples without checking
// the termination condition ends too). Such states only add redundant samples; every path is still
// made of certified steps. Fixing the sampler keeps the run in-process and deterministic under its
// seed (a child process would need the plan and the certified checks marshalled back).
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>

#include <functional>

namespace mccd::ompl_detail {

/// Attempts of one informed sample before falling back (Informed RRT*'s default numSampleAttempts).
constexpr unsigned kInformedSampleAttempts = 100;

class BoundedPathLengthObjective final : public ompl::base::PathLengthOptimizationObjective {
 public:
  /// `stopped` is the run's termination condition (called from the sampling thread).
  BoundedPathLengthObjective(const ompl::base::SpaceInformationPtr& si, std::function<bool()> stopped);

  /// Ignores the planner's `maxNumberCalls` beyond kInformedSampleAttempts.
  ompl::base::InformedSamplerPtr allocInformedStateSampler(const ompl::base::ProblemDefinitionPtr& probDefn,
                                                           unsigned int maxNumberCalls) const override;

 private:
  std::function<bool()> stopped_;
};

}  // namespace mccd::ompl_detail
