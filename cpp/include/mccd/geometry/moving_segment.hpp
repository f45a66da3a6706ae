#pragma once
/// The one continuous-time primitive behind every clearance certificate (docs/safety.md#moving-segments).
///
/// A segment whose endpoints move linearly, a(beta) = a0 + beta da and b(beta) = b0 + beta db,
/// beta in [0, 1], against the origin. Every vertex-edge pair of two moving convex polygons
/// becomes this primitive in the vertex's own frame, and the distance of disjoint convex
/// polygons is always attained at such a pair.
#include "mccd/core/types.hpp"

namespace mccd {

/// Result of a moving-segment clearance test.
struct ClearanceCertificate {
  bool holds = true;    ///< proven: distance(origin, segment(beta)) >= r for every beta in [0, 1]
  double witness = -1;  ///< when !holds: a beta where the distance is < r (or is not proven >= r)
  bool decided = true;  ///< false: grazing within round-off, rejected to stay sound
  bool finite = true;   ///< false: an input or intermediate was not finite (undecided, rejected)
};

/// Certifies that the moving segment stays at distance >= r (r > 0) from the origin for all
/// beta. Exact up to round-off: endpoint distances are quadratics in beta (closed-form minimum);
/// the interior case is the quartic cross(a,b)^2 - r^2 |b-a|^2 >= 0 wherever the origin projects
/// onto the segment, certified by Bernstein subdivision. A bounding-box test on the four
/// endpoint positions (their convex hull contains every swept point) accepts far pairs at once.
/// With want_witness = false only the verdict is computed (same verdict, less work on failures).
ClearanceCertificate moving_segment_clears_origin(const Vec2& a0, const Vec2& da, const Vec2& b0, const Vec2& db,
                                                  double r, bool want_witness = true);

/// The same test from the end positions a(0) = a0, a(1) = a1, b(0) = b0, b(1) = b1. The
/// polynomials are built in the Bernstein basis from these values with a tracked rounding bound
/// (docs/safety.md#round-off-and-fail-closed), so both ends are exactly as accurate; this is the
/// form the step checker uses, each end computed from its own configuration.
ClearanceCertificate moving_segment_clears_origin_ends(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1,
                                                       double r, bool want_witness = true);

/// Smallest distance from the origin to a(beta) = a0 + beta da over beta in [0, 1], and its beta.
double moving_point_min_distance(const Vec2& a0, const Vec2& da, double* beta_at_min = nullptr);

/// First beta in [0, 1] at which |a0 + beta da| < r, or -1 when there is none.
double moving_point_first_within(const Vec2& a0, const Vec2& da, double r);

}  // namespace mccd
