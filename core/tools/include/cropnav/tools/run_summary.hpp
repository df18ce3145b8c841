// The table `cropnav run` prints after a run, from the metric schema (core/evaluator.hpp).
#pragma once

#include <ostream>
#include <string>

#include "cropnav/core/evaluator.hpp"

namespace cropnav::tools {

/// "cropnav COMMAND: COMPLETED (stop reason)" and one row per metric the schema shows in the run
/// summary: ground-truth metrics only when has_truth, trouble counters only when non-zero.
void format_run_summary(const RunMetrics& metrics, bool has_truth, std::ostream& out,
                        const std::string& command = "run");

}  // namespace cropnav::tools
