// Recording and replay: `cropnav run --record` on the tiny simulated field, then
//  - the bag holds both camera streams, commands, ground truth, state and scenario;
//  - `cropnav replay` reproduces the recorded commands exactly (same plugins, same images);
//  - its images played over a real rosmaster (`rosbag play`) into `cropnav drive` give Twists
//    that match the simulated run's commands (tolerance below).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "cropnav/ros1/bag_io.hpp"
#include "files.hpp"
#include "ros_test_support.hpp"

namespace cropnav::test {
namespace {

const std::string kTiny = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
  return cells;
}

struct SimCommand {
  double t_s, v_mps, omega_radps;
};

/// trajectory.csv of a run: t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,state,...
std::vector<SimCommand> read_commands(const std::string& csv_path) {
  std::vector<SimCommand> out;
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto c = split(line);
    if (c.size() >= 7 && c[6] != "done")
      out.push_back({std::stod(c[0]), std::stod(c[4]), std::stod(c[5])});
  }
  return out;
}

/// A short simulated run on the tiny field, recorded. Low resolution keeps it fast.
std::string record_tiny_run(const std::string& dir, double seconds) {
  const std::string bag = dir + "/run.bag";
  Child run({CROPNAV_BIN, "run", kTiny, "--set", "robot.params.front_camera.width_px=320", "--set",
             "robot.params.front_camera.height_px=240", "--set",
             "run.max_sim_time_s=" + std::to_string(seconds), "--out", dir + "/sim", "--record",
             bag, "--quiet"},
            {std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR}, dir + "/run.log");
  REQUIRE(run.wait(120.0));
  INFO(run.output());
  REQUIRE(run.exit_code() == 1);  // stopped by the time limit, field not done
  REQUIRE(std::filesystem::exists(bag));
  return bag;
}

}  // namespace

TEST_CASE("run --record writes cameras, commands, ground truth, state and scenario",
          "[ros1][integration][bag]") {
  const std::string dir = scratch_dir("ros1_record");
  const std::string bag = record_tiny_run(dir, 3.0);
  Child info({"rosbag", "info", bag}, {"ROS_HOME=" + dir}, dir + "/info.log");
  REQUIRE(info.wait(30.0));
  const std::string text = info.output();
  INFO(text);
  // One message per control tick (3 s at 20 Hz, both cameras every tick).
  const std::size_t ticks = read_commands(dir + "/sim/trajectory.csv").size();
  CHECK(ticks >= 60);
  const std::string count = "\\s+" + std::to_string(ticks) + " msgs";
  using namespace ros1::topic;
  for (const char* topic : {kFrontImage, kBackImage, kFrontCameraInfo, kBackCameraInfo,
                            kRecordedCmdVel, kGroundTruthOdom, kState}) {
    CHECK_THAT(text, Catch::Matches("[\\s\\S]*" + std::string(topic) + count + "[\\s\\S]*"));
  }
  CHECK_THAT(text, Catch::Matches("[\\s\\S]*/cropnav/scenario\\s+1 msg[\\s\\S]*"));
  CHECK_THAT(text, Catch::Contains("sensor_msgs/Image") && Catch::Contains("nav_msgs/Odometry") &&
                       Catch::Contains("geometry_msgs/Twist"));
  // Playing a recording must never drive a robot: no /cmd_vel in the bag.
  CHECK_THAT(text, !Catch::Contains(" /cmd_vel "));
}

TEST_CASE("replay of a recorded run reproduces its commands", "[ros1][integration][bag]") {
  const std::string dir = scratch_dir("ros1_replay");
  const std::string bag = record_tiny_run(dir, 12.0);
  Child replay({CROPNAV_BIN, "replay", bag, "--out", dir + "/replay", "--max-omega-diff", "1e-6"},
               {std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR}, dir + "/replay.log");
  REQUIRE(replay.wait(120.0));
  const std::string out = replay.output();
  INFO(out);
  CHECK(replay.exit_code() == 0);
  const std::size_t ticks = read_commands(dir + "/sim/trajectory.csv").size();
  CHECK_THAT(out, Catch::Contains("compared with /cropnav/cmd_vel on " + std::to_string(ticks) +
                                  " ticks"));
  // The same navigation events at the same times.
  auto events = [](const std::string& path) {
    std::vector<std::string> lines;
    std::stringstream s(slurp(path));
    for (std::string line; std::getline(s, line);)
      if (line.rfind("t=", 0) == 0 && line.find(" stop: ") == std::string::npos)
        lines.push_back(line);
    return lines;
  };
  const auto recorded = events(dir + "/sim/events.log");
  CHECK(recorded.size() >= 2);  // entered and left the first row
  CHECK(events(dir + "/replay/events.log") == recorded);

  // A missing bag is a bad input (exit 2), and the error names the file.
  Child missing({CROPNAV_BIN, "replay", dir + "/no_such.bag", "--out", dir + "/r2"},
                {std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR}, dir + "/r2.log");
  REQUIRE(missing.wait(30.0));
  CHECK(missing.exit_code() == 2);
  CHECK_THAT(missing.output(), Catch::Contains("no_such.bag: can not open the bag"));
}

// The bag's camera topics over a real rosmaster into `cropnav drive` (the ros1 backend, the
// recorded run's own scenario). Drive runs on wall-clock time, so the image a tick uses can be
// one or two frames off the simulated tick: each Twist is compared with the simulated commands
// of the frames received just before it (the newest and up to 3 ticks older).
// Tolerance: 90 % of the Twists within 0.02 rad/s and 0.05 m/s (one acceleration step of the
// Husky, 1 m/s² over 50 ms, when the drive's speed ramp runs a tick ahead or behind), none off
// by more than 0.2 rad/s.
TEST_CASE("a recorded run played into cropnav drive gives the simulated commands",
          "[ros1][integration][bag]") {
  const std::string dir = scratch_dir("ros1_record_drive");
  const std::string bag = record_tiny_run(dir, 12.0);
  const std::vector<SimCommand> sim = read_commands(dir + "/sim/trajectory.csv");
  REQUIRE(sim.size() >= 200);

  RosMaster master(dir);
  Child peer({CROPNAV_ROS1_PEER, "--log", dir + "/peer.csv", "--listen", "1", "--end", "60"},
             master.env(), dir + "/peer.log");
  // When the bag ends the images stop: image_lost_timeout_s ends the drive 1 s later.
  Child drive(
      {CROPNAV_BIN, "drive", dir + "/sim/config.yaml", "--out", dir + "/drive", "--set",
       "backend.params.startup_timeout_s=30", "--set", "backend.params.image_lost_timeout_s=1.0",
       // The recorded run's 12 s limit stopped the drive as the bag ended: its zero command came
       // within 0.1 s of the last frame and was compared with the run's last (turning) command.
       "--set", "run.max_sim_time_s=60"},
      [&] {
        auto env = master.env();
        env.push_back(std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR);
        return env;
      }(),
      dir + "/drive.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child play({"rosbag", "play", "-q", "--delay=1", bag, "--topics", "/front/image_raw",
              "/back/image_raw", "/front/camera_info", "/back/camera_info"},
             master.env(), dir + "/play.log");
  REQUIRE(play.wait(60.0));
  INFO(play.output());
  REQUIRE(play.exit_code() == 0);
  REQUIRE(drive.wait(20.0));
  INFO(drive.output());
  peer.signal(SIGTERM);
  peer.wait(5.0);

  // Peer log: frames (arrival, simulated stamp) and Twists (arrival).
  std::vector<std::pair<double, double>> frames;
  std::vector<SimCommand> twists;
  {
    std::ifstream in(dir + "/peer.csv");
    std::string line;
    while (std::getline(in, line)) {
      const auto c = split(line);
      if (c.size() == 3 && c[0] == "frame") frames.push_back({std::stod(c[1]), std::stod(c[2])});
      if (c.size() == 4 && c[0] == "twist")
        twists.push_back({std::stod(c[1]), std::stod(c[2]), std::stod(c[3])});
    }
  }
  REQUIRE(frames.size() >= 200);
  int compared = 0, close = 0;
  double worst_omega = 0.0;
  for (const SimCommand& t : twists) {
    // Only Twists computed from the bag's images: after the first frame, before the last + 0.1 s.
    if (t.t_s <= frames.front().first + 0.05 || t.t_s > frames.back().first + 0.1) continue;
    double newest_stamp = -1.0;
    for (const auto& [arrival, stamp] : frames)
      if (arrival <= t.t_s) newest_stamp = stamp;
    double best_omega = 1e9, best_v = 1e9;
    for (const SimCommand& s : sim) {
      if (s.t_s > newest_stamp + 1e-3 || s.t_s < newest_stamp - 0.151) continue;
      const double domega = std::abs(s.omega_radps - t.omega_radps);
      const double dv = std::abs(s.v_mps - t.v_mps);
      // The closest simulated command, v and omega weighted by their tolerances.
      if (std::max(domega / 0.02, dv / 0.05) < std::max(best_omega / 0.02, best_v / 0.05)) {
        best_omega = domega;
        best_v = dv;
      }
    }
    if (best_omega > 1e8) continue;
    ++compared;
    worst_omega = std::max(worst_omega, best_omega);
    if (best_omega <= 0.02 && best_v <= 0.05) ++close;
  }
  INFO("compared " << compared << " Twists, " << close << " within tolerance, worst |domega| "
                   << worst_omega);
  CHECK(compared >= 150);
  CHECK(close >= 0.9 * compared);
  CHECK(worst_omega <= 0.2);
  // The same navigation: the drive also followed the row and left it.
  CHECK_THAT(slurp(dir + "/drive/events.log"), Catch::Contains("follow_row -> exit_row"));
}

}  // namespace cropnav::test
