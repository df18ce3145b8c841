// ROS bag writing and reading for `cropnav run --record`, `cropnav replay` and the tests. This
// header has no ROS types: the implementation lives in plugins/ros1/bag (linked into `cropnav`
// when ROS 1 is found); without it bag_io_unavailable.cpp makes every call a clear error.
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/types.hpp"

namespace cropnav::cli {

/// The topics a recorded run uses: the ros1 backend's defaults, so a bag plays straight into
/// `cropnav drive`.
struct BagTopics {
  std::string front_image = "/front/image_raw";
  std::string back_image = "/back/image_raw";
  std::string front_info = "/front/camera_info";
  std::string back_info = "/back/camera_info";
  std::string cmd_vel = "/cmd_vel";
  std::string odometry = "/ground_truth/odom";  // nav_msgs/Odometry, world -> base_link
  std::string state = "/cropnav/state";         // std_msgs/String, one line per tick
  std::string events = "/cropnav/events";       // std_msgs/String, navigation events
  std::string scenario = "/cropnav/scenario";   // std_msgs/String, effective configuration
  const std::string& image(CameraId camera) const {
    return camera == CameraId::kFront ? front_image : back_image;
  }
  const std::string& info(CameraId camera) const {
    return camera == CameraId::kFront ? front_info : back_info;
  }
};

/// A bag could not be opened, written or read; what() names the file.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// False when `cropnav` was built without ROS 1 (then every function below throws BagError).
bool bag_support_available();

/// Bag time of a run-clock stamp. Simulated runs start at 0 s, which a bag can not hold, so
/// stamps are offset by a fixed epoch: same run, same bag.
constexpr double kBagEpochS = 1.0e9;

class BagWriter {
 public:
  virtual ~BagWriter() = default;
  // stamp_s: the run's clock (simulated time); written at kBagEpochS + stamp_s.
  virtual void write_image(const std::string& topic, const std::string& frame_id,
                           const ImageView& image, double stamp_s) = 0;
  virtual void write_camera_info(const std::string& topic, const std::string& frame_id,
                                 const CameraIntrinsics& intrinsics, double stamp_s) = 0;
  virtual void write_twist(const std::string& topic, const VelocityCommand& command,
                           double stamp_s) = 0;
  /// Pose of base_link in the world frame and its body-frame velocity.
  virtual void write_odometry(const std::string& topic, const Pose3& pose, double v_mps,
                              double omega_radps, double stamp_s) = 0;
  virtual void write_string(const std::string& topic, const std::string& text, double stamp_s) = 0;
  /// Flushes and closes; later writes throw. The destructor closes too.
  virtual void close() = 0;
};
/// Creates (overwrites) FILE. Throws BagError.
std::unique_ptr<BagWriter> open_bag_writer(const std::string& path);

/// One message read back from a bag. Only the fields of its kind are filled.
struct BagMessage {
  enum class Kind { kImage, kCameraInfo, kTwist, kString, kOther };
  Kind kind = Kind::kOther;
  std::string topic;
  std::string datatype;     // e.g. "sensor_msgs/Image"
  double stamp_s = 0.0;     // recorded runs: the run's clock; other bags: s since the bag's start
  Image image;              // kImage: converted like the ros1 backend does (bgr8, rgb8, mono8...)
  std::string image_error;  // kImage: why it could not be converted ("" when it could)
  CameraIntrinsics intrinsics;  // kCameraInfo
  VelocityCommand twist;        // kTwist
  std::string text;             // kString
};

struct BagSummary {
  double start_s = 0.0, end_s = 0.0;  // bag time
  bool recorded_run = false;          // written by `cropnav run --record` (stamps offset)
  struct Topic {
    std::string name, datatype;
    std::size_t messages = 0;
  };
  std::vector<Topic> topics;
};
/// Lists FILE's topics. Throws BagError.
BagSummary read_bag_summary(const std::string& path);

/// Calls `on_message` for every message on `topics` (all topics when empty) in time order;
/// stops early when it returns false. Throws BagError.
void read_bag(const std::string& path, const std::vector<std::string>& topics,
              const std::function<bool(const BagMessage&)>& on_message);

}  // namespace cropnav::cli
