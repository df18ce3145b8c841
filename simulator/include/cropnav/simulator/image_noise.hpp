// Per-pixel image noise in one vectorised pass. Each channel of each pixel gets
// (b0 + b1 + b2 + b3 - 510) * std / 147.8 levels, the b random bytes: a sum of four uniforms,
// close to Gaussian with the given standard deviation (as before, with 8-bit instead of
// 16-bit uniforms). The bytes come from four interleaved xoshiro256** streams, 32 bytes per
// round; the AVX2 path and the portable path give identical images.
#pragma once

#include <cstdint>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

class ImageNoise {
 public:
  /// std_levels: standard deviation in 8-bit levels, in (0, 64].
  explicit ImageNoise(double std_levels);
  /// Adds noise to every byte of `image`, clamped to [0, 255]; the four streams are seeded
  /// from `rng` (one draw per stream word).
  void apply(Image& image, Rng& rng) const;
  /// The same without the AVX2 path (for the test that both agree).
  void apply_portable(Image& image, Rng& rng) const;

 private:
  std::int16_t scale_q10_ = 0;  // std / 147.8 in units of 2^-10
};

}  // namespace cropnav::sim
