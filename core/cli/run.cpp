// `cropnav run [SCENARIO] [--out DIR] [--set KEY=VALUE]... [--seed N] [--quiet]`: the main job.
// Runs a whole field: backend frame -> detector -> navigation scheme -> controller -> clamped
// command -> backend, on the backend's clock. Writes metrics.json, trajectory.csv, the
// effective config.yaml and events.log into DIR; exit 0 when the field was completed.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "bag_recorder.hpp"
#include "command.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/trajectory.hpp"
#include "cropnav/tools/run_plots.hpp"
#include "nav_overlay.hpp"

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

/// Rows' bounding box, for the "robot left the field" check.
struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  bool valid() const { return x0 <= x1 && y0 <= y1; }
  double outside_by(double x, double y) const {
    const double dx = std::max({x0 - x, 0.0, x - x1}), dy = std::max({y0 - y, 0.0, y - y1});
    return std::hypot(dx, dy);
  }
};

double clamp_step(double target, double previous, double max_step) {
  return std::clamp(target, previous - max_step, previous + max_step);
}

struct RunOptions {
  bool quiet = false;
  RunImagery* imagery = nullptr;    // camera key frames and video; null: none
  BagRecorder* recorder = nullptr;  // --record: the run as a ROS bag; null: none
};

/// The control loop. Fills `record`; returns the stop reason, sets `finished`.
std::string control_loop(const Scenario& sc, const RunOptions& options, Navigation& nav,
                         RunRecord& record, bool& finished, double& wall_s) {
  Backend& backend = *sc.backend_plugin;
  const Robot& robot = *sc.robot_plugin;
  Detector& detector = *sc.detector_plugin;
  Controller& controller = *sc.controller_plugin;
  const RobotDescription desc = robot.describe();
  const auto seed = static_cast<std::uint64_t>(sc.run.get_int("seed"));
  const double dt_s = 1.0 / sc.run.get_double("control_rate_hz");
  const double max_time_s = sc.run.get_double("max_sim_time_s");
  const double margin_m = sc.run.get_double("field_margin_m");
  const double max_curvature = NavigationConfig::from_params(sc.navigation).max_curvature_per_m;

  const auto wall_start = std::chrono::steady_clock::now();
  backend.start(robot, sc.world, seed);
  const GroundTruth* truth = backend.ground_truth();
  Box field;
  if (truth)
    for (const GroundTruthRow& row : truth->rows)
      for (size_t i = 0; i < row.x_m.size() && i < row.y_m.size(); ++i) {
        field.x0 = std::min(field.x0, row.x_m[i]);
        field.x1 = std::max(field.x1, row.x_m[i]);
        field.y0 = std::min(field.y0, row.y_m[i]);
        field.y1 = std::max(field.y1, row.y_m[i]);
      }
  record.has_truth = truth != nullptr;

  const bool progress = !options.quiet && isatty(STDERR_FILENO);
  auto last_progress = wall_start;
  const double t0_s = backend.now_s();
  DetectOptions detect_options;
  RunImagery* imagery = options.imagery && options.imagery->active() ? options.imagery : nullptr;
  detect_options.want_mask = imagery != nullptr;  // the overlays show the vegetation mask
  const double window_width_m = NavigationConfig::from_params(sc.navigation).window_width_m;
  const DetectionSource source = [&](CameraId camera, Detections& out) {
    out.clear();
    ImageView frame;
    if (!backend.grab(camera, frame)) return false;
    if (options.recorder) options.recorder->on_frame(camera, frame);
    detector.detect(frame, detect_options, out);
    if (imagery) imagery->on_frame(camera, frame, out);
    return true;
  };

  VelocityCommand last{0.0, 0.0};
  std::string reason;
  finished = false;
  while (true) {
    const double t_s = backend.now_s();
    if (t_s - t0_s >= max_time_s) {
      reason = "time limit";
      break;
    }
    const NavigationOutput o = nav.update(t_s, source);
    if (imagery) {
      imagery->on_tick(t_s, o, nav, window_width_m);
      if (!imagery->active()) {
        imagery = nullptr;  // every key frame saved and no video: stop copying frames
        detect_options.want_mask = false;
      }
    }
    TrajectorySample sample;
    sample.t_s = t_s;
    Pose3 pose;
    if (backend.true_pose(pose)) {
      sample.x_m = pose.x_m;
      sample.y_m = pose.y_m;
      sample.yaw_rad = pose.yaw_rad;
    } else {
      sample.x_m = sample.y_m = sample.yaw_rad = std::numeric_limits<double>::quiet_NaN();
    }
    if (o.state == NavState::kDone) {
      finished = nav.finished_field();
      reason = nav.finished_field() ? "field done" : nav.done_reason();
      sample.state = o.state;
      sample.camera = o.camera;
      record.samples.push_back(sample);
      break;
    }
    if (o.reset_controller) controller.reset();
    VelocityCommand command{o.v_ref_mps, o.omega_radps};
    if (o.servo) {
      ControlInput in;
      in.feature = o.feature;
      in.camera = o.camera;
      in.camera_setup = nav.assumed_camera(o.camera);
      // The speed the robot will actually have this tick (it may still be braking).
      in.v_ref_mps = clamp_step(o.v_ref_mps, last.v_mps, desc.max_accel_mps2 * dt_s);
      in.max_yaw_rate_radps = desc.max_yaw_rate_radps;
      in.stamp_s = t_s;
      command = controller.compute(in);
    }
    // The robot's limits: speed and yaw rate, then acceleration from the last command.
    if (!std::isfinite(command.v_mps)) command.v_mps = 0.0;
    if (!std::isfinite(command.omega_radps)) command.omega_radps = 0.0;
    command.v_mps = std::clamp(command.v_mps, -desc.max_speed_mps, desc.max_speed_mps);
    command.omega_radps =
        std::clamp(command.omega_radps, -desc.max_yaw_rate_radps, desc.max_yaw_rate_radps);
    command.v_mps = clamp_step(command.v_mps, last.v_mps, desc.max_accel_mps2 * dt_s);
    if (max_curvature > 0.0) {
      // No spinning on the spot while the robot brakes and reverses.
      const double w_max = max_curvature * std::abs(command.v_mps);
      command.omega_radps = std::clamp(command.omega_radps, -w_max, w_max);
    }
    command.omega_radps =
        clamp_step(command.omega_radps, last.omega_radps, desc.max_yaw_accel_radps2 * dt_s);
    last = command;
    backend.command(command);
    if (options.recorder) options.recorder->end_tick(t_s, backend, command, o, nav.events());
    nav.on_command(command, dt_s);

    sample.v_mps = command.v_mps;
    sample.omega_radps = command.omega_radps;
    sample.state = o.state;
    sample.camera = o.camera;
    sample.has_feature = o.has_feature;
    sample.e_x = o.lateral_error;
    sample.e_theta_rad = o.feature.theta_rad;
    sample.crops_in_window = o.crops_in_window;
    record.samples.push_back(sample);

    if (field.valid() && std::isfinite(sample.x_m) &&
        field.outside_by(sample.x_m, sample.y_m) > margin_m) {
      reason = "robot left the field";
      break;
    }
    if (!backend.step(dt_s)) {
      reason = "backend stopped: " + backend.why();
      break;
    }
    if (progress) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_progress > std::chrono::milliseconds(500)) {
        last_progress = now;
        const double wall = std::chrono::duration<double>(now - wall_start).count();
        std::cerr << "\r[cropnav run] rows done " << nav.rows_followed();
        if (truth) std::cerr << "/" << truth->rows.size();
        std::cerr << std::fixed << std::setprecision(1) << "  sim " << (t_s - t0_s) << " s  RTF "
                  << std::setprecision(2) << (wall > 0 ? (t_s - t0_s) / wall : 0.0) << "x  "
                  << to_string(o.state) << "/" << to_string(o.camera) << "        " << std::flush;
      }
    }
  }
  backend.command(VelocityCommand{0.0, 0.0});
  backend.stop();
  if (progress) std::cerr << "\n";
  wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  record.events = nav.events();
  return reason;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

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

int run_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  long long seed = -1;
  bool quiet = false, no_pictures = false;
  std::string video_path, record_path;
  options.add_options()                                                                           //
      ("scenario", po::value(&scenario_path), "scenario YAML (default: the paper's test field)")  //
      ("out", po::value(&out_dir), "output folder (default: out/<scenario name>)")                //
      ("set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")    //
      ("seed", po::value(&seed), "seed of the world (same as --set run.seed=N)")                  //
      ("quiet", po::bool_switch(&quiet), "no progress line and no summary table")                 //
      ("record", po::value(&record_path), "also write the run as a ROS bag (FILE.bag)")           //
      ("video", po::value(&video_path)->implicit_value("camera.avi"),
       "also write the camera overlay stream as an MJPEG video (default DIR/camera.avi)")  //
      ("no-pictures", po::bool_switch(&no_pictures),
       "skip trajectory.png, signals.png and the camera_*.png key frames");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav run [SCENARIO] [--out DIR] [--set KEY=VALUE]... [--seed N] [--quiet] "
      "[--video [FILE]] [--no-pictures] [--record FILE.bag]";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;

  return run_guarded("run", [&]() -> int {
    if (scenario_path.empty()) scenario_path = find_default_scenario();
    std::vector<Override> overrides = parse_overrides(sets);
    if (vm.count("seed")) {
      if (seed < 0 || seed > 4294967295LL)
        throw ConfigError("--seed " + std::to_string(seed) + ": expected 0..4294967295");
      overrides.push_back(Override{"run.seed", std::to_string(seed)});
    }
    const PluginHost host;
    const Scenario sc = load_scenario(scenario_path, overrides, host);
    if (out_dir.empty()) out_dir = (fs::path("out") / fs::path(scenario_path).stem()).string();
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec)
      throw std::runtime_error("cannot create --out folder '" + out_dir + "': " + ec.message());
    write_file(fs::path(out_dir) / "config.yaml", sc.effective_yaml);

    std::unique_ptr<BagRecorder> recorder;
    if (!record_path.empty()) {
      if (!bag_support_available())
        throw ConfigError("--record " + record_path + ": this cropnav was built without ROS 1");
      recorder = std::make_unique<BagRecorder>(record_path, sc);
    }
    RunRecord record;
    const RobotDescription desc = sc.robot_plugin->describe();
    Navigation nav(NavigationConfig::from_params(sc.navigation), desc.front_camera,
                   desc.back_camera);
    bool finished = false;
    double wall_s = 0.0;
    std::string reason;
    if (!video_path.empty() && fs::path(video_path).is_relative() &&
        !fs::path(video_path).has_parent_path()) {
      video_path = (fs::path(out_dir) / video_path).string();  // a bare name goes into DIR
    }
    RunImagery imagery(out_dir, !no_pictures, video_path, sc.run.get_double("control_rate_hz"));
    try {
      reason = control_loop(sc, RunOptions{quiet, &imagery, recorder.get()}, nav, record, finished,
                            wall_s);
    } catch (const std::exception& e) {
      // A plugin failed mid-run: still write what we have, with the reason.
      reason = std::string("error: ") + e.what();
      record.events = nav.events();
      sc.backend_plugin->stop();
    }

    if (recorder) recorder->close();
    const GroundTruth* truth = sc.backend_plugin->ground_truth();
    RunMetrics m = truth ? evaluate_run(*truth, record) : RunMetrics{};
    if (!truth && !record.samples.empty())
      m.sim_time_s = record.samples.back().t_s - record.samples.front().t_s;
    m.wall_time_s = wall_s;
    m.real_time_factor = wall_s > 0.0 ? m.sim_time_s / wall_s : 0.0;
    m.completed = finished && (!truth || m.rows_visited == m.rows_total);
    if (finished && !m.completed) {
      reason = "field done but " + std::to_string(m.rows_total - m.rows_visited) + " of " +
               std::to_string(m.rows_total) + " rows not visited";
    }
    m.stop_reason = reason;

    write_file(fs::path(out_dir) / "metrics.json", metrics_to_json(m));
    {
      std::ofstream csv(fs::path(out_dir) / "trajectory.csv");
      write_trajectory_csv(record, csv);
      if (!csv) throw std::runtime_error("cannot write trajectory.csv in '" + out_dir + "'");
    }
    {
      std::ofstream log(fs::path(out_dir) / "events.log");
      log << "# " << scenario_path << " seed " << sc.run.get_int("seed") << "\n";
      write_event_log(record, log);
      const double t_end = record.samples.empty() ? 0.0 : record.samples.back().t_s;
      log << std::fixed << std::setprecision(2) << "t=" << t_end << "s stop: " << reason << "\n";
      if (!log) throw std::runtime_error("cannot write events.log in '" + out_dir + "'");
    }
    std::string picture_warnings = imagery.finish();
    if (!no_pictures) {
      std::string warning;
      if (!tools::write_run_plots(out_dir, record, truth, EvaluatorOptions{}.cover_radius_m,
                                  warning)) {
        picture_warnings += warning;
      }
    }
    if (!picture_warnings.empty())
      std::cerr << "cropnav run: warning: " << picture_warnings << "\n";
    if (!quiet) {
      print_summary(m, truth != nullptr, std::cout);
      std::cout << "  results in " << out_dir << "\n";
    }
    return m.completed ? kExitOk : kExitRuntime;
  });
}

}  // namespace

CROPNAV_COMMAND("run", "run a whole field: navigation, control, metrics (the main job)",
                run_command);

}  // namespace cropnav::cli
