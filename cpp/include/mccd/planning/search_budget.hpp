#pragma once
/// The budget of one planning run, shared by the grid searches and the OMPL planners: its time
/// limit, its memory limit and the progress callback's cadence. Each planner measures its own
/// memory (the A*: its data structures; OMPL: the growth of the process's resident set) and asks
/// the budget whether the run must end.
#include <chrono>
#include <optional>

#include "mccd/planning/plan_result.hpp"

namespace mccd {

class SearchBudget {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr double kProgressPeriodS = 0.25;  ///< seconds between progress reports

  SearchBudget(Clock::time_point start, double time_limit_s, double max_memory_mb, ProgressCallback progress = {});

  Clock::time_point start() const { return start_; }
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double time_limit_s() const { return time_limit_s_; }
  double max_memory_mb() const { return max_memory_mb_; }
  bool time_up(double now_s) const { return now_s >= time_limit_s_; }
  bool over_memory(double memory_mb) const { return memory_mb > max_memory_mb_; }

  /// True when a progress callback exists and its next report is due at now_s.
  bool report_due(double now_s) const { return progress_ && now_s >= next_report_s_; }
  /// Hands `stats` (time_s set to now_s) to the progress callback when a report is due; false
  /// when the callback asks the run to stop. Exceptions from the callback propagate.
  bool report(const PlanStats& stats, double now_s);

  /// The limit a run using `memory_mb` has hit now, after a due progress report (a "stop" from
  /// the callback counts as TimeLimit); nothing when it may go on.
  std::optional<PlanStatus> check(double memory_mb, const PlanStats& stats);

 private:
  Clock::time_point start_;
  double time_limit_s_, max_memory_mb_;
  ProgressCallback progress_;
  double next_report_s_ = kProgressPeriodS;
};

}  // namespace mccd
