// The keys of a scenario's `world` section (declared by the sim backend) and of its own
// `backend.params`.
#pragma once

#include "cropnav/core/params.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav::sim {

const ParamSpecs& world_parameter_specs();
const ParamSpecs& backend_parameter_specs();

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

}  // namespace cropnav::sim
