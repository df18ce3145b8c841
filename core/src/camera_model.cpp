#include "cropnav/core/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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

void distort_normalised(const CameraIntrinsics& K, double x, double y, double& x_d, double& y_d) {
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (K.k1 + r2 * K.k2);
  x_d = x * radial + 2.0 * K.p1 * x * y + K.p2 * (r2 + 2.0 * x * x);
  y_d = y * radial + K.p1 * (r2 + 2.0 * y * y) + 2.0 * K.p2 * x * y;
}

bool undistort_normalised(const CameraIntrinsics& K, double x_d, double y_d, double& x, double& y) {
  x = x_d;
  y = y_d;
  if (!K.distorted()) return true;
  // Newton on F(x, y) = distort(x, y) - (x_d, y_d): quadratic convergence, where the
  // fixed-point iteration crawls near the image corners of a strong lens.
  for (int it = 0; it < 30; ++it) {
    double fx, fy;
    distort_normalised(K, x, y, fx, fy);
    fx -= x_d;
    fy -= y_d;
    if (fx * fx + fy * fy < 1e-26) return true;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (K.k1 + r2 * K.k2);
    const double dradial_dr2 = K.k1 + 2.0 * K.k2 * r2;
    const double a = radial + 2.0 * x * x * dradial_dr2 + 2.0 * K.p1 * y + 6.0 * K.p2 * x;
    const double b = 2.0 * x * y * dradial_dr2 + 2.0 * K.p1 * x + 2.0 * K.p2 * y;
    const double c = b;  // d y_d / d x equals d x_d / d y for this model
    const double d = radial + 2.0 * y * y * dradial_dr2 + 6.0 * K.p1 * y + 2.0 * K.p2 * x;
    const double det = a * d - b * c;
    if (!(std::fabs(det) > 1e-12)) return false;
    x -= (d * fx - b * fy) / det;
    y -= (a * fy - c * fx) / det;
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
  }
  double fx, fy;
  distort_normalised(K, x, y, fx, fy);
  return (fx - x_d) * (fx - x_d) + (fy - y_d) * (fy - y_d) < 1e-16;
}

void distort_pixel(const CameraIntrinsics& K, double u_px, double v_px, double& u_d_px,
                   double& v_d_px) {
  double x_d, y_d;
  distort_normalised(K, (u_px - K.cx_px) / K.fx_px, (v_px - K.cy_px) / K.fy_px, x_d, y_d);
  u_d_px = K.cx_px + K.fx_px * x_d;
  v_d_px = K.cy_px + K.fy_px * y_d;
}

bool undistort_pixel(const CameraIntrinsics& K, double u_d_px, double v_d_px, double& u_px,
                     double& v_px) {
  double x, y;
  const bool ok =
      undistort_normalised(K, (u_d_px - K.cx_px) / K.fx_px, (v_d_px - K.cy_px) / K.fy_px, x, y);
  u_px = K.cx_px + K.fx_px * x;
  v_px = K.cy_px + K.fy_px * y;
  return ok;
}

bool distortion_invertible(const CameraIntrinsics& K, std::string* why) {
  if (!K.distorted()) return true;
  // Largest undistorted radius the image can need: the corner's distorted radius, with margin
  // for tangential terms. The radial map r -> r (1 + k1 r^2 + k2 r^4) must keep rising to there.
  const double cu = std::max(K.cx_px, K.width_px - 1.0 - K.cx_px) / K.fx_px;
  const double cv = std::max(K.cy_px, K.height_px - 1.0 - K.cy_px) / K.fy_px;
  const double corner_d = std::sqrt(cu * cu + cv * cv);
  double r = 0.0, r_d_prev = 0.0;
  for (int i = 1; i <= 4000; ++i) {
    r = 4.0 * i / 4000.0;  // up to r = 4 (a 150-degree diagonal field of view)
    const double r2 = r * r;
    const double r_d = r * (1.0 + r2 * (K.k1 + r2 * K.k2));
    if (r_d <= r_d_prev) {
      if (why) {
        *why = "the lens distortion (k1 " + std::to_string(K.k1) + ", k2 " + std::to_string(K.k2) +
               ") folds over at normalised radius " + std::to_string(r_d_prev) +
               ", inside the image (corner at " + std::to_string(corner_d) + ")";
      }
      return false;
    }
    if (r_d > 1.2 * corner_d + 0.05) break;  // beyond the corners with margin
    r_d_prev = r_d;
  }
  return true;
}

bool project_robot_point(const CameraSetup& camera, const Vec3& p_robot, double& u_px,
                         double& v_px) {
  const Vec3 p = robot_to_camera(camera.mount, p_robot);
  if (p.z <= 1e-9) return false;
  const CameraIntrinsics& K = camera.intrinsics;
  if (!K.distorted()) {
    u_px = K.cx_px + K.fx_px * p.x / p.z;
    v_px = K.cy_px + K.fy_px * p.y / p.z;
    return true;
  }
  double x_d, y_d;
  distort_normalised(K, p.x / p.z, p.y / p.z, x_d, y_d);
  u_px = K.cx_px + K.fx_px * x_d;
  v_px = K.cy_px + K.fy_px * y_d;
  return true;
}

bool pixel_to_ground(const CameraSetup& camera, double u_px, double v_px, Vec3& p_robot) {
  double x = (u_px - camera.intrinsics.cx_px) / camera.intrinsics.fx_px;
  double y = (v_px - camera.intrinsics.cy_px) / camera.intrinsics.fy_px;
  if (camera.intrinsics.distorted() && !undistort_normalised(camera.intrinsics, x, y, x, y)) {
    return false;
  }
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
