#pragma once
// OMPL logs through a process-wide handler. During a run mccd routes it here: warnings and errors
// become PlanResult::notes, OMPL's chatter (info, debug) is dropped.
#include <ompl/util/Console.h>

#include <mutex>
#include <string>
#include <vector>

namespace mccd::ompl_detail {

/// Installs the capturing handler for its lifetime (calls are serialised by plan_ompl, so there is
/// at most one at a time) and restores OMPL's previous handler and log level afterwards.
class ScopedLogCapture {
 public:
  ScopedLogCapture();
  ~ScopedLogCapture();
  ScopedLogCapture(const ScopedLogCapture&) = delete;
  ScopedLogCapture& operator=(const ScopedLogCapture&) = delete;
  /// The warnings and errors logged so far.
  std::vector<std::string> messages() const;
  /// A note of mccd's own about the run, kept with OMPL's messages.
  void add(std::string note);

 private:
  struct Handler final : ompl::msg::OutputHandler {
    void log(const std::string& text, ompl::msg::LogLevel level, const char* filename, int line) override;
    mutable std::mutex mutex;
    std::vector<std::string> messages;
  };
  Handler handler_;
  ompl::msg::OutputHandler* previous_handler_;
  ompl::msg::LogLevel previous_level_;
};

}  // namespace mccd::ompl_detail
