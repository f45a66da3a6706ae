#pragma once
/// The alternative planner (docs/planning.md#ompl-planners): OMPL's sampling-based planners in the continuous joint
/// leader space R^{6m}, bounded by the airspace, with the A*'s own certified checks.
///
/// * state validity = every condition of a valid step (docs/safety.md) at one configuration
///   (StepChecker::is_valid_configuration);
/// * motion validity = every condition certified for every beta of the straight joint segment
///   (StepChecker::is_valid_step), never OMPL's discretised motion check;
/// * objective = path length in R^{6m}, which is the P44 cost of the A*;
/// * exact start and goal: the plan starts and ends at them bit for bit.
///
/// This header is OMPL-free. Without OMPL the build still has it: plan_ompl() then throws
/// NotAvailableError (have_ompl() in build_info.hpp tells which build this is).
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mccd/core/enum_names.hpp"
#include "mccd/core/types.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/safety/step_checker.hpp"

namespace mccd {

/// The OMPL planners offered; their names are the ones used after "ompl-" on the command line.
enum class OmplPlanner { RrtStar, InformedRrtStar, PrmStar, BitStar, AitStar, RrtConnect };
template <>
struct EnumNames<OmplPlanner> {
  static constexpr const char* what = "ompl planner";
  static constexpr std::array<std::pair<OmplPlanner, const char*>, 6> items{
      {{OmplPlanner::RrtStar, "rrtstar"},
       {OmplPlanner::InformedRrtStar, "informed-rrtstar"},
       {OmplPlanner::PrmStar, "prmstar"},
       {OmplPlanner::BitStar, "bitstar"},
       {OmplPlanner::AitStar, "aitstar"},
       {OmplPlanner::RrtConnect, "rrtconnect"}}};
};

/// How the OMPL planners draw states of the joint leader space.
enum class OmplSampler {
  /// Every leader coordinate uniform in the airspace (OMPL's default): almost every sample breaks
  /// the deformation bound or a clearance once there are a few clusters.
  Uniform,
  /// Per cluster: a centroid in the airspace, a rotation, and a stretch U with eigenvalues in
  /// [lambda_min, max(2 - lambda_min, the start's and goal's)] along a random axis, applied to the
  /// cluster's reference triangle, which then meets the deformation bound by construction; one
  /// sample in ten is Uniform, so the support is still the whole space (docs/planning.md#ompl-planners).
  Deformation,
};
template <>
struct EnumNames<OmplSampler> {
  static constexpr const char* what = "ompl sampler";
  static constexpr std::array<std::pair<OmplSampler, const char*>, 2> items{
      {{OmplSampler::Uniform, "uniform"}, {OmplSampler::Deformation, "deformation"}}};
};

/// True for the planners that keep improving their plan until the budget ends; RRT-Connect stops at
/// its first plan (and is then simplified by default), so its result depends on the budget.
constexpr bool is_anytime(OmplPlanner planner) { return planner != OmplPlanner::RrtConnect; }

/// Settings of one OMPL run.
struct OmplSettings {
  OmplPlanner planner = OmplPlanner::RrtStar;
  double time_limit_s = 10;  ///< wall-clock budget of the whole call (> 0, finite)
  /// Seed of ompl::RNG, in [1, 2^32 - 1]; runs are repeatable in a fresh process.
  std::int64_t seed = 1;
  /// Run OMPL's PathSimplifier on the remaining budget after the planner returns (always
  /// re-certified by the motion validator). Unset: only for planners that are not anytime.
  std::optional<bool> simplify;
  /// Stop early once the plan's cost is within this fraction of ||goal - start|| (the length of
  /// the straight joint segment, a lower bound on every plan): such a plan is provably that close
  /// to the optimum. 0 disables it (the planner then uses its whole budget).
  double optimality_tolerance = 1e-3;
  /// Stop (status MemoryLimit unless a plan was found) when the process's resident memory has
  /// grown by more than this during the call (MB).
  double max_memory_mb = std::numeric_limits<double>::infinity();
  /// Longest tree edge of the RRT family (m in R^{6m}); 0 keeps OMPL's default (a fifth of the
  /// space's extent). The other planners have no such parameter and ignore it.
  double range = 0;
  /// The state sampler of every planner (informed samplers use it until the first plan).
  OmplSampler sampler = OmplSampler::Deformation;
  /// Throws InvalidInputError naming the field.
  void validate() const;
  /// Whether this run simplifies: `simplify`, or when unset, !is_anytime(planner).
  bool simplifies() const { return simplify.value_or(!is_anytime(planner)); }
};

/// Plans from `start` to `goal` (3m leader positions each, anywhere in the airspace). Throws
/// InvalidInputError for malformed input, NotAvailableError without OMPL. Sampling planners
/// cannot prove infeasibility: an invalid start or goal is NoSolution (with a diagnosis), a
/// budget that ends without a plan is TimeLimit (or MemoryLimit), an anytime planner's budget
/// that ends with a plan is Solved. `progress` is called about every 0.25 s; returning false
/// stops the run.
PlanResult plan_ompl(const StepChecker& checker, const std::vector<Vec2>& start, const std::vector<Vec2>& goal,
                     const OmplSettings& settings, const ProgressCallback& progress = {});

/// OMPL's PathSimplifier (shortcutting, B-spline smoothing, vertex collapsing) on a certified path of
/// waypoints (3m leaders each), with the OMPL runs' certified motion validator, for up to
/// `time_limit_s`: a baseline for the convex refinement (docs/planning.md#refinement). The result
/// starts and ends at the same configurations, every step re-certified; a simplified path that
/// does not certify, or is not shorter, gives the input back. Throws InvalidInputError for an
/// input that is not certified, NotAvailableError without OMPL.
std::vector<std::vector<Vec2>> simplify_path_ompl(const StepChecker& checker,
                                                  const std::vector<std::vector<Vec2>>& waypoints,
                                                  double time_limit_s = 1.0, std::int64_t seed = 1);

/// `count` states drawn by the sampler a run with `sampler` and `seed` uses (3m leaders each): what
/// the planners see, for tests and plots. Throws NotAvailableError without OMPL.
std::vector<std::vector<Vec2>> sample_ompl_states(const StepChecker& checker, const std::vector<Vec2>& start,
                                                  const std::vector<Vec2>& goal, OmplSampler sampler, int count,
                                                  std::int64_t seed = 1);

}  // namespace mccd
