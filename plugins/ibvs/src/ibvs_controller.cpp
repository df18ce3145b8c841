// `ibvs` controller plugin: the visual-servoing law of servo_law.hpp behind the Controller
// interface, with the camera pose it assumes settable apart from the robot's real mount.
#include <algorithm>
#include <cmath>
#include <optional>

#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/ibvs/feature_filter.hpp"
#include "cropnav/ibvs/servo_law.hpp"

namespace cropnav::ibvs {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

struct IbvsConfig {
  double gain = 3.0;
  std::optional<double> angle_gain;
  double angle_weight = 0.2;
  double column_angle_weight = 0.0;
  std::optional<double> tilt_deg;
  std::optional<double> height_m;
  std::optional<double> offset_m;
  // Off by default: 0.15 s halves the yaw-rate jerk of the default run but loses rows with
  // `navigation.row_spacing: estimate` at 60/75/80 cm spacing (worlds/sweeps/row_spacing.yaml).
  double omega_time_constant_s = 0.0;
  // 0.07 s: the default run's yaw-rate change while following 1.10 -> 0.70 rad/s² at the same
  // accuracy; eased in over feature_settle_m after each reset, since at the row entries it
  // lagged. 0.1 s smooths more (0.60) but tips the tiny field's low-friction run over (2/3
  // rows). See plugins/ibvs/README.md.
  double feature_time_constant_s = 0.07;
  double feature_jump = 0.15;
  double feature_jump_angle_deg = 12.0;
  double feature_settle_m = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("gain", gain, Unit{"1/s"}, Range{0.0, 50.0},
            "λ: convergence rate of the controlled feature pair (X or Y, Θ)");
    v.field("angle_gain", angle_gain, Unit{"1/s"}, Range{0.0, 50.0},
            "λ for the Θ component alone (default: gain)");
    v.field("angle_weight", angle_weight, Unit{}, Range{0.0, 1.0},
            "weight of Θ against X in the row controller's least squares (1: the design's law; "
            "lower favours the lateral error)");
    v.field("column_angle_weight", column_angle_weight, Unit{}, Range{0.0, 1.0},
            "weight of Θ in the column controller (P on a side border); 1 is the (Y, Θ) pair, 0 "
            "servos Y alone (see servo_law.hpp)");
    v.field("tilt_deg", tilt_deg, Unit{"deg"}, Range{1.0, 90.0},
            "camera tilt the law assumes (default: the robot's mount)");
    v.field("height_m", height_m, Unit{"m"}, Range{0.05, 5.0},
            "camera height t_z the law assumes (default: the mount)");
    v.field("offset_m", offset_m, Unit{"m"}, Range{0.0, 5.0},
            "|t_x|, camera distance ahead of/behind the centre of rotation the law assumes "
            "(default: the mount)");
    v.field("omega_time_constant_s", omega_time_constant_s, Unit{"s"}, Range{0.0, 5.0},
            "first-order low-pass on the yaw rate: the fitted row jitters from frame to frame "
            "and the raw law passes that on to the drive train; 0: off");
    v.field("feature_time_constant_s", feature_time_constant_s, Unit{"s"}, Range{0.0, 5.0},
            "time constant of the row-feature filter: smooths the part of the feature's change "
            "that the robot's own motion does not explain; 0: off");
    v.field("feature_jump", feature_jump, Unit{}, Range{0.0, 10.0},
            "normalised change of X (or Y) against the prediction that the filter takes for a "
            "jump: skipped once, followed at once when it persists");
    v.field("feature_jump_angle_deg", feature_jump_angle_deg, Unit{"deg"}, Range{0.0, 90.0},
            "the same for the row angle Θ");
    v.field("feature_settle_m", feature_settle_m, Unit{"m"}, Range{0.0, 10.0},
            "travel after a reset (new row, camera, window) over which the row-feature filter "
            "is eased in from none: the entry onto a row just found is not smoothed; 0: at once");
  }
};

class IbvsController final : public Controller {
 public:
  ParamSpecs parameters() const override { return specs_of(IbvsConfig{}); }

  void configure(const ParamSet& params) override {
    const IbvsConfig c = config_from<IbvsConfig>(params);
    gain_x_ = c.gain;
    gain_theta_ = c.angle_gain.value_or(gain_x_);
    angle_weight_ = c.angle_weight;
    column_angle_weight_ = c.column_angle_weight;
    tilt_rad_ = c.tilt_deg;
    if (tilt_rad_) *tilt_rad_ *= kDegToRad;
    height_m_ = c.height_m;
    offset_m_ = c.offset_m;
    omega_time_constant_s_ = c.omega_time_constant_s;
    feature_filter_ = FeatureFilter(FeatureFilterConfig{c.feature_time_constant_s, c.feature_jump,
                                                        c.feature_jump_angle_deg * kDegToRad,
                                                        c.feature_settle_m});
    reset();
  }

  // A new row, camera or window: the filtered feature and yaw rate of the old one mean nothing
  // there.
  void reset() override {
    has_previous_ = false;
    feature_filter_.reset();
  }

  ControlOutput compute(const ControlInput& input) override {
    CameraMount mount = input.camera_setup.mount;
    if (tilt_rad_) mount.tilt_rad = *tilt_rad_;
    if (height_m_) mount.z_m = *height_m_;
    if (offset_m_) mount.x_m = mount.faces_backward ? -*offset_m_ : *offset_m_;
    const RowFeature feature = feature_filter_.update(input.feature, input.stamp_s, mount);
    const ServoResult r = servo(feature, mount, input.camera_setup.intrinsics, input.v_ref_mps,
                                gain_x_, gain_theta_, angle_weight_, column_angle_weight_);
    ControlOutput out;
    out.command.v_mps = input.v_ref_mps;
    // Without a valid control the loop holds ω = 0: the next prediction assumes that.
    feature_filter_.commanded(input.v_ref_mps, 0.0);
    if (r.singular) {
      // No yaw rate moves the feature (J_ω = 0): there is nothing to servo on.
      out.valid = false;
      out.reason = "singular interaction: no yaw rate changes the feature";
      return out;
    }
    if (!std::isfinite(r.omega_radps)) {
      out.valid = false;
      out.reason = "non-finite yaw rate";
      return out;
    }
    const double limit = std::max(0.0, input.max_yaw_rate_radps);
    out.command.omega_radps = std::clamp(smoothed(r.omega_radps, input.stamp_s), -limit, limit);
    feature_filter_.commanded(out.command.v_mps, out.command.omega_radps);
    return out;
  }

 private:
  /// First-order low-pass over the ticks' stamps (a tick with no time step keeps the value).
  double smoothed(double omega_radps, double stamp_s) {
    if (omega_time_constant_s_ <= 0.0) return omega_radps;
    // A clock that went back is a new run: start afresh.
    if (has_previous_ && stamp_s >= previous_stamp_s_) {
      const double dt_s = stamp_s - previous_stamp_s_;
      const double alpha = dt_s / (omega_time_constant_s_ + dt_s);
      omega_radps = filtered_omega_radps_ + alpha * (omega_radps - filtered_omega_radps_);
    }
    has_previous_ = true;
    previous_stamp_s_ = stamp_s;
    filtered_omega_radps_ = omega_radps;
    return omega_radps;
  }

  FeatureFilter feature_filter_;
  double omega_time_constant_s_ = 0.0;
  bool has_previous_ = false;
  double previous_stamp_s_ = 0.0, filtered_omega_radps_ = 0.0;
  double gain_x_ = 1.0, gain_theta_ = 1.0, angle_weight_ = 1.0, column_angle_weight_ = 0.0;
  std::optional<double> tilt_rad_, height_m_, offset_m_;
};

}  // namespace
}  // namespace cropnav::ibvs

CROPNAV_EXPORT_PLUGIN(controller, "ibvs", cropnav::ibvs::IbvsController,
                      "image-based visual servoing on the row feature (Cherubini et al.)")
