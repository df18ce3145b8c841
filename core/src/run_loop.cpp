// See run_loop.hpp. The loop is a short sequence of named phases: start, then per tick
// stop request -> time limit -> navigation -> controller -> limiter -> command -> observers ->
// field check -> step, then stop and evaluate.
#include "cropnav/core/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>

namespace cropnav {

const char* to_string(StopCode code) {
  switch (code) {
    case StopCode::kFieldDone:
      return "field_done";
    case StopCode::kNoFurtherRow:
      return "no_further_row";
    case StopCode::kRowLost:
      return "row_lost";
    case StopCode::kTimeLimit:
      return "time_limit";
    case StopCode::kLeftField:
      return "left_field";
    case StopCode::kBackendStopped:
      return "backend_stopped";
    case StopCode::kInterrupted:
      return "interrupted";
    case StopCode::kPluginError:
      return "plugin_error";
    case StopCode::kCameraLost:
      return "camera_lost";
    case StopCode::kStalled:
      return "stalled";
  }
  return "unknown";
}

namespace {

/// Rows' bounding box, for the "robot left the field" check.
struct FieldBox {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  bool valid() const { return x0 <= x1 && y0 <= y1; }
  double outside_by(double x, double y) const {
    const double dx = std::max({x0 - x, 0.0, x - x1}), dy = std::max({y0 - y, 0.0, y - y1});
    return std::hypot(dx, dy);
  }
};

FieldBox field_box(const GroundTruth* truth) {
  FieldBox box;
  if (!truth) return box;
  for (const GroundTruthRow& row : truth->rows)
    for (size_t i = 0; i < row.x_m.size() && i < row.y_m.size(); ++i) {
      box.x0 = std::min(box.x0, row.x_m[i]);
      box.x1 = std::max(box.x1, row.x_m[i]);
      box.y0 = std::min(box.y0, row.y_m[i]);
      box.y1 = std::max(box.y1, row.y_m[i]);
    }
  return box;
}

void require_plugins(const Scenario& sc) {
  if (!sc.backend_plugin || !sc.robot_plugin || !sc.detector_plugin || !sc.controller_plugin) {
    throw ConfigError("run_field: scenario '" + sc.source_file +
                      "' lacks a plugin (backend, robot, detector and controller are needed)");
  }
}

class RunLoop {
 public:
  RunLoop(const Scenario& sc, const std::vector<RunObserver*>& observers, const RunControl& control,
          RunResult& result)
      : sc_(sc),
        observers_(observers),
        control_(control),
        result_(result),
        backend_(*sc.backend_plugin),
        detector_(*sc.detector_plugin),
        controller_(*sc.controller_plugin),
        robot_(sc.robot_plugin->describe()),
        nav_config_(NavigationConfig::from_params(sc.navigation)),
        nav_(nav_config_, robot_.front_camera, robot_.back_camera),
        limiter_(CommandLimits::of(robot_, nav_config_.max_curvature_per_m)),
        dt_s_(1.0 / sc.run.get_double("control_rate_hz")),
        max_time_s_(sc.run.get_double("max_sim_time_s")),
        margin_m_(sc.run.get_double("field_margin_m")),
        frame_max_age_s_(sc.run.get_double("frame_max_age_s")),
        frame_hold_s_(sc.run.get_double("frame_hold_s")),
        camera_lost_s_(sc.run.get_double("camera_lost_s")),
        stall_time_s_(sc.run.get_double("stall_time_s")),
        stall_progress_min_(sc.run.get_double("stall_progress_min")) {}

  void run() {
    const auto wall_start = std::chrono::steady_clock::now();
    try {
      start();
      while (tick()) {
      }
    } catch (const std::exception& e) {
      stop(StopCode::kPluginError, std::string("error: ") + e.what());
    } catch (...) {
      stop(StopCode::kPluginError, "error: unknown exception");
    }
    halt_backend();
    result_.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    result_.record.events = nav_.events();
    result_.finished_field = nav_.finished_field();
    result_.counters.commands_sanitized = limiter_.sanitized_count();
  }

  /// Tells the observers; true when one of them failed (the stop is then a plugin error).
  bool notify_stop() {
    bool failed = false;
    for (RunObserver* observer : observers_) {
      try {
        observer->on_stop(result_.stop);
      } catch (const std::exception& e) {
        if (!failed) stop(StopCode::kPluginError, std::string("error: ") + e.what());
        failed = true;
      }
    }
    return failed;
  }

 private:
  void start() {
    // A hardware backend may wait inside grab() or step(): it polls the host's stop request.
    backend_.set_stop_token(control_.stop);
    backend_.start(*sc_.robot_plugin, sc_.world,
                   static_cast<std::uint64_t>(sc_.run.get_int("seed")));
    started_ = true;
    const GroundTruth* truth = backend_.ground_truth();
    result_.record.has_truth = truth != nullptr;
    field_ = field_box(truth);
    t0_s_ = backend_.now_s();
    last_observation_s_ = t0_s_;
    source_ = [this](CameraId camera, Detections& out) { return detect(camera, out); };
    for (RunObserver* observer : observers_) observer->on_start(sc_, backend_);
  }

  bool detect(CameraId camera, Detections& out) {
    out.clear();
    ImageView frame;
    if (!backend_.grab(camera, frame)) {
      ++result_.counters.missing_frames;
      frame_missed_ = true;
      missed_camera_ = camera;
      return false;
    }
    // Only a fresh frame is an observation: not too old, and not one this camera gave before
    // (a dropped frame or a stuck driver hands out the last one again).
    FrameStamp& last = frame_stamps_[camera == CameraId::kFront ? 0 : 1];
    const double age_s = backend_.now_s() - frame.stamp_s;
    if (!std::isfinite(frame.stamp_s) || age_s > frame_max_age_s_ ||
        (last.valid && frame.stamp_s <= last.stamp_s)) {
      ++result_.counters.stale_frames;
      frame_missed_ = true;
      missed_camera_ = camera;
      return false;
    }
    // A stamp ahead of the backend's clock (a driver whose clock runs ahead, or an image that
    // arrived before the run's clock started) counts as taken now: it must not make the frames
    // after it look old.
    last = FrameStamp{true, std::min(frame.stamp_s, backend_.now_s())};
    DetectOptions options;
    // The observers that want frames draw the vegetation mask (key frames, video).
    options.want_mask = std::any_of(observers_.begin(), observers_.end(),
                                    [](const RunObserver* o) { return o->wants_frames(); });
    detector_.detect(frame, options, out);
    // The navigation moves what the frame saw by the commands sent since it was taken.
    out.stamp_s = last.stamp_s;
    if (options.want_mask)
      for (RunObserver* observer : observers_)
        if (observer->wants_frames()) observer->on_frame(camera, frame, out);
    return true;
  }

  /// One control tick; false when the run stops (result_.stop says why).
  bool tick() {
    if (control_.stop && control_.stop->requested())
      return stop(StopCode::kInterrupted, "interrupted");
    const double t_s = backend_.now_s();
    if (t_s - t0_s_ >= max_time_s_) return stop(StopCode::kTimeLimit, "time limit");
    // The time the last command was applied, now known (one period in simulation): a backend
    // that ticks on its camera's images (ros1) has ticks that far apart, longer after a
    // dropped image.
    const double dt_s = tick_interval_s(t_s);
    if (pending_.valid) nav_.on_command(pending_.command, dt_s, pending_.t_s);
    pending_.valid = false;
    // A tick on which a camera the navigation asked for had no fresh frame is undone: the
    // navigation would take the missing frame for an empty one (a row end, a lost row).
    // The frames it did get stay used: a frame is an observation once at most.
    const Navigation nav_before = nav_;
    frame_missed_ = false;
    NavigationOutput o = nav_.update(t_s, source_);
    const bool observed = !frame_missed_;
    if (observed) {
      last_observation_s_ = t_s;
      last_output_ = o;
    } else {
      nav_ = nav_before;
      ++result_.counters.ticks_without_frame;
      o = blind_output();
      if (t_s - last_observation_s_ >= camera_lost_s_) {
        std::ostringstream what;
        what << "camera lost: no fresh " << to_string(missed_camera_) << " camera frame for "
             << t_s - last_observation_s_ << " s";
        return stop(StopCode::kCameraLost, what.str());
      }
    }
    TrajectorySample sample = pose_sample(t_s);
    sample.state = o.state;
    sample.camera = o.camera;
    if (o.state == NavState::kDone) {
      result_.record.samples.push_back(sample);
      notify_tick(t_s, o, VelocityCommand{}, true);
      return stop_from_navigation();
    }
    VelocityCommand wanted;
    if (observed) {
      wanted = wanted_command(t_s, o, dt_s);
      last_wanted_ = wanted;
    } else if (t_s - last_observation_s_ <= frame_hold_s_) {
      // A frame or two missing: keep going as commanded (the window moves by dead reckoning).
      wanted = last_wanted_;
    }  // else: brake to a halt and wait for the camera
    const VelocityCommand command = limiter_.limit(wanted, dt_s);
    backend_.command(command);
    sample.v_mps = command.v_mps;
    sample.omega_radps = command.omega_radps;
    sample.has_feature = observed && o.has_feature;
    sample.e_x = o.lateral_error;
    sample.e_theta_rad = o.feature.theta_rad;
    sample.crops_in_window = o.crops_in_window;
    result_.record.samples.push_back(sample);
    notify_tick(t_s, o, command, false);
    // After the observers (they draw the window the navigation used this tick), at the next
    // tick, when the time the command is applied is known.
    pending_ = PendingCommand{true, command, t_s};
    last_tick_s_ = t_s;

    if (field_.valid() && std::isfinite(sample.x_m) &&
        field_.outside_by(sample.x_m, sample.y_m) > margin_m_) {
      return stop(StopCode::kLeftField, "robot left the field");
    }
    if (stalled(sample, command)) {
      std::ostringstream what;
      what << "stalled: " << stall_true_m_ << " m travelled of " << stall_commanded_m_
           << " m commanded in " << stall_time_s_ << " s";
      return stop(StopCode::kStalled, what.str());
    }
    if (!backend_.step(dt_s_))
      return stop(StopCode::kBackendStopped, "backend stopped: " + backend_.why());
    return true;
  }

  /// What the loop shows for a tick without a fresh frame: the last decision, no feature.
  NavigationOutput blind_output() const {
    NavigationOutput o = last_output_;
    o.state = nav_.state();
    o.camera = nav_.camera();
    o.has_feature = o.servo = false;
    o.reset_controller = false;
    return o;
  }

  /// Simulation only (true poses): commanded to drive, the robot hardly moved over the last
  /// stall_time_s (a stuck wheel, mud). Path lengths, not displacement: a reversal at a row
  /// end moves the robot back to where it was.
  bool stalled(const TrajectorySample& sample, const VelocityCommand& command) {
    if (stall_progress_min_ <= 0.0 || !std::isfinite(sample.x_m)) return false;
    // Cumulative distances: true travel up to this sample, commanded up to the last tick.
    StallPoint p{sample.t_s, sample.x_m, sample.y_m, 0.0, 0.0, std::fabs(command.v_mps)};
    if (!stall_window_.empty()) {
      const StallPoint& b = stall_window_.back();
      p.true_m = b.true_m + std::hypot(p.x_m - b.x_m, p.y_m - b.y_m);
      p.commanded_m = b.commanded_m + b.speed_mps * dt_s_;
    }
    stall_window_.push_back(p);
    while (stall_window_.size() > 1 && stall_window_[1].t_s <= p.t_s - stall_time_s_)
      stall_window_.pop_front();
    const StallPoint& a = stall_window_.front();
    if (p.t_s - a.t_s < stall_time_s_ - 1e-9) return false;
    stall_commanded_m_ = p.commanded_m - a.commanded_m;
    stall_true_m_ = p.true_m - a.true_m;
    // Below a few centimetres commanded (braking, waiting) there is nothing to judge.
    return stall_commanded_m_ > 0.1 && stall_true_m_ < stall_progress_min_ * stall_commanded_m_;
  }

  TrajectorySample pose_sample(double t_s) const {
    TrajectorySample sample;
    sample.t_s = t_s;
    Pose3 pose;
    if (backend_.true_pose(pose)) {
      sample.x_m = pose.x_m;
      sample.y_m = pose.y_m;
      sample.yaw_rad = pose.yaw_rad;
    } else {
      sample.x_m = sample.y_m = sample.yaw_rad = std::numeric_limits<double>::quiet_NaN();
    }
    return sample;
  }

  /// Time since the last tick: the nominal period when within 1 ppm of it (a simulation's
  /// clock, whose sums of steps differ from it by rounding only), else as measured.
  double tick_interval_s(double t_s) const {
    if (!std::isfinite(last_tick_s_)) return dt_s_;
    const double measured_s = t_s - last_tick_s_;
    if (!(measured_s > 0.0) || std::abs(measured_s - dt_s_) <= 1e-6 * dt_s_) return dt_s_;
    return measured_s;
  }

  /// What the navigation and the controller want, before the limiter.
  VelocityCommand wanted_command(double t_s, const NavigationOutput& o, double dt_s) {
    if (o.reset_controller) controller_.reset();
    if (!o.servo) return VelocityCommand{o.v_ref_mps, o.omega_radps};
    ControlInput in;
    in.feature = o.feature;
    in.camera = o.camera;
    in.camera_setup = nav_.assumed_camera(o.camera);
    // The speed the robot will actually have this tick (it may still be braking).
    in.v_ref_mps = limiter_.reachable_speed(o.v_ref_mps, dt_s);
    in.max_yaw_rate_radps = robot_.max_yaw_rate_radps;
    in.stamp_s = t_s;
    const ControlOutput out = controller_.compute(in);
    if (out.valid) return out.command;
    // No valid control: keep the speed, stop turning (the limiter ramps ω down).
    ++result_.counters.ticks_without_control;
    return VelocityCommand{in.v_ref_mps, 0.0};
  }

  void notify_tick(double t_s, const NavigationOutput& o, const VelocityCommand& command,
                   bool done) {
    ++result_.counters.ticks;
    TickView view;
    view.t_s = t_s;
    view.t_since_start_s = t_s - t0_s_;
    view.output = &o;
    view.navigation = &nav_;
    view.command = command;
    view.sample = &result_.record.samples.back();
    view.backend = &backend_;
    view.done = done;
    for (RunObserver* observer : observers_) observer->on_tick(view);
  }

  bool stop_from_navigation() {
    switch (nav_.done_cause()) {
      case Navigation::DoneCause::kFieldDone:
        return stop(StopCode::kFieldDone, "field done");
      case Navigation::DoneCause::kRowLost:
        return stop(StopCode::kRowLost, nav_.done_reason());
      case Navigation::DoneCause::kNoRowFound:
      case Navigation::DoneCause::kNotDone:
        break;
    }
    return stop(StopCode::kNoFurtherRow, nav_.done_reason());
  }

  bool stop(StopCode code, std::string message) {
    result_.stop = StopReason{code, std::move(message)};
    return false;
  }

  /// Zero velocity (once started) and backend.stop(), whatever happened before (stop() after a
  /// failed start() releases what it got); a backend that throws here
  /// turns the stop into a plugin error unless one is already recorded.
  void halt_backend() {
    try {
      if (started_) backend_.command(VelocityCommand{0.0, 0.0});
    } catch (const std::exception& e) {
      if (result_.stop.code != StopCode::kPluginError)
        stop(StopCode::kPluginError, std::string("error: ") + e.what());
    }
    try {
      backend_.stop();
    } catch (const std::exception& e) {
      if (result_.stop.code != StopCode::kPluginError)
        stop(StopCode::kPluginError, std::string("error: ") + e.what());
    }
  }

  const Scenario& sc_;
  const std::vector<RunObserver*>& observers_;
  const RunControl& control_;
  RunResult& result_;
  Backend& backend_;
  Detector& detector_;
  Controller& controller_;
  const RobotDescription robot_;
  const NavigationConfig nav_config_;
  Navigation nav_;
  CommandLimiter limiter_;
  const double dt_s_, max_time_s_, margin_m_;
  const double frame_max_age_s_, frame_hold_s_, camera_lost_s_, stall_time_s_, stall_progress_min_;
  struct FrameStamp {
    bool valid = false;
    double stamp_s = 0.0;
  };
  FrameStamp frame_stamps_[2];  // the last frame used, per camera
  bool frame_missed_ = false;   // this tick asked for a camera without a fresh frame
  CameraId missed_camera_ = CameraId::kFront;
  double last_observation_s_ = 0.0;
  // The last tick's command, given to the navigation's dead reckoning at the next tick.
  struct PendingCommand {
    bool valid = false;
    VelocityCommand command;
    double t_s = 0.0;
  } pending_;
  double last_tick_s_ = std::numeric_limits<double>::quiet_NaN();
  NavigationOutput last_output_;
  VelocityCommand last_wanted_;
  struct StallPoint {
    double t_s, x_m, y_m, true_m, commanded_m, speed_mps;
  };
  std::deque<StallPoint> stall_window_;
  double stall_true_m_ = 0.0, stall_commanded_m_ = 0.0;
  FieldBox field_;
  bool started_ = false;
  double t0_s_ = 0.0;
  DetectionSource source_;
};

/// Ground-truth metrics, completion and the stop reason as metrics.json carries them.
void evaluate(const Backend& backend, RunResult& result) {
  const GroundTruth* truth = backend.ground_truth();
  const RunRecord& record = result.record;
  RunMetrics m = truth ? evaluate_run(*truth, record) : RunMetrics{};
  if (!truth && !record.samples.empty())
    m.sim_time_s = record.samples.back().t_s - record.samples.front().t_s;
  if (!truth) evaluate_commands(record, m);
  m.wall_time_s = result.wall_time_s;
  m.real_time_factor = result.wall_time_s > 0.0 ? m.sim_time_s / result.wall_time_s : 0.0;
  const bool finished = result.finished_field && result.stop.code == StopCode::kFieldDone;
  m.completed = finished && (!truth || m.rows_visited == m.rows_total);
  if (finished && !m.completed) {
    result.stop = StopReason{StopCode::kNoFurtherRow,
                             "field done but " + std::to_string(m.rows_total - m.rows_visited) +
                                 " of " + std::to_string(m.rows_total) + " rows not visited"};
  }
  m.stop_reason = result.stop.message;
  m.stop_code = to_string(result.stop.code);
  m.commands_sanitized = result.counters.commands_sanitized;
  m.ticks_without_control = result.counters.ticks_without_control;
  m.stale_frames = result.counters.stale_frames;
  m.missing_frames = result.counters.missing_frames;
  m.ticks_without_frame = result.counters.ticks_without_frame;
  result.metrics = m;
}

}  // namespace

RunResult run_field(const Scenario& scenario, const std::vector<RunObserver*>& observers,
                    const RunControl& control) {
  require_plugins(scenario);
  RunResult result;
  std::unique_ptr<RunLoop> loop;
  try {
    loop = std::make_unique<RunLoop>(scenario, observers, control, result);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    // The robot's describe() failed: nothing was started.
    result.stop = StopReason{StopCode::kPluginError, std::string("error: ") + e.what()};
    evaluate(*scenario.backend_plugin, result);
    return result;
  }
  loop->run();
  evaluate(*scenario.backend_plugin, result);
  if (loop->notify_stop()) {
    // An observer failed while closing (a full disk): the metrics carry that stop.
    result.metrics.stop_reason = result.stop.message;
    result.metrics.stop_code = to_string(result.stop.code);
    result.metrics.completed = false;
  }
  return result;
}

}  // namespace cropnav
