// Parameters of the scenario sections the core itself owns: `navigation` and `run`.
#include "cropnav/core/config.hpp"

namespace cropnav {

const ParamSpecs& navigation_parameters() {
  static const ParamSpecs specs = {
      ParamSpec::Double("row_spacing_m", 0.5, "m", 0.1, 3.0,
                        "row distance the navigation assumes (window shift at a row end)"),
      ParamSpec::Choice("row_spacing", "assumed", {"assumed", "estimate"},
                        "assumed: shift by row_spacing_m; estimate: correct it from the rows seen"),
      ParamSpec::Double("forward_speed_mps", 0.5, "m/s", 0.05, 2.0,
                        "constant forward speed v* while following a row"),
      ParamSpec::Double("window_width_m", 0.25, "m", 0.02, 2.0,
                        "ground width of the sliding window around the tracked row"),
      ParamSpec::Int("empty_frames_to_switch", 5, 1, 1000,
                     "consecutive frames with no crops in the window before a camera switch"),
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
  };
  return specs;
}

}  // namespace cropnav
