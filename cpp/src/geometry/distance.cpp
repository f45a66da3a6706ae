#include "mccd/geometry/distance.hpp"

#include <algorithm>
#include <cmath>

namespace mccd {

double point_segment_distance_sq(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const Vec2 ap = p - a;
  const double len_sq = ab.squaredNorm();
  const double t = len_sq > 0 ? std::clamp(ap.dot(ab) / len_sq, 0.0, 1.0) : 0.0;
  return (ap - t * ab).squaredNorm();
}

namespace {
int sign(double x) { return (x > 0) - (x < 0); }

bool segments_intersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const int o1 = sign(orient(a0, a1, b0)), o2 = sign(orient(a0, a1, b1));
  const int o3 = sign(orient(b0, b1, a0)), o4 = sign(orient(b0, b1, a1));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  // Collinear or touching cases are caught by the endpoint distances (which are then 0).
  return false;
}

// Projects the polygon onto `axis` and returns [min, max].
void project(const Vec2* p, int n, const Vec2& axis, double& lo, double& hi) {
  lo = hi = p[0].dot(axis);
  for (int i = 1; i < n; ++i) {
    const double s = p[i].dot(axis);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
}

bool separated_by_edges_of(const Vec2* a, int na, const Vec2* b, int nb) {
  for (int i = 0; i < na; ++i) {
    const Vec2 e = a[(i + 1) % na] - a[i];
    const Vec2 axis(-e.y(), e.x());
    double alo, ahi, blo, bhi;
    project(a, na, axis, alo, ahi);
    project(b, nb, axis, blo, bhi);
    if (ahi < blo || bhi < alo) return true;
  }
  return false;
}
}  // namespace

double segment_segment_distance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  if (segments_intersect(a0, a1, b0, b1)) return 0.0;
  const double d = std::min(std::min(point_segment_distance_sq(a0, b0, b1), point_segment_distance_sq(a1, b0, b1)),
                            std::min(point_segment_distance_sq(b0, a0, a1), point_segment_distance_sq(b1, a0, a1)));
  return std::sqrt(d);
}

bool convex_polygons_overlap(const Vec2* a, int na, const Vec2* b, int nb) {
  return !separated_by_edges_of(a, na, b, nb) && !separated_by_edges_of(b, nb, a, na);
}

double convex_polygon_distance(const Vec2* a, int na, const Vec2* b, int nb) {
  if (convex_polygons_overlap(a, na, b, nb)) return 0.0;
  double best = INFINITY;
  for (int i = 0; i < na; ++i)
    for (int k = 0; k < nb; ++k) best = std::min(best, point_segment_distance_sq(a[i], b[k], b[(k + 1) % nb]));
  for (int k = 0; k < nb; ++k)
    for (int i = 0; i < na; ++i) best = std::min(best, point_segment_distance_sq(b[k], a[i], a[(i + 1) % na]));
  return std::sqrt(best);
}

}  // namespace mccd
