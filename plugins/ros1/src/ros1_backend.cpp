// Backend plugin 'ros1': the real robot over ROS 1 topics. Camera frames come from two
// sensor_msgs/Image topics, velocity commands go out as geometry_msgs/Twist. A watchdog thread
// enforces the safety rules independently of the control loop (which may be busy in a
// detector): zero velocity while the primary camera's images are stale, while the e-stop is
// engaged, once the host asked to stop, after a fatal error and on shutdown.
//
// Signals belong to the host: this backend installs no handler and keeps roscpp from
// installing its own. The host's stop request (its StopToken, see set_stop_token()) ends the
// waits in start(), grab() and step(), so the loop sees it within a tick even while it is held
// by an e-stop or a silent camera.
#include <geometry_msgs/Twist.h>
#include <pthread.h>
#include <ros/ros.h>
#include <sched.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Bool.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/core/run_loop.hpp"
#include "cropnav/ros1/bag_io.hpp"
#include "cropnav/ros1/image_conversion.hpp"

namespace cropnav::ros1 {
namespace {

using SteadyClock = std::chrono::steady_clock;

// An image as it came in: arrival and capture time on the backend clock (wall_s()), and its
// header stamp (the arrival when it has none): the camera's own timing of its images.
struct Received {
  sensor_msgs::ImageConstPtr message;
  double arrival_s = -1.0, capture_s = -1.0, header_s = -1.0;
};

struct Camera {
  std::string topic;
  std::string info_topic;
  std::unique_ptr<IntrinsicsMapper> mapper;
  ros::Subscriber image_sub, info_sub;
  // Latest message and when it arrived (backend clock, s); guarded by Ros1Backend::mutex_.
  sensor_msgs::ImageConstPtr latest;
  double arrival_s = -1.0;
  double capture_s = -1.0;  // when the latest was taken (backend clock, s), from its header
  std::uint64_t received = 0;
  // The last images, oldest first: with tick_on_frames each tick takes its own, in order, so a
  // loop briefly behind (a loaded CPU, images delivered in a burst) skips none.
  std::deque<Received> recent;
  // The converted frame handed out by grab(), and which message it came from.
  sensor_msgs::ImageConstPtr converted_from;
  Image frame;
};

struct Ros1Config {
  std::string front_topic = topic::kFrontImage;
  std::string back_topic = topic::kBackImage;
  std::string front_camera_info_topic = topic::kFrontCameraInfo;
  std::string back_camera_info_topic = topic::kBackCameraInfo;
  std::string cmd_vel_topic = topic::kCmdVel;
  std::string estop_topic = topic::kEstop;
  double image_timeout_s = 0.25;
  double image_lost_timeout_s = 30.0;
  double command_timeout_s = 0.5;
  double startup_timeout_s = 10.0;
  double master_timeout_s = 5.0;
  double master_lost_timeout_s = 1.0;
  std::string node_name = "cropnav";
  std::string master_uri;
  bool require_back_camera = false;
  bool tick_on_frames = true;

  template <class V>
  void visit(V& v) {
    v.field("front_topic", front_topic, "sensor_msgs/Image topic of the front camera");
    v.field("back_topic", back_topic, "sensor_msgs/Image topic of the back camera");
    v.field("front_camera_info_topic", front_camera_info_topic,
            "sensor_msgs/CameraInfo of the front camera, used when published; empty: ignore");
    v.field("back_camera_info_topic", back_camera_info_topic,
            "sensor_msgs/CameraInfo of the back camera; empty: ignore");
    v.field("cmd_vel_topic", cmd_vel_topic, "geometry_msgs/Twist output topic");
    v.field("estop_topic", estop_topic,
            "std_msgs/Bool e-stop: true forces zero velocity until false; empty: none");
    v.field("image_timeout_s", image_timeout_s, Unit{"s"}, Range{0.01, 10.0},
            "watchdog: zero velocity when the primary camera's newest image is older than this");
    v.field("image_lost_timeout_s", image_lost_timeout_s, Unit{"s"}, Range{0.1, 3600.0},
            "end the run when the primary camera sent nothing for this long");
    v.field("command_timeout_s", command_timeout_s, Unit{"s"}, Range{0.05, 10.0},
            "watchdog: zero velocity when the control loop sent no command for this long (a "
            "plugin stuck)");
    v.field("startup_timeout_s", startup_timeout_s, Unit{"s"}, Range{0.1, 600.0},
            "wait this long for the first front image, then fail naming the topic");
    v.field("master_timeout_s", master_timeout_s, Unit{"s"}, Range{0.1, 600.0},
            "wait this long for the ROS master at start, then fail");
    v.field("master_lost_timeout_s", master_lost_timeout_s, Unit{"s"}, Range{0.1, 60.0},
            "stop the run when the ROS master has been unreachable this long");
    v.field("node_name", node_name, "ROS node name");
    v.field("master_uri", master_uri,
            "ROS master URI; empty: the ROS_MASTER_URI environment variable");
    v.field("require_back_camera", require_back_camera,
            "fail at start when the back camera topic has no publisher");
    v.field("tick_on_frames", tick_on_frames,
            "each control tick starts on the primary camera's next image (the camera runs at "
            "run.control_rate_hz); false: ticks on the wall clock");
  }
};

class Ros1Backend final : public Backend {
 public:
  ~Ros1Backend() override { stop(); }

  ParamSpecs parameters() const override { return specs_of(Ros1Config{}); }

  void configure(const ParamSet& p) override {
    const Ros1Config c = config_from<Ros1Config>(p);
    cameras_[0].topic = c.front_topic;
    cameras_[1].topic = c.back_topic;
    cameras_[0].info_topic = c.front_camera_info_topic;
    cameras_[1].info_topic = c.back_camera_info_topic;
    cmd_vel_topic_ = c.cmd_vel_topic;
    estop_topic_ = c.estop_topic;
    image_timeout_s_ = c.image_timeout_s;
    command_timeout_s_ = c.command_timeout_s;
    image_lost_timeout_s_ = c.image_lost_timeout_s;
    startup_timeout_s_ = c.startup_timeout_s;
    master_timeout_s_ = c.master_timeout_s;
    master_lost_timeout_s_ = c.master_lost_timeout_s;
    node_name_ = c.node_name;
    master_uri_ = c.master_uri;
    require_back_camera_ = c.require_back_camera;
    tick_on_frames_ = c.tick_on_frames;
    for (const Camera& c : cameras_) {
      if (c.topic.empty()) throw std::invalid_argument("camera topics must not be empty");
    }
    if (cmd_vel_topic_.empty()) throw std::invalid_argument("cmd_vel_topic must not be empty");
    if (node_name_.empty() || node_name_.find('/') != std::string::npos) {
      throw std::invalid_argument("node_name '" + node_name_ + "' must be a plain ROS name");
    }
  }

  void set_stop_token(const StopToken* token) override { stop_token_ = token; }

  void start(const Robot& robot, const ParamSet& /*world*/, std::uint64_t /*seed*/) override {
    const RobotDescription description = robot.describe();
    cameras_[0].mapper = std::make_unique<IntrinsicsMapper>(description.front_camera.intrinsics);
    cameras_[1].mapper = std::make_unique<IntrinsicsMapper>(description.back_camera.intrinsics);
    t0_ = SteadyClock::now();
    try {
      start_ros();
    } catch (...) {
      stop();
      throw;
    }
  }

  // The run's clock stops while the loop is held (no images, e-stop): the navigation must not
  // believe the robot drove on while it stood still. With tick_on_frames a tick's time is when
  // its image was taken, as in simulation (the frame is rendered at the tick): the
  // controller's filters then see the camera's intervals, not the transport's jitter.
  double now_s() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return tick_on_frames_ ? tick_time_s_ : wall_s() - held_s_;
  }

  bool grab(CameraId id, ImageView& frame) override {
    Camera& camera = cameras_[static_cast<int>(id)];
    std::unique_lock<std::mutex> lock(mutex_);
    // The first camera asked for after a step is the primary one the watchdog guards. While
    // it has no fresh image or the e-stop is engaged the loop waits here (the watchdog holds
    // the robot at zero), so the navigation resumes where it was instead of taking missing
    // frames for the end of the row.
    if (!grabbed_since_step_) {
      primary_ = static_cast<int>(id);
      grabbed_since_step_ = true;
      const double wait_start_s = wall_s();
      while (fatal_.empty() && !stopping_ && !stop_requested() &&
             (estop_ || !fresh_locked(camera))) {
        // An engaged e-stop waits for the operator; a silent camera only so long.
        if (!estop_ && wall_s() - wait_start_s > image_lost_timeout_s_) {
          fail_locked("no image on " + camera.topic + " for " + format_s(image_lost_timeout_s_) +
                      " (camera or driver stopped?)");
          break;
        }
        wake_.wait_for(lock, std::chrono::milliseconds(10));
      }
      const double held_now_s = wall_s() - wait_start_s;
      held_s_ += held_now_s;
      held_since_image_s_ += held_now_s;
      // The loop was waiting here, not stuck: do not report it as a missing command.
      if (held_now_s > 0.0) last_command_s_ = wall_s();
    }
    Received chosen;
    if (!camera.recent.empty()) chosen = camera.recent.back();
    const bool paired = tick_on_frames_ && tick_framed_ && fresh_locked(camera);
    if (paired) {
      // Each camera's image taken with the tick's, as in simulation, where both are rendered
      // at the tick: the other camera's may come a little later (wait at most half a period
      // for one taken no more than half a period earlier), and the closest in time is used.
      // Deciding a row end on a back image a period older than the front one moved the
      // decision by a tick.
      auto taken_with_tick = [&] {
        for (const Received& r : camera.recent)
          if (r.header_s >= tick_header_s_ - 0.5 * period_s_) return true;
        return false;
      };
      const double wait_until_s = wall_s() + 0.5 * period_s_;
      while (fatal_.empty() && !stopping_ && !stop_requested() && !taken_with_tick() &&
             wall_s() < wait_until_s) {
        wake_.wait_for(lock, std::chrono::milliseconds(2));
      }
      for (const Received& r : camera.recent)
        if (std::abs(r.header_s - tick_header_s_) < std::abs(chosen.header_s - tick_header_s_))
          chosen = r;
    }
    if (!fresh_locked(camera) || !fatal_.empty()) return false;
    const sensor_msgs::ImageConstPtr message = chosen.message;
    // On the run's clock: by the stamps from the tick's image; clock ticks: from the arrival.
    const double capture_s = paired            ? tick_time_s_ + (chosen.header_s - tick_header_s_)
                             : tick_on_frames_ ? tick_time_s_ - (wall_s() - chosen.arrival_s)
                                               : chosen.capture_s - held_s_;
    // Converted under the lock: the camera_info callback may swap the mapper's calibration
    // (a copy or remap of one frame, a few milliseconds at most).
    if (message != camera.converted_from) {
      Image raw;
      std::string error =
          convert_image(RawImage{message->encoding, static_cast<int>(message->width),
                                 static_cast<int>(message->height), static_cast<int>(message->step),
                                 message->data.data(), message->data.size()},
                        raw);
      if (error.empty()) error = camera.mapper->map(raw, camera.frame);
      if (!error.empty()) {
        fail_locked(std::string(to_string(id)) + " camera " + camera.topic + ": " + error);
        return false;
      }
      camera.converted_from = message;
    }
    camera.frame.stamp_s = capture_s;
    frame = camera.frame.view();
    return true;
  }

  void command(const VelocityCommand& command) override {
    std::lock_guard<std::mutex> lock(mutex_);
    last_command_ = command;
    last_command_s_ = wall_s();
    commanded_ = true;
    const std::string hold = hold_reason_locked();
    publish_locked(hold.empty() ? command : VelocityCommand{});
  }

  bool step(double dt_s) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      grabbed_since_step_ = false;
      period_s_ = dt_s;
    }
    const auto period =
        std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(dt_s));
    if (tick_on_frames_) return step_on_frame();
    // Wall-clock pacing: wake at fixed deadlines; after an overrun start again from now
    // instead of bursting to catch up.
    next_deadline_ = std::max(next_deadline_ + period, SteadyClock::now());
    std::unique_lock<std::mutex> lock(mutex_);
    // A stop request ends the wait early; the loop then stops the run itself (interrupted).
    wake_.wait_until(lock, next_deadline_, [&] { return !fatal_.empty() || stop_requested(); });
    tick_framed_ = false;
    return fatal_.empty();
  }

  // Frame-synchronous ticks: each tick runs on the primary camera's next image, as soon as it
  // is in, and its time is when that image was taken, as in simulation (a tick renders its
  // frame). On the wall clock beside a camera of the same rate the tick-to-image phase drifted
  // and jittered: some images were used twice (an undone tick), others skipped, and each such
  // tick moved the rate-limited ω by a step (0.15 rad/s on the Husky) from the run on the
  // same images. Images taken less than half a period after the last tick's are skipped (a
  // camera faster than the control rate); none within image_timeout_s: the tick runs without
  // one (the watchdog holds the robot, grab() waits for images).
  bool step_on_frame() {
    std::unique_lock<std::mutex> lock(mutex_);
    const Camera& camera = cameras_[primary_];
    const auto give_up = last_tick_ + std::chrono::duration_cast<SteadyClock::duration>(
                                          std::chrono::duration<double>(image_timeout_s_));
    Received next;
    wake_.wait_until(lock, give_up, [&] {
      return !fatal_.empty() || stop_requested() || next_image_locked(camera, next);
    });
    const auto now = SteadyClock::now();
    tick_framed_ = next_image_locked(camera, next);
    if (tick_framed_) {
      // The camera's interval since the last tick's image, less the time the loop was held
      // (the robot stood still); a stamp that jumped: the wall clock's.
      double interval_s = next.header_s - tick_header_s_ - held_since_image_s_;
      if (!(interval_s > 0.0 && interval_s < 10.0))
        interval_s = std::chrono::duration<double>(now - last_tick_).count();
      tick_time_s_ = std::max(tick_time_s_ + 1e-6, time_at_image_s_ + interval_s);
      time_at_image_s_ = tick_time_s_;
      tick_header_s_ = next.header_s;
      held_since_image_s_ = 0.0;
    } else {
      tick_time_s_ += std::chrono::duration<double>(now - last_tick_).count();
    }
    last_tick_ = now;
    next_deadline_ = now;
    return fatal_.empty();
  }

  // The oldest image of `camera` for the next tick: taken half a period or more after the
  // last tick's, and not older than the watchdog's limit (a backlog that old is skipped).
  bool next_image_locked(const Camera& camera, Received& next) const {
    for (const Received& r : camera.recent) {
      // (A stamp that went back by more than a second: the camera's clock was reset.)
      if ((r.header_s >= tick_header_s_ + 0.5 * period_s_ || r.header_s < tick_header_s_ - 1.0) &&
          wall_s() - r.arrival_s <= image_timeout_s_) {
        next = r;
        return true;
      }
    }
    return false;
  }

  double wall_s() const { return std::chrono::duration<double>(SteadyClock::now() - t0_).count(); }
  bool fresh_locked(const Camera& camera) const {
    return camera.latest && wall_s() - camera.arrival_s <= image_timeout_s_;
  }

  std::string why() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return fatal_;
  }

  void stop() override {
    if (!ros_started_) return;
    ros_started_ = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      publish_locked(VelocityCommand{});
    }
    wake_.notify_all();
    if (watchdog_.joinable()) watchdog_.join();
    if (master_monitor_.joinable()) master_monitor_.join();
    // roscpp sends asynchronously: give the zero Twist time to leave before the node goes.
    for (int i = 0; i < 3; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::lock_guard<std::mutex> lock(mutex_);
      publish_locked(VelocityCommand{});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (spinner_) spinner_->stop();
    spinner_.reset();
    for (Camera& c : cameras_) {
      c.image_sub.shutdown();
      c.info_sub.shutdown();
    }
    estop_sub_.shutdown();
    cmd_pub_.shutdown();
    node_.reset();
    ros::shutdown();
  }

 private:
  void start_ros() {
    ros::M_string remappings;
    if (!master_uri_.empty()) remappings["__master"] = master_uri_;
    if (!ros::isInitialized()) {
      // The host owns SIGINT/SIGTERM: roscpp's own handler would shut the node down behind
      // the host's back, before the loop's zero Twist.
      ros::init(remappings, node_name_, ros::init_options::NoSigintHandler);
    }
    const auto master_deadline =
        SteadyClock::now() + std::chrono::duration<double>(master_timeout_s_);
    while (!ros::master::check()) {
      // Stopped by the host before anything started: the loop ends the run as interrupted.
      if (stop_requested()) return;
      if (SteadyClock::now() > master_deadline) {
        std::ostringstream why;
        why << "ros1 backend: no ROS master at " << ros::master::getURI() << " after "
            << master_timeout_s_
            << " s (start roscore, or set ROS_MASTER_URI or backend.params.master_uri)";
        throw std::runtime_error(why.str());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // From here on a vanished master must not block us forever inside roscpp.
    ros::master::setRetryTimeout(ros::WallDuration(master_lost_timeout_s_));
    node_ = std::make_unique<ros::NodeHandle>();
    ros_started_ = true;
    cmd_pub_ = node_->advertise<geometry_msgs::Twist>(cmd_vel_topic_, 10);
    for (int i = 0; i < 2; ++i) {
      Camera& c = cameras_[i];
      c.image_sub = node_->subscribe<sensor_msgs::Image>(
          c.topic, 2, [this, i](const sensor_msgs::ImageConstPtr& m) { on_image(i, m); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
      if (!c.info_topic.empty()) {
        c.info_sub = node_->subscribe<sensor_msgs::CameraInfo>(
            c.info_topic, 1,
            [this, i](const sensor_msgs::CameraInfoConstPtr& m) { on_camera_info(i, m); });
      }
    }
    if (!estop_topic_.empty()) {
      estop_sub_ = node_->subscribe<std_msgs::Bool>(
          estop_topic_, 10, [this](const std_msgs::BoolConstPtr& m) { on_estop(m->data); });
    }
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
    last_command_s_ = wall_s();
    watchdog_ = std::thread([this] { watchdog_loop(); });
    master_monitor_ = std::thread([this] { master_loop(); });
    wait_for_first_image();
    {
      // The run's clock starts with the first image, not with the wait for it (with
      // tick_on_frames: when it was taken, the first tick's time).
      std::lock_guard<std::mutex> lock(mutex_);
      held_s_ = tick_on_frames_ ? cameras_[0].capture_s : wall_s();
      tick_time_s_ = time_at_image_s_ = 0.0;
    }
    next_deadline_ = last_tick_ = SteadyClock::now();
  }

  void wait_for_first_image() {
    const auto deadline = SteadyClock::now() + std::chrono::duration<double>(startup_timeout_s_);
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!fatal_.empty()) throw std::runtime_error("ros1 backend: " + fatal_);
        if (cameras_[0].latest) break;
      }
      if (stop_requested()) return;  // the loop ends the run as interrupted
      if (SteadyClock::now() > deadline) {
        throw std::runtime_error("ros1 backend: no image on " + cameras_[0].topic + " within " +
                                 format_s(startup_timeout_s_) + " (" +
                                 describe_topic(cameras_[0].topic) + ")");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // A first frame that can not be used (wrong encoding or size) is a configuration error.
    ImageView view;
    if (!grab(CameraId::kFront, view)) {
      std::lock_guard<std::mutex> lock(mutex_);
      throw std::runtime_error("ros1 backend: " +
                               (fatal_.empty() ? std::string("front camera stopped") : fatal_));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      grabbed_since_step_ = false;
      // The first tick runs on this image.
      tick_framed_ = true;
      tick_header_s_ = cameras_[0].recent.back().header_s;
    }
    const std::string back = describe_topic(cameras_[1].topic);
    if (back.rfind("no publisher", 0) == 0) {
      if (require_back_camera_) throw std::runtime_error("ros1 backend: back camera: " + back);
      std::fprintf(stderr, "ros1 backend: warning: back camera %s: %s; row changes need it\n",
                   cameras_[1].topic.c_str(), back.c_str());
    }
  }

  // What the master knows about a topic, for error messages.
  std::string describe_topic(const std::string& topic) const {
    ros::master::V_TopicInfo topics;
    if (!ros::master::getTopics(topics)) return "the ROS master did not answer";
    const std::string resolved = ros::names::resolve(topic);
    std::string image_topics;
    for (const auto& t : topics) {
      if (t.name == resolved) {
        if (t.datatype != "sensor_msgs/Image") {
          return "topic " + resolved + " has type " + t.datatype + ", expected sensor_msgs/Image";
        }
        return "topic " + resolved + " is advertised but sent nothing";
      }
      if (t.datatype == "sensor_msgs/Image")
        image_topics += (image_topics.empty() ? "" : ", ") + t.name;
    }
    return "no publisher on " + resolved + "; image topics on the master: " +
           (image_topics.empty() ? std::string("none") : image_topics) +
           " (set backend.params.front_topic/back_topic to remap)";
  }

  static std::string format_s(double s) {
    std::ostringstream out;
    out << s << " s";
    return out.str();
  }

  void on_image(int camera, const sensor_msgs::ImageConstPtr& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    Camera& c = cameras_[camera];
    c.latest = message;
    c.arrival_s = wall_s();
    c.capture_s = capture_time_locked(message->header.stamp, c.arrival_s);
    const double header_s = message->header.stamp.toSec();
    c.recent.push_back(
        Received{message, c.arrival_s, c.capture_s, header_s > 0.0 ? header_s : c.arrival_s});
    if (c.recent.size() > 8) c.recent.pop_front();
    ++c.received;
    wake_.notify_all();
  }

  // When an image was taken, on the backend clock, from its header stamp (the transport's
  // delay and jitter do not belong to the image). Stamped on this machine's ROS clock (a driver
  // on the robot's PC): capture time as stamped. Another clock (a bag's recorded stamps, a
  // camera's own clock): the stamps' spacing, aligned so that the quickest image counts as
  // taken when it arrived, creeping 0.2 ms/s towards later so clock drift does not age the
  // images. No stamp, or a jump by more than 1 s: the arrival.
  double capture_time_locked(const ros::Time& header, double arrival_s) {
    const double header_s = header.toSec();
    if (!(header_s > 0.0)) return arrival_s;
    const double age_s = ros::Time::now().toSec() - header_s;
    if (age_s >= 0.0 && age_s <= 1.0) return arrival_s - age_s;
    const double offset_s = arrival_s - header_s;
    if (!stamp_offset_valid_ || std::abs(offset_s - stamp_offset_s_) > 1.0) {
      stamp_offset_s_ = offset_s;
      stamp_offset_valid_ = true;
    } else {
      stamp_offset_s_ = std::min(
          stamp_offset_s_ + 2e-4 * std::max(0.0, arrival_s - stamp_offset_at_s_), offset_s);
    }
    stamp_offset_at_s_ = arrival_s;
    return header_s + stamp_offset_s_;
  }

  void on_camera_info(int camera, const sensor_msgs::CameraInfoConstPtr& m) {
    RawCameraInfo info;
    info.width = static_cast<int>(m->width);
    info.height = static_cast<int>(m->height);
    info.distortion_model = m->distortion_model;
    info.D = m->D;
    std::copy(m->K.begin(), m->K.end(), info.K);
    Camera& c = cameras_[camera];
    // grab() reads the mapper from the control thread: swap calibrations under the lock.
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string error = c.mapper->set_camera_info(info);
    if (!error.empty()) fail_locked(c.info_topic + ": " + error);
    c.converted_from.reset();
  }

  void on_estop(bool engaged) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (engaged != estop_) {
      std::fprintf(stderr, "ros1 backend: e-stop %s (%s)\n", engaged ? "ENGAGED" : "released",
                   estop_topic_.c_str());
    }
    estop_ = engaged;
    if (engaged) publish_locked(VelocityCommand{});
    wake_.notify_all();
  }

  // Why the robot must stand still right now ("" when it may move). Caller holds mutex_.
  std::string hold_reason_locked() const {
    if (stopping_) return "stopping";
    if (!fatal_.empty()) return fatal_;
    if (stop_requested()) return "stop requested";
    if (estop_) return "e-stop";
    const Camera& primary = cameras_[primary_];
    if (!fresh_locked(primary)) {
      return "no image on " + primary.topic + " for " + format_s(image_timeout_s_);
    }
    if (wall_s() - last_command_s_ > command_timeout_s_) {
      return "no command from the control loop for " + format_s(command_timeout_s_);
    }
    return {};
  }

  void publish_locked(const VelocityCommand& command) {
    if (!cmd_pub_) return;
    geometry_msgs::Twist twist;
    twist.linear.x = command.v_mps;
    twist.angular.z = command.omega_radps;
    cmd_pub_.publish(twist);
    last_published_ = command;
    last_publish_s_ = wall_s();
  }

  void fail(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    fail_locked(why);
  }
  void fail_locked(const std::string& why) {
    if (fatal_.empty()) fatal_ = why;
    publish_locked(VelocityCommand{});
    wake_.notify_all();
  }

  // Runs every 10 ms: sends zero while a hold reason exists (repeated at 10 Hz, so drivers
  // with their own cmd_vel timeout stay stopped too), and reports holds as they start and end.
  void watchdog_loop() {
    // Best effort: a real-time priority keeps the zero Twist on time on a loaded robot PC;
    // without the privilege it runs as a normal thread.
    sched_param priority{};
    priority.sched_priority = 10;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &priority);
    std::string holding;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopping_) return;
        const std::string reason = hold_reason_locked();
        const bool moving = last_published_.v_mps != 0.0 || last_published_.omega_radps != 0.0;
        if (!reason.empty() && (moving || wall_s() - last_publish_s_ > 0.1)) {
          publish_locked(VelocityCommand{});
        }
        // Holds before the loop's first command (waiting for the first image) are not news.
        if (reason != holding && commanded_) {
          if (!reason.empty() && reason != "e-stop") {
            std::fprintf(stderr, "ros1 backend: watchdog: %s: holding zero velocity\n",
                         reason.c_str());
          } else if (reason.empty()) {
            std::fprintf(stderr, "ros1 backend: watchdog: resumed\n");
          }
          holding = reason;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // The master is not needed for running topics, but its loss means a broken setup:
  // report it and stop instead of discovering it at the next registration (a hang).
  void master_loop() {
    double unreachable_since_s = -1.0;
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopping_) return;
      }
      const bool ok = ros::master::check();
      const double now = wall_s();
      if (ok) {
        unreachable_since_s = -1.0;
      } else if (unreachable_since_s < 0.0) {
        unreachable_since_s = now;
      } else if (now - unreachable_since_s >= master_lost_timeout_s_) {
        fail("lost the ROS master at " + ros::master::getURI() + " (unreachable for " +
             format_s(master_lost_timeout_s_) + ")");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  // The host's stop request: an atomic flag, safe to poll from any thread.
  bool stop_requested() const { return stop_token_ != nullptr && stop_token_->requested(); }

  // Parameters
  std::string cmd_vel_topic_, estop_topic_, node_name_, master_uri_;
  double image_timeout_s_ = 0.25, command_timeout_s_ = 0.5, startup_timeout_s_ = 10.0;
  double image_lost_timeout_s_ = 30.0;
  double master_timeout_s_ = 5.0, master_lost_timeout_s_ = 1.0;
  bool require_back_camera_ = false;
  bool tick_on_frames_ = true;

  // State shared with the ROS callbacks and the watchdog (guarded by mutex_).
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Camera cameras_[2];
  int primary_ = 0;
  bool grabbed_since_step_ = false;
  bool estop_ = false;
  bool commanded_ = false;  // command() was called at least once
  bool stopping_ = false;
  std::string fatal_;
  VelocityCommand last_command_, last_published_;
  double last_command_s_ = 0.0, last_publish_s_ = -1.0;  // wall_s()
  double held_s_ = 0.0;     // time the loop spent held in grab(), excluded from now_s()
  double period_s_ = 0.05;  // the control period, from step()
  // tick_on_frames: this tick runs on an image (else on the clock: none came in time); the
  // header stamp of the last tick's image, the run's time then, the time held since.
  bool tick_framed_ = false;
  double tick_header_s_ = -1e9, time_at_image_s_ = 0.0, held_since_image_s_ = 0.0;
  double tick_time_s_ = 0.0;  // now_s() with tick_on_frames
  // Header stamps on another clock: capture = header + offset (capture_time_locked).
  bool stamp_offset_valid_ = false;
  double stamp_offset_s_ = 0.0, stamp_offset_at_s_ = 0.0;

  SteadyClock::time_point t0_ = SteadyClock::now();
  SteadyClock::time_point next_deadline_, last_tick_;  // last_tick_: when step() returned
  bool ros_started_ = false;
  std::unique_ptr<ros::NodeHandle> node_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Publisher cmd_pub_;
  ros::Subscriber estop_sub_;
  std::thread watchdog_, master_monitor_;
  const StopToken* stop_token_ = nullptr;  // the host's; outlives the run
};

}  // namespace
}  // namespace cropnav::ros1

CROPNAV_EXPORT_PLUGIN(backend, "ros1", cropnav::ros1::Ros1Backend,
                      "real robot over ROS 1: Image topics in, Twist on /cmd_vel out, watchdog");
