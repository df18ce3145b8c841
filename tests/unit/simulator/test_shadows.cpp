// Sun, sky and ground: cast shadows land on the side away from the sun (plant and robot),
// overcast light casts none, the colour temperature tints the light, the soil features are
// seeded, and bad light/soil values are refused. Tiny scenes at low resolution, straight-down
// camera, uniform soil so pixel statistics at projected points are meaningful.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/renderer.hpp"
#include "cropnav/simulator/terrain.hpp"
#include "cropnav/simulator/world_params.hpp"
#include "world_validation.hpp"

using namespace cropnav;

namespace {

sim::EglContext& context() {
  static sim::EglContext c("auto");
  return c;
}

// One row with one big rosette at (1, 0) on flat ground.
struct Scene {
  sim::Field field;
  sim::Terrain terrain;
  Scene(bool with_plant = true) {
    sim::FieldConfig config;
    config.rows = 2;
    config.row_length_m = 2.0;
    config.row_spacing_std_m = 0.0;
    field = sim::generate_field(config, 1);
    field.plants.clear();
    if (with_plant) {
      sim::Plant p;
      p.x_m = 1.0;
      p.y_m = 0.0;
      p.radius_m = 0.15;
      p.row = 0;
      p.leaves = 9;
      field.plants.push_back(p);
    }
    field.config.height_ratio = 1.0;  // leaves arch up to about 0.15 m
    field.config.leaf_variation = 0.0;
    sim::TerrainConfig t;
    t.resolution_m = 0.05;
    t.margin_m = 1.0;
    terrain = sim::generate_terrain(t, field, 1);
  }
};

sim::RenderOptions options(double elevation_deg, double azimuth_deg) {
  sim::RenderOptions o;
  o.light.sun_elevation_deg = elevation_deg;
  o.light.sun_azimuth_deg = azimuth_deg;
  o.soil.grain = 0.0;
  o.soil.color_variation = 0.0;
  return o;
}

// A camera 1.2 m above the robot frame's point (x_m, 0), looking straight down.
CameraSetup down_camera(double x_m) {
  CameraSetup c;
  c.mount.x_m = x_m;
  c.mount.z_m = 1.2;
  c.mount.tilt_rad = M_PI / 2.0;
  c.intrinsics = CameraIntrinsics::from_hfov(160, 120, 90.0 * M_PI / 180.0);
  return c;
}

struct Frame {
  Image image;
  CameraSetup camera;
  double robot_x_m = 0.0;
};

Frame render(const Scene& scene, const sim::RenderOptions& o, double robot_x_m, double camera_x_m) {
  Frame f;
  f.camera = down_camera(camera_x_m);
  f.robot_x_m = robot_x_m;
  sim::Renderer renderer(context(), scene.field, scene.terrain, o);
  const double T[16] = {1, 0, 0, robot_x_m, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  renderer.render_camera(f.camera, T, 1.0, f.image);
  return f;
}

// Mean of each channel over a 5x5 patch around the image of world ground point (x, y).
std::array<double, 3> patch(const Frame& f, double x_m, double y_m) {
  double u = 0, v = 0;
  REQUIRE(project_robot_point(f.camera, Vec3{x_m - f.robot_x_m, y_m, 0.0}, u, v));
  const int cu = static_cast<int>(std::lround(u)), cv = static_cast<int>(std::lround(v));
  REQUIRE(cu >= 2);
  REQUIRE(cv >= 2);
  REQUIRE(cu < f.image.width - 2);
  REQUIRE(cv < f.image.height - 2);
  std::array<double, 3> sum{0, 0, 0};
  for (int dv = -2; dv <= 2; ++dv)
    for (int du = -2; du <= 2; ++du)
      for (int k = 0; k < 3; ++k)
        sum[k] +=
            f.image.pixels[(static_cast<std::size_t>(cv + dv) * f.image.width + (cu + du)) * 3 + k];
  for (double& s : sum) s /= 25.0;
  return sum;
}

double luma(const std::array<double, 3>& c) { return 0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2]; }

double image_mean(const Image& image, int channel) {
  double s = 0;
  for (std::size_t k = channel; k < image.pixels.size(); k += 3) s += image.pixels[k];
  return s / static_cast<double>(image.pixels.size() / 3);
}

}  // namespace

TEST_CASE("a plant's shadow darkens the ground on the side away from the sun only", "[render]") {
  const Scene scene;
  // Sun low in the east (+x): the shadow falls west (-x) of the plant.
  sim::RenderOptions lit = options(25.0, 0.0);
  sim::RenderOptions unshaded = lit;
  unshaded.light.shadows = false;
  const Frame on = render(scene, lit, 1.0, 0.0), off = render(scene, unshaded, 1.0, 0.0);
  const double far_x = 1.0 - 0.15 - 0.08, near_x = 1.0 + 0.15 + 0.08;
  const double far_on = luma(patch(on, far_x, 0.0)), far_off = luma(patch(off, far_x, 0.0));
  const double near_on = luma(patch(on, near_x, 0.0)), near_off = luma(patch(off, near_x, 0.0));
  INFO("far " << far_on << " / " << far_off << ", near " << near_on << " / " << near_off);
  CHECK(far_on < 0.75 * far_off);
  CHECK(near_on > 0.97 * near_off);
  CHECK(near_on < 1.03 * near_off);
  // Far from the plant the ground is lit alike with and without shadows.
  CHECK(luma(patch(on, 1.0, 0.6)) == Approx(luma(patch(off, 1.0, 0.6))).epsilon(0.03));
}

TEST_CASE("the robot's chassis shades the ground in the camera view without being drawn",
          "[render]") {
  const Scene scene(false);
  auto with_sun = [&](double azimuth_deg, bool shadows) {
    sim::RenderOptions o = options(30.0, azimuth_deg);
    o.light.shadows = shadows;
    o.robot_box = {0.6, 0.4, 0.3, 0.1};
    return render(scene, o, 0.0, 1.0);  // robot at x = 0, camera looking down 1 m ahead
  };
  // A point 0.25 m in front of the chassis: in its shadow with the sun behind (west), lit with
  // the sun in front (east).
  const double x = 0.55;
  const Frame behind = with_sun(180.0, true), ahead = with_sun(0.0, true);
  const Frame behind_off = with_sun(180.0, false), ahead_off = with_sun(0.0, false);
  const double b = luma(patch(behind, x, 0.0)), b_off = luma(patch(behind_off, x, 0.0));
  const double a = luma(patch(ahead, x, 0.0)), a_off = luma(patch(ahead_off, x, 0.0));
  INFO("sun behind " << b << " (no shadows " << b_off << "), sun ahead " << a << " (" << a_off
                     << ")");
  CHECK(b < 0.7 * b_off);
  CHECK(a == Approx(a_off).epsilon(0.03));
  // The box itself is not in the picture: straight below the camera is plain soil.
  CHECK(luma(patch(ahead, 1.0, 0.0)) == Approx(luma(patch(ahead_off, 1.0, 0.0))).epsilon(0.03));
}

TEST_CASE("overcast light casts no shadow and ignores light.shadows", "[render]") {
  const Scene scene;
  sim::RenderOptions o = options(25.0, 0.0);
  o.light.sky = sim::Sky::kOvercast;
  sim::RenderOptions o_off = o;
  o_off.light.shadows = false;
  const Frame f = render(scene, o, 1.0, 0.0), g = render(scene, o_off, 1.0, 0.0);
  CHECK(f.image.pixels == g.image.pixels);
  const double far_l = luma(patch(f, 1.0 - 0.23, 0.0)), near_l = luma(patch(f, 1.0 + 0.23, 0.0));
  CHECK(far_l == Approx(near_l).epsilon(0.03));
}

TEST_CASE("colour temperature shifts the red/blue balance, not the brightness", "[render]") {
  const Scene scene(false);
  auto frame = [&](double kelvin, sim::Sky sky) {
    sim::RenderOptions o = options(55.0, 135.0);
    o.light.color_temperature_k = kelvin;
    o.light.sky = sky;
    return render(scene, o, 1.0, 0.0).image;
  };
  for (const sim::Sky sky : {sim::Sky::kSun, sim::Sky::kOvercast}) {
    const Image warm = frame(3000.0, sky), cold = frame(9000.0, sky), white = frame(6500.0, sky);
    const double rb_warm = image_mean(warm, 0) / image_mean(warm, 2);
    const double rb_cold = image_mean(cold, 0) / image_mean(cold, 2);
    const double rb_white = image_mean(white, 0) / image_mean(white, 2);
    INFO("R/B warm " << rb_warm << " white " << rb_white << " cold " << rb_cold);
    CHECK(rb_warm > 1.15 * rb_white);
    CHECK(rb_cold < 0.95 * rb_white);
    CHECK(image_mean(warm, 1) == Approx(image_mean(cold, 1)).epsilon(0.15));
  }
}

TEST_CASE("shadows and soil features give the same bytes for the same seed", "[render]") {
  const Scene scene;
  sim::RenderOptions o = options(20.0, 60.0);
  o.soil.texture = 0.4;
  o.soil.stone_density_per_m2 = 40.0;
  o.soil.straw_density_per_m2 = 40.0;
  o.soil.wet_fraction = 0.3;
  o.soil.wet_patch_size_m = 0.5;
  o.soil.tramline_every_rows = 1;
  o.robot_box = {0.6, 0.4, 0.3, 0.1};
  o.seed = 7;
  const Frame a = render(scene, o, 1.0, 0.0), b = render(scene, o, 1.0, 0.0);
  CHECK(a.image.pixels == b.image.pixels);
  sim::RenderOptions other = o;
  other.seed = 8;
  CHECK(render(scene, other, 1.0, 0.0).image.pixels != a.image.pixels);
  sim::RenderOptions plain = options(20.0, 60.0);
  plain.robot_box = o.robot_box;
  plain.seed = 7;
  CHECK(render(scene, plain, 1.0, 0.0).image.pixels != a.image.pixels);
}

TEST_CASE("a tramline is a darker strip along the gap after every N-th row", "[render]") {
  const Scene scene(false);
  const double gap_y = 0.5 * (scene.field.rows[0].lateral_m + scene.field.rows[1].lateral_m);
  const double row_y = scene.field.rows[0].lateral_m;
  sim::RenderOptions o = options(55.0, 135.0);
  o.soil.tramline_every_rows = 1;
  o.soil.tramline_width_m = 0.2;
  sim::RenderOptions none = o;
  none.soil.tramline_every_rows = 0;
  auto frame = [&](const sim::RenderOptions& opt) {
    Frame f;
    f.camera = down_camera(0.0);
    sim::Renderer renderer(context(), scene.field, scene.terrain, opt);
    const double T[16] = {1, 0, 0, 1.0, 0, 1, 0, gap_y, 0, 0, 1, 0, 0, 0, 0, 1};
    renderer.render_camera(f.camera, T, 1.0, f.image);
    f.robot_x_m = 1.0;
    return f;
  };
  const Frame track = frame(o), plain = frame(none);
  // patch() takes y in the robot frame; the robot stands on the gap centre.
  CHECK(luma(patch(track, 1.0, 0.0)) < 0.9 * luma(patch(plain, 1.0, 0.0)));
  CHECK(luma(patch(track, 1.0, row_y - gap_y)) ==
        Approx(luma(patch(plain, 1.0, row_y - gap_y))).epsilon(0.02));
}

TEST_CASE("bad light and soil values are refused, naming the key", "[render]") {
  const ParamSpecs& specs = sim::world_parameter_specs();
  auto world = [&](const std::string& set) {
    return params_from_overrides(specs, {parse_override(set)}, "world");
  };
  CHECK_THROWS_WITH(world("light.color_temperature_k=500"),
                    Catch::Contains("light.color_temperature_k"));
  CHECK_THROWS_WITH(world("light.intensity=-1"), Catch::Contains("light.intensity"));
  CHECK_THROWS_WITH(world("light.sky=cloudy"), Catch::Contains("light.sky"));
  CHECK_THROWS_WITH(world("soil.wet_fraction=1.5"), Catch::Contains("soil.wet_fraction"));
  CHECK_THROWS_WITH(world("soil.headland=mud"), Catch::Contains("soil.headland"));
  CHECK_THROWS_WITH(world("soil.stone_density_per_m2=-2"),
                    Catch::Contains("soil.stone_density_per_m2"));
  const ParamSet swapped = params_from_overrides(
      specs,
      {parse_override("soil.stone_size_min_m=0.05"), parse_override("soil.stone_size_max_m=0.02")},
      "world");
  // A cross-key rule: the backend's world validation names the key (exit 2 at load).
  const std::vector<cropnav::ParamIssue> issues =
      sim::validate_world(sim::world_config_from(swapped), cropnav::RobotDescription{}, true, 1e12);
  CHECK(std::any_of(issues.begin(), issues.end(), [](const cropnav::ParamIssue& issue) {
    return issue.key == "soil.stone_size_min_m";
  }));
  // The defaults: sun with shadows, white light.
  const sim::WorldConfig w = sim::world_config_from(world("light.ambient=0.35"));
  CHECK(w.light.sky == sim::Sky::kSun);
  CHECK(w.light.shadows);
  CHECK(w.light.color_temperature_k == 6500.0);
}
