// `cropnav drive SCENARIO [--out DIR] [--set KEY=VALUE]... [--quiet]`: the navigation on a real
// robot through the `ros1` backend. It is `cropnav run` with backend.plugin = ros1: the same
// control loop, progress line, event log and outputs, without ground-truth metrics.
//
// A scenario whose backend is not ros1 (a simulated scenario, or the config.yaml a recorded run
// left behind) is driven with the same robot, detector, controller and navigation: its
// effective configuration is written to DIR/drive_scenario.yaml with the `world` section
// dropped and `backend: {plugin: ros1}`. `--set backend.*` then applies to the ros1 backend.
#include <filesystem>

#include "backend_swap.hpp"
#include "command.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

int drive_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  bool quiet = false;
  options.add_options()                                                                         //
      ("scenario", po::value(&scenario_path)->required(), "scenario YAML")                      //
      ("out", po::value(&out_dir), "output folder (default: out/<scenario name>_drive)")        //
      ("set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")  //
      ("quiet", po::bool_switch(&quiet), "no progress line and no summary table");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage = "cropnav drive SCENARIO [--out DIR] [--set KEY=VALUE]... [--quiet]";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;

  std::vector<std::string> run_args;
  const int prepared = run_guarded("drive", [&]() -> int {
    if (out_dir.empty()) {
      out_dir = (fs::path("out") / (fs::path(scenario_path).stem().string() + "_drive")).string();
    }
    std::vector<std::string> run_sets;
    run_args.push_back(scenario_for_backend(scenario_path, sets, "ros1", out_dir,
                                            "drive_scenario.yaml", "drive", run_sets));
    run_args.insert(run_args.end(), {"--out", out_dir});
    for (const std::string& set : run_sets) run_args.insert(run_args.end(), {"--set", set});
    if (quiet) run_args.push_back("--quiet");
    return kExitOk;
  });
  if (prepared != kExitOk) return prepared;
  return call_run_command(run_args, "drive");
}

}  // namespace

CROPNAV_COMMAND("drive", "drive a real robot: the navigation on the ros1 backend (ROS 1 topics)",
                drive_command);

}  // namespace cropnav::cli
