// Rendering: a headless EGL context, and plants drawn exactly where the camera model of
// DESIGN.md section 6 projects them, for both cameras and two tilts.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/renderer.hpp"
#include "cropnav/simulator/terrain.hpp"
#include "sim_rig.hpp"

using namespace cropnav;
using cropnav::test::SimRig;

namespace {

struct Blob {
  double u = 0, v = 0;
  int area = 0;
  bool touches_border = false;
};

// ExG-style segmentation (2G - R - B) and 4-connected components.
std::vector<Blob> green_blobs(const ImageView& img) {
  const int w = img.width, h = img.height;
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1);
  std::vector<char> green(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = img.data + static_cast<std::size_t>(y) * img.stride_bytes;
    for (int x = 0; x < w; ++x) {
      const int r = row[3 * x], g = row[3 * x + 1], b = row[3 * x + 2];
      green[static_cast<std::size_t>(y) * w + x] = 2 * g - r - b > 40;
    }
  }
  std::vector<Blob> blobs;
  std::vector<int> stack;
  for (int start = 0; start < w * h; ++start) {
    if (!green[start] || label[start] >= 0) continue;
    Blob b;
    double su = 0, sv = 0;
    stack.assign(1, start);
    label[start] = static_cast<int>(blobs.size());
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const int x = p % w, y = p / w;
      su += x;
      sv += y;
      ++b.area;
      if (x == 0 || y == 0 || x == w - 1 || y == h - 1) b.touches_border = true;
      const int nb[4] = {x > 0 ? p - 1 : -1, x < w - 1 ? p + 1 : -1, y > 0 ? p - w : -1,
                         y < h - 1 ? p + w : -1};
      for (int q : nb) {
        if (q >= 0 && green[q] && label[q] < 0) {
          label[q] = static_cast<int>(blobs.size());
          stack.push_back(q);
        }
      }
    }
    b.u = su / b.area;
    b.v = sv / b.area;
    blobs.push_back(b);
  }
  return blobs;
}

}  // namespace

TEST_CASE("an EGL context comes up headless and renders a frame", "[render]") {
  SimRig rig("husky", cropnav::test::tiny_world(), 1);
  ImageView front;
  REQUIRE(rig.backend->grab(CameraId::kFront, front));
  REQUIRE_FALSE(front.empty());
  // Something was drawn: not a constant image.
  int lo = 255, hi = 0;
  for (int k = 0; k < front.width * front.height * 3; ++k) {
    lo = std::min<int>(lo, front.data[k]);
    hi = std::max<int>(hi, front.data[k]);
  }
  CHECK(hi - lo > 30);
  ImageView overview;
  REQUIRE(rig.backend->render_overview(400, overview));
  CHECK(std::max(overview.width, overview.height) == 400);
}

TEST_CASE("plants appear within 2 px of their pinhole projection", "[render]") {
  for (const double tilt_deg : {60.0, 80.0}) {
    for (const CameraId camera : {CameraId::kFront, CameraId::kBack}) {
      // One row of flat, symmetric rosettes 25 cm apart; the robot stands inside the row so
      // both cameras see plants.
      SimRig rig(
          "husky",
          {"field.rows=1", "field.row_length_m=4", "terrain.margin_m=2", "terrain.resolution_m=0.1",
           "plants.gap_min_m=0.25", "plants.gap_max_m=0.25", "plants.lateral_std_m=0",
           "plants.height_ratio=0", "plants.leaf_variation=0", "plants.radius_min_m=0.025",
           "plants.radius_max_m=0.025", "start.distance_m=-2", "start.lateral_offset_m=0.07"},
          1, {"front_camera.tilt_deg=" + std::to_string(tilt_deg)});
      const RobotDescription d = rig.robot->describe();
      const CameraSetup& setup = d.camera(camera);
      REQUIRE(setup.mount.tilt_rad == Approx(tilt_deg * M_PI / 180.0));
      ImageView frame;
      REQUIRE(rig.backend->grab(camera, frame));
      Pose3 pose;
      REQUIRE(rig.backend->true_pose(pose));
      double T[16];
      cropnav::test::pose_matrix(pose, T);
      const std::vector<Blob> blobs = green_blobs(frame);
      int checked = 0;
      for (const GroundTruthPlant& p : rig.backend->ground_truth()->plants) {
        // World -> robot: p_R = R^T (p_W - t); the ground is flat at z = 0.
        const double d_w[3] = {p.x_m - T[3], p.y_m - T[7], 0.0 - T[11]};
        Vec3 p_r{T[0] * d_w[0] + T[4] * d_w[1] + T[8] * d_w[2],
                 T[1] * d_w[0] + T[5] * d_w[1] + T[9] * d_w[2],
                 T[2] * d_w[0] + T[6] * d_w[1] + T[10] * d_w[2]};
        double u = 0, v = 0;
        if (!project_robot_point(setup, p_r, u, v)) continue;
        if (u < 40 || v < 40 || u > frame.width - 40 || v > frame.height - 40) continue;
        const Blob* nearest = nullptr;
        double best = 1e9;
        for (const Blob& b : blobs) {
          const double e = std::hypot(b.u - u, b.v - v);
          if (e < best) {
            best = e;
            nearest = &b;
          }
        }
        INFO("tilt " << tilt_deg << " camera " << to_string(camera) << " plant (" << p.x_m << ", "
                     << p.y_m << ") projected (" << u << ", " << v << ")");
        REQUIRE(nearest != nullptr);
        CHECK_FALSE(nearest->touches_border);
        CHECK(best < 2.0);
        ++checked;
      }
      INFO("tilt " << tilt_deg << " camera " << to_string(camera));
      CHECK(checked >= 2);
    }
  }
}

TEST_CASE("image noise and exposure variation are seeded and change the frame", "[render]") {
  auto grab_copy = [](SimRig& rig) {
    ImageView v;
    REQUIRE(rig.backend->grab(CameraId::kFront, v));
    return std::vector<std::uint8_t>(v.data,
                                     v.data + static_cast<std::size_t>(v.height) * v.stride_bytes);
  };
  const std::vector<std::string> noisy = {"image_noise_std=6", "exposure_std=0.2"};
  SimRig clean("husky", cropnav::test::tiny_world(), 4);
  SimRig a("husky", cropnav::test::tiny_world(), 4, {}, noisy);
  SimRig b("husky", cropnav::test::tiny_world(), 4, {}, noisy);
  SimRig c("husky", cropnav::test::tiny_world(), 5, {}, noisy);
  const auto f_clean = grab_copy(clean), f_a = grab_copy(a), f_b = grab_copy(b), f_c = grab_copy(c);
  CHECK(f_a == f_b);
  CHECK(f_a != f_clean);
  CHECK(f_a != f_c);
}

TEST_CASE("frustum culling: the work of a frame does not grow with the field", "[render]") {
  auto drawn = [](int rows) {
    sim::FieldConfig config;
    config.rows = rows;
    config.row_length_m = 10.0;
    const sim::Field field = sim::generate_field(config, 1);
    sim::TerrainConfig terrain_config;
    terrain_config.resolution_m = 0.1;
    const sim::Terrain terrain = sim::generate_terrain(terrain_config, field, 1);
    static sim::EglContext context("auto");
    sim::Renderer renderer(context, field, terrain, sim::RenderOptions{});
    CameraSetup camera;
    const double T[16] = {1, 0, 0, 5.0, 0, 1, 0, field.rows[rows / 2].lateral_m,
                          0, 0, 1, 0,   0, 0, 0, 1};
    Image image;
    renderer.render_camera(camera, T, 1.0, image);
    return renderer.last_stats();
  };
  const sim::RenderStats small = drawn(4), large = drawn(32);
  INFO("drawn " << small.chunks_drawn << "/" << small.chunks_total << " vs " << large.chunks_drawn
                << "/" << large.chunks_total << ", tested " << small.chunks_tested << " vs "
                << large.chunks_tested);
  CHECK(large.chunks_total > 2 * small.chunks_total);
  CHECK(large.chunks_drawn <= small.chunks_drawn + 2);
  // Only the chunks under the view are even looked at, however large the field.
  CHECK(large.chunks_tested <= small.chunks_tested + 4);
  CHECK(large.chunks_tested < large.chunks_total / 20);
  CHECK(large.triangles_drawn < 2 * small.triangles_drawn);
}
