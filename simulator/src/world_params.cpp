#include "cropnav/simulator/world_params.hpp"

#include <stdexcept>

#include "cropnav/simulator/field.hpp"
#include "cropnav/simulator/terrain.hpp"

namespace cropnav::sim {

const ParamSpecs& world_parameter_specs() {
  using P = ParamSpec;
  static const ParamSpecs specs = {
      P::Int("field.rows", 8, 1, 500, "number of crop rows"),
      P::Double("field.row_length_m", 20.0, "m", 0.5, 1000.0, "length of each row along x"),
      P::Double("field.row_spacing_m", 0.5, "m", 0.1, 3.0, "mean distance between rows"),
      P::Double("field.row_spacing_std_m", 0.05, "m", 0.0, 0.5,
                "standard deviation of the distance between neighbouring rows"),
      P::Choice("field.shape", "straight", {"straight", "s_shape", "parabola", "arc"},
                "row shape: lateral offset along the row"),
      P::Double("field.s_amplitude_m", 0.5, "m", 0.0, 20.0, "s_shape: amplitude of the sine"),
      P::Double("field.s_wavelength_m", 10.0, "m", 0.5, 1000.0, "s_shape: wavelength"),
      P::Double("field.parabola_curvature_1pm", 0.02, "1/m", -1.0, 1.0,
                "parabola: curvature at the vertex (row middle)"),
      P::Double("field.arc_radius_m", 30.0, "m", 1.0, 1e5,
                "arc: radius of the circular arc (must exceed half the row length)"),
      P::Double("field.headland_m", 1.5, "m", 0.2, 50.0, "free ground beyond the row ends"),
      P::Choice("field.next_rows_side", "left", {"left", "right"},
                "side of the first row on which the other rows lie"),
      P::Double("plants.gap_min_m", 0.05, "m", 0.01, 5.0, "smallest gap between plants in a row"),
      P::Double("plants.gap_max_m", 0.15, "m", 0.01, 5.0, "largest gap between plants in a row"),
      P::Double("plants.lateral_std_m", 0.01, "m", 0.0, 0.5,
                "standard deviation of a plant's offset from the row centre"),
      P::Double("plants.radius_min_m", 0.04, "m", 0.005, 1.0, "smallest plant radius"),
      P::Double("plants.radius_max_m", 0.07, "m", 0.005, 1.0, "largest plant radius"),
      P::Double("plants.missing_probability", 0.0, "", 0.0, 1.0,
                "probability that a plant position stays empty"),
      P::Double("plants.height_ratio", 0.35, "", 0.0, 3.0,
                "leaf arch height relative to the leaf length (0 = flat rosette)"),
      P::Double("plants.leaf_variation", 0.25, "", 0.0, 0.9,
                "relative random variation of leaf length and direction"),
      P::Int("plants.leaves_min", 4, 2, 32, "fewest leaves of a plant"),
      P::Int("plants.leaves_max", 7, 2, 32, "most leaves of a plant"),
      P::Bool("plants.collide", false,
              "plants are rigid obstacles (default: visual only, a wheel passes through)"),
      P::Double("weeds.density_per_m2", 0.0, "1/m^2", 0.0, 500.0,
                "weeds per square metre of field, placed uniformly"),
      P::Double("weeds.radius_min_m", 0.01, "m", 0.003, 0.5, "smallest weed radius"),
      P::Double("weeds.radius_max_m", 0.03, "m", 0.003, 0.5, "largest weed radius"),
      P::Double("terrain.amplitude_m", 0.0, "m", 0.0, 2.0,
                "peak height of the terrain noise (0 = flat)"),
      P::Double("terrain.correlation_length_m", 1.0, "m", 0.05, 500.0,
                "wavelength of the coarsest noise octave"),
      P::Int("terrain.octaves", 4, 1, 10, "noise octaves (each half the wavelength and height)"),
      P::Double("terrain.resolution_m", 0.05, "m", 0.01, 1.0, "height-map grid spacing"),
      P::Double("terrain.ridge_height_m", 0.0, "m", 0.0, 0.5,
                "height of raised beds along the rows (0 = none)"),
      P::Double("terrain.margin_m", 3.0, "m", 0.5, 100.0, "ground beyond the headland"),
      P::Int("terrain.seed", -1, -1, 4294967295.0, "noise seed; -1 derives it from the run seed"),
      P::Int("start.row", 0, 0, 499, "row the robot starts in"),
      P::Double("start.distance_m", 0.5, "m", -1000.0, 1000.0,
                "robot origin this far before the row start (negative: inside the row)"),
      P::Double("start.lateral_offset_m", 0.0, "m", -2.0, 2.0,
                "start offset to the left of the row centre"),
      P::Double("start.yaw_deg", 0.0, "deg", -90.0, 90.0, "start heading relative to the row"),
      P::Double("light.sun_elevation_deg", 55.0, "deg", 5.0, 90.0, "sun elevation"),
      P::Double("light.sun_azimuth_deg", 135.0, "deg", 0.0, 360.0,
                "sun azimuth from +x (east), counter-clockwise"),
      P::Double("light.ambient", 0.35, "", 0.0, 1.0, "ambient share of the lighting"),
  };
  return specs;
}

const ParamSpecs& backend_parameter_specs() {
  using P = ParamSpec;
  static const ParamSpecs specs = {
      P::Double("physics_rate_hz", 240.0, "Hz", 240.0, 5000.0, "fixed physics step rate"),
      P::Int("solver_iterations", 20, 1, 500, "Bullet constraint solver iterations per step"),
      P::Double("settle_time_s", 0.5, "s", 0.0, 10.0,
                "physics time run at start() (before t = 0) so the robot rests on the ground"),
      P::Bool("velocity_feedback", true,
              "the wheel-speed controller corrects the body command from the measured chassis "
              "velocity (PI), as a platform velocity controller does; false: open-loop mixing "
              "(a skid-steer robot then turns at about half the commanded rate)"),
      P::Choice("egl_platform", "auto", {"auto", "device", "surfaceless", "default"},
                "EGL platform: auto tries a GPU device, then Mesa surfaceless, then any device, "
                "then the default display"),
      P::Double("exposure_std", 0.0, "", 0.0, 1.0,
                "standard deviation of the log exposure gain, drawn per frame"),
      P::Double("image_noise_std", 0.0, "levels", 0.0, 64.0,
                "standard deviation of per-pixel image noise (8-bit levels)"),
      P::Double("near_clip_m", 0.03, "m", 0.001, 1.0, "near clipping distance of the cameras"),
      P::Double("far_clip_m", 30.0, "m", 1.0, 1000.0, "far clipping distance of the cameras"),
      P::Bool("render", true,
              "render the cameras; false: no EGL at all, grab() gives a uniform grey frame (for "
              "the simulation-only truth detector)"),
  };
  return specs;
}

StartConfig start_config_from(const ParamSet& w) {
  StartConfig s;
  s.row = static_cast<int>(w.get_int("start.row"));
  s.distance_m = w.get_double("start.distance_m");
  s.lateral_offset_m = w.get_double("start.lateral_offset_m");
  s.yaw_deg = w.get_double("start.yaw_deg");
  return s;
}

LightConfig light_config_from(const ParamSet& w) {
  LightConfig l;
  l.sun_elevation_deg = w.get_double("light.sun_elevation_deg");
  l.sun_azimuth_deg = w.get_double("light.sun_azimuth_deg");
  l.ambient = w.get_double("light.ambient");
  return l;
}

FieldConfig field_config_from(const ParamSet& w) {
  FieldConfig c;
  c.rows = static_cast<int>(w.get_int("field.rows"));
  c.row_length_m = w.get_double("field.row_length_m");
  c.row_spacing_m = w.get_double("field.row_spacing_m");
  c.row_spacing_std_m = w.get_double("field.row_spacing_std_m");
  const std::string& shape = w.get_string("field.shape");
  c.shape = shape == "s_shape"    ? RowShape::kSShape
            : shape == "parabola" ? RowShape::kParabola
            : shape == "arc"      ? RowShape::kArc
                                  : RowShape::kStraight;
  c.s_amplitude_m = w.get_double("field.s_amplitude_m");
  c.s_wavelength_m = w.get_double("field.s_wavelength_m");
  c.parabola_curvature_1pm = w.get_double("field.parabola_curvature_1pm");
  c.arc_radius_m = w.get_double("field.arc_radius_m");
  c.headland_m = w.get_double("field.headland_m");
  c.next_rows_left = w.get_string("field.next_rows_side") == "left";
  c.gap_min_m = w.get_double("plants.gap_min_m");
  c.gap_max_m = w.get_double("plants.gap_max_m");
  c.lateral_std_m = w.get_double("plants.lateral_std_m");
  c.radius_min_m = w.get_double("plants.radius_min_m");
  c.radius_max_m = w.get_double("plants.radius_max_m");
  c.missing_probability = w.get_double("plants.missing_probability");
  c.height_ratio = w.get_double("plants.height_ratio");
  c.leaf_variation = w.get_double("plants.leaf_variation");
  c.leaves_min = static_cast<int>(w.get_int("plants.leaves_min"));
  c.leaves_max = static_cast<int>(w.get_int("plants.leaves_max"));
  c.weed_density_per_m2 = w.get_double("weeds.density_per_m2");
  c.weed_radius_min_m = w.get_double("weeds.radius_min_m");
  c.weed_radius_max_m = w.get_double("weeds.radius_max_m");
  return c;
}

TerrainConfig terrain_config_from(const ParamSet& w) {
  TerrainConfig t;
  t.amplitude_m = w.get_double("terrain.amplitude_m");
  t.correlation_length_m = w.get_double("terrain.correlation_length_m");
  t.octaves = static_cast<int>(w.get_int("terrain.octaves"));
  t.resolution_m = w.get_double("terrain.resolution_m");
  t.ridge_height_m = w.get_double("terrain.ridge_height_m");
  t.margin_m = w.get_double("terrain.margin_m");
  t.seed = w.get_int("terrain.seed");
  return t;
}

}  // namespace cropnav::sim
