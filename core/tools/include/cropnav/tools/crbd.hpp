// Scoring crop-row detections against the Crop Row Benchmark Dataset (CRBD) ground truth.
//
// API in short:
//   CrbdGroundTruth gt;  std::string error;
//   if (!read_crp("gt/crop_row_001.crp", 320, 240, gt, error)) ...;   // error names the line
//   RowsResult rows = rows_for(detections, 320, 240);                   // detect_rows.hpp
//   CrbdImageScore s = score_crbd_image(gt, rows);
//   CrbdSummary sum = summarize_crbd(scores);
//
// Ground truth: every crop row in image row v sits at u_k(v) = W/2 + c(v) + k d(v) on the
// data set's pixel-edge scale (its README: the row marks pixel floor(u)), that is at
// (W - 1)/2 + c + k d in the pixel-centre coordinates detectors use (origin top-left), for
// the image rows v0..H-1 that have ground truth.
// Per image:
// - tracked-row error: the ground-truth row picked by the tracked-row rule
//   (tracked_by_bottom_crossing: nearest the bottom centre, ties within 10 % of the spacing to
//   the left) against the detected tracked row, over the bottom half of the image (rows with
//   ground truth): mean |u_det(v) - u_gt(v)| / d(v), capped at 1 (one spacing off is simply
//   wrong; no detected row also counts 1). Success: error < 0.1.
// - heading error: angle between the least-squares lines of both rows, same image rows.
// - all rows: ground-truth rows crossing the bottom edge against detected rows crossing it,
//   matched one to one (smallest error first) when their error is below 0.1.
// - CRDA (the CRBD authors' crop row detection accuracy): over the m = 3 central detected rows
//   (the tracked one and its left and right neighbours by bottom crossing) and every image row
//   with ground truth, s = max(0, 1 - ((u_gt - u_det) / (sigma d(v)))^2), summed and divided
//   by 3 (H - v0); a missing neighbour scores 0. The ground-truth row index is aligned as the
//   best of the shifts -3..3 around the tracked ground-truth row. sigma = 0.1.
// u_det(v) is the detected row's curve (RowLine::u_at: a line, or the cubic through its ends)
// extended over the whole image, evaluated per image row.
// Nothing here throws except on allocation failure.
#pragma once

#include <string>
#include <vector>

#include "cropnav/tools/detect_rows.hpp"

namespace cropnav::tools {

struct CrbdGroundTruth {
  int width = 0, height = 0;
  int v0 = 0;             // first image row with ground truth
  std::vector<double> c;  // per image row v0..H-1: reference row offset from W/2, px
  std::vector<double> d;  // per image row: row spacing, px
  /// u of ground-truth row k in image row v (v0 <= v < height).
  double u(int k, int v) const;
  double spacing(int v) const { return d[static_cast<std::size_t>(v - v0)]; }
};

/// Reads a .crp file for an image of width x height. False with `error` naming the line (or
/// the file-level problem) on a missing, empty or malformed file; CRLF and LF both accepted.
bool read_crp(const std::string& path, int width, int height, CrbdGroundTruth& gt,
              std::string& error);

struct CrbdScoreOptions {
  double success_error = 0.1;  // tracked-row success below this error (row spacings)
  double crda_sigma = 0.1;     // CRDA tolerance, fraction of the local row spacing
  int crda_rows = 3;           // central rows in CRDA (odd)
  int crda_max_shift = 3;      // best over ground-truth index shifts -max..max
  double tie_frac = 0.1;       // tracked-row tie band, fraction of the spacing
};

struct CrbdImageScore {
  int gt_rows = 0, det_rows = 0, matched = 0;  // rows crossing the bottom edge, and matched
  int k_tracked = 0;                           // ground-truth index of the tracked row
  int k_min = 0, k_max = 0;                    // ground-truth rows crossing the bottom edge
  double tracked_error = 1.0;                  // row spacings, capped at 1
  double heading_error_deg;                    // NaN when no row was detected
  bool success = false;
  double crda = 0.0;
  int crda_shift = 0;  // the ground-truth index shift that gave crda
  CrbdImageScore();
};

/// Scores one image's rows (`rows.tracked` = -1: no row) against its ground truth.
CrbdImageScore score_crbd_image(const CrbdGroundTruth& gt, const RowsResult& rows,
                                const CrbdScoreOptions& options = {});

/// Ground-truth index of the tracked row (the rule of tracked_by_bottom_crossing).
int crbd_tracked_row(const CrbdGroundTruth& gt, double tie_frac = 0.1);

struct CrbdSummary {
  int scored = 0, successes = 0;
  double success_pct = 0.0;
  double mean_error = 0.0, median_error = 0.0;              // NaN when nothing was scored
  double mean_heading_deg = 0.0, median_heading_deg = 0.0;  // over images with a row
  double mean_crda = 0.0;
  int gt_rows = 0, det_rows = 0, matched = 0;
  double precision = 0.0, recall = 0.0, f1 = 0.0;
};
CrbdSummary summarize_crbd(const std::vector<CrbdImageScore>& scores);

/// The development / validation split of the CRBD images by image number n (the digits of
/// the file name, crop_row_NNN): development when floor(n / 7) is even, validation when odd.
enum class CrbdSplit { kAll, kDevelopment, kValidation };
/// "all", "dev", "val"; false otherwise.
bool parse_crbd_split(const std::string& text, CrbdSplit& split);
const char* to_string(CrbdSplit split);
/// The image number of a CRBD file name (last run of digits in the stem); false if none.
bool crbd_image_number(const std::string& file_name, int& number);
/// True when the image belongs to `split` (kAll: always; no number: only kAll).
bool in_crbd_split(const std::string& file_name, CrbdSplit split);

/// Image files (jpg, jpeg, png, bmp, tif, tiff; any case) of `images_dir` in `split`, sorted
/// by name.
std::vector<std::string> list_crbd_images(const std::string& images_dir, CrbdSplit split);

/// Side by side: the image with the ground-truth rows (tracked one green, thick), and the
/// detection (draw_detection) with the error and CRDA written on it.
cv::Mat draw_crbd_overlay(const cv::Mat& image, const CrbdGroundTruth& gt,
                          const CrbdImageScore& score, const Detections& det,
                          const RowsResult& rows);

}  // namespace cropnav::tools
