// CommandLimiter: each clamp on its own (every case fails without its clamp), and their order.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "cropnav/core/command_limiter.hpp"

using namespace cropnav;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHuge = 1e9;

/// Limits that let everything through, to switch on one clamp at a time.
CommandLimits open_limits() {
  CommandLimits l;
  l.max_speed_mps = kHuge;
  l.max_yaw_rate_radps = kHuge;
  l.max_accel_mps2 = kHuge;
  l.max_yaw_accel_radps2 = kHuge;
  l.max_curvature_per_m = 0.0;
  return l;
}

}  // namespace

TEST_CASE("limiter: non-finite components become zero and are counted", "[limiter]") {
  CommandLimiter limiter(open_limits());
  const VelocityCommand c = limiter.limit({kNaN, std::numeric_limits<double>::infinity()}, 0.05);
  CHECK(c.v_mps == 0.0);
  CHECK(c.omega_radps == 0.0);
  CHECK(limiter.sanitized_count() == 2);
  limiter.limit({0.3, kNaN}, 0.05);
  CHECK(limiter.sanitized_count() == 3);
  limiter.limit({0.3, 0.1}, 0.05);
  CHECK(limiter.sanitized_count() == 3);
}

TEST_CASE("limiter: a non-finite speed brakes at the acceleration limit", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_accel_mps2 = 1.0;
  CommandLimiter limiter(l);
  for (int i = 0; i < 10; ++i) limiter.limit({0.5, 0.0}, 0.05);  // reaches 0.5 m/s
  REQUIRE(limiter.last().v_mps == Approx(0.5));
  const VelocityCommand c = limiter.limit({kNaN, 0.0}, 0.05);
  CHECK(c.v_mps == Approx(0.45));
}

TEST_CASE("limiter: speed is clamped to the robot's limit, both ways", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_speed_mps = 1.0;
  CommandLimiter limiter(l);
  CHECK(limiter.limit({5.0, 0.0}, 0.05).v_mps == 1.0);
  CHECK(limiter.limit({-5.0, 0.0}, 0.05).v_mps == -1.0);
  CHECK(limiter.limit({0.4, 0.0}, 0.05).v_mps == 0.4);
}

TEST_CASE("limiter: yaw rate is clamped to the robot's limit, both ways", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_yaw_rate_radps = 0.5;
  CommandLimiter limiter(l);
  CHECK(limiter.limit({0.5, 3.0}, 0.05).omega_radps == 0.5);
  CHECK(limiter.limit({0.5, -3.0}, 0.05).omega_radps == -0.5);
  CHECK(limiter.limit({0.5, 0.2}, 0.05).omega_radps == 0.2);
}

TEST_CASE("limiter: speed changes at most max_accel per second", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_accel_mps2 = 1.0;
  CommandLimiter limiter(l);
  CHECK(limiter.limit({1.0, 0.0}, 0.1).v_mps == Approx(0.1));
  CHECK(limiter.limit({1.0, 0.0}, 0.1).v_mps == Approx(0.2));
  CHECK(limiter.reachable_speed(1.0, 0.1) == Approx(0.3));
  CHECK(limiter.reachable_speed(-1.0, 0.1) == Approx(0.1));
  CHECK(limiter.limit({-1.0, 0.0}, 0.1).v_mps == Approx(0.1));  // brakes, no jump
  limiter.reset();
  CHECK(limiter.last().v_mps == 0.0);
  CHECK(limiter.limit({-1.0, 0.0}, 0.1).v_mps == Approx(-0.1));
}

TEST_CASE("limiter: yaw rate changes at most max_yaw_accel per second", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_yaw_accel_radps2 = 2.0;
  CommandLimiter limiter(l);
  CHECK(limiter.limit({0.5, 1.0}, 0.1).omega_radps == Approx(0.2));
  CHECK(limiter.limit({0.5, 1.0}, 0.1).omega_radps == Approx(0.4));
  CHECK(limiter.limit({0.5, -1.0}, 0.1).omega_radps == Approx(0.2));
}

TEST_CASE("limiter: |omega| <= curvature * |v|, also backwards and at rest", "[limiter]") {
  CommandLimits l = open_limits();
  l.max_curvature_per_m = 1.5;
  CommandLimiter limiter(l);
  CHECK(limiter.limit({0.2, 1.0}, 0.05).omega_radps == Approx(0.3));
  CHECK(limiter.limit({-0.2, 1.0}, 0.05).omega_radps == Approx(0.3));
  CHECK(limiter.limit({-0.2, -1.0}, 0.05).omega_radps == Approx(-0.3));
  CHECK(limiter.limit({0.0, 1.0}, 0.05).omega_radps == 0.0);  // no spinning on the spot
  CHECK(limiter.limit({0.5, 0.1}, 0.05).omega_radps == Approx(0.1));
}

TEST_CASE("limiter: the curvature limit uses the speed after the acceleration limit", "[limiter]") {
  // From rest, wanting (1 m/s, 1 rad/s): v reaches 0.1 m/s this tick, so ω may only be 0.15.
  CommandLimits l = open_limits();
  l.max_accel_mps2 = 1.0;
  l.max_curvature_per_m = 1.5;
  CommandLimiter limiter(l);
  const VelocityCommand c = limiter.limit({1.0, 1.0}, 0.1);
  CHECK(c.v_mps == Approx(0.1));
  CHECK(c.omega_radps == Approx(0.15));
}

TEST_CASE("limiter: the yaw-acceleration limit comes after the curvature limit", "[limiter]") {
  // Turning at 0.3 rad/s at 0.2 m/s, then the speed drops to 0: the curvature limit wants
  // ω = 0 at once, the yaw-acceleration limit lets it fall by 0.2 rad/s per 0.1 s tick.
  CommandLimits l = open_limits();
  l.max_curvature_per_m = 1.5;
  l.max_yaw_accel_radps2 = 2.0;
  CommandLimiter limiter(l);
  for (int i = 0; i < 5; ++i) limiter.limit({0.2, 0.3}, 0.1);
  REQUIRE(limiter.last().omega_radps == Approx(0.3));
  CHECK(limiter.limit({0.0, 0.3}, 0.1).omega_radps == Approx(0.1));
}

TEST_CASE("limiter: limits of a robot description", "[limiter]") {
  RobotDescription robot;
  robot.max_speed_mps = 0.8;
  robot.max_yaw_rate_radps = 1.2;
  robot.max_accel_mps2 = 0.6;
  robot.max_yaw_accel_radps2 = 2.5;
  const CommandLimits l = CommandLimits::of(robot, 1.5);
  CHECK(l.max_speed_mps == 0.8);
  CHECK(l.max_yaw_rate_radps == 1.2);
  CHECK(l.max_accel_mps2 == 0.6);
  CHECK(l.max_yaw_accel_radps2 == 2.5);
  CHECK(l.max_curvature_per_m == 1.5);
}
