// Field generator: counts, spacing statistics, plant gaps, shapes, weeds, reproducibility.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/simulator/field.hpp"

using namespace cropnav::sim;

namespace {

FieldConfig straight_config() {
  FieldConfig c;
  c.rows = 4;
  c.row_length_m = 5.0;
  c.lateral_std_m = 0.0;
  return c;
}

}  // namespace

TEST_CASE("row spacing follows the configured mean and standard deviation", "[field]") {
  FieldConfig c = straight_config();
  c.rows = 400;
  c.row_length_m = 0.5;
  const Field f = generate_field(c, 11);
  REQUIRE(f.rows.size() == 400);
  double sum = 0, sum2 = 0;
  for (std::size_t r = 1; r < f.rows.size(); ++r) {
    const double d = f.rows[r].lateral_m - f.rows[r - 1].lateral_m;
    CHECK(d > 0.0);  // next rows on the left (+y) by default
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(f.rows.size() - 1);
  const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
  CHECK(mean == Approx(0.5).margin(0.01));
  CHECK(stddev == Approx(0.05).margin(0.008));
}

TEST_CASE("plants follow their row with gaps inside the configured range", "[field]") {
  FieldConfig c = straight_config();
  const Field f = generate_field(c, 3);
  std::vector<std::vector<double>> xs(c.rows);
  for (const Plant& p : f.plants) {
    REQUIRE(p.row >= 0);
    CHECK(p.y_m == Approx(f.rows[p.row].lateral_m).margin(1e-9));
    CHECK(p.radius_m >= c.radius_min_m);
    CHECK(p.radius_m <= c.radius_max_m);
    CHECK(p.leaves >= c.leaves_min);
    CHECK(p.leaves <= c.leaves_max);
    xs[p.row].push_back(p.x_m);
  }
  for (const auto& row : xs) {
    REQUIRE(row.size() > 30);  // 5 m at 5-15 cm
    for (std::size_t k = 1; k < row.size(); ++k) {
      CHECK(row[k] - row[k - 1] >= c.gap_min_m - 1e-9);
      CHECK(row[k] - row[k - 1] <= c.gap_max_m + 1e-9);
    }
    CHECK(row.front() >= 0.0);
    CHECK(row.back() <= c.row_length_m);
  }
}

TEST_CASE("generation is reproducible for a seed and differs between seeds", "[field]") {
  FieldConfig c = straight_config();
  c.lateral_std_m = 0.01;
  c.weed_density_per_m2 = 2.0;
  const Field a = generate_field(c, 5), b = generate_field(c, 5), d = generate_field(c, 6);
  REQUIRE(a.plants.size() == b.plants.size());
  for (std::size_t k = 0; k < a.plants.size(); ++k) {
    CHECK(a.plants[k].x_m == b.plants[k].x_m);
    CHECK(a.plants[k].y_m == b.plants[k].y_m);
    CHECK(a.plants[k].radius_m == b.plants[k].radius_m);
  }
  bool differs = a.plants.size() != d.plants.size();
  for (std::size_t k = 0; !differs && k < a.plants.size(); ++k)
    differs = a.plants[k].x_m != d.plants[k].x_m;
  CHECK(differs);
}

TEST_CASE("missing plants and weeds", "[field]") {
  FieldConfig c = straight_config();
  const std::size_t all = generate_field(c, 9).plants.size();
  c.missing_probability = 0.5;
  const std::size_t half = generate_field(c, 9).plants.size();
  CHECK(static_cast<double>(half) == Approx(0.5 * all).epsilon(0.15));

  c.missing_probability = 0.0;
  c.weed_density_per_m2 = 10.0;
  const Field f = generate_field(c, 9);
  std::size_t weeds = 0;
  for (const Plant& p : f.plants) {
    if (p.row >= 0) continue;
    ++weeds;
    CHECK(p.radius_m >= c.weed_radius_min_m);
    CHECK(p.radius_m <= c.weed_radius_max_m);
  }
  const double lat_span = f.rows.back().lateral_m - f.rows.front().lateral_m + c.row_spacing_m;
  CHECK(static_cast<double>(weeds) == Approx(10.0 * c.row_length_m * lat_span).margin(1.0));
}

TEST_CASE("row shapes", "[field]") {
  FieldConfig c = straight_config();
  c.rows = 2;
  c.row_length_m = 20.0;
  SECTION("s_shape follows the sine") {
    c.shape = RowShape::kSShape;
    c.s_amplitude_m = 0.7;
    c.s_wavelength_m = 8.0;
    const Field f = generate_field(c, 1);
    for (std::size_t k = 0; k < f.rows[0].x_m.size(); k += 7) {
      const double x = f.rows[0].x_m[k];
      CHECK(f.rows[0].y_m[k] == Approx(0.7 * std::sin(2 * M_PI * x / 8.0)).margin(1e-9));
    }
  }
  SECTION("parabola has its vertex in the middle and ends level") {
    c.shape = RowShape::kParabola;
    c.parabola_curvature_1pm = 0.04;
    const Field f = generate_field(c, 1);
    const auto& y = f.rows[0].y_m;
    CHECK(y.front() == Approx(0.0).margin(1e-9));
    CHECK(y.back() == Approx(0.0).margin(1e-9));
    CHECK(y[y.size() / 2] == Approx(-0.5 * 0.04 * 100.0).margin(1e-6));
  }
  SECTION("arc is a circle of the given radius") {
    c.shape = RowShape::kArc;
    c.arc_radius_m = 15.0;
    const Field f = generate_field(c, 1);
    const double yc = std::sqrt(15.0 * 15.0 - 100.0);  // centre at (10, yc): y - yc = -sqrt(..)
    for (std::size_t k = 0; k < f.rows[0].x_m.size(); k += 13) {
      const double dx = f.rows[0].x_m[k] - 10.0, dy = f.rows[0].y_m[k] - yc;
      CHECK(std::hypot(dx, dy) == Approx(15.0).margin(1e-6));
    }
    c.arc_radius_m = 9.0;
    CHECK_THROWS_WITH(generate_field(c, 1), Catch::Contains("field.arc_radius_m"));
  }
  SECTION("next rows on the right") {
    c.next_rows_left = false;
    const Field f = generate_field(c, 1);
    CHECK(f.rows[1].lateral_m < f.rows[0].lateral_m);
  }
}

TEST_CASE("ground truth carries every plant and each row's centre curve", "[field]") {
  FieldConfig c = straight_config();
  c.weed_density_per_m2 = 1.0;
  const Field f = generate_field(c, 2);
  const cropnav::GroundTruth gt = f.ground_truth();
  CHECK(gt.rows.size() == f.rows.size());
  CHECK(gt.plants.size() == f.plants.size());
  CHECK(gt.rows[0].x_m.front() == 0.0);
  CHECK(gt.rows[0].x_m.back() == Approx(c.row_length_m));
  CHECK(gt.row_spacing_mean_m == c.row_spacing_m);
}
