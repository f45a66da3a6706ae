#include "mccd/planning/heuristics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "mccd/geometry/distance.hpp"

namespace mccd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// True when the segment [a, b] (a point when a == b) keeps distance >= r from every NFZ.
bool segment_clear(const SafetyProblem& problem, const Vec2& a, const Vec2& b, double r) {
  const Vec2 seg[2] = {a, b};
  const Vec2 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  for (const ConvexPolygon& poly : problem.nfzs) {
    if (box_distance(lo, hi, poly.lower, poly.upper) >= r) continue;
    if (convex_polygon_distance(seg, 2, poly.vertices.data(), static_cast<int>(poly.vertices.size())) < r) return false;
  }
  return true;
}

}  // namespace

Heuristic::Heuristic(const StepChecker& checker, const Grid& grid, const std::vector<Cell>& goal,
                     const PlannerSettings& settings)
    : grid_(grid), goal_(goal), settings_(settings), leaders_(static_cast<int>(goal.size() / 2)) {
  step_ = std::min(grid.dx, grid.dy);
  nodes_ = static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny);
  sqrt_int_.resize(goal.size() + 1);
  for (std::size_t k = 0; k < sqrt_int_.size(); ++k) sqrt_int_[k] = std::sqrt(static_cast<double>(k));
  weight_.assign(sqrt_int_.size(), 0.0);
  for (std::size_t k = 1; k < sqrt_int_.size(); ++k) weight_[k] = sqrt_int_[k] - sqrt_int_[k - 1];
  if (settings.heuristic == HeuristicKind::Max) build_fields(checker);
}

void Heuristic::build_fields(const StepChecker& checker) {
  const SafetyProblem& problem = checker.problem();
  const int nx = grid_.nx, ny = grid_.ny;
  const std::size_t nodes = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  fields_.assign(static_cast<std::size_t>(leaders_) * nodes, std::numeric_limits<float>::infinity());
  const auto& moves = leader_moves(settings_.moves);
  for (int l = 0; l < leaders_; ++l) {
    const ClusterSafety& c = problem.clusters[static_cast<std::size_t>(l / 3)];
    const double r = c.delta + c.eps;
    auto node_ok = [&](int i, int k) {
      const Vec2 p = grid_.point(i, k);
      return problem.airspace.clearance(p) >= 0 && segment_clear(problem, p, p, r);
    };
    float* dist = fields_.data() + static_cast<std::size_t>(l) * nodes;
    const int gi = goal_[2 * l], gk = goal_[2 * l + 1];
    if (!node_ok(gi, gk)) continue;
    // Dijkstra from the goal; the graph is undirected, so these are distances to the goal.
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    std::vector<double> best(nodes, kInf);
    std::vector<char> usable(nodes, -1);  // -1 unknown, 0 no, 1 yes
    const int goal_index = gk * nx + gi;
    best[goal_index] = 0;
    open.push({0.0, goal_index});
    while (!open.empty()) {
      const auto [d, idx] = open.top();
      open.pop();
      if (d > best[idx]) continue;
      dist[idx] = static_cast<float>(d);
      const int i = idx % nx, k = idx / nx;
      const Vec2 p = grid_.point(i, k);
      for (const auto& mv : moves) {
        if (mv[0] == 0 && mv[1] == 0) continue;
        const int ni = i + mv[0], nk = k + mv[1];
        if (ni < 0 || nk < 0 || ni >= nx || nk >= ny) continue;
        const int nidx = nk * nx + ni;
        if (usable[nidx] < 0) usable[nidx] = node_ok(ni, nk) ? 1 : 0;
        if (!usable[nidx]) continue;
        const Vec2 q = grid_.point(ni, nk);
        const double nd = d + (q - p).norm();
        if (nd >= best[nidx]) continue;
        if (!segment_clear(problem, p, q, r)) continue;
        best[nidx] = nd;
        open.push({nd, nidx});
      }
    }
  }
  // float rounding must not overestimate: nudge every finite distance down by a relative 1e-6.
  for (float& v : fields_)
    if (std::isfinite(v)) v = static_cast<float>(static_cast<double>(v) * (1 - 1e-6));
}

double Heuristic::lattice(const Cell* state) const {
  // h* = s sum_k sqrt(k) (n_(k) - n_(k+1)) with the counts n sorted in decreasing order.
  int n[96];
  const int per_leader = counts_per_leader();
  const int count = per_leader * leaders_;
  int* buf = n;
  std::vector<int> heap_buf;
  if (count > 96) {
    heap_buf.resize(static_cast<std::size_t>(count));
    buf = heap_buf.data();
  }
  for (int l = 0; l < leaders_; ++l) leader_counts(l, state[2 * l], state[2 * l + 1], buf + per_leader * l);
  std::sort(buf, buf + count, std::greater<>());
  double h = 0;
  for (int k = 0; k < count; ++k) {
    const int next = k + 1 < count ? buf[k + 1] : 0;
    if (buf[k] == 0) break;
    h += sqrt_int_[k + 1] * (buf[k] - next);
  }
  return step_ * h;
}

double Heuristic::operator()(const Cell* state) const {
  const bool joint = settings_.cost == CostKind::Joint;
  if (settings_.heuristic == HeuristicKind::Euclidean) {
    double acc = 0;
    for (int l = 0; l < leaders_; ++l) {
      const double ex = (state[2 * l] - goal_[2 * l]) * grid_.dx, ey = (state[2 * l + 1] - goal_[2 * l + 1]) * grid_.dy;
      acc += joint ? ex * ex + ey * ey : std::sqrt(ex * ex + ey * ey);
    }
    return joint ? std::sqrt(acc) : acc;
  }
  double h_lattice;
  if (joint) {
    h_lattice = lattice(state);
  } else {
    // Per-leader octile (8 moves) or Manhattan (4 moves) distance.
    h_lattice = 0;
    for (int l = 0; l < leaders_; ++l) {
      const double ax = std::abs(state[2 * l] - goal_[2 * l]) * grid_.dx,
                   ay = std::abs(state[2 * l + 1] - goal_[2 * l + 1]) * grid_.dy;
      h_lattice +=
          settings_.moves == MoveSet::Four ? ax + ay : std::max(ax, ay) + (std::sqrt(2.0) - 1) * std::min(ax, ay);
    }
    if (settings_.moves == MoveSet::Eight && grid_.dx != grid_.dy) {
      // Octile with unequal spacings: fall back to the straight-line distance (still a lower bound).
      h_lattice = 0;
      for (int l = 0; l < leaders_; ++l) {
        const double ax = (state[2 * l] - goal_[2 * l]) * grid_.dx,
                     ay = (state[2 * l + 1] - goal_[2 * l + 1]) * grid_.dy;
        h_lattice += std::sqrt(ax * ax + ay * ay);
      }
    }
  }
  if (fields_.empty()) return h_lattice;
  double acc = 0;
  for (int l = 0; l < leaders_; ++l) {
    const double d = leader_distance(l, state[2 * l], state[2 * l + 1]);
    if (!std::isfinite(d)) return kInf;
    acc += joint ? d * d : d;
  }
  return std::max(h_lattice, joint ? std::sqrt(acc) : acc);
}

double Heuristic::lattice_completion_bound(const Cell* state, int first_free, double assigned_sq) const {
  const int per_leader = counts_per_leader();
  const int count = per_leader * leaders_;
  const int first = per_leader * first_free;
  int n[96];
  std::vector<int> heap_buf;
  int* buf = n;
  if (count > 96) {
    heap_buf.resize(static_cast<std::size_t>(count));
    buf = heap_buf.data();
  }
  int top = 0;
  for (int l = 0; l < leaders_; ++l) leader_counts(l, state[2 * l], state[2 * l + 1], buf + per_leader * l);
  for (int j = 0; j < count; ++j) top = std::max(top, buf[j]);
  // c[t] = #{j : n_j >= t}, a[t] = #{free j : n_j == t} (stack arrays for ordinary grids).
  int c_stack[256], a_stack[256];
  std::vector<int> c_heap, a_heap;
  int* c = c_stack;
  int* a = a_stack;
  if (top + 2 > 256) {
    c_heap.assign(static_cast<std::size_t>(top) + 2, 0);
    a_heap.assign(static_cast<std::size_t>(top) + 2, 0);
    c = c_heap.data();
    a = a_heap.data();
  } else {
    std::fill(c, c + top + 2, 0);
    std::fill(a, a + top + 2, 0);
  }
  for (int j = 0; j < count; ++j) {
    ++c[buf[j]];
    if (j >= first) ++a[buf[j]];
  }
  for (int t = top - 1; t >= 0; --t) c[t] += c[t + 1];
  double h = 0;
  for (int t = 1; t <= top; ++t) h += sqrt_int_[static_cast<std::size_t>(c[t])];
  double gains[96];
  int ng = 0;
  for (int j = first; j < count && ng < 96; ++j) {
    const int t = buf[j];
    if (t == 0) continue;
    const int rest = c[t] - a[t];
    gains[ng++] = sqrt_int_[static_cast<std::size_t>(rest + 1)] - sqrt_int_[static_cast<std::size_t>(rest)];
  }
  std::sort(gains, gains + ng, std::greater<>());
  double best = std::sqrt(assigned_sq) + step_ * h, gained = 0;
  for (int r = 1; r <= ng; ++r) {
    gained += gains[r - 1];
    best = std::min(best, std::sqrt(assigned_sq + step_ * step_ * r) + step_ * (h - gained));
  }
  return best;
}

ClusterSwap::ClusterSwap(const Heuristic& h)
    : h_(h),
      moves_(static_cast<int>(leader_moves(h.settings_.moves).size())),
      per_leader_(h.counts_per_leader()),
      parts_(static_cast<std::size_t>(3 * moves_)) {}

void ClusterSwap::prepare(const Cell* base, int cluster) {
  cluster_ = cluster;
  const auto& lm = leader_moves(h_.settings_.moves);
  for (int l = 0; l < 3; ++l) {
    const int leader = 3 * cluster + l;
    const int i0 = base[2 * leader], k0 = base[2 * leader + 1];
    for (int a = 0; a < moves_; ++a) {
      LeaderPart& p = parts_[static_cast<std::size_t>(l * moves_ + a)];
      const int i = i0 + lm[static_cast<std::size_t>(a)][0], k = k0 + lm[static_cast<std::size_t>(a)][1];
      p.inside = i >= 0 && k >= 0 && i < h_.grid_.nx && k < h_.grid_.ny;
      if (!p.inside) continue;
      p.cells[0] = static_cast<Cell>(i);
      p.cells[1] = static_cast<Cell>(k);
      h_.leader_counts(leader, i, k, p.counts);
      p.distance_sq = 0;
      if (!h_.fields_.empty()) {
        const double d = h_.leader_distance(leader, i, k);
        p.distance_sq = d * d;
      }
    }
  }
  others_.clear();
  for (int l = 0; l < h_.leaders_; ++l) {
    if (l / 3 == cluster) continue;
    int c[2];
    h_.leader_counts(l, base[2 * l], base[2 * l + 1], c);
    others_.insert(others_.end(), c, c + per_leader_);
  }
  std::sort(others_.begin(), others_.end(), std::greater<>());
  // shifted_[i][r] = sum_{j <= r} o_j w_(j + i): the first r other counts, each i ranks down.
  const int no = static_cast<int>(others_.size());
  const int count = 3 * per_leader_;
  shifted_.resize(static_cast<std::size_t>(count + 1) * (no + 1));
  for (int i = 0; i <= count; ++i) {
    double* row = shifted_.data() + static_cast<std::size_t>(i) * (no + 1);
    row[0] = 0;
    for (int j = 1; j <= no; ++j) row[j] = row[j - 1] + others_[j - 1] * h_.weight_[static_cast<std::size_t>(j + i)];
  }
  for (LeaderPart& p : parts_)
    for (int q = 0; q < per_leader_; ++q) {
      const auto above = std::upper_bound(others_.begin(), others_.end(), p.counts[q], std::greater<>());
      p.packed[q] = (static_cast<std::int64_t>(p.counts[q]) << 32) | (above - others_.begin());
    }
  before_sq = after_sq = 0;
  if (h_.fields_.empty()) return;
  for (int l = 0; l < h_.leaders_; ++l) {
    if (l / 3 == cluster) continue;
    const double d = h_.leader_distance(l, base[2 * l], base[2 * l + 1]);
    (l / 3 < cluster ? before_sq : after_sq) += d * d;
  }
}

double ClusterSwap::lattice(int a, int b, int c) const {
  // h*/s = sum_k w_k n_(k) over all counts sorted in decreasing order, w_k = sqrt(k) - sqrt(k-1)
  // (Abel summation of the header's formula). The cluster's counts m_1 >= ... go to merged ranks
  // above_i + i (above: other counts >= m_i); the other counts between above_i and above_(i+1)
  // move down by i ranks, which shifted_ sums in closed form.
  const LeaderPart* p[3] = {&part(0, a), &part(1, b), &part(2, c)};
  const int count = 3 * per_leader_;
  // (count, above) packed so that one comparison sorts both; a branch-free sorting network.
  std::int64_t v[6] = {0, 0, 0, 0, 0, 0};
  for (int l = 0; l < 3; ++l)
    for (int q = 0; q < per_leader_; ++q) v[per_leader_ * l + q] = p[l]->packed[q];
  auto order = [&v](int x, int y) {  // v[x] >= v[y] afterwards
    const std::int64_t hi = std::max(v[x], v[y]), lo = std::min(v[x], v[y]);
    v[x] = hi;
    v[y] = lo;
  };
  if (count == 3) {
    order(0, 1), order(1, 2), order(0, 1);
  } else {
    order(0, 5), order(1, 3), order(2, 4), order(1, 2), order(3, 4), order(0, 3);
    order(2, 5), order(0, 1), order(2, 3), order(4, 5), order(1, 2), order(3, 4);
  }
  int value[6], above[6];
  for (int i = 0; i < count; ++i) {
    value[i] = static_cast<int>(v[i] >> 32);
    above[i] = static_cast<int>(v[i] & 0xffffffff);
  }
  const int stride = static_cast<int>(others_.size()) + 1;
  double h = 0;
  int from = 0;  // others before rank `from` are already summed
  for (int i = 0; i < count; ++i) {
    const double* shifted = shifted_.data() + static_cast<std::size_t>(i) * stride;
    h += shifted[above[i]] - shifted[from] + value[i] * h_.weight_[static_cast<std::size_t>(above[i] + i + 1)];
    from = above[i];
  }
  const double* shifted = shifted_.data() + static_cast<std::size_t>(count) * stride;
  h += shifted[stride - 1] - shifted[from];
  return h_.step_ * h;
}

}  // namespace mccd
