// Running a scenario on another backend than the one it names: `cropnav drive` (ros1) and
// `cropnav replay` (bag) take simulated scenarios and recorded runs' configurations as they are.
#pragma once

#include <string>
#include <vector>

namespace cropnav::cli {

/// Returns the scenario file to run with backend `backend`: `scenario_path` itself when its
/// backend already is `backend`, otherwise `out_dir`/`file_name`, its effective configuration
/// with the `world` section dropped and `backend: {plugin: BACKEND}`.
/// `sets` are the user's --set overrides: those for the other keys are validated against the
/// original scenario; `run_sets` receives the ones to pass to `cropnav run` (all of them, or
/// only backend.* when the scenario was rewritten, since they belong to the new backend).
/// Throws ConfigError / PluginError like load_scenario.
std::string scenario_for_backend(const std::string& scenario_path,
                                 const std::vector<std::string>& sets, const std::string& backend,
                                 const std::string& out_dir, const std::string& file_name,
                                 const std::string& command, std::vector<std::string>& run_sets);

/// Calls the registered `run` command with `args`; its exit code.
int call_run_command(const std::vector<std::string>& args, const std::string& command);

}  // namespace cropnav::cli
