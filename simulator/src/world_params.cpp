#include "cropnav/simulator/world_params.hpp"

#include <stdexcept>
#include <string>

#include "cropnav/core/param_binding.hpp"

namespace cropnav::sim {

template <class V>
void visit_params(WorldConfig& w, V& v) {
  FieldConfig& f = w.field;
  v.field("field.rows", f.rows, Unit{}, Range{1, 500}, "number of crop rows");
  v.field("field.row_length_m", f.row_length_m, Unit{"m"}, Range{0.5, 1000.0},
          "length of each row along x");
  v.field("field.row_spacing_m", f.row_spacing_m, Unit{"m"}, Range{0.1, 3.0},
          "mean distance between rows");
  v.field("field.row_spacing_std_m", f.row_spacing_std_m, Unit{"m"}, Range{0.0, 0.5},
          "standard deviation of the distance between neighbouring rows");
  v.choice("field.shape", f.shape,
           {{"straight", RowShape::kStraight},
            {"s_shape", RowShape::kSShape},
            {"parabola", RowShape::kParabola},
            {"arc", RowShape::kArc}},
           "row shape: lateral offset along the row");
  v.field("field.s_amplitude_m", f.s_amplitude_m, Unit{"m"}, Range{0.0, 20.0},
          "s_shape: amplitude of the sine");
  v.field("field.s_wavelength_m", f.s_wavelength_m, Unit{"m"}, Range{0.5, 1000.0},
          "s_shape: wavelength");
  v.field("field.parabola_curvature_1pm", f.parabola_curvature_1pm, Unit{"1/m"}, Range{-1.0, 1.0},
          "parabola: curvature at the vertex (row middle)");
  v.field("field.arc_radius_m", f.arc_radius_m, Unit{"m"}, Range{1.0, 1e5},
          "arc: radius of the circular arc (must exceed half the row length)");
  v.field("field.headland_m", f.headland_m, Unit{"m"}, Range{0.2, 50.0},
          "free ground beyond the row ends");
  v.choice("field.next_rows_side", f.next_rows_left, {{"left", true}, {"right", false}},
           "side of the first row on which the other rows lie");
  v.field("plants.gap_min_m", f.gap_min_m, Unit{"m"}, Range{0.01, 5.0},
          "smallest gap between plants in a row");
  v.field("plants.gap_max_m", f.gap_max_m, Unit{"m"}, Range{0.01, 5.0},
          "largest gap between plants in a row");
  v.field("plants.lateral_std_m", f.lateral_std_m, Unit{"m"}, Range{0.0, 0.5},
          "standard deviation of a plant's offset from the row centre");
  v.field("plants.radius_min_m", f.radius_min_m, Unit{"m"}, Range{0.005, 1.0},
          "smallest plant radius");
  v.field("plants.radius_max_m", f.radius_max_m, Unit{"m"}, Range{0.005, 1.0},
          "largest plant radius");
  v.field("plants.missing_probability", f.missing_probability, Unit{}, Range{0.0, 1.0},
          "probability that a plant position stays empty");
  v.field("plants.height_ratio", f.height_ratio, Unit{}, Range{0.0, 3.0},
          "leaf arch height relative to the leaf length (0 = flat rosette)");
  v.field("plants.leaf_variation", f.leaf_variation, Unit{}, Range{0.0, 0.9},
          "relative random variation of leaf length and direction");
  v.field("plants.leaves_min", f.leaves_min, Unit{}, Range{2, 32}, "fewest leaves of a plant");
  v.field("plants.leaves_max", f.leaves_max, Unit{}, Range{2, 32}, "most leaves of a plant");
  v.field("plants.collide", w.plants_collide,
          "plants are rigid obstacles (default: visual only, a wheel passes through)");
  v.field("weeds.density_per_m2", f.weed_density_per_m2, Unit{"1/m^2"}, Range{0.0, 500.0},
          "weeds per square metre of field, placed uniformly");
  v.field("weeds.radius_min_m", f.weed_radius_min_m, Unit{"m"}, Range{0.003, 0.5},
          "smallest weed radius");
  v.field("weeds.radius_max_m", f.weed_radius_max_m, Unit{"m"}, Range{0.003, 0.5},
          "largest weed radius");

  // Species, growth stage, per-plant variation, gap runs, weed placement and shapes.
  v.choice("crop.species", f.species,
           {{"beet", CropSpecies::kBeet},
            {"maize", CropSpecies::kMaize},
            {"lettuce", CropSpecies::kLettuce}},
           "crop species: beet (rosette of lanceolate leaves), maize (stem with alternating "
           "strap leaves), lettuce (broad rounded cupped leaves)");
  v.field("crop.growth_stage", f.growth_stage, Unit{}, Range{0.0, 1.5},
          "0 seedling ... 1 closed canopy (mean leaf reach 0.6 row spacings; beyond 1 keeps "
          "growing); sets plant radius, leaf count and maize height, replacing "
          "plants.radius_min/max_m and plants.leaves_min/max (unset: those as given)");
  v.field("crop.size_variation", f.size_variation, Unit{}, Range{0.0, 0.9},
          "with crop.growth_stage: plant radius uniform in mean·(1 ± this)");
  v.field("crop.leaves_spread", f.leaves_spread, Unit{}, Range{0, 10},
          "with crop.growth_stage: leaf count uniform in the stage's count ± this");
  v.field("plants.tilt_std_deg", f.tilt_std_rad, Unit{"deg"}, Range{0.0, 45.0},
          "lean of a plant from vertical: |N(0, std)|, in a uniform direction", kDegreesAsRadians);
  v.field("plants.yellowing", f.yellowing, Unit{}, Range{0.0, 1.0},
          "mean yellowing of the leaves (0 healthy green ... 1 yellow), per plant "
          "U(0.5, 1.5)·this, older leaves more");
  v.field("plants.gap_run_probability", f.gap_run_probability, Unit{}, Range{0.0, 1.0},
          "probability that a run of missing plants starts at a plant position");
  v.field("plants.gap_run_min_m", f.gap_run_min_m, Unit{"m"}, Range{0.0, 50.0},
          "shortest run of missing plants (length along the row)");
  v.field("plants.gap_run_max_m", f.gap_run_max_m, Unit{"m"}, Range{0.0, 50.0},
          "longest run of missing plants");
  v.field("weeds.in_row_density_per_m2", f.weed_in_row_density_per_m2, Unit{"1/m^2"},
          Range{0.0, 500.0}, "weeds per square metre of the band along each row centre");
  v.field("weeds.in_row_band_m", f.weed_in_row_band_m, Unit{"m"}, Range{0.0, 1.0},
          "half-width of that band");
  v.field("weeds.patch_density_per_m2", f.weed_patch_density_per_m2, Unit{"1/m^2"},
          Range{0.0, 10.0}, "weed patches per square metre of field (Thomas cluster process)");
  v.field("weeds.patch_radius_m", f.weed_patch_radius_m, Unit{"m"}, Range{0.01, 10.0},
          "standard deviation of a weed's offset from its patch centre (x and y)");
  v.field("weeds.patch_weeds_mean", f.weed_patch_mean_weeds, Unit{}, Range{0.0, 1000.0},
          "mean number of weeds per patch (Poisson)");
  v.field("weeds.share_rosette", f.weed_share_rosette, Unit{}, Range{0.0, 1000.0},
          "relative share of small narrow-leaved rosettes among the weeds");
  v.field("weeds.share_grass", f.weed_share_grass, Unit{}, Range{0.0, 1000.0},
          "relative share of grass tufts (thin arching blades)");
  v.field("weeds.share_broadleaf", f.weed_share_broadleaf, Unit{}, Range{0.0, 1000.0},
          "relative share of broadleaf weeds (few broad ovate leaves)");
  v.field("weeds.share_clover", f.weed_share_clover, Unit{}, Range{0.0, 1000.0},
          "relative share of clover (trifoliate, round leaflets)");

  TerrainConfig& t = w.terrain;
  v.field("terrain.amplitude_m", t.amplitude_m, Unit{"m"}, Range{0.0, 2.0},
          "peak height of the terrain noise (0 = flat)");
  v.field("terrain.correlation_length_m", t.correlation_length_m, Unit{"m"}, Range{0.05, 500.0},
          "wavelength of the coarsest noise octave");
  v.field("terrain.octaves", t.octaves, Unit{}, Range{1, 10},
          "noise octaves (each half the wavelength and height)");
  v.field("terrain.resolution_m", t.resolution_m, Unit{"m"}, Range{0.01, 1.0},
          "height-map grid spacing");
  v.field("terrain.ridge_height_m", t.ridge_height_m, Unit{"m"}, Range{0.0, 0.5},
          "height of raised beds along the rows (0 = none)");
  v.field("terrain.margin_m", t.margin_m, Unit{"m"}, Range{0.5, 100.0},
          "ground beyond the headland");
  v.field("terrain.seed", t.seed, Unit{}, Range{-1, 4294967295.0},
          "noise seed; -1 derives it from the run seed");

  StartConfig& s = w.start;
  v.field("start.row", s.row, Unit{}, Range{0, 499}, "row the robot starts in");
  v.field("start.distance_m", s.distance_m, Unit{"m"}, Range{-1000.0, 1000.0},
          "robot origin this far before the row start (negative: inside the row)");
  v.field("start.lateral_offset_m", s.lateral_offset_m, Unit{"m"}, Range{-2.0, 2.0},
          "start offset to the left of the row centre");
  v.field("start.yaw_deg", s.yaw_deg, Unit{"deg"}, Range{-90.0, 90.0},
          "start heading relative to the row");

  LightConfig& l = w.light;
  v.field("light.sun_elevation_deg", l.sun_elevation_deg, Unit{"deg"}, Range{5.0, 90.0},
          "sun elevation");
  v.field("light.sun_azimuth_deg", l.sun_azimuth_deg, Unit{"deg"}, Range{0.0, 360.0},
          "sun azimuth from +x (east), counter-clockwise");
  v.field("light.ambient", l.ambient, Unit{}, Range{0.0, 1.0}, "ambient share of the lighting");
  v.choice("light.sky", l.sky, {{"sun", Sky::kSun}, {"overcast", Sky::kOvercast}},
           "sun: direct sunlight plus bluish sky light; overcast: diffuse light only (no cast "
           "shadows, soft shading)");
  v.field("light.shadows", l.shadows,
          "cast shadows of plants, weeds, stones and the robot (shadow map); an overcast sky "
          "has no direct light and casts none whatever this says");
  v.field("light.intensity", l.intensity, Unit{}, Range{0.05, 4.0},
          "scale of all light (1 = today's exposure)");
  v.field("light.color_temperature_k", l.color_temperature_k, Unit{"K"}, Range{2000.0, 12000.0},
          "colour temperature of the sunlight (overcast: of the diffuse light); 6500 = white, "
          "lower is warmer (redder)");

  SoilConfig& so = w.soil;
  v.field("soil.color_r", so.color_r, Unit{}, Range{0.0, 1.0}, "mean soil albedo, red");
  v.field("soil.color_g", so.color_g, Unit{}, Range{0.0, 1.0}, "mean soil albedo, green");
  v.field("soil.color_b", so.color_b, Unit{}, Range{0.0, 1.0}, "mean soil albedo, blue");
  v.field("soil.color_variation", so.color_variation, Unit{}, Range{0.0, 0.5},
          "relative amplitude of the large-scale (metres) soil tint variation");
  v.field("soil.grain", so.grain, Unit{}, Range{0.0, 0.5},
          "relative amplitude of the grain at the terrain grid (per vertex)");
  v.field("soil.texture", so.texture, Unit{}, Range{0.0, 1.0},
          "contrast of the fine clod texture, drawn per pixel (0 = none, no cost)");
  v.field("soil.texture_tile_m", so.texture_tile_m, Unit{"m"}, Range{0.05, 5.0},
          "side of the repeating clod texture (64 texels)");
  v.field("soil.straw_density_per_m2", so.straw_density_per_m2, Unit{"1/m^2"}, Range{0.0, 500.0},
          "crop residue: straw pieces per square metre of ground");
  v.field("soil.straw_length_m", so.straw_length_m, Unit{"m"}, Range{0.01, 0.5},
          "mean length of a straw piece (lengths 0.5x to 1.5x)");
  v.field("soil.stone_density_per_m2", so.stone_density_per_m2, Unit{"1/m^2"}, Range{0.0, 500.0},
          "stones per square metre of ground");
  v.field("soil.stone_size_min_m", so.stone_size_min_m, Unit{"m"}, Range{0.003, 0.3},
          "smallest stone diameter");
  v.field("soil.stone_size_max_m", so.stone_size_max_m, Unit{"m"}, Range{0.003, 0.3},
          "largest stone diameter");
  v.field("soil.tramline_every_rows", so.tramline_every_rows, Unit{}, Range{0, 100},
          "a compacted wheel track (darker, smoother) along the gap after every N-th row "
          "(0 = none)");
  v.field("soil.tramline_width_m", so.tramline_width_m, Unit{"m"}, Range{0.05, 1.0},
          "width of a wheel track");
  v.field("soil.wet_fraction", so.wet_fraction, Unit{}, Range{0.0, 1.0},
          "share of the ground covered by wet, darker patches");
  v.field("soil.wet_patch_size_m", so.wet_patch_size_m, Unit{"m"}, Range{0.1, 100.0},
          "typical size of a wet patch");
  v.choice("soil.headland", so.headland,
           {{"soil", HeadlandSurface::kSoil},
            {"compacted", HeadlandSurface::kCompacted},
            {"grass", HeadlandSurface::kGrass}},
           "surface beyond the row ends: like the field, compacted (darker, smooth) or a grass "
           "strip");

  // Sensor and actuator faults (world, not backend.params: like the field they are a condition
  // of the scenario, swept and included with it, and seeded from the run seed).
  FaultsConfig& x = w.faults;
  v.choice("faults.cameras", x.cameras,
           {{"both", FaultsConfig::Cameras::kBoth},
            {"front", FaultsConfig::Cameras::kFront},
            {"back", FaultsConfig::Cameras::kBack}},
           "cameras the frame faults act on");
  v.field("faults.frame_latency_s", x.frame_latency_s, Unit{"s"}, Range{0.0, 2.0},
          "a frame is delivered this long after its exposure (stamped at the exposure)");
  v.field("faults.frame_drop_probability", x.frame_drop_probability, Unit{}, Range{0.0, 0.95},
          "probability that a frame is never delivered (grab gives the previous one again)");
  v.field("faults.freeze_from_s", x.freeze_from_s, Unit{"s"}, Range{0.0, 1e6},
          "from this time the camera delivers its last frame again, same image and stamp "
          "(a stuck driver); absent: never");
  v.field("faults.freeze_duration_s", x.freeze_duration_s, Unit{"s"}, Range{0.0, 1e6},
          "how long the frame stays frozen (0: for good)");
  v.field("faults.blackout_from_s", x.blackout_from_s, Unit{"s"}, Range{0.0, 1e6},
          "start of a camera blackout; absent: none");
  v.field("faults.blackout_duration_s", x.blackout_duration_s, Unit{"s"}, Range{0.0, 1e6},
          "length of the blackout");
  v.choice("faults.blackout", x.blackout,
           {{"none", FaultsConfig::Blackout::kNone}, {"black", FaultsConfig::Blackout::kBlack}},
           "during the blackout: no frame at all (grab fails), or black frames");
  v.field("faults.camera_dead", x.camera_dead,
          "the cameras of faults.cameras fail at start and never deliver a frame");
  v.field("faults.command_latency_s", x.command_latency_s, Unit{"s"}, Range{0.0, 2.0},
          "a velocity command reaches the wheels this long after it was sent");
  v.choice("faults.stuck_wheel", x.stuck_wheel,
           {{"none", FaultsConfig::Wheel::kNone},
            {"left", FaultsConfig::Wheel::kLeft},
            {"right", FaultsConfig::Wheel::kRight}},
           "side whose first (front) wheel's motor holds zero speed, at its torque limit");
  v.field("faults.stuck_wheel_from_s", x.stuck_wheel_from_s, Unit{"s"}, Range{0.0, 1e6},
          "time from which the wheel is stuck");
  v.field("faults.low_friction_patches", x.low_friction_patches, Unit{}, Range{0, 1000},
          "round low-friction patches (mud, wet clay) placed at random over the rows");
  v.field("faults.patch_radius_m", x.patch_radius_m, Unit{"m"}, Range{0.05, 20.0},
          "radius of each low-friction patch");
  v.field("faults.patch_friction", x.patch_friction, Unit{}, Range{0.0, 2.0},
          "wheel-ground friction coefficient inside a patch");
}

template <class V>
void visit_params(SimBackendConfig& c, V& v) {
  v.field("physics_rate_hz", c.physics_rate_hz, Unit{"Hz"}, Range{240.0, 5000.0},
          "fixed physics step rate");
  v.field("solver_iterations", c.solver_iterations, Unit{}, Range{1, 500},
          "Bullet constraint solver iterations per step");
  v.field("settle_time_s", c.settle_time_s, Unit{"s"}, Range{0.0, 10.0},
          "physics time run at start() (before t = 0) so the robot rests on the ground");
  v.field("velocity_feedback", c.velocity_feedback,
          "the wheel-speed controller corrects the body command from the measured chassis "
          "velocity (PI), as a platform velocity controller does; false: open-loop mixing (a "
          "skid-steer robot then turns at about half the commanded rate)");
  v.field("egl_platform", c.egl_platform, {"auto", "device", "surfaceless", "default"},
          "EGL platform: auto tries a GPU device, then Mesa surfaceless, then any device, then "
          "the default display");
  v.field("exposure_std", c.exposure_std, Unit{}, Range{0.0, 1.0},
          "standard deviation of the log exposure gain, drawn per frame");
  v.field("image_noise_std", c.image_noise_std, Unit{"levels"}, Range{0.0, 64.0},
          "standard deviation of per-pixel image noise (8-bit levels)");
  v.field("near_clip_m", c.near_clip_m, Unit{"m"}, Range{0.001, 1.0},
          "near clipping distance of the cameras");
  v.field("far_clip_m", c.far_clip_m, Unit{"m"}, Range{1.0, 1000.0},
          "far clipping distance of the cameras");
  v.field("render", c.render,
          "render the cameras; false: no EGL at all, grab() gives a uniform grey frame (for the "
          "simulation-only truth detector)");
  v.field("memory_limit_mb", c.memory_limit_mb, Unit{"MB"}, Range{0.0, 1e9},
          "refuse at load a world estimated to need more memory than this (plants, weeds, "
          "terrain grid, render meshes); 0: half the machine's physical memory");
  v.group("camera", c.camera);
}

template <class V>
void visit_params(CameraEffectsConfig& c, V& v) {
  v.field("exposure_time_s", c.exposure_time_s, Unit{"s"}, Range{0.0, 0.2},
          "shutter time before each capture; the camera's motion during it blurs the image "
          "(0 = no motion blur)");
  v.field("blur_samples", c.blur_samples, Unit{}, Range{2, 32},
          "sub-frames rendered at poses spread over the exposure time and averaged (motion "
          "blur only; each costs one render)");
  v.field("ae_target_level", c.ae_target_level, Unit{"levels"}, Range{0.0, 250.0},
          "auto-exposure: the gain adapts toward this mean brightness of the image (0 = off, "
          "fixed gain 1)");
  v.field("ae_time_constant_s", c.ae_time_constant_s, Unit{"s"}, Range{0.01, 60.0},
          "auto-exposure: time constant of the gain's approach to its target (log domain)");
  v.field("wb_drift_std", c.wb_drift_std, Unit{}, Range{0.0, 0.5},
          "white balance: stationary standard deviation of the random drift of the log red "
          "and blue gains (0 = off)");
  v.field("wb_drift_time_s", c.wb_drift_time_s, Unit{"s"}, Range{0.1, 3600.0},
          "white balance: correlation time of the drift");
  v.field("full_well_e", c.full_well_e, Unit{"e-"}, Range{0.0, 1e6},
          "shot noise: electrons at full scale (level 255) at gain 1; variance in levels^2 is "
          "level * gain * 255 / full_well_e (0 = off)");
  v.field("read_noise_levels", c.read_noise_levels, Unit{"levels"}, Range{0.0, 64.0},
          "read noise: standard deviation of the signal-independent sensor noise, scaled by "
          "the auto-exposure gain (adds to image_noise_std, which is not)");
  v.field("jpeg_quality", c.jpeg_quality, Unit{}, Range{0, 100},
          "JPEG-compress every frame at this quality (0 = off)");
}

const ParamSpecs& world_parameter_specs() {
  static const ParamSpecs specs = specs_of(WorldConfig{});
  return specs;
}

WorldConfig world_config_from(const ParamSet& world) {
  // Cross-key rules (min <= max, ...) are the backend's validate_world (world_validation.cpp),
  // located at the key that broke them.
  return config_from<WorldConfig>(world);
}

const ParamSpecs& backend_parameter_specs() {
  static const ParamSpecs specs = specs_of(SimBackendConfig{});
  return specs;
}

SimBackendConfig sim_backend_config_from(const ParamSet& params) {
  return config_from<SimBackendConfig>(params);
}

StartConfig start_config_from(const ParamSet& world) { return world_config_from(world).start; }
LightConfig light_config_from(const ParamSet& world) { return world_config_from(world).light; }
FieldConfig field_config_from(const ParamSet& world) { return world_config_from(world).field; }
TerrainConfig terrain_config_from(const ParamSet& world) {
  return world_config_from(world).terrain;
}

}  // namespace cropnav::sim
