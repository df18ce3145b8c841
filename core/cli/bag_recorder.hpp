// `cropnav run --record FILE.bag`: writes a run as a ROS bag on the ros1 backend's default
// topics (so it plays straight into `cropnav drive`), for rviz/Foxglove and replay.
//
// The run loop calls, per tick:
//   on_frame(camera, view)   from its DetectionSource, right after each successful grab;
//   end_tick(...)            once the tick's command is known, before backend.step().
// end_tick grabs the cameras the navigation did not ask for this tick, so both camera
// streams are complete (the bag is then usable whichever camera a replay makes primary).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bag_io.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav::cli {

class BagRecorder {
 public:
  /// Commands go to this topic rather than /cmd_vel: playing a recording next to a robot must
  /// never drive it.
  static constexpr const char* kRecordedCommandTopic = "/cropnav/cmd_vel";

  /// Creates FILE and writes the scenario's effective configuration. Throws BagError.
  BagRecorder(const std::string& path, const Scenario& scenario);
  ~BagRecorder();

  /// Copies a frame the run loop grabbed this tick.
  void on_frame(CameraId camera, const ImageView& frame);

  /// Writes the tick at the run's time t_s: both camera images and their camera_info, the
  /// command, the ground-truth pose (when the backend has one), a state line and the
  /// navigation events not written yet. Throws BagError.
  void end_tick(double t_s, Backend& backend, const VelocityCommand& command,
                const NavigationOutput& navigation, const std::vector<NavigationEvent>& events);

  /// Flushes and closes (also done by the destructor). Throws BagError.
  void close();

  const std::string& path() const { return path_; }
  int ticks() const { return ticks_; }

 private:
  std::string path_;
  std::unique_ptr<BagWriter> writer_;
  BagTopics topics_;
  RobotDescription robot_;
  Image frames_[2];
  bool have_frame_[2] = {false, false};
  std::size_t events_written_ = 0;
  bool have_pose_ = false;
  Pose3 last_pose_;
  double last_t_s_ = 0.0;
  int ticks_ = 0;
};

/// One tick's state line on /cropnav/state, e.g.
/// "t=12.350 state=follow_row camera=front v=0.500 omega=-0.031 feature=1 x=0.012 theta=-0.020
///  e_x=0.010 crops=7".
std::string format_state_line(double t_s, const VelocityCommand& command,
                              const NavigationOutput& navigation);

}  // namespace cropnav::cli
