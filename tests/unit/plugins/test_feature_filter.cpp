// The ibvs row-feature filter: it must cut the frame-to-frame yaw-rate changes that a noisy
// fitted row causes, follow a real step of the row, not lag the robot's own turning (it
// predicts the feature from the command), and start afresh where the line is another one.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/row_fit.hpp"
#include "cropnav/ibvs/feature_filter.hpp"

using namespace cropnav;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.05;  // 20 Hz, the default control rate

CameraSetup front_camera() {
  CameraSetup c;
  c.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * kDeg);
  c.mount = CameraMount{0.4, 0.0, 0.7, 75.0 * kDeg, false};
  return c;
}

/// The feature of a straight row on the world x axis, seen by the front camera of a robot at
/// (x, y, yaw); false when the row is out of view.
bool row_feature(const CameraSetup& cam, double x, double y, double yaw, RowFeature& feature) {
  std::vector<RowPoint> points;
  for (int k = -100; k <= 400; ++k) {
    const double px = 0.1 * k - x, py = -y;
    const Vec3 p_robot{std::cos(yaw) * px + std::sin(yaw) * py,
                       -std::sin(yaw) * px + std::cos(yaw) * py, 0.0};
    double u, w;
    if (!project_robot_point(cam, p_robot, u, w)) continue;
    if (u < 0 || u > cam.intrinsics.width_px - 1 || w < 0 || w > cam.intrinsics.height_px - 1)
      continue;
    points.push_back({u, w, 1.0});
  }
  const RowFit fit = fit_row_line(points);
  if (!fit.ok) return false;
  feature = row_feature_from_line(fit.a_px, fit.b, cam.intrinsics);
  return true;
}

std::shared_ptr<Controller> ibvs_with_filter(double time_constant_s) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> c = host.create_controller("ibvs");
  ParamSet p = defaults_of(c->parameters());
  p.set("feature_time_constant_s", time_constant_s);
  c->configure(p);
  return c;
}

struct LoopStats {
  double omega_change_rms_radps = 0.0;  // RMS of ω(k) − ω(k−1) over the settled part
  double offset_rms_m = 0.0;            // RMS lateral offset over the settled part
  double final_offset_m = 0.0;
};

/// Closed loop on a straight row: unicycle kinematics, the fitted feature plus white noise of
/// the size the default run shows (σ ≈ 0.02 normalised in X, 0.025 rad in Θ).
LoopStats noisy_loop(Controller& controller, unsigned seed) {
  const CameraSetup cam = front_camera();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise_x(0.0, 0.02), noise_theta(0.0, 0.025);
  double x = 0.0, y = 0.05, yaw = 0.0, previous_omega = 0.0;
  double change2 = 0.0, offset2 = 0.0;
  int n = 0;
  controller.reset();
  LoopStats stats;
  for (int tick = 0; tick < 400; ++tick) {
    RowFeature s;
    REQUIRE(row_feature(cam, x, y, yaw, s));
    s.x += noise_x(rng);
    s.theta_rad += noise_theta(rng);
    ControlInput in;
    in.feature = s;
    in.camera_setup = cam;
    in.v_ref_mps = 0.5;
    in.max_yaw_rate_radps = 2.0;
    in.stamp_s = tick * kDt;
    const ControlOutput out = controller.compute(in);
    REQUIRE(out.valid);
    const double omega = out.command.omega_radps;
    if (tick >= 100) {  // settled on the row
      change2 += (omega - previous_omega) * (omega - previous_omega);
      offset2 += y * y;
      ++n;
    }
    previous_omega = omega;
    x += out.command.v_mps * std::cos(yaw) * kDt;
    y += out.command.v_mps * std::sin(yaw) * kDt;
    yaw += omega * kDt;
  }
  stats.omega_change_rms_radps = std::sqrt(change2 / n);
  stats.offset_rms_m = std::sqrt(offset2 / n);
  stats.final_offset_m = y;
  return stats;
}

RowFeature bottom_feature(double x, double theta_rad) {
  RowFeature s;
  s.x = x;
  s.y = bottom_row_y(front_camera().intrinsics);
  s.theta_rad = theta_rad;
  return s;
}

}  // namespace

TEST_CASE("the feature filter cuts frame-to-frame yaw-rate changes on a noisy row",
          "[controller][ibvs][filter]") {
  auto raw = ibvs_with_filter(0.0);
  auto filtered = ibvs_with_filter(0.1);
  for (unsigned seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    const LoopStats a = noisy_loop(*raw, seed);
    const LoopStats b = noisy_loop(*filtered, seed);
    INFO("raw: Δω rms " << a.omega_change_rms_radps << " rad/s, offset rms " << a.offset_rms_m
                        << " m; filtered: " << b.omega_change_rms_radps << ", " << b.offset_rms_m);
    REQUIRE(a.omega_change_rms_radps > 0.02);  // the noise does reach the raw law's ω
    // Variance of the change at least 4 times smaller (RMS halved).
    CHECK(b.omega_change_rms_radps < 0.5 * a.omega_change_rms_radps);
    // And the robot stays on the row as well as without the filter.
    CHECK(b.offset_rms_m < 0.02);
    CHECK(b.offset_rms_m < 1.5 * a.offset_rms_m);
  }
}

TEST_CASE("the feature filter follows a step of the row", "[controller][ibvs][filter]") {
  const CameraMount mount = front_camera().mount;
  ibvs::FeatureFilter filter(ibvs::FeatureFilterConfig{0.1, 0.15, 12.0 * kDeg});
  filter.commanded(0.0, 0.0);  // standing: the prediction is the last estimate
  CHECK(filter.update(bottom_feature(0.0, 0.0), 0.0, mount).x == 0.0);

  SECTION("a small step: first-order, time constant τ") {
    double t = 0.0, x = 0.0;
    for (int k = 1; k <= 20; ++k) {
      t = k * kDt;
      const double previous = x;
      x = filter.update(bottom_feature(0.1, 0.0), t, mount).x;
      CHECK(x > previous);  // monotonic, no overshoot
      CHECK(x <= 0.1);
      if (k == 1) CHECK(x == Approx(0.1 * kDt / (0.1 + kDt)));
    }
    CHECK(x == Approx(0.1).epsilon(1e-3));  // 1 s = 10 τ: settled
  }
  SECTION("a jump: one frame skipped, then followed at once") {
    CHECK(filter.update(bottom_feature(0.4, 0.0), kDt, mount).x == Approx(0.0));
    CHECK(filter.update(bottom_feature(0.4, 0.0), 2 * kDt, mount).x == Approx(0.4));
  }
  SECTION("a lone outlier is not followed") {
    CHECK(filter.update(bottom_feature(0.4, 0.3), kDt, mount).x == Approx(0.0));
    const RowFeature next = filter.update(bottom_feature(0.0, 0.0), 2 * kDt, mount);
    CHECK(next.x == Approx(0.0));
    CHECK(next.theta_rad == Approx(0.0));
  }
  SECTION("reset, another border or a clock that went back start afresh") {
    filter.reset();
    CHECK(filter.update(bottom_feature(0.1, 0.05), kDt, mount).x == 0.1);
    RowFeature side = bottom_feature(-0.4, 0.3);
    side.border = RowFeature::Border::kLeft;
    side.y = 0.3;
    CHECK(filter.update(side, 2 * kDt, mount).y == 0.3);
    CHECK(filter.update(bottom_feature(0.02, 0.0), 0.0, mount).x == 0.02);
  }
}

TEST_CASE("the feature filter does not lag the robot's own turning", "[controller][ibvs][filter]") {
  // The robot drives over the row while turning at a constant rate: the feature moves fast, and
  // all of it is explained by the command. The prediction follows it; a plain low-pass (the
  // same filter told the robot stands still) falls behind.
  const CameraSetup cam = front_camera();
  ibvs::FeatureFilter predicting(ibvs::FeatureFilterConfig{0.1, 0.15, 12.0 * kDeg});
  ibvs::FeatureFilter plain(ibvs::FeatureFilterConfig{0.1, 0.15, 12.0 * kDeg});
  const double v_mps = 0.5, omega_radps = 0.3;
  double x = 0.0, y = 0.1, yaw = -0.1;
  double worst_predicting = 0.0, worst_plain = 0.0;
  for (int tick = 0; tick < 20; ++tick) {
    RowFeature s;
    REQUIRE(row_feature(cam, x, y, yaw, s));
    const RowFeature a = predicting.update(s, tick * kDt, cam.mount);
    const RowFeature b = plain.update(s, tick * kDt, cam.mount);
    worst_predicting = std::max(worst_predicting, std::abs(a.x - s.x));
    worst_plain = std::max(worst_plain, std::abs(b.x - s.x));
    predicting.commanded(v_mps, omega_radps);
    plain.commanded(0.0, 0.0);
    x += v_mps * std::cos(yaw) * kDt;
    y += v_mps * std::sin(yaw) * kDt;
    yaw += omega_radps * kDt;
  }
  INFO("worst X lag: predicting " << worst_predicting << ", plain low-pass " << worst_plain);
  REQUIRE(worst_plain > 0.02);
  CHECK(worst_predicting < 0.2 * worst_plain);
}

TEST_CASE("the feature filter is eased in over settle_m after a start (row entry)",
          "[controller][ibvs][filter]") {
  // Entering a row the robot converges onto a line just found from a few crops; the smoothed
  // feature lagged there (τ = 0.1 s on the paper field: a crop missed at a row entry). After a
  // start τ grows with the travel, from 0 to its value at settle_m.
  const CameraMount mount = front_camera().mount;
  const double tau_s = 0.1, settle_m = 0.5, v_mps = 0.5;
  ibvs::FeatureFilter eased(ibvs::FeatureFilterConfig{tau_s, 0.15, 12.0 * kDeg, settle_m});
  ibvs::FeatureFilter at_once(ibvs::FeatureFilterConfig{tau_s, 0.15, 12.0 * kDeg});
  for (ibvs::FeatureFilter* f : {&eased, &at_once}) {
    f->update(bottom_feature(0.0, 0.0), 0.0, mount);
    f->commanded(v_mps, 0.0);
  }
  // The gain α of the next update at t: s = s⁻ + α(s_measured − s⁻), from two copies of the
  // filter given two measurements (the prediction s⁻ cancels).
  const auto gain = [&](const ibvs::FeatureFilter& f, double t_s) {
    ibvs::FeatureFilter a = f, b = f;
    return (a.update(bottom_feature(0.06, 0.0), t_s, mount).x -
            b.update(bottom_feature(0.04, 0.0), t_s, mount).x) /
           0.02;
  };
  const auto expected = [&](double travelled_m) {
    return kDt / (std::min(1.0, travelled_m / settle_m) * tau_s + kDt);
  };
  // One frame after the start the measurement goes through almost whole (τ·0.05).
  CHECK(gain(eased, kDt) == Approx(expected(v_mps * kDt)));
  CHECK(gain(eased, kDt) > 0.9);
  CHECK(gain(at_once, kDt) == Approx(kDt / (tau_s + kDt)));
  // Halfway (0.25 m of travel), half of τ; past settle_m, the full τ.
  double t = kDt;
  for (; t < 0.5 * settle_m / v_mps - 1e-9; t += kDt)
    eased.update(bottom_feature(0.05, 0.0), t, mount);
  CHECK(gain(eased, t) == Approx(expected(0.5 * settle_m)));
  for (; t < 2.0 * settle_m / v_mps; t += kDt) eased.update(bottom_feature(0.05, 0.0), t, mount);
  CHECK(gain(eased, t) == Approx(kDt / (tau_s + kDt)));
  // reset() (the navigation's new row, camera or window) starts the ease-in again.
  eased.reset();
  eased.update(bottom_feature(0.0, 0.0), t, mount);
  eased.commanded(v_mps, 0.0);
  CHECK(gain(eased, t + kDt) == Approx(expected(v_mps * kDt)));
}
