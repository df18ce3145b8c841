// The keys of a scenario's `world` section (declared by the sim backend) and of its own
// `backend.params`: each declared once, in the visit functions of world_params.cpp, with the
// defaults of the structs' member initialisers.
#pragma once

#include <string>

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"
#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/terrain.hpp"

namespace cropnav::sim {

/// Where the robot starts: `start.*` keys of the world, relative to the first row's start.
struct StartConfig {
  int row = 0;
  double distance_m = 0.5;  // robot origin this far before the row start
  double lateral_offset_m = 0.0;
  double yaw_deg = 0.0;
};
StartConfig start_config_from(const ParamSet& world);

struct LightConfig {
  double sun_elevation_deg = 55.0;
  double sun_azimuth_deg = 135.0;  // from +x (east) counter-clockwise
  double ambient = 0.35;
};
LightConfig light_config_from(const ParamSet& world);

/// The whole `world` section.
struct WorldConfig {
  FieldConfig field;  // field.*, plants.*, weeds.*
  bool plants_collide = false;
  TerrainConfig terrain;
  StartConfig start;
  LightConfig light;
};
/// From a world ParamSet validated against world_parameter_specs().
WorldConfig world_config_from(const ParamSet& world);
const ParamSpecs& world_parameter_specs();

/// The sim backend's own `backend.params`.
struct SimBackendConfig {
  double physics_rate_hz = 240.0;
  int solver_iterations = 20;
  double settle_time_s = 0.5;
  bool velocity_feedback = true;
  std::string egl_platform = "auto";
  double exposure_std = 0.0;
  double image_noise_std = 0.0;
  double near_clip_m = 0.03;
  double far_clip_m = 30.0;
  bool render = true;  // false: no EGL, uniform frames (render-free mode)
  // Load-time refusal of worlds estimated to need more memory; 0: half the physical memory.
  double memory_limit_mb = 0.0;
};
SimBackendConfig sim_backend_config_from(const ParamSet& params);
const ParamSpecs& backend_parameter_specs();

}  // namespace cropnav::sim
