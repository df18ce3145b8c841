// Per-pixel image noise in one pass: a seeded uniform 16-bit index picks a Gaussian quantile
// from a table, four samples per 64-bit draw.
#pragma once

#include <cstdint>
#include <vector>

#include "cropnav/core/types.hpp"
#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

class ImageNoise {
 public:
  /// std_levels: standard deviation in 8-bit levels (> 0).
  explicit ImageNoise(double std_levels);
  /// Adds noise to every byte of `image` (each channel independently), clamped to [0, 255].
  void apply(Image& image, Rng& rng) const;
  /// The noise value (levels, rounded) of table index k in [0, 65536).
  int offset(int k) const { return table_[static_cast<std::size_t>(k)]; }

 private:
  std::vector<std::int16_t> table_;  // 65536 quantiles of N(0, std), rounded to integers
};

}  // namespace cropnav::sim
