// Closed loop without rendering: unicycle kinematics plus pinhole projection of a synthetic
// straight row, through the real controller plugins. Both must bring the robot onto the row
// from 20 cm and 15° off, front camera driving forward and back camera driving backward.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/core/navigation.hpp"
#include "cropnav/core/row_fit.hpp"
#include "cropnav/ibvs/servo_law.hpp"

using namespace cropnav;

namespace {

constexpr double kDeg = M_PI / 180.0;

CameraSetup husky_like_camera(bool back) {
  CameraSetup c;
  c.intrinsics = CameraIntrinsics::from_hfov(640, 480, 70.0 * kDeg);
  c.mount = CameraMount{back ? -0.4 : 0.4, 0.0, 0.7, 75.0 * kDeg, back};
  return c;
}

std::shared_ptr<Controller> make_controller(const std::string& name) {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  std::shared_ptr<Controller> c = host.create_controller(name);
  c->configure(defaults_of(c->parameters()));
  return c;
}

struct Outcome {
  double final_offset_m = 1e9, final_yaw_rad = 1e9;
  double max_offset_m = 0.0;
  bool lost = false;
};

/// Row of plants on the world x axis every 10 cm; the robot starts `offset_m` to its left
/// with heading error `yaw_rad` and drives 15 m at 0.5 m/s (backwards with the back camera).
Outcome drive(Controller& controller, bool back, double offset_m, double yaw_rad) {
  const CameraSetup cam = husky_like_camera(back);
  const double v = back ? -0.5 : 0.5, dt = 0.05;
  double x = back ? 20.0 : 0.0, y = offset_m, yaw = yaw_rad;
  controller.reset();
  Outcome out;
  for (int tick = 0; tick < 600; ++tick) {
    // Project the plants into the camera and fit the row line as the navigation does.
    std::vector<RowPoint> points;
    for (int k = -100; k <= 400; ++k) {
      const double px = 0.1 * k - x, py = 0.0 - y;
      const Vec3 p_robot{std::cos(yaw) * px + std::sin(yaw) * py,
                         -std::sin(yaw) * px + std::cos(yaw) * py, 0.0};
      double u, w;
      if (!project_robot_point(cam, p_robot, u, w)) continue;
      if (u < 0 || u > cam.intrinsics.width_px - 1 || w < 0 || w > cam.intrinsics.height_px - 1)
        continue;
      points.push_back({u, w, 1.0});
    }
    const RowFit fit = fit_row_line(points);
    if (!fit.ok) {
      out.lost = true;
      return out;
    }
    ControlInput in;
    in.feature = row_feature_from_line(fit.a_px, fit.b, cam.intrinsics);
    in.camera = back ? CameraId::kBack : CameraId::kFront;
    in.camera_setup = cam;
    in.v_ref_mps = v;
    in.max_yaw_rate_radps = 2.0;
    in.stamp_s = tick * dt;
    const ControlOutput control = controller.compute(in);
    REQUIRE(control.valid);
    const VelocityCommand& cmd = control.command;
    x += cmd.v_mps * std::cos(yaw) * dt;
    y += cmd.v_mps * std::sin(yaw) * dt;
    yaw += cmd.omega_radps * dt;
    out.max_offset_m = std::max(out.max_offset_m, std::abs(y));
  }
  out.final_offset_m = y;
  out.final_yaw_rad = yaw;
  return out;
}

}  // namespace

TEST_CASE("controllers bring the robot onto the row (kinematic closed loop)", "[controller]") {
  for (const std::string name : {"ibvs", "pd"}) {
    auto controller = make_controller(name);
    for (bool back : {false, true}) {
      for (double offset : {0.2, -0.2}) {
        for (double yaw_deg : {15.0, -15.0}) {
          INFO(name << (back ? " back camera, backward" : " front camera, forward") << " from "
                    << offset << " m, " << yaw_deg << " deg");
          const Outcome o = drive(*controller, back, offset, yaw_deg * kDeg);
          REQUIRE_FALSE(o.lost);
          CHECK(std::abs(o.final_offset_m) < 0.01);
          CHECK(std::abs(o.final_yaw_rad) < 1.0 * kDeg);
          CHECK(o.max_offset_m < 0.5);  // no wild swing onto the neighbouring row
        }
      }
    }
  }
}

TEST_CASE("controllers clamp the yaw rate to the robot's limit", "[controller]") {
  for (const std::string name : {"ibvs", "pd"}) {
    auto controller = make_controller(name);
    ControlInput in;
    in.camera_setup = husky_like_camera(false);
    in.feature.x = 0.6;  // far to the right, leaning
    in.feature.y = (in.camera_setup.intrinsics.height_px - 1 - in.camera_setup.intrinsics.cy_px) /
                   in.camera_setup.intrinsics.fy_px;
    in.feature.theta_rad = 0.5;
    in.v_ref_mps = 0.5;
    in.max_yaw_rate_radps = 0.3;
    const ControlOutput control = controller->compute(in);
    INFO(name);
    CHECK(control.valid);
    const VelocityCommand& cmd = control.command;
    CHECK(cmd.omega_radps == Approx(-0.3));  // turns right, at the limit
    CHECK(cmd.v_mps == Approx(0.5));
  }
}

TEST_CASE("ibvs assumes its own tilt when told to", "[controller]") {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto a = host.create_controller("ibvs");
  auto b = host.create_controller("ibvs");
  a->configure(defaults_of(a->parameters()));
  ParamSet p = defaults_of(b->parameters());
  p.set("tilt_deg", 60.0);
  b->configure(p);
  ControlInput in;
  in.camera_setup = husky_like_camera(false);
  in.feature.x = 0.1;
  in.feature.y = 0.5;
  in.feature.theta_rad = 0.1;
  in.max_yaw_rate_radps = 5.0;
  CHECK(a->compute(in).command.omega_radps != Approx(b->compute(in).command.omega_radps));
}

TEST_CASE("controllers say when they have no valid control", "[controller]") {
  for (const std::string name : {"ibvs", "pd"}) {
    auto controller = make_controller(name);
    ControlInput in;
    in.camera_setup = husky_like_camera(false);
    in.feature.x = std::numeric_limits<double>::quiet_NaN();
    in.feature.y = 0.5;
    in.v_ref_mps = 0.5;
    in.max_yaw_rate_radps = 1.0;
    const ControlOutput control = controller->compute(in);
    INFO(name);
    CHECK_FALSE(control.valid);
    CHECK_FALSE(control.reason.empty());
    // A finite feature afterwards is valid again (no state poisoned by the NaN).
    in.feature.x = 0.1;
    in.stamp_s = 0.05;
    const ControlOutput next = controller->compute(in);
    CHECK(next.valid);
    CHECK(std::isfinite(next.command.omega_radps));
  }
}

TEST_CASE("ibvs reports the singular point of its column law as no valid control",
          "[controller][ibvs]") {
  // With P on the left border and the column controller servoing Y alone (the default), dY/dω
  // changes sign along the border near the bottom-left corner: there no yaw rate moves the
  // feature. Bisect for that point, then ask the law and the plugin.
  const CameraSetup cam = husky_like_camera(false);
  const CameraIntrinsics& K = cam.intrinsics;
  auto feature_at = [&](double y) {
    RowFeature s;
    s.border = RowFeature::Border::kLeft;
    s.x = (0.0 - K.cx_px) / K.fx_px;
    s.y = y;
    s.theta_rad = 0.6;
    return s;
  };
  auto j_omega = [&](double y) {
    return ibvs::servo(feature_at(y), cam.mount, K, 0.5, 3.0, 3.0, 0.2, 0.0).J_omega(0);
  };
  double lo = 0.3, hi = bottom_row_y(K);
  REQUIRE((j_omega(lo) > 0.0) != (j_omega(hi) > 0.0));
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((j_omega(mid) > 0.0) == (j_omega(lo) > 0.0) ? lo : hi) = mid;
  }
  const RowFeature singular = feature_at(lo);
  REQUIRE(ibvs::servo(singular, cam.mount, K, 0.5, 3.0, 3.0, 0.2, 0.0).singular);

  auto controller = make_controller("ibvs");
  ControlInput in;
  in.feature = singular;
  in.camera_setup = cam;
  in.v_ref_mps = 0.5;
  in.max_yaw_rate_radps = 1.0;
  const ControlOutput control = controller->compute(in);
  CHECK_FALSE(control.valid);
  CHECK(control.reason.find("singular") != std::string::npos);
  // A little further up the border the law is regular again (the next frame: the default
  // row-feature filter keeps its estimate for a second input with the same stamp).
  in.feature = feature_at(lo - 0.05);
  in.stamp_s += 0.05;
  CHECK(controller->compute(in).valid);
}

TEST_CASE("ibvs low-passes a jittering yaw rate and forgets it on reset", "[controller][ibvs]") {
  PluginHost host(std::vector<std::string>{CROPNAV_PLUGIN_DIR});
  auto raw = host.create_controller("ibvs");
  auto smooth = host.create_controller("ibvs");
  ParamSet p = defaults_of(raw->parameters());
  p.set("omega_time_constant_s", 0.0);
  p.set("feature_time_constant_s", 0.0);  // the ω low-pass alone
  raw->configure(p);
  ParamSet smoothed = defaults_of(smooth->parameters());
  smoothed.set("omega_time_constant_s", 0.15);
  smoothed.set("feature_time_constant_s", 0.0);
  smooth->configure(smoothed);
  ControlInput in;
  in.camera_setup = husky_like_camera(false);
  in.feature.y = bottom_row_y(in.camera_setup.intrinsics);
  in.v_ref_mps = 0.5;
  in.max_yaw_rate_radps = 2.0;
  // The fitted row jumps ±1 cm-ish from frame to frame at 20 Hz.
  double raw_jump = 0.0, smooth_jump = 0.0, raw_prev = 0.0, smooth_prev = 0.0;
  for (int tick = 0; tick < 40; ++tick) {
    in.stamp_s = 0.05 * tick;
    in.feature.x = tick % 2 ? 0.02 : -0.02;
    const double w_raw = raw->compute(in).command.omega_radps;
    const double w_smooth = smooth->compute(in).command.omega_radps;
    if (tick > 10) {
      raw_jump = std::max(raw_jump, std::abs(w_raw - raw_prev));
      smooth_jump = std::max(smooth_jump, std::abs(w_smooth - smooth_prev));
    }
    raw_prev = w_raw;
    smooth_prev = w_smooth;
  }
  REQUIRE(raw_jump > 0.01);
  CHECK(smooth_jump < 0.5 * raw_jump);
  // A steady feature: the filtered value converges to the law's value.
  in.feature.x = 0.05;
  double w_smooth = 0.0;
  for (int tick = 40; tick < 100; ++tick) {
    in.stamp_s = 0.05 * tick;
    w_smooth = smooth->compute(in).command.omega_radps;
  }
  const double w_law = raw->compute(in).command.omega_radps;
  CHECK(w_smooth == Approx(w_law).epsilon(1e-3));
  // After reset the first value is the law's own (no memory of the old row).
  smooth->reset();
  in.feature.x = -0.05;
  in.stamp_s += 0.05;
  CHECK(smooth->compute(in).command.omega_radps == Approx(raw->compute(in).command.omega_radps));
}
