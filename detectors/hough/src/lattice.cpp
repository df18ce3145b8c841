// Joint row model fit. See lattice.hpp.
#include "cropnav/hough/lattice.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

namespace cropnav::hough {

namespace {

constexpr int kN = 6;  // c0, c1, d0, d1, c2, c3
using Vec = std::array<double, kN>;
using Mat = std::array<Vec, kN>;

// Solves the symmetric system A x = b by Gaussian elimination with partial pivoting.
bool solve(Mat a, Vec b, Vec& x) {
  for (int col = 0; col < kN; ++col) {
    int piv = col;
    for (int r = col + 1; r < kN; ++r)
      if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
    if (std::abs(a[piv][col]) < 1e-12) return false;
    std::swap(a[piv], a[col]);
    std::swap(b[piv], b[col]);
    for (int r = col + 1; r < kN; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int c = col; c < kN; ++c) a[r][c] -= f * a[col][c];
      b[r] -= f * b[col];
    }
  }
  for (int r = kN - 1; r >= 0; --r) {
    double s = b[r];
    for (int c = r + 1; c < kN; ++c) s -= a[r][c] * x[c];
    x[r] = s / a[r][r];
  }
  for (double xi : x)
    if (!std::isfinite(xi)) return false;
  return true;
}

}  // namespace

int Lattice::nearest(double u_px, double v_px, double& residual) const {
  const double d = d_at(v_px);
  const double x = (u_px - c_at(v_px)) / d;
  const double k = std::floor(x + 0.5);
  residual = x - k;
  return static_cast<int>(std::clamp(k, -1e6, 1e6));
}

bool fit_lattice(const std::vector<LatticePoint>& points, Lattice& model,
                 const LatticeFitOptions& options, std::vector<int>* row_of) {
  Lattice m = model;
  const double d0_start = m.d0, d1_start = m.d1;
  double total_weight = 0.0;
  for (const LatticePoint& p : points) total_weight += std::max(0.0, p.weight);
  if (points.size() < 3 || total_weight <= 0.0) return false;
  for (int it = 0; it < options.iterations; ++it) {
    Mat ata{};
    Vec atb{};
    int used = 0;
    double used_weight = 0.0;
    for (const LatticePoint& p : points) {
      if (!(p.weight > 0.0)) continue;
      const double d = m.d_at(p.v_px);
      if (!(d > options.min_spacing_px)) continue;
      double r = 0.0;
      const int k = m.nearest(p.u_px, p.v_px, r);
      if (std::abs(r) > options.inlier_frac) continue;
      const double z = r / options.tukey_frac;
      if (std::abs(z) >= 1.0) continue;
      const double bw = (1.0 - z * z) * (1.0 - z * z);
      // Residuals in spacings: u / d against the features / d.
      const double w = p.weight * bw / (d * d);
      const double t = m.t(p.v_px);
      const double target_px = p.u_px - (options.s_bend ? 0.0 : m.c3 * t * t * t);
      // Without the S term its feature is 0 (c3 keeps its start value, see below).
      const Vec f{1.0, t, static_cast<double>(k), k * t, t * t, options.s_bend ? t * t * t : 0.0};
      for (int i = 0; i < kN; ++i) {
        for (int j = 0; j < kN; ++j) ata[i][j] += w * f[i] * f[j];
        atb[i] += w * f[i] * target_px;
      }
      ++used;
      used_weight += p.weight * bw;
    }
    if (used < 3) return false;
    // Weak prior on the spacing terms (in spacings of the bottom row).
    const double lambda = options.prior_weight * used_weight / (d0_start * d0_start);
    ata[2][2] += lambda;
    atb[2] += lambda * d0_start;
    ata[3][3] += lambda;
    atb[3] += lambda * d1_start;
    // The bend, held near 0 by its own prior (a large bend_prior keeps the rows straight).
    const double mu = options.bend_prior * used_weight / (d0_start * d0_start);
    ata[4][4] += mu;
    if (options.s_bend) {
      ata[5][5] += mu;
    } else {
      ata[5][5] = 1.0;
      atb[5] = 0.0;
    }
    Vec x{};
    if (!solve(ata, atb, x)) return false;
    Lattice next = m;
    next.c0 = x[0];
    next.c1 = x[1];
    next.d0 = x[2];
    next.d1 = x[3];
    next.c2 = x[4];
    if (options.s_bend) next.c3 = x[5];
    if (!(next.d0 > options.min_spacing_px)) return false;
    m = next;
  }
  if (row_of) {
    row_of->assign(points.size(), INT_MIN);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const LatticePoint& p = points[i];
      if (!(p.weight > 0.0) || !(m.d_at(p.v_px) > options.min_spacing_px)) continue;
      double r = 0.0;
      const int k = m.nearest(p.u_px, p.v_px, r);
      if (std::abs(r) <= options.inlier_frac) (*row_of)[i] = k;
    }
  }
  model = m;
  return true;
}

}  // namespace cropnav::hough
