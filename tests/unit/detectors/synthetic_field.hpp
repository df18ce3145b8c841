// A synthetic camera frame of a row-crop field for the detector tests: brown noisy soil,
// green plant discs along rows that converge to a vanishing point, straight or bent together.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace cropnav::test {

struct SyntheticField {
  int width_px = 640;
  int height_px = 480;
  double vp_u_px = 320.0;  // vanishing point of the rows
  double vp_v_px = -240.0;
  double bottom_spacing_px = 150.0;  // row spacing along the bottom image row
  double centre_row_u_px = 330.0;    // bottom crossing of the row nearest the centre
  int rows_each_side = 2;
  double plant_step_frac = 0.08;  // plant spacing along a row, fraction of its length
  double plant_radius_bottom_px = 9.0;
  int weeds = 0;         // random green specks and blobs off the rows
  double bend_px = 0.0;  // every row moves right by bend_px t^2, t = 0 at the bottom, 1 at the top
  // Barrel lens distortion about the frame centre: an ideal point at r px from the centre is
  // drawn at r (1 - barrel_per_px2 r^2) (0: none). Compresses the outer rows, most at the top
  // and bottom edges, so the drawn rows are no longer evenly spaced along an image row.
  double barrel_per_px2 = 0.0;
  unsigned seed = 7;

  /// Bottom crossing of row k (k = 0 is the centre row).
  double row_bottom_u(int k) const { return centre_row_u_px + k * bottom_spacing_px; }
  /// u of row k at image row v (the line from its bottom crossing to the vanishing point,
  /// plus the common bend).
  double row_u(int k, double v_px) const {
    const double v_b = height_px - 1.0;
    const double s = (v_px - vp_v_px) / (v_b - vp_v_px);  // 1 at the bottom, 0 at the VP
    const double t = (v_b - v_px) / v_b;
    return vp_u_px + s * (row_bottom_u(k) - vp_u_px) + bend_px * t * t;
  }

  /// Where the lens draws the ideal point (u, v) (barrel_per_px2).
  cv::Point2d distort(double u_px, double v_px) const {
    if (barrel_per_px2 == 0.0) return {u_px, v_px};
    const double cu = 0.5 * (width_px - 1), cv_ = 0.5 * (height_px - 1);
    const double x = u_px - cu, y = v_px - cv_, f = 1.0 - barrel_per_px2 * (x * x + y * y);
    return {cu + f * x, cv_ + f * y};
  }
  /// u of the drawn (distorted) row k where it crosses image row v: the ideal row point whose
  /// image lies on row v, found by fixed-point iteration on the ideal v.
  double drawn_row_u(int k, double v_px) const {
    double v_ideal = v_px;
    for (int i = 0; i < 50; ++i) v_ideal += v_px - distort(row_u(k, v_ideal), v_ideal).y;
    return distort(row_u(k, v_ideal), v_ideal).x;
  }

  /// The frame, 8-bit BGR (rgb = true: RGB order). Plant centres are appended to `centres`.
  cv::Mat render(bool rgb = false, std::vector<cv::Point2d>* centres = nullptr) const {
    cv::Mat img(height_px, width_px, CV_8UC3);
    cv::RNG rng(seed);
    // Soil: brown with texture, never green-dominant.
    img.setTo(cv::Scalar(70, 95, 125));
    cv::Mat noise(height_px, width_px, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(25));
    img += noise;
    const cv::Scalar green(40, 150, 60);  // BGR
    const double v_b = height_px - 1.0;
    for (int k = -rows_each_side; k <= rows_each_side; ++k) {
      for (double s = 1.0; s > 0.35; s -= plant_step_frac * s) {
        const cv::Point2d p =
            distort(row_u(k, vp_v_px + s * (v_b - vp_v_px)), vp_v_px + s * (v_b - vp_v_px));
        const double u = p.x, v = p.y;
        if (u < -20 || u > width_px + 20) continue;
        const int r = std::max(2, static_cast<int>(std::lround(plant_radius_bottom_px * s)));
        cv::circle(img,
                   cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))), r,
                   green, cv::FILLED, cv::LINE_8);
        if (centres && u >= 0 && u < width_px) centres->emplace_back(u, v);
      }
    }
    for (int i = 0; i < weeds; ++i) {
      const cv::Point p(rng.uniform(0, width_px), rng.uniform(height_px / 2, height_px));
      cv::circle(img, p, rng.uniform(1, 4), green, cv::FILLED);
    }
    if (rgb) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    return img;
  }
};

}  // namespace cropnav::test
