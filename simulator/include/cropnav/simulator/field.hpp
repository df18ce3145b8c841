// Procedural crop field: rows of a given shape, plants along them, weeds between them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::sim {

enum class RowShape { kStraight, kSShape, kParabola, kArc };

struct FieldConfig {
  int rows = 8;
  double row_length_m = 20.0;
  double row_spacing_m = 0.5;
  double row_spacing_std_m = 0.05;
  RowShape shape = RowShape::kStraight;
  double s_amplitude_m = 0.5;
  double s_wavelength_m = 10.0;
  double parabola_curvature_1pm = 0.02;
  double arc_radius_m = 30.0;
  double headland_m = 1.5;
  bool next_rows_left = true;  // rows 1, 2, ... lie at +y (left of the robot's first pass)
  // Plants
  double gap_min_m = 0.05;
  double gap_max_m = 0.15;
  double lateral_std_m = 0.01;
  double radius_min_m = 0.04;
  double radius_max_m = 0.07;
  double missing_probability = 0.0;
  double height_ratio = 0.35;    // leaf arch height / leaf length
  double leaf_variation = 0.25;  // relative random variation of leaf length and angle
  int leaves_min = 4;
  int leaves_max = 7;
  // Weeds
  double weed_density_per_m2 = 0.0;
  double weed_radius_min_m = 0.01;
  double weed_radius_max_m = 0.03;
};

/// Reads the `field.*`, `plants.*` and `weeds.*` keys of a validated world ParamSet.
/// Throws std::invalid_argument naming the key when values contradict each other.
FieldConfig field_config_from(const ParamSet& world);

struct Plant {
  double x_m = 0.0, y_m = 0.0;  // centre on the ground, world frame
  double radius_m = 0.05;       // leaf length
  int row = -1;                 // -1: weed
  int leaves = 5;
  double rotation_rad = 0.0;
  double shade = 0.5;            // 0..1, picks the shade of green
  std::uint64_t shape_seed = 0;  // per-leaf variation
};

struct FieldRow {
  double lateral_m = 0.0;        // y of the row at its start, before the shape offset
  std::vector<double> x_m, y_m;  // centre curve, from the row start (x = 0) to its end
};

struct Field {
  FieldConfig config;
  std::vector<FieldRow> rows;
  std::vector<Plant> plants;                                          // crops first, then weeds
  double min_x_m = 0.0, max_x_m = 0.0, min_y_m = 0.0, max_y_m = 0.0;  // rows and plants
  /// Lateral offset of the row shape at distance x_m along the field.
  double shape_offset_m(double x_m) const;
  double shape_slope(double x_m) const;
  /// Signed lateral distance from (x, y) to the nearest row centre (along y).
  double distance_to_nearest_row_m(double x_m, double y_m) const;
  GroundTruth ground_truth() const;
};

/// Deterministic for (config, seed). Throws std::invalid_argument naming the key on bad input.
Field generate_field(const FieldConfig& config, std::uint64_t seed);

}  // namespace cropnav::sim
