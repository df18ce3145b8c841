// The `hough` detector plugin: every crop row visible in the frame, as curves (or lines).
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
// 4. All rows are fitted at once as one lattice (lattice.hpp: shared vanishing point, even
//    spacing, a common bend) on the mask's run centres, started from the strongest few
//    pencils; the start whose fit puts the most run mass on its rows and the least between
//    them wins. Its rows are reported as the model's curves (row_shape). The older per-row
//    refit (the core's robust row fit on each tooth's points, kept when it agrees with the
//    pencil line) remains as a choice and as the fallback.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <utility>

#include "cropnav/core/plugin.hpp"
#include "cropnav/core/row_fit.hpp"
#include "cropnav/exg/vegetation.hpp"
#include "cropnav/hough/lattice.hpp"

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
  std::string row_fit = "lattice";  // lattice (joint model), ransac, huber, or pencil (no refit)
  double lattice_top_frac = 0.2;    // mask runs above this fraction of the height are not fitted
  double min_row_frac = 0.15;       // a lattice row needs this share of the strongest row's mass
  double bend_prior = 0.01;         // lattice: prior weight holding the rows straight
  double line_top_frac = 0.5;       // row_shape line: a lattice row's line fit below this
  std::string row_shape = "bend";   // lattice rows as lines, parabolas (bend) or cubics (s_bend)
  bool fill_rows = true;            // lattice: report the model's rows between supported ones
  int lattice_starts = 8;           // pencils (coarse local maxima) tried as lattice starts
  std::string row_points = "runs";  // refit on mask runs or on plant centres
  bool profile_fit = true;          // lattice: refit on the index profile over the whole height
  int profile_iterations = 4;  // profile points re-read from the refitted model at most this often
  double profile_min_spacing_px = 3.0;  // profile: image rows with a smaller spacing give none
  int profile_margin = 8;               // profile: index codes from (threshold - margin) count ...
  int profile_span = 32;                // ... up to (threshold - margin + span)
  bool profile_cubic = true;            // profile fit: the S (cubic) term of c(v) too
  double profile_bend_prior = 0.0;      // profile fit: prior weight holding the bend (and S) at 0
  double profile_to_frac = 1.0;         // profile points from the top down to this height fraction
  double profile_weight = 3.0;          // a profile point's weight, of a clean run's (runs join)
  bool profile_runs = true;             // profile fit: the mask runs below lattice_top_frac too
  bool profile_unwrap = true;           // profile fit: undo row slips by the unwrapped phase
  double unwrap_concentration = 0.3;    // unwrap: image rows with less phase agreement skipped
  int unwrap_smooth_rows = 0;           // unwrap: phase summed over this many rows each side
  bool profile_d_quad = true;           // profile fit: the spacing's curvature d2 too
  double profile_row_mean = 1.0;        // profile: levels raised by this share of the row's mean
  int profile_fit_iterations = 3;       // profile: reweighted least-squares steps per round
  double profile_spacing_prior = 0.05;  // profile: prior weight holding the spacing terms
  double bottom_blend_frac = 0.2;       // rows too: blended toward the bottom lattice
  double tracked_bottom_frac = 0.5;     // tracked row: crossings from a straight lattice fitted
                                        // on this bottom fraction of the height (0: the curves')
  double row_refine_prior = 1.0;        // rows: prior holding each row's own bend at the model's
  bool double_spacing_check = true;     // profile: try the lattice of every other row too
  double double_spacing_margin = 1.5;   // ... kept when its coherence is this many times more
  // Profile fits: a point's weight times 1 / (1 + (x / (centre_weight_frac W))^2), x its
  // distance from the centre column (0: off). The even-spacing model holds best near the
  // image centre (lens distortion compresses the outer rows), where the tracked row is.
  double centre_weight_frac = 0.0;
  std::string centre_weight_fits = "all";  // which profile fits: all, or bottom (step 5c only)
  double profile_stop_px = 0.0;  // profile rounds end once no row moved more than this (0: all)
  // Step 5f: a model whose coherence stays below this after the profile fit (nothing lies on
  // its rows) is compared with the other starts, the half spacing and a finer spacing search
  // (0: off).
  double rescue_coherence = 0.15;
  // Step 5c: the bottom part is halved while the model's rows leave its secant there by more
  // than this many spacings (0: off).
  double bottom_straight_max = 0.25;
  double rescue_spacing_frac = 0.5;  // 5f: the finer search's smallest spacing, of min_spacing_frac
  double rescue_margin = 1.5;  // 5f: a hypothesis replaces the model above this times its coherence
  int rescue_refits = 2;  // 5f: only the hypotheses most coherent before their refit are refitted

  template <class V>
  void visit(V& v) {
    v.field("roi_top_frac", roi_top_frac, Unit{""}, Range{0.0, 0.9},
            "plants above this fraction of the height do not vote");
    v.field("bin_frac", bin_frac, Unit{""}, Range{1e-3, 0.1},
            "accumulator bin of the bottom crossing, fraction of width");
    v.field("min_spacing_frac", min_spacing_frac, Unit{""}, Range{0.01, 1.0},
            "smallest row spacing at the bottom edge, fraction of width");
    v.field("max_spacing_frac", max_spacing_frac, Unit{""}, Range{0.01, 2.0},
            "largest row spacing at the bottom edge, fraction of width");
    v.field("min_beta", min_beta, Unit{""}, Range{0.0, 1.0},
            "pencil search: smallest top/bottom spacing ratio");
    v.field("max_beta", max_beta, Unit{""}, Range{0.0, 1.5},
            "pencil search: largest top/bottom spacing ratio");
    v.field("max_rows", max_rows, Unit{""}, Range{1, 64}, "most rows reported");
    v.field("min_support", min_support, Unit{""}, Range{1, 1000},
            "plants (lattice: runs) a row needs to be reported");
    v.field("tooth_frac", tooth_frac, Unit{""}, Range{0.05, 0.5},
            "points within this fraction of the spacing join a row");
    v.field("fit_max_angle_deg", fit_max_angle_deg, Unit{"deg"}, Range{0.0, 90.0},
            "robust refit kept only within this angle of the pencil");
    v.field("row_fit", row_fit, {"lattice", "ransac", "huber", "pencil"},
            "refit: joint lattice of all rows, per-row robust fit method, or the pencil line");
    v.field("lattice_top_frac", lattice_top_frac, Unit{""}, Range{0.0, 0.9},
            "lattice fit: mask runs above this fraction of the height are ignored");
    v.field("min_row_frac", min_row_frac, Unit{""}, Range{0.0, 1.0},
            "lattice: a row needs this share of the strongest row's mass");
    v.field("bend_prior", bend_prior, Unit{""}, Range{0.0, 1e6},
            "lattice: prior weight (of the data's) holding rows straight");
    v.field("lattice_starts", lattice_starts, Unit{""}, Range{1, 20},
            "lattice: pencils (strongest coarse maxima) tried as starts");
    v.field("line_top_frac", line_top_frac, Unit{""}, Range{0.0, 0.95},
            "lattice: a bent row is reported as its least-squares line from this fraction of "
            "the height down");
    v.field("row_shape", row_shape, {"line", "bend", "s_bend"},
            "lattice: rows reported as lines (least squares from line_top_frac down), or as "
            "the model's curve: a common bend, or a bend and an S");
    v.field("fill_rows", fill_rows,
            "lattice: also report the model's rows between two supported rows (a strip too wide "
            "to give points, a gap)");
    v.field("row_points", row_points, {"plants", "runs"},
            "points of the refit: plant centres, or mask run centres");
    v.field("profile_fit", profile_fit,
            "lattice: refit the model on the vegetation-index profile of every image row (the "
            "circular centroid of each row over one spacing), up to the horizon");
    v.field("profile_iterations", profile_iterations, Unit{""}, Range{1, 10},
            "profile fit: rounds of reading points from the model and refitting");
    v.field("profile_min_spacing_px", profile_min_spacing_px, Unit{"px"}, Range{2.0, 100.0},
            "profile fit: image rows where the spacing is below this give no points");
    v.field("profile_margin", profile_margin, Unit{"code"}, Range{-64, 128},
            "profile fit: the index counts from this many codes (ExG/2) below the threshold");
    v.field("profile_span", profile_span, Unit{"code"}, Range{1, 255},
            "profile fit: index codes above the lower level are clipped at this many");
    v.field("profile_cubic", profile_cubic,
            "profile fit: fit the common S (cubic) term of the rows too");
    v.field("profile_bend_prior", profile_bend_prior, Unit{""}, Range{0.0, 1e6},
            "profile fit: prior weight (of the data's) holding the bend and S at 0");
    v.field("profile_to_frac", profile_to_frac, Unit{""}, Range{0.0, 1.0},
            "profile fit: profile points from the top of the frame down to this fraction of "
            "the height");
    v.field("profile_weight", profile_weight, Unit{""}, Range{0.0, 100.0},
            "profile fit: weight of a profile point, of a run as long as its row's mass");
    v.field("profile_d_quad", profile_d_quad,
            "profile fit: a quadratic term in the row spacing d(v) too (the field is not flat)");
    v.field("profile_row_mean", profile_row_mean, Unit{""}, Range{0.0, 2.0},
            "profile fit: per image row, the index levels rise by this share of the row's "
            "mean above the lower level (merged rows near the horizon)");
    v.field("profile_fit_iterations", profile_fit_iterations, Unit{""}, Range{1, 20},
            "profile fit: reweighted least-squares steps per round");
    v.field("profile_spacing_prior", profile_spacing_prior, Unit{""}, Range{0.0, 1e6},
            "profile fit: prior weight (of the data's) holding the spacing at the round's start");
    v.field("bottom_blend_frac", bottom_blend_frac, Unit{""}, Range{0.0, 1.0},
            "rows: blended toward the bottom lattice (tracked_bottom_frac) up to this fraction "
            "of the height (0: the model's own curves)");
    v.field("tracked_bottom_frac", tracked_bottom_frac, Unit{""}, Range{0.0, 1.0},
            "tracked row: bottom crossings from a straight lattice refitted on the points of "
            "this bottom fraction of the height (0: the rows' own curves)");
    v.field("profile_unwrap", profile_unwrap,
            "profile fit: per image row the lattice's phase, unwrapped from the bottom up; a "
            "model that slipped by whole rows toward the top is moved back by it");
    v.field("unwrap_concentration", unwrap_concentration, Unit{""}, Range{0.0, 1.0},
            "profile unwrap: image rows whose points' phases agree less than this are skipped");
    v.field("unwrap_smooth_rows", unwrap_smooth_rows, Unit{"rows"}, Range{0, 50},
            "profile unwrap: phase vectors summed over this many image rows each side");
    v.field("row_refine_prior", row_refine_prior, Unit{""}, Range{0.0, 1e6},
            "rows: each row's own t^2 and t^3 terms on top of the model's, fitted on its profile "
            "points, held at 0 by this prior weight (of the row's data; 1e6: off)");
    v.field("double_spacing_check", double_spacing_check,
            "profile fit: also refit the lattice of every other row (twice the spacing, either "
            "parity) and keep it when the index lies more coherently on its rows");
    v.field("double_spacing_margin", double_spacing_margin, Unit{""}, Range{0.0, 100.0},
            "double spacing check: the wide lattice's coherence must exceed this many times the "
            "model's");
    v.field("centre_weight_frac", centre_weight_frac, Unit{""}, Range{0.0, 10.0},
            "profile fits: points weighted by 1 / (1 + (x / (this x width))^2), x the distance "
            "from the centre column (0: off)");
    v.field("centre_weight_fits", centre_weight_fits, {"all", "bottom"},
            "profile fits the centre weight applies to: every one, or the bottom lattice only");
    v.field("profile_stop_px", profile_stop_px, Unit{"px"}, Range{0.0, 100.0},
            "profile fit: the rounds end early once a round moved no row by more than this "
            "(0: always profile_iterations rounds)");
    v.field("profile_runs", profile_runs,
            "profile fit: fit the mask runs below lattice_top_frac together with the profile");
    v.field("rescue_coherence", rescue_coherence, Unit{""}, Range{0.0, 1.0},
            "wrong-lattice rescue: when the profile-fitted model's coherence is below this, the "
            "other starts, the half spacing and a finer spacing search are refitted too and the "
            "most coherent is kept (0: off)");
    v.field("bottom_straight_max", bottom_straight_max, Unit{""}, Range{0.0, 10.0},
            "bottom lattice: its part of the height is halved (down to 0.1) while the model's "
            "rows leave their secant there by more than this many spacings (0: off)");
    v.field("rescue_spacing_frac", rescue_spacing_frac, Unit{""}, Range{0.1, 1.0},
            "wrong-lattice rescue: the finer search's smallest spacing, of min_spacing_frac");
    v.field("rescue_refits", rescue_refits, Unit{""}, Range{1, 100},
            "wrong-lattice rescue: only this many hypotheses, the most coherent before their "
            "refit, are refitted on the profile");
    v.field("rescue_margin", rescue_margin, Unit{""}, Range{1.0, 100.0},
            "wrong-lattice rescue: a hypothesis replaces the model when its coherence exceeds "
            "this many times the model's");
  }
};

// Every parameter of the plugin: the shared segmentation's, then the row finder's (one flat
// namespace, as the names do not overlap).
struct HoughConfig {
  exg::VegetationParams vegetation;
  HoughParams hough;
  template <class V>
  void visit(V& v) {
    vegetation.visit(v);
    hough.visit(v);
  }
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
  double centre(int i) const { return lo + (i + 0.5) * bin; }
};

class HoughDetector final : public Detector {
 public:
  ParamSpecs parameters() const override { return specs_of(HoughConfig{}); }

  void configure(const ParamSet& params) override {
    const HoughConfig c = config_from<HoughConfig>(params);
    veg_ = c.vegetation;
    p_ = c.hough;
    if (p_.max_spacing_frac < p_.min_spacing_frac)
      throw std::invalid_argument("hough: max_spacing_frac must be >= min_spacing_frac");
    if (p_.max_beta < p_.min_beta)
      throw std::invalid_argument("hough: max_beta must be >= min_beta");
  }

  void detect(const ImageView& frame, const DetectOptions& options, Detections& out) override {
    out.clear();
    readings_used_ = 0;  // a new index image
    const cv::Mat image = exg::wrap_color_view(frame);
    exg::segment_vegetation(image, veg_, scratch_, veg_result_, frame.format);
    out.plants = veg_result_.plants;
    if (options.want_mask && !frame.empty())
      exg::export_mask(veg_result_.mask, frame.width, frame.height, out);
    veg_width_ = frame.width;
    if (!image.empty() && frame.height >= 8 && frame.width >= 8)
      find_rows(frame.width, frame.height, out);
  }

 private:
  // Bottom crossing of the pencil (alpha, beta) line through a vote.
  static double bottom_crossing(const Vote& p, double alpha, double beta) {
    return (p.u - p.t * alpha) / (1.0 - p.t * (1.0 - beta));
  }

  // Sharpness (sum of squared bins) of the pencil's bottom-crossing histogram. Only the bins
  // the votes touch are summed and cleared, so a search step costs O(votes), not O(bins).
  // The bin position of a vote, (bottom_crossing - lo) / bin - 0.5, is linear in alpha for a
  // given beta and bin: a - alpha b, with a and b per vote computed once per (beta, bin) (the
  // searches step alpha inside beta), so a step has no division.
  double pencil_energy(double alpha, double beta, double bin) {
    const int n = static_cast<int>(std::ceil(span_ / bin));
    if (static_cast<int>(sparse_.size()) < n) sparse_.assign(static_cast<std::size_t>(n), 0.0);
    if (!(beta == linear_beta_ && bin == linear_bin_)) {
      linear_beta_ = beta;
      linear_bin_ = bin;
      linear_.resize(votes_.size());
      for (std::size_t j = 0; j < votes_.size(); ++j) {
        const Vote& p = votes_[j];
        const double s = 1.0 / ((1.0 - p.t * (1.0 - beta)) * bin);
        linear_[j] = {p.u * s - (lo_ / bin + 0.5), p.t * s};
      }
    }
    // touched_ holds a slot per vote (no growth checks in the loop); `count` are used.
    if (touched_.size() < votes_.size()) touched_.resize(votes_.size());
    int* touched = touched_.data();
    double* bins = sparse_.data();
    std::size_t count = 0;
    const double top = n - 1.0;
    for (std::size_t j = 0; j < votes_.size(); ++j) {
      const double x = linear_[j].first - alpha * linear_[j].second;
      if (!(x >= 0.0) || x >= top) continue;
      const int i = static_cast<int>(x);
      const double f = x - i, w = votes_[j].w;
      bins[i] += w * (1.0 - f);
      bins[i + 1] += w * f;
      touched[count++] = i;
    }
    double e = 0.0;
    for (std::size_t q = 0; q < count; ++q) {
      const int i = touched[q];
      e += bins[i] * bins[i] + bins[i + 1] * bins[i + 1];
      bins[i] = bins[i + 1] = 0.0;
    }
    return e;
  }

  // The full histogram of a pencil (for the comb).
  void pencil_histogram(double alpha, double beta, double bin) {
    hist_.reset(lo_, bin, static_cast<int>(std::ceil(span_ / bin)));
    for (const Vote& p : votes_) hist_.add(bottom_crossing(p, alpha, beta), p.w);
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
    linear_beta_ = linear_bin_ = std::numeric_limits<double>::quiet_NaN();  // new votes
    lo_ = -3.0 * w;
    span_ = 7.0 * w;

    // Coarse search of the pencil. alpha in [-w, 2w] covers any vanishing point whose pencil
    // can hold a row crossing the bottom edge inside the frame.
    const int na = 31, nb = 21;
    grid_.assign(static_cast<std::size_t>(na * nb), 0.0);
    for (int ib = 0; ib < nb; ++ib) {
      const double beta = p_.min_beta + (p_.max_beta - p_.min_beta) * ib / (nb - 1);
      for (int ia = 0; ia < na; ++ia) {
        const double alpha = -w + 3.0 * w * ia / (na - 1);
        grid_[ib * na + ia] = pencil_energy(alpha, beta, w / 32.0);
      }
    }
    // Starts: the local maxima of the coarse grid (8 neighbours), strongest first.
    std::vector<std::pair<double, int>> maxima;
    for (int ib = 0; ib < nb; ++ib)
      for (int ia = 0; ia < na; ++ia) {
        const double e = grid_[ib * na + ia];
        bool is_max = e > 0.0;
        for (int db = -1; db <= 1 && is_max; ++db)
          for (int da = -1; da <= 1 && is_max; ++da) {
            const int jb = ib + db, ja = ia + da;
            if ((db || da) && jb >= 0 && jb < nb && ja >= 0 && ja < na) {
              const double f = grid_[jb * na + ja];
              // Plateaus: only the first cell in scan order counts.
              is_max = f < e || (f == e && jb * na + ja > ib * na + ia);
            }
          }
        if (is_max) maxima.emplace_back(e, ib * na + ia);
      }
    if (maxima.empty()) return;
    std::stable_sort(maxima.begin(), maxima.end(),
                     [](const auto& l, const auto& r) { return l.first > r.first; });
    const int starts = p_.row_fit == "lattice" ? p_.lattice_starts : 1;
    if (static_cast<int>(maxima.size()) > starts) maxima.resize(static_cast<std::size_t>(starts));

    score_points_.clear();
    start_pencils_.clear();
    start_models_.clear();
    spacing_floor_frac_ = p_.min_spacing_frac;
    bool have_lattice = false;
    double best_score = -std::numeric_limits<double>::infinity();
    Lattice best_model;
    double best_a = 0.0, best_b = 0.0, best_spacing = 0.0;
    std::vector<double> best_teeth;
    for (const auto& [energy, cell] : maxima) {
      double alpha = -w + 3.0 * w * (cell % na) / (na - 1);
      double beta = p_.min_beta + (p_.max_beta - p_.min_beta) * (cell / na) / (nb - 1);
      refine_pencil(w, alpha, beta);
      start_pencils_.emplace_back(alpha, beta);
      const std::vector<double> teeth = fine_teeth(w, alpha, beta);
      if (teeth.empty()) continue;
      if (p_.row_fit != "lattice") {
        best_a = alpha;
        best_b = beta;
        best_teeth = teeth;
        best_spacing = spacing_px_;
        break;
      }
      Lattice model;
      double score = 0.0;
      if (!fit_lattice_start(alpha, beta, teeth, spacing_px_, height, model, score)) continue;
      start_models_.push_back(model);
      if (best_teeth.empty()) {  // the strongest pencil: the per-row fallback uses it
        best_a = alpha;
        best_b = beta;
        best_teeth = teeth;
        best_spacing = spacing_px_;
      }
      if (score > best_score) {
        best_score = score;
        best_model = model;
        have_lattice = true;
      }
    }
    if (have_lattice && lattice_rows(best_model, width, height, out)) return;
    if (best_teeth.empty()) return;
    const std::vector<double>& teeth = best_teeth;
    const double spacing_px = best_spacing;
    const double beta = best_b, alpha = best_a;

    // Plants assigned to each tooth, then the robust refit.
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
    publish_rows(rows, v_bottom, width, out);
  }

  // Keeps the strongest max_rows rows, orders them left to right by their bottom crossing and
  // marks the tracked one. crossings (empty, or one per row): the bottom crossings the
  // tracked-row rule uses in place of the rows' own.
  void publish_rows(std::vector<RowLine>& rows, double v_bottom, int width, Detections& out,
                    std::vector<double> crossings = {}) const {
    if (crossings.size() != rows.size()) {
      crossings.clear();
      for (const RowLine& r : rows) crossings.push_back(bottom_u(r, v_bottom));
    }
    std::vector<std::size_t> order(rows.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (static_cast<int>(rows.size()) > p_.max_rows) {
      std::stable_sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) {
        return rows[l].support > rows[r].support;
      });
      order.resize(static_cast<std::size_t>(p_.max_rows));
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) {
      return bottom_u(rows[l], v_bottom) < bottom_u(rows[r], v_bottom);
    });
    out.rows.clear();
    std::vector<double> u_bottom;
    for (std::size_t i : order) {
      out.rows.push_back(rows[i]);
      u_bottom.push_back(crossings[i]);
    }
    out.tracked_row = tracked_row(u_bottom, width);
  }

  // The tracked-row rule (the same as cropnav_tools' tracked_by_bottom_crossing, which scores
  // it): the row crossing the bottom image row nearest the centre; when the second nearest is
  // as near up to 10 % of their distance apart, the left one.
  static int tracked_row(const std::vector<double>& u_bottom, int width) {
    const double centre = 0.5 * (width - 1);
    int best = -1, second = -1;
    auto dist = [&](int i) { return std::abs(u_bottom[i] - centre); };
    for (int i = 0; i < static_cast<int>(u_bottom.size()); ++i) {
      if (best < 0 || dist(i) < dist(best)) {
        second = best;
        best = i;
      } else if (second < 0 || dist(i) < dist(second)) {
        second = i;
      }
    }
    if (second < 0) return best;
    const double gap = std::abs(u_bottom[best] - u_bottom[second]);
    if (dist(second) - dist(best) < 0.1 * gap && u_bottom[second] < u_bottom[best]) return second;
    return best;
  }

  // Least-squares line u = a + b v through row k of the model over the image rows
  // [v_from, v_to], sampled at every row.
  static void line_of_row(const Lattice& model, int k, double v_from, double v_to, double& a,
                          double& b) {
    double s = 0, sv = 0, svv = 0, su = 0, svu = 0;
    for (double v = std::floor(v_from); v <= v_to; v += 1.0) {
      const double u = model.u(k, v);
      s += 1;
      sv += v;
      svv += v * v;
      su += u;
      svu += v * u;
    }
    const double den = s * svv - sv * sv;
    b = den > 0 ? (s * svu - sv * su) / den : 0.0;
    a = s > 0 ? (su - b * sv) / s : model.u(k, v_to);
  }

  // All rows from the joint lattice model (lattice.hpp), started from the pencil and the comb
  // and fitted on the mask's run centres. False when the fit fails (the caller falls back to
  // the per-row refit).
  // Coarse-to-fine refinement of a pencil (3 levels of 7 x 7 around it).
  void refine_pencil(double w, double& best_a, double& best_b) {
    double step_a = 3.0 * w / 30.0, step_b = (p_.max_beta - p_.min_beta) / 20.0;
    for (int level = 0; level < 3; ++level) {
      const double bin = std::max(p_.bin_frac * w, w / (32.0 * std::pow(2.0, level + 1)));
      const double ca = best_a, cb = best_b;
      double best_e = -1.0;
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
  }

  // The comb teeth of a pencil on its fine histogram, smoothed with a [1 2 1] kernel; sets
  // spacing_px_.
  std::vector<double> fine_teeth(double w, double alpha, double beta) {
    pencil_histogram(alpha, beta, p_.bin_frac * w);
    const std::vector<double>& h = hist_.h;
    const int n = static_cast<int>(h.size());
    smooth_.assign(h.size(), 0.0);
    for (int i = 0; i < n; ++i)
      smooth_[i] =
          0.5 * h[i] + 0.25 * (i > 0 ? h[i - 1] : 0.0) + 0.25 * (i + 1 < n ? h[i + 1] : 0.0);
    return comb_teeth(w);
  }

  // The joint lattice model (lattice.hpp) from one pencil and its comb, fitted on the mask's
  // run centres, and its score: the run mass on the rows minus the mass half-way between
  // them (both biweight-weighted), so a pencil that cuts across the rows scores low. Fills
  // lattice_points_ and row_of_ for the model. False when the fit fails.
  bool fit_lattice_start(double alpha, double beta, const std::vector<double>& teeth,
                         double spacing_px, int height, Lattice& model, double& score) {
    const double v_bottom = height - 1.0, centre = 0.5 * (veg_width_ - 1);
    double u_ref = teeth.front();
    for (double t : teeth)
      if (std::abs(t - centre) < std::abs(u_ref - centre)) u_ref = t;
    model = Lattice{};
    model.v_bottom_px = v_bottom;
    model.c0 = u_ref;
    model.c1 = alpha + (beta - 1.0) * u_ref;
    model.d0 = spacing_px;
    model.d1 = (beta - 1.0) * spacing_px;
    // Starts are fitted and scored on about 120 mask rows; the winner is refitted on all.
    const int row_step = std::max(1, scratch_.mask.rows / 120);
    lattice_points(model, height, row_step, lattice_points_);
    // Every start is scored on the same points: those of the first (strongest) start.
    if (score_points_.empty()) score_points_ = lattice_points_;
    LatticeFitOptions fit_options;
    fit_options.inlier_frac = p_.tooth_frac;
    fit_options.bend_prior = p_.bend_prior;
    fit_options.s_bend = p_.row_shape == "s_bend";
    if (!fit_lattice(lattice_points_, model, fit_options)) return false;
    // A spacing outside the searched range is not a row lattice.
    const double w = veg_width_;
    if (model.d0 < 0.5 * spacing_floor_frac_ * w || model.d0 > 1.5 * p_.max_spacing_frac * w)
      return false;
    score = 0.0;
    auto biweight = [](double z) { return std::abs(z) < 1.0 ? (1 - z * z) * (1 - z * z) : 0.0; };
    for (const LatticePoint& p : score_points_) {
      if (!(model.d_at(p.v_px) > 2.0)) continue;
      double r = 0.0;
      model.nearest(p.u_px, p.v_px, r);
      score += p.weight * (biweight(r / 0.2) - biweight((std::abs(r) - 0.5) / 0.2));
    }
    return true;
  }

  // Run centres below lattice_top_frac no wider than 0.6 of the model's local spacing (wider
  // runs are merged rows), weighted by their length.
  // row_step > 1 takes every row_step-th mask row only (the cheap fit of the starts).
  void lattice_points(const Lattice& model, int height, int row_step,
                      std::vector<LatticePoint>& pts) const {
    pts.clear();
    const double sc = veg_result_.scale, v_roi = p_.lattice_top_frac * height;
    for (const exg::Run& run : scratch_.runs) {
      if (run.y % row_step != 0) continue;
      const double v = (run.y + 0.5) * sc - 0.5;
      if (v < v_roi) continue;
      const double length = (run.x1 - run.x0) * sc;
      const double d = model.d_at(v);
      if (!(d > 2.0) || length > 0.6 * d) continue;
      const double u = (0.5 * (run.x0 + run.x1 - 1) + 0.5) * sc - 0.5;
      pts.push_back({u, v, length});
    }
  }

  // All rows of a fitted lattice model: every row with enough mass of run points within
  // tooth_frac of it, as its line. False when no row qualifies.
  bool lattice_rows(Lattice model, int width, int height, Detections& out) {
    const double v_bottom = height - 1.0;
    lattice_points(model, height, 1, lattice_points_);
    LatticeFitOptions fit_options;
    fit_options.inlier_frac = p_.tooth_frac;
    fit_options.bend_prior = p_.bend_prior;
    fit_options.s_bend = p_.row_shape == "s_bend";
    fit_options.iterations = 2;
    fit_lattice(lattice_points_, model, fit_options);  // keeps the start's model if it fails
    if (p_.profile_fit) {
      refit_on_profile(model, height);
      if (p_.double_spacing_check) check_double_spacing(model, height);
      if (p_.rescue_coherence > 0.0) rescue_lattice(model, width, height);
    }
    lattice_points(model, height, 1, lattice_points_);
    row_of_.assign(lattice_points_.size(), INT_MIN);
    for (std::size_t i = 0; i < lattice_points_.size(); ++i) {
      double r = 0.0;
      const int k = model.nearest(lattice_points_[i].u_px, lattice_points_[i].v_px, r);
      if (std::abs(r) <= p_.tooth_frac) row_of_[i] = k;
    }
    // Mass, count and top-most point of each row.
    struct RowMass {
      double mass = 0.0, v_top = 1e30;
      int count = 0;
    };
    std::map<int, RowMass> mass;
    for (std::size_t i = 0; i < lattice_points_.size(); ++i) {
      if (row_of_[i] == INT_MIN) continue;
      RowMass& m = mass[row_of_[i]];
      m.mass += lattice_points_[i].weight;
      m.v_top = std::min(m.v_top, lattice_points_[i].v_px);
      ++m.count;
    }
    double strongest = 0.0;
    for (const auto& [k, m] : mass) strongest = std::max(strongest, m.mass);
    // Rows with support, and (fill_rows) the lattice's rows between them: a row whose
    // vegetation is one wide strip (dense canopy: runs wider than 0.6 spacing are not points)
    // or a gap is still where its neighbours say.
    std::map<int, RowMass> kept;
    for (const auto& [k, m] : mass)
      if (m.count >= p_.min_support && m.mass >= p_.min_row_frac * strongest) kept[k] = m;
    if (p_.fill_rows && kept.size() >= 2) {
      const int k_first = kept.begin()->first, k_last = kept.rbegin()->first;
      for (int k = k_first + 1; k < k_last; ++k) {
        if (kept.count(k)) continue;
        RowMass m = mass.count(k) ? mass[k] : RowMass{};
        // Up to the lower of its neighbours' top-most points.
        m.v_top = std::max(std::prev(kept.upper_bound(k))->second.v_top,
                           kept.lower_bound(k)->second.v_top);
        kept[k] = m;
      }
    }
    Lattice local;
    const bool have_local = p_.tracked_bottom_frac > 0.0 && bottom_lattice(model, height, local);
    if (have_local && p_.bottom_blend_frac > 0.0) blend_bottom(local, height, model);
    const bool refine = p_.profile_fit && p_.row_refine_prior < 1e6 && p_.row_shape != "line";
    refine_points_.clear();
    if (refine) {
      ProfileOptions po;
      LatticeFitOptions fo;
      if (profile_options(po, fo))
        read_profile_points(model, height, po, -1e30, p_.profile_to_frac * height, refine_points_);
      // Each point's row, once (refine_row takes one row's points).
      refine_row_of_.resize(refine_points_.size());
      for (std::size_t i = 0; i < refine_points_.size(); ++i) {
        double r = 0.0;
        const LatticePoint& q = refine_points_[i];
        refine_row_of_[i] =
            model.d_at(q.v_px) > 2.0 && q.weight > 0.0 ? model.nearest(q.u_px, q.v_px, r) : INT_MIN;
      }
    }
    std::vector<RowLine> rows;
    std::vector<int> row_k;
    for (const auto& [k, m] : kept) {
      RowLine row;
      if (refine) {
        // The row's own deviation from the lattice (zero value and slope at the bottom: the
        // bottom crossings stay the bottom lattice's).
        row_points_.clear();
        for (std::size_t i = 0; i < refine_points_.size(); ++i)
          if (refine_row_of_[i] == k) row_points_.push_back(refine_points_[i]);
        Lattice own = model;
        refine_row(model, k, row_points_, own);
        if (!clip_curve(own, k, width, height, m.v_top, row)) continue;
      } else if (p_.row_shape == "line") {
        // The least-squares line of the (possibly bent) row from line_top_frac of the height
        // down to the bottom.
        double a = 0.0, b = 0.0;
        line_of_row(model, k, p_.line_top_frac * height, v_bottom, a, b);
        if (!clip_row(a, b, width, height, m.v_top, row)) continue;
      } else if (!clip_curve(model, k, width, height, m.v_top, row)) {
        continue;
      }
      row.support = m.count;
      rows.push_back(row);
      row_k.push_back(k);
    }
    if (rows.empty()) return false;
    std::vector<double> crossings;
    if (have_local)
      for (int k : row_k) crossings.push_back(local.u(k, v_bottom));
    publish_rows(rows, v_bottom, width, out, crossings);
    return true;
  }

  // Row k's own t^2 and t^3 terms (px) on top of `model`, by reweighted least squares (Tukey,
  // 0.2 spacing) on `pts`, the points nearest row k, residuals in spacings, held toward 0 by
  // row_refine_prior. No constant or t term: the row's bottom crossing and its slope there
  // stay the lattice's (a t term too was no better on development). `own` is `model` with
  // them added to c, so own.u(k, v) is row k's curve.
  void refine_row(const Lattice& model, int k, const std::vector<LatticePoint>& pts,
                  Lattice& own) const {
    double a2 = 0.0, a3 = 0.0;
    for (int it = 0; it < 3; ++it) {
      double s22 = 0, s23 = 0, s33 = 0, b2 = 0, b3 = 0, total = 0;
      for (const LatticePoint& p : pts) {
        const double d = model.d_at(p.v_px);
        const double t = model.t(p.v_px), t2 = t * t, t3 = t2 * t;
        const double target = p.u_px - model.u(k, p.v_px);
        const double z = (target - a2 * t2 - a3 * t3) / (0.2 * d);
        if (std::abs(z) >= 1.0) continue;
        const double bw = (1.0 - z * z) * (1.0 - z * z);
        const double w = p.weight * bw / (d * d);
        s22 += w * t2 * t2;
        s23 += w * t2 * t3;
        s33 += w * t3 * t3;
        b2 += w * t2 * target;
        b3 += w * t3 * target;
        total += p.weight * bw;
      }
      if (!(total > 0.0)) break;
      // The ridge, relative to the row's data (in spacings of the bottom row).
      const double lam = p_.row_refine_prior * total / (model.d0 * model.d0);
      const double m22 = s22 + lam, m33 = s33 + lam, det = m22 * m33 - s23 * s23;
      if (!(std::abs(det) > 1e-18)) break;
      const double n2 = (b2 * m33 - b3 * s23) / det, n3 = (m22 * b3 - s23 * b2) / det;
      if (!std::isfinite(n2) || !std::isfinite(n3)) break;
      a2 = n2;
      a3 = n3;
    }
    own = model;
    own.c2 += a2;
    own.c3 += a3;
  }

  // Refits the model on the vegetation-index profile (lattice.hpp, profile_points) over every
  // image row where the spacing is a few pixels or more: the runs merge near the horizon, the
  // index's modulation at the row frequency does not. Keeps the model when a fit fails.
  void refit_on_profile(Lattice& model, int height) {
    ProfileOptions po;
    LatticeFitOptions fo;
    if (!profile_options(po, fo)) return;
    const double v_to = p_.profile_to_frac * height;
    const bool centre_all = p_.centre_weight_fits == "all";
    for (int it = 0; it < p_.profile_iterations; ++it) {
      read_profile_points(model, height, po, -1e30, v_to, profile_points_, centre_all);
      Lattice unwrapped = model;
      UnwrapOptions uo;
      uo.min_concentration = p_.unwrap_concentration;
      uo.smooth_rows = p_.unwrap_smooth_rows;
      uo.cubic = fo.s_bend;
      const bool slipped =
          p_.profile_unwrap && unwrap_lattice_phase(profile_points_, unwrapped, uo);
      Lattice next = model;
      const bool fitted = fit_lattice(profile_points_, next, fo);
      if (slipped) {
        // The unwrapped model, fitted on the points read around its own rows, replaces the
        // plain fit only when the index lies more in phase with its rows.
        read_profile_points(unwrapped, height, po, -1e30, v_to, profile_points_, centre_all);
        if (fit_lattice(profile_points_, unwrapped, fo) &&
            (!fitted || in_phase(unwrapped, height, po, v_to) > in_phase(next, height, po, v_to))) {
          model = unwrapped;
          continue;
        }
      }
      if (!fitted) break;
      const bool settled =
          p_.profile_stop_px > 0.0 && moved_px(model, next, height) <= p_.profile_stop_px;
      model = next;
      if (settled) break;
    }
  }

  // The most any of the nearest rows (k = -2..2 around the centre) moved from `a` to `b`, over
  // a few image rows from the bottom up to where the spacing gets small.
  double moved_px(const Lattice& a, const Lattice& b, int height) const {
    double worst = 0.0;
    for (int i = 0; i <= 8; ++i) {
      const double v = (height - 1.0) * (1.0 - i / 8.0);
      if (!(a.d_at(v) >= p_.profile_min_spacing_px)) break;
      const double dc = std::abs(a.c_at(v) - b.c_at(v)), dd = std::abs(a.d_at(v) - b.d_at(v));
      worst = std::max(worst, dc + 2.0 * dd);
    }
    return worst;
  }

  // A lattice at half the rows' spacing (weedy or vegetated inter-rows read as rows, twin
  // rows) puts every other row on soil or weeds; its profile fit cannot see that, as each
  // window is read at the model's own spacing. So the lattice of every other row (twice the
  // spacing, rows 2j and 2j + 1 as row j) is refitted too, and replaces the model when the
  // index lies more coherently on its rows (profile_coherence: near 0 for a lattice of twice
  // the true spacing, so a right model is not doubled).
  void check_double_spacing(Lattice& model, int height) {
    ProfileOptions po;
    LatticeFitOptions fo;
    if (!profile_options(po, fo)) return;
    auto coherence = [&](const Lattice& m) { return profile_reading(m, po, true).coherence; };
    const double own = coherence(model);
    double best = std::max(0.0, own) * p_.double_spacing_margin;
    Lattice chosen = model;
    bool changed = false;
    for (int parity : {0, 1}) {
      Lattice wide = model;
      wide.c0 += parity * model.d0;
      wide.c1 += parity * model.d1;
      wide.c2 += parity * model.d2;
      wide.d0 *= 2.0;
      wide.d1 *= 2.0;
      wide.d2 *= 2.0;
      if (wide.d0 > 1.5 * p_.max_spacing_frac * veg_width_) continue;
      // Refitted (the costly part) only when it already beats the model as it stands (the
      // margin applies after the refit).
      if (!(coherence(wide) > own)) continue;
      refit_on_profile(wide, height);
      const double score = coherence(wide);
      if (score > best) {
        best = score;
        chosen = wide;
        changed = true;
      }
    }
    if (changed) model = chosen;
  }

  // Step 5f. A lattice on which almost none of the index lies (CRBD `174`: thin seedling rows
  // at 0.07 of the width, below the comb's smallest spacing, so every start is a wrong
  // lattice, coherence 0.02) is compared with other hypotheses, each refitted on the profile
  // (and its twice-spacing check) and scored by its coherence: the other starts' run fits,
  // the model at half its spacing, and the starts' combs searched down to
  // rescue_spacing_frac x min_spacing_frac. The most coherent replaces the model when it
  // beats rescue_margin times the model's coherence. Only frames whose model is below
  // rescue_coherence pay for it (a right lattice is well above).
  void rescue_lattice(Lattice& model, int width, int height) {
    ProfileOptions po;
    LatticeFitOptions fo;
    if (!profile_options(po, fo)) return;
    auto coherence = [&](const Lattice& m) { return profile_reading(m, po, true).coherence; };
    const double own = coherence(model);
    if (!(own < p_.rescue_coherence)) return;
    std::vector<Lattice> hypotheses = start_models_;
    Lattice half = model;
    half.d0 *= 0.5;
    half.d1 *= 0.5;
    half.d2 *= 0.5;
    hypotheses.push_back(half);
    const double w = width;
    spacing_floor_frac_ = p_.rescue_spacing_frac * p_.min_spacing_frac;
    for (const auto& [alpha, beta] : start_pencils_) {
      const std::vector<double> teeth = fine_teeth(w, alpha, beta);
      Lattice start;
      double score = 0.0;
      if (!teeth.empty() &&
          fit_lattice_start(alpha, beta, teeth, spacing_px_, height, start, score))
        hypotheses.push_back(start);
    }
    spacing_floor_frac_ = p_.min_spacing_frac;
    // The profile refits cost most: only the rescue_refits hypotheses most coherent as they
    // stand are refitted.
    std::vector<std::pair<double, std::size_t>> ranked;
    for (std::size_t i = 0; i < hypotheses.size(); ++i)
      if (hypotheses[i].d0 >= 0.5 * p_.rescue_spacing_frac * p_.min_spacing_frac * w)
        ranked.emplace_back(coherence(hypotheses[i]), i);
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& l, const auto& r) { return l.first > r.first; });
    if (static_cast<int>(ranked.size()) > p_.rescue_refits)
      ranked.resize(static_cast<std::size_t>(p_.rescue_refits));
    double best = std::max(0.0, own) * p_.rescue_margin;
    for (const auto& entry : ranked) {
      Lattice h = hypotheses[entry.second];
      refit_on_profile(h, height);
      if (p_.double_spacing_check) check_double_spacing(h, height);
      const double score = coherence(h);
      if (score > best) {
        best = score;
        model = h;
      }
    }
  }

  // How well the index lies on the model's rows: the weighted sum of cos(2 pi r) over the
  // model's profile points and runs, r the residual in spacings.
  double in_phase(const Lattice& model, int height, const ProfileOptions& po, double v_to) {
    read_profile_points(model, height, po, -1e30, v_to, phase_points_);
    double score = 0.0;
    for (const LatticePoint& q : phase_points_) {
      double r = 0.0;
      model.nearest(q.u_px, q.v_px, r);
      score += q.weight * std::cos(2.0 * M_PI * r);
    }
    return score;
  }

  // The model's tangent lattice at the bottom (straight rows, linear spacing) refitted on the
  // profile points and runs of the bottom tracked_bottom_frac of the height only: the
  // crossings there are not pulled by the far rows the cubic also has to follow. False (local
  // unset) when the fit fails.
  bool bottom_lattice(const Lattice& model, int height, Lattice& local) {
    // The part must be straight enough for a straight lattice: where the model's rows leave
    // its secant there by more than bottom_straight_max spacings (thin rows in a strong S,
    // CRBD `174`: 0.6 over the bottom half), the straight fit settles between the rows and
    // the renumbering below rounds the wrong way, so the part is halved until they do not.
    double frac = p_.tracked_bottom_frac, v_from = (1.0 - frac) * height;
    // Start: the model's secant lattice over the bottom part (least-squares straight c and
    // linear d through its curves there). Its tangent at the bottom row alone can be a whole
    // spacing off at the top of that part when the rows curve strongly (an S), and the fit
    // then numbers the rows one off.
    local = secant_lattice(model, v_from, height - 1.0);
    while (p_.bottom_straight_max > 0.0 && frac > 0.1 &&
           secant_deviation(model, local, v_from, height - 1.0) > p_.bottom_straight_max) {
      frac *= 0.5;
      v_from = (1.0 - frac) * height;
      local = secant_lattice(model, v_from, height - 1.0);
    }
    ProfileOptions po;
    LatticeFitOptions fo;
    if (!profile_options(po, fo)) return false;
    po.v_min_px = v_from;  // frame px, as profile_points compares it
    fo.s_bend = fo.d_quad = false;
    fo.bend_prior = 1e6;  // straight: c2 stays 0
    read_profile_points(model, height, po, v_from, 1e30, profile_points_, true);
    if (!fit_lattice(profile_points_, local, fo)) return false;
    // Row k of the local lattice must be row k of the model at the bottom (the crossings are
    // looked up by k): renumber by whole spacings if the fit moved it.
    const double v_bottom = height - 1.0;
    const double shift = std::round((model.c_at(v_bottom) - local.c_at(v_bottom)) / local.d0);
    local.c0 += shift * local.d0;
    local.c1 += shift * local.d1;
    return true;
  }

  // The most the common row c(v) of `model` leaves that of `line` over the image rows
  // v_from..v_to, in the model's spacings.
  static double secant_deviation(const Lattice& model, const Lattice& line, double v_from,
                                 double v_to) {
    double worst = 0.0;
    for (double v = std::ceil(v_from); v <= v_to; v += 1.0)
      worst = std::max(worst, std::abs(line.c_at(v) - model.c_at(v)) / model.d_at(v));
    return worst;
  }

  // The straight lattice (c linear, d linear in t) nearest `model` in least squares over the
  // image rows v_from..v_to.
  static Lattice secant_lattice(const Lattice& model, double v_from, double v_to) {
    Lattice line = model;
    line.c2 = line.c3 = line.d2 = 0.0;
    double s = 0, st = 0, stt = 0, sc = 0, stc = 0, sd = 0, std_ = 0;
    for (double v = std::ceil(v_from); v <= v_to; v += 1.0) {
      const double t = model.t(v), c = model.c_at(v), d = model.d_at(v);
      s += 1;
      st += t;
      stt += t * t;
      sc += c;
      stc += t * c;
      sd += d;
      std_ += t * d;
    }
    const double den = s * stt - st * st;
    if (!(s >= 2) || !(std::abs(den) > 1e-12)) return line;
    line.c1 = (s * stc - st * sc) / den;
    line.c0 = (sc - line.c1 * st) / s;
    line.d1 = (s * std_ - st * sd) / den;
    line.d0 = (sd - line.d1 * st) / s;
    return line;
  }

  // The model moved toward `local` near the bottom: c(v) and d(v) blended with weight
  // w(t) = max(0, 1 - t / bottom_blend_frac) (1 at the bottom, 0 from the fraction up), and
  // refitted as a cubic c and quadratic d by least squares over every image row.
  void blend_bottom(const Lattice& local, int height, Lattice& model) const {
    std::array<std::array<double, 4>, 4> ac{};
    std::array<double, 4> bc{}, bd{};
    std::array<std::array<double, 4>, 4> ad{};
    for (int y = 0; y < height; ++y) {
      const double v = y, t = model.t(v);
      const double wb = std::max(0.0, 1.0 - t / p_.bottom_blend_frac);
      const double c = (1.0 - wb) * model.c_at(v) + wb * local.c_at(v);
      const double d = (1.0 - wb) * model.d_at(v) + wb * local.d_at(v);
      const double f[4] = {1.0, t, t * t, t * t * t};
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          ac[i][j] += f[i] * f[j];
          if (i < 3 && j < 3) ad[i][j] += f[i] * f[j];
        }
        bc[i] += f[i] * c;
        if (i < 3) bd[i] += f[i] * d;
      }
    }
    ad[3][3] = 1.0;
    bd[3] = 0.0;
    auto solve4 = [](std::array<std::array<double, 4>, 4> a, std::array<double, 4> b,
                     std::array<double, 4>& x) {
      for (int col = 0; col < 4; ++col) {
        int piv = col;
        for (int r = col + 1; r < 4; ++r)
          if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
        if (std::abs(a[piv][col]) < 1e-12) return false;
        std::swap(a[piv], a[col]);
        std::swap(b[piv], b[col]);
        for (int r = col + 1; r < 4; ++r) {
          const double g = a[r][col] / a[col][col];
          for (int c = col; c < 4; ++c) a[r][c] -= g * a[col][c];
          b[r] -= g * b[col];
        }
      }
      for (int r = 3; r >= 0; --r) {
        double sum = b[r];
        for (int c = r + 1; c < 4; ++c) sum -= a[r][c] * x[c];
        x[r] = sum / a[r][r];
      }
      return std::all_of(x.begin(), x.end(), [](double xi) { return std::isfinite(xi); });
    };
    std::array<double, 4> xc{}, xd{};
    if (!solve4(ac, bc, xc) || !solve4(ad, bd, xd)) return;
    model.c0 = xc[0];
    model.c1 = xc[1];
    model.c2 = xc[2];
    model.c3 = xc[3];
    model.d0 = xd[0];
    model.d1 = xd[1];
    model.d2 = xd[2];
  }

  // Profile reading and fit options from the parameters; false without an index image.
  bool profile_options(ProfileOptions& po, LatticeFitOptions& fo) const {
    const cv::Mat& index = scratch_.exg8;
    if (index.empty() || index.type() != CV_8UC1) return false;
    po.min_spacing_px = p_.profile_min_spacing_px;
    po.row_step = std::max(1, index.rows / 240);
    po.col_step = std::max(1, index.cols / 320);
    const int threshold_code = static_cast<int>(std::lround(veg_result_.threshold / 2.0 + 128.0));
    po.level_lo = threshold_code - p_.profile_margin;
    po.level_hi = po.level_lo + p_.profile_span;
    po.row_mean_frac = p_.profile_row_mean;
    fo.inlier_frac = p_.tooth_frac;
    fo.bend_prior = p_.profile_bend_prior;
    fo.s_bend = p_.profile_cubic;
    fo.d_quad = p_.profile_d_quad;
    fo.iterations = p_.profile_fit_iterations;
    fo.prior_weight = p_.profile_spacing_prior;
    return true;
  }

  // Profile points of `model` between image rows v_from and v_to (frame px), weighted as clean
  // row mass (a run's weight is its length), plus (profile_runs) the model's run points below
  // v_from.
  void read_profile_points(const Lattice& model, int height, const ProfileOptions& po,
                           double v_from, double v_to, std::vector<LatticePoint>& pts,
                           bool centre_weight = false) {
    const ProfileReading& reading = profile_reading(model, po, false);
    pts.clear();
    for (const LatticePoint& q : reading.points)
      // !(v < v_min_px): the rows profile_points itself would skip with po (a reading of the
      // same model from higher up may serve).
      if (!(q.v_px < po.v_min_px) && q.v_px >= v_from && q.v_px <= v_to)
        pts.push_back(
            {q.u_px, q.v_px, q.weight * p_.profile_weight * model.d_at(q.v_px) * po.row_step});
    if (p_.profile_runs) {
      lattice_points(model, height, 1, run_points_);
      for (const LatticePoint& q : run_points_)
        if (q.v_px >= v_from) pts.push_back(q);
    }
    if (centre_weight && p_.centre_weight_frac > 0.0) {
      const double centre = 0.5 * (veg_width_ - 1),
                   inv = 1.0 / (p_.centre_weight_frac * veg_width_);
      for (LatticePoint& q : pts) {
        const double x = (q.u_px - centre) * inv;
        q.weight /= 1.0 + x * x;
      }
    }
  }

  // The index image read around a model's rows (lattice.hpp, profile_points: the points before
  // read_profile_points filters and weights them, and the coherence of the same windows). A
  // frame reads the same model more than once (a profile round's in-phase test and the next
  // round; the double-spacing check, the wide lattice's refit and the bottom lattice), so the
  // last few readings of the frame are kept. A reading serves a request with the same options
  // whose v_min_px is not above its own (its points are filtered by v); the coherence only one
  // with the same v_min_px.
  struct ProfileReading {
    Lattice model;
    ProfileOptions po;
    std::vector<LatticePoint> points;
    double coherence = 0.0;
  };
  static bool same_model(const Lattice& a, const Lattice& b) {
    return a.v_bottom_px == b.v_bottom_px && a.c0 == b.c0 && a.c1 == b.c1 && a.c2 == b.c2 &&
           a.c3 == b.c3 && a.d0 == b.d0 && a.d1 == b.d1 && a.d2 == b.d2;
  }
  static bool serves(const ProfileOptions& have, const ProfileOptions& want, bool same_v_min) {
    return have.min_spacing_px == want.min_spacing_px && have.row_step == want.row_step &&
           have.col_step == want.col_step && have.level_lo == want.level_lo &&
           have.level_hi == want.level_hi && have.row_mean_frac == want.row_mean_frac &&
           have.min_concentration == want.min_concentration &&
           (same_v_min ? have.v_min_px == want.v_min_px : have.v_min_px <= want.v_min_px);
  }
  const ProfileReading& profile_reading(const Lattice& model, const ProfileOptions& po,
                                        bool need_coherence) {
    for (int i = 0; i < readings_used_; ++i) {
      const ProfileReading& r = readings_[static_cast<std::size_t>(i)];
      if (same_model(r.model, model) && serves(r.po, po, need_coherence)) return r;
    }
    // Round robin over the slots once all are used.
    const int slot = readings_used_ < static_cast<int>(readings_.size())
                         ? readings_used_++
                         : (next_reading_++ % static_cast<int>(readings_.size()));
    ProfileReading& r = readings_[static_cast<std::size_t>(slot)];
    r.model = model;
    r.po = po;
    const cv::Mat& index = scratch_.exg8;
    profile_points(index.ptr<std::uint8_t>(0), index.cols, index.rows, index.step[0],
                   veg_result_.scale, model, po, r.points, &r.coherence);
    return r;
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

  static double bottom_u(const RowLine& r, double v_bottom) { return r.u_at(v_bottom); }

  // Row k of the model as a curve (RowLine's cubic through its ends, exact: u_k is at most
  // cubic in v) from where it leaves the frame at the bottom (or a side) up to v_top_px, the
  // part inside the frame that starts lowest. False when no such part is a pixel tall.
  static bool clip_curve(const Lattice& model, int k, int width, int height, double v_top_px,
                         RowLine& row) {
    const double u_max = width - 1.0, v_max = height - 1.0;
    const double v_lo_limit = std::clamp(v_top_px, 0.0, v_max);
    auto inside = [&](double v) {
      const double u = model.u(k, v);
      return u >= 0.0 && u <= u_max;
    };
    double v_hi = v_max;
    while (v_hi >= v_lo_limit && !inside(v_hi)) v_hi -= 1.0;
    if (v_hi < v_lo_limit) return false;
    double v_lo = v_hi;
    while (v_lo - 1.0 >= v_lo_limit && inside(v_lo - 1.0)) v_lo -= 1.0;
    if (v_hi - v_lo < 1.0) return false;
    auto u_at_s = [&](double s) { return model.u(k, v_hi + s * (v_lo - v_hi)); };
    row.v0_px = v_hi;
    row.u0_px = u_at_s(0.0);
    row.v1_px = v_lo;
    row.u1_px = u_at_s(1.0);
    row.bend_px = u_at_s(0.5) - 0.5 * (row.u0_px + row.u1_px);
    row.s_bend_px = u_at_s(0.25) - (0.75 * row.u0_px + 0.25 * row.u1_px + 0.75 * row.bend_px);
    return true;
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
    const int lag_min = std::max(2, static_cast<int>(std::floor(spacing_floor_frac_ * w / bin)));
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
    // The deviations once (each is the same subtraction wherever the sums below use it).
    centred_.resize(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i) centred_[i] = g[i] - mean;
    const double* gc = centred_.data();
    double ac0 = 0.0;
    for (int i = 0; i < m; ++i) ac0 += gc[i] * gc[i];
    int best_lag = -1;
    double best_ac = 0.0;
    const int lag_top = std::min(lag_max, m - 1);
    for (int lag = lag_min; lag <= lag_top; ++lag) {
      // Four lags at once, each summed over i in its own order (four independent chains).
      if (lag + 3 <= lag_top) {
        double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
        const int n3 = m - lag - 3;  // i + lag + 3 < m: all four lags have the term
        int i = 0;
        for (; i < n3; ++i) {
          s0 += gc[i] * gc[i + lag];
          s1 += gc[i] * gc[i + lag + 1];
          s2 += gc[i] * gc[i + lag + 2];
          s3 += gc[i] * gc[i + lag + 3];
        }
        for (; i + lag + 2 < m; ++i) {
          s0 += gc[i] * gc[i + lag];
          s1 += gc[i] * gc[i + lag + 1];
          s2 += gc[i] * gc[i + lag + 2];
        }
        for (; i + lag + 1 < m; ++i) {
          s0 += gc[i] * gc[i + lag];
          s1 += gc[i] * gc[i + lag + 1];
        }
        for (; i + lag < m; ++i) s0 += gc[i] * gc[i + lag];
        const double sums[4] = {s0, s1, s2, s3};
        for (int q = 0; q < 4; ++q) {
          ac[lag + q] = sums[q];
          if (sums[q] > best_ac) {
            best_ac = sums[q];
            best_lag = lag + q;
          }
        }
        lag += 3;
        continue;
      }
      double s = 0.0;
      for (int i = 0; i + lag < m; ++i) s += gc[i] * gc[i + lag];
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
  std::vector<LatticePoint> lattice_points_;
  std::vector<LatticePoint> score_points_;
  std::vector<LatticePoint> profile_points_, run_points_, phase_points_, refine_points_,
      row_points_;
  std::vector<int> refine_row_of_;
  std::array<ProfileReading, 6> readings_;
  int readings_used_ = 0, next_reading_ = 0;
  std::vector<double> grid_, sparse_;
  std::vector<std::pair<double, double>> linear_;  // pencil_energy: per vote a, b
  double linear_beta_ = 0.0, linear_bin_ = 0.0;
  std::vector<int> touched_;
  int veg_width_ = 0;
  std::vector<int> row_of_;
  Histogram hist_;
  std::vector<double> smooth_, acf_input_, centred_;
  double lo_ = 0.0, span_ = 1.0;
  double spacing_px_ = 1.0;
  double spacing_floor_frac_ = 0.1;  // comb_teeth's smallest spacing (rescue: finer)
  std::vector<std::pair<double, double>> start_pencils_;  // refined (alpha, beta) of each start
  std::vector<Lattice> start_models_;                     // each start's run fit
};

}  // namespace
}  // namespace cropnav::hough

CROPNAV_EXPORT_PLUGIN(detector, "hough", ::cropnav::hough::HoughDetector,
                      "multi-row Hough on a vanishing-point pencil with even row spacing")
