#include "cropnav/simulator/field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cropnav/simulator/rng.hpp"

namespace cropnav::sim {

namespace {

constexpr double kCurveStepM = 0.05;  // sampling of the row centre curves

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
  if (c.shape == RowShape::kArc) {
    require(c.arc_radius_m > 0.5 * c.row_length_m,
            "field.arc_radius_m (" + std::to_string(c.arc_radius_m) +
                ") must exceed half of field.row_length_m (" + std::to_string(c.row_length_m) +
                ") for an arc");
  }
}

}  // namespace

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
  Rng plant_rng(stream_seed(seed, "plants"));
  for (int r = 0; r < c.rows; ++r) {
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
      p.radius_m = plant_rng.uniform(c.radius_min_m, c.radius_max_m);
      p.row = r;
      p.leaves = plant_rng.uniform_int(c.leaves_min, c.leaves_max);
      p.rotation_rad = plant_rng.uniform(0.0, 2.0 * M_PI);
      p.shade = plant_rng.uniform();
      p.shape_seed = plant_rng.next();
      const bool missing = plant_rng.uniform() < c.missing_probability;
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
  for (long k = 0; k < weeds; ++k) {
    Plant w;
    w.x_m = weed_rng.uniform(0.0, c.row_length_m);
    w.y_m = weed_rng.uniform(lat_lo, lat_hi) + field.shape_offset_m(w.x_m);
    w.radius_m = weed_rng.uniform(c.weed_radius_min_m, c.weed_radius_max_m);
    w.row = -1;
    w.leaves = weed_rng.uniform_int(6, 10);
    w.rotation_rad = weed_rng.uniform(0.0, 2.0 * M_PI);
    w.shade = weed_rng.uniform();
    w.shape_seed = weed_rng.next();
    field.plants.push_back(w);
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
