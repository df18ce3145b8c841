// Procedural crop field: rows of a given shape, plants along them, weeds between them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::sim {

enum class RowShape { kStraight, kSShape, kParabola, kArc };

/// The crop's species: its leaf shape and how it grows.
enum class CropSpecies { kBeet, kMaize, kLettuce };

/// What a plant looks like: the crop species or a weed shape.
enum class PlantShape {
  kBeet,           // rosette of lanceolate leaves arching along the midrib
  kMaize,          // stem with alternating strap leaves arching up and out, drooping tips
  kLettuce,        // rosette of broad rounded cupped leaves
  kWeedRosette,    // small rosette of narrow leaves
  kWeedGrass,      // tuft of thin blades
  kWeedBroadleaf,  // few broad ovate leaves
  kWeedClover,     // trifoliate leaves of round leaflets, flat on the ground
};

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
  double tilt_std_rad = 0.0;  // lean of a plant from vertical: |N(0, std)|, direction uniform
  double yellowing = 0.0;     // mean share of yellowing (0 healthy green ... 1 yellow)
  // Runs of missing plants: at a plant position a run starts with gap_run_probability and
  // empties the row for a length U(gap_run_min_m, gap_run_max_m).
  double gap_run_probability = 0.0;
  double gap_run_min_m = 0.3;
  double gap_run_max_m = 1.0;
  // Crop species and growth stage. Growth stage unset: plants.radius_*, plants.leaves_* are
  // used as given; set (0 seedling ... 1 closed canopy): they follow from the stage.
  CropSpecies species = CropSpecies::kBeet;
  std::optional<double> growth_stage;
  double size_variation = 0.25;  // growth stage set: plant radius in mean · (1 ± this)
  int leaves_spread = 1;         // growth stage set: leaf count in stage's count ± this
  // Weeds
  double weed_density_per_m2 = 0.0;
  double weed_radius_min_m = 0.01;
  double weed_radius_max_m = 0.03;
  double weed_in_row_density_per_m2 = 0.0;  // per m² of the band along the rows
  double weed_in_row_band_m = 0.05;         // half-width of that band
  double weed_patch_density_per_m2 = 0.0;   // patch centres per m² of field
  double weed_patch_radius_m = 0.3;         // standard deviation of a weed's offset in a patch
  double weed_patch_mean_weeds = 15.0;      // mean (Poisson) number of weeds per patch
  // Relative shares of the weed shapes (normalised).
  double weed_share_rosette = 1.0;
  double weed_share_grass = 0.0;
  double weed_share_broadleaf = 0.0;
  double weed_share_clover = 0.0;
};

/// Per-plant size ranges at the configured growth stage (or the plants.* values without one).
struct PlantSizeRange {
  double radius_min_m = 0.0, radius_max_m = 0.0;
  int leaves_min = 0, leaves_max = 0;
  double height_per_radius = 0.0;  // maize: plant height / leaf reach (0: rosette species)
};
PlantSizeRange plant_size_range(const FieldConfig& config);

/// Reads the `field.*`, `plants.*` and `weeds.*` keys of a validated world ParamSet.
/// Throws std::invalid_argument naming the key when values contradict each other.
FieldConfig field_config_from(const ParamSet& world);

struct Plant {
  double x_m = 0.0, y_m = 0.0;  // centre on the ground, world frame
  double radius_m = 0.05;       // leaf length (rosettes); horizontal leaf reach (maize, grass)
  int row = -1;                 // -1: weed
  int leaves = 5;
  double rotation_rad = 0.0;
  double shade = 0.5;            // 0..1, picks the shade of green
  std::uint64_t shape_seed = 0;  // per-leaf variation
  PlantShape shape = PlantShape::kBeet;
  double height_m = 0.0;          // top above the ground (maize, grass; 0 for the others)
  double tilt_rad = 0.0;          // lean from vertical about the plant's base
  double tilt_azimuth_rad = 0.0;  // direction the top leans to, from +x
  double yellowing = 0.0;         // 0 green ... 1 yellow
};

/// Offset from a plant's base to its heart, where a camera sees the middle of the plant (the
/// rosette's heart, half a maize plant's height), tilt included.
struct PlantHeart {
  double dx_m = 0.0, dy_m = 0.0, dz_m = 0.0;
};
PlantHeart plant_heart(const Plant& p, const FieldConfig& config);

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
