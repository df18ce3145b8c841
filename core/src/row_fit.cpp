// Robust row line fit: RANSAC (MSAC) then least squares, or Huber IRLS. See row_fit.hpp.
#include "cropnav/core/row_fit.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace cropnav {
namespace {

struct Line {
  double a = 0.0;
  double b = 0.0;
  double u_at(double v) const { return a + b * v; }
};

bool usable(const RowPoint& p) {
  return p.weight > 0.0 && std::isfinite(p.u_px) && std::isfinite(p.v_px) &&
         std::isfinite(p.weight);
}

// Weighted least squares u = a + b v over the points with w[i] > 0. v is centred first so the
// 2x2 normal equations stay well conditioned for any image size. False when degenerate.
bool weighted_least_squares(const std::vector<RowPoint>& pts, const std::vector<double>& w,
                            Line& line) {
  double sw = 0.0, sv = 0.0, su = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (w[i] <= 0.0) continue;
    sw += w[i];
    sv += w[i] * pts[i].v_px;
    su += w[i] * pts[i].u_px;
  }
  if (sw <= 0.0) return false;
  const double v_mean = sv / sw, u_mean = su / sw;
  double svv = 0.0, svu = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (w[i] <= 0.0) continue;
    const double dv = pts[i].v_px - v_mean;
    svv += w[i] * dv * dv;
    svu += w[i] * dv * (pts[i].u_px - u_mean);
  }
  // Less than ~0.5 px of vertical spread: the slope is not determined.
  if (svv < 0.25 * sw) return false;
  line.b = svu / svv;
  line.a = u_mean - line.b * v_mean;
  return true;
}

// Fills the inlier flags and statistics of `fit` for `line`.
void score_inliers(const std::vector<RowPoint>& pts, const std::vector<char>& considered,
                   const Line& line, double threshold_px, RowFit& fit) {
  fit.a_px = line.a;
  fit.b = line.b;
  fit.inlier.assign(pts.size(), false);
  fit.inlier_count = 0;
  fit.inlier_weight = 0.0;
  double sum_sq = 0.0;
  fit.v_min_px = std::numeric_limits<double>::infinity();
  fit.v_max_px = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!considered[i]) continue;
    const double r = pts[i].u_px - line.u_at(pts[i].v_px);
    if (std::abs(r) > threshold_px) continue;
    fit.inlier[i] = true;
    ++fit.inlier_count;
    fit.inlier_weight += pts[i].weight;
    sum_sq += r * r;
    fit.v_min_px = std::min(fit.v_min_px, pts[i].v_px);
    fit.v_max_px = std::max(fit.v_max_px, pts[i].v_px);
  }
  fit.rms_px = fit.inlier_count > 0 ? std::sqrt(sum_sq / fit.inlier_count) : 0.0;
  if (fit.inlier_count == 0) fit.v_min_px = fit.v_max_px = 0.0;
}

// MSAC cost: inliers cost their squared residual, outliers the squared threshold.
double msac_cost(const std::vector<RowPoint>& pts, const std::vector<std::size_t>& idx,
                 const Line& line, double t2) {
  double cost = 0.0;
  for (std::size_t i : idx) {
    const double r = pts[i].u_px - line.u_at(pts[i].v_px);
    cost += pts[i].weight * std::min(r * r, t2);
  }
  return cost;
}

bool line_through(const RowPoint& p, const RowPoint& q, Line& line) {
  const double dv = q.v_px - p.v_px;
  if (std::abs(dv) < 1.0) return false;  // same image row: no u(v) line through both
  line.b = (q.u_px - p.u_px) / dv;
  line.a = p.u_px - line.b * p.v_px;
  return true;
}

bool ransac_line(const std::vector<RowPoint>& pts, const std::vector<std::size_t>& idx,
                 const RowFitOptions& opt, Line& best) {
  const double t2 = opt.inlier_threshold_px * opt.inlier_threshold_px;
  double best_cost = std::numeric_limits<double>::infinity();
  auto consider = [&](std::size_t i, std::size_t j) {
    Line line;
    if (!line_through(pts[i], pts[j], line)) return;
    const double cost = msac_cost(pts, idx, line, t2);
    if (cost < best_cost) {
      best_cost = cost;
      best = line;
    }
  };
  const std::size_t n = idx.size();
  const std::size_t pairs = n * (n - 1) / 2;
  const std::size_t budget = static_cast<std::size_t>(std::max(1, opt.max_iterations));
  if (pairs <= budget) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) consider(idx[i], idx[j]);
  } else {
    // mt19937_64's output is fixed by the standard, the distributions are not: reduce the raw
    // 64-bit draws ourselves (multiply-shift) so every standard library samples alike.
    std::mt19937_64 rng(opt.seed);
    auto pick = [&]() {
      return static_cast<std::size_t>((static_cast<unsigned __int128>(rng()) * n) >> 64);
    };
    for (std::size_t k = 0; k < budget; ++k) {
      const std::size_t i = pick();
      std::size_t j = pick();
      if (j == i) j = (i + 1) % n;
      consider(idx[i], idx[j]);
    }
  }
  return std::isfinite(best_cost);
}

// Huber IRLS started from plain weighted least squares.
bool huber_line(const std::vector<RowPoint>& pts, const std::vector<std::size_t>& idx,
                const RowFitOptions& opt, Line& line) {
  std::vector<double> w(pts.size(), 0.0);
  for (std::size_t i : idx) w[i] = pts[i].weight;
  if (!weighted_least_squares(pts, w, line)) return false;
  const double delta = std::max(1e-6, opt.inlier_threshold_px);
  for (int iter = 0; iter < 30; ++iter) {
    for (std::size_t i : idx) {
      const double r = std::abs(pts[i].u_px - line.u_at(pts[i].v_px));
      w[i] = pts[i].weight * (r <= delta ? 1.0 : delta / r);
    }
    Line next;
    if (!weighted_least_squares(pts, w, next)) return false;
    const bool converged = std::abs(next.a - line.a) < 1e-6 && std::abs(next.b - line.b) < 1e-9;
    line = next;
    if (converged) break;
  }
  return true;
}

RowFit fit_subset(const std::vector<RowPoint>& pts, const std::vector<char>& considered,
                  const RowFitOptions& opt) {
  RowFit fit;
  fit.inlier.assign(pts.size(), false);
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (considered[i]) idx.push_back(i);
  const std::size_t needed = static_cast<std::size_t>(std::max(2, opt.min_inliers));
  if (idx.size() < needed || !(opt.inlier_threshold_px > 0.0)) return fit;

  Line line;
  if (opt.method == RowFitMethod::kHuber) {
    if (!huber_line(pts, idx, opt, line)) return fit;
    score_inliers(pts, considered, line, opt.inlier_threshold_px, fit);
  } else {
    if (!ransac_line(pts, idx, opt, line)) return fit;
    // Least squares on the inliers, re-selecting them until the set stops changing.
    for (int iter = 0; iter < 5; ++iter) {
      score_inliers(pts, considered, line, opt.inlier_threshold_px, fit);
      std::vector<double> w(pts.size(), 0.0);
      for (std::size_t i = 0; i < pts.size(); ++i)
        if (fit.inlier[i]) w[i] = pts[i].weight;
      Line refined;
      if (!weighted_least_squares(pts, w, refined)) break;
      const std::vector<bool> before = fit.inlier;
      line = refined;
      score_inliers(pts, considered, line, opt.inlier_threshold_px, fit);
      if (fit.inlier == before) break;
    }
  }
  fit.ok = fit.inlier_count >= opt.min_inliers && fit.inlier_count >= 2;
  return fit;
}

}  // namespace

RowFit fit_row_line(const std::vector<RowPoint>& points, const RowFitOptions& options) {
  std::vector<char> considered(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) considered[i] = usable(points[i]);
  return fit_subset(points, considered, options);
}

RowFit fit_row_in_window(const std::vector<RowPoint>& points, const RowWindow& window,
                         const RowFitOptions& options) {
  RowFit best;
  best.inlier.assign(points.size(), false);
  if (!(window.half_width_px > 0.0)) return best;
  Line centre{window.center_u_px, 0.0};
  std::vector<char> considered(points.size());
  for (int round = 0; round <= std::max(0, window.refinements); ++round) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const RowPoint& p = points[i];
      considered[i] = usable(p) && p.v_px >= window.v_min_px && p.v_px <= window.v_max_px &&
                      std::abs(p.u_px - centre.u_at(p.v_px)) <= window.half_width_px;
    }
    RowFit fit = fit_subset(points, considered, options);
    if (!fit.ok) break;  // keep the last good fit: a window that drifted off loses nothing
    best = std::move(fit);
    centre = Line{best.a_px, best.b};
  }
  return best;
}

}  // namespace cropnav
