// `cropnav run [SCENARIO] [--out DIR] [--set KEY=VALUE]... [--seed N] [--quiet]`: the main job.
// Loads the scenario, runs the whole field with run_field() (run_loop.hpp) and writes
// metrics.json, trajectory.csv, the effective config.yaml, events.log and the pictures into
// DIR; exit 0 when the field was completed. SIGINT/SIGTERM stop the run at the next tick: the
// outputs are written as usual and the exit code is 130/143.
#include <filesystem>
#include <memory>

#include "bag_support.hpp"
#include "command.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/tools/default_scenario.hpp"
#include "field_run.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

struct RunArgs {
  ScenarioOptions common;
  long long seed = -1;
  bool no_pictures = false;
  std::string video_path, record_path;
  bool seed_given = false;
};

/// The scenario with --set and --seed applied.
Scenario load_run_scenario(RunArgs& args, const PluginHost& host) {
  if (args.common.scenario_path.empty())
    args.common.scenario_path = tools::find_default_scenario().string();
  std::vector<Override> overrides = args.common.overrides();
  if (args.seed_given) {
    if (args.seed < 0 || args.seed > 4294967295LL)
      throw ConfigError("--seed " + std::to_string(args.seed) + ": expected 0..4294967295");
    overrides.push_back(Override{"run.seed", std::to_string(args.seed)});
  }
  return load_scenario(args.common.scenario_path, overrides, host);
}

int run_scenario(RunArgs& args) {
  const PluginHost host;
  const Scenario sc = load_run_scenario(args, host);
  FieldRunOptions options;
  options.command = "run";
  options.scenario_label = args.common.scenario_path;
  options.out_dir = args.common.out_dir.empty()
                        ? (fs::path("out") / fs::path(args.common.scenario_path).stem()).string()
                        : args.common.out_dir;
  options.quiet = args.common.quiet;
  options.pictures = !args.no_pictures;
  options.video_path = args.video_path;
  if (!options.video_path.empty() && fs::path(options.video_path).is_relative() &&
      !fs::path(options.video_path).has_parent_path())
    options.video_path = (fs::path(options.out_dir) / options.video_path).string();  // into DIR
  std::unique_ptr<RunObserver> recorder;
  if (!args.record_path.empty()) {
    recorder = open_bag_recorder(args.record_path, sc);
    options.observers.push_back(recorder.get());
  }
  return run_field_with_outputs(sc, options).exit_code;
}

int run_command(const std::vector<std::string>& argv) {
  RunArgs args;
  po::options_description options("options");
  po::positional_options_description positional;
  args.common.declare(options, positional, "scenario YAML (default: the paper's test field)",
                      "output folder (default: out/<scenario name>)", false);
  options.add_options()                                                                       //
      ("seed", po::value(&args.seed), "seed of the world (same as --set run.seed=N)")         //
      ("record", po::value(&args.record_path), "also write the run as a ROS bag (FILE.bag)")  //
      ("video", po::value(&args.video_path)->implicit_value("camera.avi"),
       "also write the camera overlay stream as an MJPEG video (default DIR/camera.avi)")  //
      ("no-pictures", po::bool_switch(&args.no_pictures),
       "skip trajectory.png, signals.png and the camera_*.png key frames");
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav run [SCENARIO] [--out DIR] [--set KEY=VALUE]... [--seed N] [--quiet] "
      "[--video [FILE]] [--no-pictures] [--record FILE.bag]";
  if (!parse_command_line(argv, options, positional, usage, vm, exit_code)) return exit_code;
  args.seed_given = vm.count("seed") > 0;
  return run_guarded("run", [&]() -> int { return run_scenario(args); });
}

}  // namespace

CROPNAV_COMMAND("run", "run a whole field: navigation, control, metrics (the main job)",
                run_command);

}  // namespace cropnav::cli
