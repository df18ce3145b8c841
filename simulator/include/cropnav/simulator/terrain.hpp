// Height map of the ground: multi-octave value noise plus optional ridges along the rows.
// The same grid and triangulation feed the Bullet heightfield and the renderer, so what the
// wheels touch is what the cameras see.
#pragma once

#include <cstdint>
#include <vector>

#include "cropnav/core/params.hpp"
#include "cropnav/simulator/field.hpp"

namespace cropnav::sim {

struct TerrainConfig {
  double amplitude_m = 0.0;           // peak height of the noise; 0 = flat
  double correlation_length_m = 1.0;  // wavelength of the coarsest octave
  int octaves = 4;
  double resolution_m = 0.05;   // grid spacing
  double ridge_height_m = 0.0;  // raised beds under the rows; 0 = none
  double margin_m = 3.0;        // ground beyond the headland on every side
  std::int64_t seed = -1;       // -1: derived from the run seed
};

TerrainConfig terrain_config_from(const ParamSet& world);

struct Terrain {
  int nx = 0, ny = 0;  // grid points along x and y
  double x0_m = 0.0, y0_m = 0.0;
  double resolution_m = 0.05;
  std::vector<float> heights;  // heights[j * nx + i] at (x0 + i*res, y0 + j*res)
  float min_height_m = 0.0f, max_height_m = 0.0f;

  double x_max_m() const { return x0_m + (nx - 1) * resolution_m; }
  double y_max_m() const { return y0_m + (ny - 1) * resolution_m; }
  float at(int i, int j) const { return heights[static_cast<std::size_t>(j) * nx + i]; }
  bool contains(double x_m, double y_m, double inset_m = 0.0) const;
  /// Height on the triangulated surface (Bullet's default quad split: the diagonal from
  /// (i+1, j) to (i, j+1)). Clamped to the grid outside.
  double height_at(double x_m, double y_m) const;
  /// Unit normal of the smooth (central-difference) surface at grid point (i, j).
  void normal_at(int i, int j, float n[3]) const;
};

/// Covers the field plus headland plus margin. Deterministic for (config, field, seed).
Terrain generate_terrain(const TerrainConfig& config, const Field& field, std::uint64_t seed);

}  // namespace cropnav::sim
