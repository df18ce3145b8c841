// Parameters of the scenario sections the core itself owns: `navigation` and `run`.
#include "cropnav/core/config.hpp"

namespace cropnav {

const ParamSpecs& navigation_parameters() {
  static const ParamSpecs specs = {
      ParamSpec::Double("row_spacing_m", 0.5, "m", 0.1, 3.0,
                        "row distance δ the navigation assumes (window shift at a row end)"),
      ParamSpec::Choice("row_spacing", "assumed", {"assumed", "estimate"},
                        "assumed: shift by row_spacing_m; estimate: correct it from the rows seen"),
      ParamSpec::Double("forward_speed_mps", 0.5, "m/s", 0.05, 2.0,
                        "constant speed |v*| while following, exiting and entering rows"),
      ParamSpec::Double("window_width_m", 0.25, "m", 0.02, 2.0,
                        "ground width of the sliding window around the tracked row"),
      ParamSpec::Int("empty_frames_to_switch", 5, 1, 1000,
                     "consecutive frames with no crops in the window before a camera switch"),
      ParamSpec::Int("frames_to_enter", 3, 1, 1000,
                     "consecutive frames with crops in the shifted window to start a row"),
      ParamSpec::Double("enter_max_distance_m", 3.0, "m", 0.1, 100.0,
                        "blind travel after a window shift before the field counts as done"),
      ParamSpec::Choice("next_row_side", "left", {"left", "right"},
                        "side of the next row, in the robot frame at the start"),
      ParamSpec::Int("min_crops_for_fit", 2, 2, 1000,
                     "crops in the window needed for a line fit (fewer: drive straight)"),
      ParamSpec::Double("fit_inlier_m", 0.05, "m", 0.005, 1.0,
                        "robust line fit inlier band, ground metres at the crops' depth"),
      ParamSpec::Choice("exit_steering", "heading", {"heading", "servo", "straight"},
                        "exit_row: hold the heading along the row behind, servo on it with the "
                        "controller, or drive straight"),
      ParamSpec::Choice("blind_steering", "window", {"window", "straight"},
                        "enter_row before crops are seen: steer onto the shifted window (dead "
                        "reckoning) or drive straight"),
      ParamSpec::Double("max_curvature_per_m", 1.5, "1/m", 0.0, 100.0,
                        "yaw rate limit |ω| <= this·|v| (no spinning on the spot); 0: off"),
      ParamSpec::OptionalDouble("camera_tilt_deg", "deg", 1.0, 90.0,
                                "camera tilt the navigation (and controller) assume; default: "
                                "the robot's mount"),
      ParamSpec::OptionalDouble("camera_height_m", "m", 0.05, 5.0,
                                "camera height the navigation (and controller) assume; default: "
                                "the robot's mount"),
  };
  return specs;
}

const ParamSpecs& run_parameters() {
  static const ParamSpecs specs = {
      ParamSpec::Double("control_rate_hz", 20.0, "Hz", 1.0, 200.0,
                        "rate of the control loop (camera grab, detect, command)"),
      ParamSpec::Double("max_sim_time_s", 1800.0, "s", 1.0, 1e6,
                        "stop with stop_reason 'time limit' after this much simulated time"),
      ParamSpec::Int("seed", 0, 0, 4294967295.0, "seed of the world (field, terrain, noise)"),
      ParamSpec::Double("field_margin_m", 4.0, "m", 0.5, 100.0,
                        "stop with 'robot left the field' this far outside the rows' bounding "
                        "box (simulation only)"),
  };
  return specs;
}

}  // namespace cropnav
