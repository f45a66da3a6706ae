#include "mccd/geometry/convex_polygon.hpp"

#include <algorithm>
#include <cmath>

#include "mccd/core/errors.hpp"
#include "mccd/geometry/distance.hpp"

namespace mccd {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
std::string point_str(const Vec2& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }
}  // namespace

ConvexPolygon make_convex_polygon(const std::vector<Vec2>& points, const std::string& what) {
  const std::size_t n = points.size();
  require(n >= 3, ErrorCode::PolygonTooFewVertices, what + ": needs at least 3 vertices, got " + std::to_string(n),
          at("vertices"));
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite())  // the message is built only on failure: this loop runs per vertex
      require(false, ErrorCode::NotFinite, what + ": vertex " + std::to_string(i) + " is not finite",
              at("vertices", static_cast<int>(i)));
    scale = std::max(scale, points[i].cwiseAbs().maxCoeff());
  }
  scale = std::max(scale, 1.0);

  for (std::size_t i = 0; i < n; ++i)
    if (!((points[(i + 1) % n] - points[i]).norm() > 1e-12 * scale))
      require(false, ErrorCode::PolygonCoincidentVertices,
              what + ": vertices " + std::to_string(i + 1) + " and " + std::to_string((i + 1) % n + 1) + " coincide",
              at("vertices", static_cast<int>(i)));
  // A polygon whose turns all go one way and that winds once is convex and simple, so the
  // pairwise edge test below runs only when the turns go both ways, to tell a bowtie
  // (self-intersecting, zero area) from a simple reflex polygon; beyond kPairwiseLimit vertices
  // it is skipped (quadratic) and such a polygon is reported as not convex, which it is too.
  bool left = false, right = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = points[i];
    const Vec2& b = points[(i + 1) % n];
    const Vec2& c = points[(i + 2) % n];
    const double turn = orient(a, b, c);
    const double tol = 1e-12 * (b - a).norm() * (c - b).norm();
    left = left || turn > tol;
    right = right || turn < -tol;
  }
  constexpr std::size_t kPairwiseLimit = 1000;
  if (left && right && n <= kPairwiseLimit) {
    // Non-adjacent edges must not meet (a bowtie has zero area and would otherwise be misreported).
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = i + 2; k < n; ++k) {
        if (i == 0 && k == n - 1) continue;  // adjacent through the closing edge
        const Vec2 &a0 = points[i], &a1 = points[(i + 1) % n], &b0 = points[k], &b1 = points[(k + 1) % n];
        if (!(segment_segment_distance(a0, a1, b0, b1) > 1e-12 * scale))
          require(false, ErrorCode::PolygonSelfIntersecting,
                  what + ": is self-intersecting (edges " + std::to_string(i + 1) + " and " + std::to_string(k + 1) +
                      " meet)",
                  at("vertices", static_cast<int>(i)));
      }
  }

  // Twice the signed area, about the first vertex: translation-invariant, so its rounding and
  // the threshold scale with the polygon's extent, not with how far it lies from the origin.
  double twice_area = 0.0, extent = 0.0;
  for (std::size_t i = 1; i < n; ++i) extent = std::max(extent, (points[i] - points[0]).norm());
  for (std::size_t i = 1; i + 1 < n; ++i) twice_area += cross(points[i] - points[0], points[i + 1] - points[0]);
  require(std::abs(twice_area) > 1e-12 * extent * extent, ErrorCode::PolygonZeroArea, what + ": has zero area",
          at("vertices"));

  std::vector<Vec2> v = points;
  if (twice_area < 0) std::reverse(v.begin(), v.end());

  // Every turn must be strictly left, and the edge directions must wind exactly once: a
  // pentagram also turns left at every vertex but winds twice (it self-intersects).
  double winding = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % n];
    const Vec2& c = v[(i + 2) % n];
    const double turn = orient(a, b, c);
    const double tol = 1e-12 * (b - a).norm() * (c - b).norm();
    // Indices into the caller's order, which `v` may have reversed.
    const int b_index = static_cast<int>(twice_area < 0 ? n - 1 - (i + 1) % n : (i + 1) % n);
    if (!(std::abs(turn) > tol))
      require(false, ErrorCode::PolygonCollinear,
              what + ": vertices " + point_str(a) + ", " + point_str(b) + ", " + point_str(c) + " are collinear",
              at("vertices", b_index));
    if (!(turn > 0))
      require(false, ErrorCode::PolygonNotConvex, what + ": is not convex (reflex vertex at " + point_str(b) + ")",
              at("vertices", b_index));
    winding += std::atan2(cross(b - a, c - b), (b - a).dot(c - b));
  }
  require(std::abs(winding - kTwoPi) < 1e-6, ErrorCode::PolygonSelfIntersecting,
          what + ": is self-intersecting (its boundary winds " + fmt(winding / (kTwoPi)) + " times)", at("vertices"));

  ConvexPolygon poly;
  poly.vertices = std::move(v);
  poly.lower = poly.vertices[0];
  poly.upper = poly.vertices[0];
  for (const Vec2& p : poly.vertices) {
    poly.lower = poly.lower.cwiseMin(p);
    poly.upper = poly.upper.cwiseMax(p);
  }
  return poly;
}

}  // namespace mccd
