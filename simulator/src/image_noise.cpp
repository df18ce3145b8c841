#include "cropnav/simulator/image_noise.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cropnav::sim {

ImageNoise::ImageNoise(double std_levels) : table_(65536, 0) {
  if (!(std_levels > 0.0)) throw std::invalid_argument("image noise: std must be positive");
  // Index i stands for the quantile (i + 0.5) / 65536 of N(0, std); its value is the integer
  // level the quantile rounds to. The bin of level k is [k - 0.5, k + 0.5) in noise units,
  // so it covers the indices whose quantile falls between Phi((k -+ 0.5) / std).
  auto cdf = [std_levels](double x) { return 0.5 * std::erfc(-x / (std_levels * M_SQRT2)); };
  const int max_level = 255;
  std::size_t i = 0;
  for (int k = -max_level; k <= max_level && i < table_.size(); ++k) {
    const double upper = k == max_level ? 1.0 : cdf(k + 0.5);
    // Index i belongs to level k while (i + 0.5) / 65536 < upper.
    while (i < table_.size() && (static_cast<double>(i) + 0.5) / 65536.0 < upper) {
      table_[i++] = static_cast<std::int16_t>(k);
    }
  }
}

void ImageNoise::apply(Image& image, Rng& rng) const {
  std::uint8_t* px = image.pixels.data();
  const std::size_t n = image.pixels.size();
  const std::int16_t* table = table_.data();
  auto add = [table](std::uint8_t& p, std::uint64_t index) {
    const int v = p + table[index & 0xFFFF];
    p = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
  };
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const std::uint64_t r = rng.next();
    add(px[k], r);
    add(px[k + 1], r >> 16);
    add(px[k + 2], r >> 32);
    add(px[k + 3], r >> 48);
  }
  if (k < n) {
    const std::uint64_t r = rng.next();
    for (int s = 0; k < n; ++k, s += 16) add(px[k], r >> s);
  }
}

}  // namespace cropnav::sim
