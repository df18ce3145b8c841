// What the navigation sees, drawn onto a camera frame (the paper's Fig. 1, top right): the
// vegetation mask, plant centres, the sliding window, the fitted row line and the target (the
// bottom centre of the image). Used for camera_*.png key frames and `cropnav run --video`.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "cropnav/core/navigation.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav::cli {

struct OverlayInput {
  ImageView frame;
  const Detections* detections = nullptr;  // may carry the vegetation mask
  CameraSetup camera;                      // the camera model the navigation assumes
  GroundWindow window;                     // the tracked row on the ground, in R
  double window_width_m = 0.25;
  const NavigationOutput* output = nullptr;
  double stamp_s = 0.0;
};

/// A BGR image of the frame with everything drawn on it.
cv::Mat draw_navigation_overlay(const OverlayInput& input);

}  // namespace cropnav::cli

namespace cropnav::cli {

/// Camera pictures of a run: camera_*.png at the key moments (following a row, the row end,
/// exiting the row, right after the window shift; first occurrence of each) and, optionally,
/// the whole overlay stream as an MJPEG .avi. Frames are copied only while something is to be
/// drawn, so a run without pictures pays nothing.
class RunImagery {
 public:
  /// video_path empty: no video. fps: the control rate.
  RunImagery(std::string out_dir, bool key_frames, std::string video_path, double fps);
  ~RunImagery() { finish(); }
  RunImagery(const RunImagery&) = delete;
  RunImagery& operator=(const RunImagery&) = delete;
  bool active() const { return key_frames_pending_ || !video_path_.empty(); }

  /// From the detection source: the frame just grabbed for `camera` and its detections.
  void on_frame(CameraId camera, const ImageView& frame, const Detections& detections);
  /// After the navigation decided this tick.
  void on_tick(double stamp_s, const NavigationOutput& output, const Navigation& navigation,
               double window_width_m);
  /// Closes the video. Returns warnings ("" when all went well).
  std::string finish();

 private:
  struct Captured {
    cv::Mat frame;  // a deep copy, kRgb8/kBgr8/kGray8 as grabbed
    PixelFormat format = PixelFormat::kRgb8;
    Detections detections;
    bool valid = false;
  };
  struct Tick {
    OverlayInput input;
    NavigationOutput output;
    Captured captured;
    bool valid = false;
  };
  cv::Mat draw(Tick& tick);
  void save(Tick& tick, const std::string& name);

  std::string out_dir_;
  bool key_frames_pending_;
  std::string video_path_;
  double fps_;
  Captured last_[2];  // per camera
  Tick previous_, current_;
  NavState previous_state_ = NavState::kEnterRow;
  double follow_since_s_ = -1.0;
  bool saved_follow_ = false, saved_row_end_ = false, saved_exit_ = false, saved_shift_ = false;
  void* video_ = nullptr;  // cv::VideoWriter, kept out of this header
  cv::Size video_size_;
  std::string warnings_;
};

}  // namespace cropnav::cli
