// The files a field run leaves in its output folder, written the same way by `cropnav run`,
// `drive` and `replay`: config.yaml before the run, trajectory.csv, events.log and metrics.json
// after it (also after an interrupted run).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cropnav/core/run_loop.hpp"

namespace cropnav::tools {

/// Creates `dir` and its parents; throws std::runtime_error "cannot create --out folder
/// 'DIR': why" when that fails.
void create_output_folder(const std::filesystem::path& dir);

/// DIR/trajectory.csv (write_trajectory_csv), DIR/events.log (a "# SCENARIO_LABEL seed SEED"
/// line, the navigation events and a last line "t=T_END s stop: MESSAGE", T_END the last
/// sample's time, 0.00 without samples) and, last, DIR/metrics.json (metrics_to_json, fsynced).
/// metrics.json is the run's result marker: it is written only when every other output was,
/// including the run's outputs already lost (`lost`, "cannot write 'FILE': why" each);
/// otherwise any old one is removed and OutputError lists every file lost, one per line,
/// ending "metrics.json not written: the run's outputs are incomplete".
void write_run_outputs(const std::filesystem::path& dir, const std::string& scenario_label,
                       std::int64_t seed, const RunResult& result,
                       const std::vector<std::string>& lost = {});

}  // namespace cropnav::tools
