// Clearpath Husky A200: skid-steer, four wheels, cameras front and back on a mast.
#include "cropnav/core/plugin.hpp"
#include "cropnav/robots/robot_model.hpp"

namespace {

using namespace cropnav;

// The table: every default of the robot; the parameters are derived from it.
RobotDescription husky_defaults() {
  RobotDescription d;
  d.name = "husky";
  d.drive = DriveType::kSkidSteer;
  d.mass_kg = 50.0;
  d.chassis_length_m = 0.99;
  d.chassis_width_m = 0.57;
  d.chassis_height_m = 0.25;
  d.chassis_clearance_m = 0.13;
  d.wheel_radius_m = 0.165;
  d.wheel_width_m = 0.114;
  d.wheel_mass_kg = 2.0;
  d.track_m = 0.571;
  d.effective_track_m = 0.555;
  d.wheelbase_m = 0.512;
  d.wheels_per_side = 2;
  d.max_wheel_speed_radps = 1.0 / 0.165 * 1.0;  // top speed 1.0 m/s at the wheel radius
  d.max_wheel_torque_nm = 30.0;
  d.wheel_friction = 1.0;
  d.max_speed_mps = 1.0;
  d.max_yaw_rate_radps = 2.0;
  d.max_accel_mps2 = 1.0;
  d.max_yaw_accel_radps2 = 3.0;
  robots::set_mirrored_cameras(d, 0.4, 0.7, 75.0, 70.0);
  return d;
}

class Husky final : public robots::TableRobot {
 public:
  Husky() : TableRobot(husky_defaults()) {}
};

}  // namespace

CROPNAV_EXPORT_PLUGIN(robot, "husky", Husky,
                      "Clearpath Husky A200: skid-steer, 4 wheels, front and back cameras")
