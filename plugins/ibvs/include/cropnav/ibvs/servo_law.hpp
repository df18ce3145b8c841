// The image-based visual-servoing law of DESIGN.md section 6 (Cherubini, Chaumette, Oriolo),
// header-only so the unit tests check exactly the code the plugin runs.
//
// Frames: robot R (x forward, y left, z up), camera C (x right, y down, z optical axis).
// Feature s = (X, Y, Θ) in normalised image coordinates; Θ is measured from the image's upward
// vertical, positive when the row leans right going up (see RowFeature in types.hpp). With that
// convention the line's normal is (cos Θ, sin Θ), i.e. Θ is exactly the θ of Chaumette's
// (ρ, θ) line parameterisation, so Cherubini's L_Θ row applies unchanged.
//
// P is not a fixed 3-D point: it is where the line meets an image border, so it slides along
// the line. On the bottom border (Y fixed) Ẋ = ẋ_P + tan Θ · ẏ_P; on a side border (X fixed)
// Ẏ = ẏ_P + cot Θ · ẋ_P, where (ẋ_P, ẏ_P) is the standard point motion. The finite-difference
// test (tests/unit/plugins/test_ibvs_interaction.cpp) shows this, not the bare point row, is
// the derivative of the projected feature.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "cropnav/core/types.hpp"

namespace cropnav::ibvs {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using RowVector6d = Eigen::Matrix<double, 1, 6>;
using Matrix6x2d = Eigen::Matrix<double, 6, 2>;

/// Camera axes expressed in R (columns x_C, y_C, z_C) for a mount pitched down by tilt_rad and
/// yawed by 180° when it faces backward.
inline Eigen::Matrix3d rotation_robot_camera(const CameraMount& mount) {
  const double s = std::sin(mount.tilt_rad), c = std::cos(mount.tilt_rad);
  const double f = mount.faces_backward ? -1.0 : 1.0;  // yaw 180° flips x_R and y_R
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0.0, -f, 0.0);     // image right
  R.col(1) = Eigen::Vector3d(-f * s, 0.0, -c);  // image down
  R.col(2) = Eigen::Vector3d(f * c, 0.0, -s);   // optical axis
  return R;
}

/// Columns T_v and T_ω: the camera twist (v_C, ω_C) in C produced by a unit forward speed and
/// a unit yaw rate of the robot. Front: T_v = (0, -sin ρ, cos ρ, 0, 0, 0),
/// T_ω = (-t_x, 0, 0, 0, -cos ρ, -sin ρ); back (t_x < 0 in R): T_v = (0, sin ρ, -cos ρ, 0,0,0),
/// T_ω = (-|t_x|, 0, 0, 0, -cos ρ, -sin ρ) — the matrices of DESIGN.md section 6.
inline Matrix6x2d robot_to_camera_twist(const CameraMount& mount) {
  const Eigen::Matrix3d R = rotation_robot_camera(mount);
  const Eigen::Vector3d p(mount.x_m, mount.y_m, mount.z_m);
  Matrix6x2d T;
  // v: the camera origin moves with the robot origin.
  T.block<3, 1>(0, 0) = R.transpose() * Eigen::Vector3d::UnitX();
  T.block<3, 1>(3, 0).setZero();
  // ω: the camera origin moves by ω × p, and the camera turns about z_R.
  T.block<3, 1>(0, 1) = R.transpose() * Eigen::Vector3d::UnitZ().cross(p);
  T.block<3, 1>(3, 1) = R.transpose() * Eigen::Vector3d::UnitZ();
  return T;
}

/// Depth of the ground plane seen at normalised image row y: Z = t_z / (sin ρ + y cos ρ).
inline double ground_depth(double y, double tilt_rad, double height_m) {
  return height_m / (std::sin(tilt_rad) + y * std::cos(tilt_rad));
}

/// Interaction row of the x coordinate of a fixed 3-D point at depth Z.
inline RowVector6d point_row_x(double x, double y, double Z) {
  RowVector6d L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y;
  return L;
}
/// Interaction row of the y coordinate of a fixed 3-D point at depth Z.
inline RowVector6d point_row_y(double x, double y, double Z) {
  RowVector6d L;
  L << 0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

/// Cherubini's row for the angle of a ground line through (x, y), camera at height t_z with
/// tilt ρ (the ground plane is 1/Z = (sin ρ + y cos ρ)/t_z).
inline RowVector6d line_angle_row(double x, double y, double theta_rad, double tilt_rad,
                                  double height_m) {
  const double C = std::cos(theta_rad), S = std::sin(theta_rad);
  const double lambda = std::cos(tilt_rad) * C / height_m;
  const double rho = y * S + x * C;  // distance term of the (ρ, θ) line
  RowVector6d L;
  L << lambda * C, lambda * S, -lambda * rho, -rho * C, -rho * S, -1.0;
  return L;
}

/// Interaction matrix of the border feature: rows X, Y, Θ. The coordinate held by the border
/// has a zero row; the other includes the sliding of P along the line.
inline Eigen::Matrix<double, 3, 6> feature_interaction(const RowFeature& s, double tilt_rad,
                                                       double height_m) {
  const double Z = ground_depth(s.y, tilt_rad, height_m);
  const RowVector6d Lx = point_row_x(s.x, s.y, Z);
  const RowVector6d Ly = point_row_y(s.x, s.y, Z);
  Eigen::Matrix<double, 3, 6> L;
  if (s.border == RowFeature::Border::kBottom) {
    L.row(0) = Lx + std::tan(s.theta_rad) * Ly;
    L.row(1).setZero();
  } else {
    L.row(0).setZero();
    L.row(1) = Ly + Lx / std::tan(s.theta_rad);
  }
  L.row(2) = line_angle_row(s.x, s.y, s.theta_rad, tilt_rad, height_m);
  return L;
}

// wrap_line_angle() and bottom_row_y() are the core's (types.hpp), shared with the navigation.
using ::cropnav::bottom_row_y;
using ::cropnav::wrap_line_angle;

struct ServoResult {
  double omega_radps = 0.0;      // unclamped
  Eigen::Vector2d error;         // (X or Y - Y*, Θ)
  Eigen::Vector2d J_v, J_omega;  // feature Jacobian columns
  bool singular = false;         // J_ω vanished: no rotation changes the feature
};

/// ω = −J_ω⁺ (λ e + J_v v*). Row controller (P on the bottom border) servos (X, Θ) to (0, 0);
/// column controller (P on a side border) servos (Y, Θ) to (bottom row, 0), which walks P
/// down the side to the bottom corner where the row controller takes over.
///
/// The angle weights scale the Θ row of the controlled pair in the least-squares sense
/// (ω minimises |W(λe + J_v v* + J_ω ω)| with W = diag(1, weight)).
/// `row_angle_weight` < 1 favours the lateral error: servoing the point P (ahead of the robot in
/// the direction of travel) onto the row has stable zero dynamics, while the (X, Θ) pair at
/// weight 1 crawls onto a row seen half a row-spacing off (Θ's perspective lean cancels X).
/// `column_angle_weight` scales the Θ row of the column controller (1: the design's (Y, Θ)
/// pair). With one input and two errors the pseudo-inverse only minimises |λe + J ω|, and for
/// the column pair that has a spurious equilibrium: the robot drives parallel to a row half a
/// row-spacing away, P on the side border, Y and Θ errors balancing (found by the kinematic
/// field test in tests/unit/core/test_navigation.cpp). Servoing Y alone (weight 0, the
/// default) walks P down to the corner, where the row controller takes over.
/// `column_overshoot` puts the column target that far (normalised) below the bottom row: with
/// the target exactly on the corner, P settles there and the robot drives parallel to the row
/// without ever handing over to the row controller (also found by that test).
inline ServoResult servo(const RowFeature& s, const CameraMount& assumed_mount,
                         const CameraIntrinsics& K, double v_mps, double gain_x, double gain_theta,
                         double row_angle_weight = 1.0, double column_angle_weight = 0.0,
                         double column_overshoot = 0.1) {
  const Eigen::Matrix<double, 3, 6> L =
      feature_interaction(s, assumed_mount.tilt_rad, assumed_mount.z_m);
  const Matrix6x2d T = robot_to_camera_twist(assumed_mount);
  const bool bottom = s.border == RowFeature::Border::kBottom;
  Eigen::Matrix<double, 2, 6> Ls;
  Ls.row(0) = bottom ? L.row(0) : L.row(1);
  Ls.row(1) = L.row(2);
  const double angle_weight = bottom ? row_angle_weight : column_angle_weight;
  Ls.row(1) *= angle_weight;
  const Eigen::Matrix2d J = Ls * T;
  ServoResult r;
  r.J_v = J.col(0);
  r.J_omega = J.col(1);
  r.error(0) = bottom ? s.x : s.y - (bottom_row_y(K) + column_overshoot);
  r.error(1) = wrap_line_angle(s.theta_rad) * angle_weight;
  const double norm2 = r.J_omega.squaredNorm();
  if (!(norm2 > 1e-12)) {
    r.singular = true;
    return r;
  }
  const Eigen::Vector2d lambda_e(gain_x * r.error(0), gain_theta * r.error(1));
  r.omega_radps = -r.J_omega.dot(lambda_e + r.J_v * v_mps) / norm2;
  return r;
}

}  // namespace cropnav::ibvs
