// The files a field run leaves in its output folder, written the same way by `cropnav run`,
// `drive` and `replay`: config.yaml before the run, metrics.json, trajectory.csv and
// events.log after it (also after an interrupted run).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "cropnav/core/run_loop.hpp"

namespace cropnav::tools {

/// Creates `dir` and its parents; throws std::runtime_error "cannot create --out folder
/// 'DIR': why" when that fails.
void create_output_folder(const std::filesystem::path& dir);

/// DIR/metrics.json (metrics_to_json), DIR/trajectory.csv (write_trajectory_csv) and
/// DIR/events.log: a "# SCENARIO_LABEL seed SEED" line, the navigation events and a last line
/// "t=T_END s stop: MESSAGE" (T_END the last sample's time, 0.00 without samples). Throws
/// std::runtime_error naming a file that can not be written.
void write_run_outputs(const std::filesystem::path& dir, const std::string& scenario_label,
                       std::int64_t seed, const RunResult& result);

}  // namespace cropnav::tools
