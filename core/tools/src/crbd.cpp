// CRBD scoring. See crbd.hpp.
#include "cropnav/tools/crbd.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace cropnav::tools {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean |u_det - u_gt| / d over the image rows [v_begin, H).
double row_error(const RowLine& det, const CrbdGroundTruth& gt, int k, int v_begin) {
  double sum = 0.0;
  int n = 0;
  for (int v = v_begin; v < gt.height; ++v) {
    sum += std::abs(row_u_at(det, v) - gt.u(k, v)) / gt.spacing(v);
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
}

// Least-squares slope du/dv of the curve u(v) over the image rows [v_begin, v_end).
template <class U>
double ls_slope(const U& u_of_v, int v_begin, int v_end) {
  double sv = 0, su = 0, svv = 0, svu = 0;
  int n = 0;
  for (int v = v_begin; v < v_end; ++v) {
    const double u = u_of_v(v);
    sv += v;
    su += u;
    svv += static_cast<double>(v) * v;
    svu += v * u;
    ++n;
  }
  const double den = n * svv - sv * sv;
  return den > 0 ? (n * svu - sv * su) / den : 0.0;
}

// CRDA of one alignment: detected rows det[t + j] against ground-truth rows k0 + j.
double crda_for(const CrbdGroundTruth& gt, const std::vector<const RowLine*>& central, int k0,
                double sigma) {
  const int m = static_cast<int>(central.size()), half = m / 2;
  double sum = 0.0;
  for (int j = 0; j < m; ++j) {
    if (central[j] == nullptr) continue;
    for (int v = gt.v0; v < gt.height; ++v) {
      const double e =
          (gt.u(k0 + j - half, v) - row_u_at(*central[j], v)) / (sigma * gt.spacing(v));
      sum += std::max(0.0, 1.0 - e * e);
    }
  }
  return sum / (m * static_cast<double>(gt.height - gt.v0));
}

double mean_of(const std::vector<double>& x) {
  if (x.empty()) return kNaN;
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double median_of(std::vector<double> x) {
  if (x.empty()) return kNaN;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

}  // namespace

double CrbdGroundTruth::u(int k, int v) const {
  const std::size_t i = static_cast<std::size_t>(v - v0);
  // The README's origin convention marks pixel floor(W/2 + c + k d), so W/2 + c is on the
  // pixel-edge scale; the detectors' coordinates put pixel i's centre at i, half a pixel less.
  return 0.5 * (width - 1) + c[i] + k * d[i];
}

bool read_crp(const std::string& path, int width, int height, CrbdGroundTruth& gt,
              std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "missing or unreadable ground truth";
    return false;
  }
  gt = CrbdGroundTruth{};
  gt.width = width;
  gt.height = height;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::istringstream fields(line);
    double c = 0.0, d = 0.0;
    std::string rest;
    // d below half a pixel is not a row spacing (and would make the row count explode); an
    // offset or spacing beyond ten image widths describes no row in the image, and would
    // overflow the integer row indices the scoring derives from c / d.
    const double limit_px = 10.0 * std::max(width, 1);
    if (!(fields >> c >> d) || (fields >> rest) || !std::isfinite(c) || !std::isfinite(d) ||
        d < 0.5 || d > limit_px || std::abs(c) > limit_px) {
      error = "line " + std::to_string(line_no) +
              ": expected 'c<TAB>d' with |c| <= 10 x width and 0.5 <= d <= 10 x width px";
      return false;
    }
    gt.c.push_back(c);
    gt.d.push_back(d);
  }
  if (gt.c.empty()) {
    error = "no ground-truth lines";
    return false;
  }
  if (static_cast<int>(gt.c.size()) > height) {
    error = std::to_string(gt.c.size()) + " lines but the image has only " +
            std::to_string(height) + " rows";
    return false;
  }
  gt.v0 = height - static_cast<int>(gt.c.size());
  return true;
}

CrbdImageScore::CrbdImageScore() : heading_error_deg(kNaN) {}

int crbd_tracked_row(const CrbdGroundTruth& gt, double tie_frac) {
  const int v_bottom = gt.height - 1;
  const double c_b = gt.c.back(), d_b = gt.d.back(), centre = 0.5 * (gt.width - 1);
  // Candidates: the rows either side of the centre (the tracked one is among them).
  const int k_near = static_cast<int>(std::lround(-c_b / d_b));
  std::vector<double> bottom;
  for (int k = k_near - 1; k <= k_near + 1; ++k) bottom.push_back(gt.u(k, v_bottom));
  const int i = tracked_by_bottom_crossing(bottom, centre, tie_frac);
  return k_near - 1 + i;
}

CrbdImageScore score_crbd_image(const CrbdGroundTruth& gt, const RowsResult& rows,
                                const CrbdScoreOptions& options) {
  CrbdImageScore score;
  const int W = gt.width, H = gt.height, v_bottom = H - 1;
  const int v_begin = std::max(gt.v0, H / 2);
  const double c_b = gt.c.back(), d_b = gt.d.back();
  score.k_tracked = crbd_tracked_row(gt, options.tie_frac);
  // Ground-truth rows crossing the bottom edge: -0.5 <= u < W - 0.5 (pixel centres 0..W-1).
  score.k_min = static_cast<int>(std::floor((-0.5 * W - c_b) / d_b)) + 1;
  score.k_max = static_cast<int>(std::ceil((0.5 * W - c_b) / d_b)) - 1;
  std::vector<int> gt_ks;
  for (int k = score.k_min; k <= score.k_max; ++k) {
    const double u = gt.u(k, v_bottom);
    if (u >= -0.5 && u < W - 0.5) gt_ks.push_back(k);
  }
  score.gt_rows = static_cast<int>(gt_ks.size());

  const bool has_tracked = rows.tracked >= 0 && rows.tracked < static_cast<int>(rows.rows.size());
  if (has_tracked) {
    const RowLine& tr = rows.rows[static_cast<std::size_t>(rows.tracked)];
    score.tracked_error = std::min(1.0, row_error(tr, gt, score.k_tracked, v_begin));
    const int k = score.k_tracked;
    const double gt_angle = std::atan(ls_slope([&](int v) { return gt.u(k, v); }, v_begin, H));
    const double det_angle = std::atan(ls_slope([&](int v) { return tr.u_at(v); }, v_begin, H));
    score.heading_error_deg = std::abs(det_angle - gt_angle) * 180.0 / M_PI;
  }
  score.success = score.tracked_error < options.success_error;

  // All rows: greedy one-to-one matching of bottom-crossing rows, smallest error first.
  std::vector<std::size_t> det_bottom;
  for (std::size_t i = 0; i < rows.rows.size(); ++i) {
    const double u = row_u_at(rows.rows[i], v_bottom);
    if (u >= -0.5 && u < W - 0.5) det_bottom.push_back(i);
  }
  score.det_rows = static_cast<int>(det_bottom.size());
  struct Pair {
    double error;
    std::size_t g, d;
  };
  std::vector<Pair> pairs;
  for (std::size_t g = 0; g < gt_ks.size(); ++g)
    for (std::size_t d = 0; d < det_bottom.size(); ++d) {
      const double e = row_error(rows.rows[det_bottom[d]], gt, gt_ks[g], v_begin);
      if (e < options.success_error) pairs.push_back({e, g, d});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.error < b.error || (a.error == b.error && (a.g < b.g || (a.g == b.g && a.d < b.d)));
  });
  std::vector<char> g_used(gt_ks.size(), 0), d_used(det_bottom.size(), 0);
  for (const Pair& p : pairs) {
    if (g_used[p.g] || d_used[p.d]) continue;
    g_used[p.g] = d_used[p.d] = 1;
    ++score.matched;
  }

  // CRDA: the central detected rows by bottom crossing, around the tracked one.
  if (has_tracked) {
    std::vector<std::size_t> order(rows.rows.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return row_u_at(rows.rows[a], v_bottom) < row_u_at(rows.rows[b], v_bottom);
    });
    const int t = static_cast<int>(
        std::find(order.begin(), order.end(), static_cast<std::size_t>(rows.tracked)) -
        order.begin());
    const int m = std::max(1, options.crda_rows | 1), half = m / 2;
    std::vector<const RowLine*> central(static_cast<std::size_t>(m), nullptr);
    for (int j = -half; j <= half; ++j) {
      const int i = t + j;
      if (i >= 0 && i < static_cast<int>(order.size()))
        central[static_cast<std::size_t>(j + half)] =
            &rows.rows[order[static_cast<std::size_t>(i)]];
    }
    score.crda = -1.0;
    for (int s = -options.crda_max_shift; s <= options.crda_max_shift; ++s) {
      const double crda = crda_for(gt, central, score.k_tracked + s, options.crda_sigma);
      // Ties to the smallest shift (in magnitude), so the alignment is deterministic.
      if (crda > score.crda + 1e-12 ||
          (std::abs(crda - score.crda) <= 1e-12 && std::abs(s) < std::abs(score.crda_shift))) {
        score.crda = crda;
        score.crda_shift = s;
      }
    }
  }
  return score;
}

CrbdSummary summarize_crbd(const std::vector<CrbdImageScore>& scores) {
  CrbdSummary sum;
  std::vector<double> errors, headings, crdas;
  for (const CrbdImageScore& s : scores) {
    ++sum.scored;
    sum.successes += s.success;
    errors.push_back(s.tracked_error);
    crdas.push_back(s.crda);
    if (std::isfinite(s.heading_error_deg)) headings.push_back(s.heading_error_deg);
    sum.gt_rows += s.gt_rows;
    sum.det_rows += s.det_rows;
    sum.matched += s.matched;
  }
  sum.success_pct = sum.scored ? 100.0 * sum.successes / sum.scored : 0.0;
  sum.mean_error = mean_of(errors);
  sum.median_error = median_of(errors);
  sum.mean_heading_deg = mean_of(headings);
  sum.median_heading_deg = median_of(headings);
  sum.mean_crda = mean_of(crdas);
  sum.precision = sum.det_rows ? static_cast<double>(sum.matched) / sum.det_rows : 0.0;
  sum.recall = sum.gt_rows ? static_cast<double>(sum.matched) / sum.gt_rows : 0.0;
  sum.f1 = sum.precision + sum.recall > 0
               ? 2 * sum.precision * sum.recall / (sum.precision + sum.recall)
               : 0.0;
  return sum;
}

bool parse_crbd_split(const std::string& text, CrbdSplit& split) {
  if (text == "all") {
    split = CrbdSplit::kAll;
  } else if (text == "dev") {
    split = CrbdSplit::kDevelopment;
  } else if (text == "val") {
    split = CrbdSplit::kValidation;
  } else {
    return false;
  }
  return true;
}

const char* to_string(CrbdSplit split) {
  switch (split) {
    case CrbdSplit::kDevelopment:
      return "dev";
    case CrbdSplit::kValidation:
      return "val";
    case CrbdSplit::kAll:
      break;
  }
  return "all";
}

bool crbd_image_number(const std::string& file_name, int& number) {
  const std::string stem = fs::path(file_name).stem().string();
  std::size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 9) return false;
  number = std::stoi(stem.substr(begin, end - begin));
  return true;
}

bool in_crbd_split(const std::string& file_name, CrbdSplit split) {
  if (split == CrbdSplit::kAll) return true;
  int n = 0;
  if (!crbd_image_number(file_name, n)) return false;
  const bool development = (n / 7) % 2 == 0;
  return development == (split == CrbdSplit::kDevelopment);
}

std::vector<std::string> list_crbd_images(const std::string& images_dir, CrbdSplit split) {
  std::vector<std::string> images;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(images_dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (ext != ".jpg" && ext != ".jpeg" && ext != ".png" && ext != ".bmp" && ext != ".tif" &&
        ext != ".tiff")
      continue;
    if (in_crbd_split(entry.path().filename().string(), split))
      images.push_back(entry.path().string());
  }
  std::sort(images.begin(), images.end());
  return images;
}

cv::Mat draw_crbd_overlay(const cv::Mat& image, const CrbdGroundTruth& gt,
                          const CrbdImageScore& score, const Detections& det,
                          const RowsResult& rows) {
  cv::Mat left;
  if (image.channels() == 1)
    cv::cvtColor(image, left, cv::COLOR_GRAY2BGR);
  else
    left = image.clone();
  for (int k = score.k_min - 1; k <= score.k_max + 1; ++k) {
    std::vector<cv::Point> pts;
    for (int v = gt.v0; v < left.rows; ++v) pts.emplace_back(cvRound(gt.u(k, v)), v);
    const bool tracked = k == score.k_tracked;
    cv::polylines(left, pts, false, tracked ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 255, 255),
                  tracked ? 3 : 1, cv::LINE_AA);
  }
  const cv::Mat right = draw_detection(image, det, rows);
  cv::Mat both;
  cv::hconcat(left, right, both);
  std::ostringstream label;
  label << std::fixed << std::setprecision(3) << "err " << score.tracked_error
        << (score.success ? " ok" : " FAIL") << " crda " << score.crda;
  cv::putText(both, label.str(), cv::Point(image.cols + 4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              score.success ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  return both;
}

}  // namespace cropnav::tools
