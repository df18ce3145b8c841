// Image noise: the vectorised and the portable path agree byte for byte, the noise has the
// configured standard deviation and no bias, and it is seeded.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/simulator/image_noise.hpp"

using namespace cropnav;

namespace {
Image grey(int w, int h) {
  Image img;
  img.width = w;
  img.height = h;
  img.pixels.assign(static_cast<std::size_t>(w) * h * 3, 128);
  return img;
}
}  // namespace

TEST_CASE("sim image noise: both paths agree, std and mean as configured", "[sim][noise]") {
  for (double sigma : {2.0, 5.0, 20.0}) {
    INFO("sigma " << sigma);
    const sim::ImageNoise noise(sigma);
    Image fast = grey(643, 97), portable = grey(643, 97);  // a size that leaves a tail
    sim::Rng a(7), b(7);
    noise.apply(fast, a);
    noise.apply_portable(portable, b);
    CHECK(fast.pixels == portable.pixels);
    double sum = 0.0, sum2 = 0.0;
    for (std::uint8_t v : fast.pixels) {
      sum += v - 128.0;
      sum2 += (v - 128.0) * (v - 128.0);
    }
    const double n = static_cast<double>(fast.pixels.size());
    CHECK(std::fabs(sum / n) < 0.05 * sigma);
    CHECK(std::sqrt(sum2 / n) == Approx(sigma).epsilon(0.03));
  }
}

TEST_CASE("sim image noise: seeded, clamped at the ends of the range", "[sim][noise]") {
  const sim::ImageNoise noise(30.0);
  Image x = grey(64, 64), y = grey(64, 64), z = grey(64, 64);
  sim::Rng a(1), b(1), c(2);
  noise.apply(x, a);
  noise.apply(y, b);
  noise.apply(z, c);
  CHECK(x.pixels == y.pixels);
  CHECK(x.pixels != z.pixels);
  Image dark = grey(64, 64);
  std::fill(dark.pixels.begin(), dark.pixels.end(), 3);
  sim::Rng d(3);
  noise.apply(dark, d);
  int zeros = 0;
  for (std::uint8_t v : dark.pixels) zeros += v == 0;
  CHECK(zeros > static_cast<int>(dark.pixels.size()) / 4);  // clamped, not wrapped to 255
  CHECK(*std::max_element(dark.pixels.begin(), dark.pixels.end()) < 200);
}
