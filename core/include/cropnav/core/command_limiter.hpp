// The last word on every velocity command before it reaches a backend: a velocity smoother in
// the spirit of nav2_velocity_smoother. It replaces non-finite values, clamps speed and yaw
// rate to the robot's limits, limits the change per tick (acceleration, yaw acceleration) and
// the curvature |ω| <= κ_max·|v|. Never throws.
#pragma once

#include "cropnav/core/types.hpp"

namespace cropnav {

struct CommandLimits {
  double max_speed_mps = 1.0;
  double max_yaw_rate_radps = 1.0;
  double max_accel_mps2 = 1.0;        // |Δv| per second
  double max_yaw_accel_radps2 = 2.0;  // |Δω| per second
  double max_curvature_per_m = 0.0;   // |ω| <= this · |v|; 0: off

  /// The robot's limits with the navigation's curvature limit.
  static CommandLimits of(const RobotDescription& robot, double max_curvature_per_m);
};

class CommandLimiter {
 public:
  explicit CommandLimiter(const CommandLimits& limits) : limits_(limits) {}

  /// The command to send for the next dt_s given the wanted one. A non-finite component is
  /// replaced by zero (so the acceleration limits brake toward a stop) and counted in
  /// sanitized_count().
  VelocityCommand limit(const VelocityCommand& wanted, double dt_s);

  /// The speed reachable this tick from the last command toward v_wanted (what the robot will
  /// actually do while it still accelerates or brakes).
  double reachable_speed(double v_wanted_mps, double dt_s) const;

  /// Forget the last command (the robot is known to stand still).
  void reset() { last_ = {}; }
  const VelocityCommand& last() const { return last_; }
  const CommandLimits& limits() const { return limits_; }
  int sanitized_count() const { return sanitized_; }

 private:
  CommandLimits limits_;
  VelocityCommand last_;
  int sanitized_ = 0;
};

}  // namespace cropnav
