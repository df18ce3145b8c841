// The `truth` detector (simulation only): projects the simulator's true plant positions through
// the camera model instead of looking at pixels, so controller and navigation studies run with
// rendering off. Visibility is the camera frustum (image bounds, near and far clip); optional
// pixel noise on the centres, dropout and a minimum area, all seeded.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

#include "cropnav/core/camera_model.hpp"
#include "cropnav/core/param_binding.hpp"
#include "cropnav/core/plugin.hpp"
#include "cropnav/simulator/rng.hpp"

namespace {

using namespace cropnav;

struct TruthConfig {
  double position_noise_px = 0.0;
  double dropout_probability = 0.0;
  double min_area_px = 0.0;
  bool weeds = true;
  std::int64_t seed = 0;
  template <class V>
  void visit(V& v) {
    v.field("position_noise_px", position_noise_px, Unit{"px"}, Range{0.0, 100.0},
            "standard deviation of the Gaussian noise added to each centre (u and v)");
    v.field("dropout_probability", dropout_probability, Unit{}, Range{0.0, 1.0},
            "probability that a visible plant is not reported in a frame");
    v.field("min_area_px", min_area_px, Unit{"px^2"}, Range{0.0, 1e6},
            "plants whose projected area is smaller are not reported");
    v.field("weeds", weeds, "report weeds too (a colour detector sees them as vegetation)");
    v.field("seed", seed, Unit{}, Range{0.0, 4294967295.0}, "seed of the noise and dropout draws");
  }
};

class TruthDetector final : public Detector {
 public:
  ParamSpecs parameters() const override { return specs_of(TruthConfig{}); }

  void configure(const ParamSet& p) override {
    config_ = config_from<TruthConfig>(p);
    rng_ = std::make_unique<sim::Rng>(
        sim::stream_seed(static_cast<std::uint64_t>(config_.seed), "truth_detector"));
  }

  bool simulation_only() const override { return true; }
  void attach_simulator(const Backend& backend) override { backend_ = &backend; }

  void detect(const ImageView& frame, const DetectOptions& options, Detections& out) override {
    out.clear();
    if (backend_ == nullptr || !rng_ || frame.empty()) return;
    if (!backend_->true_view(frame, view_)) return;
    const CameraIntrinsics& in = view_.camera.intrinsics;
    // T_world_camera = T_world_robot * T_robot_camera; a point in C is R_wc^T (p_W - o).
    const CameraInRobot rc = camera_in_robot(view_.camera.mount);
    const double* T = view_.T_world_robot;
    double R_wc[9], o[3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        R_wc[r * 3 + c] = 0.0;
        for (int k = 0; k < 3; ++k) R_wc[r * 3 + c] += T[r * 4 + k] * rc.R_robot_camera[k * 3 + c];
      }
      o[r] = T[r * 4 + 3] + T[r * 4 + 0] * rc.t_robot_camera.x +
             T[r * 4 + 1] * rc.t_robot_camera.y + T[r * 4 + 2] * rc.t_robot_camera.z;
    }
    auto to_camera = [&](double x, double y, double z, double p_c[3]) {
      const double d[3] = {x - o[0], y - o[1], z - o[2]};
      for (int c = 0; c < 3; ++c) {
        p_c[c] = R_wc[0 * 3 + c] * d[0] + R_wc[1 * 3 + c] * d[1] + R_wc[2 * 3 + c] * d[2];
      }
    };
    const bool mask = options.want_mask;
    if (mask) {
      out.mask.assign(static_cast<std::size_t>(frame.width) * frame.height, 0);
      out.mask_width = frame.width;
      out.mask_height = frame.height;
    }
    // The camera model's pixels may differ from the frame's size (a rescaled frame): report in
    // the frame's pixels.
    const double sx = static_cast<double>(frame.width) / in.width_px;
    const double sy = static_cast<double>(frame.height) / in.height_px;
    for (const TruePlant& p : view_.plants) {
      if (p.row < 0 && !config_.weeds) continue;
      double c[3];
      to_camera(p.x_m, p.y_m, p.z_m, c);
      if (c[2] < view_.near_clip_m || c[2] > view_.far_clip_m) continue;
      double u = in.cx_px + in.fx_px * c[0] / c[2];
      double v = in.cy_px + in.fy_px * c[1] / c[2];
      if (in.distorted()) distort_pixel(in, u, v, u, v);  // where the lens puts the centre
      // Visible when the centre lies on the image (pixel centres at integers, edges at -0.5).
      if (u < -0.5 || v < -0.5 || u >= in.width_px - 0.5 || v >= in.height_px - 0.5) continue;
      // Apparent size: the projected half-extents of the leaf disc along x_W and y_W.
      double half_u = 0.0, half_v = 0.0;
      for (int axis = 0; axis < 2; ++axis) {
        double e[3];
        to_camera(p.x_m + (axis == 0 ? p.radius_m : 0.0), p.y_m + (axis == 1 ? p.radius_m : 0.0),
                  p.z_m, e);
        if (e[2] <= 1e-9) continue;
        half_u = std::max(half_u, std::fabs(in.cx_px + in.fx_px * e[0] / e[2] - u));
        half_v = std::max(half_v, std::fabs(in.cy_px + in.fy_px * e[1] / e[2] - v));
      }
      const double area_px = M_PI * half_u * half_v * sx * sy;
      // Every visible plant draws the same numbers, so a change of one parameter does not shift
      // the draws of the others.
      const bool dropped = rng_->uniform() < config_.dropout_probability;
      const double du = config_.position_noise_px * rng_->normal();
      const double dv = config_.position_noise_px * rng_->normal();
      if (dropped || area_px < config_.min_area_px) continue;
      PlantDetection d;
      d.u_px = (u + du) * sx;
      d.v_px = (v + dv) * sy;
      d.area_px = area_px;
      out.plants.push_back(d);
      if (mask) paint(out, d.u_px, d.v_px, half_u * sx, half_v * sy);
    }
  }

 private:
  // A filled axis-aligned ellipse in the mask (for overlays only).
  static void paint(Detections& out, double u, double v, double ru, double rv) {
    const int w = out.mask_width, h = out.mask_height;
    ru = std::max(ru, 0.5);
    rv = std::max(rv, 0.5);
    const int y0 = std::max(0, static_cast<int>(std::floor(v - rv)));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(v + rv)));
    for (int y = y0; y <= y1; ++y) {
      const double t = (y - v) / rv;
      if (t * t > 1.0) continue;
      const double half = ru * std::sqrt(1.0 - t * t);
      const int x0 = std::max(0, static_cast<int>(std::ceil(u - half)));
      const int x1 = std::min(w - 1, static_cast<int>(std::floor(u + half)));
      for (int x = x0; x <= x1; ++x) out.mask[static_cast<std::size_t>(y) * w + x] = 255;
    }
  }

  TruthConfig config_;
  std::unique_ptr<sim::Rng> rng_;
  const Backend* backend_ = nullptr;
  TrueView view_;
};

}  // namespace

CROPNAV_EXPORT_PLUGIN(detector, "truth", TruthDetector,
                      "SIMULATION ONLY: true plant positions projected through the camera model "
                      "(no pixels; refused on hardware backends)")
