// `cropnav eval-rows --detector NAME --crbd DIR [--set KEY=VALUE]... [--out DIR]`: scores a
// detector on the Crop Row Benchmark Dataset (images/ and gt/*.crp under DIR).
//
// Per image (ground-truth rows u_k(v) = W/2 + c(v) + k d(v), see the data set's README):
// - tracked-row error: the ground-truth row whose bottom crossing is nearest the image centre
//   against the detected tracked row, over the bottom half of the image (rows with ground
//   truth): mean |u_det(v) - u_gt(v)| / d(v). No detected row counts as error 1 (capped there:
//   one row spacing off is simply wrong). Success: error < 0.1.
// - heading error: angle between the least-squares directions of both rows over the same rows.
// - all rows: ground-truth rows crossing the bottom edge against detected rows crossing it,
//   matched one to one (smallest error first) when their error is below 0.1; precision, recall
//   and F1 are pooled over all images.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "command.hpp"
#include "detect_tools.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

constexpr double kSuccessError = 0.1;

struct GroundTruthRows {
  int v0 = 0;             // first image row with ground truth
  std::vector<double> c;  // per image row v0.. : reference row offset from W/2, px
  std::vector<double> d;  // per image row: row spacing, px
  double u(int k, int v, int width) const {
    const std::size_t i = static_cast<std::size_t>(v - v0);
    return 0.5 * width + c[i] + k * d[i];
  }
};

// Reads a .crp file; false with `error` naming the line on a malformed file.
bool read_crp(const std::string& path, int height, GroundTruthRows& gt, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "missing or unreadable ground truth";
    return false;
  }
  std::string line;
  int line_no = 0;
  gt.c.clear();
  gt.d.clear();
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::istringstream fields(line);
    double c = 0.0, d = 0.0;
    // d below half a pixel is not a row spacing (and would make the row count explode).
    if (!(fields >> c >> d) || !std::isfinite(c) || !std::isfinite(d) || d < 0.5) {
      error = "line " + std::to_string(line_no) + ": expected 'c<TAB>d' with d >= 0.5 px";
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

// Mean |u_det - u_gt| / d over the evaluated image rows.
double row_error(const RowLine& det, const GroundTruthRows& gt, int k, int v_begin, int height,
                 int width) {
  double sum = 0.0;
  int n = 0;
  for (int v = v_begin; v < height; ++v) {
    sum +=
        std::abs(row_u_at(det, v) - gt.u(k, v, width)) / gt.d[static_cast<std::size_t>(v - gt.v0)];
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
}

// Least-squares slope du/dv of the ground-truth row k over the evaluated rows.
double gt_slope(const GroundTruthRows& gt, int k, int v_begin, int height, int width) {
  double sv = 0, su = 0, svv = 0, svu = 0;
  int n = 0;
  for (int v = v_begin; v < height; ++v) {
    const double u = gt.u(k, v, width);
    sv += v;
    su += u;
    svv += static_cast<double>(v) * v;
    svu += v * u;
    ++n;
  }
  const double den = n * svv - sv * sv;
  return den > 0 ? (n * svu - sv * su) / den : 0.0;
}

double det_slope(const RowLine& r) {
  const double dv = r.v1_px - r.v0_px;
  return std::abs(dv) < 1e-9 ? 0.0 : (r.u1_px - r.u0_px) / dv;
}

struct ImageScore {
  std::string name;
  int width = 0, height = 0;
  std::string status = "ok";  // ok, or what went wrong
  bool evaluated = false;
  int gt_rows = 0, det_rows = 0, matched = 0;
  double tracked_error = 1.0;
  double heading_error_deg = std::numeric_limits<double>::quiet_NaN();
  bool success = false;
  int plants = 0;
};

void draw_ground_truth(cv::Mat& canvas, const GroundTruthRows& gt, int k_min, int k_max,
                       int k_tracked) {
  for (int k = k_min; k <= k_max; ++k) {
    std::vector<cv::Point> pts;
    for (int v = gt.v0; v < canvas.rows; ++v) pts.emplace_back(cvRound(gt.u(k, v, canvas.cols)), v);
    const bool tracked = k == k_tracked;
    cv::polylines(canvas, pts, false, tracked ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 255, 255),
                  tracked ? 3 : 1, cv::LINE_AA);
  }
}

int run_eval_rows(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string detector_name, library, crbd_dir, out_dir;
  std::vector<std::string> sets;
  options.add_options()                                                                         //
      ("detector", po::value(&detector_name)->required(), "detector plugin name (exg, hough)")  //
      ("library", po::value(&library), "explicit plugin library path")                          //
      ("set", po::value(&sets)->composing(), "KEY=VALUE detector parameter (repeatable)")       //
      ("crbd", po::value(&crbd_dir)->required(), "CRBD folder with images/ and gt/")            //
      ("out", po::value(&out_dir), "write eval_rows.csv, summary.txt and overlays/ here");
  po::positional_options_description positional;
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav eval-rows --detector NAME --crbd DIR [--set KEY=VALUE]... [--out DIR]";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;

  return run_guarded("eval-rows", [&]() -> int {
    const fs::path image_dir = fs::path(crbd_dir) / "images", gt_dir = fs::path(crbd_dir) / "gt";
    std::error_code ec;
    if (!fs::is_directory(image_dir, ec))
      throw ConfigError("--crbd '" + crbd_dir + "': no images/ folder in it");
    std::vector<fs::path> images;
    for (const auto& entry : fs::directory_iterator(image_dir, ec)) {
      if (!entry.is_regular_file()) continue;
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" ||
          ext == ".tiff")
        images.push_back(entry.path());
    }
    std::sort(images.begin(), images.end());
    if (images.empty()) throw ConfigError("--crbd '" + crbd_dir + "': images/ holds no images");

    const PluginHost host;
    std::shared_ptr<Detector> detector = make_detector(host, detector_name, library, sets);
    fs::path overlay_dir;
    if (!out_dir.empty()) {
      overlay_dir = fs::path(out_dir) / "overlays";
      fs::create_directories(overlay_dir, ec);
      if (ec)
        throw std::runtime_error("cannot create '" + overlay_dir.string() + "': " + ec.message());
    }

    std::vector<ImageScore> scores;
    Detections det;
    DetectOptions detect_options;
    detect_options.want_mask = !out_dir.empty();
    int problems = 0;
    for (const fs::path& path : images) {
      ImageScore score;
      score.name = path.filename().string();
      cv::Mat image;
      std::string error;
      if (!load_frame(path.string(), image, error)) {
        std::cerr << "cropnav eval-rows: error: image '" << path.string() << "': " << error << "\n";
        score.status = "unreadable image";
        ++problems;
        scores.push_back(score);
        continue;
      }
      score.width = image.cols;
      score.height = image.rows;
      GroundTruthRows gt;
      const std::string gt_path = (gt_dir / (path.stem().string() + ".crp")).string();
      if (!read_crp(gt_path, image.rows, gt, error)) {
        std::cerr << "cropnav eval-rows: error: ground truth '" << gt_path << "': " << error
                  << " (image " << score.name << " not scored)\n";
        score.status = "no ground truth";
        ++problems;
        scores.push_back(score);
        continue;
      }
      detector->detect(view_of(image), detect_options, det);
      const RowsResult rows = rows_for(det, image.cols, image.rows);
      score.plants = static_cast<int>(det.plants.size());
      score.evaluated = true;

      const int W = image.cols, H = image.rows, v_bottom = H - 1;
      const int v_begin = std::max(gt.v0, H / 2);
      const std::size_t ib = static_cast<std::size_t>(v_bottom - gt.v0);
      const double c_b = gt.c[ib], d_b = gt.d[ib];
      const int k_tracked = static_cast<int>(std::lround(-c_b / d_b));
      // Ground-truth rows crossing the bottom edge: 0 <= W/2 + c + k d < W.
      const int k_min = static_cast<int>(std::floor((-0.5 * W - c_b) / d_b)) + 1;
      const int k_max = static_cast<int>(std::ceil((0.5 * W - c_b) / d_b)) - 1;
      std::vector<int> gt_ks;
      for (int k = k_min; k <= k_max; ++k) {
        const double u = gt.u(k, v_bottom, W);
        if (u >= 0.0 && u < W) gt_ks.push_back(k);
      }
      score.gt_rows = static_cast<int>(gt_ks.size());

      if (rows.tracked >= 0) {
        const RowLine& tr = rows.rows[static_cast<std::size_t>(rows.tracked)];
        score.tracked_error = std::min(1.0, row_error(tr, gt, k_tracked, v_begin, H, W));
        const double gt_angle = std::atan(gt_slope(gt, k_tracked, v_begin, H, W));
        score.heading_error_deg = std::abs(std::atan(det_slope(tr)) - gt_angle) * 180.0 / M_PI;
      }
      score.success = score.tracked_error < kSuccessError;

      // All rows: greedy one-to-one matching of bottom-crossing rows, smallest error first.
      std::vector<std::size_t> det_bottom;
      for (std::size_t i = 0; i < rows.rows.size(); ++i) {
        const double u = row_u_at(rows.rows[i], v_bottom);
        if (u >= 0.0 && u < W) det_bottom.push_back(i);
      }
      score.det_rows = static_cast<int>(det_bottom.size());
      struct Pair {
        double error;
        std::size_t g, d;
      };
      std::vector<Pair> pairs;
      for (std::size_t g = 0; g < gt_ks.size(); ++g)
        for (std::size_t d = 0; d < det_bottom.size(); ++d) {
          const double e = row_error(rows.rows[det_bottom[d]], gt, gt_ks[g], v_begin, H, W);
          if (e < kSuccessError) pairs.push_back({e, g, d});
        }
      std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
        return a.error < b.error ||
               (a.error == b.error && (a.g < b.g || (a.g == b.g && a.d < b.d)));
      });
      std::vector<char> g_used(gt_ks.size(), 0), d_used(det_bottom.size(), 0);
      for (const Pair& p : pairs) {
        if (g_used[p.g] || d_used[p.d]) continue;
        g_used[p.g] = d_used[p.d] = 1;
        ++score.matched;
      }

      if (!out_dir.empty()) {
        cv::Mat left = image.channels() == 1 ? cv::Mat() : image.clone();
        if (image.channels() == 1) cv::cvtColor(image, left, cv::COLOR_GRAY2BGR);
        draw_ground_truth(left, gt, k_min, k_max, k_tracked);
        cv::Mat right = draw_detection(image, det, rows);
        cv::Mat both;
        cv::hconcat(left, right, both);
        std::ostringstream label;
        label << std::fixed << std::setprecision(3) << "err " << score.tracked_error
              << (score.success ? " ok" : " FAIL");
        cv::putText(both, label.str(), cv::Point(W + 4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                    score.success ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
        const std::string overlay = (overlay_dir / (path.stem().string() + ".png")).string();
        if (!cv::imwrite(overlay, both)) {
          std::cerr << "cropnav eval-rows: error: cannot write '" << overlay << "'\n";
          ++problems;
        }
      }
      scores.push_back(score);
    }

    // Summary.
    std::vector<double> errors, headings;
    int evaluated = 0, successes = 0, gt_total = 0, det_total = 0, matched = 0;
    for (const ImageScore& s : scores) {
      if (!s.evaluated) continue;
      ++evaluated;
      successes += s.success;
      errors.push_back(s.tracked_error);
      if (std::isfinite(s.heading_error_deg)) headings.push_back(s.heading_error_deg);
      gt_total += s.gt_rows;
      det_total += s.det_rows;
      matched += s.matched;
    }
    auto mean = [](const std::vector<double>& x) {
      double s = 0;
      for (double v : x) s += v;
      return x.empty() ? std::numeric_limits<double>::quiet_NaN() : s / x.size();
    };
    auto median = [](std::vector<double> x) {
      if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
      std::sort(x.begin(), x.end());
      const std::size_t n = x.size();
      return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
    };
    const double precision = det_total ? static_cast<double>(matched) / det_total : 0.0;
    const double recall = gt_total ? static_cast<double>(matched) / gt_total : 0.0;
    const double f1 = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
    std::ostringstream summary;
    summary << std::fixed << std::setprecision(4);
    summary << "detector: " << detector_name << "\n"
            << "images: " << scores.size() << " (scored " << evaluated << ")\n"
            << "tracked-row success (error < " << kSuccessError << "): " << successes << "/"
            << evaluated << " = " << (evaluated ? 100.0 * successes / evaluated : 0.0) << " %\n"
            << "tracked-row error (fraction of row spacing): mean " << mean(errors) << ", median "
            << median(errors) << "\n"
            << "heading error (deg): mean " << mean(headings) << ", median " << median(headings)
            << "\n"
            << "all rows: gt " << gt_total << ", detected " << det_total << ", matched " << matched
            << ", precision " << precision << ", recall " << recall << ", F1 " << f1 << "\n";
    std::string failing;
    for (const ImageScore& s : scores)
      if (s.evaluated && !s.success) failing += " " + s.name;
    summary << "failed images:" << (failing.empty() ? " none" : failing) << "\n";
    std::cout << summary.str();

    if (!out_dir.empty()) {
      std::ofstream csv(fs::path(out_dir) / "eval_rows.csv");
      csv << "image,width,height,status,plants,gt_rows,det_rows,matched,tracked_error,"
             "heading_error_deg,success\n";
      csv << std::fixed << std::setprecision(4);
      for (const ImageScore& s : scores)
        csv << s.name << "," << s.width << "," << s.height << "," << s.status << "," << s.plants
            << "," << s.gt_rows << "," << s.det_rows << "," << s.matched << ","
            << (s.evaluated ? s.tracked_error : std::numeric_limits<double>::quiet_NaN()) << ","
            << s.heading_error_deg << "," << (s.success ? 1 : 0) << "\n";
      std::ofstream(fs::path(out_dir) / "summary.txt") << summary.str();
      if (!csv) {
        std::cerr << "cropnav eval-rows: error: cannot write '" << out_dir << "/eval_rows.csv'\n";
        ++problems;
      }
    }
    return problems > 0 ? kExitRuntime : kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("eval-rows", "score a detector on the Crop Row Benchmark Dataset", run_eval_rows);

}  // namespace cropnav::cli
