// See bag_recorder.hpp.
#include "bag_recorder.hpp"

#include <cmath>
#include <cstdio>

#include "cropnav/core/trajectory.hpp"

namespace cropnav::cli {
namespace {
Image copy_of(const ImageView& view) {
  Image image;
  image.width = view.width;
  image.height = view.height;
  image.format = view.format;
  image.stamp_s = view.stamp_s;
  const int row_bytes = view.width * bytes_per_pixel(view.format);
  image.pixels.resize(static_cast<std::size_t>(row_bytes) * view.height);
  for (int row = 0; row < view.height; ++row) {
    std::copy_n(view.data + static_cast<std::size_t>(row) * view.stride_bytes, row_bytes,
                image.pixels.begin() + static_cast<std::ptrdiff_t>(row) * row_bytes);
  }
  return image;
}
const char* frame_id(CameraId camera) {
  return camera == CameraId::kFront ? "front_camera_optical" : "back_camera_optical";
}
}  // namespace

std::string format_state_line(double t_s, const VelocityCommand& command,
                              const NavigationOutput& o) {
  char line[320];
  std::snprintf(line, sizeof line,
                "t=%.3f state=%s camera=%s v=%.4f omega=%.4f feature=%d x=%.4f theta=%.4f "
                "e_x=%.4f crops=%d",
                t_s, to_string(o.state), to_string(o.camera), command.v_mps, command.omega_radps,
                o.has_feature ? 1 : 0, o.feature.x, o.feature.theta_rad, o.lateral_error,
                o.crops_in_window);
  return line;
}

BagRecorder::BagRecorder(const std::string& path, const Scenario& scenario)
    : path_(path), writer_(open_bag_writer(path)), robot_(scenario.robot_plugin->describe()) {
  writer_->write_string(topics_.scenario, scenario.effective_yaml, 0.0);
}

BagRecorder::~BagRecorder() {
  try {
    close();
  } catch (...) {
  }
}

void BagRecorder::on_frame(CameraId camera, const ImageView& frame) {
  if (!writer_ || frame.empty()) return;
  const int i = static_cast<int>(camera);
  frames_[i] = copy_of(frame);
  have_frame_[i] = true;
}

void BagRecorder::end_tick(double t_s, Backend& backend, const VelocityCommand& command,
                           const NavigationOutput& navigation,
                           const std::vector<NavigationEvent>& events) {
  if (!writer_) throw BagError(path_ + ": the recording was already closed");
  for (CameraId camera : {CameraId::kFront, CameraId::kBack}) {
    const int i = static_cast<int>(camera);
    if (!have_frame_[i]) {
      ImageView view;
      if (backend.grab(camera, view)) on_frame(camera, view);
    }
    if (have_frame_[i]) {
      writer_->write_image(topics_.image(camera), frame_id(camera), frames_[i].view(), t_s);
      writer_->write_camera_info(topics_.info(camera), frame_id(camera),
                                 robot_.camera(camera).intrinsics, t_s);
    }
    have_frame_[i] = false;
  }
  writer_->write_twist(kRecordedCommandTopic, command, t_s);
  Pose3 pose;
  if (backend.true_pose(pose)) {
    // Body-frame velocity of the true motion since the last tick.
    double v_mps = 0.0, omega_radps = 0.0;
    const double dt_s = t_s - last_t_s_;
    if (have_pose_ && dt_s > 0.0) {
      const double dx = pose.x_m - last_pose_.x_m, dy = pose.y_m - last_pose_.y_m;
      v_mps = (dx * std::cos(pose.yaw_rad) + dy * std::sin(pose.yaw_rad)) / dt_s;
      omega_radps = std::remainder(pose.yaw_rad - last_pose_.yaw_rad, 2.0 * M_PI) / dt_s;
    }
    writer_->write_odometry(topics_.odometry, pose, v_mps, omega_radps, t_s);
    last_pose_ = pose;
    have_pose_ = true;
  }
  last_t_s_ = t_s;
  writer_->write_string(topics_.state, format_state_line(t_s, command, navigation), t_s);
  for (; events_written_ < events.size(); ++events_written_) {
    writer_->write_string(topics_.events, format_event(events[events_written_]), t_s);
  }
  ++ticks_;
}

void BagRecorder::close() {
  if (!writer_) return;
  std::unique_ptr<BagWriter> writer = std::move(writer_);
  writer->close();
}

}  // namespace cropnav::cli
