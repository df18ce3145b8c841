// Terrain: flat at zero amplitude, bounded noise, reproducible, Bullet's triangulation.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/simulator/terrain.hpp"

using namespace cropnav::sim;

namespace {

Field small_field() {
  FieldConfig c;
  c.rows = 3;
  c.row_length_m = 3.0;
  return generate_field(c, 1);
}

}  // namespace

TEST_CASE("terrain is flat when the amplitude is zero", "[terrain]") {
  const Field f = small_field();
  TerrainConfig t;
  const Terrain g = generate_terrain(t, f, 4);
  CHECK(g.min_height_m == 0.0f);
  CHECK(g.max_height_m == 0.0f);
  CHECK(g.x0_m < -t.margin_m);
  CHECK(g.x_max_m() > f.max_x_m + t.margin_m);
}

TEST_CASE("terrain noise is bounded by the amplitude, varies and is reproducible", "[terrain]") {
  const Field f = small_field();
  TerrainConfig t;
  t.amplitude_m = 0.05;
  t.correlation_length_m = 1.0;
  const Terrain a = generate_terrain(t, f, 4), b = generate_terrain(t, f, 4),
                c = generate_terrain(t, f, 5);
  CHECK(a.heights == b.heights);
  CHECK(a.heights != c.heights);
  CHECK(a.max_height_m <= 0.05f);
  CHECK(a.min_height_m >= -0.05f);
  CHECK(a.max_height_m - a.min_height_m > 0.02f);
  t.seed = 123;  // an explicit terrain seed wins over the run seed
  CHECK(generate_terrain(t, f, 4).heights == generate_terrain(t, f, 5).heights);
}

TEST_CASE("height_at interpolates on Bullet's triangles", "[terrain]") {
  Terrain g;
  g.nx = g.ny = 2;
  g.resolution_m = 1.0;
  g.heights = {0.0f, 1.0f, 2.0f, 5.0f};  // (0,0) (1,0) (0,1) (1,1)
  CHECK(g.height_at(0.0, 0.0) == Approx(0.0));
  CHECK(g.height_at(1.0, 1.0) == Approx(5.0).margin(1e-4));
  // Lower triangle (0,0) (1,0) (0,1): plane h = x + 2y.
  CHECK(g.height_at(0.25, 0.25) == Approx(0.75));
  // Upper triangle (1,0) (0,1) (1,1): plane through those three points.
  CHECK(g.height_at(0.75, 0.75) == Approx(5.0 - 0.25 * (5.0 - 2.0) - 0.25 * (5.0 - 1.0)));
}

TEST_CASE("ridges raise the ground under the rows", "[terrain]") {
  const Field f = small_field();
  TerrainConfig t;
  t.ridge_height_m = 0.08;
  const Terrain g = generate_terrain(t, f, 4);
  const double y_row = f.rows[1].lateral_m;
  const double y_between = 0.5 * (f.rows[1].lateral_m + f.rows[2].lateral_m);
  CHECK(g.height_at(1.5, y_row) == Approx(0.08).margin(0.01));
  CHECK(g.height_at(1.5, y_between) < 0.02);
}
