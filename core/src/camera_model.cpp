#include "cropnav/core/camera_model.hpp"

#include <cmath>

namespace cropnav {

CameraInRobot camera_in_robot(const CameraMount& mount) {
  const double c = std::cos(mount.tilt_rad);
  const double s = std::sin(mount.tilt_rad);
  // Forward: optical axis z_C = (c, 0, -s), image right x_C = -y_R, image down
  // y_C = z_C x x_C = (-s, 0, -c). Backward: the same yawed by 180 degrees.
  const double f = mount.faces_backward ? -1.0 : 1.0;
  const Vec3 x_c{0.0, -f, 0.0};
  const Vec3 y_c{-f * s, 0.0, -c};
  const Vec3 z_c{f * c, 0.0, -s};
  CameraInRobot out{};
  const Vec3 cols[3] = {x_c, y_c, z_c};
  for (int j = 0; j < 3; ++j) {
    out.R_robot_camera[0 * 3 + j] = cols[j].x;
    out.R_robot_camera[1 * 3 + j] = cols[j].y;
    out.R_robot_camera[2 * 3 + j] = cols[j].z;
  }
  out.t_robot_camera = Vec3{mount.x_m, mount.y_m, mount.z_m};
  return out;
}

Vec3 robot_to_camera(const CameraMount& mount, const Vec3& p_robot) {
  const CameraInRobot pose = camera_in_robot(mount);
  const double d[3] = {p_robot.x - pose.t_robot_camera.x, p_robot.y - pose.t_robot_camera.y,
                       p_robot.z - pose.t_robot_camera.z};
  const double* R = pose.R_robot_camera;
  // p_C = R^T (p_R - t)
  return Vec3{R[0] * d[0] + R[3] * d[1] + R[6] * d[2], R[1] * d[0] + R[4] * d[1] + R[7] * d[2],
              R[2] * d[0] + R[5] * d[1] + R[8] * d[2]};
}

Vec3 camera_to_robot(const CameraMount& mount, const Vec3& p_camera) {
  const CameraInRobot pose = camera_in_robot(mount);
  const double* R = pose.R_robot_camera;
  return Vec3{R[0] * p_camera.x + R[1] * p_camera.y + R[2] * p_camera.z + pose.t_robot_camera.x,
              R[3] * p_camera.x + R[4] * p_camera.y + R[5] * p_camera.z + pose.t_robot_camera.y,
              R[6] * p_camera.x + R[7] * p_camera.y + R[8] * p_camera.z + pose.t_robot_camera.z};
}

bool project_robot_point(const CameraSetup& camera, const Vec3& p_robot, double& u_px,
                         double& v_px) {
  const Vec3 p = robot_to_camera(camera.mount, p_robot);
  if (p.z <= 1e-9) return false;
  u_px = camera.intrinsics.cx_px + camera.intrinsics.fx_px * p.x / p.z;
  v_px = camera.intrinsics.cy_px + camera.intrinsics.fy_px * p.y / p.z;
  return true;
}

bool pixel_to_ground(const CameraSetup& camera, double u_px, double v_px, Vec3& p_robot) {
  const double x = (u_px - camera.intrinsics.cx_px) / camera.intrinsics.fx_px;
  const double y = (v_px - camera.intrinsics.cy_px) / camera.intrinsics.fy_px;
  const double denom = std::sin(camera.mount.tilt_rad) + y * std::cos(camera.mount.tilt_rad);
  if (denom <= 1e-9) return false;  // at or above the horizon
  const double depth_m = camera.mount.z_m / denom;
  p_robot = camera_to_robot(camera.mount, Vec3{x * depth_m, y * depth_m, depth_m});
  p_robot.z = 0.0;  // exact by construction; remove rounding
  return true;
}

double ground_depth_m(const CameraMount& mount, double y_normalised) {
  return mount.z_m / (std::sin(mount.tilt_rad) + y_normalised * std::cos(mount.tilt_rad));
}

double lateral_shift_px(const CameraSetup& camera, double delta_m, double v_px) {
  const double y = (v_px - camera.intrinsics.cy_px) / camera.intrinsics.fy_px;
  return camera.intrinsics.fx_px * delta_m *
         (std::sin(camera.mount.tilt_rad) + y * std::cos(camera.mount.tilt_rad)) / camera.mount.z_m;
}

}  // namespace cropnav
