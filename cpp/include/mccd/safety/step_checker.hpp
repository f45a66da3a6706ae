#pragma once
/// Certified validity of one straight-line joint step, docs/safety.md (paper Definition 1, made
/// sufficient). The A*, the OMPL motion validator, `mccd verify` and the Python analysis all
/// call this code.
///
/// A joint configuration is 3m points: leader l of cluster j at index 3 j + l. During a step
/// every leader moves on p(beta) = (1 - beta) p_from + beta p_to, beta in [0, 1].
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "mccd/core/types.hpp"
#include "mccd/safety/deformation_bound.hpp"
#include "mccd/safety/safety_problem.hpp"

namespace mccd {

/// The four kinds of condition of a valid step (docs/safety.md#a-valid-step).
enum class ConditionKind { Airspace, Deformation, NoFlyZone, ClusterPair };
template <>
struct EnumNames<ConditionKind> {
  static constexpr const char* what = "condition kind";
  static constexpr std::array<std::pair<ConditionKind, const char*>, 4> items{
      {{ConditionKind::Airspace, "airspace"},
       {ConditionKind::Deformation, "deformation"},
       {ConditionKind::NoFlyZone, "nfz"},
       {ConditionKind::ClusterPair, "cluster_pair"}}};
};

/// One condition's verdict over the step, with margins. For each kind the margin is the
/// slack of the condition: Airspace: smallest leader clearance to the boundary (m);
/// Deformation: signed lambda1 - lambda_min (lambda1 taken negative when det Q < 0);
/// NoFlyZone: distance(triangle, NFZ) - (delta + eps) (m); ClusterPair: distance(triangle,
/// triangle) - (delta1 + delta2 + 2 eps) (m). In Paper mode the margins are those of the paper's
/// conditions at the two waypoints.
struct ConditionResult {
  ConditionKind kind = ConditionKind::Airspace;
  int cluster = 0;             ///< 0-based cluster index
  int other = -1;              ///< NFZ index (NoFlyZone) or second cluster (ClusterPair), else -1
  bool satisfied = true;       ///< the certified (or paper-mode) verdict
  bool decided = true;         ///< false: rejected because a grazing contact could not be resolved
  double margin = 0;           ///< smallest slack found over beta (an upper bound on the true minimum)
  double margin_lower = 0;     ///< certified lower bound on the minimum slack
  double beta_at_min = 0;      ///< where `margin` was found
  double violation_beta = -1;  ///< when !satisfied: a beta (near the earliest) where the condition fails; else -1
  std::string description;     ///< e.g. "cluster 1 vs nfz 2: clearance"
};

/// The verdict on a step: valid iff every condition is satisfied.
struct StepCertificate {
  bool valid = true;
  int first_violation = -1;  ///< index into `conditions` of the violation with the smallest violation_beta, or -1
  std::vector<ConditionResult> conditions;
};

/// Empty when the certificate is self-consistent, else what disagrees: a satisfied condition must
/// be decided with margin >= 0 and margin_lower <= margin (all finite); a rejected one must have
/// margin_lower <= 0; `valid` and `first_violation` must match the conditions.
std::string certificate_inconsistency(const StepCertificate& cert);

/// Certifies steps for one SafetyProblem. Predicates are const, allocation-free and thread-safe.
/// Every verdict is direction-independent: a step and its reverse are certified in one canonical
/// endpoint order (lexicographic), so is_valid_step(a, b) == is_valid_step(b, a).
class StepChecker {
 public:
  /// Validates the problem (throws InvalidInputError) and precomputes per-cluster data.
  explicit StepChecker(SafetyProblem problem);

  const SafetyProblem& problem() const { return problem_; }
  int num_clusters() const { return static_cast<int>(clusters_.size()); }
  int num_nfzs() const { return static_cast<int>(problem_.nfzs.size()); }

  // --- fast predicates; from3 / to3 point at cluster j's three leaders --------------------
  // Each returns true when the condition holds for every beta; on failure it writes a beta where
  // the condition fails (or is not proven) to *witness when witness is not null.
  bool airspace_ok(const Vec2* from3, const Vec2* to3, double* witness = nullptr) const;
  bool deformation_ok(int j, const Vec2* from3, const Vec2* to3, double* witness = nullptr,
                      bool* decided = nullptr) const;
  bool nfz_ok(int j, int nfz, const Vec2* from3, const Vec2* to3, double* witness = nullptr,
              bool* decided = nullptr) const;
  bool pair_ok(int j1, int j2, const Vec2* from1, const Vec2* to1, const Vec2* from2, const Vec2* to2,
               double* witness = nullptr, bool* decided = nullptr) const;

  /// Airspace, deformation and every NFZ for cluster j alone (depends on that cluster only).
  bool cluster_step_valid(int j, const Vec2* from3, const Vec2* to3) const;
  /// Every condition of the joint step; `from`, `to` hold 3m points.
  bool is_valid_step(const Vec2* from, const Vec2* to) const;
  bool is_valid_configuration(const Vec2* config) const { return is_valid_step(config, config); }

  /// Full certificate with every condition's margins (slower: margins are minimised to 1e-7).
  StepCertificate certify_step(const Vec2* from, const Vec2* to) const;
  StepCertificate certify_configuration(const Vec2* config) const { return certify_step(config, config); }

 private:
  struct ClusterData {
    Mat2 D0_inv;
    double c = 0;              // lambda_min
    double nfz_clearance = 0;  // delta + eps
  };
  ConditionResult certify_condition(ConditionKind kind, int j, int other, const Vec2* from, const Vec2* to) const;
  /// Fills the margins; returns the rounding allowance they were computed with.
  double fill_margins(ConditionResult& r, const Vec2* from, const Vec2* to) const;
  double pair_clearance(int j1, int j2) const;

  SafetyProblem problem_;
  std::vector<ClusterData> clusters_;
  std::vector<DeformationBound> deformation_;
};

}  // namespace mccd
