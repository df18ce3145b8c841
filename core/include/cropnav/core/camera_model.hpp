// The pinhole camera model of DESIGN.md section 6, shared by the simulator, the navigation
// and the tests: robot frame R (x forward, y left, z up), camera frame C (x right, y down,
// z optical axis).
#pragma once

#include <string>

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

/// Brown-Conrady distortion of normalised coordinates (x, y) = (X/Z, Y/Z) of the ideal pinhole
/// to where the lens puts them: OpenCV's model with k1, k2, p1, p2.
void distort_normalised(const CameraIntrinsics& K, double x, double y, double& x_d, double& y_d);
/// Its inverse (Newton's method from x_d, y_d). Returns false when it does not converge (a
/// point beyond where the model folds over).
bool undistort_normalised(const CameraIntrinsics& K, double x_d, double y_d, double& x, double& y);
/// Pixel of the ideal pinhole image with the same fx, fy, cx, cy -> pixel of the distorted one.
void distort_pixel(const CameraIntrinsics& K, double u_px, double v_px, double& u_d_px,
                   double& v_d_px);
/// Pixel of the distorted image -> pixel of the rectified (ideal pinhole, same K) image. False
/// when the inversion does not converge.
bool undistort_pixel(const CameraIntrinsics& K, double u_d_px, double v_d_px, double& u_px,
                     double& v_px);
/// True when the distortion is one-to-one over the whole image: the radial factor's
/// derivative stays positive out to the image corners. Returns the reason otherwise.
bool distortion_invertible(const CameraIntrinsics& K, std::string* why = nullptr);

/// Projects a point given in R to pixels, through the lens distortion. Returns false when it is
/// behind the camera.
bool project_robot_point(const CameraSetup& camera, const Vec3& p_robot, double& u_px,
                         double& v_px);

/// Intersects the ray of pixel (u, v) (of the distorted image: undistorted first) with the
/// ground plane z_R = 0. Returns false when the ray
/// does not hit the ground in front of the camera.
bool pixel_to_ground(const CameraSetup& camera, double u_px, double v_px, Vec3& p_robot);

/// Depth of the ground seen at normalised image row y: Z = t_z / (sin(tilt) + y cos(tilt)).
double ground_depth_m(const CameraMount& mount, double y_normalised);

/// Horizontal image shift (pixels, ideal pinhole: the rectified image) of a lateral ground
/// offset delta_m at the depth of image row v_px: du = fx * delta * (sin(tilt) + y cos(tilt)) /
/// t_z.
double lateral_shift_px(const CameraSetup& camera, double delta_m, double v_px);

}  // namespace cropnav
