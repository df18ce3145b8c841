// Closed canopy: shadowed leaves back into the mask, merged rows cut at their coverage
// valleys. See canopy_split.hpp.
#include "cropnav/exg/canopy_split.hpp"

#include <algorithm>
#include <cstdint>

namespace cropnav::exg {

double shadowed_canopy_threshold(const cv::Mat& frame, const cv::Mat& exg8, double otsu_code,
                                 double floor_code, const CanopyParams& params) {
  if (params.shadow_min_frac <= 0.0 || frame.empty() || frame.type() != CV_8UC3 ||
      exg8.size() != frame.size())
    return otsu_code;
  // One pixel in 4 x 4 is plenty for a fraction of 5 % (19200 samples at 640x480) and keeps
  // the cost small on every frame. Per code: the pixel count and the sums of 2G - R - B and
  // R + G + B, so the chromatic ExG of any code range is one division.
  std::uint32_t hist[256] = {};
  std::int64_t exg_sum[256] = {}, level_sum[256] = {};
  std::uint32_t sampled = 0;
  for (int y = 0; y < exg8.rows; y += 4) {
    const std::uint8_t* code = exg8.ptr<std::uint8_t>(y);
    const std::uint8_t* px = frame.ptr<std::uint8_t>(y);
    for (int x = 0; x < exg8.cols; x += 4) {
      const std::uint8_t c = code[x];
      const std::uint8_t* p = px + 3 * x;
      ++hist[c];
      exg_sum[c] += 2 * p[1] - p[0] - p[2];
      level_sum[c] += p[0] + p[1] + p[2];
      ++sampled;
    }
  }
  // The class Otsu put with the soil, above the floor: leaves in shadow, or straw / lit soil.
  const int last = std::clamp(static_cast<int>(otsu_code), 0, 255);
  const int first = std::clamp(static_cast<int>(floor_code) + 1, 0, 256);
  std::uint64_t count = 0;
  std::int64_t exg = 0, level = 0;
  for (int i = first; i <= last; ++i) {
    count += hist[i];
    exg += exg_sum[i];
    level += level_sum[i];
  }
  if (count < params.shadow_min_frac * sampled || level <= 0) return otsu_code;
  const double chroma_exg = 255.0 * static_cast<double>(exg) / static_cast<double>(level);
  if (chroma_exg < params.shadow_min_chroma_exg) return otsu_code;
  // Soil sits below the floor in shadow as in light (ExG about 0); the shadowed leaves (ExG
  // 50-60 under the robot in the simulator) are well above it.
  return floor_code;
}

void split_wide_piece(const cv::Mat& mask, int x0, int x1, int y0, int y1, double max_width_px,
                      double min_area_px, double scale, double cover_frac,
                      const CanopyParams& params, std::vector<PlantDetection>& centres) {
  // In a closed-canopy frame; elsewhere (sparse plants, real photographs whose rows merge near
  // the horizon) a wide piece is merged rows, dropped as before, unless it is solid (below).
  const bool canopy_frame = cover_frac >= params.min_cover_frac;
  if (mask.empty() || (!canopy_frame && params.solid_min_fill <= 0.0)) return;
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, mask.cols - 1);
  y1 = std::min(y1, mask.rows - 1);
  const int width = x1 - x0 + 1, height = y1 - y0 + 1;
  if (width <= 0 || height <= 0) return;
  // Mask pixels per column and the sum of their rows.
  std::vector<int> cover(static_cast<std::size_t>(width), 0);
  std::vector<double> row_sum(static_cast<std::size_t>(width), 0.0);
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y) + x0;
    for (int i = 0; i < width; ++i)
      if (m[i]) {
        ++cover[static_cast<std::size_t>(i)];
        row_sum[static_cast<std::size_t>(i)] += y;
      }
  }
  if (!canopy_frame) {
    // Elsewhere only a solid piece: one row of large plants (growth stage 0.8 seen from the
    // headland: 0.47 of the frame wide, the rows still apart). Merged rows near the horizon
    // and nets of weeds (CRBD 062) leave soil inside their box.
    long filled = 0;
    for (const int n : cover) filled += n;
    if (filled < params.solid_min_fill * width * height) return;
  }
  // Box-smoothed over about half the band height: single leaf gaps are not row gaps.
  const int half = std::max(1, height / 4);
  std::vector<int> prefix(static_cast<std::size_t>(width) + 1, 0);
  for (int i = 0; i < width; ++i)
    prefix[static_cast<std::size_t>(i) + 1] =
        prefix[static_cast<std::size_t>(i)] + cover[static_cast<std::size_t>(i)];
  std::vector<double> smooth(static_cast<std::size_t>(width), 0.0);
  double peak = 0.0;
  for (int i = 0; i < width; ++i) {
    const int a = std::max(0, i - half), b = std::min(width, i + half + 1);
    smooth[static_cast<std::size_t>(i)] = static_cast<double>(prefix[static_cast<std::size_t>(b)] -
                                                              prefix[static_cast<std::size_t>(a)]) /
                                          (b - a);
    peak = std::max(peak, smooth[static_cast<std::size_t>(i)]);
  }
  if (peak <= 0.0) return;
  const double level = params.valley_frac * peak;
  int i = 0;
  while (i < width) {
    if (smooth[static_cast<std::size_t>(i)] < level) {
      ++i;
      continue;
    }
    const int a = i;
    while (i < width && smooth[static_cast<std::size_t>(i)] >= level) ++i;
    const int b = i;  // part [a, b)
    double area = 0.0, sum_x = 0.0, sum_y = 0.0;
    for (int k = a; k < b; ++k) {
      const double n = cover[static_cast<std::size_t>(k)];
      area += n;
      sum_x += n * (x0 + k);
      sum_y += row_sum[static_cast<std::size_t>(k)];
    }
    if (area < min_area_px || area <= 0.0) continue;
    // A row of plants at closure spans about its spacing: wider than max_width_px (meant for
    // merged rows near the horizon of sparse fields) under the camera.
    const double limit_px = std::max(max_width_px, params.part_width_frac * mask.cols);
    // Wider than that: canopy with no row gap in this band, no evidence of where the row is.
    if (b - a > limit_px) continue;
    // Processed pixel i covers frame pixels [i*scale, (i+1)*scale), as in vegetation.cpp.
    centres.push_back({(sum_x / area + 0.5) * scale - 0.5, (sum_y / area + 0.5) * scale - 0.5,
                       area * scale * scale});
  }
}

}  // namespace cropnav::exg
