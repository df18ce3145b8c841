// See progress_line.hpp.
#include "cropnav/tools/progress_line.hpp"

#include <unistd.h>

#include <iomanip>
#include <ostream>

namespace cropnav::tools {

ProgressLine::ProgressLine(std::ostream& out, std::string label, bool enabled)
    : out_(out), label_(std::move(label)), enabled_(enabled) {}

bool ProgressLine::enabled_for_stderr() { return isatty(STDERR_FILENO) != 0; }

void ProgressLine::on_start(const Scenario& /*scenario*/, Backend& backend) {
  const GroundTruth* truth = backend.ground_truth();
  rows_total_ = truth ? static_cast<int>(truth->rows.size()) : -1;
  wall_start_ = last_print_ = std::chrono::steady_clock::now();
}

void ProgressLine::on_tick(const TickView& tick) {
  if (!enabled_ || tick.output == nullptr || tick.navigation == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ <= std::chrono::milliseconds(500)) return;
  last_print_ = now;
  const double wall_s = std::chrono::duration<double>(now - wall_start_).count();
  const double sim_s = tick.t_since_start_s;
  const std::ios_base::fmtflags flags = out_.flags();
  out_ << "\r[" << label_ << "] rows done " << tick.navigation->rows_followed();
  if (rows_total_ >= 0) out_ << "/" << rows_total_;
  out_ << std::fixed << std::setprecision(1) << "  sim " << sim_s << " s  RTF "
       << std::setprecision(2) << (wall_s > 0 ? sim_s / wall_s : 0.0) << "x  "
       << to_string(tick.output->state) << "/" << to_string(tick.output->camera) << "        "
       << std::flush;
  out_.flags(flags);
  printed_ = true;
}

void ProgressLine::on_stop(const StopReason& /*reason*/) {
  if (printed_) out_ << "\n" << std::flush;
}

}  // namespace cropnav::tools
