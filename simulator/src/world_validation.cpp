#include "world_validation.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace cropnav::sim {
namespace {

// Per-part costs, measured with /usr/bin/time on `cropnav run` (Mesa llvmpipe): 20 rows of
// 100 m and of 1 km, plant gaps 0.1 m and 0.01 m, rendering and not; the differences give the
// cost per plant and per terrain grid point (an estimate 0-35 % above the peaks measured).
constexpr double kBytesPerPlant = 140.0;               // field, ground truth, true_view index
constexpr double kRenderBytesPerPlant = 70.0;          // the renderer's copy, chunk membership
constexpr double kBytesPerTerrainPoint = 12.0;         // heights, Bullet heightfield
constexpr double kRenderBytesPerTerrainPoint = 112.0;  // render mesh (vertices, indices)
// 2e5 colliding plants had reached 4.3 GB (and 8 CPU minutes) before the run got going.
constexpr double kBytesPerPlantBody = 20000.0;
constexpr double kFixedBytes = 80e6;        // process, plugins, Bullet world, robot
constexpr double kRenderFixedBytes = 70e6;  // Mesa, framebuffers, shaders
// Plant meshes (plant_mesh.cpp): 8 triangles per leaf plus an 8-sided hub, three 36-byte
// vertices per triangle; weeds have 6 to 10 leaves. The renderer keeps up to 128 chunks of
// 1 m x 1 m resident (renderer.cpp).
constexpr double kBytesPerTriangle = 3.0 * 36.0;
constexpr double kWeedMeanLeaves = 8.0;
constexpr double kResidentChunks = 128.0;
constexpr double kChunkAreaM2 = 1.0;
constexpr double kCurveStepM = 0.05;  // field.cpp samples the row curves this finely

std::string num(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", value);
  return text;
}
std::string metres(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f m", value);
  return text;
}
std::string megabytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.0f MB", bytes / 1e6);
  return text;
}

bool arc_ok(const FieldConfig& c) {
  return c.shape != RowShape::kArc || c.arc_radius_m > 0.5 * c.row_length_m;
}

struct RowCurve {
  double offset_min_m = 0.0, offset_max_m = 0.0;  // of the shape along the row
  double arc_length_m = 0.0;
};

// Samples the row shape as field.cpp does.
RowCurve row_curve(const FieldConfig& c) {
  Field shape;
  shape.config = c;
  RowCurve curve;
  const int samples = std::max(2, static_cast<int>(std::ceil(c.row_length_m / kCurveStepM)) + 1);
  double previous_y = shape.shape_offset_m(0.0);
  curve.offset_min_m = curve.offset_max_m = previous_y;
  for (int k = 1; k < samples; ++k) {
    const double x = c.row_length_m * k / (samples - 1);
    const double y = shape.shape_offset_m(x);
    curve.offset_min_m = std::min(curve.offset_min_m, y);
    curve.offset_max_m = std::max(curve.offset_max_m, y);
    curve.arc_length_m += std::hypot(c.row_length_m / (samples - 1), y - previous_y);
    previous_y = y;
  }
  return curve;
}

// Lateral positions (before the shape offset) of the outer rows at their mean spacing.
void rows_band(const FieldConfig& c, double& lo_m, double& hi_m) {
  const double last = (c.next_rows_left ? 1.0 : -1.0) * (c.rows - 1) * c.row_spacing_m;
  lo_m = std::min(0.0, last);
  hi_m = std::max(0.0, last);
}

}  // namespace

TerrainExtent expected_terrain_extent(const WorldConfig& world) {
  const FieldConfig& c = world.field;
  const RowCurve curve = row_curve(c);
  double lo = 0.0, hi = 0.0;
  rows_band(c, lo, hi);
  // Plants reach beyond the row lines by their offset and size, weeds half a spacing further.
  double reach = 3.0 * c.lateral_std_m + c.radius_max_m;
  if (c.weed_density_per_m2 > 0.0) {
    reach = std::max(reach, 0.5 * c.row_spacing_m + c.weed_radius_max_m);
  }
  const double border = c.headland_m + world.terrain.margin_m;
  TerrainExtent e;
  e.x0_m = -c.radius_max_m - border;
  e.x1_m = c.row_length_m + c.radius_max_m + border;
  e.y0_m = lo + curve.offset_min_m - reach - border;
  e.y1_m = hi + curve.offset_max_m + reach + border;
  const double res = world.terrain.resolution_m;
  e.points =
      (std::ceil((e.x1_m - e.x0_m) / res) + 1.0) * (std::ceil((e.y1_m - e.y0_m) / res) + 1.0);
  return e;
}

MemoryEstimate estimate_memory(const WorldConfig& world, bool render) {
  const FieldConfig& c = world.field;
  MemoryEstimate m;
  const RowCurve curve = row_curve(c);
  const double mean_gap_m = 0.5 * (c.gap_min_m + c.gap_max_m);
  const double present = 1.0 - c.missing_probability;
  m.crops = c.rows * (curve.arc_length_m / mean_gap_m) * present;
  m.weeds = c.weed_density_per_m2 * c.row_length_m * c.rows * c.row_spacing_m;
  const double plants = m.crops + m.weeds;
  m.terrain_points = expected_terrain_extent(world).points;

  m.terrain_bytes =
      m.terrain_points * (kBytesPerTerrainPoint + (render ? kRenderBytesPerTerrainPoint : 0.0));
  m.plant_bytes = plants * (kBytesPerPlant + (render ? kRenderBytesPerPlant : 0.0));
  if (world.plants_collide) m.plant_body_bytes = m.crops * kBytesPerPlantBody;
  if (render) {
    // The chunks near the robot: along a row every plant of it, across as many rows as a
    // chunk holds.
    const double rows_per_chunk = std::min<double>(c.rows, std::max(1.0, 1.0 / c.row_spacing_m));
    const double crops_per_chunk = present / mean_gap_m * rows_per_chunk * std::sqrt(kChunkAreaM2);
    const double weeds_per_chunk = c.weed_density_per_m2 * kChunkAreaM2;
    const double crop_leaves = 0.5 * (c.leaves_min + c.leaves_max);
    const double crop_mesh = (8.0 * crop_leaves + 8.0) * kBytesPerTriangle;
    const double weed_mesh = (8.0 * kWeedMeanLeaves + 8.0) * kBytesPerTriangle;
    const double share = std::min(
        1.0, kResidentChunks * (crops_per_chunk + weeds_per_chunk) / std::max(1.0, plants));
    m.plant_geometry_bytes = share * (m.crops * crop_mesh + m.weeds * weed_mesh);
  }
  m.total_bytes = kFixedBytes + (render ? kRenderFixedBytes : 0.0) + m.terrain_bytes +
                  m.plant_bytes + m.plant_body_bytes + m.plant_geometry_bytes;
  return m;
}

double default_memory_limit_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 4e9;  // unknown: a small machine's share
  return 0.5 * static_cast<double>(pages) * static_cast<double>(page_size);
}

std::vector<ParamIssue> validate_world(const WorldConfig& world, const RobotDescription& robot,
                                       bool render, double memory_limit_bytes) {
  const FieldConfig& c = world.field;
  std::vector<ParamIssue> issues;
  auto order = [&](const char* min_key, double min, const char* max_key, double max,
                   const char* unit) {
    if (min <= max) return;
    issues.push_back({min_key,
                      num(min) + unit + " exceeds " + max_key + " (" + num(max) + unit +
                          "); the smallest must not be above the largest",
                      {max_key}});
  };
  order("plants.gap_min_m", c.gap_min_m, "plants.gap_max_m", c.gap_max_m, " m");
  order("plants.radius_min_m", c.radius_min_m, "plants.radius_max_m", c.radius_max_m, " m");
  order("plants.leaves_min", c.leaves_min, "plants.leaves_max", c.leaves_max, "");
  order("weeds.radius_min_m", c.weed_radius_min_m, "weeds.radius_max_m", c.weed_radius_max_m, " m");
  order("plants.gap_run_min_m", c.gap_run_min_m, "plants.gap_run_max_m", c.gap_run_max_m, " m");
  order("soil.stone_size_min_m", world.soil.stone_size_min_m, "soil.stone_size_max_m",
        world.soil.stone_size_max_m, " m");
  const bool any_weeds = c.weed_density_per_m2 > 0.0 || c.weed_in_row_density_per_m2 > 0.0 ||
                         c.weed_patch_density_per_m2 > 0.0;
  if (any_weeds &&
      !(c.weed_share_rosette + c.weed_share_grass + c.weed_share_broadleaf + c.weed_share_clover >
        0.0)) {
    issues.push_back({"weeds.share_rosette",
                      "all four weed shape shares are 0 but the field has weeds; give at least "
                      "one shape a share",
                      {"weeds.share_grass", "weeds.share_broadleaf", "weeds.share_clover"}});
  }
  if (!arc_ok(c)) {
    issues.push_back({"field.arc_radius_m",
                      num(c.arc_radius_m) + " m must exceed half of field.row_length_m (" +
                          num(0.5 * c.row_length_m) + " m) for field.shape arc",
                      {"field.row_length_m", "field.shape"}});
    return issues;  // the shape is undefined: nothing below can be computed
  }
  if (world.start.row >= c.rows) {
    issues.push_back({"start.row",
                      std::to_string(world.start.row) + " is not a row of a field with " +
                          std::to_string(c.rows) + " rows (field.rows; rows count from 0)",
                      {"field.rows"}});
  }

  // The terrain grid start() would build (it refuses more than 64e6 points).
  const TerrainExtent terrain = expected_terrain_extent(world);
  if (terrain.points > 64e6) {
    issues.push_back({"terrain.resolution_m",
                      "a terrain grid of " + num(terrain.points) + " points at " +
                          num(world.terrain.resolution_m) + " m over " +
                          num(terrain.x1_m - terrain.x0_m) + " m x " +
                          num(terrain.y1_m - terrain.y0_m) +
                          " m is larger than the 64e6 allowed; raise terrain.resolution_m or "
                          "make the field smaller",
                      {"field.row_length_m", "field.rows", "field.row_spacing_m"}});
  }

  // The start pose against the smallest terrain start() can build: rows only (plants only
  // widen it), at their mean spacing, with the metre of inset start() keeps.
  if (world.start.row < c.rows) {
    Field shape;
    shape.config = c;
    const double side = c.next_rows_left ? 1.0 : -1.0;
    const double heading = std::atan(shape.shape_slope(0.0));
    const double row_y = side * world.start.row * c.row_spacing_m + shape.shape_offset_m(0.0);
    const StartConfig& s = world.start;
    const double x = -s.distance_m * std::cos(heading) - s.lateral_offset_m * std::sin(heading);
    const double y =
        row_y - s.distance_m * std::sin(heading) + s.lateral_offset_m * std::cos(heading);
    const RowCurve curve = row_curve(c);
    double lo = 0.0, hi = 0.0;
    rows_band(c, lo, hi);
    const double border = c.headland_m + world.terrain.margin_m, inset = 1.0;
    const double x0 = -border + inset, x1 = c.row_length_m + border - inset;
    const double y0 = lo + curve.offset_min_m - border + inset;
    const double y1 = hi + curve.offset_max_m + border - inset;
    if (x < x0 || x > x1 || y < y0 || y > y1) {
      issues.push_back(
          {"start.distance_m",
           "the start pose (" + num(x) + ", " + num(y) +
               ") m lies outside the terrain's inner area x " + num(x0) + ".." + num(x1) +
               " m, y " + num(y0) + ".." + num(y1) +
               " m; shorten start.distance_m or start.lateral_offset_m, or raise "
               "field.headland_m or terrain.margin_m",
           {"start.lateral_offset_m", "start.yaw_deg", "field.headland_m", "terrain.margin_m"}});
    }
  }

  // The robot straddles the row it follows; each wheel must run in a furrow, clear of every
  // row's stems (within two plants.lateral_std_m of the row line, at the mean spacing).
  if (c.rows > 1) {
    const double half_width = 0.5 * robot.wheel_width_m;
    const double wheel_m = 0.5 * robot.track_m;
    const double stems_m = 2.0 * c.lateral_std_m;
    const double inner = wheel_m - half_width, outer = wheel_m + half_width;
    int hit_row = 0;
    for (int k = 0; k < c.rows && hit_row == 0; ++k) {
      const double row_m = k * c.row_spacing_m;
      if (row_m + stems_m > inner && row_m - stems_m < outer) hit_row = k == 0 ? -1 : k;
    }
    if (hit_row != 0) {
      const std::string name = robot.name.empty() ? "the robot" : robot.name;
      std::string what = name + "'s wheels (track " + metres(robot.track_m) + ", " +
                         metres(robot.wheel_width_m) + " wide) run " + metres(inner) + " to " +
                         metres(outer) + " either side of the row the robot follows, ";
      what += hit_row < 0 ? std::string("over that row's own stems")
                          : "over row " + std::to_string(hit_row) + " at " +
                                metres(hit_row * c.row_spacing_m);
      what += " (stems within " + metres(stems_m) +
              " of a row line, 2 x plants.lateral_std_m); with the wheels between the row and "
              "its neighbours this robot needs a row spacing of at least " +
              metres(std::ceil((outer + stems_m) * 1000.0 - 1e-9) / 1000.0);
      issues.push_back({"field.row_spacing_m", what, {"field.rows", "plants.lateral_std_m"}});
    }
  }

  if (memory_limit_bytes > 0.0) {
    const MemoryEstimate m = estimate_memory(world, render);
    if (m.total_bytes > memory_limit_bytes) {
      // Blamed on what dominates, located at whatever of it the scenario sets.
      const double weed_share = m.weeds / std::max(1.0, m.crops + m.weeds);
      const char* key = m.terrain_bytes > m.plant_bytes + m.plant_geometry_bytes
                            ? "terrain.resolution_m"
                        : weed_share > 0.5 ? "weeds.density_per_m2"
                                           : "plants.gap_min_m";
      issues.push_back(
          {key,
           "this world needs about " + megabytes(m.total_bytes) + " (" + num(m.crops) +
               " plants, " + num(m.weeds) + " weeds: " + megabytes(m.plant_bytes) + " records, " +
               megabytes(m.plant_geometry_bytes) + " meshes, " + megabytes(m.plant_body_bytes) +
               " bodies; terrain " + num(m.terrain_points) +
               " points: " + megabytes(m.terrain_bytes) + "), more than the limit of " +
               megabytes(memory_limit_bytes) +
               " (backend.params.memory_limit_mb, default half the physical memory); make the "
               "field smaller or sparser (field.rows, field.row_length_m, plants.gap_min_m, "
               "weeds.density_per_m2, terrain.resolution_m) or raise the limit",
           {"plants.gap_min_m", "plants.gap_max_m", "weeds.density_per_m2", "field.row_length_m",
            "field.rows", "terrain.resolution_m"}});
    }
  }
  return issues;
}

}  // namespace cropnav::sim
