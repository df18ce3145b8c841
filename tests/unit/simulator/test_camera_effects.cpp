// The simulated camera's image formation: auto-exposure dynamics, white-balance drift, the
// sensor noise model, JPEG, the lens remap, and through the sim backend motion blur, a row seen
// through a distorted lens, determinism and the defaults.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/config.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/simulator/camera_effects.hpp"
#include "cropnav/simulator/image_noise.hpp"
#include "sim_rig.hpp"

using namespace cropnav;

namespace {

Image filled(int w, int h, std::uint8_t level) {
  Image img;
  img.width = w;
  img.height = h;
  img.pixels.assign(static_cast<std::size_t>(w) * h * 3, level);
  return img;
}

double variance_about(const Image& img, double mean) {
  double s2 = 0.0;
  for (std::uint8_t v : img.pixels) s2 += (v - mean) * (v - mean);
  return s2 / img.pixels.size();
}

double psnr_db(const Image& a, const Image& b) {
  double se = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i]) - b.pixels[i];
    se += d * d;
  }
  return 10.0 * std::log10(255.0 * 255.0 / (se / a.pixels.size()));
}

// Mean absolute difference of neighbouring pixels (green channel) in the lower half of the
// image, where the ground is near and moves fastest: a blur lowers it.
double sharpness(const ImageView& f) {
  double s = 0.0;
  long n = 0;
  for (int v = f.height / 2; v < f.height - 1; ++v) {
    for (int u = 0; u < f.width - 1; ++u) {
      const std::uint8_t* p = f.data + v * f.stride_bytes + 3 * u + 1;
      s += std::abs(p[0] - p[3]) + std::abs(p[0] - p[f.stride_bytes]);
      ++n;
    }
  }
  return s / n;
}

std::vector<std::uint8_t> pixels(const ImageView& f) {
  std::vector<std::uint8_t> out;
  for (int v = 0; v < f.height; ++v)
    out.insert(out.end(), f.data + v * f.stride_bytes, f.data + v * f.stride_bytes + 3 * f.width);
  return out;
}

}  // namespace

TEST_CASE("auto-exposure approaches its target with the configured time constant",
          "[sim][camera]") {
  const double target = 120.0, tau_s = 0.5, dt_s = 0.05;
  sim::AutoExposure ae(target, tau_s);
  double scene = 40.0;  // mean level at gain 1
  const double e0 = std::log(target / scene);
  auto error = [&] { return std::log(target / (scene * ae.gain())); };
  for (int i = 0; i < 10; ++i) ae.observe(scene * ae.gain(), dt_s);  // t = tau
  CHECK(error() / e0 == Approx(std::exp(-1.0)).margin(0.01));
  for (int i = 0; i < 20; ++i) ae.observe(scene * ae.gain(), dt_s);  // t = 3 tau
  CHECK(error() / e0 == Approx(std::exp(-3.0)).margin(0.01));
  // A bright scene appears: the next frames are still too bright, the gain catches up later.
  scene = 200.0;
  ae.observe(scene * ae.gain(), dt_s);
  CHECK(scene * ae.gain() > 1.5 * target);
  for (int i = 0; i < 60; ++i) ae.observe(scene * ae.gain(), dt_s);
  CHECK(scene * ae.gain() == Approx(target).epsilon(0.02));
}

TEST_CASE("white-balance drift is slow, seeded and has the configured spread", "[sim][camera]") {
  sim::WhiteBalanceDrift a(0.05, 30.0, 11), b(0.05, 30.0, 11), c(0.05, 30.0, 12);
  CHECK(a.gain(1) == 1.0);
  CHECK(a.gain(0) == b.gain(0));
  CHECK(a.gain(0) != c.gain(0));
  const double before = std::log(a.gain(0));
  a.advance(0.05);
  b.advance(0.05);
  CHECK(a.gain(2) == b.gain(2));
  CHECK(std::fabs(std::log(a.gain(0)) - before) < 0.015);  // one frame moves it little
  double s2 = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    a.advance(3.0);
    s2 += std::pow(std::log(a.gain(2)), 2);
  }
  CHECK(std::sqrt(s2 / n) == Approx(0.05).epsilon(0.15));
}

TEST_CASE("shot noise variance grows with brightness, read noise does not", "[sim][camera]") {
  const double full_well_e = 2000.0, read = 1.5;
  const sim::ImageNoise noise(0.0, sim::SensorNoise{full_well_e, read});
  double last = 0.0;
  for (int level : {20, 100, 200}) {
    for (double gain : {1.0, 2.0}) {
      INFO("level " << level << " gain " << gain);
      Image img = filled(400, 300, static_cast<std::uint8_t>(level));
      sim::Rng rng(5);
      noise.apply(img, rng, gain);
      const double expected = std::pow(read * gain, 2) + gain * level * 255.0 / full_well_e;
      CHECK(variance_about(img, level) == Approx(expected).epsilon(0.05));
      if (gain == 1.0) {
        CHECK(variance_about(img, level) > last);
        last = variance_about(img, level);
      }
    }
  }
  // Read noise alone is the same at every level.
  const sim::ImageNoise read_only(0.0, sim::SensorNoise{0.0, 3.0});
  for (int level : {30, 180}) {
    Image img = filled(400, 300, static_cast<std::uint8_t>(level));
    sim::Rng rng(6);
    read_only.apply(img, rng);
    CHECK(variance_about(img, level) == Approx(9.0).epsilon(0.05));
  }
}

TEST_CASE("JPEG: lower quality, lower PSNR", "[sim][camera]") {
  // A textured test picture: smooth gradients plus fine random detail.
  Image ref = filled(320, 240, 0);
  sim::Rng rng(3);
  for (int v = 0; v < ref.height; ++v) {
    for (int u = 0; u < ref.width; ++u) {
      for (int c = 0; c < 3; ++c) {
        const double base = 128 + 60 * std::sin(0.05 * u + c) * std::cos(0.07 * v);
        ref.pixels[(v * ref.width + u) * 3 + c] =
            static_cast<std::uint8_t>(std::clamp(base + rng.uniform(-30, 30), 0.0, 255.0));
      }
    }
  }
  double last_db = 1e9;
  for (int quality : {95, 75, 50, 25, 10}) {
    INFO("quality " << quality);
    Image img = ref;
    sim::jpeg_roundtrip(img, quality);
    const double db = psnr_db(ref, img);
    CHECK(db < last_db);
    CHECK(db > 15.0);
    last_db = db;
    Image again = ref;
    sim::jpeg_roundtrip(again, quality);
    CHECK(again.pixels == img.pixels);  // deterministic
  }
}

TEST_CASE("the lens remap puts a pinhole point where the distortion model does",
          "[sim][camera][distortion]") {
  CameraIntrinsics K = CameraIntrinsics::from_hfov(640, 480, 70.0 * M_PI / 180.0);
  K.k1 = -0.3;
  K.k2 = 0.08;
  K.p1 = 0.002;
  const sim::LensDistortion lens(K);
  const CameraIntrinsics& R = lens.render_intrinsics();
  CHECK(R.width_px > K.width_px);  // barrel: the render covers more than the pinhole view
  for (const auto& xy : {std::pair{0.45, 0.3}, std::pair{-0.6, -0.35}, std::pair{0.0, 0.0}}) {
    const double x = xy.first, y = xy.second;
    // A Gaussian spot at (x, y) in the render.
    Image render = filled(R.width_px, R.height_px, 0);
    const double su = R.cx_px + R.fx_px * x, sv = R.cy_px + R.fy_px * y;
    for (int v = 0; v < R.height_px; ++v) {
      for (int u = 0; u < R.width_px; ++u) {
        const double d2 = (u - su) * (u - su) + (v - sv) * (v - sv);
        if (d2 > 100) continue;
        const auto level = static_cast<std::uint8_t>(std::lround(250 * std::exp(-d2 / 8.0)));
        for (int c = 0; c < 3; ++c) render.pixels[(v * R.width_px + u) * 3 + c] = level;
      }
    }
    Image out;
    lens.apply(render, out);
    double sw = 0, su_out = 0, sv_out = 0;
    for (int v = 0; v < out.height; ++v) {
      for (int u = 0; u < out.width; ++u) {
        const double w = out.pixels[(v * out.width + u) * 3];
        sw += w;
        su_out += w * u;
        sv_out += w * v;
      }
    }
    REQUIRE(sw > 0);
    double ud, vd;
    distort_pixel(K, K.cx_px + K.fx_px * x, K.cy_px + K.fy_px * y, ud, vd);
    CHECK(su_out / sw == Approx(ud).margin(0.3));
    CHECK(sv_out / sw == Approx(vd).margin(0.3));
  }
}

TEST_CASE("motion blur: a moving camera blurs, a still one does not", "[sim][camera][render]") {
  const std::vector<std::string> blur = {"camera.exposure_time_s=0.03", "camera.blur_samples=6"};
  for (double v_mps : {0.0, 1.0}) {
    INFO("v " << v_mps);
    test::SimRig sharp("husky", test::tiny_world(), 4, {}, {});
    test::SimRig blurred("husky", test::tiny_world(), 4, {}, blur);
    for (test::SimRig* rig : {&sharp, &blurred}) {
      for (int i = 0; i < 30; ++i) {
        rig->backend->command(VelocityCommand{v_mps, 0.0});
        REQUIRE(rig->backend->step(0.05));
      }
    }
    ImageView a, b;
    REQUIRE(sharp.backend->grab(CameraId::kFront, a));
    REQUIRE(blurred.backend->grab(CameraId::kFront, b));
    const double ratio = sharpness(b) / sharpness(a);
    if (v_mps == 0.0) {
      CHECK(ratio > 0.98);
    } else {
      CHECK(ratio < 0.9);
    }
  }
}

TEST_CASE("camera effects are seeded, and off by default", "[sim][camera][render]") {
  const std::vector<std::string> cheap = {
      "camera.exposure_time_s=0.02", "camera.ae_target_level=110", "camera.wb_drift_std=0.05",
      "camera.full_well_e=3000",     "camera.read_noise_levels=2", "camera.jpeg_quality=40"};
  const std::vector<std::string> lens = {"front_camera.k1=-0.25", "front_camera.k2=0.05"};
  auto frames = [&](std::uint64_t seed, const std::vector<std::string>& robot_sets,
                    const std::vector<std::string>& backend_sets) {
    test::SimRig rig("husky", test::tiny_world(), seed, robot_sets, backend_sets);
    std::vector<std::uint8_t> out;
    for (int i = 0; i < 4; ++i) {
      rig.backend->command(VelocityCommand{0.8, 0.1});
      REQUIRE(rig.backend->step(0.05));
      ImageView f;
      REQUIRE(rig.backend->grab(CameraId::kFront, f));
      const std::vector<std::uint8_t> p = pixels(f);
      out.insert(out.end(), p.begin(), p.end());
    }
    return out;
  };
  const auto a = frames(9, lens, cheap);
  CHECK(a == frames(9, lens, cheap));
  CHECK(a != frames(10, lens, cheap));
  // Knobs of effects that are off change nothing.
  CHECK(frames(9, {}, {}) == frames(9, {},
                                    {"camera.blur_samples=12", "camera.ae_time_constant_s=3",
                                     "camera.wb_drift_time_s=5"}));
}

TEST_CASE("a rendered row through a distorted lens is found where a pinhole camera finds it",
          "[sim][camera][distortion][render]") {
  // The robot starts inside row 0 (y_W = 0), 0.35 m beside it, so the row runs down the left
  // part of the image where the lens bends it; plants exactly on the row line, neighbours 1 m
  // away (outside the window).
  const std::vector<std::string> world = {"field.rows=3",
                                          "field.row_length_m=4",
                                          "field.row_spacing_m=1.0",
                                          "field.row_spacing_std_m=0",
                                          "terrain.margin_m=2",
                                          "terrain.resolution_m=0.1",
                                          "plants.lateral_std_m=0",
                                          "start.lateral_offset_m=-0.35",
                                          "start.yaw_deg=-4",
                                          "start.distance_m=-0.5"};
  const std::vector<std::string> lens = {"front_camera.k1=-0.3", "front_camera.k2=0.08"};
  PluginHost host{std::vector<std::string>{CROPNAV_PLUGIN_DIR}};
  auto detector = host.create_detector("exg");
  detector->configure(defaults_of(detector->parameters()));
  // Median distance on the ground between row 0 and the exg detections near it, each
  // detection taken to the ground with the camera model the navigation is given.
  auto median_miss_m = [&](const std::vector<std::string>& robot_sets, bool tell_lens) {
    test::SimRig rig("husky", world, 2, robot_sets);
    CameraSetup front = rig.robot->describe().front_camera;
    if (!tell_lens) front.intrinsics = front.intrinsics.rectified();
    ImageView frame;
    REQUIRE(rig.backend->grab(CameraId::kFront, frame));
    Detections det;
    detector->detect(frame, DetectOptions{}, det);
    Pose3 pose;
    REQUIRE(rig.backend->true_pose(pose));
    // Row 0 in the robot frame: y_R = -y0 / cos(yaw) - tan(yaw) x_R.
    const double offset_m = -pose.y_m / std::cos(pose.yaw_rad), slope = -std::tan(pose.yaw_rad);
    std::vector<double> miss;
    for (const PlantDetection& p : det.plants) {
      Vec3 g;
      if (!pixel_to_ground(front, p.u_px, p.v_px, g)) continue;
      const double d = std::fabs(g.y - (offset_m + slope * g.x));
      if (d < 0.3) miss.push_back(d);  // row 0's plants (the next row is 1 m away)
    }
    REQUIRE(miss.size() >= 10);
    std::sort(miss.begin(), miss.end());
    return miss[miss.size() / 2];
  };
  const double pinhole = median_miss_m({}, true);
  const double undistorted = median_miss_m(lens, true);
  const double ignored = median_miss_m(lens, false);
  CHECK(pinhole < 0.01);
  CHECK(undistorted < pinhole + 0.003);
  CHECK(ignored > 2.0 * undistorted + 0.01);  // without the undistortion the row is missed
  // The navigation, given the robot's lens, undistorts the same way (the fit's own noise on
  // these few split-leaf blobs is a centimetre or two): its window lands on the row.
  test::SimRig rig("husky", world, 2, lens);
  const RobotDescription d = rig.robot->describe();
  NavigationConfig config = NavigationConfig::from_params(defaults_of(navigation_parameters()));
  config.window_width_m = 1.0;  // the row is 0.35 m beside the window's centre
  Navigation nav(config, d.front_camera, d.back_camera);
  ImageView frame;
  REQUIRE(rig.backend->grab(CameraId::kFront, frame));
  Detections det;
  detector->detect(frame, DetectOptions{}, det);
  REQUIRE(nav.update(0.0,
                     [&](CameraId id, Detections& out) {
                       if (id != CameraId::kFront) return false;
                       out = det;
                       return true;
                     })
              .has_feature);
  Pose3 pose;
  REQUIRE(rig.backend->true_pose(pose));
  CHECK(nav.window().offset_m == Approx(-pose.y_m / std::cos(pose.yaw_rad)).margin(0.03));
}

TEST_CASE("auto-exposure in the backend brightens a dark view over its time constant",
          "[sim][camera][render]") {
  test::SimRig plain("husky", test::tiny_world(), 3);
  test::SimRig ae("husky", test::tiny_world(), 3, {},
                  {"camera.ae_target_level=150", "camera.ae_time_constant_s=0.3"});
  auto mean_of = [](const ImageView& f) {
    Image img = Image::copy_of(f);
    return sim::mean_level(img);
  };
  ImageView f;
  REQUIRE(plain.backend->grab(CameraId::kFront, f));
  const double start = mean_of(f);
  REQUIRE(start < 120.0);  // the plain field is darker than the target
  REQUIRE(ae.backend->grab(CameraId::kFront, f));
  CHECK(mean_of(f) == Approx(start).margin(0.5));  // the first frame is taken at gain 1
  double at_tau = 0.0;
  for (int i = 1; i <= 30; ++i) {
    REQUIRE(ae.backend->step(0.05));
    REQUIRE(ae.backend->grab(CameraId::kFront, f));
    if (i == 6) at_tau = mean_of(f);  // 0.3 s
  }
  // Part of the way after one time constant (saturating highlights make it a little less
  // than the 63 % of a linear scene), on target after five.
  CHECK(at_tau > start + 0.4 * (150.0 - start));
  CHECK(at_tau < 150.0 - 0.2 * (150.0 - start));
  CHECK(mean_of(f) == Approx(150.0).epsilon(0.05));
}

// Not run by default (hidden tag): writes the front view of a cheap camera driving at 1 m/s,
// and the same view with a plain camera, to $CROPNAV_CAMERA_PNG_DIR for a person to look at.
TEST_CASE("picture: a cheap camera at 1 m/s", "[.picture]") {
  const char* dir = std::getenv("CROPNAV_CAMERA_PNG_DIR");
  REQUIRE(dir);
  const std::vector<std::string> cheap = {
      "camera.exposure_time_s=0.02", "camera.blur_samples=8",   "camera.ae_target_level=110",
      "camera.wb_drift_std=0.08",    "camera.full_well_e=2500", "camera.read_noise_levels=2",
      "camera.jpeg_quality=40"};
  const std::vector<std::string> lens = {"front_camera.k1=-0.3", "front_camera.k2=0.08"};
  for (bool plain : {true, false}) {
    test::SimRig rig("husky", test::tiny_world(), 1, plain ? std::vector<std::string>{} : lens,
                     plain ? std::vector<std::string>{} : cheap);
    for (int i = 0; i < 30; ++i) {
      rig.backend->command(VelocityCommand{1.0, 0.0});
      REQUIRE(rig.backend->step(0.05));
      ImageView f;
      REQUIRE(rig.backend->grab(CameraId::kFront, f));  // every frame: the AE settles
    }
    ImageView f;
    REQUIRE(rig.backend->grab(CameraId::kFront, f));
    cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.data), f.stride_bytes), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    REQUIRE(cv::imwrite(std::string(dir) + (plain ? "/front_plain.png" : "/front.png"), bgr));
  }
}
