// Filter of the row feature the servo law steers on, header-only so the unit tests check the
// code the plugin runs.
//
// The fitted row line jitters from frame to frame (which plants the detector finds, the robot's
// own shadow on the front view, the robust fit's picks), and the servo law, a pure gain on the
// feature, turns that into yaw-rate jumps. A low-pass on ω removes them too, but it delays the
// whole loop. This filter predicts the feature from the command the robot was given (the
// interaction matrix of servo_law.hpp: ṡ = L·T·(v, ω)) and only smooths the part the motion
// does not explain, so the robot's own steering is not delayed:
//
//   s⁻ = s + L(s)·T·(v, ω)·dt,    s = s⁻ + α·(s_measured − s⁻),    α = dt / (τ + dt).
//
// It starts afresh on reset() (new row, camera or window: the old estimate belongs to another
// line), when P moves to another image border, after a long gap, and when the measurement
// jumps away from the prediction on two frames running (the window moved onto another row);
// one such frame alone is an outlier and is not used.
//
// After each start the filter is bypassed and then eased in over `settle_m` of travel
// (τ_eff = τ·d/settle_m): entering a row the robot converges onto a line it has just found,
// from fits of 2-6 crops that the motion model does not explain, and the smoothed feature
// lagged there (τ = 0.1 s: one crop missed at a row entry on the paper field).
#pragma once

#include <algorithm>
#include <cmath>

#include "cropnav/core/types.hpp"
#include "cropnav/ibvs/servo_law.hpp"

namespace cropnav::ibvs {

struct FeatureFilterConfig {
  double time_constant_s = 0.0;   // τ; 0: off (the measurement passes through)
  double jump_normalised = 0.15;  // innovation of X (or Y) that counts as a jump
  double jump_angle_rad = 0.2;    // innovation of Θ that counts as a jump
  double settle_m = 0.0;          // travel after a start over which τ is eased in; 0: at once
};

class FeatureFilter {
 public:
  FeatureFilter() = default;
  explicit FeatureFilter(const FeatureFilterConfig& config) : config_(config) {}

  bool enabled() const { return config_.time_constant_s > 0.0; }

  void reset() {
    has_state_ = false;
    outlier_frames_ = 0;
    v_mps_ = omega_radps_ = 0.0;
  }

  /// The command sent after the last update(): the motion the next prediction assumes.
  void commanded(double v_mps, double omega_radps) {
    v_mps_ = v_mps;
    omega_radps_ = omega_radps;
  }

  /// The filtered feature for a measurement taken at stamp_s by a camera at `mount`.
  RowFeature update(const RowFeature& measured, double stamp_s, const CameraMount& mount) {
    if (!enabled()) return measured;
    if (!std::isfinite(measured.x) || !std::isfinite(measured.y) ||
        !std::isfinite(measured.theta_rad)) {
      // Nothing to filter, and nothing to keep: the law reports it, the next frame starts afresh.
      reset();
      return measured;
    }
    const double dt_s = stamp_s - stamp_s_;
    // After more than a few time constants the old estimate would hardly count anyway.
    const bool stale = !(dt_s >= 0.0) || dt_s > 5.0 * config_.time_constant_s;
    if (!has_state_ || stale || measured.border != state_.border) return start(measured, stamp_s);
    if (dt_s == 0.0) return state_;
    travelled_m_ += std::fabs(v_mps_) * dt_s;

    const RowFeature predicted = predict(dt_s, mount);
    const bool bottom = predicted.border == RowFeature::Border::kBottom;
    const double lateral_innovation = bottom ? measured.x - predicted.x : measured.y - predicted.y;
    const double angle_innovation = wrap_line_angle(measured.theta_rad - predicted.theta_rad);
    const bool jump = std::fabs(lateral_innovation) > config_.jump_normalised ||
                      std::fabs(angle_innovation) > config_.jump_angle_rad;
    if (jump) {
      // Twice running: the line really moved (another row in the window), follow it now.
      if (++outlier_frames_ >= 2) return start(measured, stamp_s);
      state_ = predicted;
      stamp_s_ = stamp_s;
      return state_;
    }
    outlier_frames_ = 0;
    const double ease =
        config_.settle_m > 0.0 ? std::min(1.0, travelled_m_ / config_.settle_m) : 1.0;
    const double tau_s = ease * config_.time_constant_s;
    const double alpha = dt_s / (tau_s + dt_s);
    state_ = predicted;
    if (bottom) {
      state_.x += alpha * lateral_innovation;
      state_.y = measured.y;
    } else {
      state_.y += alpha * lateral_innovation;
      state_.x = measured.x;
    }
    state_.theta_rad = wrap_line_angle(predicted.theta_rad + alpha * angle_innovation);
    stamp_s_ = stamp_s;
    return state_;
  }

 private:
  RowFeature start(const RowFeature& measured, double stamp_s) {
    state_ = measured;
    stamp_s_ = stamp_s;
    has_state_ = true;
    outlier_frames_ = 0;
    travelled_m_ = 0.0;
    return state_;
  }

  /// The feature after dt_s of the last command, by the interaction matrix at the estimate.
  RowFeature predict(double dt_s, const CameraMount& mount) const {
    const Eigen::Matrix<double, 3, 6> L = feature_interaction(state_, mount.tilt_rad, mount.z_m);
    const Eigen::Vector3d rate =
        L * robot_to_camera_twist(mount) * Eigen::Vector2d(v_mps_, omega_radps_);
    RowFeature p = state_;
    if (!rate.allFinite()) return p;
    if (p.border == RowFeature::Border::kBottom)
      p.x += rate(0) * dt_s;
    else
      p.y += rate(1) * dt_s;
    p.theta_rad = wrap_line_angle(p.theta_rad + rate(2) * dt_s);
    return p;
  }

  FeatureFilterConfig config_;
  bool has_state_ = false;
  int outlier_frames_ = 0;
  RowFeature state_;
  double stamp_s_ = 0.0;
  double travelled_m_ = 0.0;  // since the last start, by the commands
  double v_mps_ = 0.0, omega_radps_ = 0.0;
};

}  // namespace cropnav::ibvs
