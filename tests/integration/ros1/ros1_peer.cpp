// Test peer of the ros1 backend tests: a ROS node that plays the robot's side. It publishes
// camera images (a plain soil-coloured frame) at a fixed rate, records every Twist it receives
// on /cmd_vel with its arrival time, and runs a timeline relative to the first moving Twist:
// an image gap, an e-stop, then exits. Everything goes to one CSV log the test reads:
//   twist,<t_s>,<v_mps>,<omega_radps>      t_s: seconds since the first moving Twist
//   event,<name>,<t_s>                      motion, image_stop, image_resume, estop_on, ...
// With --listen it publishes nothing: it logs the Twists and the images others publish on the
// front topic, with times since its own start:
//   frame,<t_s>,<header stamp - kBagEpochS>  (bags of `cropnav run --record` are stamped
//                                            kBagEpochS + t, cropnav/ros1/bag_io.hpp)
//   twist,<t_s>,<v_mps>,<omega_radps>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Bool.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

#include "cropnav/ros1/bag_io.hpp"

namespace {

struct Options {
  std::string log_path;
  std::string front_topic = cropnav::ros1::topic::kFrontImage;
  std::string back_topic;  // empty: no back camera
  std::string encoding = "bgr8";
  int width = 160, height = 120;
  double rate_hz = 20.0;
  double gap_start_s = -1.0, gap_length_s = 0.0;      // image gap after motion
  double estop_start_s = -1.0, estop_length_s = 0.0;  // e-stop after motion
  double end_s = 5.0;                                 // exit this long after motion
  double max_wait_s = 20.0;                           // give up when nothing moves
  bool listen = false;                                // only log (see the top)
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--log")
      o.log_path = value;
    else if (key == "--front-topic")
      o.front_topic = value;
    else if (key == "--back-topic")
      o.back_topic = value;
    else if (key == "--encoding")
      o.encoding = value;
    else if (key == "--width")
      o.width = std::atoi(value.c_str());
    else if (key == "--height")
      o.height = std::atoi(value.c_str());
    else if (key == "--rate")
      o.rate_hz = std::atof(value.c_str());
    else if (key == "--gap-start")
      o.gap_start_s = std::atof(value.c_str());
    else if (key == "--gap-length")
      o.gap_length_s = std::atof(value.c_str());
    else if (key == "--estop-start")
      o.estop_start_s = std::atof(value.c_str());
    else if (key == "--estop-length")
      o.estop_length_s = std::atof(value.c_str());
    else if (key == "--end")
      o.end_s = std::atof(value.c_str());
    else if (key == "--max-wait")
      o.max_wait_s = std::atof(value.c_str());
    else if (key == "--listen")
      o.listen = value == "1";
    else
      return false;
  }
  return !o.log_path.empty() && o.width > 0 && o.height > 0 && o.rate_hz > 0.0;
}

sensor_msgs::Image soil_image(const Options& o) {
  sensor_msgs::Image m;
  m.width = o.width;
  m.height = o.height;
  m.encoding = o.encoding;
  const bool mono = o.encoding == "mono8" || o.encoding.rfind("bayer_", 0) == 0;
  const int channels = mono ? 1 : (o.encoding == "32FC1" ? 4 : 3);
  m.step = o.width * channels;
  m.data.assign(static_cast<std::size_t>(m.step) * o.height, 0);
  for (std::size_t i = 0; i + 2 < m.data.size(); i += channels) {
    if (channels == 3) {  // brown soil, no vegetation: ExG finds nothing
      const bool bgr = o.encoding == "bgr8";
      m.data[i + 0] = bgr ? 60 : 120;
      m.data[i + 1] = 80;
      m.data[i + 2] = bgr ? 120 : 60;
    } else {
      m.data[i] = 90;
    }
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr,
                 "usage: ros1_peer --log FILE [--front-topic T] [--back-topic T] "
                 "[--encoding E] [--width W --height H] [--rate HZ] [--gap-start S "
                 "--gap-length S] [--estop-start S --estop-length S] [--end S] "
                 "[--max-wait S]\n");
    return 2;
  }
  ros::init(argc, argv, "ros1_peer", ros::init_options::AnonymousName);
  ros::NodeHandle nh;
  FILE* log = std::fopen(o.log_path.c_str(), "w");
  if (log == nullptr) return 2;
  std::mutex log_mutex;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  double motion_at_s = -1.0;  // since start; -1 until the first moving Twist
  auto since_start = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto rel = [&] { return motion_at_s < 0.0 ? since_start() - 1e9 : since_start() - motion_at_s; };
  auto event = [&](const char* name) {
    std::lock_guard<std::mutex> lock(log_mutex);
    std::fprintf(log, "event,%s,%.4f\n", name, rel());
    std::fflush(log);
  };

  ros::Subscriber twist_sub = nh.subscribe<geometry_msgs::Twist>(
      cropnav::ros1::topic::kCmdVel, 100, [&](const geometry_msgs::TwistConstPtr& m) {
        std::lock_guard<std::mutex> lock(log_mutex);
        if (motion_at_s < 0.0 && (m->linear.x != 0.0 || m->angular.z != 0.0)) {
          motion_at_s = since_start();
          std::fprintf(log, "event,motion,0.0\n");
        }
        std::fprintf(log, "twist,%.4f,%.5f,%.5f\n", rel(), m->linear.x, m->angular.z);
        std::fflush(log);
      });
  if (o.listen) {
    ros::Subscriber frames = nh.subscribe<sensor_msgs::Image>(
        o.front_topic, 100, [&](const sensor_msgs::ImageConstPtr& m) {
          std::lock_guard<std::mutex> lock(log_mutex);
          std::fprintf(log, "frame,%.4f,%.6f\n", since_start(),
                       m->header.stamp.toSec() - cropnav::ros1::kBagEpochS);
          std::fflush(log);
        });
    ros::Subscriber twists = nh.subscribe<geometry_msgs::Twist>(
        cropnav::ros1::topic::kCmdVel, 100, [&](const geometry_msgs::TwistConstPtr& m) {
          std::lock_guard<std::mutex> lock(log_mutex);
          std::fprintf(log, "twist,%.4f,%.5f,%.5f\n", since_start(), m->linear.x, m->angular.z);
          std::fflush(log);
        });
    twist_sub.shutdown();
    ros::AsyncSpinner spinner(2);
    spinner.start();
    while (ros::ok() && since_start() < o.end_s) ros::WallDuration(0.01).sleep();
    spinner.stop();
    std::fclose(log);
    return 0;
  }
  ros::Publisher front = nh.advertise<sensor_msgs::Image>(o.front_topic, 2);
  ros::Publisher back;
  if (!o.back_topic.empty()) back = nh.advertise<sensor_msgs::Image>(o.back_topic, 2);
  ros::Publisher estop =
      nh.advertise<std_msgs::Bool>(cropnav::ros1::topic::kEstop, 10, /*latch=*/true);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  sensor_msgs::Image image = soil_image(o);
  bool gap_logged = false, resume_logged = false, estop_on = false, estop_off = false;
  ros::WallRate rate(o.rate_hz);
  while (ros::ok()) {
    const double t = rel();
    if (motion_at_s < 0.0 && since_start() > o.max_wait_s) {
      event("no_motion");
      break;
    }
    if (motion_at_s >= 0.0 && t > o.end_s) break;
    const bool in_gap = o.gap_start_s >= 0.0 && motion_at_s >= 0.0 && t >= o.gap_start_s &&
                        t < o.gap_start_s + o.gap_length_s;
    if (in_gap && !gap_logged) {
      event("image_stop");
      gap_logged = true;
    }
    if (!in_gap && gap_logged && !resume_logged) {
      event("image_resume");
      resume_logged = true;
    }
    if (o.estop_start_s >= 0.0 && motion_at_s >= 0.0 && !estop_on && t >= o.estop_start_s) {
      std_msgs::Bool b;
      b.data = true;
      estop.publish(b);
      event("estop_on");
      estop_on = true;
    }
    if (estop_on && !estop_off && t >= o.estop_start_s + o.estop_length_s) {
      std_msgs::Bool b;
      b.data = false;
      estop.publish(b);
      event("estop_off");
      estop_off = true;
    }
    if (!in_gap) {
      image.header.stamp = ros::Time::now();
      ++image.header.seq;
      front.publish(image);
      if (back) back.publish(image);
      std::lock_guard<std::mutex> lock(log_mutex);
      std::fprintf(log, "image,%.4f\n", rel());
      std::fflush(log);
    }
    rate.sleep();
  }
  spinner.stop();
  std::fclose(log);
  return motion_at_s >= 0.0 ? 0 : 3;
}
