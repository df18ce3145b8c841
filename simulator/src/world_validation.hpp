// The sim backend's load-time checks of a world: the rules across keys that field, terrain and
// start-pose generation rely on, whether the robot's wheels fit between the rows, and an
// estimate of the memory a run will need. All from the configuration alone (no seed, nothing
// generated), so `cropnav check` answers in milliseconds whatever the field's size.
#pragma once

#include <cstdint>
#include <vector>

#include "cropnav/core/plugin.hpp"
#include "cropnav/core/types.hpp"
#include "cropnav/simulator/world_params.hpp"

namespace cropnav::sim {

/// What a run of `world` will hold in memory, by part. Counts are expected values: the rows'
/// spacings, the plant gaps and the weeds are drawn per seed.
struct MemoryEstimate {
  double crops = 0.0;  // plants in rows (missing ones left out)
  double weeds = 0.0;
  double terrain_points = 0.0;        // height-map grid points
  double terrain_bytes = 0.0;         // height map, Bullet heightfield, render mesh
  double plant_bytes = 0.0;           // per-plant records (field, ground truth, indices)
  double plant_body_bytes = 0.0;      // Bullet bodies when plants.collide
  double plant_geometry_bytes = 0.0;  // renderer meshes of the plant chunks kept resident
  double total_bytes = 0.0;           // the above plus the fixed cost of a run
};

/// `render`: whether the renderer will run (backend.params.render).
MemoryEstimate estimate_memory(const WorldConfig& world, bool render);

/// Half the machine's physical memory: the default of backend.params.memory_limit_mb.
double default_memory_limit_bytes();

/// The extent start() will give the terrain, from the rows at their mean spacing.
struct TerrainExtent {
  double x0_m = 0.0, x1_m = 0.0, y0_m = 0.0, y1_m = 0.0;
  double points = 0.0;  // grid points
};
TerrainExtent expected_terrain_extent(const WorldConfig& world);

/// Every issue of `world` for `robot` (empty: start() will accept it). memory_limit_bytes <= 0:
/// no memory check.
std::vector<ParamIssue> validate_world(const WorldConfig& world, const RobotDescription& robot,
                                       bool render, double memory_limit_bytes);

}  // namespace cropnav::sim
