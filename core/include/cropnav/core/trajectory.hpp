// The in-memory record of one run: one sample per control tick plus the navigation events.
// `cropnav run` writes it as trajectory.csv / events.log; the evaluator and plotting read it.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "cropnav/core/navigation.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav {

struct TrajectorySample {
  double t_s = 0.0;
  // True pose in W (simulation ground truth); NaN when the backend has none.
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  // Command sent to the backend, after clamping to the robot's limits.
  double v_mps = 0.0, omega_radps = 0.0;
  NavState state = NavState::kEnterRow;
  CameraId camera = CameraId::kFront;
  bool has_feature = false;
  double e_x = 0.0;          // lateral feature error X at the bottom image row (normalised)
  double e_theta_rad = 0.0;  // row angle Θ
  int crops_in_window = 0;
};

struct RunRecord {
  std::vector<TrajectorySample> samples;
  std::vector<NavigationEvent> events;
  bool has_truth = false;  // samples carry ground-truth poses
};

/// CSV with header `t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,state,camera,e_x,e_theta_rad,
/// crops_in_window`; e_x/e_theta_rad are empty when the tick had no feature.
void write_trajectory_csv(const RunRecord& record, std::ostream& out);
/// One line per navigation event: time, from -> to, primary camera, detail.
void write_event_log(const RunRecord& record, std::ostream& out);
/// One event as it is logged (without the newline).
std::string format_event(const NavigationEvent& event);

}  // namespace cropnav
