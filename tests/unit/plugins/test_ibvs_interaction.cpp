// The interaction matrix and the robot-to-camera twist of the `ibvs` law against finite
// differences of the projected row feature (DESIGN.md section 6 asks for exactly this test).
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/ibvs/servo_law.hpp"

using namespace cropnav;

namespace {

constexpr double kDeg = M_PI / 180.0;

CameraSetup make_camera(double tilt_deg, bool back) {
  CameraSetup c;
  c.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * kDeg);
  c.mount = CameraMount{back ? -0.4 : 0.4, 0.0, 0.7, tilt_deg * kDeg, back};
  return c;
}

/// Feature of the image line through two camera-frame points (the image of a ground line).
RowFeature feature_of(const Eigen::Vector3d& a_c, const Eigen::Vector3d& b_c,
                      const CameraIntrinsics& K) {
  const double ua = K.cx_px + K.fx_px * a_c.x() / a_c.z(),
               va = K.cy_px + K.fy_px * a_c.y() / a_c.z();
  const double ub = K.cx_px + K.fx_px * b_c.x() / b_c.z(),
               vb = K.cy_px + K.fy_px * b_c.y() / b_c.z();
  const double b = (ub - ua) / (vb - va);
  return row_feature_from_line(ua - b * va, b, K);
}

Eigen::Vector3d to_eigen(const Vec3& v) { return {v.x, v.y, v.z}; }

/// Two points of the ground line y_R = offset + slope·|x_R|, in the camera frame.
void ground_line_in_camera(const CameraSetup& cam, double offset_m, double slope,
                           Eigen::Vector3d& a_c, Eigen::Vector3d& b_c) {
  const double sign = cam.mount.faces_backward ? -1.0 : 1.0;
  const double x0 = sign * 1.0, x1 = sign * 1.6;  // in front of that camera
  // Lateral position as a function of the distance from the robot, so front and back mirror.
  a_c = to_eigen(robot_to_camera(cam.mount, Vec3{x0, offset_m + slope * std::abs(x0), 0.0}));
  b_c = to_eigen(robot_to_camera(cam.mount, Vec3{x1, offset_m + slope * std::abs(x1), 0.0}));
}

/// Points seen from a camera moved by twist·dt (twist in its own frame).
Eigen::Vector3d moved(const Eigen::Vector3d& p_c, const ibvs::Vector6d& twist, double dt) {
  const Eigen::Vector3d v = twist.head<3>(), w = twist.tail<3>();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (w.norm() > 0) R = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix();
  return R.transpose() * (p_c - v * dt);
}

Eigen::Vector3d feature_vector(const RowFeature& s) { return {s.x, s.y, s.theta_rad}; }

}  // namespace

TEST_CASE("ibvs: camera axes agree with the core camera model", "[ibvs]") {
  for (bool back : {false, true}) {
    const CameraSetup cam = make_camera(70.0, back);
    const Eigen::Matrix3d R = ibvs::rotation_robot_camera(cam.mount);
    const CameraInRobot core = camera_in_robot(cam.mount);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        CHECK(R(r, c) == Approx(core.R_robot_camera[r * 3 + c]).margin(1e-12));
  }
}

TEST_CASE("ibvs: T_v, T_omega match DESIGN.md section 6", "[ibvs]") {
  const double rho = 75.0 * kDeg, s = std::sin(rho), c = std::cos(rho);
  const ibvs::Matrix6x2d Tf = ibvs::robot_to_camera_twist(make_camera(75.0, false).mount);
  const ibvs::Matrix6x2d Tb = ibvs::robot_to_camera_twist(make_camera(75.0, true).mount);
  ibvs::Vector6d tv_f, tw, tv_b;
  tv_f << 0, -s, c, 0, 0, 0;
  tv_b << 0, s, -c, 0, 0, 0;
  tw << -0.4, 0, 0, 0, -c, -s;
  CHECK((Tf.col(0) - tv_f).norm() < 1e-12);
  CHECK((Tf.col(1) - tw).norm() < 1e-12);
  CHECK((Tb.col(0) - tv_b).norm() < 1e-12);
  CHECK((Tb.col(1) - tw).norm() < 1e-12);
}

TEST_CASE("ibvs: each interaction-matrix row matches finite differences", "[ibvs]") {
  struct Line {
    double offset_m, slope;
    RowFeature::Border border;
  };
  // Rows straight ahead, leaning either way (bottom border) and leaving through a side.
  const Line lines[] = {{0.0, 0.0, RowFeature::Border::kBottom},
                        {0.12, -0.15, RowFeature::Border::kBottom},
                        {-0.1, 0.2, RowFeature::Border::kBottom},
                        // Out of view at the bottom row: P on a side border.
                        {1.0, -1.0, RowFeature::Border::kLeft},
                        {-1.0, 1.0, RowFeature::Border::kRight}};
  const double dt = 1e-6;
  int checked = 0;
  for (double tilt_deg : {55.0, 75.0, 89.0}) {
    for (bool back : {false, true}) {
      const CameraSetup cam = make_camera(tilt_deg, back);
      for (const Line& line : lines) {
        Eigen::Vector3d a, b;
        ground_line_in_camera(cam, line.offset_m, line.slope, a, b);
        const RowFeature s0 = feature_of(a, b, cam.intrinsics);
        // Back camera: image left/right are the robot's right/left.
        RowFeature::Border expected = line.border;
        if (back && expected == RowFeature::Border::kLeft)
          expected = RowFeature::Border::kRight;
        else if (back && expected == RowFeature::Border::kRight)
          expected = RowFeature::Border::kLeft;
        INFO("tilt " << tilt_deg << " back " << back << " offset " << line.offset_m);
        REQUIRE(static_cast<int>(s0.border) == static_cast<int>(expected));
        const Eigen::Matrix<double, 3, 6> L =
            ibvs::feature_interaction(s0, cam.mount.tilt_rad, cam.mount.z_m);
        for (int k = 0; k < 6; ++k) {
          ibvs::Vector6d twist = ibvs::Vector6d::Zero();
          twist(k) = 1.0;
          const RowFeature sp =
              feature_of(moved(a, twist, dt), moved(b, twist, dt), cam.intrinsics);
          const RowFeature sm =
              feature_of(moved(a, -twist, dt), moved(b, -twist, dt), cam.intrinsics);
          const Eigen::Vector3d fd = (feature_vector(sp) - feature_vector(sm)) / (2 * dt);
          const Eigen::Vector3d an = L.col(k);
          INFO("dof " << k << " fd " << fd.transpose() << " analytic " << an.transpose());
          CHECK((fd - an).norm() < 1e-5 * (1.0 + an.norm()));
          ++checked;
        }
      }
    }
  }
  CHECK(checked == 3 * 2 * 5 * 6);
}

TEST_CASE("ibvs: the bare point row is not the border feature's derivative", "[ibvs]") {
  // Why servo_law.hpp adds tan Θ · L_y: with a leaning row the plain point row is off.
  const CameraSetup cam = make_camera(75.0, false);
  Eigen::Vector3d a, b;
  ground_line_in_camera(cam, 0.1, -0.3, a, b);
  const RowFeature s0 = feature_of(a, b, cam.intrinsics);
  const double Z = ibvs::ground_depth(s0.y, cam.mount.tilt_rad, cam.mount.z_m);
  const ibvs::RowVector6d point = ibvs::point_row_x(s0.x, s0.y, Z);
  ibvs::Vector6d twist = ibvs::Vector6d::Zero();
  twist(1) = 1.0;  // camera moves along its y axis
  const double dt = 1e-6;
  const double fd = (feature_of(moved(a, twist, dt), moved(b, twist, dt), cam.intrinsics).x -
                     feature_of(moved(a, -twist, dt), moved(b, -twist, dt), cam.intrinsics).x) /
                    (2 * dt);
  CHECK(std::abs(fd - point(1)) > 0.05);
}

TEST_CASE("ibvs: robot-velocity Jacobian J = L·T matches finite differences", "[ibvs]") {
  const double dt = 1e-6;
  for (double tilt_deg : {60.0, 75.0, 85.0}) {
    for (bool back : {false, true}) {
      const CameraSetup cam = make_camera(tilt_deg, back);
      const double offset = 0.08, slope = 0.1;
      // Ground line points in R; the robot moves by (v dt, ω dt) in the plane.
      auto feature_after = [&](double dx, double dyaw) {
        const double c = std::cos(dyaw), s = std::sin(dyaw);
        auto in_new = [&](double x, double y) {  // point of the old frame in the moved frame
          const double px = x - dx, py = y;
          return Vec3{c * px + s * py, -s * px + c * py, 0.0};
        };
        const double sign = back ? -1.0 : 1.0;
        const Vec3 pa = robot_to_camera(cam.mount, in_new(sign * 1.0, offset + slope * sign * 1.0));
        const Vec3 pb = robot_to_camera(cam.mount, in_new(sign * 1.6, offset + slope * sign * 1.6));
        return feature_of(to_eigen(pa), to_eigen(pb), cam.intrinsics);
      };
      const RowFeature s0 = feature_after(0, 0);
      const Eigen::Matrix<double, 3, 6> L =
          ibvs::feature_interaction(s0, cam.mount.tilt_rad, cam.mount.z_m);
      const Eigen::Matrix<double, 3, 2> J = L * ibvs::robot_to_camera_twist(cam.mount);
      const Eigen::Vector3d fd_v =
          (feature_vector(feature_after(dt, 0)) - feature_vector(feature_after(-dt, 0))) / (2 * dt);
      const Eigen::Vector3d fd_w =
          (feature_vector(feature_after(0, dt)) - feature_vector(feature_after(0, -dt))) / (2 * dt);
      INFO("tilt " << tilt_deg << " back " << back);
      INFO("J_v " << J.col(0).transpose() << " fd " << fd_v.transpose());
      INFO("J_w " << J.col(1).transpose() << " fd " << fd_w.transpose());
      CHECK((fd_v - J.col(0)).norm() < 1e-5);
      CHECK((fd_w - J.col(1)).norm() < 1e-5);
    }
  }
}

TEST_CASE("ibvs: line angles wrap to [-pi/2, pi/2)", "[ibvs]") {
  CHECK(ibvs::wrap_line_angle(0.1) == Approx(0.1));
  CHECK(ibvs::wrap_line_angle(M_PI + 0.1) == Approx(0.1));
  CHECK(ibvs::wrap_line_angle(-M_PI + 0.1) == Approx(0.1));
  CHECK(ibvs::wrap_line_angle(M_PI / 2 + 0.1) == Approx(-M_PI / 2 + 0.1));
}
