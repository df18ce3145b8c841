// The hough detector's joint row model (cropnav/hough/lattice.hpp): recovers all rows from
// points of a few rows plus weeds, from a start that is a few pixels and percent off.
#include <algorithm>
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
