// The one-line progress display of a run on a terminal ("rows done 2/3  sim 41.5 s  RTF
// 1.93x  follow_row/front"), rewritten in place at most twice a second. A run observer.
#pragma once

#include <chrono>
#include <iosfwd>
#include <string>

#include "cropnav/core/run_loop.hpp"

namespace cropnav::tools {

class ProgressLine final : public RunObserver {
 public:
  /// label: the line's prefix, e.g. "cropnav run". Prints nothing when `enabled` is false (use
  /// enabled_for_stderr() for "stderr is a terminal").
  ProgressLine(std::ostream& out, std::string label, bool enabled);
  /// True when stderr is a terminal.
  static bool enabled_for_stderr();

  void on_start(const Scenario& scenario, Backend& backend) override;
  void on_tick(const TickView& tick) override;
  void on_stop(const StopReason& reason) override;

 private:
  std::ostream& out_;
  std::string label_;
  bool enabled_;
  bool printed_ = false;
  int rows_total_ = -1;  // -1: the backend has no ground truth
  std::chrono::steady_clock::time_point wall_start_, last_print_;
};

}  // namespace cropnav::tools
