#pragma once
/// Static distance predicates between points, segments and convex polygons (orientation-free).
#include <limits>

#include "mccd/core/types.hpp"

namespace mccd {

/// Squared distance from p to the segment [a, b].
double point_segment_distance_sq(const Vec2& p, const Vec2& a, const Vec2& b);

/// Distance between segments [a0, a1] and [b0, b1] (0 when they intersect).
double segment_segment_distance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1);

/// True when the closed convex polygons a (na vertices) and b (nb vertices) share a point.
/// Separating-axis test on both polygons' edge normals; vertex order may be either way.
bool convex_polygons_overlap(const Vec2* a, int na, const Vec2* b, int nb);

/// Euclidean distance between two closed convex polygons: 0 when they overlap, else the
/// smallest vertex-to-edge distance (the distance of disjoint convex polygons is attained there).
double convex_polygon_distance(const Vec2* a, int na, const Vec2* b, int nb);

/// Whether |gap| >= r is proven in floating point, for a gap whose components are exact or rounded
/// once (a difference of doubles): the comparisons keep a margin of 8 ulps for the roundings of the
/// gap, the squares and their sum. False for anything not finite, and where r * r could underflow
/// or overflow (the squared test would then be meaningless): the callers' exact tests decide those.
inline bool norm_at_least(const Vec2& gap, double r) {
  constexpr double slack = 1 + 8 * std::numeric_limits<double>::epsilon();
  if (!(gap.allFinite() && std::isfinite(r))) return false;
  if (gap.x() >= r * slack || gap.y() >= r * slack) return true;  // one axis is enough (no squaring)
  const double r_sq = r * r;
  if (!(r_sq >= 0x1p-900 && r_sq < 0x1p900)) return false;
  return gap.squaredNorm() >= r_sq * slack;
}

/// Distance from box [lo1, hi1] to box [lo2, hi2] (0 when they overlap).
inline double box_distance(const Vec2& lo1, const Vec2& hi1, const Vec2& lo2, const Vec2& hi2) {
  const Vec2 gap = (lo2 - hi1).cwiseMax(lo1 - hi2).cwiseMax(Vec2::Zero());
  return gap.norm();
}

}  // namespace mccd
