// Crop residue in the shared segmentation (worlds/stress/bumps.yaml left the field: straw,
// simulated colour 0.80 0.70 0.46, has ExG ~ +36; in the plant-free headland frames Otsu split
// it from the soil above min_threshold and the robot followed straw past the row end).
#include <catch2/catch.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cropnav/exg/vegetation.hpp"

using namespace cropnav;
using namespace cropnav::exg;

namespace {

// RGB frame: brown soil, straw pieces (thin bars, the simulator's straw colour lit at 0.9) in
// the left half; with_plant adds one green plant (disc) on the right.
cv::Mat headland_frame(bool with_plant) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(110, 85, 60));  // R G B soil
  const cv::Scalar straw(0.80 * 230, 0.70 * 230, 0.46 * 230);
  for (int i = 0; i < 5; ++i)
    cv::line(img, {20 + 25 * i, 40 + 30 * i}, {60 + 25 * i, 60 + 30 * i}, straw, 4);
  if (with_plant) cv::circle(img, {250, 120}, 12, cv::Scalar(60, 150, 45), cv::FILLED);
  return img;
}

std::vector<PlantDetection> segment(const cv::Mat& frame, const VegetationParams& params,
                                    PixelFormat format) {
  VegetationScratch scratch;
  VegetationResult result;
  segment_vegetation(frame, params, scratch, result, format);
  return result.plants;
}

VegetationParams exg_params() {
  VegetationParams p;
  p.open_px = 2;  // the exg plugin's default
  return p;
}

}  // namespace

TEST_CASE(
    "exg residue: straw passes ExG's threshold in a plant-free frame but is dropped as residue",
    "[exg][residue]") {
  const cv::Mat frame = headland_frame(false);
  VegetationParams off = exg_params();
  off.residue_red_excess = 255.0;
  // The failure: without the residue test the straw pieces come out as plants.
  CHECK(segment(frame, off, PixelFormat::kRgb8).size() >= 3);
  CHECK(segment(frame, exg_params(), PixelFormat::kRgb8).empty());
}

TEST_CASE("exg residue: a green plant beside straw is kept, in either channel order",
          "[exg][residue]") {
  const cv::Mat rgb = headland_frame(true);
  const auto plants = segment(rgb, exg_params(), PixelFormat::kRgb8);
  REQUIRE(plants.size() == 1);
  CHECK(plants[0].u_px == Approx(250.0).margin(1.0));
  CHECK(plants[0].v_px == Approx(120.0).margin(1.0));

  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  CHECK(segment(bgr, exg_params(), PixelFormat::kBgr8).size() == 1);
  // Read in the wrong order, straw (R > G > B) looks bluish-green and is not residue.
  cv::Mat straw_bgr;
  cv::cvtColor(headland_frame(false), straw_bgr, cv::COLOR_RGB2BGR);
  CHECK(segment(straw_bgr, exg_params(), PixelFormat::kBgr8).empty());
  CHECK(segment(straw_bgr, exg_params(), PixelFormat::kRgb8).size() >= 3);
}
