// `cropnav replay FILE.bag [--scenario FILE] [--out DIR] [--set KEY=VALUE]...
//  [--max-omega-diff RADPS] [--quiet]`: feeds a bag's camera images through the detector, the
// navigation scheme and the controller offline and writes the commands they would have sent.
//
// run_field() on the `bag` backend (plugins/ros1/src/bag_backend.cpp), so DIR/trajectory.csv
// holds the commands (pose columns empty) and DIR/events.log the navigation events. The
// scenario is the one a recorded run stored in the bag (kept as DIR/recorded_scenario.yaml),
// or --scenario for a bag from a real field. For regression, the replayed commands are
// compared tick by tick, in memory, with the recorded ones (/cropnav/cmd_vel of
// `run --record`, else /cmd_vel of a real drive).
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "bag_support.hpp"
#include "command.hpp"
#include "cropnav/core/backend_swap.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/run_outputs.hpp"
#include "field_run.hpp"

#ifdef CROPNAV_HAVE_ROSBAG
#include "cropnav/ros1/bag_io.hpp"
#endif

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

struct ReplayArgs {
  ScenarioOptions common;  // scenario_path: --scenario (optional)
  std::string bag_path;
  double max_omega_diff_radps = -1.0;
};

#ifdef CROPNAV_HAVE_ROSBAG

std::string yaml_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// The scenario the bag's recorded run carried, saved into the output folder.
std::string save_recorded_scenario(const std::string& bag_path, const ros1::BagSummary& summary,
                                   const std::string& out_dir) {
  if (!summary.recorded_run) {
    throw ConfigError(bag_path + ": the bag holds no " + ros1::topic::kScenario +
                      " (it was not written by `cropnav run --record`): give --scenario");
  }
  std::string text;
  ros1::read_bag(bag_path, {ros1::topic::kScenario}, [&](const ros1::BagMessage& m) {
    text = m.text;
    return false;
  });
  const std::string path = (fs::path(out_dir) / "recorded_scenario.yaml").string();
  tools::write_text_file(path, text);
  return path;
}

/// The replay ran through the bag (or to the navigation's own end, as the recorded run did).
bool played_whole_bag(StopCode code) {
  return code == StopCode::kBackendStopped || code == StopCode::kFieldDone ||
         code == StopCode::kNoFurtherRow || code == StopCode::kRowLost;
}

int replay_bag(ReplayArgs& args) {
  std::string& out_dir = args.common.out_dir;
  if (out_dir.empty())
    out_dir = (fs::path("out") / (fs::path(args.bag_path).stem().string() + "_replay")).string();
  tools::create_output_folder(out_dir);
  ros1::BagSummary summary;
  try {
    summary = ros1::read_bag_summary(args.bag_path);
  } catch (const ros1::BagInputError& e) {
    throw ConfigError(e.what());  // a bad input file: exit 2, as for the other readers
  }
  std::string scenario_path = args.common.scenario_path;
  if (scenario_path.empty())
    scenario_path = save_recorded_scenario(args.bag_path, summary, out_dir);

  const PluginHost host;
  SplitOverrides overrides = split_backend_overrides(args.common.overrides());
  overrides.backend.push_back(
      Override{"backend.params.file", yaml_quoted(fs::absolute(args.bag_path).string())});
  const Scenario original = load_scenario(scenario_path, overrides.scenario, host);
  const Scenario sc = on_backend(original, "bag", overrides.backend, host);

  FieldRunOptions options;
  options.command = "replay";
  options.scenario_label = scenario_path;
  options.out_dir = out_dir;
  options.quiet = args.common.quiet;
  const FieldRun run = run_field_with_outputs(sc, options);
  if (run.result.stop.code == StopCode::kInterrupted) return run.exit_code;

  const ros1::CommandComparison cmp = ros1::compare_commands(
      ros1::read_recorded_commands(args.bag_path, summary), run.result.record);
  if (!args.common.quiet) {
    if (cmp.ticks > 0) {
      std::cout << std::setprecision(6) << "cropnav replay: compared with " << cmp.topic << " on "
                << cmp.ticks << " ticks: max |dv| " << cmp.max_dv_mps << " m/s, max |domega| "
                << cmp.max_domega_radps << " rad/s";
      if (cmp.max_domega_radps > 0.0) std::cout << " (t=" << cmp.worst_domega_t_s << " s)";
      std::cout << "\n";
    } else {
      std::cout << "cropnav replay: no recorded commands at the replayed ticks to compare with\n";
    }
  }
  if (!played_whole_bag(run.result.stop.code)) {
    std::cerr << "cropnav replay: error: the replay stopped early ("
              << to_string(run.result.stop.code) << "): " << run.result.stop.message << "\n";
    return kExitRuntime;
  }
  if (args.max_omega_diff_radps >= 0.0) {
    if (cmp.ticks == 0) {
      std::cerr << "cropnav replay: error: --max-omega-diff: no recorded commands to compare\n";
      return kExitRuntime;
    }
    if (!(cmp.max_domega_radps <= args.max_omega_diff_radps)) {
      std::cerr << "cropnav replay: error: replayed yaw rates differ from the recorded ones by "
                << "up to " << cmp.max_domega_radps << " rad/s at t=" << cmp.worst_domega_t_s
                << " s (> " << args.max_omega_diff_radps << ")\n";
      return kExitRuntime;
    }
  }
  return kExitOk;
}

#else

int replay_bag(ReplayArgs& args) { throw ConfigError(no_bag_support(args.bag_path)); }

#endif

int replay_command(const std::vector<std::string>& argv) {
  ReplayArgs args;
  po::options_description options("options");
  po::positional_options_description positional;
  ScenarioOptions& common = args.common;
  options.add_options()                                                     //
      ("bag", po::value(&args.bag_path)->required(), "bag file to replay")  //
      ("scenario", po::value(&common.scenario_path),
       "scenario for the plugins (default: the one a recorded run stored in the bag)")       //
      ("out", po::value(&common.out_dir), "output folder (default: out/<bag name>_replay)")  //
      ("set", po::value(&common.sets)->composing(),
       "override a key: --set a.b.c=value (repeatable)")  //
      ("max-omega-diff", po::value(&args.max_omega_diff_radps),
       "rad/s: exit 1 when a replayed yaw rate differs more from the recorded one")  //
      ("quiet", po::bool_switch(&common.quiet), "no progress line and no summary");
  positional.add("bag", 1);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav replay FILE.bag [--scenario FILE] [--out DIR] [--set KEY=VALUE]... "
      "[--max-omega-diff RADPS] [--quiet]";
  if (!parse_command_line(argv, options, positional, usage, vm, exit_code)) return exit_code;
  return run_guarded("replay", [&]() -> int { return replay_bag(args); });
}

}  // namespace

CROPNAV_COMMAND("replay", "feed a bag's images through detector, navigation, controller offline",
                replay_command);

}  // namespace cropnav::cli
