// The wheeled two-camera robot model shared by the robot plugins (header-only). A robot is a
// table: a RobotDescription with its defaults (geometry, masses, limits, camera mounts). The
// model derives the declared parameters from the table (RobotParams::visit names each one once),
// applies validated values to it and mixes body commands into wheel speeds. Each plugin is its
// table plus its name: see husky/ and bonnbot/.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/params.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::robots {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

/// Configurable values of one camera. The front camera has them all (its defaults come from the
/// table); for the back camera each is absent unless set and an absent one mirrors the front
/// camera (same height, tilt and intrinsics, x mirrored), so a sweep over
/// `front_camera.tilt_deg` moves both cameras unless the back one is set explicitly.
struct CameraParams {
  std::optional<double> x_m;  // |t_x|; the back camera sits at -t_x (DESIGN.md 6)
  std::optional<double> z_m;
  std::optional<double> tilt_deg;
  std::optional<double> hfov_deg;
  std::optional<int> width_px;
  std::optional<int> height_px;
  // Lens distortion (Brown-Conrady, as a camera_info's D): the simulator renders it and the
  // navigation undistorts the detections with it.
  std::optional<double> k1, k2, p1, p2;
  bool mirrors_front = false;  // not a parameter: the back camera's docs say so

  template <class V>
  void visit(V& v) {
    const std::string absent = mirrors_front ? " (absent: mirror the front camera)" : "";
    v.field(
        "x_m", x_m, Unit{"m"}, Range{0.0, 5.0},
        "distance t_x of the camera from the centre of rotation along the robot's axis" + absent);
    v.field("z_m", z_m, Unit{"m"}, Range{0.05, 5.0}, "camera height t_z above the ground" + absent);
    v.field("tilt_deg", tilt_deg, Unit{"deg"}, Range{5.0, 90.0},
            "tilt rho: angle between the optical axis and the horizontal (90 = straight down)" +
                absent);
    v.field("hfov_deg", hfov_deg, Unit{"deg"}, Range{10.0, 150.0},
            "horizontal field of view" + absent);
    v.field("width_px", width_px, Unit{"px"}, Range{16, 8192}, "image width" + absent);
    v.field("height_px", height_px, Unit{"px"}, Range{16, 8192}, "image height" + absent);
    v.field(
        "k1", k1, Unit{}, Range{-1.0, 1.0},
        "radial lens distortion k1 (Brown-Conrady, normalised coordinates; < 0 barrel)" + absent);
    v.field("k2", k2, Unit{}, Range{-1.0, 1.0}, "radial lens distortion k2" + absent);
    v.field("p1", p1, Unit{}, Range{-0.1, 0.1}, "tangential lens distortion p1" + absent);
    v.field("p2", p2, Unit{}, Range{-0.1, 0.1}, "tangential lens distortion p2" + absent);
  }
};

/// Every configurable value of a robot. Built from a table by params_from_table(), so the
/// declared defaults are the table's.
struct RobotParams {
  double mass_kg = 0.0;
  double wheel_radius_m = 0.0;
  double track_m = 0.0;
  double effective_track_m = 0.0;
  double wheel_friction = 0.0;
  double max_wheel_torque_nm = 0.0;
  double max_wheel_speed_radps = 0.0;
  double max_speed_mps = 0.0;
  double max_yaw_rate_radps = 0.0;
  double max_accel_mps2 = 0.0;
  double max_yaw_accel_radps2 = 0.0;
  CameraParams front_camera;
  CameraParams back_camera{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, true};
  std::optional<double> caster_x_m;  // declared only by robots with casters

  template <class V>
  void visit(V& v) {
    v.field("mass_kg", mass_kg, Unit{"kg"}, Range{1.0, 2000.0}, "chassis mass (without wheels)");
    v.field("wheel_radius_m", wheel_radius_m, Unit{"m"}, Range{0.02, 1.0}, "driven wheel radius");
    v.field("track_m", track_m, Unit{"m"}, Range{0.1, 5.0},
            "lateral distance between left and right wheel centres");
    v.field("effective_track_m", effective_track_m, Unit{"m"}, Range{0.1, 10.0},
            "track the drive mixing uses (skid-steer slip makes it differ)");
    v.field("wheel_friction", wheel_friction, Unit{}, Range{0.05, 3.0},
            "Coulomb friction coefficient of the wheels on soil");
    v.field("max_wheel_torque_nm", max_wheel_torque_nm, Unit{"N m"}, Range{0.1, 1000.0},
            "motor torque limit per wheel");
    v.field("max_wheel_speed_radps", max_wheel_speed_radps, Unit{"rad/s"}, Range{0.1, 200.0},
            "motor speed limit per wheel");
    v.field("max_speed_mps", max_speed_mps, Unit{"m/s"}, Range{0.01, 10.0},
            "limit on the forward speed command");
    v.field("max_yaw_rate_radps", max_yaw_rate_radps, Unit{"rad/s"}, Range{0.01, 10.0},
            "limit on the yaw-rate command");
    v.field("max_accel_mps2", max_accel_mps2, Unit{"m/s^2"}, Range{0.01, 20.0},
            "limit on the forward acceleration");
    v.field("max_yaw_accel_radps2", max_yaw_accel_radps2, Unit{"rad/s^2"}, Range{0.01, 50.0},
            "limit on the yaw acceleration");
    v.group("front_camera", front_camera);
    v.group("back_camera", back_camera);
    if (caster_x_m) {
      v.field("caster_x_m", caster_x_m, Unit{"m"}, Range{-3.0, -0.05},
              "x of the caster pair in the robot frame");
    }
  }
};

inline double hfov_deg_of(const CameraIntrinsics& intrinsics) {
  return 2.0 * std::atan(0.5 * intrinsics.width_px / intrinsics.fx_px) * kRadToDeg;
}

/// The parameters of a table: its values as the defaults, the back camera mirroring the front.
inline RobotParams params_from_table(const RobotDescription& d) {
  RobotParams p;
  p.mass_kg = d.mass_kg;
  p.wheel_radius_m = d.wheel_radius_m;
  p.track_m = d.track_m;
  p.effective_track_m = d.effective_track_m;
  p.wheel_friction = d.wheel_friction;
  p.max_wheel_torque_nm = d.max_wheel_torque_nm;
  p.max_wheel_speed_radps = d.max_wheel_speed_radps;
  p.max_speed_mps = d.max_speed_mps;
  p.max_yaw_rate_radps = d.max_yaw_rate_radps;
  p.max_accel_mps2 = d.max_accel_mps2;
  p.max_yaw_accel_radps2 = d.max_yaw_accel_radps2;
  const CameraSetup& front = d.front_camera;
  p.front_camera.x_m = std::fabs(front.mount.x_m);
  p.front_camera.z_m = front.mount.z_m;
  p.front_camera.tilt_deg = front.mount.tilt_rad * kRadToDeg;
  p.front_camera.hfov_deg = hfov_deg_of(front.intrinsics);
  p.front_camera.width_px = front.intrinsics.width_px;
  p.front_camera.height_px = front.intrinsics.height_px;
  p.front_camera.k1 = front.intrinsics.k1;
  p.front_camera.k2 = front.intrinsics.k2;
  p.front_camera.p1 = front.intrinsics.p1;
  p.front_camera.p2 = front.intrinsics.p2;
  if (d.drive == DriveType::kDifferential) p.caster_x_m = d.caster_x_m;
  return p;
}

/// A camera from its parameters; absent values are taken from `front` (the back camera).
inline CameraSetup camera_from(const CameraParams& p, const CameraSetup& front,
                               bool faces_backward) {
  CameraSetup c;
  c.mount.x_m = p.x_m.value_or(std::fabs(front.mount.x_m));
  if (faces_backward) c.mount.x_m = -c.mount.x_m;
  c.mount.y_m = 0.0;
  c.mount.z_m = p.z_m.value_or(front.mount.z_m);
  c.mount.tilt_rad = p.tilt_deg.value_or(front.mount.tilt_rad * kRadToDeg) * kDegToRad;
  c.mount.faces_backward = faces_backward;
  const double hfov_deg = p.hfov_deg.value_or(hfov_deg_of(front.intrinsics));
  c.intrinsics = CameraIntrinsics::from_hfov(p.width_px.value_or(front.intrinsics.width_px),
                                             p.height_px.value_or(front.intrinsics.height_px),
                                             hfov_deg * kDegToRad);
  c.intrinsics.k1 = p.k1.value_or(front.intrinsics.k1);
  c.intrinsics.k2 = p.k2.value_or(front.intrinsics.k2);
  c.intrinsics.p1 = p.p1.value_or(front.intrinsics.p1);
  c.intrinsics.p2 = p.p2.value_or(front.intrinsics.p2);
  return c;
}

/// The table `d` with every configurable value replaced by `p`.
inline RobotDescription apply_params(RobotDescription d, const RobotParams& p) {
  d.mass_kg = p.mass_kg;
  d.wheel_radius_m = p.wheel_radius_m;
  d.track_m = p.track_m;
  d.effective_track_m = p.effective_track_m;
  d.wheel_friction = p.wheel_friction;
  d.max_wheel_torque_nm = p.max_wheel_torque_nm;
  d.max_wheel_speed_radps = p.max_wheel_speed_radps;
  d.max_speed_mps = p.max_speed_mps;
  d.max_yaw_rate_radps = p.max_yaw_rate_radps;
  d.max_accel_mps2 = p.max_accel_mps2;
  d.max_yaw_accel_radps2 = p.max_yaw_accel_radps2;
  // The front camera's values are all present: the table's mount is never read.
  d.front_camera = camera_from(p.front_camera, d.front_camera, false);
  d.back_camera = camera_from(p.back_camera, d.front_camera, true);
  if (p.caster_x_m) d.caster_x_m = *p.caster_x_m;
  return d;
}

/// Front camera at (x_m, 0, z_m) looking forward, back camera its mirror image at -x_m
/// looking backward, both with the same tilt and a 640x480 image of hfov_deg.
inline void set_mirrored_cameras(RobotDescription& d, double x_m, double z_m, double tilt_deg,
                                 double hfov_deg) {
  CameraSetup camera;
  camera.mount = CameraMount{x_m, 0.0, z_m, tilt_deg * kDegToRad, false};
  camera.intrinsics = CameraIntrinsics::from_hfov(640, 480, hfov_deg * kDegToRad);
  d.front_camera = camera;
  d.back_camera = camera;
  d.back_camera.mount.x_m = -x_m;
  d.back_camera.mount.faces_backward = true;
}

/// Unicycle mixing: wheel speeds for (v, omega) with the given track, scaled down together
/// (keeping the turn radius) when one wheel would exceed its speed limit.
inline WheelCommand mix_unicycle(const VelocityCommand& command, double track_m,
                                 double wheel_radius_m, double max_wheel_speed_radps) {
  WheelCommand w;
  w.left_radps = (command.v_mps - 0.5 * track_m * command.omega_radps) / wheel_radius_m;
  w.right_radps = (command.v_mps + 0.5 * track_m * command.omega_radps) / wheel_radius_m;
  const double largest = std::max(std::fabs(w.left_radps), std::fabs(w.right_radps));
  if (largest > max_wheel_speed_radps) {
    const double scale = max_wheel_speed_radps / largest;
    w.left_radps *= scale;
    w.right_radps *= scale;
  }
  return w;
}

/// The robot plugin of one table. Both drive types mix as a unicycle on the effective track:
/// for skid-steer it accounts for the lateral slip of the wheels while turning, for
/// differential drive it is the real track.
class TableRobot : public Robot {
 public:
  explicit TableRobot(RobotDescription table) : table_(std::move(table)), description_(table_) {}

  ParamSpecs parameters() const override { return specs_of(params_from_table(table_)); }
  void configure(const ParamSet& params) override {
    description_ = apply_params(table_, config_from(params, params_from_table(table_)));
    for (const char* name : {"front_camera", "back_camera"}) {
      const bool front = name[0] == 'f';
      std::string why;
      if (!distortion_invertible(
              (front ? description_.front_camera : description_.back_camera).intrinsics, &why)) {
        throw std::invalid_argument(std::string(name) + ".k1/k2: " + why);
      }
    }
  }
  RobotDescription describe() const override { return description_; }
  WheelCommand mix(const VelocityCommand& command) const override {
    return mix_unicycle(command, description_.effective_track_m, description_.wheel_radius_m,
                        description_.max_wheel_speed_radps);
  }

 private:
  RobotDescription table_;
  RobotDescription description_;
};

}  // namespace cropnav::robots
