#include "search_core.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "mccd/core/errors.hpp"

namespace mccd::search {

namespace {

struct EntryOrder {  // std::priority_queue's order pops the "largest": invert
  // Smallest key first; among equal keys the larger g (deeper node); then the entry pushed first.
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.seq > b.seq;
  }
};

}  // namespace

SearchCore::SearchCore(Environment& env, const Grid& grid, std::vector<Cell> goal, const PlannerSettings& settings,
                       SearchBudget& budget)
    : env_(env),
      grid_(grid),
      s_(settings),
      budget_(budget),
      width_(static_cast<int>(goal.size())),
      goal_(std::move(goal)),
      window_(settings.partial_expansion_window * std::min(grid.dx, grid.dy)),
      weight_(settings.suboptimality),
      table_(width_) {}

void SearchCore::offer_incumbent(const std::vector<std::vector<Vec2>>& waypoints, double cost) {
  if (waypoints.empty() || !(cost < upper_)) return;
  upper_ = cost;
  incumbent_ = waypoints;
  trace_.push_back({budget_.elapsed_s(), cost});
}

void SearchCore::on_probe(long long first, std::function<void(SearchCore&)> hook) {
  next_probe_ = first;
  probe_hook_ = std::move(hook);
}

PlanResult SearchCore::run(const std::vector<Cell>& start) {
  PlanResult result;
  const double h0 = env_.heuristic(start.data());
  if (add_full(start.data(), 0.0, -1) < 0) return finish(result, PlanStatus::MemoryLimit, -1);
  if (!std::isfinite(h0)) return finish(result, PlanStatus::NoSolution, -1);
  push({key_of(h0, 0.0), 0.0, 0, 0, 0, -kInf, h0});
  int goal_index = -1;
  long long pops = 0;
  PlanStatus status = PlanStatus::NoSolution;
  while (!open_.empty()) {
    if ((++pops & 255) == 0) {
      if (const std::optional<PlanStatus> limit = limit_hit()) {
        status = *limit;
        break;
      }
    }
    if (probe_hook_ && stats_.generated >= next_probe_) {
      next_probe_ = std::max(next_probe_, 1000LL) * kProbeGrowth;
      probe_hook_(*this);
    }
    if (memory_hit_) {
      status = PlanStatus::MemoryLimit;
      break;
    }
    if (cut_) {
      status = *cut_;
      break;
    }
    const Entry e = pop();
    if (e.f >= upper_) {
      // Every entry's key is at least the incumbent's cost; the entry on an optimal path has a
      // key <= W x optimum (W = 1: = its f <= optimum), so the incumbent is within W of it.
      restore(e);  // stays in the open list for the lower bound
      status = PlanStatus::Solved;
      break;
    }
    const double hi = e.f + window_;
    Deferred next;
    if (e.level == 0) {
      const int n = e.index;
      if (e.g != g_[n]) continue;  // stale: the node was reached again more cheaply
      if (e.lo == -kInf) {         // its first expansion
        if (closed_[n]) continue;
        if (std::equal(goal_.begin(), goal_.end(), state(n))) {
          goal_index = n;
          status = PlanStatus::Solved;
          restore(e);  // its g bounds the optimum too (W > 1: the optimum may be below)
          break;
        }
        if (s_.max_expansions >= 0 && stats_.expanded >= s_.max_expansions) {
          status = PlanStatus::ExpansionLimit;
          restore(e);  // not expanded: still open, and its f bounds the optimum
          break;
        }
        closed_[n] = 1;
        ++stats_.expanded;
      } else {
        ++stats_.reexpanded;
      }
      next = env_.expand(*this, n, e.lo, hi);
    } else {
      ++stats_.intermediate_expanded;
      const std::optional<Deferred> d = env_.expand_intermediate(*this, e, hi);
      if (!d) continue;
      next = *d;
    }
    if (memory_hit_ || cut_) lost_bound_ = std::min(lost_bound_, e.bound);  // children may be missing
    // The next layer reaches a window above the next key: with real-valued costs almost every
    // child has its own f, and one child per re-expansion would repeat the whole enumeration.
    if (next.key < kInf) push({next.key, e.g, 0, e.index, e.level, hi, next.bound});
  }
  return finish(result, status, goal_index);
}

void SearchCore::push(Entry e) {
  e.seq = seq_++;
  open_.push_back(e);
  std::push_heap(open_.begin(), open_.end(), EntryOrder{});
  ++stats_.generated;
}

// Puts a popped entry back unchanged (no new sequence number, not counted as generated).
void SearchCore::restore(const Entry& e) {
  open_.push_back(e);
  std::push_heap(open_.begin(), open_.end(), EntryOrder{});
}

Entry SearchCore::pop() {
  std::pop_heap(open_.begin(), open_.end(), EntryOrder{});
  const Entry e = open_.back();
  open_.pop_back();
  return e;
}

// A proven lower bound on the optimum now: no path avoids every open entry, every dropped one
// and the incumbent (entries of stale or closed nodes only lower it).
double SearchCore::lower_bound() const {
  double lb = std::min(upper_, lost_bound_);
  for (const Entry& e : open_) lb = std::min(lb, e.bound);
  return lb;
}

int SearchCore::add_full(const Cell* cells, double g, int parent) {
  if (!can_grow(pool_, static_cast<std::size_t>(width_)) || !can_grow(g_) || !can_grow(parent_) || !can_grow(closed_))
    return -1;
  if (table_.would_grow() &&
      budget_.over_memory(memory_mb() + static_cast<double>(2 * table_.memory_bytes()) / (1024.0 * 1024.0))) {
    memory_hit_ = true;
    return -1;
  }
  const int idx = static_cast<int>(g_.size());
  pool_.insert(pool_.end(), cells, cells + width_);
  g_.push_back(g);
  parent_.push_back(parent);
  closed_.push_back(0);
  table_.insert(idx, pool_);
  return idx;
}

void SearchCore::add_child(int parent, double g, double h, double key, const Cell* cells, int found) {
  if (found >= 0) {
    if (closed_[found]) {
      closed_[found] = 0;
      ++stats_.reopened;
    }
    g_[found] = g;
    parent_[found] = parent;
    push({key, g, 0, found, 0, -kInf, g + h});
    return;
  }
  const int idx = add_full(cells, g, parent);
  if (idx < 0) return;
  push({key, g, 0, idx, 0, -kInf, g + h});
}

double SearchCore::memory_mb() const {
  const double bytes = static_cast<double>(pool_.capacity() * sizeof(Cell) + g_.capacity() * sizeof(double) +
                                           parent_.capacity() * sizeof(int) + closed_.capacity() +
                                           table_.memory_bytes() + open_.size() * sizeof(Entry) * 2) +
                       env_.memory_bytes();
  return bytes / (1024.0 * 1024.0);
}

// The limit this run has hit (MemoryLimit, TimeLimit; a progress callback's "stop" counts as
// TimeLimit), or nothing.
std::optional<PlanStatus> SearchCore::limit_hit() {
  const double mb = memory_mb();
  stats_.peak_memory_mb = std::max(stats_.peak_memory_mb, mb);
  return budget_.check(mb, stats_);
}

PlanResult& SearchCore::finish(PlanResult& result, PlanStatus status, int goal_index) {
  stats_.peak_memory_mb = std::max(stats_.peak_memory_mb, memory_mb());
  // The open list is empty only when everything was searched: the incumbent is then optimal.
  if (status == PlanStatus::NoSolution && !incumbent_.empty()) status = PlanStatus::Solved;
  result.status = status;
  result.cost_trace = trace_;
  if (status == PlanStatus::NoSolution)
    result.diagnosis = {DiagnosisReason::Exhausted, -1,
                        "no plan exists: every configuration reachable by certified steps was searched"};
  const int leaders = width_ / 2;
  if (goal_index >= 0) {
    std::vector<int> chain;
    for (int n = goal_index; n >= 0; n = parent_[n]) chain.push_back(n);
    std::reverse(chain.begin(), chain.end());
    for (int n : chain) {
      std::vector<Vec2> cfg(static_cast<std::size_t>(leaders));
      for (int l = 0; l < leaders; ++l) cfg[l] = grid_.point(state(n)[2 * l], state(n)[2 * l + 1]);
      result.waypoints.push_back(std::move(cfg));
    }
    result.objective = g_[goal_index];
    result.cost = joint_path_cost(result.waypoints);
  } else if (!incumbent_.empty()) {
    result.waypoints = incumbent_;
    result.objective = upper_;
    result.cost = joint_path_cost(result.waypoints);
  }
  // A problem without a plan has the bound +inf (nothing cheaper exists); a limit with nothing
  // found still proves the bound.
  stats_.lower_bound = status == PlanStatus::NoSolution && goal_index < 0 && open_.empty() ? kInf : lower_bound();
  if (result.has_plan()) stats_.lower_bound = std::min(stats_.lower_bound, result.objective);
  return result;
}

namespace {
std::vector<Cell> endpoint_cells(const Grid& grid, const std::vector<Vec2>& points, int clusters, const char* name) {
  const std::size_t leaders = static_cast<std::size_t>(3 * clusters);
  require(points.size() == leaders, ErrorCode::BadShape,
          std::string(name) + " must hold " + std::to_string(leaders) + " leader positions, got " +
              std::to_string(points.size()),
          at(name));
  return grid.cells_of(points, name);
}
}  // namespace

GridEndpoints validated_endpoints(const PlannerSettings& settings, const Grid& grid, int clusters,
                                  const std::vector<Vec2>& start, const std::vector<Vec2>& goal) {
  settings.validate();
  grid.validate();
  return {endpoint_cells(grid, start, clusters, "start"), endpoint_cells(grid, goal, clusters, "goal")};
}

}  // namespace mccd::search
