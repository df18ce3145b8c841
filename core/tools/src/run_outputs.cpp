// See run_outputs.hpp.
#include "cropnav/tools/run_outputs.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/trajectory.hpp"
#include "cropnav/tools/files.hpp"

namespace cropnav::tools {

void create_output_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw std::runtime_error("cannot create --out folder '" + dir.string() + "': " + ec.message());
  }
}

void write_run_outputs(const std::filesystem::path& dir, const std::string& scenario_label,
                       std::int64_t seed, const RunResult& result) {
  write_text_file(dir / "metrics.json", metrics_to_json(result.metrics));
  std::ostringstream csv;
  write_trajectory_csv(result.record, csv);
  write_text_file(dir / "trajectory.csv", csv.str());
  std::ostringstream log;
  log << "# " << scenario_label << " seed " << seed << "\n";
  write_event_log(result.record, log);
  const auto& samples = result.record.samples;
  const double t_end_s = samples.empty() ? 0.0 : samples.back().t_s;
  log << std::fixed << std::setprecision(2) << "t=" << t_end_s << "s stop: " << result.stop.message
      << "\n";
  write_text_file(dir / "events.log", log.str());
}

}  // namespace cropnav::tools
