// Closed canopy (worlds/stress/closed_canopy.yaml, issue 12): 0 of 4 rows for both robots.
// Two failures of the shared segmentation reproduced on synthetic frames: (1) with vegetation
// filling most of the frame, Otsu split lit from shadowed leaves and the row under the robot's
// shadow dropped out of the mask; (2) rows joined by their leaves became band pieces wider
// than max_blob_width_frac, dropped, so the window saw no crops.
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cropnav/exg/vegetation.hpp"

using namespace cropnav;
using namespace cropnav::exg;

namespace {

VegetationParams exg_params() {
  VegetationParams p;
  p.open_px = 2;  // the exg plugin's defaults
  p.canopy.solid_min_fill = 0.8;
  return p;
}

VegetationParams canopy_off() {
  VegetationParams p = exg_params();
  p.canopy.shadow_min_frac = 0.0;
  p.canopy.valley_frac = 0.0;
  p.canopy.solid_min_fill = 0.0;
  return p;
}

std::vector<PlantDetection> plants_of(const cv::Mat& frame, const VegetationParams& params) {
  VegetationScratch scratch;
  VegetationResult result;
  segment_vegetation(frame, params, scratch, result);
  return result.plants;
}

// Three rows (vertical strips 80 px wide, centres 60, 160, 260) on soil, 320x240 BGR; the
// bottom half lies in the robot's shadow (leaves and soil at about a third of their light).
// The colours are the simulator's, measured on a closed-canopy frame: lit leaves ExG ~110,
// shadowed leaves ~55, soil ~0 in light and in shadow.
cv::Mat shadowed_canopy_frame() {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 80, 106));  // soil
  for (int c : {60, 160, 260}) cv::rectangle(img, {c - 40, 0}, {c + 39, 239}, {21, 92, 47}, -1);
  cv::Mat bottom = img(cv::Rect(0, 120, 320, 120));
  for (int y = 0; y < bottom.rows; ++y)
    for (int x = 0; x < bottom.cols; ++x) {
      cv::Vec3b& p = bottom.at<cv::Vec3b>(y, x);
      const bool leaf = p[1] == 92;
      p = leaf ? cv::Vec3b(10, 41, 19) : cv::Vec3b(27, 32, 40);
    }
  return img;
}

// Three rows (strips 50 px wide, centres 60, 160, 260) joined by leaves: a bar 6 px high
// across all of them every 16 px, so every 16 px band of the frame holds one piece spanning
// all three rows.
cv::Mat merged_rows_frame() {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 80, 106));
  for (int c : {60, 160, 260}) cv::rectangle(img, {c - 25, 0}, {c + 24, 239}, {30, 140, 50}, -1);
  for (int y = 5; y < 240; y += 16) cv::rectangle(img, {35, y}, {284, y + 5}, {30, 140, 50}, -1);
  return img;
}

// Plants within tol_px of a row centre, per row, and plants near none.
struct RowCount {
  int per_row[3] = {0, 0, 0};
  int stray = 0;
};
RowCount count_on_rows(const std::vector<PlantDetection>& plants, double y_min, double tol_px) {
  RowCount r;
  for (const PlantDetection& p : plants) {
    if (p.v_px < y_min) continue;
    bool on = false;
    for (int i = 0; i < 3; ++i)
      if (std::abs(p.u_px - (60.0 + 100.0 * i)) <= tol_px) {
        ++r.per_row[i];
        on = true;
      }
    if (!on) ++r.stray;
  }
  return r;
}

}  // namespace

TEST_CASE("closed canopy: rows in the robot's shadow stay in the mask", "[exg][canopy]") {
  const cv::Mat frame = shadowed_canopy_frame();
  // Before: Otsu between lit and shadowed leaves, nothing in the shadowed half.
  const RowCount before = count_on_rows(plants_of(frame, canopy_off()), 130.0, 10.0);
  CHECK(before.per_row[0] + before.per_row[1] + before.per_row[2] == 0);
  // After: every row has centres in its shadowed half, on its centre line.
  const RowCount after = count_on_rows(plants_of(frame, exg_params()), 130.0, 10.0);
  for (int i = 0; i < 3; ++i) CHECK(after.per_row[i] >= 5);
  CHECK(after.stray == 0);
}

TEST_CASE("closed canopy: straw-coloured pixels do not lower the threshold", "[exg][canopy]") {
  // The same layout, the shadowed half replaced by straw (ExG ~ +36, but yellow: chromatic
  // ExG ~ 18): it must stay out of the mask.
  cv::Mat frame = shadowed_canopy_frame();
  frame(cv::Rect(0, 120, 320, 120)).setTo(cv::Scalar(117, 178, 204));
  const RowCount r = count_on_rows(plants_of(frame, exg_params()), 130.0, 1000.0);
  CHECK(r.per_row[0] + r.per_row[1] + r.per_row[2] == 0);
}

TEST_CASE("closed canopy: rows joined by leaves give centres on each row", "[exg][canopy]") {
  const cv::Mat frame = merged_rows_frame();
  // Before: each band piece spans the three rows (250 px > 0.3 x 320), all dropped.
  CHECK(plants_of(frame, canopy_off()).empty());
  const RowCount after = count_on_rows(plants_of(frame, exg_params()), 0.0, 3.0);
  for (int i = 0; i < 3; ++i) CHECK(after.per_row[i] >= 12);  // one per band: 15 bands
  CHECK(after.stray == 0);
}

TEST_CASE("closed canopy handling leaves a sparse field's plants unchanged", "[exg][canopy]") {
  // Separate plants on soil, half of them in a shadow: nothing is wide, few pixels sit between
  // the floor and Otsu's threshold.
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 80, 106));
  for (int i = 0; i < 12; ++i)
    cv::circle(img, {40 + 80 * (i % 4), 40 + 80 * (i / 4)}, 8, cv::Scalar(21, 92, 47), cv::FILLED);
  img(cv::Rect(0, 120, 320, 120)) *= 0.4;
  const auto on = plants_of(img, exg_params()), off = plants_of(img, canopy_off());
  REQUIRE(on.size() == off.size());
  REQUIRE(on.size() == 12);
  for (std::size_t i = 0; i < on.size(); ++i) {
    CHECK(on[i].u_px == off[i].u_px);
    CHECK(on[i].v_px == off[i].v_px);
    CHECK(on[i].area_px == off[i].area_px);
  }
}

namespace {

// Growth stage 0.8 seen from the headland (closed_canopy.yaml at 0.8, seed 1, the Husky's
// start view): the row under the camera is one solid piece 0.47 of the frame wide in the lower
// half, the rows still apart and the frame mostly soil (cover < canopy_min_cover_frac). Here:
// a solid strip 144 px wide (centre 171.5) over the lower half of a 320x240 frame, two thin
// rows at the sides; or, with `net`, the same area as a net of 2 px lines every 10 px (weeds
// joining rows near the camera, CRBD 062).
cv::Mat large_row_frame(bool net) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 80, 106));
  const cv::Scalar leaf(30, 140, 50);
  for (int c : {30, 300}) cv::rectangle(img, {c - 10, 0}, {c + 9, 239}, leaf, -1);
  if (!net) {
    cv::rectangle(img, {100, 120}, {243, 239}, leaf, -1);
  } else {
    for (int x = 100; x < 244; x += 10) cv::rectangle(img, {x, 120}, {x + 1, 239}, leaf, -1);
    for (int y = 120; y < 240; y += 10) cv::rectangle(img, {100, y}, {243, y + 1}, leaf, -1);
  }
  return img;
}

int centres_between(const std::vector<PlantDetection>& plants, double u0, double u1) {
  int n = 0;
  for (const PlantDetection& p : plants)
    if (p.u_px >= u0 && p.u_px <= u1) ++n;
  return n;
}

}  // namespace

TEST_CASE("large plants: a solid row wider than max_blob_width_frac gives centres",
          "[exg][canopy]") {
  const cv::Mat frame = large_row_frame(false);
  VegetationParams off = exg_params();
  off.canopy.solid_min_fill = 0.0;
  // Before: every band piece of the row (144 px > 0.3 x 320) dropped, the row invisible.
  CHECK(centres_between(plants_of(frame, off), 60.0, 280.0) == 0);
  // After: one centre per band on the row's centre line (7 bands of 16 px in 120..239).
  const auto plants = plants_of(frame, exg_params());
  CHECK(centres_between(plants, 168.0, 175.0) >= 7);
  CHECK(centres_between(plants, 60.0, 280.0) == centres_between(plants, 168.0, 175.0));
  // The thin rows are unchanged.
  CHECK(centres_between(plants, 0.0, 60.0) == centres_between(plants_of(frame, off), 0.0, 60.0));
}

TEST_CASE("large plants: a net of thin lines as wide is still dropped", "[exg][canopy]") {
  const auto plants = plants_of(large_row_frame(true), exg_params());
  CHECK(centres_between(plants, 60.0, 280.0) == 0);
  CHECK(centres_between(plants, 0.0, 60.0) > 0);
}
