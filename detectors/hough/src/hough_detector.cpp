// The `hough` detector plugin: every crop row visible in the frame, as lines.
//
// Method (a Hough transform specialised to the structure of a field):
// 1. Plant points from the Excess Green segmentation shared with `exg`.
// 2. Rows are parallel on the ground, so in the image they form a pencil of lines through one
//    vanishing point. A pencil is parametrised by (alpha, beta): a line crossing the bottom
//    row at u_b crosses the top row at u_t = alpha + beta * u_b (beta = 1, alpha = 0: vertical
//    parallel rows; beta < 1: converging rows). For a candidate pencil each plant votes for
//    the bottom crossing u_b of the pencil line through it; the pencil that stacks the votes
//    into the sharpest histogram (largest sum of squared bins) wins. This is a Hough
//    transform whose accumulator is searched coarse to fine.
// 3. Rows are evenly spaced on the ground, and a horizontal image line keeps ground spacing
//    (constant depth for a camera without roll), so the rows' bottom crossings form a comb:
//    the spacing comes from the histogram's autocorrelation (smoothed, so the sub-peaks of a
//    wide row do not pass for a fine spacing); the comb is walked from the strongest peak
//    outwards one spacing at a time, and only mass near the expected teeth becomes a row
//    (spurious lines from weeds or merged blobs between the rows are rejected).
//    Only plants in the lower part of the frame vote (roi_top_frac): near the horizon rows
//    merge into one blob and curved rows bend away from any line.
// 4. Each row is refined with the core's robust row fit on the plants assigned to it, kept
//    when it agrees with the pencil line (else the pencil line is used).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "cropnav/core/plugin.hpp"
#include "cropnav/core/row_fit.hpp"
#include "cropnav/exg/vegetation.hpp"

namespace cropnav::hough {
namespace {

struct HoughParams {
  double roi_top_frac = 0.45;     // plants above this fraction of the height do not vote
  double bin_frac = 1.0 / 128.0;  // fine histogram bin, fraction of the width
  double min_spacing_frac = 0.1;  // row spacing at the bottom edge, fraction of the width
  double max_spacing_frac = 0.7;
  double min_beta = 0.0;  // pencil search range (see the file comment)
  double max_beta = 1.0;
  int max_rows = 16;
  int min_support = 3;              // plants a row needs
  double tooth_frac = 0.25;         // plants within this fraction of the spacing join a row
  double fit_max_angle_deg = 6.0;   // a robust refit further than this from the pencil is dropped
  std::string row_fit = "ransac";   // ransac, huber, or pencil (no refit)
  std::string row_points = "runs";  // refit on mask runs or on plant centres
};

struct Vote {
  double u, v, t, w;  // pixel position, height fraction t (0 bottom .. 1 top), weight
};

// Histogram over bottom crossings u_b in [lo, lo + n*bin), votes split linearly between bins.
struct Histogram {
  double lo = 0.0, bin = 1.0;
  std::vector<double> h;
  void reset(double lo_, double bin_, int n) {
    lo = lo_;
    bin = bin_;
    h.assign(static_cast<std::size_t>(n), 0.0);
  }
  void add(double u_b, double w) {
    const double x = (u_b - lo) / bin - 0.5;
    if (!(x >= 0.0) || x >= static_cast<double>(h.size()) - 1.0) return;
    const int i = static_cast<int>(x);
    const double f = x - i;
    h[i] += w * (1.0 - f);
    h[i + 1] += w * f;
  }
  double energy() const {
    double e = 0.0;
    for (double x : h) e += x * x;
    return e;
  }
  double centre(int i) const { return lo + (i + 0.5) * bin; }
};

class HoughDetector final : public Detector {
 public:
  ParamSpecs parameters() const override {
    ParamSpecs specs = exg::vegetation_param_specs();
    const HoughParams d;
    specs.push_back(ParamSpec::Double("roi_top_frac", d.roi_top_frac, "", 0.0, 0.9,
                                      "plants above this fraction of the height do not vote"));
    specs.push_back(ParamSpec::Double("bin_frac", d.bin_frac, "", 1e-3, 0.1,
                                      "accumulator bin of the bottom crossing, fraction of width"));
    specs.push_back(
        ParamSpec::Double("min_spacing_frac", d.min_spacing_frac, "", 0.01, 1.0,
                          "smallest row spacing at the bottom edge, fraction of width"));
    specs.push_back(ParamSpec::Double("max_spacing_frac", d.max_spacing_frac, "", 0.01, 2.0,
                                      "largest row spacing at the bottom edge, fraction of width"));
    specs.push_back(ParamSpec::Double("min_beta", d.min_beta, "", 0.0, 1.0,
                                      "pencil search: smallest top/bottom spacing ratio"));
    specs.push_back(ParamSpec::Double("max_beta", d.max_beta, "", 0.0, 1.5,
                                      "pencil search: largest top/bottom spacing ratio"));
    specs.push_back(ParamSpec::Int("max_rows", d.max_rows, 1, 64, "most rows reported"));
    specs.push_back(
        ParamSpec::Int("min_support", d.min_support, 1, 1000, "plants a row needs to be reported"));
    specs.push_back(ParamSpec::Double("tooth_frac", d.tooth_frac, "", 0.05, 0.5,
                                      "plants within this fraction of the spacing join a row"));
    specs.push_back(ParamSpec::Double("fit_max_angle_deg", d.fit_max_angle_deg, "deg", 0.0, 90.0,
                                      "robust refit kept only within this angle of the pencil"));
    specs.push_back(ParamSpec::Choice("row_fit", d.row_fit, {"ransac", "huber", "pencil"},
                                      "refit of each row: robust fit method, or the pencil line"));
    specs.push_back(ParamSpec::Choice("row_points", d.row_points, {"plants", "runs"},
                                      "points of the refit: plant centres, or mask run centres"));
    return specs;
  }

  void configure(const ParamSet& params) override {
    veg_ = exg::vegetation_params_from(params);
    p_.roi_top_frac = params.get_double("roi_top_frac");
    p_.bin_frac = params.get_double("bin_frac");
    p_.min_spacing_frac = params.get_double("min_spacing_frac");
    p_.max_spacing_frac = params.get_double("max_spacing_frac");
    p_.min_beta = params.get_double("min_beta");
    p_.max_beta = params.get_double("max_beta");
    p_.max_rows = static_cast<int>(params.get_int("max_rows"));
    p_.min_support = static_cast<int>(params.get_int("min_support"));
    p_.tooth_frac = params.get_double("tooth_frac");
    p_.fit_max_angle_deg = params.get_double("fit_max_angle_deg");
    p_.row_fit = params.get_string("row_fit");
    p_.row_points = params.get_string("row_points");
    if (p_.max_spacing_frac < p_.min_spacing_frac)
      throw std::invalid_argument("hough: max_spacing_frac must be >= min_spacing_frac");
    if (p_.max_beta < p_.min_beta)
      throw std::invalid_argument("hough: max_beta must be >= min_beta");
  }

  void detect(const ImageView& frame, const DetectOptions& options, Detections& out) override {
    out.clear();
    const cv::Mat image = exg::wrap_color_view(frame);
    exg::segment_vegetation(image, veg_, scratch_, veg_result_);
    out.plants = veg_result_.plants;
    if (options.want_mask && !frame.empty())
      exg::export_mask(veg_result_.mask, frame.width, frame.height, out);
    if (!image.empty() && frame.height >= 8 && frame.width >= 8)
      find_rows(frame.width, frame.height, out);
  }

 private:
  // Bottom crossing of the pencil (alpha, beta) line through a vote.
  static double bottom_crossing(const Vote& p, double alpha, double beta) {
    return (p.u - p.t * alpha) / (1.0 - p.t * (1.0 - beta));
  }

  double pencil_energy(double alpha, double beta, double bin) {
    hist_.reset(lo_, bin, static_cast<int>(std::ceil(span_ / bin)));
    for (const Vote& p : votes_) hist_.add(bottom_crossing(p, alpha, beta), p.w);
    return hist_.energy();
  }

  void find_rows(int width, int height, Detections& out) {
    const double w = width, v_bottom = height - 1.0;
    const double v_top = 0.0;
    votes_.clear();
    for (const PlantDetection& pl : out.plants) {
      if (pl.v_px < p_.roi_top_frac * height) continue;
      const double t = (v_bottom - pl.v_px) / (v_bottom - v_top);
      // sqrt(area): a strip piece counts more than a speck, but no blob dominates.
      votes_.push_back({pl.u_px, pl.v_px, std::clamp(t, 0.0, 1.0), std::sqrt(pl.area_px)});
    }
    if (static_cast<int>(votes_.size()) < p_.min_support) return;
    lo_ = -3.0 * w;
    span_ = 7.0 * w;

    // Coarse to fine search of the pencil. alpha in [-w, 2w] covers any vanishing point whose
    // pencil can hold a row crossing the bottom edge inside the frame.
    double best_a = 0.5 * w * (1.0 - 0.5 * (p_.min_beta + p_.max_beta));
    double best_b = 0.5 * (p_.min_beta + p_.max_beta);
    double best_e = -1.0;
    {
      const int na = 31, nb = 21;
      const double bin = w / 32.0;
      for (int ib = 0; ib < nb; ++ib) {
        const double beta = p_.min_beta + (p_.max_beta - p_.min_beta) * ib / (nb - 1);
        for (int ia = 0; ia < na; ++ia) {
          const double alpha = -w + 3.0 * w * ia / (na - 1);
          const double e = pencil_energy(alpha, beta, bin);
          if (e > best_e) {
            best_e = e;
            best_a = alpha;
            best_b = beta;
          }
        }
      }
    }
    double step_a = 3.0 * w / 30.0, step_b = (p_.max_beta - p_.min_beta) / 20.0;
    for (int level = 0; level < 3; ++level) {
      const double bin = std::max(p_.bin_frac * w, w / (32.0 * std::pow(2.0, level + 1)));
      const double ca = best_a, cb = best_b;
      best_e = -1.0;
      for (int ib = -3; ib <= 3; ++ib) {
        const double beta = std::clamp(cb + step_b * ib / 3.0, p_.min_beta, p_.max_beta);
        for (int ia = -3; ia <= 3; ++ia) {
          const double alpha = ca + step_a * ia / 3.0;
          const double e = pencil_energy(alpha, beta, bin);
          if (e > best_e) {
            best_e = e;
            best_a = alpha;
            best_b = beta;
          }
        }
      }
      step_a /= 3.0;
      step_b /= 3.0;
    }

    // Fine histogram of the winning pencil, smoothed with a [1 2 1] kernel.
    const double bin = p_.bin_frac * w;
    pencil_energy(best_a, best_b, bin);
    std::vector<double>& h = hist_.h;
    const int n = static_cast<int>(h.size());
    smooth_.assign(h.size(), 0.0);
    for (int i = 0; i < n; ++i)
      smooth_[i] =
          0.5 * h[i] + 0.25 * (i > 0 ? h[i - 1] : 0.0) + 0.25 * (i + 1 < n ? h[i + 1] : 0.0);

    const std::vector<double> teeth = comb_teeth(w);
    if (teeth.empty()) return;
    const double spacing_px = spacing_px_;

    // Plants assigned to each tooth, then the robust refit.
    const double beta = best_b, alpha = best_a;
    std::vector<RowPoint> pts;
    std::vector<RowLine> rows;
    for (double tooth : teeth) {
      pts.clear();
      double sum_w = 0.0, sum_wu = 0.0;
      for (const Vote& p : votes_) {
        const double ub = bottom_crossing(p, alpha, beta);
        if (std::abs(ub - tooth) > p_.tooth_frac * spacing_px) continue;
        pts.push_back({p.u, p.v, p.w});
        sum_w += p.w;
        sum_wu += p.w * ub;
      }
      if (static_cast<int>(pts.size()) < p_.min_support) continue;
      const double u_b = sum_wu / sum_w;
      // The pencil line through (u_b, bottom): u(v) = u_b + t(v) * (alpha + (beta - 1) u_b).
      const double du_dv_pencil = -(alpha + (beta - 1.0) * u_b) / (v_bottom - v_top);
      double a = u_b - du_dv_pencil * v_bottom, b = du_dv_pencil;

      if (p_.row_points == "runs") run_points(a, b, beta, spacing_px, height, pts);

      RowFitOptions fit_opt;
      fit_opt.inlier_threshold_px = std::max(2.0, 0.1 * spacing_px);
      fit_opt.min_inliers = p_.min_support;
      fit_opt.method = p_.row_fit == "huber" ? RowFitMethod::kHuber : RowFitMethod::kRansac;
      RowFit fit;
      if (p_.row_fit != "pencil") fit = fit_row_line(pts, fit_opt);
      int support = static_cast<int>(pts.size());
      double v_min = v_bottom;
      for (const RowPoint& q : pts) v_min = std::min(v_min, q.v_px);
      if (fit.ok) {
        const double dangle_deg =
            std::abs(std::atan(fit.b) - std::atan(du_dv_pencil)) * 180.0 / M_PI;
        const double dbottom = std::abs(fit.u_at(v_bottom) - u_b);
        if (dangle_deg <= p_.fit_max_angle_deg && dbottom <= p_.tooth_frac * spacing_px) {
          a = fit.a_px;
          b = fit.b;
          support = fit.inlier_count;
          v_min = fit.v_min_px;
        }
      }
      RowLine row;
      if (!clip_row(a, b, width, height, v_min, row)) continue;
      row.support = support;
      rows.push_back(row);
    }
    // Strongest rows first when there are too many, then left to right by bottom crossing.
    if (static_cast<int>(rows.size()) > p_.max_rows) {
      std::stable_sort(rows.begin(), rows.end(),
                       [](const RowLine& l, const RowLine& r) { return l.support > r.support; });
      rows.resize(static_cast<std::size_t>(p_.max_rows));
    }
    std::stable_sort(rows.begin(), rows.end(), [&](const RowLine& l, const RowLine& r) {
      return bottom_u(l, v_bottom) < bottom_u(r, v_bottom);
    });
    out.rows = rows;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double d = std::abs(bottom_u(rows[i], v_bottom) - 0.5 * (width - 1));
      if (d < best_d) {
        best_d = d;
        out.tracked_row = static_cast<int>(i);
      }
    }
  }

  // Points of one row from the mask's horizontal runs: the centre of every run no wider than
  // 0.6 local spacing whose centre lies within tooth_frac local spacing of the line
  // u = a + b v, weighted by its length. Denser than blob centres and unaffected by how
  // blobs merge along a row.
  void run_points(double a, double b, double beta, double spacing_px, int height,
                  std::vector<RowPoint>& pts) const {
    pts.clear();
    const double sc = veg_result_.scale, v_bottom = height - 1.0;
    const double v_roi = p_.roi_top_frac * height;
    for (const exg::Run& run : scratch_.runs) {
      const double v = (run.y + 0.5) * sc - 0.5;
      if (v < v_roi) continue;
      const double t = (v_bottom - v) / v_bottom;
      const double local_spacing = spacing_px * (1.0 - t * (1.0 - beta));
      const double length = (run.x1 - run.x0) * sc;
      if (length > 0.6 * local_spacing) continue;
      const double u = (0.5 * (run.x0 + run.x1 - 1) + 0.5) * sc - 0.5;
      if (std::abs(u - (a + b * v)) > p_.tooth_frac * local_spacing) continue;
      pts.push_back({u, v, length});
    }
  }

  static double bottom_u(const RowLine& r, double v_bottom) {
    if (std::abs(r.v1_px - r.v0_px) < 1e-9) return r.u0_px;
    return r.u0_px + (r.u1_px - r.u0_px) * (v_bottom - r.v0_px) / (r.v1_px - r.v0_px);
  }

  // Segment of u = a + b v from where it leaves the frame at the bottom (or a side) up to
  // v_top_px (the top-most plant), clipped to the frame. False when it misses the frame.
  static bool clip_row(double a, double b, int width, int height, double v_top_px, RowLine& row) {
    const double u_max = width - 1.0, v_max = height - 1.0;
    double v_lo = std::clamp(v_top_px, 0.0, v_max), v_hi = v_max;
    // Restrict v to where 0 <= u <= u_max.
    if (std::abs(b) > 1e-12) {
      double va = (0.0 - a) / b, vb = (u_max - a) / b;
      if (va > vb) std::swap(va, vb);
      v_lo = std::max(v_lo, va);
      v_hi = std::min(v_hi, vb);
    } else if (a < 0.0 || a > u_max) {
      return false;
    }
    if (v_hi - v_lo < 1.0) return false;
    row.v0_px = v_hi;
    row.u0_px = std::clamp(a + b * v_hi, 0.0, u_max);
    row.v1_px = v_lo;
    row.u1_px = std::clamp(a + b * v_lo, 0.0, u_max);
    return true;
  }

  // Teeth of the row comb in the smoothed histogram: bottom crossings of the rows.
  std::vector<double> comb_teeth(double w) {
    const std::vector<double>& h = smooth_;
    const int n = static_cast<int>(h.size());
    const double bin = hist_.bin;
    const int lag_min = std::max(2, static_cast<int>(std::floor(p_.min_spacing_frac * w / bin)));
    const int lag_max = std::min(n - 1, static_cast<int>(std::ceil(p_.max_spacing_frac * w / bin)));
    // Autocorrelation over the part of the histogram near the frame, on a copy smoothed at
    // half the smallest spacing: a wide or weedy row has several sub-peaks, which must not
    // pass for a fine row spacing.
    const int r0 = std::clamp(static_cast<int>((-0.5 * w - hist_.lo) / bin), 0, n - 1);
    const int r1 = std::clamp(static_cast<int>((1.5 * w - hist_.lo) / bin), r0, n - 1);
    const int m = r1 - r0 + 1;
    const int half_box = std::max(1, lag_min / 4);
    acf_input_.assign(static_cast<std::size_t>(m), 0.0);
    for (int i = 0; i < m; ++i) {
      double sum = 0.0;
      for (int j = std::max(0, i - half_box); j <= std::min(m - 1, i + half_box); ++j)
        sum += h[r0 + j];
      acf_input_[i] = sum;
    }
    const std::vector<double>& g = acf_input_;
    const double mean = std::accumulate(g.begin(), g.end(), 0.0) / std::max(1, m);
    std::vector<double> ac(static_cast<std::size_t>(std::max(lag_max + 1, 1)), 0.0);
    double ac0 = 0.0;
    for (int i = 0; i < m; ++i) ac0 += (g[i] - mean) * (g[i] - mean);
    int best_lag = -1;
    double best_ac = 0.0;
    for (int lag = lag_min; lag <= std::min(lag_max, m - 1); ++lag) {
      double s = 0.0;
      for (int i = 0; i + lag < m; ++i) s += (g[i] - mean) * (g[i + lag] - mean);
      ac[lag] = s;
      if (s > best_ac) {
        best_ac = s;
        best_lag = lag;
      }
    }
    std::vector<double> teeth;
    if (best_lag > 0 && best_ac > 0.15 * ac0) {
      // Prefer the fundamental: the smallest local maximum of the autocorrelation that reaches
      // 70 % of the best (the best can be a multiple of the spacing when rows are missing).
      for (int lag = lag_min + 1; lag < best_lag; ++lag) {
        if (ac[lag] >= 0.7 * best_ac && ac[lag] >= ac[lag - 1] && ac[lag] >= ac[lag + 1]) {
          best_lag = lag;
          break;
        }
      }
      // Refine the spacing to sub-bin precision (parabola through the peak).
      double lag = best_lag;
      if (best_lag > lag_min && best_lag < lag_max) {
        const double y0 = ac[best_lag - 1], y1 = ac[best_lag], y2 = ac[best_lag + 1];
        const double den = y0 - 2.0 * y1 + y2;
        if (den < 0.0) lag += 0.5 * (y0 - y2) / den;
      }
      spacing_px_ = lag * bin;
      // Walk the comb from the strongest peak inside the frame outwards, one spacing at a
      // time; each tooth snaps to the centre of mass within 0.3 spacing of where it is
      // expected, so a spacing that is a little off or a slight roll does not accumulate.
      auto mass_at = [&](double x, double reach, double& centre) {
        const int i0 = std::max(0, static_cast<int>(std::floor(x - reach)));
        const int i1 = std::min(n - 1, static_cast<int>(std::ceil(x + reach)));
        double m = 0.0, mx = 0.0;
        for (int i = i0; i <= i1; ++i) {
          m += h[i];
          mx += h[i] * i;
        }
        centre = m > 0.0 ? mx / m : x;
        return m;
      };
      const int in0 = std::max(0, static_cast<int>((0.0 - hist_.lo) / bin));
      const int in1 = std::min(n - 1, static_cast<int>((w - hist_.lo) / bin));
      int peak = in0;
      for (int i = in0; i <= in1; ++i)
        if (h[i] > h[peak]) peak = i;
      double start = peak;
      const double peak_mass = mass_at(peak, 0.25 * lag, start);
      if (peak_mass <= 0.0) return teeth;
      teeth.push_back(hist_.centre(0) + start * bin);
      for (int dir : {+1, -1}) {
        double prev = start;
        int gaps = 0;
        while (gaps < 2) {
          const double expected = prev + dir * lag;
          const double u_expected = hist_.centre(0) + expected * bin;
          if (u_expected < -0.5 * w || u_expected > 1.5 * w) break;
          double centre = expected;
          const double m = mass_at(expected, 0.4 * lag, centre);
          // A tooth needs a fair share of the strongest row's weight (else it is a gap).
          if (m >= 0.15 * peak_mass && std::abs(centre - expected) <= 0.4 * lag) {
            teeth.push_back(hist_.centre(0) + centre * bin);
            prev = centre;
            gaps = 0;
          } else {
            prev = expected;
            ++gaps;
          }
        }
      }
      std::sort(teeth.begin(), teeth.end());
    } else {
      // No periodic structure (one or two rows in view): the strongest peaks at least the
      // minimum spacing apart.
      spacing_px_ = p_.min_spacing_frac * w * 2.0;
      std::vector<int> order(static_cast<std::size_t>(n));
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return h[a] > h[b]; });
      const double peak = n > 0 ? h[order[0]] : 0.0;
      for (int i : order) {
        if (h[i] <= 0.3 * peak || static_cast<int>(teeth.size()) >= p_.max_rows) break;
        const double u_b = hist_.centre(i);
        bool near = false;
        for (double t : teeth) near = near || std::abs(t - u_b) < p_.min_spacing_frac * w;
        if (!near && u_b >= -0.5 * w && u_b <= 1.5 * w) teeth.push_back(u_b);
      }
    }
    return teeth;
  }

  exg::VegetationParams veg_;
  HoughParams p_;
  exg::VegetationScratch scratch_;
  exg::VegetationResult veg_result_;
  std::vector<Vote> votes_;
  Histogram hist_;
  std::vector<double> smooth_, acf_input_;
  double lo_ = 0.0, span_ = 1.0;
  double spacing_px_ = 1.0;
};

}  // namespace
}  // namespace cropnav::hough

CROPNAV_EXPORT_PLUGIN(detector, "hough", ::cropnav::hough::HoughDetector,
                      "multi-row Hough on a vanishing-point pencil with even row spacing")
