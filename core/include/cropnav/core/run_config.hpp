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
  // Camera frames and progress: the loop never drives on frames it did not get.
  double frame_max_age_s = 0.5;
  double frame_hold_s = 0.3;
  double camera_lost_s = 2.0;
  double stall_time_s = 3.0;
  double stall_progress_min = 0.2;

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
    v.field("frame_max_age_s", frame_max_age_s, Unit{"s"}, Range{0.01, 10.0},
            "a frame stamped longer ago than this (backend clock) is no new observation");
    v.field("frame_hold_s", frame_hold_s, Unit{"s"}, Range{0.0, 10.0},
            "without a fresh frame the last command is kept this long, then the robot brakes "
            "to a halt and waits");
    v.field("camera_lost_s", camera_lost_s, Unit{"s"}, Range{0.05, 100.0},
            "stop with stop_code camera_lost after this long without a fresh frame");
    v.field("stall_time_s", stall_time_s, Unit{"s"}, Range{0.5, 100.0},
            "window of the stall check (simulation only: true travel against commanded)");
    v.field("stall_progress_min", stall_progress_min, Unit{}, Range{0.0, 1.0},
            "stop with stop_code stalled when the robot travels less than this share of the "
            "commanded distance over stall_time_s (0: no check)");
  }

  /// From the validated `run` section (see run_parameters()).
  static RunConfig from_params(const ParamSet& params) { return config_from<RunConfig>(params); }
};

}  // namespace cropnav
