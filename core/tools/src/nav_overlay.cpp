#include "cropnav/tools/nav_overlay.hpp"

#include <cmath>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/tools/files.hpp"

namespace cropnav::tools {
namespace {

cv::Mat frame_to_bgr(const ImageView& frame) {
  const int type = frame.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat view(frame.height, frame.width, type, const_cast<std::uint8_t*>(frame.data),
                     static_cast<size_t>(frame.stride_bytes));
  cv::Mat bgr;
  if (frame.format == PixelFormat::kGray8)
    cv::cvtColor(view, bgr, cv::COLOR_GRAY2BGR);
  else if (frame.format == PixelFormat::kRgb8)
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  else
    bgr = view.clone();
  return bgr;
}

// The image polyline of the ground line y_R = offset + slope * x_R (points behind the camera
// or outside a generous margin are dropped).
std::vector<cv::Point> ground_line_in_image(const CameraSetup& camera, double offset_m,
                                            double slope) {
  std::vector<cv::Point> points;
  const double sign = camera.mount.faces_backward ? -1.0 : 1.0;
  for (double d = 0.05; d <= 12.0; d += 0.05) {
    const double x_m = camera.mount.x_m + sign * d;
    double u = 0, v = 0;
    if (!project_robot_point(camera, {x_m, offset_m + slope * x_m, 0.0}, u, v)) continue;
    if (u < -2000 || u > 4000 || v < -2000 || v > 4000) continue;
    points.emplace_back(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  }
  return points;
}

cv::Mat draw_overlay(const OverlayInput& in) {
  cv::Mat image = frame_to_bgr(in.frame);
  if (image.empty()) return image;
  const Detections* det = in.detections;
  // Vegetation mask: tint it, outline it.
  if (det && det->mask_width == image.cols && det->mask_height == image.rows &&
      !det->mask.empty()) {
    const cv::Mat mask(det->mask_height, det->mask_width, CV_8UC1,
                       const_cast<std::uint8_t*>(det->mask.data()));
    cv::Mat tint(image.size(), CV_8UC3, cv::Scalar(255, 0, 255));
    cv::Mat blended;
    cv::addWeighted(image, 0.6, tint, 0.4, 0.0, blended);
    blended.copyTo(image, mask);
  }
  // Sliding window: its two edges on the ground.
  const double half = 0.5 * in.window_width_m;
  for (double side : {-1.0, 1.0}) {
    const auto edge =
        ground_line_in_image(in.camera, in.window.offset_m + side * half, in.window.slope);
    if (edge.size() >= 2)
      cv::polylines(image, edge, false, cv::Scalar(0, 215, 255), 2, cv::LINE_AA);
  }
  // Plant centres.
  if (det) {
    for (const auto& plant : det->plants) {
      cv::drawMarker(image, cv::Point2d(plant.u_px, plant.v_px), cv::Scalar(0, 0, 255),
                     cv::MARKER_CROSS, 10, 2);
    }
  }
  const NavigationOutput* out = in.output;
  // Fitted line from the feature: P on the border and the angle from the upward vertical.
  if (out && out->has_feature) {
    const auto& K = in.camera.intrinsics;
    const double u0 = K.cx_px + K.fx_px * out->feature.x;
    const double v0 = K.cy_px + K.fy_px * out->feature.y;
    const double length_px = 2.0 * (image.rows + image.cols);
    const cv::Point2d p0(u0, v0);
    const cv::Point2d p1(u0 + length_px * std::sin(out->feature.theta_rad),
                         v0 - length_px * std::cos(out->feature.theta_rad));
    cv::line(image, p0, p1, cv::Scalar(255, 128, 0), 2, cv::LINE_AA);
    cv::circle(image, p0, 6, cv::Scalar(255, 128, 0), cv::FILLED, cv::LINE_AA);
  }
  // Target: where the row line should meet the image, the bottom centre.
  const cv::Point target(static_cast<int>(std::lround(in.camera.intrinsics.cx_px)), image.rows - 1);
  cv::drawMarker(image, target, cv::Scalar(0, 255, 0), cv::MARKER_TRIANGLE_UP, 18, 2);
  // Caption.
  std::ostringstream caption;
  caption << std::fixed << std::setprecision(2) << "t=" << in.stamp_s << "s";
  if (out) {
    caption << "  " << to_string(out->state) << "  " << to_string(out->camera)
            << "  crops in window " << out->crops_in_window;
    if (out->has_feature)
      caption << "  X=" << out->feature.x << " theta=" << out->feature.theta_rad;
  }
  cv::rectangle(image, cv::Rect(0, 0, image.cols, 22), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(image, caption.str(), cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return image;
}

}  // namespace

Image draw_navigation_overlay(const OverlayInput& input) {
  const cv::Mat image = draw_overlay(input);
  Image out;
  if (image.empty()) return out;
  return Image::copy_of(ImageView{image.data, image.cols, image.rows, static_cast<int>(image.step),
                                  PixelFormat::kBgr8, input.stamp_s});
}

RunImagery::RunImagery(std::string out_dir, bool key_frames, std::string video_path, double fps)
    : out_dir_(std::move(out_dir)),
      key_frames_pending_(key_frames),
      video_path_(std::move(video_path)),
      fps_(fps) {}

void RunImagery::on_start(const Scenario& scenario, Backend& /*backend*/) {
  window_width_m_ = NavigationConfig::from_params(scenario.navigation).window_width_m;
}

void RunImagery::on_frame(CameraId camera, const ImageView& frame, const Detections& detections) {
  if (!active() || frame.empty()) return;
  Captured& c = last_[static_cast<int>(camera)];
  c.frame = Image::copy_of(frame);
  c.detections = detections;
  c.valid = true;
}

namespace {
cv::Mat draw(const RunImagery::Tick& tick) {
  OverlayInput input = tick.input;
  input.frame = tick.captured.frame.view();
  input.frame.stamp_s = input.stamp_s;
  input.detections = &tick.captured.detections;
  input.output = &tick.output;
  return draw_overlay(input);
}
}  // namespace

void RunImagery::save(const Tick& tick, const std::string& name) {
  if (!tick.valid) return;
  try {
    write_image_file(std::filesystem::path(out_dir_) / name, draw(tick));
  } catch (const OutputError& e) {
    errors_ += std::string(e.what()) + "\n";
  }
}

void RunImagery::on_tick(const TickView& tick) {
  if (!active() || tick.output == nullptr || tick.navigation == nullptr) return;
  const NavigationOutput& output = *tick.output;
  previous_ = std::move(current_);
  current_ = Tick{};
  const Captured& captured = last_[static_cast<int>(output.camera)];
  if (captured.valid) {
    current_.captured = captured;
    current_.output = output;
    current_.input.camera = tick.navigation->assumed_camera(output.camera);
    current_.input.window = tick.navigation->window();
    current_.input.window_width_m = window_width_m_;
    current_.input.stamp_s = tick.t_s;
    current_.valid = true;
  }
  if (key_frames_pending_) pick_key_frames(tick.t_s, output.state);
  if (!video_path_.empty() && current_.valid) append_video(current_);
}

void RunImagery::pick_key_frames(double stamp_s, NavState state) {
  if (state == NavState::kFollowRow && previous_state_ != NavState::kFollowRow) {
    follow_since_s_ = stamp_s;
  }
  if (!saved_follow_ && state == NavState::kFollowRow && stamp_s - follow_since_s_ >= 3.0) {
    save(current_, "camera_1_follow_row.png");
    saved_follow_ = true;
  }
  if (!saved_row_end_ && state == NavState::kExitRow && previous_state_ == NavState::kFollowRow) {
    save(previous_, "camera_2_row_end.png");  // the last frame of the row, primary camera
    save(current_, "camera_3_exit_row.png");  // cameras swapped
    saved_row_end_ = saved_exit_ = true;
  }
  if (!saved_shift_ && state == NavState::kEnterRow && previous_state_ == NavState::kExitRow) {
    save(current_, "camera_4_window_shift.png");
    saved_shift_ = true;
  }
  previous_state_ = state;
  key_frames_pending_ = !(saved_follow_ && saved_row_end_ && saved_exit_ && saved_shift_);
}

void RunImagery::append_video(const Tick& tick) {
  if (video_failed_) return;
  const cv::Mat overlay = draw(tick);
  try {
    // Written aside and renamed into place once closed (finish()).
    if (!video_)
      video_ = std::make_unique<MjpegAviWriter>(video_path_, overlay.cols, overlay.rows, fps_);
    // Front and back cameras may differ in size: every video frame has the first one's.
    const cv::Size size(video_->width_px(), video_->height_px());
    cv::Mat frame = overlay;
    if (overlay.size() != size) cv::resize(overlay, frame, size);
    video_->add_frame(frame);
  } catch (const OutputError& e) {
    // The writer has removed what it wrote; the rest of the run goes on without a video.
    errors_ += std::string(e.what()) + "\n";
    video_.reset();
    video_failed_ = true;
  }
}

void RunImagery::on_stop(const StopReason& /*reason*/) { finish(); }

std::string RunImagery::finish() {
  if (video_) {
    try {
      video_->close();
    } catch (const OutputError& e) {
      errors_ += std::string(e.what()) + "\n";
    }
    video_.reset();
  }
  return errors_;
}

}  // namespace cropnav::tools
