// The run loop: one control tick after another until the field is done or something stops the
// run. Every front end (`cropnav run`, `drive`, `replay`, a sweep task) calls run_field(); it
// owns the command limits, the stop conditions and the stop token, and hands frames and ticks
// to observers (key frames, bag recorder, progress line). No OpenCV, Bullet or ROS here.
//
//   backend.grab ─▶ detector.detect ─▶ navigation.update ─▶ controller.compute
//      ─▶ CommandLimiter ─▶ backend.command ─▶ observers.on_tick ─▶ backend.step
//
// Frames are observations only when fresh: stamped no longer ago than run.frame_max_age_s and
// newer than the last frame used from that camera. A tick on which the navigation asked for a
// camera without a fresh frame is undone (the navigation's state is restored, the controller is
// not called): the robot keeps the last command for run.frame_hold_s, then brakes and waits, and
// after run.camera_lost_s stops with kCameraLost.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "cropnav/core/command_limiter.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/trajectory.hpp"

namespace cropnav {

/// Why a run ended.
enum class StopCode : int {
  kFieldDone = 0,       // every row followed and no further row after the last shift
  kNoFurtherRow = 1,    // done early: no row found after a shift, rows left unvisited
  kRowLost = 2,         // the tracked row vanished from both cameras mid-row
  kTimeLimit = 3,       // run.max_sim_time_s reached
  kLeftField = 4,       // the robot went further than run.field_margin_m outside the rows
  kBackendStopped = 5,  // the backend could not go on (end of a bag, ROS master lost, ...)
  kInterrupted = 6,     // SIGINT/SIGTERM or another stop request from the host
  kPluginError = 7,     // a plugin threw mid-run
  kCameraLost = 8,      // no fresh camera frame for run.camera_lost_s
  kStalled = 9,         // commanded to drive, the robot hardly moved for run.stall_time_s
};
/// "field_done", "no_further_row", "row_lost", "time_limit", "left_field", "backend_stopped",
/// "interrupted", "plugin_error", "camera_lost", "stalled": the `stop_code` of metrics.json.
const char* to_string(StopCode code);

struct StopReason {
  StopCode code = StopCode::kFieldDone;
  std::string message;  // human text, e.g. "field done", "backend stopped: end of the bag"
};

/// Asked for by the host (a signal handler, a GUI, a test); polled once per tick. Lock-free,
/// so request() may be called from a signal handler.
class StopToken {
 public:
  /// signal_number: the signal that asked (0: none, e.g. a programmatic stop).
  void request(int signal_number = 0) noexcept {
    signal_.store(signal_number, std::memory_order_relaxed);
    requested_.store(true, std::memory_order_release);
  }
  bool requested() const noexcept { return requested_.load(std::memory_order_acquire); }
  int signal_number() const noexcept { return signal_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
};

/// One tick as the loop saw it, handed to observers after the command went to the backend.
/// The tick on which the navigation reached done is handed over too (done = true): nothing
/// was commanded on it (command is zero) and the backend was not stepped.
struct TickView {
  double t_s = 0.0;              // backend clock
  double t_since_start_s = 0.0;  // t_s minus the clock at start
  const NavigationOutput* output = nullptr;
  const Navigation* navigation = nullptr;
  VelocityCommand command;  // after the limiter
  const TrajectorySample* sample = nullptr;
  Backend* backend = nullptr;  // for observers that grab more (the bag recorder)
  bool done = false;           // the navigation is done: no command went out this tick
};

/// Sees a run without being able to change it. Every method may throw; the loop turns an
/// exception into a plugin-error stop (observers are host code, but a full disk is real).
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// True while the observer wants frames and the vegetation mask (detections with mask).
  virtual bool wants_frames() const { return false; }
  /// After backend.start(), before the first tick.
  virtual void on_start(const Scenario& /*scenario*/, Backend& /*backend*/) {}
  /// Right after each successful grab and detect (only while wants_frames() is true for any
  /// observer; the view stays valid until the next grab or step).
  virtual void on_frame(CameraId /*camera*/, const ImageView& /*frame*/,
                        const Detections& /*detections*/) {}
  /// Once per tick, after backend.command(), before backend.step().
  virtual void on_tick(const TickView& /*tick*/) {}
  /// After the last tick (the robot has been commanded to stop).
  virtual void on_stop(const StopReason& /*reason*/) {}
};

struct RunControl {
  const StopToken* stop = nullptr;  // null: only the run's own stop conditions
  /// A hardware backend has no ground truth; the result then carries no metrics beyond times.
};

/// Counters of things that went wrong without stopping the run (MuJoCo-style warnings).
struct RunCounters {
  int ticks = 0;
  int commands_sanitized = 0;     // non-finite command components replaced by a safe value
  int ticks_without_control = 0;  // the controller reported no valid control
  int stale_frames = 0;           // grabbed frames that were too old or already used
  int missing_frames = 0;         // grabs that gave no frame
  int ticks_without_frame = 0;    // ticks without a fresh observation (last command or halt)
};

struct RunResult {
  StopReason stop;
  bool finished_field = false;  // the scheme found no further row after a shift
  RunRecord record;
  RunMetrics metrics;  // ground-truth metrics when the backend has them
  RunCounters counters;
  double wall_time_s = 0.0;
};

/// Runs the scenario's plugins until a stop condition, then commands zero velocity and stops
/// the backend. Never throws for plugin or observer failures (they become kPluginError with
/// the message "error: WHAT", and the result keeps what was recorded until then); throws
/// ConfigError only for a scenario without its four plugins.
RunResult run_field(const Scenario& scenario, const std::vector<RunObserver*>& observers,
                    const RunControl& control);

}  // namespace cropnav
