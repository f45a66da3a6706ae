#include "mccd/planning/search_budget.hpp"

#include <utility>

namespace mccd {

SearchBudget::SearchBudget(Clock::time_point start, double time_limit_s, double max_memory_mb,
                           ProgressCallback progress)
    : start_(start), time_limit_s_(time_limit_s), max_memory_mb_(max_memory_mb), progress_(std::move(progress)) {}

bool SearchBudget::report(const PlanStats& stats, double now_s) {
  if (!report_due(now_s)) return true;
  next_report_s_ = now_s + kProgressPeriodS;
  PlanStats now = stats;
  now.time_s = now_s;
  return progress_(now);
}

std::optional<PlanStatus> SearchBudget::check(double memory_mb, const PlanStats& stats) {
  if (over_memory(memory_mb)) return PlanStatus::MemoryLimit;
  const double now = elapsed_s();
  if (time_up(now)) return PlanStatus::TimeLimit;
  if (!report(stats, now)) return PlanStatus::TimeLimit;
  return std::nullopt;
}

}  // namespace mccd
