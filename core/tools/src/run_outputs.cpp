// See run_outputs.hpp.
#include "cropnav/tools/run_outputs.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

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
                       std::int64_t seed, const RunResult& result,
                       const std::vector<std::string>& lost) {
  std::vector<std::string> errors = lost;
  const auto write = [&](const char* name, const std::string& text, Durability durability) {
    try {
      write_text_file(dir / name, text, durability);
    } catch (const OutputError& e) {
      errors.push_back(e.what());
    }
  };
  std::ostringstream csv;
  write_trajectory_csv(result.record, csv);
  write("trajectory.csv", csv.str(), Durability::kNormal);
  std::ostringstream log;
  log << "# " << scenario_label << " seed " << seed << "\n";
  write_event_log(result.record, log);
  const auto& samples = result.record.samples;
  const double t_end_s = samples.empty() ? 0.0 : samples.back().t_s;
  log << std::fixed << std::setprecision(2) << "t=" << t_end_s << "s stop: " << result.stop.message
      << "\n";
  write("events.log", log.str(), Durability::kNormal);
  // metrics.json is the run's result (a sweep reads it): only a run with all its outputs has one.
  if (errors.empty()) write("metrics.json", metrics_to_json(result.metrics), Durability::kDurable);
  if (errors.empty()) return;
  std::error_code ignored;
  std::filesystem::remove(dir / "metrics.json", ignored);
  std::string message;
  for (const auto& error : errors) message += error + "\n";
  throw OutputError(message + "metrics.json not written: the run's outputs are incomplete");
}

}  // namespace cropnav::tools
