#include "mccd/planning/lower_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "mccd/core/errors.hpp"

namespace mccd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A segment counts as entering an obstacle's interior only beyond this fraction of the scene's
// scale: a float decision near contact then lets the path through (shorter, still a lower bound).
constexpr double kEntryTolerance = 1e-9;
// Absorbs the rounding of the path and norm sums (a few ulps each).
constexpr double kRoundingFactor = 1.0 - 1e-12;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether segment pq enters the interior of convex polygon c (counter-clockwise) by more than
// tol: no separating axis among c's edge normals and pq's normal with an overlap above tol.
bool enters_interior(const Vec2& p, const Vec2& q, const std::vector<Vec2>& c, double tol) {
  const int n = static_cast<int>(c.size());
  auto separated_on = [&](const Vec2& axis_unit) {
    double cmin = kInf, cmax = -kInf;
    for (const Vec2& v : c) {
      const double s = v.dot(axis_unit);
      cmin = std::min(cmin, s);
      cmax = std::max(cmax, s);
    }
    const double a = p.dot(axis_unit), b = q.dot(axis_unit);
    return std::max(a, b) <= cmin + tol || std::min(a, b) >= cmax - tol;
  };
  for (int i = 0; i < n; ++i) {
    const Vec2 e = c[(i + 1) % n] - c[i];
    const double len = e.norm();
    if (len > 0 && separated_on(Vec2(e.y(), -e.x()) / len)) return false;
  }
  const Vec2 d = q - p;
  const double len = d.norm();
  if (len > 0 && separated_on(Vec2(-d.y(), d.x()) / len)) return false;
  return true;
}

// Strictly inside (beyond tol) a convex counter-clockwise polygon.
bool strictly_inside(const Vec2& p, const std::vector<Vec2>& c, double tol) {
  const int n = static_cast<int>(c.size());
  for (int i = 0; i < n; ++i) {
    const Vec2 e = c[(i + 1) % n] - c[i];
    if (!(cross(e, p - c[i]) > tol * e.norm())) return false;
  }
  return true;
}

}  // namespace

std::vector<Vec2> inscribed_offset(const ConvexPolygon& nfz, double r) {
  const std::vector<Vec2>& v = nfz.vertices;
  const int n = static_cast<int>(v.size());
  std::vector<Vec2> out;
  out.reserve(2 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Vec2 in = v[i] - v[(i + n - 1) % n], outgoing = v[(i + 1) % n] - v[i];
    // Outward normals of a counter-clockwise polygon: the edge direction turned clockwise.
    const Vec2 n_in = Vec2(in.y(), -in.x()).normalized(), n_out = Vec2(outgoing.y(), -outgoing.x()).normalized();
    out.push_back(v[i] + r * n_in);
    out.push_back(v[i] + r * n_out);
  }
  return out;  // counter-clockwise: the two points of each vertex follow the polygon's turn
}

double shortest_path_avoiding(const Vec2& a, const Vec2& b, const std::vector<std::vector<Vec2>>& obstacles) {
  std::vector<Vec2> nodes{a, b};
  double scale = std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  for (const auto& c : obstacles)
    for (const Vec2& v : c) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  const double tol = kEntryTolerance * scale;
  for (const auto& c : obstacles)
    for (const Vec2& v : c) {
      bool inside = false;  // a vertex inside another obstacle is no waypoint of a free path
      for (const auto& other : obstacles) inside = inside || strictly_inside(v, other, tol);
      if (!inside) nodes.push_back(v);
    }
  const int n = static_cast<int>(nodes.size());
  auto visible = [&](int i, int k) {
    for (const auto& c : obstacles)
      if (enters_interior(nodes[static_cast<std::size_t>(i)], nodes[static_cast<std::size_t>(k)], c, tol)) return false;
    return true;
  };
  // Dijkstra from node 0 (a) to node 1 (b) over the visibility graph, edges tested lazily.
  std::vector<double> dist(static_cast<std::size_t>(n), kInf);
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[0] = 0;
  open.push({0.0, 0});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (done[static_cast<std::size_t>(i)]) continue;
    done[static_cast<std::size_t>(i)] = true;
    if (i == 1) return d;
    for (int k = 0; k < n; ++k) {
      if (done[static_cast<std::size_t>(k)]) continue;
      const double nd = d + (nodes[static_cast<std::size_t>(k)] - nodes[static_cast<std::size_t>(i)]).norm();
      if (nd < dist[static_cast<std::size_t>(k)] && visible(i, k)) {
        dist[static_cast<std::size_t>(k)] = nd;
        open.push({nd, k});
      }
    }
  }
  return kInf;
}

PlanLowerBounds plan_lower_bounds(const SafetyProblem& problem, const std::vector<Vec2>& start,
                                  const std::vector<Vec2>& goal, bool sum_cost) {
  const std::size_t leaders = 3 * problem.clusters.size();
  require(start.size() == leaders && goal.size() == leaders, ErrorCode::BadShape,
          "lower bounds: start and goal must hold " + std::to_string(leaders) + " leader positions, got " +
              std::to_string(start.size()) + " and " + std::to_string(goal.size()),
          at("start"));
  for (std::size_t l = 0; l < leaders; ++l)
    require(start[l].allFinite() && goal[l].allFinite(), ErrorCode::NotFinite,
            "lower bounds: leader " + std::to_string(l) + " has a non-finite start or goal", at("start", int(l)));
  PlanLowerBounds out;
  double straight_sq = 0, straight_sum = 0, aware_sq = 0, aware_sum = 0;
  for (std::size_t j = 0; j < problem.clusters.size(); ++j) {
    const ClusterSafety& c = problem.clusters[j];
    std::vector<std::vector<Vec2>> obstacles;
    for (const ConvexPolygon& nfz : problem.nfzs) obstacles.push_back(inscribed_offset(nfz, c.delta + c.eps));
    for (std::size_t l = 3 * j; l < 3 * j + 3; ++l) {
      const double line = (goal[l] - start[l]).norm();
      // Never below the straight line: a rounding in the visibility graph cannot lower it.
      const double d = std::max(line, shortest_path_avoiding(start[l], goal[l], obstacles));
      out.leader_distance.push_back(d);
      straight_sq += line * line;
      straight_sum += line;
      aware_sq += d * d;
      aware_sum += d;
    }
  }
  out.straight_line = kRoundingFactor * (sum_cost ? straight_sum : std::sqrt(straight_sq));
  out.obstacle_aware = kRoundingFactor * (sum_cost ? aware_sum : std::sqrt(aware_sq));
  if (!std::isfinite(out.obstacle_aware)) out.obstacle_aware = kInf;
  return out;
}

}  // namespace mccd
