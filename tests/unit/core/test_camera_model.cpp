#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/navigation.hpp"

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

namespace {
// A cheap wide lens: strong barrel distortion and a little decentring.
CameraSetup distorted_camera(bool back, double tilt_deg) {
  CameraSetup c = camera(back, tilt_deg);
  c.intrinsics.k1 = -0.3;
  c.intrinsics.k2 = 0.08;
  c.intrinsics.p1 = 0.002;
  c.intrinsics.p2 = -0.001;
  return c;
}

Detections row_seen_by(const CameraSetup& cam, double offset_m, double slope) {
  Detections d;
  for (double x = 0.6; x <= 2.0; x += 0.1) {
    double u, v;
    if (!project_robot_point(cam, Vec3{x, offset_m + slope * x, 0.0}, u, v)) continue;
    if (u < 0 || u > cam.intrinsics.width_px - 1 || v < 0 || v > cam.intrinsics.height_px - 1)
      continue;
    // A 3 cm plant's pixel area at its depth (the navigation wants a plant's worth of area).
    const double px_per_m = lateral_shift_px(cam, 1.0, v);
    d.plants.push_back({u, v, M_PI * 0.03 * 0.03 * px_per_m * px_per_m});
  }
  return d;
}

NavigationOutput one_tick(const CameraSetup& described, const Detections& seen,
                          GroundWindow& window) {
  const NavigationConfig config =
      NavigationConfig::from_params(defaults_of(navigation_parameters()));
  Navigation nav(config, described, camera(true, 70));
  const NavigationOutput out = nav.update(0.0, [&](CameraId id, Detections& d) {
    if (id != CameraId::kFront) return false;
    d = seen;
    return true;
  });
  window = nav.window();
  return out;
}
}  // namespace

TEST_CASE("lens distortion follows the Brown-Conrady formula and undistortion inverts it",
          "[camera][distortion]") {
  const CameraSetup c = distorted_camera(false, 70);
  const CameraIntrinsics& K = c.intrinsics;
  // A ground point, its pinhole normalised coordinates, and where the formula puts it.
  const Vec3 p{1.2, -0.35, 0.0};
  const Vec3 pc = robot_to_camera(c.mount, p);
  const double x = pc.x / pc.z, y = pc.y / pc.z;
  const double r2 = x * x + y * y;
  const double radial = 1.0 - 0.3 * r2 + 0.08 * r2 * r2;
  const double x_d = x * radial + 2 * 0.002 * x * y - 0.001 * (r2 + 2 * x * x);
  const double y_d = y * radial + 0.002 * (r2 + 2 * y * y) + 2 * -0.001 * x * y;
  double u, v;
  REQUIRE(project_robot_point(c, p, u, v));
  CHECK(u == Approx(K.cx_px + K.fx_px * x_d).margin(1e-9));
  CHECK(v == Approx(K.cy_px + K.fy_px * y_d).margin(1e-9));
  // Barrel: the point is pulled toward the centre.
  CHECK(std::hypot(u - K.cx_px, v - K.cy_px) < std::hypot(K.fx_px * x, K.fy_px * y));
  // Undistortion inverts distortion everywhere in the image, corners included.
  double worst_px = 0.0;
  for (double ud = 0; ud <= 639; ud += 31.95) {
    for (double vd = 0; vd <= 479; vd += 23.95) {
      double ui, vi, u2, v2;
      REQUIRE(undistort_pixel(K, ud, vd, ui, vi));
      distort_pixel(K, ui, vi, u2, v2);
      worst_px = std::max(worst_px, std::hypot(u2 - ud, v2 - vd));
    }
  }
  CHECK(worst_px < 0.01);
  // Back-projection through the lens finds the ground point again.
  Vec3 g;
  REQUIRE(pixel_to_ground(c, u, v, g));
  CHECK(g.x == Approx(p.x).margin(1e-6));
  CHECK(g.y == Approx(p.y).margin(1e-6));
  // Without distortion the pixel functions are the identity.
  double ui, vi;
  REQUIRE(undistort_pixel(K.rectified(), 17.0, 401.0, ui, vi));
  CHECK(ui == 17.0);
  CHECK(vi == 401.0);
}

TEST_CASE("a lens that folds over inside the image is refused", "[camera][distortion]") {
  CameraIntrinsics K = camera(false, 70).intrinsics;
  K.k1 = -1.0;  // r (1 - r^2) peaks at r = 0.58, inside the 0.88 corner
  std::string why;
  CHECK_FALSE(distortion_invertible(K, &why));
  CHECK_THAT(why, Catch::Contains("folds over"));
  K.k1 = -0.3;
  K.k2 = 0.08;
  CHECK(distortion_invertible(K));
}

TEST_CASE(
    "the navigation undistorts detections: a distorted camera sees the row where a pinhole "
    "does",
    "[camera][distortion][navigation]") {
  const CameraSetup lens = distorted_camera(false, 70);
  const CameraSetup pinhole = camera(false, 70);
  const double offset_m = 0.05, slope = 0.03;
  GroundWindow w_pinhole, w_lens, w_ignored;
  const NavigationOutput a = one_tick(pinhole, row_seen_by(pinhole, offset_m, slope), w_pinhole);
  const NavigationOutput b = one_tick(lens, row_seen_by(lens, offset_m, slope), w_lens);
  // The same detections handed to a navigation that is not told about the lens.
  const NavigationOutput c = one_tick(pinhole, row_seen_by(lens, offset_m, slope), w_ignored);
  REQUIRE(a.has_feature);
  REQUIRE(b.has_feature);
  REQUIRE(c.has_feature);
  CHECK(b.lateral_error == Approx(a.lateral_error).margin(1e-4));
  CHECK(b.feature.theta_rad == Approx(a.feature.theta_rad).margin(1e-4));
  CHECK(w_lens.offset_m == Approx(offset_m).margin(1e-3));
  CHECK(w_lens.slope == Approx(slope).margin(1e-3));
  // Ignoring the lens puts the row elsewhere, by far more than the tolerances above.
  CHECK(std::fabs(c.lateral_error - a.lateral_error) > 0.002);
  CHECK(std::fabs(c.feature.theta_rad - a.feature.theta_rad) > 0.002);
  CHECK(std::fabs(w_ignored.offset_m - offset_m) + std::fabs(w_ignored.slope - slope) > 0.01);
}
