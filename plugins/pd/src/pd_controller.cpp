// `pd` controller plugin: the baseline the visual-servoing law is compared against.
// ω = −( σ·(k_p·X_b + k_d·dX_b/dt) + k_Θ·Θ ), clamped to the robot's yaw-rate limit, where
// X_b is the row's lateral image offset extrapolated to the bottom image row (continuous when
// P moves from the bottom to a side border) and σ = +1 when the camera faces the direction of
// travel, −1 when it looks away from it (the lateral error then acts with the opposite sign).
#include <algorithm>
#include <cmath>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav::pd {
namespace {

struct PdConfig {
  double kp_x = 1.5;
  double kd_x = 0.1;
  double kp_theta = 1.0;
  double derivative_filter_s = 0.1;

  template <class V>
  void visit(V& v) {
    v.field("kp_x", kp_x, Unit{"rad/s"}, Range{0.0, 100.0},
            "ω per unit of normalised lateral image offset X");
    v.field("kd_x", kd_x, Unit{"rad"}, Range{0.0, 100.0},
            "ω per unit/s of the rate of change of X");
    v.field("kp_theta", kp_theta, Unit{"1/s"}, Range{0.0, 100.0}, "ω per radian of row angle Θ");
    v.field("derivative_filter_s", derivative_filter_s, Unit{"s"}, Range{0.0, 10.0},
            "time constant of the low-pass on dX/dt (0: raw difference)");
  }
};

class PdController final : public Controller {
 public:
  ParamSpecs parameters() const override { return specs_of(PdConfig{}); }

  void configure(const ParamSet& params) override {
    const PdConfig c = config_from<PdConfig>(params);
    kp_x_ = c.kp_x;
    kd_x_ = c.kd_x;
    kp_theta_ = c.kp_theta;
    filter_s_ = c.derivative_filter_s;
  }

  void reset() override { has_previous_ = false; }

  ControlOutput compute(const ControlInput& input) override {
    RowFeature feature = input.feature;
    feature.theta_rad = wrap_line_angle(feature.theta_rad);
    const double theta = feature.theta_rad;
    const double x_bottom = bottom_crossing_x(feature, input.camera_setup.intrinsics);
    if (!std::isfinite(x_bottom) || !std::isfinite(theta)) {
      // Keeps the derivative's memory clean: the next finite feature starts it afresh.
      has_previous_ = false;
      return ControlOutput{{input.v_ref_mps, 0.0}, false, "non-finite row feature"};
    }

    double dx_dt = 0.0;
    if (has_previous_ && input.stamp_s > previous_stamp_s_) {
      const double dt = input.stamp_s - previous_stamp_s_;
      const double raw = (x_bottom - previous_x_) / dt;
      const double alpha = filter_s_ > 0.0 ? dt / (filter_s_ + dt) : 1.0;
      dx_dt_filtered_ += alpha * (raw - dx_dt_filtered_);
      dx_dt = dx_dt_filtered_;
    } else {
      dx_dt_filtered_ = 0.0;
    }
    has_previous_ = true;
    previous_x_ = x_bottom;
    previous_stamp_s_ = input.stamp_s;

    const bool faces_travel = (input.camera == CameraId::kFront) == (input.v_ref_mps >= 0.0);
    const double sigma = faces_travel ? 1.0 : -1.0;
    double omega = -(sigma * (kp_x_ * x_bottom + kd_x_ * dx_dt) + kp_theta_ * theta);
    const double limit = std::max(0.0, input.max_yaw_rate_radps);
    if (!std::isfinite(omega))
      return ControlOutput{{input.v_ref_mps, 0.0}, false, "non-finite yaw rate"};
    return ControlOutput{{input.v_ref_mps, std::clamp(omega, -limit, limit)}, true, {}};
  }

 private:
  double kp_x_ = 1.5, kd_x_ = 0.1, kp_theta_ = 1.0, filter_s_ = 0.1;
  bool has_previous_ = false;
  double previous_x_ = 0.0, previous_stamp_s_ = 0.0, dx_dt_filtered_ = 0.0;
};

}  // namespace
}  // namespace cropnav::pd

CROPNAV_EXPORT_PLUGIN(controller, "pd", cropnav::pd::PdController,
                      "proportional-derivative baseline on the row feature (X, Θ)")
