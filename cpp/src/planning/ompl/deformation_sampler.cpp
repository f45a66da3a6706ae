#include "deformation_sampler.hpp"

#include <algorithm>
#include <cmath>

#include "mccd/deformation/affine_map.hpp"

namespace mccd::ompl_detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

Triangle cluster_triangle(const std::vector<Vec2>& config, int j) {
  return {config[3 * j], config[3 * j + 1], config[3 * j + 2]};
}

// Angle of the rotation R in Q = R U (det Q > 0): atan2 of the antisymmetric over the symmetric part.
double polar_angle(const Mat2& Q) { return std::atan2(Q(1, 0) - Q(0, 1), Q(0, 0) + Q(1, 1)); }

Mat2 rotation(double angle) {
  Mat2 R;
  R << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return R;
}

}  // namespace

DeformationSampler::DeformationSampler(const ob::StateSpace* space, const StepChecker& checker,
                                       const std::vector<Vec2>& start, const std::vector<Vec2>& goal)
    : ob::StateSampler(space), airspace_(checker.problem().airspace), coordinates_(space) {
  const SafetyProblem& problem = checker.problem();
  for (int j = 0; j < checker.num_clusters(); ++j) {
    const ClusterSafety& c = problem.clusters[static_cast<std::size_t>(j)];
    Cluster out;
    const Vec2 centroid = (c.initial_leaders[0] + c.initial_leaders[1] + c.initial_leaders[2]) / 3.0;
    for (int l = 0; l < 3; ++l)
      out.offsets[static_cast<std::size_t>(l)] = c.initial_leaders[static_cast<std::size_t>(l)] - centroid;
    const Mat2 q_start = affine_map(c.initial_leaders, cluster_triangle(start, j)).Q;
    const Mat2 q_goal = affine_map(c.initial_leaders, cluster_triangle(goal, j)).Q;
    // lambda1 >= lambda_min by construction; the range has the rigid shape (1) inside it, as far
    // above as lambda_min is below, and covers the start's and goal's stretches.
    out.stretch_lo = c.lambda_min;
    out.stretch_hi = std::max({2.0 - c.lambda_min, singular_values(q_start).y(), singular_values(q_goal).y()});
    const double from = polar_angle(q_start);
    const double turn = std::remainder(polar_angle(q_goal) - from, 2 * kPi);  // in [-pi, pi]
    out.angle_lo = from + std::min(0.0, turn) - kPi / 4;
    out.angle_hi = from + std::max(0.0, turn) + kPi / 4;
    clusters_.push_back(out);
  }
}

void DeformationSampler::sampleUniform(ob::State* state) {
  // A share of plain uniform samples keeps every free configuration in the support, so the
  // planners' probabilistic completeness and asymptotic optimality still hold.
  if (rng_.uniform01() < kUniformShare) {
    coordinates_.sampleUniform(state);
    return;
  }
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (std::size_t j = 0; j < clusters_.size(); ++j) {
    const Cluster& c = clusters_[j];
    const Mat2 axes = rotation(rng_.uniformReal(0, kPi));
    const Vec2 stretch(rng_.uniformReal(c.stretch_lo, c.stretch_hi), rng_.uniformReal(c.stretch_lo, c.stretch_hi));
    const Mat2 Q = rotation(rng_.uniformReal(c.angle_lo, c.angle_hi)) * axes * stretch.asDiagonal() * axes.transpose();
    std::array<Vec2, 3> leaders{};
    Vec2 reach = Vec2::Zero();  // how far the leaders reach from the centroid, per axis
    for (std::size_t l = 0; l < 3; ++l) {
      leaders[l] = Q * c.offsets[l];
      reach = reach.cwiseMax(leaders[l].cwiseAbs());
    }
    // A centroid that keeps the triangle inside the airspace when it fits, else anywhere.
    const auto coordinate = [this](double lo, double hi, double r) {
      return lo + r <= hi - r ? rng_.uniformReal(lo + r, hi - r) : rng_.uniformReal(lo, hi);
    };
    const Vec2 centroid(coordinate(airspace_.xmin, airspace_.xmax, reach.x()),
                        coordinate(airspace_.ymin, airspace_.ymax, reach.y()));
    for (std::size_t l = 0; l < 3; ++l) {
      v[6 * j + 2 * l] = centroid.x() + leaders[l].x();
      v[6 * j + 2 * l + 1] = centroid.y() + leaders[l].y();
    }
  }
}

void DeformationSampler::sampleUniformNear(ob::State* state, const ob::State* near, double distance) {
  coordinates_.sampleUniformNear(state, near, distance);
}

void DeformationSampler::sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) {
  coordinates_.sampleGaussian(state, mean, stdDev);
}

}  // namespace mccd::ompl_detail
