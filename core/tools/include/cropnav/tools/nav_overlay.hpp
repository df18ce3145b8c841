// What the navigation sees, drawn onto a camera frame (the paper's Fig. 1, top right): the
// vegetation mask, plant centres, the sliding window, the fitted row line and the target (the
// bottom centre of the image). Used for camera_*.png key frames and `cropnav run --video`.
#pragma once

#include <memory>
#include <string>

#include "cropnav/core/navigation.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/core/run_loop.hpp"
#include "cropnav/tools/mjpeg_avi.hpp"

namespace cropnav::tools {

struct OverlayInput {
  ImageView frame;
  const Detections* detections = nullptr;  // may carry the vegetation mask
  CameraSetup camera;                      // the camera model the navigation assumes
  GroundWindow window;                     // the tracked row on the ground, in R
  double window_width_m = 0.25;
  const NavigationOutput* output = nullptr;
  double stamp_s = 0.0;
};

/// A kBgr8 image of the frame with everything drawn on it (empty for an empty frame).
Image draw_navigation_overlay(const OverlayInput& input);

/// Camera pictures of a run, as a run observer: camera_*.png at the key moments (following a
/// row, the row end, exiting the row, right after the window shift; first occurrence of each)
/// and, optionally, the whole overlay stream as an MJPEG .avi (MjpegAviWriter), each written aside
/// and renamed into place only when whole. It wants frames only while something is to be drawn, so
/// a run without pictures pays nothing.
class RunImagery final : public RunObserver {
 public:
  /// video_path empty: no video. fps: the control rate.
  RunImagery(std::string out_dir, bool key_frames, std::string video_path, double fps);
  ~RunImagery() override { finish(); }
  RunImagery(const RunImagery&) = delete;
  RunImagery& operator=(const RunImagery&) = delete;
  bool active() const { return key_frames_pending_ || !video_path_.empty(); }

  bool wants_frames() const override { return active(); }
  /// Takes the navigation's window width from the scenario.
  void on_start(const Scenario& scenario, Backend& backend) override;
  /// The frame just grabbed for `camera` and its detections (copied).
  void on_frame(CameraId camera, const ImageView& frame, const Detections& detections) override;
  /// Picks and writes the key frames; appends the tick to the video.
  void on_tick(const TickView& tick) override;
  /// Closes the video.
  void on_stop(const StopReason& reason) override;
  /// Closes the video (index and header written, every write and the close checked) and renames
  /// it into place. Returns the outputs lost, one "cannot write 'FILE': why\n" each ("" when
  /// every picture and the video were written whole).
  std::string finish();

  // What one tick's picture is drawn from (public for the drawing helpers in the .cpp).
  struct Captured {
    Image frame;  // a deep copy, kRgb8/kBgr8/kGray8 as grabbed
    Detections detections;
    bool valid = false;
  };
  struct Tick {
    OverlayInput input;
    NavigationOutput output;
    Captured captured;
    bool valid = false;
  };

 private:
  void pick_key_frames(double stamp_s, NavState state);
  void save(const Tick& tick, const std::string& name);
  void append_video(const Tick& tick);

  std::string out_dir_;
  bool key_frames_pending_;
  std::string video_path_;
  double fps_;
  Captured last_[2];  // per camera
  Tick previous_, current_;
  NavState previous_state_ = NavState::kEnterRow;
  double follow_since_s_ = -1.0;
  bool saved_follow_ = false, saved_row_end_ = false, saved_exit_ = false, saved_shift_ = false;
  double window_width_m_ = 0.25;
  std::unique_ptr<MjpegAviWriter> video_;  // open from the first video frame to finish()
  bool video_failed_ = false;              // lost: named in errors_, not written again
  std::string errors_;
};

}  // namespace cropnav::tools
