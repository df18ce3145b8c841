// The ros1 and bag backend plugins load through the host and declare their parameters;
// configure() refuses bad values before anything touches ROS. A bag written by the recorder
// plays through the bag backend on the defaults both backends share (no master needed).
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>

#include "cropnav/core/host.hpp"
#include "cropnav/ros1/bag_io.hpp"
#include "cropnav/ros1/bag_recorder.hpp"

using namespace cropnav;

namespace {
const ParamSpec* find(const ParamSpecs& specs, const std::string& name) {
  const auto it =
      std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == name; });
  return it == specs.end() ? nullptr : &*it;
}
}  // namespace

TEST_CASE("the ros1 backend declares its topics and safety timeouts", "[ros1]") {
  const PluginHost host({CROPNAV_PLUGIN_DIR});
  const auto backend = host.create_backend("ros1");
  const ParamSpecs specs = backend->parameters();
  const ParamSpec* timeout = find(specs, "image_timeout_s");
  REQUIRE(timeout != nullptr);
  CHECK(std::get<double>(*timeout->default_value) == 0.25);
  for (const char* name : {"front_topic", "back_topic", "cmd_vel_topic", "estop_topic",
                           "front_camera_info_topic", "startup_timeout_s", "master_timeout_s"}) {
    CHECK(find(specs, name) != nullptr);
  }
  CHECK(std::get<std::string>(*find(specs, "front_topic")->default_value) == "/front/image_raw");
  CHECK(std::get<std::string>(*find(specs, "cmd_vel_topic")->default_value) == "/cmd_vel");

  ParamSet params = defaults_of(specs);
  backend->configure(params);  // defaults are valid and need no master
  params.set("front_topic", std::string(""));
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("topics must not be empty"));
  params = defaults_of(specs);
  params.set("node_name", std::string("a/b"));
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("node_name 'a/b'"));
}

TEST_CASE("the bag backend needs a file", "[ros1]") {
  const PluginHost host({CROPNAV_PLUGIN_DIR});
  const auto backend = host.create_backend("bag");
  ParamSet params = defaults_of(backend->parameters());
  CHECK_THROWS_WITH(backend->configure(params), Catch::Contains("file"));
}

namespace {

// A robot with 4 x 3 px cameras, so the test bag stays tiny.
class TinyRobot final : public Robot {
 public:
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  RobotDescription describe() const override {
    RobotDescription d;
    for (CameraSetup* camera : {&d.front_camera, &d.back_camera}) {
      camera->intrinsics = CameraIntrinsics{4, 3, 3.0, 3.0, 1.5, 1.0};
    }
    return d;
  }
  WheelCommand mix(const VelocityCommand&) const override { return {}; }
};

// Two cameras of one grey level per camera.
class GreyBackend final : public Backend {
 public:
  GreyBackend() {
    for (int i = 0; i < 2; ++i) {
      images_[i].width = 4;
      images_[i].height = 3;
      images_[i].format = PixelFormat::kBgr8;
      images_[i].pixels.assign(4 * 3 * 3, static_cast<std::uint8_t>(60 + 100 * i));
    }
  }
  ParamSpecs parameters() const override { return {}; }
  void configure(const ParamSet&) override {}
  void start(const Robot&, const ParamSet&, std::uint64_t) override {}
  double now_s() const override { return 0.0; }
  bool grab(CameraId camera, ImageView& frame) override {
    frame = images_[static_cast<int>(camera)].view();
    return true;
  }
  void command(const VelocityCommand&) override {}
  bool step(double) override { return true; }

 private:
  Image images_[2];
};

std::string default_of(const ParamSpecs& specs, const std::string& name) {
  const ParamSpec* spec = find(specs, name);
  REQUIRE(spec != nullptr);
  return std::get<std::string>(*spec->default_value);
}

}  // namespace

// The topic names and the epoch live in bag_io.hpp once; this checks the three users agree on
// the real thing: a bag written by the recorder, its topic names next to both backends'
// defaults, and its clock as the bag backend plays it.
TEST_CASE("the recorder, the bag backend and the ros1 backend share topics and the epoch",
          "[ros1][bag]") {
  const PluginHost host({CROPNAV_PLUGIN_DIR});
  const ParamSpecs ros1_specs = host.create_backend("ros1")->parameters();
  const auto bag_backend = host.create_backend("bag");
  const ParamSpecs bag_specs = bag_backend->parameters();

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("cropnav_topics_" + std::to_string(::getpid()) + ".bag"))
                               .string();
  const TinyRobot robot;
  GreyBackend grey;
  const std::vector<double> ticks_s = {0.0, 0.05, 0.1};
  {
    ros1::BagRecorder recorder(ros1::open_bag_writer(path), path, "run: {}\n", robot.describe());
    NavigationOutput output;
    output.state = NavState::kFollowRow;
    for (double t_s : ticks_s) {
      TickView tick;
      tick.t_s = t_s;
      tick.output = &output;
      tick.command = VelocityCommand{0.5, t_s};
      tick.backend = &grey;
      recorder.on_tick(tick);
    }
    recorder.close();
  }

  const ros1::BagSummary summary = ros1::read_bag_summary(path);
  CHECK(summary.recorded_run);
  CHECK(summary.start_s == Approx(ros1::kBagEpochS).margin(1e-6));
  std::map<std::string, std::size_t> counts;
  for (const auto& t : summary.topics) counts[t.name] = t.messages;
  // What the recorder wrote is what both backends listen to by default.
  for (const char* name :
       {"front_topic", "back_topic", "front_camera_info_topic", "back_camera_info_topic"}) {
    const std::string topic = default_of(ros1_specs, name);
    CHECK(default_of(bag_specs, name) == topic);
    CHECK(counts[topic] == ticks_s.size());
  }
  CHECK(default_of(ros1_specs, "cmd_vel_topic") == ros1::topic::kCmdVel);
  CHECK(counts.count(ros1::topic::kCmdVel) == 0);  // a recording never drives a robot
  CHECK(counts[ros1::topic::kRecordedCmdVel] == ticks_s.size());

  // The bag backend plays it on the run's own clock.
  ParamSet params = defaults_of(bag_specs);
  params.set("file", path);
  bag_backend->configure(params);
  bag_backend->start(robot, ParamSet{}, 0);
  std::vector<double> played_s;
  do {
    played_s.push_back(bag_backend->now_s());
    for (CameraId camera : {CameraId::kFront, CameraId::kBack}) {
      ImageView frame;
      REQUIRE(bag_backend->grab(camera, frame));
      CHECK(frame.width == 4);
      CHECK(frame.data[0] == (camera == CameraId::kFront ? 60 : 160));
    }
  } while (bag_backend->step(0.05));
  CHECK(bag_backend->why() == "end of the bag");
  CHECK(played_s == ticks_s);
  bag_backend->stop();

  const ros1::RecordedCommands commands = ros1::read_recorded_commands(path, summary);
  CHECK(commands.topic == ros1::topic::kRecordedCmdVel);
  REQUIRE(commands.by_stamp_us.size() == ticks_s.size());
  CHECK(commands.by_stamp_us.at(ros1::stamp_us(0.1)).omega_radps == Approx(0.1));
  std::filesystem::remove(path);
}
