// Robust fit of one crop row's line through plant pixel points, shared by the navigation
// scheme (sliding window) and the `cropnav detect` / `eval-rows` commands.
//
// API in short:
//   std::vector<RowPoint> pts = ...;            // plant centres, pixels, origin top-left
//   RowFit fit = fit_row_line(pts);             // RANSAC then least squares on the inliers
//   if (fit.ok) { double u = fit.u_at(v_px); }  // the row passes through (u, v)
//   // or, restricted to a window that follows the row (the navigation's sliding window):
//   RowFit fit = fit_row_in_window(pts, RowWindow{center_u_px, half_width_px});
//
// The line is parametrised as u = a_px + b * v (u a function of the image row v) because crop
// rows seen by a forward-looking camera run from the bottom of the image towards the horizon,
// so they are never horizontal in the image, while they are often exactly vertical.
// Residuals are horizontal pixel distances |u - u_at(v)|, which is also how a window selects
// points. Everything here is deterministic: the same points and options give the same fit.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace cropnav {

/// One point for the row fit, pixel coordinates, origin top-left. `weight` (> 0) scales the
/// point's influence, e.g. a function of the plant's area; points with weight <= 0 are ignored.
struct RowPoint {
  double u_px = 0.0;
  double v_px = 0.0;
  double weight = 1.0;
};

enum class RowFitMethod : int {
  kRansac = 0,  // RANSAC (MSAC score) on point pairs, then weighted least squares on the inliers
  kHuber = 1,   // iteratively reweighted least squares with the Huber loss
};

struct RowFitOptions {
  RowFitMethod method = RowFitMethod::kRansac;
  /// A point is an inlier when its horizontal residual is at most this; it is also the Huber
  /// loss's scale (delta) for kHuber and the MSAC truncation for kRansac.
  double inlier_threshold_px = 8.0;
  /// RANSAC: number of point-pair hypotheses. When the number of pairs is no larger, every pair
  /// is tried (exhaustive, no sampling).
  int max_iterations = 200;
  /// Fewer inliers than this (or fewer usable points) gives ok = false.
  int min_inliers = 3;
  /// Seed of the RANSAC pair sampling.
  std::uint64_t seed = 1;
};

struct RowFit {
  bool ok = false;
  double a_px = 0.0;         // u at v = 0
  double b = 0.0;            // du/dv, dimensionless; 0 is a vertical row
  std::vector<bool> inlier;  // one flag per input point (false for points never considered)
  int inlier_count = 0;
  double inlier_weight = 0.0;  // sum of the inliers' weights
  double rms_px = 0.0;         // RMS horizontal residual of the inliers
  double v_min_px = 0.0;       // vertical extent of the inliers
  double v_max_px = 0.0;
  double u_at(double v_px) const { return a_px + b * v_px; }
};

/// Robust line u = a + b v through `points`. Never throws; ok = false when there are fewer
/// than max(2, min_inliers) usable points, when all lie on one image row, or when the best
/// line has fewer than min_inliers inliers.
RowFit fit_row_line(const std::vector<RowPoint>& points, const RowFitOptions& options = {});

/// A vertical window around an expected row: points with |u - centre(v)| <= half_width_px and
/// v_min_px <= v <= v_max_px. The centre starts as the column center_u_px; after each fit it
/// follows the fitted line, so a window started on a leaning row locks onto the whole row.
struct RowWindow {
  double center_u_px = 0.0;
  double half_width_px = 40.0;
  double v_min_px = -std::numeric_limits<double>::infinity();
  double v_max_px = std::numeric_limits<double>::infinity();
  int refinements = 2;  // re-selections after the first fit
};

/// fit_row_line on the points inside `window`, re-centring the window on the fitted line
/// `window.refinements` times. RowFit::inlier refers to the full `points` vector.
RowFit fit_row_in_window(const std::vector<RowPoint>& points, const RowWindow& window,
                         const RowFitOptions& options = {});

}  // namespace cropnav
