// `cropnav run --record FILE.bag`: a run observer that writes the run as a ROS bag on the
// default topics of bag_io.hpp (so it plays straight into `cropnav drive`), for rviz/Foxglove
// and `cropnav replay`. ROS-free: it writes through a BagWriter.
//
// Per tick it copies the frames the loop grabbed (on_frame) and, in on_tick, grabs the cameras
// the navigation did not ask for, so both camera streams are complete (the bag is then usable
// whichever camera a replay makes primary), then writes both images with their camera_info,
// the command, the ground-truth pose when the backend has one, a state line and the
// navigation events not written yet.
#pragma once

#include <memory>
#include <string>

#include "cropnav/core/run_loop.hpp"
#include "cropnav/ros1/bag_io.hpp"

namespace cropnav::ros1 {

class BagRecorder final : public RunObserver {
 public:
  /// Writes through `writer` (named `path` in errors); writes the effective configuration
  /// first. Throws BagError.
  BagRecorder(std::unique_ptr<BagWriter> writer, const std::string& path,
              const std::string& effective_yaml, const RobotDescription& robot);
  /// Creates FILE with open_bag_writer() (needs cropnav_ros1_bag). Throws BagError.
  static std::unique_ptr<BagRecorder> open(const std::string& path, const Scenario& scenario) {
    return std::make_unique<BagRecorder>(open_bag_writer(path), path, scenario.effective_yaml,
                                         scenario.robot_plugin->describe());
  }
  ~BagRecorder() override;

  bool wants_frames() const override { return writer_ != nullptr; }
  void on_frame(CameraId camera, const ImageView& frame, const Detections& detections) override;
  /// Throws BagError (the loop then stops the run with a plugin error: a full disk is real).
  void on_tick(const TickView& tick) override;
  void on_stop(const StopReason& reason) override;

  /// Flushes and closes (also done by on_stop and the destructor). Throws BagError.
  void close();

  const std::string& path() const { return path_; }
  int ticks() const { return ticks_; }

 private:
  void copy_frame(CameraId camera, const ImageView& frame);

  std::string path_;
  std::unique_ptr<BagWriter> writer_;
  RobotDescription robot_;
  Image frames_[2];
  bool have_frame_[2] = {false, false};
  std::size_t events_written_ = 0;
  bool have_pose_ = false;
  Pose3 last_pose_;
  double last_t_s_ = 0.0;
  int ticks_ = 0;
};

/// One tick's state line on topic::kState, e.g.
/// "t=12.350 state=follow_row camera=front v=0.5000 omega=-0.0310 feature=1 x=0.0120
///  theta=-0.0200 e_x=0.0100 crops=7".
std::string format_state_line(double t_s, const VelocityCommand& command,
                              const NavigationOutput& navigation);

}  // namespace cropnav::ros1
