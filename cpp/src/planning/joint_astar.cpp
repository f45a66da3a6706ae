#include "mccd/planning/joint_astar.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "mccd/core/errors.hpp"
#include "mccd/planning/heuristics.hpp"
#include "mccd/planning/infeasibility.hpp"
#include "state_table.hpp"

namespace mccd {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// One cluster's move: the displacement of its three leaders in grid cells.
struct ClusterMove {
  std::array<Cell, 6> delta{};
  double squared = 0;  // squared Euclidean length of the move in R^6 (m^2)
  double length = 0;   // sum of the three leaders' lengths (m)
};

std::vector<ClusterMove> cluster_moves(const Grid& grid, MoveSet set) {
  const auto& lm = leader_moves(set);
  const int n = static_cast<int>(lm.size());
  std::vector<ClusterMove> out;
  out.reserve(static_cast<std::size_t>(n * n * n));
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        ClusterMove mv;
        const int ids[3] = {a, b, c};
        for (int l = 0; l < 3; ++l) {
          const auto& d = lm[static_cast<std::size_t>(ids[l])];
          mv.delta[2 * l] = static_cast<Cell>(d[0]);
          mv.delta[2 * l + 1] = static_cast<Cell>(d[1]);
          const double sx = d[0] * grid.dx, sy = d[1] * grid.dy;
          mv.squared += sx * sx + sy * sy;
          mv.length += std::sqrt(sx * sx + sy * sy);
        }
        out.push_back(mv);
      }
  return out;
}

struct ClusterKey {
  std::array<Cell, 6> cells;
  int cluster;
  bool operator==(const ClusterKey& o) const { return cluster == o.cluster && cells == o.cells; }
};
struct ClusterKeyHash {
  std::size_t operator()(const ClusterKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.cluster) * 0x9E3779B97F4A7C15ull;
    for (Cell c : k.cells) h = (h ^ static_cast<std::uint16_t>(c)) * 0x100000001B3ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};
// Two bits per move: known, valid.
struct MoveVerdicts {
  std::vector<std::uint64_t> known, valid;
};

struct Entry {
  double f, g;
  std::uint64_t seq;
  int index;  // full node (level 0) or intermediate node
  int level;  // 0: full node; k > 0: clusters 0..k-1 assigned
};
struct EntryOrder {  // std::priority_queue pops the "largest": invert
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.seq > b.seq;
  }
};

struct Intermediate {
  int parent;      // full node whose expansion this continues
  double partial;  // squared length (joint) or summed length (sum) assigned so far
};

class JointSearch {
 public:
  JointSearch(const StepChecker& checker, const Grid& grid, const PlannerSettings& settings, const ProgressCallback& progress,
              Clock::time_point t0, std::vector<Cell> goal)
      : checker_(checker),
        grid_(grid),
        s_(settings),
        progress_(progress),
        t0_(t0),
        m_(checker.num_clusters()),
        width_(6 * checker.num_clusters()),
        goal_(std::move(goal)),
        heuristic_(checker, grid, goal_, settings),
        moves_(cluster_moves(grid, settings.moves)),
        table_(width_) {
    const double max_leader_sq = settings.moves == MoveSet::Eight ? grid.dx * grid.dx + grid.dy * grid.dy
                                                                  : std::max(grid.dx * grid.dx, grid.dy * grid.dy);
    rest_sq_.resize(static_cast<std::size_t>(m_) + 1);
    for (int k = 0; k <= m_; ++k) rest_sq_[k] = 3.0 * (m_ - k) * max_leader_sq;
    words_ = (moves_.size() + 63) / 64;
    scratch_.assign(static_cast<std::size_t>(m_ + 1) * width_, 0);
    parent_scratch_.assign(static_cast<std::size_t>(m_ + 1) * width_, 0);
  }

  const Heuristic& heuristic() const { return heuristic_; }

  PlanResult run(const std::vector<Cell>& start) {
    PlanResult result;
    const double h0 = heuristic_(start.data());
    add_full(start.data(), 0.0, -1);
    if (!std::isfinite(h0)) return finish(result, PlanStatus::NoSolution, -1);
    push({h0, 0.0, 0, 0, 0});
    int goal_index = -1;
    long long pops = 0;
    PlanStatus status = PlanStatus::NoSolution;
    while (!open_.empty()) {
      if ((++pops & 255) == 0) {
        const PlanStatus limit = check_limits();
        if (limit != PlanStatus::Solved) {
          status = limit;
          break;
        }
      }
      const Entry e = open_.top();
      open_.pop();
      if (e.level == 0) {
        const int n = e.index;
        if (closed_[n] || e.g != g_[n]) continue;  // stale entry
        if (std::equal(goal_.begin(), goal_.end(), state(n))) {
          goal_index = n;
          status = PlanStatus::Solved;
          break;
        }
        if (s_.max_expansions >= 0 && stats_.expanded >= s_.max_expansions) {
          status = PlanStatus::ExpansionLimit;
          break;
        }
        closed_[n] = 1;
        ++stats_.expanded;
        std::copy(state(n), state(n) + width_, scratch_.begin());
        expand(n, 0, 0.0, e.f);
      } else {
        ++stats_.intermediate_expanded;
        const Intermediate in = inters_[static_cast<std::size_t>(e.index)];
        std::copy(inter_state(e.index), inter_state(e.index) + width_,
                  scratch_.begin() + static_cast<std::ptrdiff_t>(e.level) * width_);
        expand(in.parent, e.level, in.partial, e.f);
      }
    }
    return finish(result, status, goal_index);
  }

  PlanStats stats_;

 private:
  const Cell* state(int n) const { return pool_.data() + static_cast<std::size_t>(n) * width_; }
  const Cell* inter_state(int i) const { return inter_pool_.data() + static_cast<std::size_t>(i) * width_; }

  void push(Entry e) {
    e.seq = seq_++;
    open_.push(e);
    ++stats_.generated;
  }

  int add_full(const Cell* cells, double g, int parent) {
    const int idx = static_cast<int>(g_.size());
    pool_.insert(pool_.end(), cells, cells + width_);
    g_.push_back(g);
    parent_.push_back(parent);
    closed_.push_back(0);
    table_.insert(idx, pool_);
    return idx;
  }

  double step_cost(double partial) const { return s_.cost == CostKind::Joint ? std::sqrt(partial) : partial; }

  // Lower bound on the step's cost once clusters 0..level-1 are assigned (see the header).
  double partial_bound(double partial, int assigned) const {
    if (s_.cost == CostKind::Sum) return partial;
    const double r = rest_sq_[static_cast<std::size_t>(assigned)];
    return std::sqrt(partial + r) - std::sqrt(r);
  }

  Vec2 position(const Cell* cells, int leader) const { return grid_.point(cells[2 * leader], cells[2 * leader + 1]); }

  bool cluster_ok(int j, const Cell* old_cells, std::size_t mi, const Triangle& from3, const Triangle& to3) {
    if (!s_.move_cache) {
      ++stats_.step_checks;
      return checker_.cluster_step_valid(j, from3.data(), to3.data());
    }
    ClusterKey key;
    std::copy(old_cells, old_cells + 6, key.cells.begin());
    key.cluster = j;
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      it = cache_.emplace(key, MoveVerdicts{std::vector<std::uint64_t>(words_, 0), std::vector<std::uint64_t>(words_, 0)}).first;
    }
    MoveVerdicts& v = it->second;
    const std::uint64_t bit = 1ull << (mi & 63);
    if (v.known[mi >> 6] & bit) {
      ++stats_.cache_hits;
      return (v.valid[mi >> 6] & bit) != 0;
    }
    ++stats_.step_checks;
    const bool ok = checker_.cluster_step_valid(j, from3.data(), to3.data());
    v.known[mi >> 6] |= bit;
    if (ok) v.valid[mi >> 6] |= bit;
    return ok;
  }

  // Assigns cluster `level`'s move in every possible way, starting from scratch_ level `level`
  // (clusters < level already moved), for the expansion of full node `parent`.
  void expand(int parent, int level, double partial, double f_parent) {
    // A copy: adding children may reallocate the pool that state(parent) points into.
    Cell* old = parent_scratch_.data() + static_cast<std::size_t>(level) * width_;
    std::copy(state(parent), state(parent) + width_, old);
    const double g = g_[parent];
    Cell* mixed = scratch_.data() + static_cast<std::size_t>(level) * width_;
    Cell* child = scratch_.data() + static_cast<std::size_t>(level + 1) * width_;
    const Cell* old_k = old + 6 * level;
    Triangle from3, to3;
    for (int l = 0; l < 3; ++l) from3[l] = position(old_k, l);
    for (std::size_t mi = 0; mi < moves_.size(); ++mi) {
      const ClusterMove& mv = moves_[mi];
      std::array<Cell, 6> moved;
      bool inside = true;
      for (int c = 0; c < 6 && inside; ++c) {
        const int v = old_k[c] + mv.delta[c];
        inside = v >= 0 && v < ((c & 1) ? grid_.ny : grid_.nx);
        moved[c] = static_cast<Cell>(v);
      }
      if (!inside) continue;
      for (int l = 0; l < 3; ++l) to3[l] = position(moved.data(), l);
      if (!cluster_ok(level, old_k, mi, from3, to3)) continue;
      bool pairs_ok = true;
      for (int i = 0; i < level && pairs_ok; ++i) {
        Triangle fi, ti;
        for (int l = 0; l < 3; ++l) {
          fi[l] = position(old + 6 * i, l);
          ti[l] = position(mixed + 6 * i, l);
        }
        ++stats_.step_checks;
        pairs_ok = checker_.pair_ok(i, level, fi.data(), ti.data(), from3.data(), to3.data());
      }
      if (!pairs_ok) continue;
      std::copy(mixed, mixed + width_, child);
      std::copy(moved.begin(), moved.end(), child + 6 * level);
      const double next_partial = partial + (s_.cost == CostKind::Joint ? mv.squared : mv.length);
      if (level + 1 == m_) {
        if (next_partial == 0) continue;  // every leader stays: not a step
        add_child(parent, g + step_cost(next_partial), child);
      } else if (s_.operator_decomposition) {
        const double h = heuristic_(child);
        if (!std::isfinite(h)) continue;
        const double f = std::max(f_parent, g + partial_bound(next_partial, level + 1) + h);
        const int idx = static_cast<int>(inters_.size());
        inters_.push_back({parent, next_partial});
        inter_pool_.insert(inter_pool_.end(), child, child + width_);
        push({f, g + partial_bound(next_partial, level + 1), 0, idx, level + 1});
      } else {
        expand(parent, level + 1, next_partial, f_parent);
      }
    }
  }

  void add_child(int parent, double g, const Cell* cells) {
    const int found = table_.find(cells, pool_);
    if (found >= 0) {
      if (g >= g_[found]) return;
      if (closed_[found]) {
        closed_[found] = 0;
        ++stats_.reopened;
      }
      g_[found] = g;
      parent_[found] = parent;
      push({g + heuristic_(cells), g, 0, found, 0});
      return;
    }
    const double h = heuristic_(cells);
    if (!std::isfinite(h)) return;
    const int idx = add_full(cells, g, parent);
    push({g + h, g, 0, idx, 0});
  }

  double memory_mb() const {
    const double bytes = static_cast<double>(pool_.capacity() * sizeof(Cell) + g_.capacity() * sizeof(double) +
                                             parent_.capacity() * sizeof(int) + closed_.capacity() + table_.memory_bytes() +
                                             inter_pool_.capacity() * sizeof(Cell) + inters_.capacity() * sizeof(Intermediate) +
                                             open_.size() * sizeof(Entry) * 2 + heuristic_.memory_bytes()) +
                         static_cast<double>(cache_.size()) * static_cast<double>(sizeof(ClusterKey) + 2 * words_ * 8 + 64);
    return bytes / (1024.0 * 1024.0);
  }

  PlanStatus check_limits() {
    const double mb = memory_mb();
    stats_.peak_memory_mb = std::max(stats_.peak_memory_mb, mb);
    if (mb > s_.max_memory_mb) return PlanStatus::MemoryLimit;
    const double t = seconds_since(t0_);
    if (t > s_.time_limit_s) return PlanStatus::TimeLimit;
    if (progress_ && t >= next_progress_) {
      next_progress_ = t + 0.25;
      stats_.time_s = t;
      if (!progress_(stats_)) return PlanStatus::TimeLimit;
    }
    return PlanStatus::Solved;  // "no limit hit"
  }

  PlanResult& finish(PlanResult& result, PlanStatus status, int goal_index) {
    stats_.peak_memory_mb = std::max(stats_.peak_memory_mb, memory_mb());
    result.status = status;
    if (status == PlanStatus::Solved) {
      std::vector<int> chain;
      for (int n = goal_index; n >= 0; n = parent_[n]) chain.push_back(n);
      std::reverse(chain.begin(), chain.end());
      for (int n : chain) {
        std::vector<Vec2> cfg(static_cast<std::size_t>(3 * m_));
        for (int l = 0; l < 3 * m_; ++l) cfg[l] = position(state(n), l);
        result.waypoints.push_back(std::move(cfg));
      }
      result.objective = g_[goal_index];
      result.cost = joint_path_cost(result.waypoints);
    }
    return result;
  }

  const StepChecker& checker_;
  const Grid& grid_;
  PlannerSettings s_;
  const ProgressCallback& progress_;
  Clock::time_point t0_;
  double next_progress_ = 0.25;
  int m_, width_;
  std::vector<Cell> goal_;
  Heuristic heuristic_;
  std::vector<ClusterMove> moves_;
  std::vector<double> rest_sq_;
  std::size_t words_ = 0;

  std::vector<Cell> pool_;
  std::vector<double> g_;
  std::vector<int> parent_;
  std::vector<char> closed_;
  detail::StateTable table_;
  std::vector<Intermediate> inters_;
  std::vector<Cell> inter_pool_;
  std::vector<Cell> scratch_;         // per level: the joint state being assembled
  std::vector<Cell> parent_scratch_;  // per level: the expanded full node's state
  std::priority_queue<Entry, std::vector<Entry>, EntryOrder> open_;
  std::uint64_t seq_ = 0;
  std::unordered_map<ClusterKey, MoveVerdicts, ClusterKeyHash> cache_;
};

std::vector<Cell> to_cells(const Grid& grid, const std::vector<Vec2>& points, const char* what) {
  std::vector<Cell> cells;
  cells.reserve(points.size() * 2);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = grid.cell_of(points[i], std::string(what) + ": cluster " + std::to_string(i / 3 + 1) + " leader " +
                                               std::to_string(i % 3 + 1));
    cells.push_back(static_cast<Cell>(c[0]));
    cells.push_back(static_cast<Cell>(c[1]));
  }
  return cells;
}

}  // namespace

PlanResult plan_astar(const StepChecker& checker, const Grid& grid, const std::vector<Vec2>& start,
                      const std::vector<Vec2>& goal, const PlannerSettings& settings, const ProgressCallback& progress) {
  const auto t0 = Clock::now();
  settings.validate();
  grid.validate();
  const std::size_t leaders = static_cast<std::size_t>(3 * checker.num_clusters());
  require(start.size() == leaders, "start must hold " + std::to_string(leaders) + " leader positions, got " + std::to_string(start.size()));
  require(goal.size() == leaders, "goal must hold " + std::to_string(leaders) + " leader positions, got " + std::to_string(goal.size()));
  const std::vector<Cell> start_cells = to_cells(grid, start, "start");
  std::vector<Cell> goal_cells = to_cells(grid, goal, "goal");

  PlanResult result;
  if (settings.diagnose) {
    Diagnosis d = diagnose_before_search(checker, start, goal);
    if (!d.reason.empty()) {
      result.status = PlanStatus::NoSolution;
      result.diagnosis = std::move(d);
      result.stats.time_s = seconds_since(t0);
      return result;
    }
  }
  JointSearch search(checker, grid, settings, progress, t0, goal_cells);
  if (settings.diagnose && search.heuristic().has_leader_fields()) {
    Diagnosis d = diagnose_leaders(checker, search.heuristic(), start_cells);
    if (!d.reason.empty()) {
      result.status = PlanStatus::NoSolution;
      result.diagnosis = std::move(d);
      result.stats.time_s = seconds_since(t0);
      return result;
    }
  }
  if (settings.diagnose && checker.num_clusters() > 1) {
    // A cluster that cannot reach its goal even alone makes the joint problem infeasible. Each
    // per-cluster search gets a quarter of the budget; hitting it leaves the question open.
    PlannerSettings alone = settings;
    alone.diagnose = false;
    alone.time_limit_s = settings.time_limit_s / 4;
    alone.max_expansions = settings.max_expansions < 0 ? -1 : settings.max_expansions / 4;
    for (int j = 0; j < checker.num_clusters(); ++j) {
      const StepChecker single = single_cluster_checker(checker, j);
      const std::vector<Vec2> s3(start.begin() + 3 * j, start.begin() + 3 * j + 3);
      const std::vector<Vec2> g3(goal.begin() + 3 * j, goal.begin() + 3 * j + 3);
      const PlanResult sub = plan_astar(single, grid, s3, g3, alone, progress);
      if (sub.status != PlanStatus::NoSolution) continue;
      result.status = PlanStatus::NoSolution;
      result.diagnosis = {"cluster_unreachable", j,
                          checker.problem().cluster_name(j) +
                              " cannot reach its goal even alone: no sequence of certified steps (deformation bound, "
                              "no-fly-zone clearance, airspace) leads there"};
      result.stats = sub.stats;
      result.stats.time_s = seconds_since(t0);
      return result;
    }
  }
  result = search.run(start_cells);
  result.stats = search.stats_;
  result.stats.time_s = seconds_since(t0);
  if (result.status == PlanStatus::NoSolution && result.diagnosis.reason.empty()) {
    result.diagnosis = {"exhausted", -1,
                        "no plan exists: every configuration reachable by certified steps was searched"};
  }
  return result;
}

}  // namespace mccd
