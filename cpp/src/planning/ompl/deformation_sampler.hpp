#pragma once
// A state sampler of the joint leader space that draws every cluster as a deformed copy of its
// reference triangle (OmplSampler::Deformation): centroid, rotation and stretch, with the stretch's
// eigenvalues at or above lambda_min, so the deformation bound holds by construction; a tenth of
// the samples are uniform in the leader box, so no free configuration is left out.
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <array>
#include <vector>

#include "mccd/core/types.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd::ompl_detail {

namespace ob = ompl::base;

/// Fraction of the samples drawn uniformly in the leader box instead.
constexpr double kUniformShare = 0.1;

class DeformationSampler final : public ob::StateSampler {
 public:
  /// `start` and `goal` (3m leaders) bound the rotations drawn: the arc from the start's to the
  /// goal's polar rotation, widened by a quarter turn each way.
  DeformationSampler(const ob::StateSpace* space, const StepChecker& checker, const std::vector<Vec2>& start,
                     const std::vector<Vec2>& goal);

  void sampleUniform(ob::State* state) override;
  /// Near and Gaussian samples perturb leader coordinates as OMPL's default sampler does.
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override;
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override;

 private:
  struct Cluster {
    std::array<Vec2, 3> offsets{};  // reference leaders minus their centroid
    double stretch_lo = 1, stretch_hi = 1;
    double angle_lo = 0, angle_hi = 0;
  };
  std::vector<Cluster> clusters_;
  Airspace airspace_;
  ob::RealVectorStateSampler coordinates_;
};

}  // namespace mccd::ompl_detail
