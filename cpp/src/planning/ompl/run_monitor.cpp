#include "run_monitor.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace mccd::ompl_detail {

namespace {
constexpr double kProbePeriodS = 0.005;        // anytime curve resolution for probed planners
constexpr double kHousekeepingPeriodS = 0.02;  // memory reads
constexpr double kSameCost = 1e-9;             // relative: improvements below it are rounding
}  // namespace

double resident_memory_mb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  long pages_total = 0, pages_resident = 0;
  const int read = std::fscanf(f, "%ld %ld", &pages_total, &pages_resident);
  std::fclose(f);
  if (read != 2) return 0;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

RunMonitor::RunMonitor(Clock::time_point start, double time_limit_s, double max_memory_mb, ProgressCallback progress,
                       const CheckCounters& counters)
    : budget_(start, time_limit_s, max_memory_mb, std::move(progress)),
      counters_(counters),
      baseline_mb_(resident_memory_mb()) {}

void RunMonitor::set_cost_probe(std::function<double()> probe, CostProbeThread thread) {
  probe_ = std::move(probe);
  probe_thread_ = probe_ ? thread : CostProbeThread::None;
}

bool RunMonitor::should_stop() {
  if (stop_.load(std::memory_order_relaxed)) return true;
  const double now = elapsed_s();
  const bool on_solver = std::this_thread::get_id() == solver_thread_;
  if (on_solver) {
    if (now >= next_housekeeping_s_) housekeeping(now);
    if (probe_thread_ == CostProbeThread::Solver && now >= next_probe_solver_s_) {
      next_probe_solver_s_ = now + kProbePeriodS;
      probe_cost(now);
    }
  } else if (probe_thread_ == CostProbeThread::Helper && now >= next_probe_helper_s_) {
    next_probe_helper_s_ = now + kProbePeriodS;
    probe_cost(now);
  }
  if (budget_.time_up(now)) stop_.store(true);
  return stop_.load(std::memory_order_relaxed);
}

void RunMonitor::housekeeping(double now_s) {
  next_housekeeping_s_ = now_s + kHousekeepingPeriodS;
  const double growth = std::max(0.0, resident_memory_mb() - baseline_mb_);
  if (growth > peak_growth_mb_.load()) peak_growth_mb_.store(growth);
  if (budget_.over_memory(growth)) {
    memory_exceeded_.store(true);
    stop_.store(true);
  }
  if (!budget_.report_due(now_s)) return;  // stats() only for a report
  try {
    if (!budget_.report(stats(), now_s)) stop_.store(true);
  } catch (...) {
    callback_error_ = std::current_exception();
    stop_.store(true);
  }
}

void RunMonitor::probe_cost(double now_s) { add_sample(now_s, probe_()); }

void RunMonitor::record(double cost) { add_sample(elapsed_s(), cost); }

void RunMonitor::add_sample(double now_s, double cost) {
  if (!std::isfinite(cost)) return;
  std::lock_guard<std::mutex> lock(trace_mutex_);
  if (trace_.empty() || cost < trace_.back().cost * (1 - kSameCost)) {
    trace_.push_back({now_s, cost});
  } else if (cost < trace_.back().cost) {
    trace_.back().cost = cost;  // the same plan again, up to rounding: not an improvement in time
  }
}

std::vector<CostSample> RunMonitor::trace() const {
  std::lock_guard<std::mutex> lock(trace_mutex_);
  return trace_;
}

double RunMonitor::first_solution_s() const {
  std::lock_guard<std::mutex> lock(trace_mutex_);
  return trace_.empty() ? std::numeric_limits<double>::quiet_NaN() : trace_.front().time_s;
}

double RunMonitor::peak_memory_mb() const {
  return std::max(peak_growth_mb_.load(), std::max(0.0, resident_memory_mb() - baseline_mb_));
}

PlanStats RunMonitor::stats() const {
  PlanStats s;
  s.configuration_checks = counters_.configurations.load(std::memory_order_relaxed);
  s.step_checks = counters_.segments.load(std::memory_order_relaxed);
  s.peak_memory_mb = peak_growth_mb_.load();
  s.time_s = elapsed_s();
  s.first_solution_s = first_solution_s();
  return s;
}

}  // namespace mccd::ompl_detail
