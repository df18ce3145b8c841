// The ros1 backend over a real rosmaster on loopback: `cropnav drive` against the test peer
// (tests/integration/ros1/ros1_peer.cpp), which publishes images and records the Twists.
// Safety: watchdog on image loss, e-stop, zero Twist on SIGINT/SIGTERM (the host's signal,
// also while an e-stop holds the loop), master loss reported.
// Errors: a wrong encoding, a missing topic and a missing master end the run with a message
// naming the problem.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ros_test_support.hpp"

namespace cropnav::test {
namespace {

const std::string kScenario =
    std::string(CROPNAV_SOURCE_DIR) + "/tests/integration/ros1/ros1_drive.yaml";

struct Twist {
  double t_s, v_mps, omega_radps;
};
struct PeerLog {
  std::vector<Twist> twists;
  std::vector<double> images;  // publish times
  std::map<std::string, double> events;
};

PeerLog read_peer_log(const std::string& path) {
  PeerLog log;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string kind, a, b, c;
    std::getline(s, kind, ',');
    std::getline(s, a, ',');
    std::getline(s, b, ',');
    std::getline(s, c, ',');
    if (kind == "twist") log.twists.push_back({std::stod(a), std::stod(b), std::stod(c)});
    if (kind == "image") log.images.push_back(std::stod(a));
    if (kind == "event") log.events[a] = std::stod(b);
  }
  return log;
}

bool moving(const Twist& t) { return t.v_mps != 0.0 || t.omega_radps != 0.0; }

std::vector<std::string> drive_args(const std::string& out_dir,
                                    const std::vector<std::string>& sets = {}) {
  std::vector<std::string> args = {CROPNAV_BIN, "drive", kScenario, "--out", out_dir};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  return args;
}

std::vector<std::string> with_plugins(std::vector<std::string> env) {
  env.push_back(std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR);
  return env;
}

// Waits until `path` holds a line starting with `prefix` (bounded).
bool wait_for_line(const std::string& path, const std::string& prefix, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind(prefix, 0) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST_CASE("ros1 drive: watchdog, e-stop and SIGINT each give a zero Twist, motion resumes",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_safety");
  RosMaster master(dir);
  // Timeline after the first moving Twist: images stop at 1.0 s for 1.0 s, e-stop at 3.0 s for
  // 1.0 s, SIGINT to cropnav at 5.0 s; the peer listens until 6.5 s.
  Child peer(
      {CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--gap-start", "1.0", "--gap-length", "1.0",
       "--estop-start", "3.0", "--estop-length", "1.0", "--end", "6.5", "--max-wait", "25"},
      master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out"), with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(wait_for_line(dir + "/peer.csv", "event,estop_off", 30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const double sigint_after_s = read_peer_log(dir + "/peer.csv").twists.back().t_s;
  drive.signal(SIGINT);
  REQUIRE(drive.wait(5.0));
  INFO(drive.output());
  REQUIRE(peer.wait(10.0));
  const PeerLog log = read_peer_log(dir + "/peer.csv");
  REQUIRE(log.events.count("motion"));
  REQUIRE(log.events.count("image_stop"));

  // Watchdog: the last image before the gap, then a zero Twist within 0.3 s of it and no
  // motion until images return.
  const double gap_start = log.events.at("image_stop"), gap_end = log.events.at("image_resume");
  double last_image = -1.0;
  for (double t : log.images)
    if (t < gap_start) last_image = t;
  REQUIRE(last_image > 0.0);
  double first_zero = -1.0;
  for (const Twist& t : log.twists)
    if (t.t_s > last_image && !moving(t)) {
      first_zero = t.t_s;
      break;
    }
  CHECK(first_zero > last_image);
  CHECK(first_zero - last_image <= 0.3);
  for (const Twist& t : log.twists)
    if (t.t_s > last_image + 0.3 && t.t_s < gap_end) CHECK_FALSE(moving(t));
  // Resume: motion within 0.5 s of the first new image.
  bool resumed = false;
  for (const Twist& t : log.twists)
    if (t.t_s > gap_end && t.t_s < gap_end + 0.5 && moving(t)) resumed = true;
  CHECK(resumed);

  // E-stop: zero within 0.3 s of the Bool, nothing moving while engaged, motion after release.
  const double estop_on = log.events.at("estop_on"), estop_off = log.events.at("estop_off");
  bool zero_after_estop = false, moved_after_release = false;
  for (const Twist& t : log.twists) {
    if (t.t_s > estop_on && t.t_s < estop_on + 0.3 && !moving(t)) zero_after_estop = true;
    if (t.t_s > estop_on + 0.3 && t.t_s < estop_off) CHECK_FALSE(moving(t));
    if (t.t_s > estop_off && t.t_s < estop_off + 0.5 && moving(t)) moved_after_release = true;
  }
  CHECK(zero_after_estop);
  CHECK(moved_after_release);

  // SIGINT: it was moving right before, the last Twist is zero, and the run says why it ended.
  bool moving_before_sigint = false;
  for (const Twist& t : log.twists)
    if (t.t_s > estop_off + 0.5 && t.t_s <= sigint_after_s && moving(t))
      moving_before_sigint = true;
  CHECK(moving_before_sigint);
  REQUIRE_FALSE(log.twists.empty());
  CHECK_FALSE(moving(log.twists.back()));
  // The host took the signal (roscpp installed no handler of its own): exit 130 with every
  // output written.
  CHECK(drive.exit_code() == 130);
  std::ifstream events(dir + "/out/events.log");
  std::stringstream text;
  text << events.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("stop: interrupted"));
  std::ifstream metrics(dir + "/out/metrics.json");
  std::stringstream json;
  json << metrics.rdbuf();
  CHECK_THAT(json.str(), Catch::Contains("\"stop_code\": \"interrupted\"") &&
                             Catch::Contains("\"completed\": false"));
  CHECK(std::filesystem::exists(dir + "/out/trajectory.csv"));
}

namespace {

struct TickCount {
  int images = 0, twists = 0, stale_frames = 0;
};

/// `cropnav drive` beside a peer camera at 18 Hz (the scenario's control rate is 20 Hz: a
/// camera's rate is never exactly the nominal one), after the first 0.5 s of motion: images
/// published, moving Twists, and the images the loop refused as used before (metrics.json).
TickCount ticks_beside_18_hz_camera(const std::string& dir, bool tick_on_frames) {
  RosMaster master(dir);
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--rate", "18", "--end", "4.5",
              "--max-wait", "25"},
             master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out", {std::string("backend.params.tick_on_frames=") +
                                        (tick_on_frames ? "true" : "false")}),
              with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(peer.wait(40.0));
  drive.signal(SIGINT);
  REQUIRE(drive.wait(10.0));
  INFO(drive.output());
  const PeerLog log = read_peer_log(dir + "/peer.csv");
  TickCount count;
  for (double t : log.images) count.images += t > 0.5;
  for (const Twist& t : log.twists) count.twists += t.t_s > 0.5 && moving(t);
  std::ifstream metrics(dir + "/out/metrics.json");
  std::stringstream json;
  json << metrics.rdbuf();
  const std::string text = json.str();
  const std::size_t at = text.find("\"stale_frames\": ");
  if (at != std::string::npos) count.stale_frames = std::stoi(text.substr(at + 16));
  return count;
}

}  // namespace

// On the wall clock beside a camera the tick-to-image phase drifts: some images are used by
// two ticks (the second undone as stale), others by none, and each such tick moves the
// rate-limited ω by a step from the run on the same images (the recorded-run drive test
// passed 2 of 5 times with the s_curve headland). Frame-synchronous ticks use each image once
// (counted by the loop, so a loaded machine that delays the peer or the drive does not matter).
TEST_CASE("ros1 drive: each control tick runs on one new image even off the nominal rate",
          "[ros1][integration][timing]") {
  const TickCount frames = ticks_beside_18_hz_camera(scratch_dir("ros1_tick_frames"), true);
  INFO("tick_on_frames: " << frames.images << " images, " << frames.twists << " Twists, "
                          << frames.stale_frames << " images used twice");
  CHECK(frames.images >= 60);
  CHECK(frames.stale_frames <= 1);
  CHECK(frames.twists <= frames.images + 3);
  // The clock at 20 Hz against 18 Hz images: two images a second are used twice.
  const TickCount clock = ticks_beside_18_hz_camera(scratch_dir("ros1_tick_clock"), false);
  INFO("clock: " << clock.images << " images, " << clock.twists << " Twists, " << clock.stale_frames
                 << " images used twice");
  CHECK(clock.stale_frames >= 4);
}

TEST_CASE("ros1 drive: SIGTERM while the e-stop holds the robot ends the run promptly",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_sigterm_estop");
  RosMaster master(dir);
  // The e-stop engages 1 s after the first moving Twist and stays engaged: the loop waits in
  // grab() for its release, and only the host's stop request gets it out.
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--estop-start", "1.0",
              "--estop-length", "60", "--end", "30", "--max-wait", "25"},
             master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out"), with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(wait_for_line(dir + "/peer.csv", "event,estop_on", 30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  drive.signal(SIGTERM);
  REQUIRE(drive.wait(3.0));
  INFO(drive.output());
  CHECK(drive.exit_code() == 143);
  std::ifstream events(dir + "/out/events.log");
  std::stringstream text;
  text << events.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("stop: interrupted"));
  peer.signal(SIGTERM);
  peer.wait(5.0);
  const PeerLog log = read_peer_log(dir + "/peer.csv");
  REQUIRE_FALSE(log.twists.empty());
  CHECK_FALSE(moving(log.twists.back()));
}

TEST_CASE("ros1 drive: SIGINT while waiting for the first image ends the run as interrupted",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_sigint_startup");
  RosMaster master(dir);  // no peer: nobody publishes images
  Child drive(drive_args(dir + "/out", {"backend.params.startup_timeout_s=60"}),
              with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(wait_for_line(dir + "/out/config.yaml", "backend:", 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  drive.signal(SIGINT);
  REQUIRE(drive.wait(3.0));
  INFO(drive.output());
  CHECK(drive.exit_code() == 130);
  std::ifstream events(dir + "/out/events.log");
  std::stringstream text;
  text << events.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("stop: interrupted"));
}

TEST_CASE("ros1 drive: an unsupported image encoding is refused with a clear error",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_encoding");
  RosMaster master(dir);
  Child peer(
      {CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--encoding", "32FC1", "--max-wait", "4"},
      master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out"), with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(drive.wait(20.0));
  const std::string out = drive.output();
  INFO(out);
  CHECK(drive.exit_code() == 1);
  CHECK_THAT(out, Catch::Contains("/front/image_raw") &&
                      Catch::Contains("encoding '32FC1' is not supported") &&
                      Catch::Contains("bgr8"));
  // It never moved.
  peer.wait(10.0);
  for (const Twist& t : read_peer_log(dir + "/peer.csv").twists) CHECK_FALSE(moving(t));
}

TEST_CASE("ros1 drive: bayer images are accepted (demosaiced) and drive the robot",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_bayer");
  RosMaster master(dir);
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--encoding", "bayer_rggb8", "--end",
              "0.5", "--max-wait", "20"},
             master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out"), with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(peer.wait(30.0));
  INFO(drive.output());
  CHECK(peer.exit_code() == 0);  // 0: it saw a moving Twist
}

TEST_CASE("ros1 drive: a missing image topic is a clear error naming the topic",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_missing_topic");
  RosMaster master(dir);
  // Images on a topic the scenario does not use.
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--front-topic",
              "/camera/color/image_raw", "--max-wait", "8"},
             master.env(), dir + "/peer.log");
  REQUIRE(wait_for_line(dir + "/peer.csv", "image,", 20.0));  // advertised and publishing
  Child drive(drive_args(dir + "/out", {"backend.params.startup_timeout_s=1.5"}),
              with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(drive.wait(20.0));
  const std::string out = drive.output();
  INFO(out);
  CHECK(drive.exit_code() == 1);
  CHECK_THAT(out, Catch::Contains("no image on /front/image_raw within 1.5 s") &&
                      Catch::Contains("/camera/color/image_raw"));
}

TEST_CASE("ros1 drive: no ROS master is reported, not a hang", "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_no_master");
  const int port = free_loopback_port();  // nothing listens there
  Child drive(drive_args(dir + "/out",
                         {"backend.params.master_timeout_s=0.5",
                          "backend.params.master_uri=http://127.0.0.1:" + std::to_string(port)}),
              with_plugins({"ROS_HOME=" + dir, "ROS_IP=127.0.0.1"}), dir + "/drive.log");
  REQUIRE(drive.wait(15.0));
  const std::string out = drive.output();
  INFO(out);
  CHECK(drive.exit_code() == 1);
  CHECK_THAT(out, Catch::Contains("no ROS master at http://127.0.0.1:" + std::to_string(port)));
}

TEST_CASE("ros1 drive: losing the master mid-run stops the run with a zero Twist",
          "[ros1][integration]") {
  const std::string dir = scratch_dir("ros1_master_lost");
  RosMaster master(dir);
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--end", "4.0", "--max-wait", "25"},
             master.env(), dir + "/peer.log");
  Child drive(drive_args(dir + "/out"), with_plugins(master.env()), dir + "/drive.log");
  REQUIRE(wait_for_line(dir + "/peer.csv", "event,motion", 30.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  master.kill();
  REQUIRE(drive.wait(6.0));  // master_lost_timeout_s 1 s + shutdown
  INFO(drive.output());
  CHECK(drive.exit_code() == 1);
  peer.wait(10.0);
  const PeerLog log = read_peer_log(dir + "/peer.csv");
  REQUIRE_FALSE(log.twists.empty());
  CHECK_FALSE(moving(log.twists.back()));
  std::ifstream events(dir + "/out/events.log");
  std::stringstream text;
  text << events.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains("lost the ROS master"));
}

}  // namespace cropnav::test
