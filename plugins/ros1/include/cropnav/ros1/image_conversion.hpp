// ROS-free image handling of the ros1 backend and the bag reader: sensor_msgs/Image payloads
// (encoding, step, bytes) -> cropnav::Image, and the mapping from the camera's own intrinsics
// (sensor_msgs/CameraInfo) to the intrinsics the scenario's robot describes, so detectors and
// the navigation always see images of the camera model they were configured with.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cropnav/core/types.hpp"

namespace cropnav::ros1 {

/// The fields of a sensor_msgs/Image that matter here (no ROS types, so it is testable alone).
struct RawImage {
  std::string encoding;
  int width = 0;
  int height = 0;
  int step_bytes = 0;  // bytes per row in `data`
  const std::uint8_t* data = nullptr;
  std::size_t size_bytes = 0;
};

/// "bgr8, rgb8, mono8, 8UC1, bgra8, rgba8, bayer_rggb8, bayer_bggr8, bayer_gbrg8, bayer_grbg8".
const std::string& supported_encodings();

/// Converts one image (copying it into `out`, rows packed). bgr8/rgb8/mono8 keep their layout,
/// 8UC1 counts as mono8, bgra8/rgba8 drop alpha, bayer_*8 are demosaiced to bgr8. Returns ""
/// on success, otherwise a message saying what is wrong (unsupported encoding, a step or data
/// size that does not fit width x height); `out` is then unchanged.
std::string convert_image(const RawImage& in, Image& out);

/// The subset of sensor_msgs/CameraInfo the mapping needs.
struct RawCameraInfo {
  int width = 0;
  int height = 0;
  std::string distortion_model;               // "plumb_bob", "rational_polynomial" or "" (none)
  std::vector<double> D;                      // distortion coefficients
  double K[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // row-major camera matrix
};

/// Maps images of a real camera onto the scenario's pinhole model. Without camera info the
/// image must already have the scenario's size (the scenario's intrinsics are then trusted);
/// with camera info it is undistorted and resampled to the scenario's intrinsics.
class IntrinsicsMapper {
 public:
  explicit IntrinsicsMapper(const CameraIntrinsics& target);
  ~IntrinsicsMapper();
  IntrinsicsMapper(const IntrinsicsMapper&) = delete;
  IntrinsicsMapper& operator=(const IntrinsicsMapper&) = delete;

  /// Uses the camera's calibration from now on. Returns "" or why it is refused (unknown
  /// distortion model, zero focal length); a refused calibration leaves the previous one.
  std::string set_camera_info(const RawCameraInfo& info);
  bool has_camera_info() const;

  /// in -> out in the target model. Returns "" or why the image can not be mapped (a size
  /// that matches neither the camera info nor, without it, the scenario's intrinsics).
  std::string map(const Image& in, Image& out);

  const CameraIntrinsics& target() const { return target_; }

 private:
  struct Maps;
  CameraIntrinsics target_;
  std::unique_ptr<Maps> maps_;
};

}  // namespace cropnav::ros1
