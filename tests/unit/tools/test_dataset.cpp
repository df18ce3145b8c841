// The CRBD-form ground truth of a synthetic view (cropnav/tools/dataset.hpp) against the
// camera model: straight, evenly spaced rows on flat ground seen by a level camera.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/tools/dataset.hpp"

using namespace cropnav;
using namespace cropnav::tools;

namespace {

CameraSetup test_camera() {
  CameraSetup camera;
  camera.mount.x_m = 0.4;
  camera.mount.z_m = 0.8;
  camera.mount.tilt_rad = 55.0 * M_PI / 180.0;
  camera.intrinsics = CameraIntrinsics::from_hfov(640, 480, 80.0 * M_PI / 180.0);
  return camera;
}

// Rows along +x at y = k * spacing (k = 0..n-1), 5 cm steps over [0, length].
std::vector<GroundTruthRow> straight_rows(int n, double spacing_m, double length_m) {
  std::vector<GroundTruthRow> rows(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    for (double x = 0.0; x <= length_m + 1e-9; x += 0.05) {
      rows[static_cast<std::size_t>(k)].x_m.push_back(x);
      rows[static_cast<std::size_t>(k)].y_m.push_back(k * spacing_m);
    }
  }
  return rows;
}

void robot_at(double x, double y, double T[16]) {
  for (int i = 0; i < 16; ++i) T[i] = (i % 5 == 0) ? 1.0 : 0.0;
  T[3] = x;
  T[7] = y;
}

}  // namespace

TEST_CASE("synthetic ground truth puts each row where the camera model projects it", "[dataset]") {
  const CameraSetup camera = test_camera();
  const auto rows = straight_rows(5, 0.5, 20.0);
  double T[16];
  robot_at(2.0, 1.0 + 0.1, T);  // over row 2, 10 cm to its left
  DatasetOptions options;
  CrbdGroundTruth gt;
  std::string why;
  REQUIRE(crbd_ground_truth_for_view(camera, T, rows, 640, 480, options, gt, why));
  CHECK(gt.width == 640);
  CHECK(gt.height == 480);
  REQUIRE(gt.v0 < 300);
  // Row 2 lies 0.1 m to the robot's right; rows 1 and 3 one spacing beside it. Check every
  // 20th image row with ground truth against the projection of the ground point there.
  int checked = 0;
  for (int v = gt.v0; v < gt.height; v += 20) {
    Vec3 ground;
    REQUIRE(pixel_to_ground(camera, 319.5, v, ground));
    for (int k : {-1, 0, 1}) {
      // Row 2 + k is at y_R = -0.1 + k * 0.5: in the image, further left (smaller u) is
      // positive y_R, so the data set's k (growing to the right) is minus the row offset.
      double u = 0.0, v_px = 0.0;
      REQUIRE(project_robot_point(camera, Vec3{ground.x, -0.1 + k * 0.5, 0.0}, u, v_px));
      CHECK(v_px == Approx(v).margin(1e-6));
      CHECK(gt.u(-k, v) == Approx(u).margin(0.05));
    }
    ++checked;
  }
  CHECK(checked > 5);
  // The tracked row (k = 0) is the one nearest the bottom centre.
  CHECK(std::fabs(gt.u(0, gt.height - 1) - 319.5) < 0.5 * gt.spacing(gt.height - 1));
}

TEST_CASE("synthetic ground truth scales with the output image and reads back as a .crp",
          "[dataset]") {
  const CameraSetup camera = test_camera();
  const auto rows = straight_rows(5, 0.5, 20.0);
  double T[16];
  robot_at(2.0, 1.0, T);
  DatasetOptions options;
  CrbdGroundTruth full, half;
  std::string why;
  REQUIRE(crbd_ground_truth_for_view(camera, T, rows, 640, 480, options, full, why));
  REQUIRE(crbd_ground_truth_for_view(camera, T, rows, 320, 240, options, half, why));
  // Output pixel-centre v' at half scale is camera row 2 v' + 0.5; spacing halves.
  for (int v = half.v0 + 5; v < 240; v += 30) {
    const int v_full = 2 * v + 1;  // nearest full-size row
    REQUIRE(v_full >= full.v0);
    CHECK(half.spacing(v) == Approx(0.5 * full.spacing(v_full)).epsilon(0.02));
  }
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "cropnav_test_dataset.crp";
  {
    std::ofstream out(path, std::ios::binary);
    out << crp_text(half);
  }
  CrbdGroundTruth back;
  std::string error;
  REQUIRE(read_crp(path.string(), 320, 240, back, error));
  REQUIRE(back.v0 == half.v0);
  for (int v = half.v0; v < 240; ++v) {
    CHECK(back.u(0, v) == Approx(half.u(0, v)).margin(1e-5));
    CHECK(back.spacing(v) == Approx(half.spacing(v)).margin(1e-5));
  }
  std::filesystem::remove(path);
}

TEST_CASE("a view with no row under the camera has no ground truth", "[dataset]") {
  const CameraSetup camera = test_camera();
  const auto rows = straight_rows(2, 0.5, 20.0);
  double T[16];
  robot_at(2.0, 30.0, T);  // far beside the field
  DatasetOptions options;
  CrbdGroundTruth gt;
  std::string why;
  CHECK_FALSE(crbd_ground_truth_for_view(camera, T, rows, 640, 480, options, gt, why));
  CHECK_FALSE(why.empty());
  // Beyond the reach the rows are cut: a camera past the row end sees none of them.
  robot_at(25.0, 0.0, T);
  CHECK_FALSE(crbd_ground_truth_for_view(camera, T, rows, 640, 480, options, gt, why));
}
