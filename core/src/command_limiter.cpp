// See command_limiter.hpp.
#include "cropnav/core/command_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace cropnav {
namespace {
double clamp_step(double target, double previous, double max_step) {
  return std::clamp(target, previous - max_step, previous + max_step);
}
}  // namespace

CommandLimits CommandLimits::of(const RobotDescription& robot, double max_curvature_per_m) {
  CommandLimits limits;
  limits.max_speed_mps = robot.max_speed_mps;
  limits.max_yaw_rate_radps = robot.max_yaw_rate_radps;
  limits.max_accel_mps2 = robot.max_accel_mps2;
  limits.max_yaw_accel_radps2 = robot.max_yaw_accel_radps2;
  limits.max_curvature_per_m = max_curvature_per_m;
  return limits;
}

double CommandLimiter::reachable_speed(double v_wanted_mps, double dt_s) const {
  return clamp_step(v_wanted_mps, last_.v_mps, limits_.max_accel_mps2 * dt_s);
}

VelocityCommand CommandLimiter::limit(const VelocityCommand& wanted, double dt_s) {
  VelocityCommand command = wanted;
  if (!std::isfinite(command.v_mps)) {
    command.v_mps = 0.0;
    ++sanitized_;
  }
  if (!std::isfinite(command.omega_radps)) {
    command.omega_radps = 0.0;
    ++sanitized_;
  }
  // The robot's limits: speed and yaw rate, then acceleration from the last command.
  command.v_mps = std::clamp(command.v_mps, -limits_.max_speed_mps, limits_.max_speed_mps);
  command.omega_radps =
      std::clamp(command.omega_radps, -limits_.max_yaw_rate_radps, limits_.max_yaw_rate_radps);
  command.v_mps = reachable_speed(command.v_mps, dt_s);
  if (limits_.max_curvature_per_m > 0.0) {
    // No spinning on the spot while the robot brakes and reverses.
    const double w_max = limits_.max_curvature_per_m * std::abs(command.v_mps);
    command.omega_radps = std::clamp(command.omega_radps, -w_max, w_max);
  }
  command.omega_radps =
      clamp_step(command.omega_radps, last_.omega_radps, limits_.max_yaw_accel_radps2 * dt_s);
  last_ = command;
  return command;
}

}  // namespace cropnav
