// Metrics of a run from the simulator's ground truth (DESIGN.md section 7). Only the host uses
// this; plugins never see the ground truth.
#pragma once

#include <string>
#include <vector>

#include "cropnav/core/trajectory.hpp"
#include "cropnav/core/types.hpp"

namespace cropnav {

struct EvaluatorOptions {
  double cover_radius_m = 0.10;  // a crop is covered when the path passes this close
  int missed_for_unvisited = 5;  // a row with at least this many missed crops is not visited
};

struct RowReport {
  int crops = 0;
  int missed = 0;
  bool visited = false;
};

struct RunMetrics {
  bool completed = false;
  std::string stop_reason;
  std::string stop_code;           // to_string(StopCode) of run_loop.hpp, e.g. "field_done"
  int commands_sanitized = 0;      // non-finite command components replaced by the limiter
  int ticks_without_control = 0;   // ticks on which the controller had no valid control
  int rows_total = 0;
  int rows_visited = 0;
  double visited_pct = 0.0;
  double mean_dist_cm = 0.0;  // unsigned distance of the robot origin to the followed row
  double std_dist_cm = 0.0;
  double missed_crops_per_row = 0.0;
  double maneuver_space_m = 0.0;  // mean over row changes of the travel past the row end
  double path_length_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  // Details (not in metrics.json): per row, and the single row changes.
  std::vector<RowReport> rows;
  std::vector<double> maneuvers_m;
  int distance_samples = 0;
};

/// Fills the ground-truth metrics (rows, distances, missed crops, maneuvering space, path
/// length, sim time). completed/stop_reason/wall time are the caller's. Samples with NaN poses
/// are skipped; an empty record gives zeros.
RunMetrics evaluate_run(const GroundTruth& truth, const RunRecord& record,
                        const EvaluatorOptions& options = {});

/// metrics.json: exactly the keys completed, stop_reason, stop_code, rows_total, rows_visited,
/// visited_pct, mean_dist_cm, std_dist_cm, missed_crops_per_row, maneuver_space_m,
/// path_length_m, sim_time_s, wall_time_s, real_time_factor, commands_sanitized,
/// ticks_without_control.
std::string metrics_to_json(const RunMetrics& metrics);

/// Signed-free geometry helper: distance from (x, y) to a polyline, and whether the closest
/// point lies strictly between its ends (the point is "in" the row's extent).
struct PolylineDistance {
  double distance_m = 0.0;
  double arc_m = 0.0;  // arc length of the closest point from the first vertex
  bool interior = false;
};
PolylineDistance distance_to_polyline(const std::vector<double>& xs, const std::vector<double>& ys,
                                      double x_m, double y_m);

}  // namespace cropnav
