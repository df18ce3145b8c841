// Bag I/O of the ROS 1 module, without ROS types. It owns, once for every user:
//  - the topic names: the ros1 backend's defaults, what `cropnav run --record` writes (so a
//    recording plays straight into `cropnav drive`) and what the bag backend plays;
//  - the bag epoch: recorded runs start at 0 s, which a bag can not hold, so every stamp is
//    written at kBagEpochS + run time and read back relative to it;
//  - the writer and reader API of `run --record`, `replay` and the tests.
// The writer and reader are implemented on rosbag_storage in cropnav_ros1_bag (only built with
// ROS 1). Everything else here is ROS-free (cropnav_ros1_record) and unit-tested without ROS.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/types.hpp"

namespace cropnav {
struct RunRecord;  // cropnav/core/trajectory.hpp
}

namespace cropnav::ros1 {

/// The default topics. A recorded run writes its command to kRecordedCmdVel, never kCmdVel:
/// playing a recording next to a robot must not drive it.
namespace topic {
inline constexpr const char* kFrontImage = "/front/image_raw";         // sensor_msgs/Image
inline constexpr const char* kBackImage = "/back/image_raw";           // sensor_msgs/Image
inline constexpr const char* kFrontCameraInfo = "/front/camera_info";  // sensor_msgs/CameraInfo
inline constexpr const char* kBackCameraInfo = "/back/camera_info";    // sensor_msgs/CameraInfo
inline constexpr const char* kCmdVel = "/cmd_vel";                     // geometry_msgs/Twist
inline constexpr const char* kEstop = "/estop";                        // std_msgs/Bool
inline constexpr const char* kRecordedCmdVel = "/cropnav/cmd_vel";     // geometry_msgs/Twist
inline constexpr const char* kGroundTruthOdom = "/ground_truth/odom";  // nav_msgs/Odometry
inline constexpr const char* kState = "/cropnav/state";        // std_msgs/String, one per tick
inline constexpr const char* kEvents = "/cropnav/events";      // std_msgs/String
inline constexpr const char* kScenario = "/cropnav/scenario";  // std_msgs/String, effective YAML
}  // namespace topic

inline const char* image_topic(CameraId camera) {
  return camera == CameraId::kFront ? topic::kFrontImage : topic::kBackImage;
}
inline const char* camera_info_topic(CameraId camera) {
  return camera == CameraId::kFront ? topic::kFrontCameraInfo : topic::kBackCameraInfo;
}
/// frame_id of a camera's images and camera_info.
inline const char* optical_frame(CameraId camera) {
  return camera == CameraId::kFront ? "front_camera_optical" : "back_camera_optical";
}

/// Bag time of run time 0 in a recorded run (a bag holds no stamps at or before 0 s).
inline constexpr double kBagEpochS = 1.0e9;
/// Bag time (s) at which a recorded run writes run-clock stamp run_time_s.
inline constexpr double bag_time_of(double run_time_s) { return kBagEpochS + run_time_s; }
/// Where a bag's run clock starts: kBagEpochS for a recorded run (it carries topic::kScenario),
/// the bag's first stamp for any other bag.
inline constexpr double run_clock_origin(bool recorded_run, double bag_start_s) {
  return recorded_run ? kBagEpochS : bag_start_s;
}
/// Run clock of a bag time, rounded to microseconds so a recorded run's stamps come back
/// exactly as the run wrote them.
double run_time_of(double bag_time_s, double origin_s);
/// A run-clock stamp as whole microseconds: the key that matches a replayed tick with a
/// recorded one.
std::int64_t stamp_us(double run_time_s);

/// A bag could not be opened, written or read; what() names the file.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// The file is no bag the reader accepts: missing, not a regular file, not format 2.0, or a
/// length, field or position in it that does not fit (what() names the file and the byte).
/// A bad input, not a failure: commands exit 2 for it.
class BagInputError : public BagError {
 public:
  using BagError::BagError;
};

class BagWriter {
 public:
  virtual ~BagWriter() = default;
  // stamp_s: the run's clock (simulated time); written at bag_time_of(stamp_s).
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

/// One message read back from a bag. Only the fields of its kind are filled.
struct BagMessage {
  enum class Kind { kImage, kCameraInfo, kTwist, kString, kOther };
  Kind kind = Kind::kOther;
  std::string topic;
  std::string datatype;     // e.g. "sensor_msgs/Image"
  double stamp_s = 0.0;     // run_time_of(bag time, run_clock_origin(...))
  Image image;              // kImage: converted like the ros1 backend does (bgr8, rgb8, mono8...)
  std::string image_error;  // kImage: why it could not be converted ("" when it could)
  CameraIntrinsics intrinsics;  // kCameraInfo
  VelocityCommand twist;        // kTwist
  std::string text;             // kString
};

struct BagSummary {
  double start_s = 0.0, end_s = 0.0;  // bag time
  bool recorded_run = false;          // carries topic::kScenario (written by `run --record`)
  struct Topic {
    std::string name, datatype;
    std::size_t messages = 0;
  };
  std::vector<Topic> topics;
};

// Implemented in cropnav_ros1_bag (ROS 1).
/// Creates (overwrites) FILE. Throws BagError.
std::unique_ptr<BagWriter> open_bag_writer(const std::string& path);
/// Lists FILE's topics. Throws BagInputError when FILE fails the structural check that runs
/// before rosbag_storage reads it (bag_check.hpp), BagError for other failures.
BagSummary read_bag_summary(const std::string& path);
/// Calls `on_message` for every message on `topics` (all topics when empty) in time order;
/// stops early when it returns false. Throws BagError; the callback's exceptions pass through.
void read_bag(const std::string& path, const std::vector<std::string>& topics,
              const std::function<bool(const BagMessage&)>& on_message);

/// The commands a bag holds, by stamp_us() of their run-clock stamp.
struct RecordedCommands {
  std::string topic;  // "" when the bag has no command topic
  std::map<std::int64_t, VelocityCommand> by_stamp_us;
};
/// The topic replay compares with: topic::kRecordedCmdVel of a recorded run, else topic::kCmdVel
/// of a real drive, when it holds geometry_msgs/Twist; "" when neither does. ROS-free.
std::string recorded_command_topic(const BagSummary& summary);
/// Reads that topic's commands (cropnav_ros1_bag). Throws BagError.
RecordedCommands read_recorded_commands(const std::string& path, const BagSummary& summary);

/// Replayed commands against recorded ones, tick by tick.
struct CommandComparison {
  std::string topic;
  int ticks = 0;      // replayed ticks with a recorded command at the same stamp
  int unmatched = 0;  // replayed ticks without one
  double max_dv_mps = 0.0, max_domega_radps = 0.0;
  double worst_domega_t_s = 0.0;  // the tick of max_domega_radps
};
/// Compares every commanded sample of `replayed` (the final done sample carries no command)
/// with the recorded command at the same microsecond. ROS-free, never throws.
CommandComparison compare_commands(const RecordedCommands& recorded, const RunRecord& replayed);

}  // namespace cropnav::ros1
