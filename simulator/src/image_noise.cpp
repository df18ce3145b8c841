#include "cropnav/simulator/image_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace cropnav::sim {

namespace {

// Standard deviation of the sum of four uniform bytes: sqrt(4 * (256^2 - 1) / 12).
constexpr double kSumStd = 147.8005;

struct Streams {
  std::uint64_t s[4][4];  // s[word][lane]: the layout the AVX2 path loads as four vectors
  explicit Streams(Rng& rng) {
    for (int lane = 0; lane < 4; ++lane) {
      for (int word = 0; word < 4; ++word) s[word][lane] = rng.next();
    }
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  // One xoshiro256** step of every lane; 32 random bytes, lane l in bytes 8l..8l+7.
  void next(std::uint8_t out[32]) {
    for (int l = 0; l < 4; ++l) {
      const std::uint64_t result = rotl(s[1][l] * 5, 7) * 9;
      const std::uint64_t t = s[1][l] << 17;
      s[2][l] ^= s[0][l];
      s[3][l] ^= s[1][l];
      s[1][l] ^= s[2][l];
      s[0][l] ^= s[3][l];
      s[2][l] ^= t;
      s[3][l] = rotl(s[3][l], 45);
      std::memcpy(out + 8 * l, &result, 8);
    }
  }
};

// 32 bytes of the image (or fewer at the end) from four rounds of the streams.
void noise_block_portable(Streams& streams, std::int16_t scale_q10, std::uint8_t* px,
                          std::size_t count) {
  std::uint8_t r[4][32];
  for (auto& round : r) streams.next(round);
  for (std::size_t j = 0; j < count; ++j) {
    const int centred = r[0][j] + r[1][j] + r[2][j] + r[3][j] - 510;
    // Rounded fixed-point product, as _mm256_mulhrs_epi16 computes it.
    const int noise = ((centred * 32) * scale_q10 + 16384) >> 15;
    px[j] = static_cast<std::uint8_t>(std::clamp(px[j] + noise, 0, 255));
  }
}

#if defined(__x86_64__)
__attribute__((target("avx2"))) inline __m256i rotl_avx2(__m256i x, int k) {
  return _mm256_or_si256(_mm256_slli_epi64(x, k), _mm256_srli_epi64(x, 64 - k));
}

// One xoshiro256** step of four lanes, s[word] holding that word of every lane.
__attribute__((target("avx2"))) inline __m256i next_avx2(__m256i s[4]) {
  // x * 5 and x * 9 as shifts and adds (AVX2 has no 64-bit multiply).
  const __m256i m5 = _mm256_add_epi64(_mm256_slli_epi64(s[1], 2), s[1]);
  const __m256i r = rotl_avx2(m5, 7);
  const __m256i result = _mm256_add_epi64(_mm256_slli_epi64(r, 3), r);
  const __m256i t = _mm256_slli_epi64(s[1], 17);
  s[2] = _mm256_xor_si256(s[2], s[0]);
  s[3] = _mm256_xor_si256(s[3], s[1]);
  s[1] = _mm256_xor_si256(s[1], s[2]);
  s[0] = _mm256_xor_si256(s[0], s[3]);
  s[2] = _mm256_xor_si256(s[2], t);
  s[3] = rotl_avx2(s[3], 45);
  return result;
}

__attribute__((target("avx2"))) void apply_avx2(Streams& streams, std::int16_t scale_q10,
                                                std::uint8_t* px, std::size_t n) {
  __m256i s[4];
  for (int w = 0; w < 4; ++w) {
    s[w] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(streams.s[w]));
  }
  const __m256i zero = _mm256_setzero_si256();
  const __m256i offset = _mm256_set1_epi16(510);
  const __m256i scale = _mm256_set1_epi16(scale_q10);
  std::size_t k = 0;
  for (; k + 32 <= n; k += 32) {
    const __m256i r0 = next_avx2(s), r1 = next_avx2(s), r2 = next_avx2(s), r3 = next_avx2(s);
    __m256i lo = _mm256_add_epi16(
        _mm256_add_epi16(_mm256_unpacklo_epi8(r0, zero), _mm256_unpacklo_epi8(r1, zero)),
        _mm256_add_epi16(_mm256_unpacklo_epi8(r2, zero), _mm256_unpacklo_epi8(r3, zero)));
    __m256i hi = _mm256_add_epi16(
        _mm256_add_epi16(_mm256_unpackhi_epi8(r0, zero), _mm256_unpackhi_epi8(r1, zero)),
        _mm256_add_epi16(_mm256_unpackhi_epi8(r2, zero), _mm256_unpackhi_epi8(r3, zero)));
    lo = _mm256_mulhrs_epi16(_mm256_slli_epi16(_mm256_sub_epi16(lo, offset), 5), scale);
    hi = _mm256_mulhrs_epi16(_mm256_slli_epi16(_mm256_sub_epi16(hi, offset), 5), scale);
    __m256i* p = reinterpret_cast<__m256i*>(px + k);
    const __m256i pixels = _mm256_loadu_si256(p);
    lo = _mm256_add_epi16(_mm256_unpacklo_epi8(pixels, zero), lo);
    hi = _mm256_add_epi16(_mm256_unpackhi_epi8(pixels, zero), hi);
    _mm256_storeu_si256(p, _mm256_packus_epi16(lo, hi));  // saturates to [0, 255]
  }
  for (int w = 0; w < 4; ++w) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(streams.s[w]), s[w]);
  }
  if (k < n) noise_block_portable(streams, scale_q10, px + k, n - k);
}
#endif

}  // namespace

ImageNoise::ImageNoise(double std_levels, const SensorNoise& sensor)
    : std_levels_(std_levels), sensor_(sensor) {
  if (!(std_levels >= 0.0) || std_levels > 64.0 || (std_levels == 0.0 && !sensor.active())) {
    throw std::invalid_argument("image noise: std must be in (0, 64] levels");
  }
  if (sensor.full_well_e < 0.0 || !(sensor.read_noise_levels >= 0.0)) {
    throw std::invalid_argument("image noise: full well and read noise must not be negative");
  }
  scale_q10_ = static_cast<std::int16_t>(std::lround(std_levels / kSumStd * 1024.0));
}

void ImageNoise::apply_sensor(Image& image, Rng& rng, double gain) const {
  // Per level: the noise std in units of 2^-12 of the uniform-sum deviate (whose std is
  // kSumStd), capped where the int32 product could overflow.
  std::int32_t scale_q12[256];
  const double shot_per_level = sensor_.full_well_e > 0.0 ? gain * 255.0 / sensor_.full_well_e : 0;
  const double read = sensor_.read_noise_levels * gain;
  for (int level = 0; level < 256; ++level) {
    const double var = std_levels_ * std_levels_ + read * read + shot_per_level * level;
    const double sigma = std::min(std::sqrt(var), 255.0);
    scale_q12[level] = static_cast<std::int32_t>(std::lround(sigma / kSumStd * 4096.0));
  }
  Streams streams(rng);
  std::uint8_t* px = image.pixels.data();
  const std::size_t n = image.pixels.size();
  std::uint8_t r[4][32];
  for (std::size_t k = 0; k < n; k += 32) {
    for (auto& round : r) streams.next(round);
    const std::size_t count = std::min<std::size_t>(32, n - k);
    for (std::size_t j = 0; j < count; ++j) {
      const int centred = r[0][j] + r[1][j] + r[2][j] + r[3][j] - 510;
      const int level = px[k + j];
      const int noise = (centred * scale_q12[level] + 2048) >> 12;
      px[k + j] = static_cast<std::uint8_t>(std::clamp(level + noise, 0, 255));
    }
  }
}

void ImageNoise::apply_portable(Image& image, Rng& rng) const {
  if (sensor_.active()) {
    apply_sensor(image, rng, 1.0);
    return;
  }
  Streams streams(rng);
  std::uint8_t* px = image.pixels.data();
  const std::size_t n = image.pixels.size();
  for (std::size_t k = 0; k < n; k += 32) {
    noise_block_portable(streams, scale_q10_, px + k, std::min<std::size_t>(32, n - k));
  }
}

void ImageNoise::apply(Image& image, Rng& rng, double gain) const {
  if (sensor_.active()) {
    apply_sensor(image, rng, gain);
    return;
  }
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) {
    Streams streams(rng);
    apply_avx2(streams, scale_q10_, image.pixels.data(), image.pixels.size());
    return;
  }
#endif
  apply_portable(image, rng);
}

}  // namespace cropnav::sim
