// `cropnav run [SCENARIO] [--out DIR] [--set KEY=VALUE]... [--seed N] [--quiet]`: the main job.
// Loads the scenario, runs the whole field with run_field() (run_loop.hpp) and writes
// metrics.json, trajectory.csv, the effective config.yaml, events.log and the pictures into
// DIR; exit 0 when the field was completed. SIGINT/SIGTERM stop the run at the next tick: the
// outputs are written as usual and the exit code is 130/143.
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "bag_recorder.hpp"
#include "command.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/core/run_loop.hpp"
#include "cropnav/core/trajectory.hpp"
#include "cropnav/tools/nav_overlay.hpp"
#include "cropnav/tools/progress_line.hpp"
#include "run_plots.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

constexpr const char* kDefaultScenario = "paper_test_field.yaml";

/// The worlds/ folder: $CROPNAV_WORLDS_DIR, the source tree next to the build tree
/// (<build>/bin/cropnav -> <source>/worlds), then the install prefix's share/cropnav/worlds.
std::string find_default_scenario() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("CROPNAV_WORLDS_DIR")) candidates.push_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path().parent_path().parent_path() / "worlds");
    candidates.push_back(exe.parent_path().parent_path() / "share" / "cropnav" / "worlds");
  }
  candidates.push_back("worlds");
  for (const fs::path& dir : candidates)
    if (fs::exists(dir / kDefaultScenario, ec)) return (dir / kDefaultScenario).string();
  std::string tried;
  for (const fs::path& dir : candidates) {
    tried += ' ';  // two appends: `" " + string` trips a GCC 12 -Wrestrict false positive
    tried += dir.string();
  }
  throw ConfigError(std::string("no SCENARIO given and the default scenario ") + kDefaultScenario +
                    " was not found (looked in:" + tried + "; set CROPNAV_WORLDS_DIR)");
}

/// `--record`: the bag recorder fed by the run loop.
class RecorderObserver final : public RunObserver {
 public:
  explicit RecorderObserver(BagRecorder& recorder) : recorder_(recorder) {}
  bool wants_frames() const override { return true; }
  void on_frame(CameraId camera, const ImageView& frame, const Detections&) override {
    recorder_.on_frame(camera, frame);
  }
  void on_tick(const TickView& tick) override {
    if (tick.done) return;  // nothing was commanded on the last tick
    recorder_.end_tick(tick.t_s, *tick.backend, tick.command, *tick.output,
                       tick.navigation->events());
  }
  void on_stop(const StopReason&) override { recorder_.close(); }

 private:
  BagRecorder& recorder_;
};

struct RunArgs {
  ScenarioOptions common;
  long long seed = -1;
  bool no_pictures = false;
  std::string video_path, record_path;
  bool seed_given = false;
};

void print_summary(const RunMetrics& m, bool has_truth, std::ostream& out) {
  auto row = [&](const char* name, const std::string& value, const char* unit) {
    out << "  " << std::left << std::setw(22) << name << std::right << std::setw(14) << value << " "
        << unit << "\n";
  };
  auto num = [](double v, int digits) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v;
    return s.str();
  };
  out << "cropnav run: " << (m.completed ? "COMPLETED" : "NOT COMPLETED") << " (" << m.stop_reason
      << ")\n";
  if (has_truth) {
    row("rows visited", std::to_string(m.rows_visited) + "/" + std::to_string(m.rows_total), "");
    row("visited", num(m.visited_pct, 1), "%");
    row("mean distance", num(m.mean_dist_cm, 2), "cm");
    row("std distance", num(m.std_dist_cm, 2), "cm");
    row("missed crops per row", num(m.missed_crops_per_row, 2), "");
    row("maneuvering space", num(m.maneuver_space_m, 2), "m");
    row("path length", num(m.path_length_m, 1), "m");
  }
  row("simulated time", num(m.sim_time_s, 1), "s");
  row("wall time", num(m.wall_time_s, 1), "s");
  row("real-time factor", num(m.real_time_factor, 2), "x");
}

/// metrics.json, trajectory.csv and events.log of a finished run.
void write_run_outputs(const std::string& out_dir, const std::string& scenario_path,
                       const Scenario& sc, const RunResult& result) {
  const fs::path dir(out_dir);
  write_output_file((dir / "metrics.json").string(),
                    [&](std::ostream& out) { out << metrics_to_json(result.metrics); });
  write_output_file((dir / "trajectory.csv").string(),
                    [&](std::ostream& out) { write_trajectory_csv(result.record, out); });
  write_output_file((dir / "events.log").string(), [&](std::ostream& out) {
    out << "# " << scenario_path << " seed " << sc.run.get_int("seed") << "\n";
    write_event_log(result.record, out);
    const auto& samples = result.record.samples;
    const double t_end = samples.empty() ? 0.0 : samples.back().t_s;
    out << std::fixed << std::setprecision(2) << "t=" << t_end << "s stop: " << result.stop.message
        << "\n";
  });
}

/// The scenario with --set and --seed applied.
Scenario load_run_scenario(RunArgs& args, const PluginHost& host) {
  if (args.common.scenario_path.empty()) args.common.scenario_path = find_default_scenario();
  std::vector<Override> overrides = args.common.overrides();
  if (args.seed_given) {
    if (args.seed < 0 || args.seed > 4294967295LL)
      throw ConfigError("--seed " + std::to_string(args.seed) + ": expected 0..4294967295");
    overrides.push_back(Override{"run.seed", std::to_string(args.seed)});
  }
  return load_scenario(args.common.scenario_path, overrides, host);
}

int exit_code_of(const RunResult& result, const StopToken& token) {
  if (result.stop.code == StopCode::kInterrupted) return exit_code_for_interrupt(token);
  return result.metrics.completed ? kExitOk : kExitRuntime;
}

int run_scenario(RunArgs& args) {
  const PluginHost host;
  const Scenario sc = load_run_scenario(args, host);
  std::string& out_dir = args.common.out_dir;
  if (out_dir.empty())
    out_dir = (fs::path("out") / fs::path(args.common.scenario_path).stem()).string();
  create_output_folder(out_dir);
  write_output_file((fs::path(out_dir) / "config.yaml").string(),
                    [&](std::ostream& out) { out << sc.effective_yaml; });

  std::unique_ptr<BagRecorder> recorder;
  std::unique_ptr<RecorderObserver> recording;
  if (!args.record_path.empty()) {
    if (!bag_support_available())
      throw ConfigError("--record " + args.record_path + ": this cropnav was built without ROS 1");
    recorder = std::make_unique<BagRecorder>(args.record_path, sc);
    recording = std::make_unique<RecorderObserver>(*recorder);
  }
  std::string video = args.video_path;
  if (!video.empty() && fs::path(video).is_relative() && !fs::path(video).has_parent_path())
    video = (fs::path(out_dir) / video).string();  // a bare name goes into DIR
  tools::RunImagery imagery(out_dir, !args.no_pictures, video,
                            sc.run.get_double("control_rate_hz"));
  tools::ProgressLine progress(std::cerr, "cropnav run",
                               !args.common.quiet && tools::ProgressLine::enabled_for_stderr());
  std::vector<RunObserver*> observers{&imagery, &progress};
  if (recording) observers.push_back(recording.get());

  StopToken token;
  RunResult result;
  {
    const StopOnSignals signals(token);
    RunControl control;
    control.stop = &token;
    result = run_field(sc, observers, control);
    write_run_outputs(out_dir, args.common.scenario_path, sc, result);
  }
  std::string picture_warnings = imagery.finish();
  if (!args.no_pictures) {
    std::string warning;
    if (!write_run_plots(out_dir, result.record, sc.backend_plugin->ground_truth(),
                         EvaluatorOptions{}.cover_radius_m, warning))
      picture_warnings += warning;
  }
  if (!picture_warnings.empty()) std::cerr << "cropnav run: warning: " << picture_warnings << "\n";
  if (!args.common.quiet) {
    print_summary(result.metrics, result.record.has_truth, std::cout);
    std::cout << "  results in " << out_dir << "\n";
  }
  return exit_code_of(result, token);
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
