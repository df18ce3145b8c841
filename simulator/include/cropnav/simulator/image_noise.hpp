// Per-pixel image noise in one vectorised pass. Each channel of each pixel gets
// (b0 + b1 + b2 + b3 - 510) * std / 147.8 levels, the b random bytes: a sum of four uniforms,
// close to Gaussian with the given standard deviation (as before, with 8-bit instead of
// 16-bit uniforms). The bytes come from four interleaved xoshiro256** streams, 32 bytes per
// round; the AVX2 path and the portable path give identical images. With a sensor model the
// standard deviation depends on each byte's level (a table per frame, scalar pass).
#pragma once

#include <cstdint>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

/// The sensor model: shot noise (variance level * gain * 255 / full_well_e, in levels^2,
/// the Gaussian limit of Poisson photon counts) and read noise (std read_noise_levels * gain),
/// both after the sensor gain, plus image_noise_std that no gain scales.
struct SensorNoise {
  double full_well_e = 0.0;  // 0: no shot noise
  double read_noise_levels = 0.0;
  bool active() const { return full_well_e > 0.0 || read_noise_levels > 0.0; }
};

class ImageNoise {
 public:
  /// std_levels: standard deviation in 8-bit levels, in (0, 64] (or 0 with an active sensor).
  explicit ImageNoise(double std_levels, const SensorNoise& sensor = {});
  /// Adds noise to every byte of `image`, clamped to [0, 255]; the four streams are seeded
  /// from `rng` (one draw per stream word). gain: the sensor gain (scales shot and read
  /// noise only).
  void apply(Image& image, Rng& rng, double gain = 1.0) const;
  /// The same without the AVX2 path (for the test that both agree).
  void apply_portable(Image& image, Rng& rng) const;

 private:
  void apply_sensor(Image& image, Rng& rng, double gain) const;
  double std_levels_ = 0.0;
  SensorNoise sensor_;
  std::int16_t scale_q10_ = 0;  // std / 147.8 in units of 2^-10
};

}  // namespace cropnav::sim
