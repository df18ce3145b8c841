// The core's robust row fit: exact on clean points, unmoved by outliers where least squares is
// dragged, clean failures on degenerate input, deterministic, and a window that follows a row.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "cropnav/core/row_fit.hpp"

using cropnav::fit_row_in_window;
using cropnav::fit_row_line;
using cropnav::RowFit;
using cropnav::RowFitMethod;
using cropnav::RowFitOptions;
using cropnav::RowPoint;
using cropnav::RowWindow;

namespace {

// Points on u = a + b v with small deterministic jitter, v from 470 down to 150.
std::vector<RowPoint> row_points(double a, double b, int n, double jitter_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-jitter_px, jitter_px);
  std::vector<RowPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double v = 470.0 - i * (320.0 / n);
    pts.push_back({a + b * v + j(rng), v, 1.0});
  }
  return pts;
}

// Plain weighted least squares, for comparison.
void least_squares(const std::vector<RowPoint>& pts, double& a, double& b) {
  double sw = 0, sv = 0, su = 0, svv = 0, svu = 0;
  for (const auto& p : pts) {
    sw += p.weight;
    sv += p.weight * p.v_px;
    su += p.weight * p.u_px;
    svv += p.weight * p.v_px * p.v_px;
    svu += p.weight * p.v_px * p.u_px;
  }
  b = (sw * svu - sv * su) / (sw * svv - sv * sv);
  a = (su - b * sv) / sw;
}

}  // namespace

TEST_CASE("row fit recovers a clean line exactly", "[row_fit]") {
  for (RowFitMethod method : {RowFitMethod::kRansac, RowFitMethod::kHuber}) {
    RowFitOptions opt;
    opt.method = method;
    const RowFit fit = fit_row_line(row_points(100.0, 0.3, 20, 0.0, 1), opt);
    REQUIRE(fit.ok);
    CHECK(fit.a_px == Approx(100.0).margin(1e-6));
    CHECK(fit.b == Approx(0.3).margin(1e-9));
    CHECK(fit.inlier_count == 20);
    CHECK(fit.rms_px == Approx(0.0).margin(1e-6));
    CHECK(fit.v_max_px == Approx(470.0));
    CHECK(fit.u_at(200.0) == Approx(160.0));
  }
}

TEST_CASE("row fit ignores weeds and a neighbouring row that drag least squares", "[row_fit]") {
  // 20 row plants on u = 300 - 0.2 v, plus 8 points of a neighbouring row 60 px to the right.
  std::vector<RowPoint> pts = row_points(300.0, -0.2, 20, 1.0, 2);
  const std::size_t n_row = pts.size();
  for (int i = 0; i < 8; ++i)
    pts.push_back({300.0 - 0.2 * (460 - 15 * i) + 60.0, 460.0 - 15 * i, 1.0});
  double a_ls = 0, b_ls = 0;
  least_squares(pts, a_ls, b_ls);
  const double v_check = 300.0;
  const double truth = 300.0 - 0.2 * v_check;
  // Least squares is pulled well off the row...
  REQUIRE(std::abs(a_ls + b_ls * v_check - truth) > 10.0);
  // ...both robust methods stay on it.
  for (RowFitMethod method : {RowFitMethod::kRansac, RowFitMethod::kHuber}) {
    RowFitOptions opt;
    opt.method = method;
    opt.inlier_threshold_px = 6.0;
    const RowFit fit = fit_row_line(pts, opt);
    REQUIRE(fit.ok);
    const double tol = method == RowFitMethod::kRansac ? 1.0 : 6.0;
    CHECK(std::abs(fit.u_at(v_check) - truth) < tol);
    if (method == RowFitMethod::kRansac) {
      for (std::size_t i = 0; i < pts.size(); ++i) CHECK(fit.inlier[i] == (i < n_row));
    }
  }
}

TEST_CASE("row fit: degenerate input gives ok = false, never a crash", "[row_fit]") {
  CHECK_FALSE(fit_row_line({}).ok);
  CHECK_FALSE(fit_row_line({{10, 10, 1}}).ok);
  // All on one image row: u(v) is undetermined.
  CHECK_FALSE(fit_row_line({{10, 50, 1}, {20, 50, 1}, {30, 50, 1}, {40, 50, 1}}).ok);
  // NaN, infinite and zero-weight points are ignored; what is left is too little.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const RowFit fit = fit_row_line({{nan, 1, 1}, {1, inf, 1}, {5, 5, 0}, {1, 2, 1}, {2, 3, 1}});
  CHECK_FALSE(fit.ok);
  CHECK(fit.inlier.size() == 5);
  // A non-positive threshold is refused.
  RowFitOptions opt;
  opt.inlier_threshold_px = 0.0;
  CHECK_FALSE(fit_row_line(row_points(0, 0, 10, 0, 1), opt).ok);
}

TEST_CASE("row fit is deterministic with sampling", "[row_fit]") {
  std::vector<RowPoint> pts = row_points(50.0, 0.1, 200, 2.0, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, 640), v(0, 480);
  for (int i = 0; i < 100; ++i) pts.push_back({u(rng), v(rng), 1.0});
  RowFitOptions opt;
  opt.max_iterations = 100;  // fewer than the pairs: random sampling
  const RowFit f1 = fit_row_line(pts, opt), f2 = fit_row_line(pts, opt);
  REQUIRE(f1.ok);
  CHECK(f1.a_px == f2.a_px);
  CHECK(f1.b == f2.b);
  CHECK(f1.inlier == f2.inlier);
  CHECK(f1.u_at(300) == Approx(50.0 + 0.1 * 300).margin(1.5));
}

TEST_CASE("a window selects one of two rows and follows a leaning row", "[row_fit]") {
  // Row A vertical at u = 200, row B leaning: u = 450 - 0.5 v (crosses u = 215 at v = 470).
  std::vector<RowPoint> pts = row_points(200.0, 0.0, 15, 0.5, 5);
  const std::vector<RowPoint> b = row_points(450.0, -0.5, 15, 0.5, 6);
  pts.insert(pts.end(), b.begin(), b.end());
  RowWindow window;
  window.center_u_px = 195.0;
  window.half_width_px = 40.0;
  const RowFit fit_a = fit_row_in_window(pts, window);
  REQUIRE(fit_a.ok);
  CHECK(fit_a.b == Approx(0.0).margin(0.01));
  CHECK(fit_a.u_at(300) == Approx(200.0).margin(1.0));
  for (std::size_t i = 15; i < pts.size(); ++i) CHECK_FALSE(fit_a.inlier[i]);

  // Only row B, window started on its bottom: the refinements lock onto the whole row.
  window.center_u_px = 215.0;
  window.v_min_px = 0.0;
  const RowFit fit_b = fit_row_in_window(b, window);
  REQUIRE(fit_b.ok);
  CHECK(fit_b.b == Approx(-0.5).margin(0.01));
  CHECK(fit_b.inlier_count == 15);

  // An empty window keeps ok = false.
  window.center_u_px = 5000.0;
  CHECK_FALSE(fit_row_in_window(pts, window).ok);
}
