// Shared by the robot plugins (header-only): the declared parameters of a wheeled robot with
// two cameras, turning a validated ParamSet into a RobotDescription, and the drive mixing.
// Each plugin supplies its own defaults (a RobotDescription) and keeps its own name.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::robots {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

/// Camera parameters of one camera. For the back camera every value is optional: an absent
/// one mirrors the front camera (same height, tilt and intrinsics, x mirrored), so a sweep
/// over `front_camera.tilt_deg` moves both cameras unless the back one is set explicitly.
inline void add_camera_specs(ParamSpecs& specs, const std::string& prefix,
                             const CameraSetup& defaults, bool optional) {
  const double hfov_deg =
      2.0 * std::atan(0.5 * defaults.intrinsics.width_px / defaults.intrinsics.fx_px) * kRadToDeg;
  auto add_double = [&](const std::string& name, double value, const std::string& unit, double min,
                        double max, const std::string& doc) {
    if (optional) {
      specs.push_back(ParamSpec::OptionalDouble(prefix + "." + name, unit, min, max,
                                                doc + " (absent: mirror the front camera)"));
    } else {
      specs.push_back(ParamSpec::Double(prefix + "." + name, value, unit, min, max, doc));
    }
  };
  add_double("x_m", std::fabs(defaults.mount.x_m), "m", 0.0, 5.0,
             "distance t_x of the camera from the centre of rotation along the robot's axis");
  add_double("z_m", defaults.mount.z_m, "m", 0.05, 5.0, "camera height t_z above the ground");
  add_double("tilt_deg", defaults.mount.tilt_rad * kRadToDeg, "deg", 5.0, 90.0,
             "tilt rho: angle between the optical axis and the horizontal (90 = straight down)");
  add_double("hfov_deg", hfov_deg, "deg", 10.0, 150.0, "horizontal field of view");
  if (optional) {
    specs.push_back(ParamSpec{prefix + ".width_px",
                              ParamType::kInt,
                              std::nullopt,
                              "px",
                              16.0,
                              8192.0,
                              {},
                              "image width (absent: mirror the front camera)"});
    specs.push_back(ParamSpec{prefix + ".height_px",
                              ParamType::kInt,
                              std::nullopt,
                              "px",
                              16.0,
                              8192.0,
                              {},
                              "image height (absent: mirror the front camera)"});
  } else {
    specs.push_back(ParamSpec::Int(prefix + ".width_px", defaults.intrinsics.width_px, 16.0, 8192.0,
                                   "image width"));
    specs.push_back(ParamSpec::Int(prefix + ".height_px", defaults.intrinsics.height_px, 16.0,
                                   8192.0, "image height"));
  }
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

/// Every parameter of a robot plugin, with the defaults taken from `d`.
inline ParamSpecs robot_specs(const RobotDescription& d) {
  ParamSpecs specs = {
      ParamSpec::Double("mass_kg", d.mass_kg, "kg", 1.0, 2000.0, "chassis mass (without wheels)"),
      ParamSpec::Double("wheel_radius_m", d.wheel_radius_m, "m", 0.02, 1.0, "driven wheel radius"),
      ParamSpec::Double("track_m", d.track_m, "m", 0.1, 5.0,
                        "lateral distance between left and right wheel centres"),
      ParamSpec::Double("effective_track_m", d.effective_track_m, "m", 0.1, 10.0,
                        "track the drive mixing uses (skid-steer slip makes it differ)"),
      ParamSpec::Double("wheel_friction", d.wheel_friction, "", 0.05, 3.0,
                        "Coulomb friction coefficient of the wheels on soil"),
      ParamSpec::Double("max_wheel_torque_nm", d.max_wheel_torque_nm, "N m", 0.1, 1000.0,
                        "motor torque limit per wheel"),
      ParamSpec::Double("max_wheel_speed_radps", d.max_wheel_speed_radps, "rad/s", 0.1, 200.0,
                        "motor speed limit per wheel"),
      ParamSpec::Double("max_speed_mps", d.max_speed_mps, "m/s", 0.01, 10.0,
                        "limit on the forward speed command"),
      ParamSpec::Double("max_yaw_rate_radps", d.max_yaw_rate_radps, "rad/s", 0.01, 10.0,
                        "limit on the yaw-rate command"),
      ParamSpec::Double("max_accel_mps2", d.max_accel_mps2, "m/s^2", 0.01, 20.0,
                        "limit on the forward acceleration"),
      ParamSpec::Double("max_yaw_accel_radps2", d.max_yaw_accel_radps2, "rad/s^2", 0.01, 50.0,
                        "limit on the yaw acceleration"),
  };
  add_camera_specs(specs, "front_camera", d.front_camera, false);
  add_camera_specs(specs, "back_camera", d.back_camera, true);
  return specs;
}

inline CameraSetup camera_from_params(const ParamSet& p, const std::string& prefix,
                                      const CameraSetup* mirror_of, bool faces_backward) {
  auto value = [&](const std::string& name, double front_value) {
    const std::string key = prefix + "." + name;
    if (mirror_of == nullptr) return p.get_double(key);
    const auto v = p.get_optional_double(key);
    return v ? *v : front_value;
  };
  const CameraSetup* m = mirror_of;
  CameraSetup c;
  c.mount.x_m = value("x_m", m ? std::fabs(m->mount.x_m) : 0.0);
  if (faces_backward) c.mount.x_m = -c.mount.x_m;  // DESIGN.md 6: the back camera sits at -t_x
  c.mount.y_m = 0.0;
  c.mount.z_m = value("z_m", m ? m->mount.z_m : 0.0);
  c.mount.tilt_rad = value("tilt_deg", m ? m->mount.tilt_rad * kRadToDeg : 0.0) * kDegToRad;
  c.mount.faces_backward = faces_backward;
  const double hfov_deg = value(
      "hfov_deg",
      m ? 2.0 * std::atan(0.5 * m->intrinsics.width_px / m->intrinsics.fx_px) * kRadToDeg : 0.0);
  int width_px = 0, height_px = 0;
  if (m == nullptr) {
    width_px = static_cast<int>(p.get_int(prefix + ".width_px"));
    height_px = static_cast<int>(p.get_int(prefix + ".height_px"));
  } else {
    width_px = p.has(prefix + ".width_px") ? static_cast<int>(p.get_int(prefix + ".width_px"))
                                           : m->intrinsics.width_px;
    height_px = p.has(prefix + ".height_px") ? static_cast<int>(p.get_int(prefix + ".height_px"))
                                             : m->intrinsics.height_px;
  }
  c.intrinsics = CameraIntrinsics::from_hfov(width_px, height_px, hfov_deg * kDegToRad);
  return c;
}

/// The description `d` with every configurable value replaced by the validated parameters.
inline RobotDescription description_from_params(RobotDescription d, const ParamSet& p) {
  d.mass_kg = p.get_double("mass_kg");
  d.wheel_radius_m = p.get_double("wheel_radius_m");
  d.track_m = p.get_double("track_m");
  d.effective_track_m = p.get_double("effective_track_m");
  d.wheel_friction = p.get_double("wheel_friction");
  d.max_wheel_torque_nm = p.get_double("max_wheel_torque_nm");
  d.max_wheel_speed_radps = p.get_double("max_wheel_speed_radps");
  d.max_speed_mps = p.get_double("max_speed_mps");
  d.max_yaw_rate_radps = p.get_double("max_yaw_rate_radps");
  d.max_accel_mps2 = p.get_double("max_accel_mps2");
  d.max_yaw_accel_radps2 = p.get_double("max_yaw_accel_radps2");
  d.front_camera = camera_from_params(p, "front_camera", nullptr, false);
  d.back_camera = camera_from_params(p, "back_camera", &d.front_camera, true);
  return d;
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

}  // namespace cropnav::robots
