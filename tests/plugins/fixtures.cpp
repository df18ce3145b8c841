// Small, well-behaved plugins of every kind that the core's tests load through the real host.
// They are test fixtures only (built into build/tests/plugins, never shipped): each declares
// parameters of every type so the scenario validator can be exercised without the real
// detectors, controllers, robots and backends.
#include <cmath>
#include <stdexcept>

#include "cropnav/core/plugin.hpp"

namespace {

using cropnav::ParamSpec;
using cropnav::ParamSpecs;

#if defined(CROPNAV_FIXTURE_DETECTOR)
// Reports the brightest pixel of the frame as a "plant": enough to check a call reached it.
class FixtureDetector final : public cropnav::Detector {
 public:
  ParamSpecs parameters() const override {
    return {ParamSpec::Double("threshold", 10.0, "", 0.0, 255.0, "minimum brightness"),
            ParamSpec::Int("min_area_px", 4, 0, 1e6, "smallest blob"),
            ParamSpec::Bool("normalise", false, "use chromatic coordinates"),
            ParamSpec::Choice("mode", "fast", {"fast", "exact"}, "algorithm"),
            ParamSpec::Double("morph.kernel_px", 3.0, "px", 1.0, 31.0, "opening kernel"),
            ParamSpec::OptionalDouble("fixed_threshold", "", 0.0, 255.0, "overrides Otsu")};
  }
  void configure(const cropnav::ParamSet& params) override {
    threshold_ = params.get_double("threshold");
  }
  void detect(const cropnav::ImageView& frame, const cropnav::DetectOptions&,
              cropnav::Detections& out) override {
    out.clear();
    if (frame.empty()) return;
    const int bpp = cropnav::bytes_per_pixel(frame.format);
    int best = -1, best_u = 0, best_v = 0;
    for (int v = 0; v < frame.height; ++v) {
      for (int u = 0; u < frame.width; ++u) {
        const int value = frame.data[v * frame.stride_bytes + u * bpp];
        if (value > best) best = value, best_u = u, best_v = v;
      }
    }
    if (best >= threshold_) out.plants.push_back({double(best_u), double(best_v), 1.0});
  }

 private:
  double threshold_ = 0.0;
};
CROPNAV_EXPORT_PLUGIN(detector, "fixture", FixtureDetector, "test fixture: brightest pixel")
#endif

#if defined(CROPNAV_FIXTURE_CONTROLLER)
// omega = -gain * x: a proportional law, so tests can check the value that comes back; a
// non-finite x is "no valid control".
class FixtureController final : public cropnav::Controller {
 public:
  ParamSpecs parameters() const override {
    return {ParamSpec::Double("gain", 1.0, "1/s", 0.0, 100.0, "proportional gain")};
  }
  void configure(const cropnav::ParamSet& params) override { gain_ = params.get_double("gain"); }
  void reset() override {}
  cropnav::ControlOutput compute(const cropnav::ControlInput& input) override {
    if (!std::isfinite(input.feature.x))
      return {{input.v_ref_mps, 0.0}, false, "non-finite feature x"};
    return {{input.v_ref_mps, -gain_ * input.feature.x}, true, {}};
  }

 private:
  double gain_ = 1.0;
};
CROPNAV_EXPORT_PLUGIN(controller, "fixture", FixtureController, "test fixture: omega = -gain*x")
#endif

#if defined(CROPNAV_FIXTURE_ROBOT)
class FixtureRobot final : public cropnav::Robot {
 public:
  ParamSpecs parameters() const override {
    return {ParamSpec::Double("track_m", 0.5, "m", 0.1, 3.0, "wheel track"),
            ParamSpec::Double("wheel_radius_m", 0.1, "m", 0.01, 1.0, "wheel radius")};
  }
  void configure(const cropnav::ParamSet& params) override {
    description_.name = "fixture";
    description_.track_m = description_.effective_track_m = params.get_double("track_m");
    description_.wheel_radius_m = params.get_double("wheel_radius_m");
  }
  cropnav::RobotDescription describe() const override { return description_; }
  cropnav::WheelCommand mix(const cropnav::VelocityCommand& c) const override {
    const double half = 0.5 * description_.effective_track_m;
    return {(c.v_mps - half * c.omega_radps) / description_.wheel_radius_m,
            (c.v_mps + half * c.omega_radps) / description_.wheel_radius_m};
  }

 private:
  cropnav::RobotDescription description_;
};
CROPNAV_EXPORT_PLUGIN(robot, "fixture", FixtureRobot, "test fixture: differential drive")
#endif

#if defined(CROPNAV_FIXTURE_BACKEND)
// A clock that advances and a grey frame; no physics. Declares a `world` section.
class FixtureBackend final : public cropnav::Backend {
 public:
  ParamSpecs parameters() const override {
    return {ParamSpec::Int("frame_width_px", 8, 1, 4096, "frame width")};
  }
  ParamSpecs world_parameters() const override {
    return {ParamSpec::Int("rows", 4, 1, 1000, "number of rows"),
            ParamSpec::Double("row_length_m", 10.0, "m", 0.5, 1000.0, "row length"),
            ParamSpec::Choice("shape", "straight", {"straight", "sine"}, "row shape"),
            ParamSpec::Double("terrain.amplitude_m", 0.0, "m", 0.0, 1.0, "terrain noise")};
  }
  void configure(const cropnav::ParamSet& params) override {
    width_ = static_cast<int>(params.get_int("frame_width_px"));
  }
  void start(const cropnav::Robot&, const cropnav::ParamSet&, std::uint64_t) override {
    frame_.width = width_;
    frame_.height = 4;
    frame_.format = cropnav::PixelFormat::kGray8;
    frame_.pixels.assign(static_cast<size_t>(width_) * 4, 128);
  }
  double now_s() const override { return time_s_; }
  bool grab(cropnav::CameraId, cropnav::ImageView& frame) override {
    frame = frame_.view();
    frame.stamp_s = time_s_;
    return true;
  }
  void command(const cropnav::VelocityCommand& command) override { last_ = command; }
  bool step(double dt_s) override {
    time_s_ += dt_s;
    return true;
  }

 private:
  int width_ = 8;
  double time_s_ = 0.0;
  cropnav::Image frame_;
  cropnav::VelocityCommand last_;
};
CROPNAV_EXPORT_PLUGIN(backend, "fixture", FixtureBackend, "test fixture: clock and grey frames")
#endif

}  // namespace
