#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/core/camera_model.hpp"

using namespace cropnav;

namespace {
CameraSetup camera(bool back, double tilt_deg) {
  CameraSetup c;
  c.mount.x_m = back ? -0.4 : 0.4;
  c.mount.z_m = 0.7;
  c.mount.tilt_rad = tilt_deg * M_PI / 180.0;
  c.mount.faces_backward = back;
  c.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * M_PI / 180.0);
  return c;
}
}  // namespace

TEST_CASE("the optical axis hits the ground at t_z / tan(tilt) ahead of the camera", "[camera]") {
  for (bool back : {false, true}) {
    for (double tilt : {60.0, 75.0, 90.0}) {
      const CameraSetup c = camera(back, tilt);
      Vec3 ground;
      REQUIRE(pixel_to_ground(c, c.intrinsics.cx_px, c.intrinsics.cy_px, ground));
      const double ahead = 0.7 / std::tan(tilt * M_PI / 180.0);
      CHECK(ground.x == Approx(back ? -0.4 - ahead : 0.4 + ahead).margin(1e-9));
      CHECK(ground.y == Approx(0.0).margin(1e-12));
    }
  }
}

TEST_CASE("image right is the robot's right for the front camera, its left for the back one",
          "[camera]") {
  double u = 0, v = 0;
  REQUIRE(project_robot_point(camera(false, 75), {1.0, -0.2, 0.0}, u, v));
  CHECK(u > 319.5);  // a point to the robot's right (y < 0) appears right of centre
  REQUIRE(project_robot_point(camera(true, 75), {-1.0, 0.2, 0.0}, u, v));
  CHECK(u > 319.5);  // seen from the back camera, the robot's left is image right
  // Farther away is higher in the image (smaller v).
  double v_near = 0, v_far = 0;
  project_robot_point(camera(false, 75), {0.8, 0, 0}, u, v_near);
  project_robot_point(camera(false, 75), {1.2, 0, 0}, u, v_far);
  CHECK(v_far < v_near);
}

TEST_CASE("projection and back-projection are inverse; depth follows the design formula",
          "[camera]") {
  for (bool back : {false, true}) {
    const CameraSetup c = camera(back, 70);
    for (double u : {10.0, 320.0, 600.0}) {
      for (double v : {200.0, 300.0, 470.0}) {
        Vec3 g;
        REQUIRE(pixel_to_ground(c, u, v, g));
        double u2 = 0, v2 = 0;
        REQUIRE(project_robot_point(c, g, u2, v2));
        CHECK(u2 == Approx(u).margin(1e-9));
        CHECK(v2 == Approx(v).margin(1e-9));
        const double y = (v - c.intrinsics.cy_px) / c.intrinsics.fy_px;
        CHECK(robot_to_camera(c.mount, g).z == Approx(ground_depth_m(c.mount, y)));
      }
    }
  }
}

TEST_CASE("the lateral shift formula matches the projection of a shifted ground point",
          "[camera]") {
  const CameraSetup c = camera(false, 75);
  Vec3 g;
  REQUIRE(pixel_to_ground(c, 320.0, 400.0, g));
  double u_shifted = 0, v_shifted = 0;
  // delta to the robot's right moves the point to image right.
  REQUIRE(project_robot_point(c, {g.x, g.y - 0.5, 0.0}, u_shifted, v_shifted));
  CHECK(v_shifted == Approx(400.0));
  CHECK(u_shifted - 320.0 == Approx(lateral_shift_px(c, 0.5, 400.0)));
}
