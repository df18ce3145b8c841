#include "cropnav/simulator/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

namespace {

// Lattice value in [-1, 1] of octave `octave` at integer point (ix, iy): a hash, so the noise
// does not depend on the grid it is sampled on.
double lattice(std::uint64_t seed, int octave, std::int64_t ix, std::int64_t iy) {
  const std::uint64_t h = mix64(
      seed ^ mix64(static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
                   mix64(static_cast<std::uint64_t>(iy) + 0x632BE59BD9B4E019ull * (octave + 1))));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

double value_noise(std::uint64_t seed, int octave, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = fade(x - fx), ty = fade(y - fy);
  const double a = lattice(seed, octave, ix, iy), b = lattice(seed, octave, ix + 1, iy);
  const double c = lattice(seed, octave, ix, iy + 1), d = lattice(seed, octave, ix + 1, iy + 1);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

}  // namespace

bool Terrain::contains(double x, double y, double inset) const {
  return x >= x0_m + inset && x <= x_max_m() - inset && y >= y0_m + inset && y <= y_max_m() - inset;
}

double Terrain::height_at(double x, double y) const {
  const double gx = std::clamp((x - x0_m) / resolution_m, 0.0, nx - 1.000001);
  const double gy = std::clamp((y - y0_m) / resolution_m, 0.0, ny - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double fx = gx - i, fy = gy - j;
  const double h00 = at(i, j), h10 = at(i + 1, j), h01 = at(i, j + 1), h11 = at(i + 1, j + 1);
  if (fx + fy <= 1.0) return h00 + fx * (h10 - h00) + fy * (h01 - h00);
  return h11 + (1.0 - fx) * (h01 - h11) + (1.0 - fy) * (h10 - h11);
}

void Terrain::normal_at(int i, int j, float n[3]) const {
  const int i0 = std::max(0, i - 1), i1 = std::min(nx - 1, i + 1);
  const int j0 = std::max(0, j - 1), j1 = std::min(ny - 1, j + 1);
  const double dhdx = (at(i1, j) - at(i0, j)) / ((i1 - i0) * resolution_m);
  const double dhdy = (at(i, j1) - at(i, j0)) / ((j1 - j0) * resolution_m);
  const double len = std::sqrt(dhdx * dhdx + dhdy * dhdy + 1.0);
  n[0] = static_cast<float>(-dhdx / len);
  n[1] = static_cast<float>(-dhdy / len);
  n[2] = static_cast<float>(1.0 / len);
}

Terrain generate_terrain(const TerrainConfig& c, const Field& field, std::uint64_t seed) {
  if (c.resolution_m <= 0.0) throw std::invalid_argument("world: terrain.resolution_m must be > 0");
  Terrain t;
  t.resolution_m = c.resolution_m;
  const double border = field.config.headland_m + c.margin_m;
  t.x0_m = field.min_x_m - border;
  t.y0_m = field.min_y_m - border;
  t.nx = static_cast<int>(std::ceil((field.max_x_m + border - t.x0_m) / c.resolution_m)) + 1;
  t.ny = static_cast<int>(std::ceil((field.max_y_m + border - t.y0_m) / c.resolution_m)) + 1;
  if (static_cast<double>(t.nx) * t.ny > 64e6) {
    throw std::invalid_argument("world: terrain grid of " + std::to_string(t.nx) + " x " +
                                std::to_string(t.ny) +
                                " points is too large; raise terrain.resolution_m");
  }
  t.heights.assign(static_cast<std::size_t>(t.nx) * t.ny, 0.0f);
  const std::uint64_t noise_seed =
      c.seed >= 0 ? static_cast<std::uint64_t>(c.seed) : stream_seed(seed, "terrain");
  double norm = 0.0;
  for (int o = 0; o < c.octaves; ++o) norm += std::pow(0.5, o);
  const double spacing = field.config.row_spacing_m;
  for (int j = 0; j < t.ny; ++j) {
    const double y = t.y0_m + j * c.resolution_m;
    for (int i = 0; i < t.nx; ++i) {
      const double x = t.x0_m + i * c.resolution_m;
      double h = 0.0;
      if (c.amplitude_m > 0.0) {
        double n = 0.0;
        for (int o = 0; o < c.octaves; ++o) {
          const double freq = std::pow(2.0, o) / c.correlation_length_m;
          n += std::pow(0.5, o) * value_noise(noise_seed, o, x * freq, y * freq);
        }
        h += c.amplitude_m * n / norm;
      }
      if (c.ridge_height_m > 0.0 && x >= field.min_x_m && x <= field.max_x_m) {
        // Raised bed: cos^2 profile, highest under the row centre, zero half a spacing away.
        const double d = std::fabs(field.distance_to_nearest_row_m(x, y));
        if (d < 0.5 * spacing) {
          const double c2 = std::cos(M_PI * d / spacing);
          h += c.ridge_height_m * c2 * c2;
        }
      }
      t.heights[static_cast<std::size_t>(j) * t.nx + i] = static_cast<float>(h);
    }
  }
  const auto [lo, hi] = std::minmax_element(t.heights.begin(), t.heights.end());
  t.min_height_m = *lo;
  t.max_height_m = *hi;
  return t;
}

}  // namespace cropnav::sim
