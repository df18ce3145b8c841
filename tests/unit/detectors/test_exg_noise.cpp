// The shared segmentation under sensor noise (worlds/stress/noise_flicker.yaml left the field:
// per-pixel noise of sigma 15 levels gave hundreds of speck "plants" per frame, spread over the
// soil, and the navigation followed them). The ExG noise estimate, the denoising it switches
// on, and that clean frames are segmented exactly as before.
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cropnav/exg/vegetation.hpp"

using namespace cropnav;
using namespace cropnav::exg;

namespace {

// Dark soil with smooth shading (the simulator's, about BGR 43 58 72) and nine plants (discs of
// 5-9 px, 2 % of the frame like a sim frame) in a 3x3 grid, BGR.
cv::Mat field_frame() {
  cv::Mat img(240, 320, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int shade = static_cast<int>(10.0 * std::sin(0.03 * x) * std::cos(0.02 * y));
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(60 + shade), static_cast<uchar>(90 + shade),
                    static_cast<uchar>(120 + shade));
    }
  for (int i = 0; i < 9; ++i)
    cv::circle(img, {60 + 100 * (i % 3), 50 + 70 * (i / 3)}, 5 + i / 2, cv::Scalar(40, 150, 50),
               cv::FILLED);
  return img;
}

// Per-channel Gaussian noise of sigma_levels and an exposure gain, as the simulator applies it.
cv::Mat noisy(const cv::Mat& clean, double sigma_levels, double gain, unsigned seed) {
  cv::Mat f;
  clean.convertTo(f, CV_32FC3, gain);
  cv::Mat n(clean.size(), CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma_levels));
  f += n;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);  // saturating
  return out;
}

VegetationResult segment(const cv::Mat& frame, const VegetationParams& params) {
  VegetationScratch scratch;
  VegetationResult result;
  segment_vegetation(frame, params, scratch, result);
  result.mask = result.mask.clone();
  return result;
}

VegetationParams exg_params() {
  VegetationParams p;
  p.open_px = 2;  // the exg plugin's default
  return p;
}

}  // namespace

TEST_CASE("exg noise estimate: white noise in ExG units, shading and plant edges ignored",
          "[exg]") {
  const cv::Mat clean = field_frame();
  VegetationResult r = segment(clean, exg_params());
  CHECK(r.noise_exg < 2.0);
  CHECK(r.denoise_px == 0);
  for (const double sigma : {5.0, 15.0, 30.0}) {
    // ExG = 2G - R - B of independent channels: sqrt(6) sigma.
    r = segment(noisy(clean, sigma, 1.0, 3), exg_params());
    CHECK(r.noise_exg == Approx(std::sqrt(6.0) * sigma).epsilon(0.15));
  }
}

TEST_CASE("exg under sigma-15 noise and exposure flicker finds the plants, not the specks",
          "[exg]") {
  const cv::Mat clean = field_frame();
  VegetationParams off = exg_params();
  off.denoise = false;
  for (const double gain : {0.7, 1.0, 1.3}) {
    const cv::Mat frame = noisy(clean, 15.0, gain, 11);
    // The failure: without denoising the noise passes the threshold in specks everywhere.
    CHECK(segment(frame, off).plants.size() > 30);
    const VegetationResult r = segment(frame, exg_params());
    CHECK(r.denoise_px >= 9);
    // Every plant found once, within 1.5 px, and nothing else.
    CHECK(r.plants.size() == 9);
    for (int i = 0; i < 9; ++i) {
      const double u = 60 + 100 * (i % 3), v = 50 + 70 * (i / 3);
      int near = 0;
      for (const PlantDetection& p : r.plants)
        if (std::hypot(p.u_px - u, p.v_px - v) < 1.5) ++near;
      CHECK(near == 1);
    }
  }
  // Plant-free noisy soil: nothing.
  cv::Mat soil = field_frame();
  soil.setTo(cv::Scalar(45, 58, 72));
  CHECK(segment(noisy(soil, 15.0, 1.3, 5), exg_params()).plants.empty());
}

TEST_CASE("exg on a clean frame: denoise auto segments exactly as off", "[exg]") {
  const cv::Mat clean = field_frame();
  VegetationParams off = exg_params();
  off.denoise = false;
  const VegetationResult a = segment(clean, exg_params()), b = segment(clean, off);
  CHECK(a.threshold == b.threshold);
  REQUIRE(a.plants.size() == b.plants.size());
  for (std::size_t i = 0; i < a.plants.size(); ++i) {
    CHECK(a.plants[i].u_px == b.plants[i].u_px);
    CHECK(a.plants[i].v_px == b.plants[i].v_px);
  }
  CHECK(cv::countNonZero(a.mask != b.mask) == 0);
}
