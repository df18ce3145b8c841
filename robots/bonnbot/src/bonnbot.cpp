// The paper's self-built field robot: two driven wheels (differential drive) plus two rear
// casters, cameras front and back at the same height, symmetric about the centre of rotation.
#include "cropnav/core/plugin.hpp"
#include "cropnav/robots/robot_model.hpp"

namespace {

using namespace cropnav;

// The table: every default of the robot; the parameters are derived from it.
RobotDescription bonnbot_defaults() {
  RobotDescription d;
  d.name = "bonnbot";
  d.drive = DriveType::kDifferential;
  d.mass_kg = 35.0;
  d.chassis_length_m = 1.08;
  d.chassis_width_m = 1.0;
  // The body is a gantry frame: modelled as a plate high above the crop, the rest of the 1.05 m
  // height is the frame (visual only).
  d.chassis_height_m = 0.2;
  d.chassis_clearance_m = 0.45;
  d.wheel_radius_m = 0.15;
  d.wheel_width_m = 0.08;
  d.wheel_mass_kg = 1.5;
  d.track_m = 0.86;
  d.effective_track_m = 0.86;  // differential drive: no skid, the mixing uses the real track
  d.wheelbase_m = 0.0;
  d.wheels_per_side = 1;
  d.caster_x_m = -0.53;
  d.caster_radius_m = 0.05;
  d.max_wheel_speed_radps = 1.0 / 0.15;  // 1.0 m/s
  d.max_wheel_torque_nm = 20.0;
  d.wheel_friction = 1.0;
  d.max_speed_mps = 1.0;
  d.max_yaw_rate_radps = 1.5;
  d.max_accel_mps2 = 1.0;
  d.max_yaw_accel_radps2 = 3.0;
  robots::set_mirrored_cameras(d, 0.5, 1.04, 75.0, 70.0);
  return d;
}

class BonnBot final : public robots::TableRobot {
 public:
  BonnBot() : TableRobot(bonnbot_defaults()) {}
};

}  // namespace

CROPNAV_EXPORT_PLUGIN(robot, "bonnbot", BonnBot,
                      "the paper's self-built robot: differential drive, 2 wheels + 2 casters")
