#pragma once
/// Convex polygons (no-fly zones), normalised to counter-clockwise order.
#include <string>
#include <vector>

#include "mccd/core/types.hpp"

namespace mccd {

/// A closed convex polygon with strictly convex, counter-clockwise vertices and its bounding box.
struct ConvexPolygon {
  std::vector<Vec2> vertices;  ///< counter-clockwise, >= 3, no three consecutive collinear
  Vec2 lower{0, 0};            ///< bounding-box corner (min x, min y)
  Vec2 upper{0, 0};            ///< bounding-box corner (max x, max y)
};

/// Builds a ConvexPolygon from vertices given clockwise or counter-clockwise.
/// Throws InvalidInputError naming `what` when there are fewer than 3 vertices, a value is not
/// finite, two consecutive vertices coincide, three consecutive vertices are collinear, the
/// polygon is not convex, or it winds more than once (self-intersecting).
ConvexPolygon make_convex_polygon(const std::vector<Vec2>& points, const std::string& what = "polygon");

}  // namespace mccd
