// Robot plugins: the descriptions match the published geometry, parameters override the
// camera mounts and intrinsics, and the mixing gives the unicycle wheel speeds.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"

using namespace cropnav;

namespace {

std::shared_ptr<Robot> make_robot(const std::string& name,
                                  const std::vector<std::string>& sets = {}) {
  static const PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto robot = host.create_robot(name);
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(parse_override(s));
  robot->configure(params_from_overrides(robot->parameters(), ov, "robot"));
  return robot;
}

constexpr double kDeg = M_PI / 180.0;

}  // namespace

TEST_CASE("husky describes the Clearpath Husky A200", "[robots]") {
  const RobotDescription d = make_robot("husky")->describe();
  CHECK(d.name == "husky");
  CHECK(d.drive == DriveType::kSkidSteer);
  CHECK(d.wheelbase_m == Approx(0.512));
  CHECK(d.track_m == Approx(0.571));
  CHECK(d.effective_track_m == Approx(0.555));
  CHECK(d.wheel_radius_m == Approx(0.165));
  CHECK(d.wheels_per_side == 2);
  CHECK(d.mass_kg == Approx(50.0));
  CHECK(d.max_speed_mps == Approx(1.0));
  CHECK(d.front_camera.mount.x_m == Approx(0.4));
  CHECK(d.front_camera.mount.z_m == Approx(0.7));
  CHECK(d.front_camera.mount.tilt_rad == Approx(75.0 * kDeg));
  CHECK_FALSE(d.front_camera.mount.faces_backward);
  CHECK(d.back_camera.mount.x_m == Approx(-0.4));
  CHECK(d.back_camera.mount.faces_backward);
  CHECK(d.front_camera.intrinsics.width_px == 640);
  CHECK(d.front_camera.intrinsics.height_px == 480);
  CHECK(2.0 * std::atan(320.0 / d.front_camera.intrinsics.fx_px) == Approx(70.0 * kDeg));
}

TEST_CASE("bonnbot describes the paper's self-built robot", "[robots]") {
  const RobotDescription d = make_robot("bonnbot")->describe();
  CHECK(d.drive == DriveType::kDifferential);
  CHECK(d.track_m == Approx(0.86));
  CHECK(d.wheel_radius_m == Approx(0.15));
  CHECK(d.wheels_per_side == 1);
  CHECK(d.caster_x_m == Approx(-0.53));
  CHECK(d.mass_kg == Approx(35.0));
  CHECK(d.chassis_length_m == Approx(1.08));
  CHECK(d.chassis_width_m == Approx(1.0));
  CHECK(d.front_camera.mount.z_m == Approx(1.04));
  CHECK(d.back_camera.mount.z_m == Approx(1.04));
  CHECK(d.back_camera.mount.x_m == Approx(-d.front_camera.mount.x_m));  // symmetric
  CHECK(d.front_camera.mount.tilt_rad == Approx(75.0 * kDeg));
}

TEST_CASE("camera mounts and intrinsics are configurable; the back camera mirrors the front",
          "[robots]") {
  for (const char* name : {"husky", "bonnbot"}) {
    INFO(name);
    const RobotDescription d =
        make_robot(name, {"front_camera.tilt_deg=62", "front_camera.x_m=0.3",
                          "front_camera.z_m=0.9", "front_camera.width_px=320",
                          "front_camera.height_px=240", "front_camera.hfov_deg=60"})
            ->describe();
    for (const CameraSetup* c : {&d.front_camera, &d.back_camera}) {
      CHECK(c->mount.tilt_rad == Approx(62.0 * kDeg));
      CHECK(std::fabs(c->mount.x_m) == Approx(0.3));
      CHECK(c->mount.z_m == Approx(0.9));
      CHECK(c->intrinsics.width_px == 320);
      CHECK(c->intrinsics.height_px == 240);
      CHECK(c->intrinsics.fx_px == Approx(160.0 / std::tan(30.0 * kDeg)));
      CHECK(c->intrinsics.cx_px == Approx(159.5));
    }
    const RobotDescription e = make_robot(name, {"back_camera.tilt_deg=80"})->describe();
    CHECK(e.back_camera.mount.tilt_rad == Approx(80.0 * kDeg));
    CHECK(e.front_camera.mount.tilt_rad == Approx(75.0 * kDeg));
  }
  CHECK_THROWS_AS(make_robot("husky", {"front_camera.tilt_deg=120"}), ConfigError);
  CHECK_THROWS_AS(make_robot("husky", {"front_camera.roll_deg=1"}), ConfigError);
}

TEST_CASE("drive mixing: unicycle wheel speeds, scaled together at the speed limit", "[robots]") {
  for (const char* name : {"husky", "bonnbot"}) {
    INFO(name);
    const auto robot = make_robot(name);
    const RobotDescription d = robot->describe();
    const WheelCommand straight = robot->mix(VelocityCommand{0.5, 0.0});
    CHECK(straight.left_radps == Approx(0.5 / d.wheel_radius_m));
    CHECK(straight.right_radps == Approx(0.5 / d.wheel_radius_m));
    const WheelCommand turn = robot->mix(VelocityCommand{0.3, 0.5});
    CHECK(turn.left_radps == Approx((0.3 - 0.25 * d.effective_track_m) / d.wheel_radius_m));
    CHECK(turn.right_radps == Approx((0.3 + 0.25 * d.effective_track_m) / d.wheel_radius_m));
    // Back to (v, omega): the mixing is invertible below the limit.
    CHECK(0.5 * (turn.left_radps + turn.right_radps) * d.wheel_radius_m == Approx(0.3));
    CHECK((turn.right_radps - turn.left_radps) * d.wheel_radius_m / d.effective_track_m ==
          Approx(0.5));
    const WheelCommand fast = robot->mix(VelocityCommand{2.0, 1.0});
    CHECK(std::max(std::fabs(fast.left_radps), std::fabs(fast.right_radps)) ==
          Approx(d.max_wheel_speed_radps));
    CHECK(fast.right_radps / fast.left_radps ==
          Approx((2.0 + 0.5 * d.effective_track_m) / (2.0 - 0.5 * d.effective_track_m)));
  }
}

TEST_CASE("both robots are tables of one model: same keys, table defaults, casters only on bonnbot",
          "[robots]") {
  const auto husky = make_robot("husky");
  const auto bonnbot = make_robot("bonnbot", {"caster_x_m=-0.4", "mass_kg=40"});
  std::vector<std::string> husky_keys, bonnbot_keys;
  for (const auto& spec : husky->parameters()) husky_keys.push_back(spec.name);
  for (const auto& spec : bonnbot->parameters()) bonnbot_keys.push_back(spec.name);
  REQUIRE(bonnbot_keys.back() == "caster_x_m");
  bonnbot_keys.pop_back();
  CHECK(husky_keys == bonnbot_keys);
  // Defaults are each robot's own table.
  const ParamSet husky_defaults = defaults_of(husky->parameters());
  CHECK(husky_defaults.get_double("mass_kg") == 50.0);
  CHECK(husky_defaults.get_double("front_camera.z_m") == 0.7);
  CHECK(defaults_of(bonnbot->parameters()).get_double("front_camera.z_m") == 1.04);
  CHECK_FALSE(husky_defaults.has("back_camera.z_m"));  // mirrors the front camera
  // Configured values reach the description; the unconfigurable geometry stays the table's.
  const RobotDescription d = bonnbot->describe();
  CHECK(d.caster_x_m == -0.4);
  CHECK(d.mass_kg == 40.0);
  CHECK(d.chassis_clearance_m == Approx(0.45));
  CHECK_THROWS_AS(make_robot("husky", {"caster_x_m=-0.4"}), ConfigError);
}
