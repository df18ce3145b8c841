// Running a detector on image files. See detect_rows.hpp.
#include "cropnav/tools/detect_rows.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cropnav/core/config.hpp"
#include "cropnav/core/row_fit.hpp"

namespace cropnav::tools {

std::shared_ptr<Detector> make_detector(const PluginHost& host, const std::string& name,
                                        const std::string& library,
                                        const std::vector<std::string>& sets) {
  std::shared_ptr<Detector> detector = host.create_detector(name, library);
  const std::string context = "detector '" + name + "' (--set)";
  std::vector<Override> overrides;
  for (const std::string& text : sets) overrides.push_back(parse_override(text));
  const ParamSet params = params_from_overrides(detector->parameters(), overrides, context);
  try {
    detector->configure(params);
  } catch (const std::exception& e) {
    throw ConfigError(context + ": configure refused the parameters: " + e.what());
  }
  return detector;
}

namespace {

/// Why the encoded image in `bytes` is cut off, "" when its format's end is there (or the
/// format has none to check). libjpeg only warns about a truncated JPEG and OpenCV then
/// returns the picture padded with grey, so the end is checked on the bytes.
std::string truncation_of(const std::string& bytes) {
  const auto starts = [&](const char* magic, size_t n) {
    return bytes.compare(0, n, magic, n) == 0;
  };
  if (starts("\xff\xd8\xff", 3)) {
    // The end-of-image marker, possibly followed by padding some writers add.
    const size_t last = bytes.find_last_not_of(std::string("\0\r\n ", 4));
    if (last == std::string::npos || last < 1 || bytes.compare(last - 1, 2, "\xff\xd9") != 0)
      return "truncated JPEG: no end-of-image marker (FF D9) at the end";
    return "";
  }
  if (starts("\x89PNG\r\n\x1a\n", 8)) {
    static const std::string kIend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    if (bytes.size() < 8 + kIend.size() ||
        bytes.compare(bytes.size() - kIend.size(), kIend.size(), kIend) != 0)
      return "truncated PNG: it does not end with the IEND chunk";
    return "";
  }
  if (starts("BM", 2) && bytes.size() >= 6) {
    std::uint32_t declared = 0;
    for (int i = 0; i < 4; ++i)
      declared |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[2 + i])) << (8 * i);
    if (declared > bytes.size())
      return "truncated BMP: " + std::to_string(bytes.size()) + " of the " +
             std::to_string(declared) + " bytes its header declares";
  }
  return "";
}

}  // namespace

bool load_frame(const std::string& path, cv::Mat& image, std::string& error) {
  // stat, not open: a FIFO is never opened (it would block until a writer comes).
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = errno == ENOENT ? "no such file" : std::strerror(errno);
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    error = "is a directory, expected an image file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    error = "not a regular file (a FIFO, socket or device), expected an image file";
    return false;
  }
  if (st.st_size == 0) {
    error = "empty file";
    return false;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  const int read_errno = errno;
  ::close(fd);
  if (got != bytes.size()) {
    error = got == 0 && read_errno != 0 ? std::string("cannot read: ") + std::strerror(read_errno)
                                        : "cannot read: the file changed while it was read";
    return false;
  }
  if (const std::string cut = truncation_of(bytes); !cut.empty()) {
    error = cut;
    return false;
  }
  cv::Mat raw;
  try {
    // IMREAD_UNCHANGED keeps the stored pixel layout (no EXIF rotation): ground truth and
    // overlays refer to the pixels as stored.
    raw = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data()),
                       cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    error = std::string("cannot decode: ") + e.what();
    return false;
  }
  if (raw.empty()) {
    error = "cannot decode (not an image OpenCV reads, or too large)";
    return false;
  }
  if (raw.depth() != CV_8U) {
    const double scale = raw.depth() == CV_16U ? 1.0 / 257.0 : 1.0;
    raw.convertTo(raw, CV_8U, scale);
  }
  switch (raw.channels()) {
    case 1:
      image = raw;
      break;
    case 3:
      image = raw;
      break;
    case 4:
      cv::cvtColor(raw, image, cv::COLOR_BGRA2BGR);
      break;
    default:
      error = "unsupported channel count " + std::to_string(raw.channels());
      return false;
  }
  return true;
}

ImageView view_of(const cv::Mat& image) {
  ImageView view;
  view.data = image.data;
  view.width = image.cols;
  view.height = image.rows;
  view.stride_bytes = static_cast<int>(image.step[0]);
  view.format = image.channels() == 1 ? PixelFormat::kGray8 : PixelFormat::kBgr8;
  return view;
}

double row_u_at(const RowLine& row, double v_px) { return row.u_at(v_px); }

int tracked_by_bottom_crossing(const std::vector<double>& bottom_u_px, double centre_u_px,
                               double tie_frac) {
  int best = -1, second = -1;
  for (int i = 0; i < static_cast<int>(bottom_u_px.size()); ++i) {
    const double d = std::abs(bottom_u_px[i] - centre_u_px);
    if (best < 0 || d < std::abs(bottom_u_px[best] - centre_u_px)) {
      second = best;
      best = i;
    } else if (second < 0 || d < std::abs(bottom_u_px[second] - centre_u_px)) {
      second = i;
    }
  }
  if (second < 0) return best;
  const double gap = std::abs(bottom_u_px[best] - bottom_u_px[second]);
  const double d_best = std::abs(bottom_u_px[best] - centre_u_px);
  const double d_second = std::abs(bottom_u_px[second] - centre_u_px);
  if (d_second - d_best < tie_frac * gap && bottom_u_px[second] < bottom_u_px[best]) return second;
  return best;
}

RowsResult rows_for(const Detections& det, int width, int height, double window_half_frac) {
  RowsResult result;
  if (!det.rows.empty()) {
    result.rows = det.rows;
    result.tracked = det.tracked_row >= 0 && det.tracked_row < static_cast<int>(det.rows.size())
                         ? det.tracked_row
                         : -1;
    return result;
  }
  std::vector<RowPoint> points;
  points.reserve(det.plants.size());
  // sqrt(area): a large plant counts more than a speck without dominating the fit.
  for (const PlantDetection& p : det.plants)
    points.push_back({p.u_px, p.v_px, std::sqrt(std::max(p.area_px, 1.0))});
  RowFitOptions options;
  options.inlier_threshold_px = std::max(2.0, width / 40.0);
  const double half_width_px = window_half_frac * width, u_max = width - 1.0, v_max = height - 1.0;
  // Windows every half-width across the bottom, from the centre outwards: the centre one is
  // the navigation's, the others find the neighbouring rows. A fit whose bottom crossing is
  // within a half-width of a kept row's is the same row.
  std::vector<double> bottoms;
  for (int m = 0; m <= static_cast<int>(std::ceil(width / half_width_px)); ++m) {
    for (int side : {+1, -1}) {
      if (m == 0 && side < 0) continue;
      RowWindow window;
      window.center_u_px = 0.5 * u_max + side * m * half_width_px;
      if (window.center_u_px < -half_width_px || window.center_u_px > u_max + half_width_px)
        continue;
      window.half_width_px = half_width_px;
      // The lower part of the frame only: rows there are well apart and nearly straight,
      // while near the horizon they merge and a curved row would bend the line.
      window.v_min_px = 0.45 * height;
      const RowFit fit = fit_row_in_window(points, window, options);
      if (!fit.ok) continue;
      const double u_bottom = fit.u_at(v_max);
      bool known = false;
      for (double u : bottoms) known = known || std::abs(u - u_bottom) < half_width_px;
      if (known) continue;
      // Segment from the bottom edge (or the side it leaves by) up to the top-most inlier.
      double v_lo = std::clamp(fit.v_min_px, 0.0, v_max), v_hi = v_max;
      if (std::abs(fit.b) > 1e-12) {
        double va = -fit.a_px / fit.b, vb = (u_max - fit.a_px) / fit.b;
        if (va > vb) std::swap(va, vb);
        v_lo = std::max(v_lo, va);
        v_hi = std::min(v_hi, vb);
      } else if (fit.a_px < 0.0 || fit.a_px > u_max) {
        continue;
      }
      if (v_hi - v_lo < 1.0) continue;
      RowLine row;
      row.v0_px = v_hi;
      row.u0_px = std::clamp(fit.u_at(v_hi), 0.0, u_max);
      row.v1_px = v_lo;
      row.u1_px = std::clamp(fit.u_at(v_lo), 0.0, u_max);
      row.support = fit.inlier_count;
      result.rows.push_back(row);
      bottoms.push_back(u_bottom);
    }
  }
  // Left to right, then the tracked-row rule.
  std::vector<std::size_t> order(result.rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t l, std::size_t r) { return bottoms[l] < bottoms[r]; });
  std::vector<RowLine> sorted;
  std::vector<double> sorted_bottoms;
  for (std::size_t i : order) {
    sorted.push_back(result.rows[i]);
    sorted_bottoms.push_back(bottoms[i]);
  }
  result.rows = sorted;
  result.tracked = tracked_by_bottom_crossing(sorted_bottoms, 0.5 * u_max);
  return result;
}

namespace {
std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}
}  // namespace

std::string detection_json(const std::string& image_name, int width, int height,
                           const Detections& det, const RowsResult& rows) {
  std::ostringstream out;
  out << "{\"image\": \"" << json_escape(image_name) << "\", \"width\": " << width
      << ", \"height\": " << height << ", \"plants\": [";
  for (std::size_t i = 0; i < det.plants.size(); ++i)
    out << (i ? ", " : "") << "[" << num(det.plants[i].u_px) << ", " << num(det.plants[i].v_px)
        << "]";
  out << "], \"rows\": [";
  for (std::size_t i = 0; i < rows.rows.size(); ++i) {
    const RowLine& r = rows.rows[i];
    out << (i ? ", " : "") << "[" << num(r.u0_px) << ", " << num(r.v0_px) << ", " << num(r.u1_px)
        << ", " << num(r.v1_px) << ", " << num(r.bend_px) << ", " << num(r.s_bend_px) << "]";
  }
  out << "], \"tracked\": " << rows.tracked << "}";
  return out.str();
}

cv::Mat draw_detection(const cv::Mat& image, const Detections& det, const RowsResult& rows) {
  cv::Mat canvas;
  if (image.channels() == 1)
    cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  else
    canvas = image.clone();
  const int thick = std::max(1, canvas.cols / 320);
  if (det.mask_width == canvas.cols && det.mask_height == canvas.rows && !det.mask.empty()) {
    const cv::Mat mask(det.mask_height, det.mask_width, CV_8UC1,
                       const_cast<std::uint8_t*>(det.mask.data()));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(canvas, contours, -1, cv::Scalar(255, 255, 0), 1);  // cyan outline
  }
  for (const PlantDetection& p : det.plants)
    cv::circle(canvas, cv::Point(cvRound(p.u_px), cvRound(p.v_px)), 2 * thick,
               cv::Scalar(0, 0, 255), cv::FILLED);  // red centres
  for (std::size_t i = 0; i < rows.rows.size(); ++i) {
    const RowLine& r = rows.rows[i];
    const bool tracked = static_cast<int>(i) == rows.tracked;
    const cv::Scalar colour = tracked ? cv::Scalar(255, 0, 255) : cv::Scalar(0, 255, 255);
    const int width_px = tracked ? 3 * thick : thick;  // magenta / yellow
    if (r.straight()) {
      cv::line(canvas, cv::Point(cvRound(r.u0_px), cvRound(r.v0_px)),
               cv::Point(cvRound(r.u1_px), cvRound(r.v1_px)), colour, width_px, cv::LINE_AA);
      continue;
    }
    // A curved row: a polyline through its curve, 32 pieces between its ends.
    std::vector<cv::Point> pts;
    for (int j = 0; j <= 32; ++j) {
      const double v = r.v0_px + (r.v1_px - r.v0_px) * j / 32.0;
      pts.emplace_back(cvRound(r.u_at(v)), cvRound(v));
    }
    cv::polylines(canvas, pts, false, colour, width_px, cv::LINE_AA);
  }
  return canvas;
}

std::string file_name_of(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}
std::string stem_of(const std::string& path) { return std::filesystem::path(path).stem().string(); }

}  // namespace cropnav::tools
