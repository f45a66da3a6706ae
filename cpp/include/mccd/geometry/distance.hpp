#pragma once
/// Static distance predicates between points, segments and convex polygons (orientation-free).
#include <cmath>
#include <limits>

#include "mccd/core/types.hpp"
#include "mccd/geometry/error_free.hpp"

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

/// Whether |gap| >= r is proven in floating point. The comparisons keep a margin of 8 ulps for the
/// roundings of the gap (a rounded difference), the squares and their sum. With `gap_exact` (the
/// gap's components are exact, not rounded differences) a gap within that margin of r is compared
/// exactly when no square or sum rounds (fma and TwoSum say so): an exact touch, |gap| = r on a
/// grid, is accepted. False for anything not finite, and where r * r could underflow or overflow.
inline bool norm_at_least(const Vec2& gap, double r, bool gap_exact) {
  constexpr double slack = 1 + 8 * std::numeric_limits<double>::epsilon();
  if (!(gap.allFinite() && std::isfinite(r))) return false;
  if (gap.x() >= r * slack || gap.y() >= r * slack) return true;  // one axis is enough (no squaring)
  const double r_sq = r * r;
  if (!(r_sq >= 0x1p-900 && r_sq < 0x1p900)) return false;
  const double sum = gap.squaredNorm();
  if (sum >= r_sq * slack) return true;
  if (!gap_exact || sum < r_sq * (2 - slack)) return false;  // clearly short: no exact test needed
  if (gap.x() >= r || gap.y() >= r) return true;
  const double xx = gap.x() * gap.x(), yy = gap.y() * gap.y(), exact_sum = xx + yy;
  const bool exact = product_exact(gap.x(), gap.x(), xx) && product_exact(gap.y(), gap.y(), yy) &&
                     product_exact(r, r, r_sq) && sum_error(xx, yy, exact_sum) == 0;
  return exact && exact_sum >= r_sq;
}

/// a - b, and whether it is exact (TwoSum's error term is 0).
inline double difference(double a, double b, bool* exact) {
  const double d = a - b;
  *exact = *exact && sum_error(a, -b, d) == 0;
  return d;
}

/// Distance from box [lo1, hi1] to box [lo2, hi2] (0 when they overlap).
inline double box_distance(const Vec2& lo1, const Vec2& hi1, const Vec2& lo2, const Vec2& hi2) {
  const Vec2 gap = (lo2 - hi1).cwiseMax(lo1 - hi2).cwiseMax(Vec2::Zero());
  return gap.norm();
}

}  // namespace mccd
