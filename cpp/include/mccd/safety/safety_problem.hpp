#pragma once
/// What the step certifier needs to know about a scenario (docs/safety.md).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "mccd/core/enum_names.hpp"
#include "mccd/core/types.hpp"
#include "mccd/geometry/convex_polygon.hpp"

namespace mccd {

/// Largest coordinate magnitude (m) a scenario may use: the domain stated for the certifier's
/// guarantee (docs/safety.md#domain-of-the-guarantee). The scenario loader enforces it; the step
/// checker itself stays sound (never a false valid) for any finite input.
constexpr double kCertifierMaxCoordinate = 1e9;

/// Axis-aligned flight area MO = [xmin, xmax] x [ymin, ymax] (metres).
struct Airspace {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  /// Throws InvalidInputError unless all bounds are finite and xmin < xmax, ymin < ymax.
  void validate() const;
  /// Signed clearance of p from the boundary: >= 0 inside, < 0 outside.
  double clearance(const Vec2& p) const;
};

/// One cluster's safety data: its initial leading triangle and Theorem 1's numbers.
struct ClusterSafety {
  Triangle initial_leaders{};  ///< leaders at t0 (any orientation, non-degenerate)
  double lambda_min = 0;       ///< lower bound on lambda1 of U, in (0, 1]
  double delta = 0;            ///< allowed deviation (m), > 0
  double eps = 0;              ///< UAV radius (m), > 0
  std::string name;            ///< used in messages; "cluster <index+1>" when empty
};

/// How the step certifier decides.
enum class CheckMode {
  Certified,  ///< docs/safety.md: every beta in [0, 1], distance conditions (default)
  Paper,      ///< the paper's vertex-only conditions (Props 3-5, P39) at the two waypoints only; unsafe, for comparison
};
template <>
struct EnumNames<CheckMode> {
  static constexpr const char* what = "check mode";
  static constexpr std::array<std::pair<CheckMode, const char*>, 2> items{
      {{CheckMode::Certified, "certified"}, {CheckMode::Paper, "paper"}}};
};

/// Everything the certifier checks against.
struct SafetyProblem {
  Airspace airspace;
  std::vector<ClusterSafety> clusters;
  std::vector<ConvexPolygon> nfzs;
  CheckMode mode = CheckMode::Certified;
  /// Throws InvalidInputError naming the cluster and field that break a rule.
  void validate() const;
  /// Display name of cluster j.
  std::string cluster_name(int j) const;
  /// The same airspace and NFZs with only `clusters` (0-based, in that order), for searches over
  /// some of the clusters; unnamed clusters keep their display names.
  SafetyProblem restricted_to(const std::vector<int>& clusters) const;
};

}  // namespace mccd
