#pragma once
// Watches one OMPL run: ends it at the time budget, the memory limit or the caller's request
// (one SearchBudget, as the grid searches'), and records the anytime curve (best cost against time).
#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "certified_validity.hpp"
#include "mccd/planning/plan_result.hpp"
#include "mccd/planning/search_budget.hpp"
#include "planner_factory.hpp"

namespace mccd::ompl_detail {

class RunMonitor {
 public:
  using Clock = SearchBudget::Clock;
  RunMonitor(Clock::time_point start, double time_limit_s, double max_memory_mb, ProgressCallback progress,
             const CheckCounters& counters);

  /// The planner's termination condition: true once the run must end. Called very often, from
  /// the solver thread and (PRM*) its helper thread; cheap and thread-safe.
  bool should_stop();
  /// `probe` returns the planner's best cost (NaN/inf when none); it is only called from `thread`.
  void set_cost_probe(std::function<double()> probe, CostProbeThread thread);
  /// A plan of this cost is known now (kept when it improves the best so far).
  void record(double cost);

  double elapsed_s() const { return budget_.elapsed_s(); }
  bool memory_exceeded() const { return memory_exceeded_.load(); }
  std::vector<CostSample> trace() const;
  double first_solution_s() const;
  double peak_memory_mb() const;
  PlanStats stats() const;  ///< the running counters
  /// An exception thrown by the progress callback stops the run and is rethrown here, after
  /// OMPL's solve() has returned (OMPL's planners are not exception-safe: PRM* would leave its
  /// helper thread unjoined).
  void rethrow_callback_error() const {
    if (callback_error_) std::rethrow_exception(callback_error_);
  }

 private:
  void housekeeping(double now_s);  // memory and progress, solver thread only
  void probe_cost(double now_s);
  void add_sample(double now_s, double cost);

  SearchBudget budget_;
  const CheckCounters& counters_;
  std::thread::id solver_thread_ = std::this_thread::get_id();
  std::atomic<bool> stop_{false};
  std::atomic<bool> memory_exceeded_{false};
  std::exception_ptr callback_error_;

  std::function<double()> probe_;
  CostProbeThread probe_thread_ = CostProbeThread::None;
  double next_probe_solver_s_ = 0, next_probe_helper_s_ = 0;  // each touched by its own thread only
  double next_housekeeping_s_ = 0;

  double baseline_mb_;
  std::atomic<double> peak_growth_mb_{0};
  mutable std::mutex trace_mutex_;
  std::vector<CostSample> trace_;
};

/// Resident memory of this process (MB); 0 where /proc is unavailable.
double resident_memory_mb();

}  // namespace mccd::ompl_detail
