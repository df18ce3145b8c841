// Excess Green segmentation and plant centres. See vegetation.hpp.
#include "cropnav/exg/vegetation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "cropnav/exg/canopy_split.hpp"

namespace cropnav::exg {
namespace {

// ExG value e (-510..510) -> 8-bit code e/2 + 128, clamped. Clamping only touches extreme
// colours (e < -256 or e > 254) that sit far on either side of any sensible threshold.
inline std::uint8_t exg_code(int e) {
  const int c = (e >> 1) + 128;
  return static_cast<std::uint8_t>(c < 0 ? 0 : (c > 255 ? 255 : c));
}
inline double code_to_exg(double code) { return (code - 128.0) * 2.0; }
inline double exg_to_code(double exg) { return exg / 2.0 + 128.0; }

// ExG is symmetric in R and B, so the channel order (RGB or BGR) does not matter here.
void compute_exg(const cv::Mat& frame, ExgForm form, cv::Mat& exg8) {
  exg8.create(frame.rows, frame.cols, CV_8UC1);
  for (int y = 0; y < frame.rows; ++y) {
    const std::uint8_t* src = frame.ptr<std::uint8_t>(y);
    std::uint8_t* dst = exg8.ptr<std::uint8_t>(y);
    int x = 0;
    if (form == ExgForm::kExcessGreen) {
#if CV_SIMD
      // code = 128 + G - ceil((R + B) / 2), saturated: equal to exg_code(2G - R - B) below.
      const int lanes = cv::v_uint8::nlanes;
      const cv::v_uint8 v128 = cv::vx_setall_u8(128);
      for (; x <= frame.cols - lanes; x += lanes) {
        cv::v_uint8 c0, g, c2;
        cv::v_load_deinterleave(src + 3 * x, c0, g, c2);
        // ceil((R + B) / 2) on 16 bits, packed back (it fits in 8 bits).
        cv::v_uint16 r_lo, r_hi, b_lo, b_hi;
        cv::v_expand(c0, r_lo, r_hi);
        cv::v_expand(c2, b_lo, b_hi);
        const cv::v_uint16 one = cv::vx_setall_u16(1);
        const cv::v_uint8 rb = cv::v_pack((r_lo + b_lo + one) >> 1, (r_hi + b_hi + one) >> 1);
        cv::v_store(dst + x, (v128 + (g - rb)) - (rb - g));  // saturating u8 arithmetic
      }
#endif
      for (; x < frame.cols; ++x) {
        const std::uint8_t* p = src + 3 * x;
        dst[x] = exg_code(2 * p[1] - p[0] - p[2]);
      }
    } else {
      for (; x < frame.cols; ++x) {
        const std::uint8_t* p = src + 3 * x;
        const int sum = p[0] + p[1] + p[2];
        const int e = sum > 0 ? (255 * (2 * p[1] - p[0] - p[2])) / sum : 0;
        dst[x] = exg_code(e);
      }
    }
  }
}

// Otsu's threshold on the 8-bit ExG codes: the code t maximising the between-class variance
// of {<= t} and {> t}.
int otsu_code(const cv::Mat& exg8) {
  std::uint32_t hist[256] = {};
  for (int y = 0; y < exg8.rows; ++y) {
    const std::uint8_t* row = exg8.ptr<std::uint8_t>(y);
    for (int x = 0; x < exg8.cols; ++x) ++hist[row[x]];
  }
  double total = 0.0, sum_all = 0.0;
  for (int i = 0; i < 256; ++i) {
    total += hist[i];
    sum_all += static_cast<double>(i) * hist[i];
  }
  double w0 = 0.0, sum0 = 0.0, best_var = -1.0;
  int best_t = 128;
  for (int t = 0; t < 255; ++t) {
    w0 += hist[t];
    sum0 += static_cast<double>(t) * hist[t];
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
    const double var = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (var > best_var) {
      best_var = var;
      best_t = t;
    }
  }
  return best_t;
}

// Opening (op = MORPH_OPEN) or closing with a size_px square. The second pass uses the
// reflected anchor, so even sizes (2 px) do not shift the mask by a pixel.
void morph(cv::Mat& mask, cv::Mat& tmp, int op, int size_px) {
  if (size_px <= 1) return;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size_px, size_px));
  const int a = size_px / 2, reflected = size_px - 1 - a;
  if (op == cv::MORPH_OPEN) {
    cv::erode(mask, tmp, kernel, cv::Point(a, a));
    cv::dilate(tmp, mask, kernel, cv::Point(reflected, reflected));
  } else {
    cv::dilate(mask, tmp, kernel, cv::Point(a, a));
    cv::erode(tmp, mask, kernel, cv::Point(reflected, reflected));
  }
}

// Connected components (8-connected) over horizontal runs of the mask, with a union-find on
// the runs: a frame of sparse vegetation has few runs, so this is much cheaper than labelling
// pixels. band_px > 0: runs in different bands of that height are never joined, and only runs
// with keep set (by the caller) take part.
void label_runs(const cv::Mat& mask, int band_px, VegetationScratch& s) {
  const bool rescan = band_px > 0;
  if (!rescan) {
    s.runs.clear();
    s.row_first.assign(static_cast<std::size_t>(mask.rows) + 1, 0);
    for (int y = 0; y < mask.rows; ++y) {
      s.row_first[static_cast<std::size_t>(y)] = static_cast<int>(s.runs.size());
      const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
      int x = 0;
      while (x < mask.cols) {
        // Skip background eight bytes at a time.
        while (x + 8 <= mask.cols) {
          std::uint64_t word;
          std::memcpy(&word, row + x, 8);
          if (word != 0) break;
          x += 8;
        }
        while (x < mask.cols && row[x] == 0) ++x;
        if (x >= mask.cols) break;
        const int x0 = x;
        while (x < mask.cols && row[x] != 0) ++x;
        s.runs.push_back(Run{y, x0, x, -1, true});
      }
    }
    s.row_first[static_cast<std::size_t>(mask.rows)] = static_cast<int>(s.runs.size());
  }
  const int n = static_cast<int>(s.runs.size());
  s.parent.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s.parent[static_cast<std::size_t>(i)] = i;
  auto find = [&](int i) {
    while (s.parent[static_cast<std::size_t>(i)] != i) {
      s.parent[static_cast<std::size_t>(i)] =
          s.parent[static_cast<std::size_t>(s.parent[static_cast<std::size_t>(i)])];
      i = s.parent[static_cast<std::size_t>(i)];
    }
    return i;
  };
  for (int y = 1; y < mask.rows; ++y) {
    if (rescan && y % band_px == 0) continue;  // band border: no joins
    int j = s.row_first[static_cast<std::size_t>(y - 1)];
    const int j_end = s.row_first[static_cast<std::size_t>(y)];
    const int i_end = s.row_first[static_cast<std::size_t>(y) + 1];
    for (int i = j_end; i < i_end; ++i) {
      const Run& cur = s.runs[static_cast<std::size_t>(i)];
      if (!cur.keep) continue;
      // Runs of the previous row touching [x0 - 1, x1] (8-connectivity).
      while (j < j_end && s.runs[static_cast<std::size_t>(j)].x1 < cur.x0) ++j;
      for (int k = j; k < j_end && s.runs[static_cast<std::size_t>(k)].x0 <= cur.x1; ++k) {
        if (!s.runs[static_cast<std::size_t>(k)].keep) continue;
        const int a = find(i), b = find(k);
        if (a != b) s.parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  s.blobs.clear();
  s.root_blob.assign(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    Run& run = s.runs[static_cast<std::size_t>(i)];
    if (!run.keep) continue;
    const int root = find(i);
    int& b = s.root_blob[static_cast<std::size_t>(root)];
    if (b < 0) {
      b = static_cast<int>(s.blobs.size());
      s.blobs.push_back(Blob{0.0, 0.0, 0.0, run.x0, run.x1 - 1, run.y, run.y, false});
    }
    if (!rescan) run.blob = b;
    Blob& blob = s.blobs[static_cast<std::size_t>(b)];
    const double len = run.x1 - run.x0;
    blob.area += len;
    blob.sum_x += len * (run.x0 + run.x1 - 1) * 0.5;
    blob.sum_y += len * run.y;
    blob.x0 = std::min(blob.x0, run.x0);
    blob.x1 = std::max(blob.x1, run.x1 - 1);
    blob.y0 = std::min(blob.y0, run.y);
    blob.y1 = std::max(blob.y1, run.y);
  }
}

// Mean R - G of each blob of the first labelling (red and green channels at red_ch, 1).
void sum_red_minus_green(const cv::Mat& image, int red_ch, VegetationScratch& s) {
  for (const Run& run : s.runs) {
    const std::uint8_t* row = image.ptr<std::uint8_t>(run.y);
    int sum = 0;
    for (int x = run.x0; x < run.x1; ++x) sum += row[3 * x + red_ch] - row[3 * x + 1];
    s.blobs[static_cast<std::size_t>(run.blob)].sum_red_minus_green += sum;
  }
}

}  // namespace

double estimate_exg_noise(const cv::Mat& exg8) {
  if (exg8.empty() || exg8.type() != CV_8UC1 || exg8.rows < 3 || exg8.cols < 3) return 0.0;
  // |response| of [1 -2 1; -2 4 -2; 1 -2 1] on 8-bit codes is at most 16 * 255.
  constexpr int kBins = 16 * 255 + 1;
  std::vector<std::uint32_t> hist(kBins, 0);
  std::uint64_t count = 0;
  for (int y = 1; y + 1 < exg8.rows; y += 2) {
    const std::uint8_t* a = exg8.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* b = exg8.ptr<std::uint8_t>(y);
    const std::uint8_t* c = exg8.ptr<std::uint8_t>(y + 1);
    for (int x = 1; x + 1 < exg8.cols; ++x) {
      const int r = (a[x - 1] + a[x + 1] + c[x - 1] + c[x + 1]) -
                    2 * (a[x] + c[x] + b[x - 1] + b[x + 1]) + 4 * b[x];
      ++hist[static_cast<std::size_t>(r < 0 ? -r : r)];
      ++count;
    }
  }
  // Median of |r| (interpolated within its bin, so small noise is not quantised to 0 or 1).
  const double half = 0.5 * static_cast<double>(count);
  double below = 0.0, median = 0.0;
  for (int i = 0; i < kBins; ++i) {
    const double n = hist[static_cast<std::size_t>(i)];
    if (below + n >= half) {
      // Bin i holds |r| = i; spread it over [i - 0.5, i + 0.5) (bin 0 over [0, 0.5)).
      const double lo = i == 0 ? 0.0 : i - 0.5, width = i == 0 ? 0.5 : 1.0;
      median = lo + width * (n > 0.0 ? (half - below) / n : 0.0);
      break;
    }
    below += n;
  }
  // White noise of sigma s (codes) gives r ~ N(0, 6 s); median |r| = 0.6745 * 6 s. Codes are
  // half ExG units.
  return 2.0 * median / (6.0 * 0.6745);
}

cv::Mat wrap_color_view(const ImageView& frame) {
  if (frame.empty() || frame.format == PixelFormat::kGray8) return {};
  const long min_stride = 3L * frame.width;
  if (frame.stride_bytes < min_stride) return {};
  return cv::Mat(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.data),
                 static_cast<std::size_t>(frame.stride_bytes));
}

void export_mask(const cv::Mat& mask, int width, int height, Detections& out) {
  out.mask.assign(static_cast<std::size_t>(width) * height, 0);
  out.mask_width = width;
  out.mask_height = height;
  if (mask.empty()) return;
  cv::Mat dst(height, width, CV_8UC1, out.mask.data());
  if (mask.cols == width && mask.rows == height)
    mask.copyTo(dst);
  else
    cv::resize(mask, dst, dst.size(), 0, 0, cv::INTER_NEAREST);
}

void segment_vegetation(const cv::Mat& frame, const VegetationParams& params, VegetationScratch& s,
                        VegetationResult& result, PixelFormat format) {
  result.plants.clear();
  result.scale = 1.0;
  result.threshold = 0.0;
  result.mask = cv::Mat();
  if (frame.empty() || frame.type() != CV_8UC3) return;

  // Downscale very large frames: the rows and plants are no less visible and the cost stays
  // bounded (a 10000x10000 frame would otherwise need gigabytes of label image).
  const cv::Mat* work = &frame;
  if (frame.cols > params.max_process_width_px) {
    result.scale = static_cast<double>(frame.cols) / params.max_process_width_px;
    const int h = std::max(1, static_cast<int>(std::lround(frame.rows / result.scale)));
    cv::resize(frame, s.resized, cv::Size(params.max_process_width_px, h), 0, 0, cv::INTER_AREA);
    work = &s.resized;
  }

  compute_exg(*work, params.form, s.exg8);
  result.noise_exg = estimate_exg_noise(s.exg8);
  result.denoise_px = 0;
  double min_threshold = params.min_threshold;
  if (params.denoise && result.noise_exg > params.denoise_min_noise_exg) {
    // The smallest odd box that brings white noise down to the target (sigma / size).
    const int largest =
        std::max(3, params.denoise_max_px % 2 ? params.denoise_max_px : params.denoise_max_px - 1);
    int k = static_cast<int>(std::ceil(result.noise_exg / params.denoise_target_noise_exg));
    k = std::clamp(k | 1, 3, largest);
    cv::blur(s.exg8, s.tmp, cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REFLECT);
    cv::swap(s.exg8, s.tmp);
    result.denoise_px = k;
    // Otsu on the smoothed ExG may still split the noise of a plant-free frame: keep the
    // threshold well above what is left of it.
    min_threshold = std::max(min_threshold, params.noise_threshold_sigmas * result.noise_exg / k);
  }
  double code_t;
  if (params.fixed_threshold) {
    code_t = exg_to_code(*params.fixed_threshold);
  } else {
    code_t = std::max<double>(otsu_code(s.exg8), exg_to_code(min_threshold));
    code_t = shadowed_canopy_threshold(*work, s.exg8, code_t, exg_to_code(min_threshold),
                                       params.canopy);  // closed canopy: leaves in shadow
  }
  result.threshold = code_to_exg(code_t);
  cv::threshold(s.exg8, s.mask, code_t, 255, cv::THRESH_BINARY);
  morph(s.mask, s.tmp, cv::MORPH_OPEN, params.open_px);
  morph(s.mask, s.tmp, cv::MORPH_CLOSE, params.close_px);
  result.mask = s.mask;

  label_runs(s.mask, 0, s);
  const bool residue_test = params.residue_red_excess < 255.0;
  if (residue_test) sum_red_minus_green(*work, format == PixelFormat::kBgr8 ? 2 : 0, s);
  const double max_width_px = params.max_blob_width_frac * work->cols;
  const int band = params.band_height_px;
  auto add_plant = [&](const Blob& blob) {
    // Pixel centres: processed pixel i covers frame pixels [i*scale, (i+1)*scale).
    const double sc = result.scale;
    result.plants.push_back({(blob.sum_x / blob.area + 0.5) * sc - 0.5,
                             (blob.sum_y / blob.area + 0.5) * sc - 0.5, blob.area * sc * sc});
  };
  double cover_frac = -1.0;             // of the mask, computed at the first wide piece
  auto add_wide = [&](const Blob& b) {  // closed canopy: merged rows cut at coverage valleys
    if (cover_frac < 0.0)
      cover_frac = cv::countNonZero(s.mask) / static_cast<double>(s.mask.total());
    split_wide_piece(s.mask, b.x0, b.x1, b.y0, b.y1, max_width_px, params.min_area_px, result.scale,
                     cover_frac, params.canopy, result.plants);
  };
  bool any_split = false;
  for (Blob& blob : s.blobs) {
    if (blob.area < params.min_area_px) continue;
    if (residue_test && blob.sum_red_minus_green > params.residue_red_excess * blob.area) continue;
    // Split row strips (tall and thin) and merged vegetation (too wide for one plant); a
    // big round plant close to the camera stays one plant.
    const int h = blob.y1 - blob.y0 + 1, w = blob.x1 - blob.x0 + 1;
    if (band > 0 && h > 2 * band && (2 * h > 3 * w || w > max_width_px)) {
      blob.split = true;
      any_split = true;
      continue;
    }
    if (w > max_width_px) {
      add_wide(blob);
      continue;
    }
    add_plant(blob);
  }
  if (!any_split) return;

  // Cut the split blobs into horizontal bands of band_height_px: label their runs again
  // without joining runs across a band border. Each piece is a connected part of one strip
  // within one band.
  for (Run& run : s.runs) run.keep = s.blobs[static_cast<std::size_t>(run.blob)].split;
  label_runs(s.mask, band, s);
  for (const Blob& piece : s.blobs) {
    if (piece.area < params.min_area_px) continue;
    if (piece.x1 - piece.x0 + 1 > max_width_px) {
      add_wide(piece);
      continue;
    }
    add_plant(piece);
  }
}

}  // namespace cropnav::exg
