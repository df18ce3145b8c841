// The pinhole camera model of DESIGN.md section 6, shared by the simulator, the navigation
// and the tests: robot frame R (x forward, y left, z up), camera frame C (x right, y down,
// z optical axis).
#pragma once

#include "cropnav/core/types.hpp"

namespace cropnav {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// Rotation (row-major, columns are the camera axes expressed in R) and position of a camera
/// in the robot frame.
struct CameraInRobot {
  double R_robot_camera[9];
  Vec3 t_robot_camera;
};
CameraInRobot camera_in_robot(const CameraMount& mount);

/// Point in R -> point in C.
Vec3 robot_to_camera(const CameraMount& mount, const Vec3& p_robot);
/// Point in C -> point in R.
Vec3 camera_to_robot(const CameraMount& mount, const Vec3& p_camera);

/// Projects a point given in R to pixels. Returns false when it is behind the camera.
bool project_robot_point(const CameraSetup& camera, const Vec3& p_robot, double& u_px,
                         double& v_px);

/// Intersects the ray of pixel (u, v) with the ground plane z_R = 0. Returns false when the ray
/// does not hit the ground in front of the camera.
bool pixel_to_ground(const CameraSetup& camera, double u_px, double v_px, Vec3& p_robot);

/// Depth of the ground seen at normalised image row y: Z = t_z / (sin(tilt) + y cos(tilt)).
double ground_depth_m(const CameraMount& mount, double y_normalised);

/// Horizontal image shift (pixels) of a lateral ground offset delta_m at the depth of image
/// row v_px: du = fx * delta * (sin(tilt) + y cos(tilt)) / t_z.
double lateral_shift_px(const CameraSetup& camera, double delta_m, double v_px);

}  // namespace cropnav
