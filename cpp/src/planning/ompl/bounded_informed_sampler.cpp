#include "bounded_informed_sampler.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace mccd::ompl_detail {

namespace ob = ompl::base;

namespace {

class BoundedInformedSampler final : public ob::InformedSampler {
 public:
  BoundedInformedSampler(const ob::ProblemDefinitionPtr& pdef, unsigned attempts, std::function<bool()> stopped)
      : ob::InformedSampler(pdef, attempts),
        direct_(std::make_shared<ob::PathLengthDirectInfSampler>(pdef, attempts)),
        uniform_(space_->allocStateSampler()),  // the run's sampler (OmplSettings::sampler)
        stopped_(std::move(stopped)) {}

  bool sampleUniform(ob::State* state, const ob::Cost& maxCost) override {
    // Before a first plan there is nothing to inform: the run's own sampler, not OMPL's uniform one.
    if (!stopped_() && !std::isfinite(maxCost.value())) {
      uniform_->sampleUniform(state);
      return true;
    }
    if (!stopped_() && direct_->sampleUniform(state, maxCost)) return true;
    return fall_back(state);
  }
  bool sampleUniform(ob::State* state, const ob::Cost& minCost, const ob::Cost& maxCost) override {
    if (!stopped_() && direct_->sampleUniform(state, minCost, maxCost)) return true;
    return fall_back(state);
  }
  bool hasInformedMeasure() const override { return direct_->hasInformedMeasure(); }
  double getInformedMeasure(const ob::Cost& currentCost) const override {
    return direct_->getInformedMeasure(currentCost);
  }

 private:
  // False: the state is not an informed sample (RRT* then draws again, AIT*/BIT* 1.5 use it anyway).
  bool fall_back(ob::State* state) {
    if (stopped_() && probDefn_->getStartStateCount() > 0)
      space_->copyState(state, probDefn_->getStartState(0));
    else
      uniform_->sampleUniform(state);
    return false;
  }

  ob::InformedSamplerPtr direct_;
  ob::StateSamplerPtr uniform_;
  std::function<bool()> stopped_;
};

}  // namespace

BoundedPathLengthObjective::BoundedPathLengthObjective(const ob::SpaceInformationPtr& si, std::function<bool()> stopped)
    : ob::PathLengthOptimizationObjective(si), stopped_(std::move(stopped)) {}

ob::InformedSamplerPtr BoundedPathLengthObjective::allocInformedStateSampler(const ob::ProblemDefinitionPtr& probDefn,
                                                                             unsigned int maxNumberCalls) const {
  return std::make_shared<BoundedInformedSampler>(probDefn, std::min(maxNumberCalls, kInformedSampleAttempts),
                                                  stopped_);
}

}  // namespace mccd::ompl_detail
