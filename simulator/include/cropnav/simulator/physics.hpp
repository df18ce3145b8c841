// Bullet world: the heightfield terrain and a wheeled robot built from a RobotDescription.
// Fixed-step and single-threaded, so the same inputs give a bit-identical trajectory.
#pragma once

#include <memory>
#include <vector>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/terrain.hpp"

namespace cropnav::sim {

/// A round patch of ground with its own wheel friction (mud, wet clay).
struct FrictionPatch {
  double x_m = 0.0, y_m = 0.0, radius_m = 0.0, friction = 0.0;
};

struct PhysicsOptions {
  double rate_hz = 240.0;
  int solver_iterations = 20;
  bool plants_collide = false;
  /// Ground contacts inside a patch use its friction instead of wheel x ground.
  std::vector<FrictionPatch> friction_patches;
};

class PhysicsWorld {
 public:
  /// `terrain` (and `field`) must outlive the world: Bullet reads the height map in place.
  PhysicsWorld(const Terrain& terrain, const Field& field, const RobotDescription& robot,
               const Pose2& start, const PhysicsOptions& options);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Wheel speed targets for the motors (held until changed).
  void set_wheel_speeds(const WheelCommand& wheels);
  /// Blocks the first (front) wheel of a side (0 left, 1 right; -1: none): its motor then
  /// holds zero speed at its torque limit, whatever set_wheel_speeds() asks.
  void set_blocked_wheel(int side);
  /// One fixed step of 1 / rate_hz.
  void step();
  double step_s() const;

  /// Pose of the robot frame R (origin at the centre of rotation on the ground).
  Pose3 robot_pose() const;
  /// Row-major 4x4 T_world_robot.
  void robot_transform(double T_world_robot[16]) const;
  /// Forward speed (along x_R) and yaw rate of the chassis.
  void robot_velocity(double& v_mps, double& omega_radps) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cropnav::sim
