// The bag writer and reader of bag_io.hpp on top of rosbag_storage (rosbag::Bag,
// rosbag::View): cropnav_ros1_bag, linked into the `cropnav` executable (the core library stays
// free of ROS).
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <cmath>
#include <set>

#include "bag_check.hpp"
#include "cropnav/ros1/bag_io.hpp"
#include "cropnav/ros1/image_conversion.hpp"

namespace cropnav::ros1 {
namespace {

ros::Time bag_time(double stamp_s) { return ros::Time(bag_time_of(stamp_s)); }

const char* encoding_of(PixelFormat format) {
  switch (format) {
    case PixelFormat::kRgb8:
      return "rgb8";
    case PixelFormat::kBgr8:
      return "bgr8";
    case PixelFormat::kGray8:
      return "mono8";
  }
  return "rgb8";
}

class RosBagWriter final : public BagWriter {
 public:
  explicit RosBagWriter(const std::string& path) : path_(path) {
    try {
      bag_.open(path, rosbag::bagmode::Write);
      // LZ4 keeps recordings of rendered fields small at little CPU cost.
      bag_.setCompression(rosbag::compression::LZ4);
    } catch (const std::exception& e) {
      throw BagError(path + ": can not create the bag: " + e.what());
    }
    open_ = true;
  }
  ~RosBagWriter() override {
    try {
      close();
    } catch (...) {
    }
  }

  void write_image(const std::string& topic, const std::string& frame_id, const ImageView& image,
                   double stamp_s) override {
    sensor_msgs::Image m;
    m.header.stamp = bag_time(stamp_s);
    m.header.frame_id = frame_id;
    m.header.seq = seq_[topic]++;
    m.width = image.width;
    m.height = image.height;
    m.encoding = encoding_of(image.format);
    m.is_bigendian = 0;
    m.step = image.width * bytes_per_pixel(image.format);
    m.data.resize(static_cast<std::size_t>(m.step) * image.height);
    for (int row = 0; row < image.height; ++row) {
      std::copy_n(image.data + static_cast<std::size_t>(row) * image.stride_bytes, m.step,
                  m.data.begin() + static_cast<std::ptrdiff_t>(row) * m.step);
    }
    write(topic, m.header.stamp, m);
  }

  void write_camera_info(const std::string& topic, const std::string& frame_id,
                         const CameraIntrinsics& K, double stamp_s) override {
    sensor_msgs::CameraInfo m;
    m.header.stamp = bag_time(stamp_s);
    m.header.frame_id = frame_id;
    m.width = K.width_px;
    m.height = K.height_px;
    m.distortion_model = "plumb_bob";
    m.D.assign(5, 0.0);
    m.K = {K.fx_px, 0.0, K.cx_px, 0.0, K.fy_px, K.cy_px, 0.0, 0.0, 1.0};
    m.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    m.P = {K.fx_px, 0.0, K.cx_px, 0.0, 0.0, K.fy_px, K.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0};
    write(topic, m.header.stamp, m);
  }

  void write_twist(const std::string& topic, const VelocityCommand& command,
                   double stamp_s) override {
    geometry_msgs::Twist m;
    m.linear.x = command.v_mps;
    m.angular.z = command.omega_radps;
    write(topic, bag_time(stamp_s), m);
  }

  void write_odometry(const std::string& topic, const Pose3& pose, double v_mps, double omega_radps,
                      double stamp_s) override {
    nav_msgs::Odometry m;
    m.header.stamp = bag_time(stamp_s);
    m.header.frame_id = "world";
    m.child_frame_id = "base_link";
    m.pose.pose.position.x = pose.x_m;
    m.pose.pose.position.y = pose.y_m;
    m.pose.pose.position.z = pose.z_m;
    // Roll-pitch-yaw (extrinsic x, y, z) -> quaternion.
    const double cr = std::cos(pose.roll_rad / 2), sr = std::sin(pose.roll_rad / 2);
    const double cp = std::cos(pose.pitch_rad / 2), sp = std::sin(pose.pitch_rad / 2);
    const double cy = std::cos(pose.yaw_rad / 2), sy = std::sin(pose.yaw_rad / 2);
    m.pose.pose.orientation.w = cr * cp * cy + sr * sp * sy;
    m.pose.pose.orientation.x = sr * cp * cy - cr * sp * sy;
    m.pose.pose.orientation.y = cr * sp * cy + sr * cp * sy;
    m.pose.pose.orientation.z = cr * cp * sy - sr * sp * cy;
    m.twist.twist.linear.x = v_mps;
    m.twist.twist.angular.z = omega_radps;
    write(topic, m.header.stamp, m);
  }

  void write_string(const std::string& topic, const std::string& text, double stamp_s) override {
    std_msgs::String m;
    m.data = text;
    write(topic, bag_time(stamp_s), m);
  }

  void close() override {
    if (!open_) return;
    open_ = false;
    try {
      bag_.close();
    } catch (const std::exception& e) {
      throw BagError(path_ + ": closing the bag failed: " + e.what());
    }
  }

 private:
  template <typename M>
  void write(const std::string& topic, const ros::Time& time, const M& message) {
    if (!open_) throw BagError(path_ + ": write to " + topic + " after the bag was closed");
    try {
      bag_.write(topic, time, message);
    } catch (const std::exception& e) {
      throw BagError(path_ + ": writing " + topic + " failed: " + e.what());
    }
  }

  std::string path_;
  rosbag::Bag bag_;
  bool open_ = false;
  std::map<std::string, std::uint32_t> seq_;
};

/// Opens a bag that passed check_bag_file(): rosbag_storage trusts the file's lengths.
void open_for_reading(rosbag::Bag& bag, const std::string& path) {
  check_bag_file(path);
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw BagError(path + ": can not read the bag: " + e.what());
  }
}

BagSummary summarize(rosbag::Bag& bag, const std::string& path) {
  BagSummary summary;
  try {
    rosbag::View view(bag);
    std::map<std::string, BagSummary::Topic> topics;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      BagSummary::Topic& t = topics[c->topic];
      t.name = c->topic;
      t.datatype = c->datatype;
    }
    for (auto& [name, topic] : topics) {
      topic.messages = rosbag::View(bag, rosbag::TopicQuery(name)).size();
      summary.topics.push_back(topic);
      if (name == topic::kScenario) summary.recorded_run = true;
    }
    if (view.size() > 0) {
      summary.start_s = view.getBeginTime().toSec();
      summary.end_s = view.getEndTime().toSec();
    }
  } catch (const std::exception& e) {
    throw BagError(path + ": reading the bag index failed: " + e.what());
  }
  return summary;
}

}  // namespace

std::unique_ptr<BagWriter> open_bag_writer(const std::string& path) {
  return std::make_unique<RosBagWriter>(path);
}

BagSummary read_bag_summary(const std::string& path) {
  rosbag::Bag bag;
  open_for_reading(bag, path);
  return summarize(bag, path);
}

void read_bag(const std::string& path, const std::vector<std::string>& topics,
              const std::function<bool(const BagMessage&)>& on_message) {
  rosbag::Bag bag;
  open_for_reading(bag, path);
  const BagSummary summary = summarize(bag, path);
  const double origin_s = run_clock_origin(summary.recorded_run, summary.start_s);
  bool in_callback = false;  // errors of the caller's callback pass through unchanged
  try {
    std::unique_ptr<rosbag::View> view =
        topics.empty() ? std::make_unique<rosbag::View>(bag)
                       : std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& instance : *view) {
      BagMessage out;
      out.topic = instance.getTopic();
      out.datatype = instance.getDataType();
      out.stamp_s = run_time_of(instance.getTime().toSec(), origin_s);
      if (auto image = instance.instantiate<sensor_msgs::Image>()) {
        out.kind = BagMessage::Kind::kImage;
        out.image_error =
            convert_image(RawImage{image->encoding, static_cast<int>(image->width),
                                   static_cast<int>(image->height), static_cast<int>(image->step),
                                   image->data.data(), image->data.size()},
                          out.image);
        out.image.stamp_s = out.stamp_s;
      } else if (auto info = instance.instantiate<sensor_msgs::CameraInfo>()) {
        out.kind = BagMessage::Kind::kCameraInfo;
        out.intrinsics.width_px = static_cast<int>(info->width);
        out.intrinsics.height_px = static_cast<int>(info->height);
        out.intrinsics.fx_px = info->K[0];
        out.intrinsics.cx_px = info->K[2];
        out.intrinsics.fy_px = info->K[4];
        out.intrinsics.cy_px = info->K[5];
      } else if (auto twist = instance.instantiate<geometry_msgs::Twist>()) {
        out.kind = BagMessage::Kind::kTwist;
        out.twist.v_mps = twist->linear.x;
        out.twist.omega_radps = twist->angular.z;
      } else if (auto text = instance.instantiate<std_msgs::String>()) {
        out.kind = BagMessage::Kind::kString;
        out.text = text->data;
      }
      in_callback = true;
      if (!on_message(out)) break;
      in_callback = false;
    }
  } catch (const std::exception& e) {
    if (in_callback || dynamic_cast<const BagError*>(&e) != nullptr) throw;
    throw BagError(path + ": reading the bag failed: " + e.what());
  }
}

RecordedCommands read_recorded_commands(const std::string& path, const BagSummary& summary) {
  RecordedCommands recorded;
  recorded.topic = recorded_command_topic(summary);
  if (recorded.topic.empty()) return recorded;
  read_bag(path, {recorded.topic}, [&](const BagMessage& m) {
    recorded.by_stamp_us[stamp_us(m.stamp_s)] = m.twist;
    return true;
  });
  return recorded;
}

}  // namespace cropnav::ros1
