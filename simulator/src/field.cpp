#include "cropnav/simulator/field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

namespace {

constexpr double kCurveStepM = 0.05;  // sampling of the row centre curves

// How a species grows with the growth stage g: mean reach radius0 + (close_fraction · row
// spacing - radius0) · g^exponent, leaf count leaves0 + leaves_per_stage · g.
struct StageCurve {
  double radius0_m;
  double close_fraction;
  double exponent;
  double leaves0;
  double leaves_per_stage;
};

const StageCurve& stage_curve(CropSpecies species) {
  static const StageCurve beet{0.02, 0.6, 1.3, 2.0, 12.0};
  static const StageCurve maize{0.03, 0.6, 1.2, 2.0, 10.0};
  static const StageCurve lettuce{0.025, 0.55, 1.2, 4.0, 14.0};
  switch (species) {
    case CropSpecies::kMaize:
      return maize;
    case CropSpecies::kLettuce:
      return lettuce;
    case CropSpecies::kBeet:
      break;
  }
  return beet;
}

// Maize without a growth stage: a young plant, about 2.7 times as tall as its leaves reach.
constexpr double kMaizeYoungHeightPerRadius = 2.7;

PlantShape crop_shape(CropSpecies species) {
  switch (species) {
    case CropSpecies::kMaize:
      return PlantShape::kMaize;
    case CropSpecies::kLettuce:
      return PlantShape::kLettuce;
    case CropSpecies::kBeet:
      break;
  }
  return PlantShape::kBeet;
}

// Poisson draw: Knuth's product of uniforms for small means, a rounded normal above (where the
// difference no longer matters for weed counts).
long poisson(Rng& rng, double mean) {
  if (mean <= 0.0) return 0;
  if (mean > 40.0) return std::max(0L, std::lround(rng.normal(mean, std::sqrt(mean))));
  const double limit = std::exp(-mean);
  long k = 0;
  double product = rng.uniform();
  while (product > limit) {
    ++k;
    product *= rng.uniform();
  }
  return k;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("world: " + message);
}

void validate(const FieldConfig& c) {
  require(c.rows >= 1, "field.rows must be at least 1");
  require(c.row_length_m > 0.0, "field.row_length_m must be positive");
  require(c.gap_min_m <= c.gap_max_m, "plants.gap_min_m (" + std::to_string(c.gap_min_m) +
                                          ") exceeds plants.gap_max_m (" +
                                          std::to_string(c.gap_max_m) + ")");
  require(c.radius_min_m <= c.radius_max_m, "plants.radius_min_m exceeds plants.radius_max_m");
  require(c.leaves_min <= c.leaves_max, "plants.leaves_min exceeds plants.leaves_max");
  require(c.weed_radius_min_m <= c.weed_radius_max_m,
          "weeds.radius_min_m exceeds weeds.radius_max_m");
  require(c.gap_run_min_m <= c.gap_run_max_m,
          "plants.gap_run_min_m (" + std::to_string(c.gap_run_min_m) +
              ") exceeds plants.gap_run_max_m (" + std::to_string(c.gap_run_max_m) + ")");
  const bool any_weeds = c.weed_density_per_m2 > 0.0 || c.weed_in_row_density_per_m2 > 0.0 ||
                         c.weed_patch_density_per_m2 > 0.0;
  require(!any_weeds || c.weed_share_rosette + c.weed_share_grass + c.weed_share_broadleaf +
                                c.weed_share_clover >
                            0.0,
          "weeds.share_rosette, share_grass, share_broadleaf and share_clover are all 0 but the "
          "field has weeds");
  require(!c.growth_stage || (*c.growth_stage >= 0.0 && *c.growth_stage <= 1.5),
          "crop.growth_stage (" + std::to_string(c.growth_stage.value_or(0.0)) +
              ") must lie in [0, 1.5]");
  if (c.shape == RowShape::kArc) {
    require(c.arc_radius_m > 0.5 * c.row_length_m,
            "field.arc_radius_m (" + std::to_string(c.arc_radius_m) +
                ") must exceed half of field.row_length_m (" + std::to_string(c.row_length_m) +
                ") for an arc");
  }
}

}  // namespace

PlantSizeRange plant_size_range(const FieldConfig& c) {
  PlantSizeRange r;
  if (!c.growth_stage) {
    r.radius_min_m = c.radius_min_m;
    r.radius_max_m = c.radius_max_m;
    r.leaves_min = c.leaves_min;
    r.leaves_max = c.leaves_max;
    r.height_per_radius = c.species == CropSpecies::kMaize ? kMaizeYoungHeightPerRadius : 0.0;
    return r;
  }
  const double g = *c.growth_stage;
  const StageCurve& s = stage_curve(c.species);
  // At g = 1 the mean reach is close_fraction of the row spacing (> 1/2: leaves of neighbouring
  // rows overlap); the exponent keeps young plants small for longer, as real growth does.
  const double mean_radius_m =
      s.radius0_m + (s.close_fraction * c.row_spacing_m - s.radius0_m) * std::pow(g, s.exponent);
  r.radius_min_m = mean_radius_m * (1.0 - c.size_variation);
  r.radius_max_m = mean_radius_m * (1.0 + c.size_variation);
  const int leaves = static_cast<int>(std::lround(s.leaves0 + s.leaves_per_stage * g));
  r.leaves_min = std::clamp(leaves - c.leaves_spread, 2, 32);
  r.leaves_max = std::clamp(leaves + c.leaves_spread, 2, 32);
  if (c.species == CropSpecies::kMaize) {
    // Maize height from seedling (8 cm) to about 1.2 m at canopy closure.
    r.height_per_radius = (0.08 + 1.1 * std::pow(g, 1.4)) / mean_radius_m;
  }
  return r;
}

PlantHeart plant_heart(const Plant& p, const FieldConfig& config) {
  double h_m = 0.0;
  switch (p.shape) {
    case PlantShape::kBeet:
    case PlantShape::kWeedRosette:
    case PlantShape::kWeedBroadleaf:
      h_m = 0.3 * config.height_ratio * p.radius_m;
      break;
    case PlantShape::kLettuce:
      h_m = 0.3 * p.radius_m;
      break;
    case PlantShape::kMaize:
      h_m = 0.5 * p.height_m;
      break;
    case PlantShape::kWeedGrass:
      h_m = 0.4 * p.height_m;
      break;
    case PlantShape::kWeedClover:
      h_m = 0.2 * p.radius_m;
      break;
  }
  PlantHeart heart;
  if (p.tilt_rad == 0.0) {
    heart.dz_m = h_m;
    return heart;
  }
  const double lean_m = h_m * std::sin(p.tilt_rad);
  heart.dx_m = lean_m * std::cos(p.tilt_azimuth_rad);
  heart.dy_m = lean_m * std::sin(p.tilt_azimuth_rad);
  heart.dz_m = h_m * std::cos(p.tilt_rad);
  return heart;
}

double Field::shape_offset_m(double x) const {
  const FieldConfig& c = config;
  const double half = 0.5 * c.row_length_m;
  switch (c.shape) {
    case RowShape::kStraight:
      return 0.0;
    case RowShape::kSShape:
      return c.s_amplitude_m * std::sin(2.0 * M_PI * x / c.s_wavelength_m);
    case RowShape::kParabola:
      // Vertex in the middle of the row, ends at the same lateral offset.
      return 0.5 * c.parabola_curvature_1pm * ((x - half) * (x - half) - half * half);
    case RowShape::kArc: {
      const double d = std::clamp(x - half, -c.arc_radius_m, c.arc_radius_m);
      return std::sqrt(c.arc_radius_m * c.arc_radius_m - half * half) -
             std::sqrt(c.arc_radius_m * c.arc_radius_m - d * d);
    }
  }
  return 0.0;
}

double Field::shape_slope(double x) const {
  const double h = 1e-4;
  return (shape_offset_m(x + h) - shape_offset_m(x - h)) / (2.0 * h);
}

double Field::distance_to_nearest_row_m(double x, double y) const {
  const double lateral = y - shape_offset_m(x);
  double best = 1e300;
  for (const FieldRow& row : rows) {
    const double d = lateral - row.lateral_m;
    if (std::fabs(d) < std::fabs(best)) best = d;
  }
  return best;
}

GroundTruth Field::ground_truth() const {
  GroundTruth gt;
  gt.row_spacing_mean_m = config.row_spacing_m;
  gt.headland_m = config.headland_m;
  for (const FieldRow& row : rows) gt.rows.push_back(GroundTruthRow{row.x_m, row.y_m});
  for (const Plant& p : plants)
    gt.plants.push_back(GroundTruthPlant{p.x_m, p.y_m, p.radius_m, p.row});
  return gt;
}

Field generate_field(const FieldConfig& config, std::uint64_t seed) {
  validate(config);
  Field field;
  field.config = config;
  const FieldConfig& c = config;

  // Row positions: each spacing drawn independently, never below a fifth of the mean so rows
  // keep their order.
  Rng spacing_rng(stream_seed(seed, "row_spacing"));
  const double side = c.next_rows_left ? 1.0 : -1.0;
  double lateral_m = 0.0;
  const int samples = std::max(2, static_cast<int>(std::ceil(c.row_length_m / kCurveStepM)) + 1);
  for (int r = 0; r < c.rows; ++r) {
    if (r > 0) {
      const double spacing =
          std::max(0.2 * c.row_spacing_m, spacing_rng.normal(c.row_spacing_m, c.row_spacing_std_m));
      lateral_m += side * spacing;
    }
    FieldRow row;
    row.lateral_m = lateral_m;
    for (int k = 0; k < samples; ++k) {
      const double x = c.row_length_m * k / (samples - 1);
      row.x_m.push_back(x);
      row.y_m.push_back(lateral_m + field.shape_offset_m(x));
    }
    field.rows.push_back(std::move(row));
  }

  // Plants: walk along each row's curve by arc length. Every candidate consumes the same
  // draws whether or not it ends up missing, so the missing probability does not move plants.
  // Growth, tilt, colour and gap runs draw from streams of their own, a fixed count per
  // candidate, so none of them moves a plant or changes another's draws.
  Rng plant_rng(stream_seed(seed, "plants"));
  Rng trait_rng(stream_seed(seed, "plant_traits"));
  Rng gap_rng(stream_seed(seed, "plant_gap_runs"));
  const PlantSizeRange size = plant_size_range(c);
  const PlantShape crop = crop_shape(c.species);
  for (int r = 0; r < c.rows; ++r) {
    double gap_run_end_m = -1.0;  // arc length where the current run of missing plants ends
    const FieldRow& row = field.rows[r];
    std::vector<double> arc(row.x_m.size(), 0.0);
    for (std::size_t k = 1; k < arc.size(); ++k) {
      arc[k] = arc[k - 1] + std::hypot(row.x_m[k] - row.x_m[k - 1], row.y_m[k] - row.y_m[k - 1]);
    }
    double s = 0.5 * plant_rng.uniform(c.gap_min_m, c.gap_max_m);
    std::size_t seg = 1;
    while (s <= arc.back()) {
      while (seg + 1 < arc.size() && arc[seg] < s) ++seg;
      const double t = (s - arc[seg - 1]) / std::max(1e-12, arc[seg] - arc[seg - 1]);
      const double dx = row.x_m[seg] - row.x_m[seg - 1];
      const double dy = row.y_m[seg] - row.y_m[seg - 1];
      const double len = std::max(1e-12, std::hypot(dx, dy));
      const double lateral_error = plant_rng.normal(0.0, 1.0) * c.lateral_std_m;
      Plant p;
      p.x_m = row.x_m[seg - 1] + t * dx - dy / len * lateral_error;
      p.y_m = row.y_m[seg - 1] + t * dy + dx / len * lateral_error;
      p.radius_m = plant_rng.uniform(size.radius_min_m, size.radius_max_m);
      p.row = r;
      p.leaves = plant_rng.uniform_int(size.leaves_min, size.leaves_max);
      p.rotation_rad = plant_rng.uniform(0.0, 2.0 * M_PI);
      p.shade = plant_rng.uniform();
      p.shape_seed = plant_rng.next();
      bool missing = plant_rng.uniform() < c.missing_probability;
      p.shape = crop;
      p.height_m = size.height_per_radius * p.radius_m;
      const double tilt_rad = std::fabs(trait_rng.normal()) * c.tilt_std_rad;
      const double tilt_azimuth_rad = trait_rng.uniform(0.0, 2.0 * M_PI);
      const double yellowing = c.yellowing * trait_rng.uniform(0.5, 1.5);
      if (c.tilt_std_rad > 0.0) {
        p.tilt_rad = tilt_rad;
        p.tilt_azimuth_rad = tilt_azimuth_rad;
      }
      p.yellowing = std::min(1.0, yellowing);
      const bool run_starts = gap_rng.uniform() < c.gap_run_probability;
      const double run_length_m = gap_rng.uniform(c.gap_run_min_m, c.gap_run_max_m);
      if (s < gap_run_end_m) {
        missing = true;
      } else if (run_starts) {
        gap_run_end_m = s + run_length_m;
        missing = true;
      }
      if (!missing) field.plants.push_back(p);
      s += plant_rng.uniform(c.gap_min_m, c.gap_max_m);
    }
  }

  // Field bounds (rows only), for the weeds and the terrain.
  field.min_x_m = 0.0;
  field.max_x_m = c.row_length_m;
  field.min_y_m = 1e300;
  field.max_y_m = -1e300;
  for (const FieldRow& row : field.rows) {
    for (double y : row.y_m) {
      field.min_y_m = std::min(field.min_y_m, y);
      field.max_y_m = std::max(field.max_y_m, y);
    }
  }

  // Weeds: uniform over the band covered by the rows (following the row shape), half a row
  // spacing beyond the outer rows.
  Rng weed_rng(stream_seed(seed, "weeds"));
  const double lat_lo =
      std::min(field.rows.front().lateral_m, field.rows.back().lateral_m) - 0.5 * c.row_spacing_m;
  const double lat_hi =
      std::max(field.rows.front().lateral_m, field.rows.back().lateral_m) + 0.5 * c.row_spacing_m;
  const double area_m2 = c.row_length_m * (lat_hi - lat_lo);
  const long weeds = std::lround(c.weed_density_per_m2 * area_m2);
  const std::size_t first_weed = field.plants.size();
  // The look of a weed at (x, y), from the draws of its own stream.
  auto make_weed = [&](Rng& rng, double x_m, double y_m) {
    Plant w;
    w.x_m = x_m;
    w.y_m = y_m;
    w.radius_m = rng.uniform(c.weed_radius_min_m, c.weed_radius_max_m);
    w.row = -1;
    w.leaves = rng.uniform_int(6, 10);
    w.rotation_rad = rng.uniform(0.0, 2.0 * M_PI);
    w.shade = rng.uniform();
    w.shape_seed = rng.next();
    w.shape = PlantShape::kWeedRosette;
    return w;
  };
  for (long k = 0; k < weeds; ++k) {
    const double x_m = weed_rng.uniform(0.0, c.row_length_m);
    const double y_m = weed_rng.uniform(lat_lo, lat_hi) + field.shape_offset_m(x_m);
    field.plants.push_back(make_weed(weed_rng, x_m, y_m));
  }

  // In-row weeds: uniform in a band along each row centre.
  Rng in_row_rng(stream_seed(seed, "weeds_in_row"));
  const long in_row_weeds = std::lround(c.weed_in_row_density_per_m2 * 2.0 * c.weed_in_row_band_m *
                                        c.row_length_m * c.rows);
  for (long k = 0; k < in_row_weeds; ++k) {
    const int r = in_row_rng.uniform_int(0, c.rows - 1);
    const double x_m = in_row_rng.uniform(0.0, c.row_length_m);
    const double y_m = field.rows[r].lateral_m + field.shape_offset_m(x_m) +
                       in_row_rng.uniform(-c.weed_in_row_band_m, c.weed_in_row_band_m);
    field.plants.push_back(make_weed(in_row_rng, x_m, y_m));
  }

  // Weed patches: a Thomas cluster process. Patch centres uniform over the band, a Poisson
  // number of weeds per patch, each offset N(0, patch_radius) in x and y; weeds that fall
  // outside the band are dropped.
  Rng patch_rng(stream_seed(seed, "weed_patches"));
  const long patches = std::lround(c.weed_patch_density_per_m2 * area_m2);
  for (long k = 0; k < patches; ++k) {
    const double cx_m = patch_rng.uniform(0.0, c.row_length_m);
    const double clat_m = patch_rng.uniform(lat_lo, lat_hi);
    const long members = poisson(patch_rng, c.weed_patch_mean_weeds);
    for (long m = 0; m < members; ++m) {
      const double x_m = cx_m + patch_rng.normal(0.0, c.weed_patch_radius_m);
      const double lat_m = clat_m + patch_rng.normal(0.0, c.weed_patch_radius_m);
      Plant w = make_weed(patch_rng, x_m, lat_m);
      if (x_m < 0.0 || x_m > c.row_length_m || lat_m < lat_lo || lat_m > lat_hi) continue;
      w.y_m = lat_m + field.shape_offset_m(x_m);
      field.plants.push_back(w);
    }
  }

  // Weed shapes, mixed by their shares; rosettes keep the look drawn above.
  Rng weed_shape_rng(stream_seed(seed, "weed_shapes"));
  const double share_total =
      c.weed_share_rosette + c.weed_share_grass + c.weed_share_broadleaf + c.weed_share_clover;
  for (std::size_t k = first_weed; k < field.plants.size(); ++k) {
    Plant& w = field.plants[k];
    const double pick = weed_shape_rng.uniform() * share_total;
    const double leaves_u = weed_shape_rng.uniform();
    const double height_u = weed_shape_rng.uniform();
    auto leaves_in = [&](int lo, int hi) {
      return lo + std::min(hi - lo, static_cast<int>(leaves_u * (hi - lo + 1)));
    };
    if (pick < c.weed_share_rosette) continue;
    if (pick < c.weed_share_rosette + c.weed_share_grass) {
      w.shape = PlantShape::kWeedGrass;
      w.leaves = leaves_in(3, 8);
      w.height_m = w.radius_m * (1.2 + 0.8 * height_u);
    } else if (pick < c.weed_share_rosette + c.weed_share_grass + c.weed_share_broadleaf) {
      w.shape = PlantShape::kWeedBroadleaf;
      w.leaves = leaves_in(2, 6);
    } else {
      w.shape = PlantShape::kWeedClover;
      w.leaves = leaves_in(3, 7);
    }
  }
  for (const Plant& p : field.plants) {
    field.min_y_m = std::min(field.min_y_m, p.y_m - p.radius_m);
    field.max_y_m = std::max(field.max_y_m, p.y_m + p.radius_m);
    field.min_x_m = std::min(field.min_x_m, p.x_m - p.radius_m);
    field.max_x_m = std::max(field.max_x_m, p.x_m + p.radius_m);
  }
  return field;
}

}  // namespace cropnav::sim
