// The hough detector's joint row model (cropnav/hough/lattice.hpp): recovers all rows from
// points of a few rows plus weeds, from a start that is a few pixels and percent off.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <climits>
#include <cmath>
#include <random>

#include "cropnav/hough/lattice.hpp"

using cropnav::hough::fit_lattice;
using cropnav::hough::Lattice;
using cropnav::hough::LatticePoint;

namespace {

Lattice truth() {
  Lattice m;
  m.v_bottom_px = 479.0;
  m.c0 = 330.0;  // row 0 crosses the bottom at u = 330
  m.c1 = -40.0;  // leans left towards the top
  m.d0 = 150.0;  // spacing 150 px at the bottom, 60 px at the top
  m.d1 = -90.0;
  m.c2 = 0.0;
  return m;
}

std::vector<LatticePoint> points_of(const Lattice& m, int weeds, double bend_px = 0.0,
                                    double s_px = 0.0) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<LatticePoint> pts;
  for (int k = -2; k <= 2; ++k)
    for (double v = 479.0; v >= 100.0; v -= 4.0) {
      const double t = m.t(v);
      const double u = m.u(k, v) + bend_px * t * t + s_px * t * t * t + noise(rng);
      if (u >= 0.0 && u < 640.0) pts.push_back({u, v, 1.0});
    }
  for (int i = 0; i < weeds; ++i) {
    // Weeds between the rows: half a spacing from any row.
    const double v = 100.0 + 379.0 * uni(rng);
    const int k = static_cast<int>(uni(rng) * 4.0) - 2;
    pts.push_back({m.u(k, v) + 0.5 * m.d_at(v), v, 1.0});
  }
  return pts;
}

}  // namespace

TEST_CASE("lattice fit recovers every row from a perturbed start, weeds rejected", "[lattice]") {
  const Lattice t = truth();
  Lattice m = t;
  m.c0 += 12.0;  // 0.08 spacing off
  m.c1 += 10.0;
  m.d0 *= 0.93;
  m.d1 *= 1.1;
  std::vector<int> row_of;
  REQUIRE(fit_lattice(points_of(t, 60), m, {}, &row_of));
  for (int k = -2; k <= 2; ++k)
    for (double v : {479.0, 300.0, 120.0}) CHECK(std::abs(m.u(k, v) - t.u(k, v)) < 1.5);
  // The weeds (last 60 points) are outliers.
  int weeds_in = 0;
  for (std::size_t i = row_of.size() - 60; i < row_of.size(); ++i) weeds_in += row_of[i] != INT_MIN;
  CHECK(weeds_in == 0);
}

TEST_CASE("lattice fit follows rows that bend together", "[lattice]") {
  const Lattice t = truth();
  Lattice m = t;
  cropnav::hough::LatticeFitOptions straight;
  straight.bend_prior = 1e6;
  Lattice m_straight = t;
  const std::vector<LatticePoint> pts = points_of(t, 0, 30.0);  // 30 px bend at the top
  REQUIRE(fit_lattice(pts, m));
  REQUIRE(fit_lattice(pts, m_straight, straight));
  CHECK(m.c2 == Approx(30.0).margin(3.0));
  CHECK(std::abs(m_straight.c2) < 0.1);
}

TEST_CASE("lattice fit follows an S only when asked to", "[lattice]") {
  const Lattice t = truth();
  // Rows that bend right and back: 40 t^2 - 40 t^3 (10 px right of the chord at mid height).
  const std::vector<LatticePoint> pts = points_of(t, 30, 40.0, -40.0);
  cropnav::hough::LatticeFitOptions s_bend;
  s_bend.s_bend = true;
  Lattice m = t, m_plain = t;
  REQUIRE(fit_lattice(pts, m, s_bend));
  REQUIRE(fit_lattice(pts, m_plain));
  // Points reach t = 0.79 only, where t^2 and t^3 trade off: the curve is checked, and the S
  // term's sign.
  CHECK(m.c2 > 10.0);
  CHECK(m.c3 < -10.0);
  CHECK(m_plain.c3 == 0.0);
  double worst = 0.0, worst_plain = 0.0;
  for (int k = -1; k <= 1; ++k)
    for (double v = 479.0; v >= 100.0; v -= 10.0) {
      const double tv = t.t(v), truth_u = t.u(k, v) + 40.0 * tv * tv - 40.0 * tv * tv * tv;
      worst = std::max(worst, std::abs(m.u(k, v) - truth_u));
      worst_plain = std::max(worst_plain, std::abs(m_plain.u(k, v) - truth_u));
    }
  CHECK(worst < 1.5);
  CHECK(worst_plain > worst);
}

TEST_CASE("lattice fit refuses too few points", "[lattice]") {
  Lattice m = truth();
  const Lattice before = m;
  CHECK_FALSE(fit_lattice({{330.0, 479.0, 1.0}, {331.0, 400.0, 1.0}}, m));
  CHECK(m.c0 == before.c0);
}

namespace {

// An 8-bit vegetation index of a field whose rows follow `m` (frame = image, scale 1): a raised
// cosine of the row phase, on top of `floor_code` (> level_lo: the rows never separate, as
// merged canopy near the horizon).
std::vector<std::uint8_t> index_image(const Lattice& m, int cols, int rows, int floor_code) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(cols) * rows);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      const double f = (u - m.c_at(v)) / m.d_at(v);
      const double a = 0.5 + 0.5 * std::cos(2.0 * M_PI * (f - std::floor(f + 0.5)));
      img[static_cast<std::size_t>(v) * cols + u] =
          static_cast<std::uint8_t>(std::lround(floor_code + 30.0 * a * a));
    }
  return img;
}

Lattice curved_truth() {
  Lattice m;
  m.v_bottom_px = 239.0;
  m.c0 = 165.0;
  m.c1 = -10.0;
  m.c2 = 30.0;  // bends right and back: an S
  m.c3 = -25.0;
  m.d0 = 70.0;  // 70 px at the bottom, 8 px at the top
  m.d1 = -62.0;
  return m;
}

}  // namespace

TEST_CASE("profile points find merged rows up to the horizon", "[lattice][profile]") {
  const Lattice t = curved_truth();
  const std::vector<std::uint8_t> img = index_image(t, 320, 240, 140);
  // Read from a start 0.15 spacing off: over one full spacing the centroid is of the image,
  // wherever the window sits.
  Lattice start = t;
  start.c0 += 0.15 * t.d0;
  cropnav::hough::ProfileOptions po;
  po.level_lo = 128;
  po.level_hi = 200;
  std::vector<LatticePoint> pts;
  cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, start, po, pts);
  REQUIRE(pts.size() > 500);
  double worst = 0.0, v_min = 1e9;
  for (const LatticePoint& p : pts) {
    double r = 0.0;
    t.nearest(p.u_px, p.v_px, r);
    worst = std::max(worst, std::abs(r));
    v_min = std::min(v_min, p.v_px);
  }
  CHECK(worst < 0.05);  // spacings (8-bit codes, 8 px spacing at the top)
  CHECK(v_min < 5.0);   // up to the top, where the spacing is 8 px

  // Refitted from the straight, shifted start: the S is recovered over the whole height.
  start.c2 = start.c3 = 0.0;
  cropnav::hough::LatticeFitOptions fo;
  fo.s_bend = true;
  Lattice m = start;
  for (int it = 0; it < 3; ++it) {
    cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, m, po, pts);
    REQUIRE(fit_lattice(pts, m, fo));
  }
  for (int k = -1; k <= 1; ++k)
    for (double v = 239.0; v >= 0.0; v -= 20.0)
      CHECK(std::abs(m.u(k, v) - t.u(k, v)) < 0.05 * t.d_at(v));
}

TEST_CASE("profile points: nothing from an image without rows or rows too fine",
          "[lattice][profile]") {
  const std::vector<std::uint8_t> flat(320 * 240, 150);
  std::vector<LatticePoint> pts;
  cropnav::hough::ProfileOptions po;
  cropnav::hough::profile_points(flat.data(), 320, 240, 320, 1.0, curved_truth(), po, pts);
  CHECK(pts.empty());  // uniform index: no concentration
  Lattice fine = curved_truth();
  fine.d0 = 2.5;
  fine.d1 = 0.0;
  const std::vector<std::uint8_t> img = index_image(fine, 320, 240, 120);
  cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, fine, po, pts);
  CHECK(pts.empty());  // spacing below min_spacing_px
}

// Rows with a strong S drift away from a straight start by more than half a spacing toward
// the top. Each profile point is read around the nearest model row, so the fit alone follows
// the wrong rows there (it slips by whole rows); the lattice's phase, unwrapped from the
// bottom up, counts the rows the model crossed and moves it back.
TEST_CASE("unwrapped lattice phase undoes a slip by whole rows toward the top",
          "[lattice][profile]") {
  Lattice t = curved_truth();
  t.c2 = 150.0;  // 150 t^2 - 120 t^3: 30 px (4 spacings) right at the top
  t.c3 = -120.0;
  const std::vector<std::uint8_t> img = index_image(t, 320, 240, 140);
  Lattice start = t;
  start.c2 = start.c3 = 0.0;  // the bottom's straight lattice
  cropnav::hough::ProfileOptions po;
  po.level_lo = 128;
  po.level_hi = 200;
  cropnav::hough::LatticeFitOptions fo;
  fo.s_bend = true;
  auto worst_at_top = [&](const Lattice& m) {
    double worst = 0.0;
    for (double v = 40.0; v >= 5.0; v -= 5.0)
      worst = std::max(worst, std::abs(m.u(0, v) - t.u(0, v)) / t.d_at(v));
    return worst;
  };
  std::vector<LatticePoint> pts;
  Lattice plain = start, unwrapped = start;
  bool slipped = false;
  for (int it = 0; it < 4; ++it) {
    cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, plain, po, pts);
    REQUIRE(fit_lattice(pts, plain, fo));
    cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, unwrapped, po, pts);
    if (cropnav::hough::unwrap_lattice_phase(pts, unwrapped)) {
      slipped = true;
      cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, unwrapped, po, pts);
    }
    REQUIRE(fit_lattice(pts, unwrapped, fo));
  }
  CHECK(slipped);
  CHECK(worst_at_top(plain) > 0.5);      // whole rows off near the top
  CHECK(worst_at_top(unwrapped) < 0.1);  // the right rows
  CHECK(std::abs(unwrapped.u(0, 239.0) - t.u(0, 239.0)) < 1.0);
}

TEST_CASE("unwrapped lattice phase leaves a model without a slip alone", "[lattice][profile]") {
  const Lattice t = curved_truth();
  const std::vector<std::uint8_t> img = index_image(t, 320, 240, 140);
  Lattice m = t;
  m.c0 += 0.2 * t.d0;  // 0.2 spacing off at every height: no whole row to undo
  m.c1 += 0.2 * t.d1;
  cropnav::hough::ProfileOptions po;
  po.level_lo = 128;
  po.level_hi = 200;
  std::vector<LatticePoint> pts;
  cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, m, po, pts);
  const Lattice before = m;
  CHECK_FALSE(cropnav::hough::unwrap_lattice_phase(pts, m));
  CHECK(m.c0 == before.c0);
  CHECK(m.c2 == before.c2);
  CHECK_FALSE(cropnav::hough::unwrap_lattice_phase({}, m));
  // A constant 14 px shift is 0.2 spacing at the bottom but 1.75 at the top: undone.
  Lattice shifted = t;
  shifted.c0 += 14.0;
  cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, shifted, po, pts);
  REQUIRE(cropnav::hough::unwrap_lattice_phase(pts, shifted));
  CHECK(std::abs(shifted.c_at(10.0) - t.c_at(10.0)) < 0.25 * t.d_at(10.0));
}

// A lattice at twice the rows' spacing reads the index as much at its windows' edges as at
// their centres (coherence about 0), one at half the spacing has every other window on the
// soil between the rows (out of phase); the true lattice gets the highest coherence. The hough
// detector's double spacing check relies on this to undo a lattice found at half the spacing.
TEST_CASE("profile coherence is high only for the rows' own spacing", "[lattice][profile]") {
  const Lattice t = curved_truth();
  const std::vector<std::uint8_t> img = index_image(t, 320, 240, 100);
  cropnav::hough::ProfileOptions po;
  po.level_lo = 100;
  po.level_hi = 140;
  const double own = cropnav::hough::profile_coherence(img.data(), 320, 240, 320, 1.0, t, po);
  Lattice half = t;
  half.d0 *= 0.5;
  half.d1 *= 0.5;
  Lattice twice = t;
  twice.d0 *= 2.0;
  twice.d1 *= 2.0;
  Lattice off = t;  // the true spacing, shifted by half a spacing: the rows at the edges
  off.c0 += 0.5 * t.d0;
  off.c1 += 0.5 * t.d1;
  CHECK(own > 0.5);
  // Half: the row windows are in phase, the windows on the soil between (rows at their edges)
  // out of phase (1/6 against 2/3 for this profile).
  CHECK(cropnav::hough::profile_coherence(img.data(), 320, 240, 320, 1.0, half, po) < 0.4 * own);
  CHECK(std::abs(cropnav::hough::profile_coherence(img.data(), 320, 240, 320, 1.0, twice, po)) <
        0.15);
  CHECK(cropnav::hough::profile_coherence(img.data(), 320, 240, 320, 1.0, off, po) < -0.5);
  const std::vector<std::uint8_t> flat(320 * 240, 150);
  CHECK(std::abs(cropnav::hough::profile_coherence(flat.data(), 320, 240, 320, 1.0, t, po)) < 0.05);
}

namespace {

// fit_lattice as it was before its passes were specialised for speed (2026-12-25): every point
// evaluated through Lattice's own functions, all 49 entries of the normal equations summed.
// The fit must give exactly (bit for bit) the same model: the CRBD figures must not move.
bool reference_fit(const std::vector<LatticePoint>& points, Lattice& model,
                   const cropnav::hough::LatticeFitOptions& options) {
  constexpr int n = 7;
  Lattice m = model;
  const double d0_start = m.d0, d1_start = m.d1;
  double total_weight = 0.0;
  for (const LatticePoint& p : points) total_weight += std::max(0.0, p.weight);
  if (points.size() < 3 || total_weight <= 0.0) return false;
  for (int it = 0; it < options.iterations; ++it) {
    std::array<std::array<double, n>, n> a{};
    std::array<double, n> b{};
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
      const double w = p.weight * bw / (d * d);
      const double t = m.t(p.v_px);
      const double target = p.u_px - (options.s_bend ? 0.0 : m.c3 * t * t * t) -
                            (options.d_quad ? 0.0 : k * m.d2 * t * t);
      const std::array<double, n> f{1.0,
                                    t,
                                    static_cast<double>(k),
                                    k * t,
                                    t * t,
                                    options.s_bend ? t * t * t : 0.0,
                                    options.d_quad ? k * t * t : 0.0};
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) a[i][j] += w * f[i] * f[j];
        b[i] += w * f[i] * target;
      }
      ++used;
      used_weight += p.weight * bw;
    }
    if (used < 3) return false;
    const double lambda = options.prior_weight * used_weight / (d0_start * d0_start);
    a[2][2] += lambda;
    b[2] += lambda * d0_start;
    a[3][3] += lambda;
    b[3] += lambda * d1_start;
    const double mu = options.bend_prior * used_weight / (d0_start * d0_start);
    a[4][4] += mu;
    if (options.s_bend) {
      a[5][5] += mu;
    } else {
      a[5][5] = 1.0;
      b[5] = 0.0;
    }
    if (options.d_quad) {
      a[6][6] += lambda;
      b[6] += lambda * m.d2;
    } else {
      a[6][6] = 1.0;
      b[6] = 0.0;
    }
    // Gaussian elimination with partial pivoting, as lattice.cpp's solve.
    std::array<double, n> x{};
    for (int col = 0; col < n; ++col) {
      int piv = col;
      for (int r = col + 1; r < n; ++r)
        if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
      if (std::abs(a[piv][col]) < 1e-12) return false;
      std::swap(a[piv], a[col]);
      std::swap(b[piv], b[col]);
      for (int r = col + 1; r < n; ++r) {
        const double g = a[r][col] / a[col][col];
        for (int c = col; c < n; ++c) a[r][c] -= g * a[col][c];
        b[r] -= g * b[col];
      }
    }
    for (int r = n - 1; r >= 0; --r) {
      double s = b[r];
      for (int c = r + 1; c < n; ++c) s -= a[r][c] * x[c];
      x[r] = s / a[r][r];
    }
    for (double xi : x)
      if (!std::isfinite(xi)) return false;
    Lattice next = m;
    next.c0 = x[0];
    next.c1 = x[1];
    next.d0 = x[2];
    next.d1 = x[3];
    next.c2 = x[4];
    if (options.s_bend) next.c3 = x[5];
    if (options.d_quad) next.d2 = x[6];
    if (!(next.d0 > options.min_spacing_px)) return false;
    m = next;
  }
  model = m;
  return true;
}

}  // namespace

TEST_CASE("lattice fit: the specialised passes give the reference fit bit for bit", "[lattice]") {
  const Lattice t = truth();
  std::vector<LatticePoint> pts = points_of(t, 60, 25.0, -15.0);
  pts[3].weight = 0.0;  // ignored points
  pts[7].weight = -1.0;
  Lattice start = t;
  start.c0 += 6.0;
  start.d0 *= 1.03;
  start.c3 = 4.0;  // held at their start values when not fitted
  start.d2 = -3.0;
  // Both the AVX-512 passes (where the CPU has them) and the portable ones.
  if (!cropnav::hough::lattice_simd_active()) WARN("no AVX-512 here: portable passes only");
  for (const bool simd : {true, false})
    for (const bool s_bend : {false, true})
      for (const bool d_quad : {false, true})
        for (const double bend_prior : {0.0, 0.01}) {
          cropnav::hough::LatticeFitOptions fo;
          fo.s_bend = s_bend;
          fo.d_quad = d_quad;
          fo.bend_prior = bend_prior;
          Lattice fast = start, slow = start;
          cropnav::hough::set_lattice_simd(simd);
          const bool ok_fast = fit_lattice(pts, fast, fo);
          cropnav::hough::set_lattice_simd(true);
          const bool ok_slow = reference_fit(pts, slow, fo);
          CAPTURE(simd, s_bend, d_quad, bend_prior);
          REQUIRE(ok_fast == ok_slow);
          CHECK(fast.c0 == slow.c0);
          CHECK(fast.c1 == slow.c1);
          CHECK(fast.c2 == slow.c2);
          CHECK(fast.c3 == slow.c3);
          CHECK(fast.d0 == slow.d0);
          CHECK(fast.d1 == slow.d1);
          CHECK(fast.d2 == slow.d2);
        }
}

// The detector reads the points and the coherence of a model in one pass.
TEST_CASE("profile points report the coherence of the same windows", "[lattice][profile]") {
  const Lattice t = curved_truth();
  const std::vector<std::uint8_t> img = index_image(t, 320, 240, 100);
  cropnav::hough::ProfileOptions po;
  po.level_lo = 100;
  po.level_hi = 140;
  po.row_mean_frac = 1.0;
  for (const double shift : {0.0, 0.3}) {
    Lattice m = t;
    m.c0 += shift * t.d0;
    std::vector<LatticePoint> with, without;
    double coherence = -2.0;
    cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, m, po, with, &coherence);
    cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, m, po, without);
    CHECK(coherence == cropnav::hough::profile_coherence(img.data(), 320, 240, 320, 1.0, m, po));
    REQUIRE(with.size() == without.size());
    REQUIRE(!with.empty());
    for (std::size_t i = 0; i < with.size(); ++i) {
      CHECK(with[i].u_px == without[i].u_px);
      CHECK(with[i].weight == without[i].weight);
    }
  }
}

namespace {

// profile_points as it was before its rows were scanned 16 pixels at a time and summed in
// registers (2026-12-25): every sampled pixel tested, its window found by floor, summed into
// arrays. The fast reading must give the same points bit for bit.
std::vector<LatticePoint> reference_profile(const std::vector<std::uint8_t>& image, int cols,
                                            int rows, double scale, const Lattice& model,
                                            const cropnav::hough::ProfileOptions& o) {
  std::array<std::array<double, 2>, 513> table{};
  for (int i = 0; i <= 512; ++i) {
    const double a = 2.0 * M_PI * (static_cast<double>(i) / 512 - 0.5);
    table[static_cast<std::size_t>(i)] = {std::cos(a), std::sin(a)};
  }
  const int span = std::max(1, o.level_hi - o.level_lo);
  std::vector<LatticePoint> pts;
  for (int y = 0; y < rows; y += std::max(1, o.row_step)) {
    const double v = (y + 0.5) * scale - 0.5;
    if (v < o.v_min_px) continue;
    const double d = model.d_at(v) / scale;
    if (!(d >= o.min_spacing_px)) continue;
    const double c = (model.c_at(v) + 0.5) / scale - 0.5;
    const int k_lo = static_cast<int>(std::ceil((0.5 * d - c) / d));
    const int k_hi = static_cast<int>(std::floor((cols - 1 - 0.5 * d - c) / d));
    if (k_hi < k_lo || k_hi - k_lo > 4096) continue;
    const std::size_t n = static_cast<std::size_t>(k_hi - k_lo + 1);
    std::vector<double> mass(n, 0.0), re(n, 0.0), im(n, 0.0);
    const std::uint8_t* row = image.data() + static_cast<std::size_t>(y) * cols;
    const int x0 = std::max(0, static_cast<int>(std::floor(c + (k_lo - 0.5) * d)));
    const int x1 = std::min(cols - 1, static_cast<int>(std::ceil(c + (k_hi + 0.5) * d)));
    int lo = o.level_lo;
    if (o.row_mean_frac > 0.0) {
      long sum = 0;
      int count = 0;
      for (int x = x0; x <= x1; x += o.col_step, ++count) sum += row[x];
      const double mean = static_cast<double>(sum) / std::max(1, count);
      lo += static_cast<int>(std::lround(o.row_mean_frac * std::max(0.0, mean - lo)));
    }
    for (int x = x0; x <= x1; x += o.col_step) {
      const int g = std::min(static_cast<int>(row[x]) - lo, span);
      if (g <= 0) continue;
      const double f = (x - c) * (1.0 / d);
      const double kf = std::floor(f + 0.5);
      const int k = static_cast<int>(kf);
      if (k < k_lo || k > k_hi) continue;
      const int phase = std::clamp(static_cast<int>((f - kf + 0.5) * 512 + 0.5), 0, 512);
      const std::size_t i = static_cast<std::size_t>(k - k_lo);
      mass[i] += g;
      re[i] += g * table[static_cast<std::size_t>(phase)][0];
      im[i] += g * table[static_cast<std::size_t>(phase)][1];
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(mass[i] > 0.0)) continue;
      const double r = std::hypot(re[i], im[i]);
      if (r < o.min_concentration * mass[i]) continue;
      const double u_img =
          c + (k_lo + static_cast<int>(i)) * d + std::atan2(im[i], re[i]) / (2.0 * M_PI) * d;
      pts.push_back({(u_img + 0.5) * scale - 0.5, v, r / (d * span)});
    }
  }
  return pts;
}

}  // namespace

TEST_CASE("profile points: the fast row scan reads the reference points bit for bit",
          "[lattice][profile]") {
  const Lattice t = curved_truth();
  // Rows on soil (floor 90 below level_lo 100: most pixels skipped), plus speckle.
  std::vector<std::uint8_t> img = index_image(t, 320, 240, 90);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, 320 * 240 - 1), code(0, 255);
  for (int i = 0; i < 3000; ++i) img[static_cast<std::size_t>(pick(rng))] = code(rng);
  if (!cropnav::hough::lattice_simd_active()) WARN("no AVX-512 here: portable scan only");
  for (const bool simd : {true, false})
    for (const int col_step : {1, 2, 3, 4})
      for (const double row_mean : {0.0, 1.0})
        for (const int level_lo : {-5, 100, 200, 255}) {
          cropnav::hough::ProfileOptions po;
          po.level_lo = level_lo;
          po.level_hi = level_lo + 40;
          po.col_step = col_step;
          po.row_step = 1 + col_step % 2;
          po.row_mean_frac = row_mean;
          Lattice m = t;
          m.c0 += 3.3;  // windows not centred on the rows
          std::vector<LatticePoint> fast;
          cropnav::hough::set_lattice_simd(simd);
          cropnav::hough::profile_points(img.data(), 320, 240, 320, 1.0, m, po, fast);
          cropnav::hough::set_lattice_simd(true);
          const std::vector<LatticePoint> slow = reference_profile(img, 320, 240, 1.0, m, po);
          CAPTURE(simd, col_step, row_mean, level_lo);
          REQUIRE(fast.size() == slow.size());
          if (level_lo == 100) CHECK(!fast.empty());  // the rows stand out of the soil
          for (std::size_t i = 0; i < fast.size(); ++i) {
            CHECK(fast[i].u_px == slow[i].u_px);
            CHECK(fast[i].v_px == slow[i].v_px);
            CHECK(fast[i].weight == slow[i].weight);
          }
        }
}
