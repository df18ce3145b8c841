// The sim backend through its plugin interface: determinism, terrain, drive response.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "sim_rig.hpp"

using namespace cropnav;
using cropnav::test::SimRig;

namespace {

// Drives a fixed command sequence and records the full pose after every 50 ms tick.
std::vector<Pose3> drive_trace(const std::string& robot, const std::vector<std::string>& world,
                               std::uint64_t seed, double duration_s) {
  SimRig rig(robot, world, seed);
  std::vector<Pose3> trace;
  const double dt = 0.05;
  for (int k = 0; k * dt < duration_s; ++k) {
    const double t = k * dt;
    rig.backend->command(VelocityCommand{0.5, 0.4 * std::sin(1.3 * t)});
    REQUIRE(rig.backend->step(dt));
    Pose3 p;
    REQUIRE(rig.backend->true_pose(p));
    trace.push_back(p);
  }
  return trace;
}

bool identical(const std::vector<Pose3>& a, const std::vector<Pose3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Pose3 &p = a[k], &q = b[k];
    if (p.x_m != q.x_m || p.y_m != q.y_m || p.z_m != q.z_m || p.roll_rad != q.roll_rad ||
        p.pitch_rad != q.pitch_rad || p.yaw_rad != q.yaw_rad) {
      return false;
    }
  }
  return true;
}

struct Attitude {
  double roll_std_rad = 0.0, pitch_std_rad = 0.0, max_abs_rad = 0.0;
};

Attitude attitude_stats(const std::vector<Pose3>& trace) {
  double sr = 0, sp = 0, sr2 = 0, sp2 = 0;
  Attitude a;
  for (const Pose3& p : trace) {
    sr += p.roll_rad;
    sp += p.pitch_rad;
    sr2 += p.roll_rad * p.roll_rad;
    sp2 += p.pitch_rad * p.pitch_rad;
    a.max_abs_rad = std::max({a.max_abs_rad, std::fabs(p.roll_rad), std::fabs(p.pitch_rad)});
  }
  const double n = static_cast<double>(trace.size());
  a.roll_std_rad = std::sqrt(std::max(0.0, sr2 / n - (sr / n) * (sr / n)));
  a.pitch_std_rad = std::sqrt(std::max(0.0, sp2 / n - (sp / n) * (sp / n)));
  return a;
}

const std::vector<std::string> kRoughWorld = {"field.rows=3",
                                              "field.row_length_m=4",
                                              "terrain.margin_m=2",
                                              "terrain.resolution_m=0.05",
                                              "terrain.amplitude_m=0.04",
                                              "terrain.correlation_length_m=0.8"};

}  // namespace

TEST_CASE("same seed gives a bit-identical pose trace, another seed differs", "[sim]") {
  const auto a = drive_trace("husky", kRoughWorld, 7, 3.0);
  const auto b = drive_trace("husky", kRoughWorld, 7, 3.0);
  const auto c = drive_trace("husky", kRoughWorld, 8, 3.0);
  CHECK(identical(a, b));
  CHECK_FALSE(identical(a, c));
  // Not trivially identical: the robot moved.
  CHECK(std::hypot(a.back().x_m - a.front().x_m, a.back().y_m - a.front().y_m) > 1.0);
}

TEST_CASE("rough terrain makes the chassis pitch and roll, flat terrain does not", "[sim]") {
  for (const char* robot : {"husky", "bonnbot"}) {
    INFO("robot " << robot);
    const Attitude rough = attitude_stats(drive_trace(robot, kRoughWorld, 3, 3.0));
    const Attitude flat = attitude_stats(drive_trace(robot, cropnav::test::tiny_world(), 3, 3.0));
    INFO("rough roll/pitch std " << rough.roll_std_rad << " " << rough.pitch_std_rad
                                 << ", flat max " << flat.max_abs_rad);
    CHECK(rough.roll_std_rad > 0.005);
    CHECK(rough.pitch_std_rad > 0.005);
    CHECK(flat.max_abs_rad < 0.2 * M_PI / 180.0);
  }
}

TEST_CASE("plants are visual only unless plants.collide is set", "[sim]") {
  // Left wheels run along the row: with colliding plants the chassis rolls over the bumps.
  const std::vector<std::string> world = {"field.rows=1",
                                          "field.row_length_m=4",
                                          "terrain.margin_m=2",
                                          "terrain.resolution_m=0.1",
                                          "start.lateral_offset_m=-0.2855",
                                          "start.distance_m=0"};
  auto max_roll = [&](bool collide) {
    std::vector<std::string> w = world;
    w.push_back(std::string("plants.collide=") + (collide ? "true" : "false"));
    SimRig rig("husky", w, 2);
    double worst = 0.0;
    for (int k = 0; k < 60; ++k) {
      rig.backend->command(VelocityCommand{0.5, 0.0});
      REQUIRE(rig.backend->step(0.05));
      Pose3 p;
      rig.backend->true_pose(p);
      worst = std::max(worst, std::fabs(p.roll_rad));
    }
    return worst;
  };
  const double visual = max_roll(false), solid = max_roll(true);
  INFO("max roll visual " << visual << " rad, colliding " << solid << " rad");
  CHECK(visual < 0.2 * M_PI / 180.0);
  CHECK(solid > 0.5 * M_PI / 180.0);
}

TEST_CASE("constant (v, omega) gives the commanded speed and turn rate on flat ground", "[sim]") {
  struct Case {
    const char* robot;
    double v_mps, omega_radps;
  };
  // Tolerance: 5 % (plus 0.01 rad/s for omega = 0) of speed and turn rate, for both drives,
  // with the backend's default body-velocity feedback.
  for (const Case c :
       {Case{"husky", 0.5, 0.0}, Case{"husky", 0.5, 0.4}, Case{"husky", 0.3, -0.8},
        Case{"bonnbot", 0.5, 0.0}, Case{"bonnbot", 0.5, 0.4}, Case{"bonnbot", 0.3, -0.8}}) {
    SimRig rig(
        c.robot,
        {"field.rows=2", "field.row_length_m=2", "terrain.margin_m=6", "terrain.resolution_m=0.2"},
        1);
    rig.backend->command(VelocityCommand{c.v_mps, c.omega_radps});
    REQUIRE(rig.backend->step(2.0));  // accelerate and settle
    Pose3 p0, p1;
    rig.backend->true_pose(p0);
    const double window_s = 3.0;
    double path_m = 0.0, yaw_change = 0.0;
    Pose3 prev = p0;
    for (int k = 0; k < 60; ++k) {
      REQUIRE(rig.backend->step(window_s / 60));
      rig.backend->true_pose(p1);
      path_m += std::hypot(p1.x_m - prev.x_m, p1.y_m - prev.y_m);
      yaw_change += std::remainder(p1.yaw_rad - prev.yaw_rad, 2.0 * M_PI);
      prev = p1;
    }
    const double v = path_m / window_s, omega = yaw_change / window_s;
    INFO(c.robot << ": commanded v " << c.v_mps << " omega " << c.omega_radps << ", measured v "
                 << v << " omega " << omega);
    CHECK(v == Approx(c.v_mps).epsilon(0.05));
    CHECK(omega == Approx(c.omega_radps).epsilon(0.05).margin(0.01));
  }
}

TEST_CASE("open loop, the skid-steer under-turns and the differential drive does not", "[sim]") {
  // Without velocity feedback the wheels' sideways slip makes the Husky turn slower than its
  // mixing assumes (the reason Clearpath's controller scales the track); the differential
  // drive's casters roll freely.
  double ratio[2] = {0, 0};
  int k = 0;
  for (const char* robot : {"husky", "bonnbot"}) {
    SimRig rig(
        robot,
        {"field.rows=2", "field.row_length_m=2", "terrain.margin_m=6", "terrain.resolution_m=0.2"},
        1, {}, {"velocity_feedback=false"});
    rig.backend->command(VelocityCommand{0.3, 0.5});
    REQUIRE(rig.backend->step(2.0));
    Pose3 a, b;
    rig.backend->true_pose(a);
    double yaw = 0.0;
    for (int i = 0; i < 40; ++i) {
      REQUIRE(rig.backend->step(0.05));
      rig.backend->true_pose(b);
      yaw += std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * M_PI);
      a = b;
    }
    ratio[k++] = yaw / 2.0 / 0.5;
  }
  INFO("open-loop turn ratio husky " << ratio[0] << " bonnbot " << ratio[1]);
  CHECK(ratio[0] > 0.2);
  CHECK(ratio[0] < 0.85);
  CHECK(ratio[1] == Approx(1.0).epsilon(0.05));
}

TEST_CASE("bad world values are refused with a message naming the key", "[sim]") {
  CHECK_THROWS_WITH(
      SimRig("husky", {"field.shape=arc", "field.row_length_m=20", "field.arc_radius_m=5"}, 1),
      Catch::Contains("field.arc_radius_m"));
  CHECK_THROWS_WITH(SimRig("husky", {"plants.gap_min_m=0.3", "plants.gap_max_m=0.1"}, 1),
                    Catch::Contains("plants.gap_min_m"));
  CHECK_THROWS_WITH(SimRig("husky", {"field.rows=2", "start.row=5"}, 1),
                    Catch::Contains("start.row"));
}

TEST_CASE("non-finite commands and steps are refused without harm", "[sim]") {
  SimRig rig("husky", cropnav::test::tiny_world(), 1);
  rig.backend->command(VelocityCommand{std::nan(""), 0.3});
  REQUIRE(rig.backend->step(0.5));
  Pose3 p;
  REQUIRE(rig.backend->true_pose(p));
  CHECK(std::isfinite(p.x_m));
  CHECK(std::fabs(p.x_m + 0.5) < 0.01);  // still at the start, 0.5 m before row 0
  CHECK_FALSE(rig.backend->step(std::nan("")));
  CHECK_FALSE(rig.backend->why().empty());
  rig.backend->stop();
  CHECK_FALSE(rig.backend->step(0.05));
}

TEST_CASE("the clock advances in fixed steps and frames carry the simulated time", "[sim]") {
  SimRig rig("husky", cropnav::test::tiny_world(), 1);
  CHECK(rig.backend->now_s() == 0.0);
  REQUIRE(rig.backend->step(0.05));
  REQUIRE(rig.backend->step(0.05));
  CHECK(rig.backend->now_s() == Approx(0.1));
  ImageView frame;
  REQUIRE(rig.backend->grab(CameraId::kFront, frame));
  CHECK(frame.stamp_s == Approx(0.1));
  CHECK(frame.width == 640);
  CHECK(frame.height == 480);
  CHECK(frame.format == PixelFormat::kRgb8);
  REQUIRE(rig.backend->ground_truth() != nullptr);
  CHECK(rig.backend->ground_truth()->rows.size() == 3);
}
