// Backend plugin 'bag': plays the camera images of a ROS bag into the normal run loop, offline
// and as fast as the detector runs (`cropnav replay`). Its clock is the bag's: each tick is the
// next time stamp at which an image was recorded (both cameras of a `run --record` tick share
// one stamp), grab() returns a camera's newest image when it is at most image_timeout_s old,
// and step() moves to the next stamp; the end of the bag ends the run. Commands are only
// counted: the run loop writes them to trajectory.csv.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bag_check.hpp"
#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/ros1/bag_io.hpp"
#include "cropnav/ros1/image_conversion.hpp"

namespace cropnav::ros1 {
namespace {

struct BagConfig {
  std::string file;
  std::string front_topic = topic::kFrontImage;
  std::string back_topic = topic::kBackImage;
  std::string front_camera_info_topic = topic::kFrontCameraInfo;
  std::string back_camera_info_topic = topic::kBackCameraInfo;
  double image_timeout_s = 0.25;

  template <class V>
  void visit(V& v) {
    v.field("file", file, "bag file to play (required)");
    v.field("front_topic", front_topic, "front camera sensor_msgs/Image");
    v.field("back_topic", back_topic, "back camera sensor_msgs/Image");
    v.field("front_camera_info_topic", front_camera_info_topic,
            "front sensor_msgs/CameraInfo, used when recorded; empty: ignore");
    v.field("back_camera_info_topic", back_camera_info_topic,
            "back sensor_msgs/CameraInfo, used when recorded; empty: ignore");
    v.field("image_timeout_s", image_timeout_s, Unit{"s"}, Range{0.001, 10.0},
            "oldest image grab() still returns, as the ros1 backend's watchdog");
  }
};

class BagBackend final : public Backend {
 public:
  ParamSpecs parameters() const override { return specs_of(BagConfig{}); }

  void configure(const ParamSet& p) override {
    const BagConfig c = config_from<BagConfig>(p);
    path_ = c.file;
    if (path_.empty()) throw std::invalid_argument("file: the bag to play is required");
    topics_[0] = c.front_topic;
    topics_[1] = c.back_topic;
    info_topics_[0] = c.front_camera_info_topic;
    info_topics_[1] = c.back_camera_info_topic;
    image_timeout_s_ = c.image_timeout_s;
  }

  void start(const Robot& robot, const ParamSet& /*world*/, std::uint64_t /*seed*/) override {
    const RobotDescription description = robot.describe();
    mappers_[0] = std::make_unique<IntrinsicsMapper>(description.front_camera.intrinsics);
    mappers_[1] = std::make_unique<IntrinsicsMapper>(description.back_camera.intrinsics);
    try {
      check_bag_file(path_);  // rosbag_storage trusts the file's lengths
    } catch (const BagInputError& e) {
      throw std::runtime_error(std::string("bag backend: ") + e.what());
    }
    try {
      bag_.open(path_, rosbag::bagmode::Read);
    } catch (const std::exception& e) {
      throw std::runtime_error("bag backend: can not read " + path_ + ": " + e.what());
    }
    // Recorded runs (they carry their scenario) keep the run's clock; other bags start at 0.
    rosbag::View scenario(bag_, rosbag::TopicQuery(topic::kScenario));
    std::vector<std::string> wanted = {topics_[0], topics_[1]};
    for (const std::string& t : info_topics_)
      if (!t.empty()) wanted.push_back(t);
    view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(wanted));
    if (view_->size() == 0) {
      throw std::runtime_error("bag backend: " + path_ + " has no messages on " + topics_[0] +
                               " or " + topics_[1]);
    }
    origin_s_ = run_clock_origin(scenario.size() > 0, view_->getBeginTime().toSec());
    it_ = view_->begin();
    if (!advance()) throw std::runtime_error("bag backend: " + path_ + " holds no usable image");
  }

  double now_s() const override { return now_s_; }

  bool grab(CameraId camera, ImageView& frame) override {
    const Latest& l = latest_[static_cast<int>(camera)];
    if (!l.image || now_s_ - l.stamp_s > image_timeout_s_) return false;
    frame = l.image->view();
    return true;
  }

  void command(const VelocityCommand& /*command*/) override { ++commands_; }

  bool step(double /*dt_s*/) override {
    if (!error_.empty()) return false;
    if (!advance()) {
      if (error_.empty()) error_ = "end of the bag";
      return false;
    }
    return true;
  }

  std::string why() const override { return error_; }

 private:
  struct Latest {
    std::optional<Image> image;
    double stamp_s = 0.0;
  };

  // Reads every message up to and including the next image stamp (and any other image with
  // the same stamp). Returns false at the end of the bag or on a bad image (error_).
  bool advance() {
    std::optional<double> tick_s;
    while (it_ != view_->end()) {
      // A copy: the iterator reuses its instance on ++.
      const rosbag::MessageInstance m = *it_;
      const double t_s = run_time_of(m.getTime().toSec(), origin_s_);
      const std::string& topic = m.getTopic();
      const int camera = topic == topics_[0] ? 0 : (topic == topics_[1] ? 1 : -1);
      if (camera >= 0 && tick_s && t_s > *tick_s + 1e-9) break;  // next tick's image
      ++it_;
      if (camera >= 0) {
        const auto image = m.instantiate<sensor_msgs::Image>();
        if (!image) {
          error_ = topic + " has type " + m.getDataType() + ", expected sensor_msgs/Image";
          return false;
        }
        Image raw;
        std::string error =
            convert_image(RawImage{image->encoding, static_cast<int>(image->width),
                                   static_cast<int>(image->height), static_cast<int>(image->step),
                                   image->data.data(), image->data.size()},
                          raw);
        Image mapped;
        if (error.empty()) error = mappers_[camera]->map(raw, mapped);
        if (!error.empty()) {
          error_ = path_ + ": " + topic + " at t=" + std::to_string(t_s) + " s: " + error;
          return false;
        }
        mapped.stamp_s = t_s;
        latest_[camera] = Latest{std::move(mapped), t_s};
        tick_s = t_s;
        continue;
      }
      for (int c = 0; c < 2; ++c) {
        if (info_topics_[c].empty() || topic != info_topics_[c]) continue;
        if (const auto info = m.instantiate<sensor_msgs::CameraInfo>()) {
          RawCameraInfo raw;
          raw.width = static_cast<int>(info->width);
          raw.height = static_cast<int>(info->height);
          raw.distortion_model = info->distortion_model;
          raw.D = info->D;
          std::copy(info->K.begin(), info->K.end(), raw.K);
          const std::string error = mappers_[c]->set_camera_info(raw);
          if (!error.empty()) {
            error_ = path_ + ": " + topic + ": " + error;
            return false;
          }
        }
      }
    }
    if (!tick_s) return false;
    now_s_ = *tick_s;
    return true;
  }

  std::string path_;
  std::string topics_[2], info_topics_[2];
  double image_timeout_s_ = 0.25;
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  double origin_s_ = 0.0;
  double now_s_ = 0.0;
  std::unique_ptr<IntrinsicsMapper> mappers_[2];
  Latest latest_[2];
  std::string error_;
  long commands_ = 0;
};

}  // namespace
}  // namespace cropnav::ros1

CROPNAV_EXPORT_PLUGIN(backend, "bag", cropnav::ros1::BagBackend,
                      "camera images of a ROS bag played into the run loop (cropnav replay)");
