// The ROS-free bag parts of plugins/ros1: the run clock of bag stamps, the recorder observer
// (what it writes per tick, through an in-memory writer) and replay's in-memory comparison of
// replayed with recorded commands.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "cropnav/core/trajectory.hpp"
#include "cropnav/ros1/bag_io.hpp"
#include "cropnav/ros1/bag_recorder.hpp"

using namespace cropnav;
using namespace cropnav::ros1;

namespace {

struct Written {
  std::string kind, topic, frame_id, text;
  double stamp_s = 0.0;
  int width = 0;
  VelocityCommand twist{};
  double v_mps = 0.0, omega_radps = 0.0;
};
Written entry(const char* kind, const std::string& topic, const std::string& frame_id,
              const std::string& text, double stamp_s, int width = 0) {
  Written w;
  w.kind = kind;
  w.topic = topic;
  w.frame_id = frame_id;
  w.text = text;
  w.stamp_s = stamp_s;
  w.width = width;
  return w;
}

// Keeps every write in memory, in order.
class MemoryWriter final : public BagWriter {
 public:
  explicit MemoryWriter(std::vector<Written>& log) : log_(log) {}
  void write_image(const std::string& topic, const std::string& frame_id, const ImageView& image,
                   double stamp_s) override {
    check_open();
    log_.push_back(entry("image", topic, frame_id, "", stamp_s, image.width));
  }
  void write_camera_info(const std::string& topic, const std::string& frame_id,
                         const CameraIntrinsics& intrinsics, double stamp_s) override {
    check_open();
    log_.push_back(entry("info", topic, frame_id, "", stamp_s, intrinsics.width_px));
  }
  void write_twist(const std::string& topic, const VelocityCommand& command,
                   double stamp_s) override {
    check_open();
    Written w = entry("twist", topic, "", "", stamp_s);
    w.twist = command;
    log_.push_back(w);
  }
  void write_odometry(const std::string& topic, const Pose3& /*pose*/, double v_mps,
                      double omega_radps, double stamp_s) override {
    check_open();
    Written w = entry("odom", topic, "", "", stamp_s);
    w.v_mps = v_mps;
    w.omega_radps = omega_radps;
    log_.push_back(w);
  }
  void write_string(const std::string& topic, const std::string& text, double stamp_s) override {
    check_open();
    log_.push_back(entry("string", topic, "", text, stamp_s));
  }
  void close() override { open_ = false; }

 private:
  void check_open() const {
    if (!open_) throw BagError("memory: closed");
  }
  std::vector<Written>& log_;
  bool open_ = true;
};

// A backend with two fixed camera images and a true pose that moves 5 cm per tick.
class StillBackend final : public Backend {
 public:
  StillBackend() {
    for (Image& image : images_) {
      image.width = 4;
      image.height = 3;
      image.format = PixelFormat::kRgb8;
      image.pixels.assign(4 * 3 * 3, 100);
    }
  }
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void start(const Robot&, const ParamSet&, std::uint64_t) override {}
  double now_s() const override { return 0.0; }
  bool grab(CameraId camera, ImageView& frame) override {
    ++grabs[static_cast<int>(camera)];
    frame = images_[static_cast<int>(camera)].view();
    return true;
  }
  void command(const VelocityCommand&) override {}
  bool step(double) override { return true; }
  bool true_pose(Pose3& pose) const override {
    pose = Pose3{};
    pose.x_m = x_m;
    return true;
  }
  int grabs[2] = {0, 0};
  double x_m = 0.0;

 private:
  Image images_[2];
};

std::vector<Written> on_topic(const std::vector<Written>& log, const std::string& topic) {
  std::vector<Written> out;
  for (const Written& w : log)
    if (w.topic == topic) out.push_back(w);
  return out;
}

TrajectorySample sample(double t_s, double v_mps, double omega_radps,
                        NavState state = NavState::kFollowRow) {
  TrajectorySample s;
  s.t_s = t_s;
  s.v_mps = v_mps;
  s.omega_radps = omega_radps;
  s.state = state;
  return s;
}

}  // namespace

TEST_CASE("a recorded run's stamps come back exactly through the bag epoch", "[ros1][bag]") {
  for (double t_s : {0.0, 0.05, 12.35, 299.95, 3600.0 + 1e-6}) {
    const double bag_s = bag_time_of(t_s);
    CHECK(bag_s >= kBagEpochS);
    CHECK(run_time_of(bag_s, run_clock_origin(true, 123.0)) == Approx(t_s).margin(1e-12));
    CHECK(stamp_us(run_time_of(bag_s, kBagEpochS)) == std::llround(t_s * 1e6));
  }
  // Bags of a real drive count from their first message.
  CHECK(run_clock_origin(false, 1700000000.5) == 1700000000.5);
  CHECK(run_time_of(1700000001.75, run_clock_origin(false, 1700000000.5)) == 1.25);
}

TEST_CASE("the recorder writes both cameras, the command, odometry and state per tick",
          "[ros1][bag]") {
  std::vector<Written> log;
  RobotDescription robot;
  robot.front_camera.intrinsics.width_px = 4;
  robot.back_camera.intrinsics.width_px = 4;
  BagRecorder recorder(std::make_unique<MemoryWriter>(log), "mem.bag", "robot: {}\n", robot);
  REQUIRE(log.size() == 1);
  CHECK(log[0].topic == topic::kScenario);
  CHECK(log[0].text == "robot: {}\n");
  CHECK(recorder.wants_frames());

  StillBackend backend;
  NavigationOutput output;
  output.state = NavState::kFollowRow;
  for (int tick = 0; tick < 3; ++tick) {
    const double t_s = 0.05 * tick;
    // The loop grabbed only the front camera: the recorder grabs the back one itself.
    ImageView front;
    backend.grab(CameraId::kFront, front);
    recorder.on_frame(CameraId::kFront, front, Detections{});
    backend.x_m = 0.025 * tick;  // 0.5 m/s
    TickView view;
    view.t_s = t_s;
    view.output = &output;
    view.command = VelocityCommand{0.5, -0.1 * tick};
    view.backend = &backend;
    recorder.on_tick(view);
  }
  CHECK(backend.grabs[0] == 3);  // never grabbed again by the recorder
  CHECK(backend.grabs[1] == 3);
  CHECK(recorder.ticks() == 3);

  for (CameraId camera : {CameraId::kFront, CameraId::kBack}) {
    const auto images = on_topic(log, image_topic(camera));
    REQUIRE(images.size() == 3);
    CHECK(images[2].stamp_s == Approx(0.10));
    CHECK(images[0].frame_id == optical_frame(camera));
    CHECK(on_topic(log, camera_info_topic(camera)).size() == 3);
  }
  // Commands go to the recorded-command topic, never to the one a robot listens to.
  const auto twists = on_topic(log, topic::kRecordedCmdVel);
  REQUIRE(twists.size() == 3);
  CHECK(twists[2].twist.omega_radps == Approx(-0.2));
  CHECK(on_topic(log, topic::kCmdVel).empty());
  const auto odom = on_topic(log, topic::kGroundTruthOdom);
  REQUIRE(odom.size() == 3);
  CHECK(odom[0].v_mps == 0.0);  // no earlier pose
  CHECK(odom[2].v_mps == Approx(0.5));
  const auto state = on_topic(log, topic::kState);
  REQUIRE(state.size() == 3);
  CHECK(state[1].text.rfind("t=0.050 state=follow_row camera=front v=0.5000 omega=-0.1000", 0) ==
        0);

  // The final done tick commands nothing: nothing more is written for it.
  const std::size_t before = log.size();
  output.state = NavState::kDone;
  TickView done;
  done.t_s = 0.15;
  done.output = &output;
  done.backend = &backend;
  recorder.on_tick(done);
  CHECK(log.size() == before);
  CHECK(recorder.ticks() == 3);

  recorder.on_stop(StopReason{StopCode::kFieldDone, "field done"});
  CHECK_FALSE(recorder.wants_frames());
  CHECK_THROWS_AS(recorder.on_tick(done), BagError);
}

TEST_CASE("replay's comparison finds a changed command and skips the done sample",
          "[ros1][bag][replay]") {
  RecordedCommands recorded;
  recorded.topic = topic::kRecordedCmdVel;
  RunRecord replayed;
  for (int tick = 0; tick < 5; ++tick) {
    const double t_s = 0.05 * tick;
    recorded.by_stamp_us[stamp_us(t_s)] = VelocityCommand{0.5, 0.01 * tick};
    replayed.samples.push_back(sample(t_s, 0.5, 0.01 * tick));
  }
  replayed.samples.push_back(sample(0.25, 0.0, 0.0, NavState::kDone));

  CommandComparison same = compare_commands(recorded, replayed);
  CHECK(same.topic == topic::kRecordedCmdVel);
  CHECK(same.ticks == 5);
  CHECK(same.unmatched == 0);
  CHECK(same.max_domega_radps == 0.0);
  CHECK(same.max_dv_mps == 0.0);

  replayed.samples[3].omega_radps += 2e-6;
  replayed.samples[1].v_mps = 0.4;
  const CommandComparison changed = compare_commands(recorded, replayed);
  CHECK(changed.ticks == 5);
  CHECK(changed.max_domega_radps == Approx(2e-6).margin(1e-12));
  CHECK(changed.max_domega_radps > 1e-6);  // what `replay --max-omega-diff 1e-6` rejects
  CHECK(changed.worst_domega_t_s == Approx(0.15));
  CHECK(changed.max_dv_mps == Approx(0.1));

  // A non-finite replayed command is the worst difference, never a pass.
  replayed.samples[2].omega_radps = std::nan("");
  CHECK(std::isinf(compare_commands(recorded, replayed).max_domega_radps));

  // Ticks the bag has no command for are counted, not compared.
  replayed.samples.push_back(sample(0.275, 0.5, 9.0));
  CHECK(compare_commands(recorded, replayed).unmatched == 1);
}

TEST_CASE("replay compares with the recorded-command topic first, then /cmd_vel",
          "[ros1][bag][replay]") {
  BagSummary summary;
  CHECK(recorded_command_topic(summary).empty());
  summary.topics.push_back({topic::kCmdVel, "geometry_msgs/Twist", 10});
  CHECK(recorded_command_topic(summary) == topic::kCmdVel);
  summary.topics.push_back({topic::kRecordedCmdVel, "std_msgs/String", 10});
  CHECK(recorded_command_topic(summary) == topic::kCmdVel);  // not a Twist
  summary.topics.back().datatype = "geometry_msgs/Twist";
  CHECK(recorded_command_topic(summary) == topic::kRecordedCmdVel);
}
