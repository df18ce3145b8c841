// The keys of a scenario's `world` section (declared by the sim backend) and of its own
// `backend.params`: each declared once, in the visit functions of world_params.cpp, with the
// defaults of the structs' member initialisers.
#pragma once

#include <optional>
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

/// Sensor and actuator faults: `faults.*` keys of the world, all off by default. Times are on
/// the backend clock (0 when the run starts); an absent `*_from_s` leaves that fault off.
struct FaultsConfig {
  enum class Cameras { kBoth, kFront, kBack };
  enum class Blackout { kNone, kBlack };  // no frames at all, or black frames with stamps
  enum class Wheel { kNone, kLeft, kRight };
  Cameras cameras = Cameras::kBoth;  // the cameras the frame faults below act on
  double frame_latency_s = 0.0;
  double frame_drop_probability = 0.0;
  std::optional<double> freeze_from_s;
  double freeze_duration_s = 0.0;  // 0: frozen for good
  std::optional<double> blackout_from_s;
  double blackout_duration_s = 1.0;
  Blackout blackout = Blackout::kNone;
  bool camera_dead = false;  // the cameras above never deliver a frame
  double command_latency_s = 0.0;
  Wheel stuck_wheel = Wheel::kNone;
  double stuck_wheel_from_s = 0.0;
  int low_friction_patches = 0;
  double patch_radius_m = 0.5;
  double patch_friction = 0.05;

  bool frames_faulty() const {
    return frame_latency_s > 0.0 || frame_drop_probability > 0.0 || freeze_from_s ||
           blackout_from_s || camera_dead;
  }
  bool acts_on(int camera_index) const {
    return cameras == Cameras::kBoth || (camera_index == 0) == (cameras == Cameras::kFront);
  }
};

/// The whole `world` section.
struct WorldConfig {
  FieldConfig field;  // field.*, plants.*, weeds.*
  bool plants_collide = false;
  TerrainConfig terrain;
  StartConfig start;
  LightConfig light;
  FaultsConfig faults;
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
};
SimBackendConfig sim_backend_config_from(const ParamSet& params);
const ParamSpecs& backend_parameter_specs();

}  // namespace cropnav::sim
