// The scenario's `run` section as a struct: each parameter declared once, in visit().
#pragma once

#include <cstdint>

#include "cropnav/core/param_binding.hpp"

namespace cropnav {

struct RunConfig {
  double control_rate_hz = 20.0;
  double max_sim_time_s = 1800.0;
  std::int64_t seed = 0;
  double field_margin_m = 4.0;

  template <class V>
  void visit(V& v) {
    v.field("control_rate_hz", control_rate_hz, Unit{"Hz"}, Range{1.0, 200.0},
            "rate of the control loop (camera grab, detect, command)");
    v.field("max_sim_time_s", max_sim_time_s, Unit{"s"}, Range{1.0, 1e6},
            "stop with stop_reason 'time limit' after this much simulated time");
    v.field("seed", seed, Unit{}, Range{0, 4294967295.0},
            "seed of the world (field, terrain, noise)");
    v.field("field_margin_m", field_margin_m, Unit{"m"}, Range{0.5, 100.0},
            "stop with 'robot left the field' this far outside the rows' bounding box "
            "(simulation only)");
  }

  /// From the validated `run` section (see run_parameters()).
  static RunConfig from_params(const ParamSet& params) { return config_from<RunConfig>(params); }
};

}  // namespace cropnav
