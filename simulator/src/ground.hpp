// The ground's appearance for the renderer: soil colour per terrain vertex (tint, grain,
// tramlines, wet patches, headland), the fine clod texture, stones and straw lying on the
// ground, and the colour of light of a given colour temperature. Visual only.
#pragma once

#include <cstdint>
#include <vector>

#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/terrain.hpp"
#include "cropnav/simulator/world_params.hpp"
#include "plant_mesh.hpp"

namespace cropnav::sim {

/// RGB of a black body at `kelvin` relative to 6500 K (about white), scaled to unit luma
/// (Rec. 709 weights) so the colour temperature tints the light without changing its brightness.
void light_color(double kelvin, float rgb[3]);

/// Soil colour of the terrain grid points, fixed for (config, field, seed).
class SoilPainter {
 public:
  SoilPainter(const SoilConfig& config, const Field& field, const Terrain& terrain,
              std::uint64_t seed);
  /// Albedo of grid point (i, j) at world (x, y), and how strongly the fine texture shows
  /// there (0..1: smooth wheel tracks and wet soil show less of it).
  void paint(double x_m, double y_m, int i, int j, float rgb[3], float& texture_weight) const;

 private:
  double wet_noise(double x_m, double y_m) const;
  double tramline_weight(double x_m, double y_m) const;
  double headland_weight(double x_m) const;
  SoilConfig config_;
  const Field* field_;
  std::uint64_t wet_seed_ = 0;
  double wet_threshold_ = 2.0;      // noise above it is wet; above any value: no wet patches
  std::vector<double> tramline_y_;  // lateral offsets of the wheel tracks (before the shape)
};

/// The 64 x 64 clod texture (one byte per texel, mean about 128), periodic at its edges.
std::vector<std::uint8_t> clod_texture(std::uint64_t seed);
constexpr int kClodTexturePx = 64;

/// Stones and straw of the 1 m cell (cx, cy) of the ground grid that starts at (x0, y0):
/// drawn from their own stream of `seed` per cell, so a cell's items are the same whenever
/// they are rebuilt and none of the field's draws moves. Grows `box` to hold them.
void append_ground_items(std::vector<Vertex>& out, Aabb& box, const SoilConfig& config,
                         const Terrain& terrain, std::uint64_t seed, double x0_m, double y0_m,
                         double cell_m, int cx, int cy);

}  // namespace cropnav::sim
