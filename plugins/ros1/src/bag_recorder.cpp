// See bag_recorder.hpp.
#include "cropnav/ros1/bag_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cropnav::ros1 {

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

BagRecorder::BagRecorder(std::unique_ptr<BagWriter> writer, const std::string& path,
                         const std::string& effective_yaml, const RobotDescription& robot)
    : path_(path), writer_(std::move(writer)), robot_(robot) {
  if (!writer_) throw BagError(path_ + ": no bag writer");
  writer_->write_string(topic::kScenario, effective_yaml, 0.0);
}

BagRecorder::~BagRecorder() {
  try {
    close();
  } catch (...) {
    // Closing failed after the run; on_stop() or close() report it when called.
  }
}

void BagRecorder::copy_frame(CameraId camera, const ImageView& view) {
  if (view.empty()) return;
  const int i = static_cast<int>(camera);
  Image& image = frames_[i];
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
  have_frame_[i] = true;
}

void BagRecorder::on_frame(CameraId camera, const ImageView& frame,
                           const Detections& /*detections*/) {
  if (writer_) copy_frame(camera, frame);
}

void BagRecorder::on_tick(const TickView& tick) {
  if (!writer_) throw BagError(path_ + ": the recording was already closed");
  const double t_s = tick.t_s;
  const bool done = tick.output != nullptr && tick.output->state == NavState::kDone;
  // The final tick commands nothing: only its events are news.
  if (!done) {
    for (CameraId camera : {CameraId::kFront, CameraId::kBack}) {
      const int i = static_cast<int>(camera);
      if (!have_frame_[i] && tick.backend != nullptr) {
        ImageView view;
        if (tick.backend->grab(camera, view)) copy_frame(camera, view);
      }
      if (have_frame_[i]) {
        writer_->write_image(image_topic(camera), optical_frame(camera), frames_[i].view(), t_s);
        writer_->write_camera_info(camera_info_topic(camera), optical_frame(camera),
                                   robot_.camera(camera).intrinsics, t_s);
      }
    }
    writer_->write_twist(topic::kRecordedCmdVel, tick.command, t_s);
    Pose3 pose;
    if (tick.backend != nullptr && tick.backend->true_pose(pose)) {
      // Body-frame velocity of the true motion since the last tick.
      double v_mps = 0.0, omega_radps = 0.0;
      const double dt_s = t_s - last_t_s_;
      if (have_pose_ && dt_s > 0.0) {
        const double dx_m = pose.x_m - last_pose_.x_m, dy_m = pose.y_m - last_pose_.y_m;
        v_mps = (dx_m * std::cos(pose.yaw_rad) + dy_m * std::sin(pose.yaw_rad)) / dt_s;
        omega_radps = std::remainder(pose.yaw_rad - last_pose_.yaw_rad, 2.0 * M_PI) / dt_s;
      }
      writer_->write_odometry(topic::kGroundTruthOdom, pose, v_mps, omega_radps, t_s);
      last_pose_ = pose;
      have_pose_ = true;
    }
    last_t_s_ = t_s;
    if (tick.output != nullptr) {
      writer_->write_string(topic::kState, format_state_line(t_s, tick.command, *tick.output), t_s);
    }
    ++ticks_;
  }
  have_frame_[0] = have_frame_[1] = false;
  if (tick.navigation != nullptr) {
    const std::vector<NavigationEvent>& events = tick.navigation->events();
    for (; events_written_ < events.size(); ++events_written_) {
      writer_->write_string(topic::kEvents, format_event(events[events_written_]), t_s);
    }
  }
}

void BagRecorder::on_stop(const StopReason& /*reason*/) { close(); }

void BagRecorder::close() {
  if (!writer_) return;
  std::unique_ptr<BagWriter> writer = std::move(writer_);
  writer->close();
}

}  // namespace cropnav::ros1
