#pragma once
/// Static distance predicates between points, segments and convex polygons (orientation-free).
#include <cmath>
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

/// Whether |gap| >= r is proven in floating point. `gap_exact`: the gap's components are exact
/// (not rounded differences); then an exact touch (|gap| = r on a grid) is accepted, since the
/// comparisons are exact when no square or sum rounds (checked with fma and TwoSum). Otherwise the
/// comparisons keep a margin of 8 ulps for the roundings of the gap, the squares and their sum.
/// False for anything not finite, and where r * r could underflow or overflow.
inline bool norm_at_least(const Vec2& gap, double r, bool gap_exact) {
  constexpr double slack = 1 + 8 * std::numeric_limits<double>::epsilon();
  if (!(gap.allFinite() && std::isfinite(r))) return false;
  const double r_sq = r * r;
  if (gap_exact) {
    if (gap.x() >= r || gap.y() >= r) return true;
    const double xx = gap.x() * gap.x(), yy = gap.y() * gap.y(), sum = xx + yy, bb = sum - xx;
    const bool exact = std::fma(gap.x(), gap.x(), -xx) == 0 && std::fma(gap.y(), gap.y(), -yy) == 0 &&
                       std::fma(r, r, -r_sq) == 0 && (xx - (sum - bb)) + (yy - bb) == 0 &&
                       (xx == 0 || xx >= 0x1p-969) && (yy == 0 || yy >= 0x1p-969) && r_sq >= 0x1p-969;
    if (exact) return sum >= r_sq;
  }
  if (gap.x() >= r * slack || gap.y() >= r * slack) return true;  // one axis is enough (no squaring)
  if (!(r_sq >= 0x1p-900 && r_sq < 0x1p900)) return false;
  return gap.squaredNorm() >= r_sq * slack;
}

/// a - b, and whether it is exact (TwoSum's error term is 0).
inline double difference(double a, double b, bool* exact) {
  const double d = a - b, bb = d - a;
  *exact = *exact && (a - (d - bb)) + (-b - bb) == 0;
  return d;
}

/// Distance from box [lo1, hi1] to box [lo2, hi2] (0 when they overlap).
inline double box_distance(const Vec2& lo1, const Vec2& hi1, const Vec2& lo2, const Vec2& hi2) {
  const Vec2 gap = (lo2 - hi1).cwiseMax(lo1 - hi2).cwiseMax(Vec2::Zero());
  return gap.norm();
}

}  // namespace mccd
