// `cropnav replay FILE.bag [--scenario FILE] [--out DIR] [--set KEY=VALUE]...
//  [--max-omega-diff RADPS] [--quiet]`: feeds a bag's camera images through the detector, the
// navigation scheme and the controller offline and writes the commands they would have sent.
//
// It is `cropnav run` on the `bag` backend (plugins/ros1/src/bag_backend.cpp): the same control
// loop, so DIR/trajectory.csv holds the commands (pose columns empty) and DIR/events.log the
// navigation events. The scenario is the one a recorded run stored in the bag, or --scenario
// for a bag from a real field. For regression, the replayed commands are compared tick by tick
// with the recorded ones (/cropnav/cmd_vel of `run --record`, else /cmd_vel of a real drive).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "backend_swap.hpp"
#include "bag_io.hpp"
#include "bag_recorder.hpp"
#include "command.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

long long micros(double t_s) { return std::llround(t_s * 1e6); }

struct Comparison {
  std::string topic;
  int ticks = 0;
  double max_dv_mps = 0.0, max_domega_radps = 0.0;
};

/// Replayed commands (trajectory.csv of the run) against the bag's recorded ones.
Comparison compare_commands(const std::string& bag_path, const BagSummary& summary,
                            const fs::path& trajectory_csv) {
  Comparison cmp;
  for (const char* topic : {BagRecorder::kRecordedCommandTopic, "/cmd_vel"}) {
    for (const auto& t : summary.topics)
      if (cmp.topic.empty() && t.name == topic && t.datatype == "geometry_msgs/Twist")
        cmp.topic = t.name;
  }
  if (cmp.topic.empty()) return cmp;
  std::map<long long, VelocityCommand> recorded;
  read_bag(bag_path, {cmp.topic}, [&](const BagMessage& m) {
    recorded[micros(m.stamp_s)] = m.twist;
    return true;
  });
  std::ifstream csv(trajectory_csv);
  std::string line;
  std::getline(csv, line);  // header: t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,state,...
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (cells.size() < 7 || cells[6] == "done") continue;
    const auto it = recorded.find(micros(std::stod(cells[0])));
    if (it == recorded.end()) continue;
    ++cmp.ticks;
    cmp.max_dv_mps = std::max(cmp.max_dv_mps, std::abs(std::stod(cells[4]) - it->second.v_mps));
    cmp.max_domega_radps =
        std::max(cmp.max_domega_radps, std::abs(std::stod(cells[5]) - it->second.omega_radps));
  }
  return cmp;
}

std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

std::string yaml_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

int replay_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string bag_path, scenario_path, out_dir;
  std::vector<std::string> sets;
  double max_omega_diff = -1.0;
  bool quiet = false;
  options.add_options()                                                //
      ("bag", po::value(&bag_path)->required(), "bag file to replay")  //
      ("scenario", po::value(&scenario_path),
       "scenario for the plugins (default: the one a recorded run stored in the bag)")          //
      ("out", po::value(&out_dir), "output folder (default: out/<bag name>_replay)")            //
      ("set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")  //
      ("max-omega-diff", po::value(&max_omega_diff),
       "rad/s: exit 1 when a replayed yaw rate differs more from the recorded one")  //
      ("quiet", po::bool_switch(&quiet), "no progress line and no summary");
  po::positional_options_description positional;
  positional.add("bag", 1);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav replay FILE.bag [--scenario FILE] [--out DIR] [--set KEY=VALUE]... "
      "[--max-omega-diff RADPS] [--quiet]";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;

  std::vector<std::string> run_args;
  BagSummary summary;
  const int prepared = run_guarded("replay", [&]() -> int {
    if (out_dir.empty()) {
      out_dir = (fs::path("out") / (fs::path(bag_path).stem().string() + "_replay")).string();
    }
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec)
      throw std::runtime_error("cannot create --out folder '" + out_dir + "': " + ec.message());
    summary = read_bag_summary(bag_path);
    if (scenario_path.empty()) {
      const BagTopics topics;
      if (!summary.recorded_run) {
        throw ConfigError(bag_path + ": the bag holds no " + topics.scenario +
                          " (it was not written by `cropnav run --record`): give --scenario");
      }
      std::string text;
      read_bag(bag_path, {topics.scenario}, [&](const BagMessage& m) {
        text = m.text;
        return false;
      });
      scenario_path = (fs::path(out_dir) / "recorded_scenario.yaml").string();
      std::ofstream out(scenario_path);
      out << text;
      if (!out) throw std::runtime_error("cannot write '" + scenario_path + "'");
    }
    std::vector<std::string> all_sets = sets;
    all_sets.push_back("backend.params.file=" + yaml_quoted(fs::absolute(bag_path).string()));
    std::vector<std::string> run_sets;
    run_args.push_back(scenario_for_backend(scenario_path, all_sets, "bag", out_dir,
                                            "replay_scenario.yaml", "replay", run_sets));
    run_args.insert(run_args.end(), {"--out", out_dir});
    for (const std::string& set : run_sets) run_args.insert(run_args.end(), {"--set", set});
    if (quiet) run_args.push_back("--quiet");
    return kExitOk;
  });
  if (prepared != kExitOk) return prepared;
  const int run_code = call_run_command(run_args, "replay");
  if (run_code == kExitUsage) return run_code;

  return run_guarded("replay", [&]() -> int {
    // The run ends "not completed" at the end of the bag; only other reasons are failures.
    const std::string stop = last_line(fs::path(out_dir) / "events.log");
    const bool whole_bag =
        stop.find("stop: backend stopped: end of the bag") != std::string::npos ||
        stop.find("stop: field done") != std::string::npos;
    const Comparison cmp =
        compare_commands(bag_path, summary, fs::path(out_dir) / "trajectory.csv");
    if (!quiet) {
      if (cmp.ticks > 0) {
        std::cout << std::setprecision(6) << "cropnav replay: compared with " << cmp.topic << " on "
                  << cmp.ticks << " ticks: max |dv| " << cmp.max_dv_mps << " m/s, max |domega| "
                  << cmp.max_domega_radps << " rad/s\n";
      } else {
        std::cout << "cropnav replay: no recorded commands at the replayed ticks to compare with\n";
      }
      std::cout << "  commands in " << (fs::path(out_dir) / "trajectory.csv").string() << "\n";
    }
    if (!whole_bag) {
      std::cerr << "cropnav replay: error: the replay stopped early: " << stop << "\n";
      return kExitRuntime;
    }
    if (max_omega_diff >= 0.0) {
      if (cmp.ticks == 0) {
        std::cerr << "cropnav replay: error: --max-omega-diff: no recorded commands to compare\n";
        return kExitRuntime;
      }
      if (cmp.max_domega_radps > max_omega_diff) {
        std::cerr << "cropnav replay: error: replayed yaw rates differ from the recorded ones by "
                  << "up to " << cmp.max_domega_radps << " rad/s (> " << max_omega_diff << ")\n";
        return kExitRuntime;
      }
    }
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("replay", "feed a bag's images through detector, navigation, controller offline",
                replay_command);

}  // namespace cropnav::cli
