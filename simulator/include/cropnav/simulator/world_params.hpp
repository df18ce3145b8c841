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

/// `light.*`: sun and sky. Overcast light is diffuse only (no direct sun, no cast shadows).
enum class Sky { kSun, kOvercast };
struct LightConfig {
  double sun_elevation_deg = 55.0;
  double sun_azimuth_deg = 135.0;  // from +x (east) counter-clockwise
  double ambient = 0.35;           // share of the light that is not direct sunlight
  Sky sky = Sky::kSun;
  bool shadows = true;  // cast shadows of the direct sun (none under an overcast sky)
  double intensity = 1.0;
  double color_temperature_k = 6500.0;  // of the direct (sun) or diffuse (overcast) light
};
LightConfig light_config_from(const ParamSet& world);

/// `soil.*`: the ground's colour and texture, ground litter, tramlines, wet patches and the
/// headland surface. Visual only: the physics and the ground truth do not see any of it.
enum class HeadlandSurface { kSoil, kCompacted, kGrass };
struct SoilConfig {
  double color_r = 0.47, color_g = 0.345, color_b = 0.24;  // mean albedo, linear 0..1
  double color_variation = 0.05;  // relative amplitude of the large-scale tint/moisture pattern
  double grain = 0.12;            // relative amplitude of the per-vertex (5 cm) grain
  double texture = 0.0;           // contrast of the fine clod texture (per pixel)
  double texture_tile_m = 0.32;   // side of the repeating clod texture (64 texels)
  double straw_density_per_m2 = 0.0;
  double straw_length_m = 0.08;  // mean length of a straw piece (0.5x to 1.5x)
  double stone_density_per_m2 = 0.0;
  double stone_size_min_m = 0.01;
  double stone_size_max_m = 0.04;
  int tramline_every_rows = 0;  // 0: none; else a wheel track in the gap after every N-th row
  double tramline_width_m = 0.25;
  double wet_fraction = 0.0;  // share of the ground covered by wet (dark) patches
  double wet_patch_size_m = 2.0;
  HeadlandSurface headland = HeadlandSurface::kSoil;
};

/// The whole `world` section.
struct WorldConfig {
  FieldConfig field;  // field.*, plants.*, weeds.*
  bool plants_collide = false;
  TerrainConfig terrain;
  StartConfig start;
  LightConfig light;
  SoilConfig soil;
};
/// From a world ParamSet validated against world_parameter_specs().
WorldConfig world_config_from(const ParamSet& world);
const ParamSpecs& world_parameter_specs();

/// The simulated camera's image formation beyond the pinhole render (`camera.*` keys of the
/// sim's `backend.params`); every default leaves the images as a plain render gives them. The
/// lens distortion is the robot's (its cameras' k1, k2, p1, p2), not a key here.
struct CameraEffectsConfig {
  double exposure_time_s = 0.0;  // motion blur: the shutter is open this long before capture
  int blur_samples = 6;          // sub-frames rendered over the exposure time
  double ae_target_level = 0.0;  // auto-exposure: target mean brightness (0 = off)
  double ae_time_constant_s = 0.5;
  double wb_drift_std = 0.0;  // stationary std of the log red and blue gains (0 = off)
  double wb_drift_time_s = 30.0;
  double full_well_e = 0.0;  // shot noise: electrons at level 255 (0 = off)
  double read_noise_levels = 0.0;
  int jpeg_quality = 0;  // 0 = no compression
};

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
  CameraEffectsConfig camera;
};
SimBackendConfig sim_backend_config_from(const ParamSet& params);
const ParamSpecs& backend_parameter_specs();

}  // namespace cropnav::sim
