#include "joint_environment.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace mccd::search {

namespace {
constexpr std::size_t kMallocHeader = 16;  // bytes glibc's malloc adds to a small block
}  // namespace

std::size_t JointEnvironment::ClusterKeyHash::operator()(const ClusterKey& k) const {
  std::uint64_t h = static_cast<std::uint64_t>(k.cluster) * 0x9E3779B97F4A7C15ull;
  for (Cell c : k.cells) h = (h ^ static_cast<std::uint16_t>(c)) * 0x100000001B3ull;
  return static_cast<std::size_t>(h ^ (h >> 29));
}

JointEnvironment::JointEnvironment(const StepChecker& checker, const Grid& grid, const std::vector<Cell>& goal,
                                   const PlannerSettings& settings)
    : checker_(checker),
      grid_(grid),
      s_(settings),
      m_(checker.num_clusters()),
      width_(6 * checker.num_clusters()),
      heuristic_(checker, grid, goal, settings),
      moves_(cluster_moves(grid, settings.moves)) {
  const double max_leader_sq = settings.moves == MoveSet::Eight ? grid.dx * grid.dx + grid.dy * grid.dy
                                                                : std::max(grid.dx * grid.dx, grid.dy * grid.dy);
  rest_sq_.resize(static_cast<std::size_t>(m_) + 1);
  for (int k = 0; k <= m_; ++k) rest_sq_[k] = 3.0 * (m_ - k) * max_leader_sq;
  words_ = (moves_.size() + 63) / 64;
  fast_joint_ = settings.cost == CostKind::Joint && settings.heuristic != HeuristicKind::Euclidean;
  has_fields_ = heuristic_.has_leader_fields();
  for (int k = 0; k < m_; ++k) swap_.emplace_back(heuristic_);
  candidates_.resize(static_cast<std::size_t>(m_));
  leader_move_count_ = static_cast<int>(leader_moves(settings.moves).size());
  ordered_ = fast_joint_ && has_fields_ && settings.move_cache;
  picked_.assign(words_, 0);
  for (const ClusterMove& mv : moves_)
    if (std::find(class_squared_.begin(), class_squared_.end(), mv.squared) == class_squared_.end())
      class_squared_.push_back(mv.squared);
  std::sort(class_squared_.begin(), class_squared_.end());
  for (const ClusterMove& mv : moves_)
    move_class_.push_back(static_cast<std::uint8_t>(
        std::find(class_squared_.begin(), class_squared_.end(), mv.squared) - class_squared_.begin()));
  scratch_.assign(static_cast<std::size_t>(m_ + 1) * width_, 0);
  parent_scratch_.assign(static_cast<std::size_t>(m_ + 1) * width_, 0);
}

Deferred JointEnvironment::expand(SearchCore& core, int node, double lo, double hi) {
  std::copy(core.state(node), core.state(node) + width_, scratch_.begin());
  return expand_level(core, node, 0, 0.0, core.g(node) + heuristic_(core.state(node)), lo, hi);
}

std::optional<Deferred> JointEnvironment::expand_intermediate(SearchCore& core, const Entry& e, double hi) {
  const Intermediate in = inters_[static_cast<std::size_t>(e.index)];
  if (e.g != core.g(in.parent) + partial_bound(in.partial, e.level))
    return std::nullopt;  // parent reached more cheaply
  std::copy(inter_state(e.index), inter_state(e.index) + width_,
            scratch_.begin() + static_cast<std::ptrdiff_t>(e.level) * width_);
  return expand_level(core, in.parent, e.level, in.partial, in.f, e.lo, hi);
}

double JointEnvironment::step_cost(double partial) const {
  return s_.cost == CostKind::Joint ? std::sqrt(partial) : partial;
}

// Lower bound on the step's cost once clusters 0..level-1 are assigned (see joint_astar.hpp).
double JointEnvironment::partial_bound(double partial, int assigned) const {
  if (s_.cost == CostKind::Sum) return partial;
  const double r = rest_sq_[static_cast<std::size_t>(assigned)];
  return std::sqrt(partial + r) - std::sqrt(r);
}

JointEnvironment::MoveVerdicts& JointEnvironment::verdicts(int j, const Cell* cells) {
  ClusterKey key;
  std::copy(cells, cells + 6, key.cells.begin());
  key.cluster = j;
  auto it = cache_.find(key);
  if (it == cache_.end()) {
    it =
        cache_
            .emplace(key,
                     MoveVerdicts{std::vector<std::uint64_t>(words_, 0), std::vector<std::uint64_t>(words_, 0), {}, {}})
            .first;
  }
  return it->second;
}

namespace {

// The obstacle-aware part of a child's f (an admissible lower bound on it): the step of squared
// length `partial` so far, `assigned` the squared distances of the leaders moved so far, `rest`
// those of the others. It increases with `partial` and with `assigned`.
double obstacle_bound(bool last, double g, double partial, double assigned, double rest) {
  if (last) return g + std::sqrt(partial) + std::sqrt(assigned + rest);
  // Minkowski on (assigned step, assigned leaders' distances) as one component: every
  // completion costs at least sqrt((sqrt(S_a) + sqrt(D_assigned))^2 + D_rest).
  const double a = std::sqrt(partial) + std::sqrt(assigned);
  return g + std::sqrt(a * a + rest);
}

}  // namespace

// The moves of cluster `level` worth looking at in this expansion, in move order: with the
// ordered enumeration, a class's scan stops at its first move whose obstacle bound's key is
// above hi (that key is the class's deferred key: the later ones are no lower).
void JointEnvironment::candidate_moves(SearchCore& core, int level, const Cell* old_k, const ClusterSwap& swap,
                                       bool last, double g, double partial, double hi, Deferred& next,
                                       std::vector<std::uint16_t>& out) {
  out.clear();
  if (!ordered_) {
    for (int a = 0, mi = 0; a < leader_move_count_; ++a)
      for (int b = 0; b < leader_move_count_; ++b)
        for (int c = 0; c < leader_move_count_; ++c, ++mi)
          if (swap.inside(0, a) && swap.inside(1, b) && swap.inside(2, c))
            out.push_back(static_cast<std::uint16_t>(mi));
    return;
  }
  MoveVerdicts& v = verdicts(level, old_k);
  if (v.order.empty() && v.class_end.empty()) build_order(swap, v);
  std::fill(picked_.begin(), picked_.end(), 0);  // a bit per move: back to move order below
  for (std::size_t c = 0, begin = 0; c < v.class_end.size(); begin = v.class_end[c++]) {
    const double p = partial + class_squared_[c];
    for (std::size_t o = begin; o < v.class_end[c]; ++o) {
      const ClusterMove& mv = moves_[v.order[o]];
      const double assigned = swap.before_sq + swap.cluster_distance_sq(mv.leader[0], mv.leader[1], mv.leader[2]);
      const double f = obstacle_bound(last, g, p, assigned, swap.after_sq);
      if (f >= core.upper()) break;
      const double key = core.key_of(f, g);
      if (key > hi) {
        next.add(key, f);
        break;
      }
      picked_[v.order[o] >> 6] |= 1ull << (v.order[o] & 63);
    }
  }
  for (std::size_t w = 0; w < picked_.size(); ++w)
    for (std::uint64_t bits = picked_[w]; bits != 0; bits &= bits - 1)
      out.push_back(static_cast<std::uint16_t>(64 * w + static_cast<std::size_t>(__builtin_ctzll(bits))));
}

void JointEnvironment::build_order(const ClusterSwap& swap, MoveVerdicts& v) {
  std::vector<std::pair<double, std::uint16_t>> items;
  v.class_end.assign(class_squared_.size(), 0);
  for (std::size_t c = 0; c < class_squared_.size(); ++c) {
    items.clear();
    for (std::size_t mi = 0; mi < moves_.size(); ++mi) {
      const ClusterMove& mv = moves_[mi];
      if (move_class_[mi] != c || !swap.inside(0, mv.leader[0]) || !swap.inside(1, mv.leader[1]) ||
          !swap.inside(2, mv.leader[2]))
        continue;
      const double dk = swap.cluster_distance_sq(mv.leader[0], mv.leader[1], mv.leader[2]);
      if (std::isfinite(dk)) items.push_back({dk, static_cast<std::uint16_t>(mi)});
    }
    std::sort(items.begin(), items.end());
    for (const auto& item : items) v.order.push_back(item.second);
    v.class_end[c] = static_cast<std::uint16_t>(v.order.size());
  }
  order_bytes_ +=
      v.order.capacity() * sizeof(std::uint16_t) + v.class_end.capacity() * sizeof(std::uint16_t) + 2 * kMallocHeader;
}

bool JointEnvironment::cluster_ok(PlanStats& stats, int j, const Cell* old_cells, std::size_t mi, const Triangle& from3,
                                  const Triangle& to3) {
  if (!s_.move_cache) {
    ++stats.step_checks;
    return checker_.cluster_step_valid(j, from3.data(), to3.data());
  }
  MoveVerdicts& v = verdicts(j, old_cells);
  const std::uint64_t bit = 1ull << (mi & 63);
  if (v.known[mi >> 6] & bit) {
    ++stats.cache_hits;
    return (v.valid[mi >> 6] & bit) != 0;
  }
  ++stats.step_checks;
  const bool ok = checker_.cluster_step_valid(j, from3.data(), to3.data());
  v.known[mi >> 6] |= bit;
  if (ok) v.valid[mi >> 6] |= bit;
  return ok;
}

// Assigns cluster `level`'s move in every possible way, starting from scratch_ level `level`
// (clusters < level already moved), for the expansion of full node `parent`. Only children
// with lo < key <= hi are generated; their checks run only then; children whose f reaches the
// incumbent's cost are dropped. Returns the smallest key above hi (+inf when none), the
// threshold of this node's next partial expansion, and the smallest f among those children.
Deferred JointEnvironment::expand_level(SearchCore& core, int parent, int level, double partial, double f_node,
                                        double lo, double hi) {
  PlanStats& stats = core.counters();
  // A copy: adding children may reallocate the pool that state(parent) points into.
  Cell* old = parent_scratch_.data() + static_cast<std::size_t>(level) * width_;
  std::copy(core.state(parent), core.state(parent) + width_, old);
  const double g = core.g(parent);
  Cell* mixed = scratch_.data() + static_cast<std::size_t>(level) * width_;
  Cell* child = scratch_.data() + static_cast<std::size_t>(level + 1) * width_;
  const Cell* old_k = old + 6 * level;
  const bool last = level + 1 == m_;
  ClusterSwap& swap = swap_[level];
  swap.prepare(mixed, level);
  Deferred next;
  Triangle from3, to3;
  for (int l = 0; l < 3; ++l) from3[l] = position(old_k, l);
  std::vector<std::uint16_t>& candidates = candidates_[static_cast<std::size_t>(level)];
  candidate_moves(core, level, old_k, swap, last, g, partial, hi, next, candidates);
  std::copy(mixed, mixed + width_, child);  // the expansion changes only cluster `level`'s cells
  Cell* block = child + 6 * level;
  for (const std::uint16_t mi : candidates) {
    if (core.interrupted()) return next;
    const ClusterMove& mv = moves_[mi];
    const int a = mv.leader[0], b = mv.leader[1], c = mv.leader[2];
    for (int l = 0; l < 3; ++l) std::copy(swap.cells(l, mv.leader[l]), swap.cells(l, mv.leader[l]) + 2, block + 2 * l);
    const double next_partial = partial + (s_.cost == CostKind::Joint ? mv.squared : mv.length);
    if (last && next_partial == 0) continue;  // every leader stays: not a step
    // The child's f first (cheap); the certified checks only for children generated now.
    double h, f;
    if (fast_joint_) {
      // Heuristic parts of the child from the other clusters' precomputed part.
      const double dk = has_fields_ ? swap.cluster_distance_sq(a, b, c) : 0.0;
      const double assigned = swap.before_sq + dk, rest = swap.after_sq;
      if (!std::isfinite(assigned + rest)) continue;
      if (has_fields_) {
        // The obstacle-aware part alone often puts the child past the window: its f is then
        // deferred with that lower bound (a re-expansion computes the rest).
        const double f_obstacle = obstacle_bound(last, g, next_partial, assigned, rest);
        if (f_obstacle >= core.upper()) continue;
        if (core.key_of(f_obstacle, g) > hi) {
          next.add(core.key_of(f_obstacle, g), f_obstacle);
          continue;
        }
      }
      const double lat = swap.lattice(a, b, c);
      h = has_fields_ ? std::max(lat, std::sqrt(assigned + rest)) : lat;
      if (last) {
        f = g + std::sqrt(next_partial) + h;
      } else {
        f = std::max(f_node, g + heuristic_.lattice_completion_bound(child, 3 * (level + 1), next_partial));
        if (has_fields_) f = std::max(f, obstacle_bound(false, g, next_partial, assigned, rest));
      }
    } else {
      h = heuristic_(child);
      if (!std::isfinite(h)) continue;
      f = last ? g + step_cost(next_partial) + h : std::max(f_node, g + partial_bound(next_partial, level + 1) + h);
    }
    if (f >= core.upper()) continue;  // cannot beat the incumbent
    const double key = core.key_of(f, g);
    if (key > hi) {
      next.add(key, f);
      continue;
    }
    if (key <= lo && (last || s_.operator_decomposition)) continue;  // generated by an earlier expansion
    // A full child already reached as cheaply needs no certified checks: it would be dropped.
    const int known = last ? core.find(child) : -1;
    if (known >= 0 && g + step_cost(next_partial) >= core.g(known)) continue;
    for (int l = 0; l < 3; ++l) to3[l] = position(child + 6 * level, l);
    if (!cluster_ok(stats, level, old_k, mi, from3, to3)) continue;
    bool pairs_ok = true;
    for (int i = 0; i < level && pairs_ok; ++i) {
      Triangle fi, ti;
      for (int l = 0; l < 3; ++l) {
        fi[l] = position(old + 6 * i, l);
        ti[l] = position(mixed + 6 * i, l);
      }
      ++stats.step_checks;
      pairs_ok = checker_.pair_ok(i, level, fi.data(), ti.data(), from3.data(), to3.data());
    }
    if (!pairs_ok) continue;
    if (last) {
      core.add_child(parent, g + step_cost(next_partial), h, key, child, known);
    } else if (s_.operator_decomposition) {
      if (!core.can_grow(inters_) || !core.can_grow(inter_pool_, static_cast<std::size_t>(width_))) return next;
      const int idx = static_cast<int>(inters_.size());
      inters_.push_back({parent, next_partial, f});
      inter_pool_.insert(inter_pool_.end(), child, child + width_);
      core.push({key, g + partial_bound(next_partial, level + 1), 0, idx, level + 1, -kInf, f});
    } else {
      // Without decomposition the product of all clusters' moves is enumerated here; the key
      // is a lower bound for the whole subtree's keys, so a subtree above hi is skipped as a unit.
      next.add(expand_level(core, parent, level + 1, next_partial, f_node, lo, hi));
    }
  }
  return next;
}

void JointEnvironment::clear_intermediates() {
  inters_ = {};
  inter_pool_ = {};
}

double JointEnvironment::memory_bytes() const {
  // A cache entry: its hash node (the pair, a next pointer and the cached hash), one bucket slot
  // and the two verdict bit vectors, each heap block with malloc's 16-byte header (bench_memory:
  // the process's peak RSS stays within the limit).
  const std::size_t entry = sizeof(std::pair<const ClusterKey, MoveVerdicts>) + 2 * sizeof(void*) + kMallocHeader +
                            sizeof(void*) + 2 * (words_ * sizeof(std::uint64_t) + kMallocHeader);
  return static_cast<double>(inter_pool_.capacity() * sizeof(Cell) + inters_.capacity() * sizeof(Intermediate) +
                             heuristic_.memory_bytes() + order_bytes_) +
         static_cast<double>(cache_.size()) * static_cast<double>(entry);
}

}  // namespace mccd::search
