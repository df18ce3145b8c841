// Image formation of the simulated camera beyond the pinhole render, in a real camera's order:
// optics (motion blur over the exposure time, lens distortion) -> exposure and white-balance
// gains -> sensor noise (ImageNoise, applied by the backend) -> 8-bit quantisation -> JPEG.
// The auto-exposure meters each delivered frame and sets the gain of the next.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/rng.hpp"
#include "cropnav/simulator/world_params.hpp"

namespace cropnav::sim {

class Renderer;

/// Gain control toward a target mean level: each frame moves the log gain by a fraction
/// 1 - exp(-dt / tau) of the log error, so (the image mean being proportional to the gain) a
/// step in scene brightness decays as exp(-t / tau).
class AutoExposure {
 public:
  static constexpr double kMinGain = 1.0 / 16.0, kMaxGain = 16.0;
  AutoExposure(double target_level, double time_constant_s);
  double gain() const { return gain_; }
  /// The mean level of a frame taken at gain(), dt_s after the previous frame.
  void observe(double mean_level, double dt_s);

 private:
  double target_level_;
  double time_constant_s_;
  double gain_ = 1.0;
};

/// Slow random drift of the red and blue gains (green fixed): each log gain is an
/// Ornstein-Uhlenbeck process with the given stationary std and correlation time, started from
/// its stationary distribution.
class WhiteBalanceDrift {
 public:
  WhiteBalanceDrift(double std, double correlation_time_s, std::uint64_t seed);
  void advance(double dt_s);
  /// Gain of channel 0 (red), 1 (green), 2 (blue).
  double gain(int channel) const;

 private:
  double std_, correlation_time_s_;
  Rng rng_;
  double log_red_ = 0.0, log_blue_ = 0.0;
};

/// The robot poses of the last span_s seconds (one per physics step), for motion blur.
class PoseHistory {
 public:
  explicit PoseHistory(double span_s) : span_s_(span_s) {}
  void clear() { entries_.clear(); }
  void push(double t_s, const double T_world_robot[16]);
  /// The pose at t_s, interpolated between the recorded ones (clamped to the oldest and the
  /// newest); false when nothing is recorded.
  bool at(double t_s, double T_world_robot[16]) const;

 private:
  struct Entry {
    double t_s;
    double T[16];
  };
  double span_s_;
  std::deque<Entry> entries_;
};

/// Resampling of a pinhole render into the image of a distorted lens with the same fx, fy, cx,
/// cy (bilinear). The render is wider than the output where barrel distortion pulls in more of
/// the scene: render_intrinsics() says what to render.
class LensDistortion {
 public:
  /// Throws std::invalid_argument when the distortion cannot be inverted over the image.
  explicit LensDistortion(const CameraIntrinsics& lens);
  ~LensDistortion();
  LensDistortion(const LensDistortion&) = delete;
  LensDistortion& operator=(const LensDistortion&) = delete;
  const CameraIntrinsics& render_intrinsics() const { return render_; }
  /// `pinhole` rendered with render_intrinsics() -> `out`, the lens's image (kRgb8).
  void apply(const Image& pinhole, Image& out) const;

 private:
  struct Maps;
  CameraIntrinsics lens_, render_;
  std::unique_ptr<Maps> maps_;
};

/// JPEG encode + decode at `quality` (1..100), in place (kRgb8).
void jpeg_roundtrip(Image& image, int quality);

/// Mean level of all channels (every 4th pixel of every 4th row).
double mean_level(const Image& image);

/// One camera's image formation, state included (auto-exposure, white balance).
class CameraEffects {
 public:
  /// True when `config` or the lens asks for anything beyond a plain render.
  static bool needed(const CameraEffectsConfig& config, const CameraIntrinsics& lens);
  CameraEffects(const CameraEffectsConfig& config, const CameraIntrinsics& lens,
                std::uint64_t seed);
  ~CameraEffects();
  /// The sensor gain of the next frame (auto-exposure; 1 without it).
  double gain() const { return ae_ ? ae_->gain() : 1.0; }
  /// Optics and gains: renders `camera` (with the effects' lens) at the poses over the exposure
  /// time ending at t_s (motion blur when poses is given and the exposure time > 0), else at
  /// T_world_robot, with exposure_gain times the auto-exposure gain, then the lens distortion
  /// and the white balance.
  void capture(Renderer& renderer, const CameraSetup& camera, const double T_world_robot[16],
               const PoseHistory* poses, double t_s, double exposure_gain, Image& out);
  /// After sensor noise: JPEG, then the auto-exposure meters the frame as delivered.
  void finish(Image& frame, double t_s);
  const CameraEffectsConfig& config() const { return config_; }

 private:
  CameraEffectsConfig config_;
  std::unique_ptr<LensDistortion> lens_;
  std::unique_ptr<AutoExposure> ae_;
  std::unique_ptr<WhiteBalanceDrift> wb_;
  double last_capture_s_ = -1.0, last_meter_s_ = -1.0;
  Image render_, sub_frame_;
  std::vector<std::uint16_t> sum_;
};

}  // namespace cropnav::sim
