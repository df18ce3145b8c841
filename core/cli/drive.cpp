// `cropnav drive SCENARIO [--out DIR] [--set KEY=VALUE]... [--quiet]`: the navigation on a real
// robot through the `ros1` backend: run_field() with the same progress line, event log and
// outputs as `cropnav run`, without ground-truth metrics. SIGINT/SIGTERM stop the robot and
// the run (exit 130/143) with every output written.
//
// A scenario whose backend is not ros1 (a simulated scenario, or the config.yaml a recorded run
// left behind) is driven with the same robot, detector, controller and navigation on the ros1
// backend with its defaults (on_backend(), cropnav/core/backend_swap.hpp); `--set backend.params.*`
// then applies to the ros1 backend. DIR/config.yaml is the configuration that was driven.
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/backend_swap.hpp"
#include "field_run.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

int drive_scenario(const ScenarioOptions& args) {
  const PluginHost host;
  const SplitOverrides overrides = split_backend_overrides(args.overrides());
  // Everything but the backend parts, which belong to the ros1 backend, checked on the original.
  const Scenario original = load_scenario(args.scenario_path, overrides.scenario, host);
  const Scenario sc = on_backend(original, "ros1", overrides.backend, host);
  if (original.backend.plugin != sc.backend.plugin) {
    std::cerr << "cropnav drive: " << args.scenario_path << " uses backend '"
              << original.backend.plugin << "': running the same robot, detector, controller and "
              << "navigation on backend ros1\n";
  }
  FieldRunOptions options;
  options.command = "drive";
  options.scenario_label = args.scenario_path;
  options.out_dir =
      args.out_dir.empty()
          ? (fs::path("out") / (fs::path(args.scenario_path).stem().string() + "_drive")).string()
          : args.out_dir;
  options.quiet = args.quiet;
  return run_field_with_outputs(sc, options).exit_code;
}

int drive_command(const std::vector<std::string>& argv) {
  ScenarioOptions args;
  po::options_description options("options");
  po::positional_options_description positional;
  args.declare(options, positional, "scenario YAML",
               "output folder (default: out/<scenario name>_drive)", true);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage = "cropnav drive SCENARIO [--out DIR] [--set KEY=VALUE]... [--quiet]";
  if (!parse_command_line(argv, options, positional, usage, vm, exit_code)) return exit_code;
  return run_guarded("drive", [&]() -> int { return drive_scenario(args); });
}

}  // namespace

CROPNAV_COMMAND("drive", "drive a real robot: the navigation on the ros1 backend (ROS 1 topics)",
                drive_command);

}  // namespace cropnav::cli
