// Plain data types that cross the plugin boundary. No OpenCV, Bullet, yaml-cpp or
// fixed-size vectorisable Eigen members here: plugins wrap these in their own types.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace cropnav {

enum class PixelFormat : std::uint32_t { kRgb8 = 0, kBgr8 = 1, kGray8 = 2 };

/// Bytes per pixel of a format.
constexpr int bytes_per_pixel(PixelFormat format) { return format == PixelFormat::kGray8 ? 1 : 3; }
const char* to_string(PixelFormat format);

/// A non-owning view of an image; row 0 is the top of the image.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;
  PixelFormat format = PixelFormat::kRgb8;
  double stamp_s = 0.0;  // capture time on the backend's clock
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

/// An owning image buffer (used by backends and tools, never required by plugins).
struct Image {
  std::vector<std::uint8_t> pixels;
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kRgb8;
  double stamp_s = 0.0;
  ImageView view() const {
    return ImageView{pixels.data(), width,  height, width * bytes_per_pixel(format),
                     format,        stamp_s};
  }
  /// A packed deep copy of a view (rows copied one by one: the view may have padding).
  static Image copy_of(const ImageView& view) {
    Image image;
    image.width = view.width;
    image.height = view.height;
    image.format = view.format;
    image.stamp_s = view.stamp_s;
    if (view.empty()) return image;
    const std::size_t row_bytes =
        static_cast<std::size_t>(view.width) * bytes_per_pixel(view.format);
    image.pixels.resize(row_bytes * static_cast<std::size_t>(view.height));
    for (int row = 0; row < view.height; ++row) {
      std::copy_n(view.data + static_cast<std::size_t>(row) * view.stride_bytes, row_bytes,
                  image.pixels.begin() + static_cast<std::ptrdiff_t>(row * row_bytes));
    }
    return image;
  }
};

/// Pinhole intrinsics in pixels plus Brown-Conrady lens distortion (OpenCV's and ROS
/// camera_info's plumb_bob D = k1, k2, p1, p2; all 0: an ideal pinhole).
struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 457.0;
  double fy_px = 457.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  double k1 = 0.0;  // radial: r_d = r (1 + k1 r^2 + k2 r^4), r in normalised coordinates
  double k2 = 0.0;
  double p1 = 0.0;  // tangential (decentring)
  double p2 = 0.0;
  bool distorted() const { return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0; }
  /// The same camera without distortion (the rectified image with the same K).
  CameraIntrinsics rectified() const {
    CameraIntrinsics k = *this;
    k.k1 = k.k2 = k.p1 = k.p2 = 0.0;
    return k;
  }
  /// Square pixels, principal point at the image centre, from a horizontal field of view.
  static CameraIntrinsics from_hfov(int width_px, int height_px, double hfov_rad);
};

enum class CameraId : int { kFront = 0, kBack = 1 };
const char* to_string(CameraId camera);
inline CameraId other(CameraId camera) {
  return camera == CameraId::kFront ? CameraId::kBack : CameraId::kFront;
}

/// Where a camera sits on the robot. Position in the robot frame R (x forward, y left, z up,
/// origin at the centre of rotation on the ground). The camera looks along +x_R (front) or
/// -x_R (back, yaw 180°), pitched down by tilt_rad from the horizontal (pi/2 = straight down).
struct CameraMount {
  double x_m = 0.4;
  double y_m = 0.0;
  double z_m = 0.7;
  double tilt_rad = 75.0 * M_PI / 180.0;
  bool faces_backward = false;
};

struct CameraSetup {
  CameraMount mount;
  CameraIntrinsics intrinsics;
};

/// One plant (or blob of vegetation) found in an image, pixel coordinates, origin top-left.
struct PlantDetection {
  double u_px = 0.0;
  double v_px = 0.0;
  double area_px = 0.0;
};

/// A crop row seen in an image from its bottom-most to its top-most point: a cubic in v
/// through both ends. With s = 0 at the bottom end and 1 at the top end, it passes bend_px to
/// the right (+u) of the chord at s = 1/2, and s_bend_px to the right of that parabola at
/// s = 1/4 (as far to the left at s = 3/4: an S). Both 0: the straight segment.
struct RowLine {
  double u0_px = 0.0, v0_px = 0.0;  // bottom end
  double u1_px = 0.0, v1_px = 0.0;  // top end
  int support = 0;                  // plants that voted for it
  double bend_px = 0.0;             // curve minus chord at s = 1/2
  double s_bend_px = 0.0;           // curve minus parabola at s = 1/4 (minus it at s = 3/4)
  /// u of the row (the curve extended beyond its ends) at image row v; u0_px for a horizontal
  /// segment.
  double u_at(double v_px) const {
    const double dv = v1_px - v0_px;
    if (std::abs(dv) < 1e-9) return u0_px;
    const double s = (v_px - v0_px) / dv;
    const double arch = s * (1.0 - s);  // 1/4 at s = 1/2; times (1 - 2s): 3/32 at s = 1/4
    return u0_px + (u1_px - u0_px) * s + 4.0 * bend_px * arch +
           (32.0 / 3.0) * s_bend_px * arch * (1.0 - 2.0 * s);
  }
  bool straight() const { return bend_px == 0.0 && s_bend_px == 0.0; }
};

/// What a detector returns for one frame.
struct Detections {
  std::vector<PlantDetection> plants;
  std::vector<RowLine> rows;  // empty for detectors that only find plants
  int tracked_row = -1;       // index into rows, or -1
  // Optional vegetation mask (same size as the frame, 0 or 255), filled when asked for.
  std::vector<std::uint8_t> mask;
  int mask_width = 0;
  int mask_height = 0;
  // Capture time of the frame (backend clock), set by the run loop; NaN: taken now. The
  // navigation moves what an older frame saw by the commands sent since (image latency).
  double stamp_s = std::numeric_limits<double>::quiet_NaN();
  void clear() {
    stamp_s = std::numeric_limits<double>::quiet_NaN();
    plants.clear();
    rows.clear();
    tracked_row = -1;
    mask.clear();
    mask_width = mask_height = 0;
  }
};

/// The image feature the controller servos on, in normalised image coordinates
/// (x = (u - cx)/fx, y = (v - cy)/fy). P = (x, y) is where the row line meets the image border
/// (the first point of the visible path); theta_rad is the angle of the line, measured from the
/// image's upward vertical axis (-y), positive when the line leans to the right (+x) going up.
struct RowFeature {
  enum class Border : int { kBottom = 0, kLeft = 1, kRight = 2 };
  double x = 0.0;
  double y = 0.0;
  double theta_rad = 0.0;
  Border border = Border::kBottom;
};

/// Normalised y of the bottom pixel row's centre: where the row feature wants P.
inline double bottom_row_y(const CameraIntrinsics& intrinsics) {
  return (intrinsics.height_px - 1.0 - intrinsics.cy_px) / intrinsics.fy_px;
}

/// Wraps a line angle to [-π/2, π/2): a line and its reverse are the same line.
inline double wrap_line_angle(double theta_rad) {
  double a = std::fmod(theta_rad + M_PI / 2.0, M_PI);
  if (a < 0.0) a += M_PI;
  return a - M_PI / 2.0;
}

/// X of the feature's line where it crosses the bottom image row (extrapolated when P is on a
/// side border): continuous as P moves between borders. Moving up the image (y decreasing) the
/// line moves right by tan Θ per unit.
inline double bottom_crossing_x(const RowFeature& feature, const CameraIntrinsics& intrinsics) {
  return feature.x + (feature.y - bottom_row_y(intrinsics)) * std::tan(feature.theta_rad);
}

/// Body velocity command in the robot frame: forward speed and yaw rate (counter-clockwise +).
struct VelocityCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

/// Wheel angular speeds, rad/s, positive driving the robot forward.
struct WheelCommand {
  double left_radps = 0.0;
  double right_radps = 0.0;
};

/// Planar pose in the world frame W (x east, y north, z up).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// Full 3-D pose (position and roll/pitch/yaw), for ground truth and logs.
struct Pose3 {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
};

enum class DriveType : int { kSkidSteer = 0, kDifferential = 1 };

/// Everything a backend needs to know about a robot: the same description drives the simulator
/// and the hardware backend.
struct RobotDescription {
  std::string name;
  DriveType drive = DriveType::kSkidSteer;
  // Body
  double mass_kg = 50.0;
  double chassis_length_m = 0.99;
  double chassis_width_m = 0.57;
  double chassis_height_m = 0.25;
  double chassis_clearance_m = 0.13;  // ground to chassis bottom
  // Wheels
  double wheel_radius_m = 0.165;
  double wheel_width_m = 0.114;
  double wheel_mass_kg = 2.0;
  double track_m = 0.571;            // lateral distance between left and right wheel centres
  double effective_track_m = 0.555;  // track used by the drive mixing (skid-steer slip)
  double wheelbase_m = 0.512;        // skid-steer: front-rear axle distance
  int wheels_per_side = 2;
  // Differential drive casters (ignored for skid-steer): x position in R (negative = behind).
  double caster_x_m = -0.53;
  double caster_radius_m = 0.05;
  // Motors
  double max_wheel_speed_radps = 6.06;
  double max_wheel_torque_nm = 30.0;
  double wheel_friction = 1.0;
  // Limits on the body command
  double max_speed_mps = 1.0;
  double max_yaw_rate_radps = 2.0;
  double max_accel_mps2 = 1.0;
  double max_yaw_accel_radps2 = 3.0;
  // Cameras
  CameraSetup front_camera;
  CameraSetup back_camera;
  const CameraSetup& camera(CameraId id) const {
    return id == CameraId::kFront ? front_camera : back_camera;
  }
};

/// Ground truth of a simulated field: visible to the host's evaluator only, never to plugins.
struct GroundTruthPlant {
  double x_m = 0.0, y_m = 0.0;
  double radius_m = 0.0;
  int row = -1;  // index of the row it belongs to; -1 for weeds
};

struct GroundTruthRow {
  // Centre curve of the row as a polyline in the world frame, ordered from the row's start to
  // its end (start = the end the robot enters first on an odd-numbered pass).
  std::vector<double> x_m;
  std::vector<double> y_m;
};

struct GroundTruth {
  std::vector<GroundTruthRow> rows;
  std::vector<GroundTruthPlant> plants;  // crops and weeds
  double row_spacing_mean_m = 0.5;
  double headland_m = 1.0;
};

}  // namespace cropnav
