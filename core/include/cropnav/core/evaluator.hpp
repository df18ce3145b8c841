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
  std::string stop_code;          // to_string(StopCode) of run_loop.hpp, e.g. "field_done"
  int commands_sanitized = 0;     // non-finite command components replaced by the limiter
  int ticks_without_control = 0;  // ticks on which the controller had no valid control
  int stale_frames = 0;           // frames the run loop refused: too old or already used
  int missing_frames = 0;         // grabs that gave no frame at all
  int ticks_without_frame = 0;    // ticks without a fresh observation (held or halted)
  int rows_total = 0;
  int rows_visited = 0;
  double visited_pct = 0.0;
  double mean_dist_cm = 0.0;  // unsigned distance of the robot origin to the followed row
  double std_dist_cm = 0.0;
  double missed_crops_per_row = 0.0;
  double maneuver_space_m = 0.0;  // mean over row changes of the travel past the row end
  // Row changes that led onto a row an earlier follow_row segment had followed (segments of
  // 1 m or more; evaluator.cpp): rows_visited counts a row driven twice once, so a run
  // that drives row 1 again and skips none still reads "all rows" (issue 12's stress runs).
  int rows_driven_again = 0;
  // Smoothness of the yaw-rate command over follow_row ticks (no ground truth needed).
  double omega_rms_radps = 0.0;        // RMS of the commanded ω
  double omega_jerk_rms_radps2 = 0.0;  // RMS of dω/dt between consecutive follow_row ticks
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

/// Fills omega_rms_radps and omega_jerk_rms_radps2 from the commands of the record's follow_row
/// ticks (dω/dt from consecutive follow_row samples with increasing time); zeros without any.
/// evaluate_run() calls it; a run without ground truth calls it alone.
void evaluate_commands(const RunRecord& record, RunMetrics& metrics);

/// Which crops `record`'s path covered: one entry per `truth.plants` element, true for a crop
/// (row >= 0) whose distance to a path segment (consecutive samples with finite poses) is at
/// most cover_radius_m; weeds are false. evaluate_run() counts missed crops from exactly
/// this, and the trajectory plot draws it, so the picture and metrics.json agree.
std::vector<bool> crop_coverage(const GroundTruth& truth, const RunRecord& record,
                                double cover_radius_m);

// ---------------------------------------------------------------- the metric schema

enum class MetricType { kFlag, kText, kCount, kReal };

/// When the run summary (`cropnav run`'s table) shows a metric as a row of its own.
enum class SummaryRow {
  kNever,        // completed and stop_reason make the headline; stop_code is for machines
  kWithTruth,    // measured against the simulator's ground truth
  kAlways,       // times
  kWhenNonZero,  // counters of trouble: shown only when something happened
};

/// One metric of a run, described once for metrics.json, the sweep tables and plots, the
/// report and the run summary.
struct MetricSpec {
  const char* key;    // metrics.json key and summary.csv column
  const char* label;  // human name without the unit, e.g. "mean distance to the row"
  const char* unit;   // "cm", "%", "m", "s", "x", "rad/s", "rad/s²" or "" (a plain number)
  MetricType type;
  int decimals;        // shown in summaries and reports (metrics.json keeps 10 digits)
  bool aggregated;     // averaged over seeds in a sweep's aggregate.csv
  bool sweep_plot;     // a sweep draws it against the swept value
  SummaryRow summary;  // its row in the run summary
  // The value as text: numbers as metrics.json writes them, flags "true"/"false", strings
  // unquoted (what the flat JSON reader gives back for the key).
  std::string (*value_text)(const RunMetrics&);
};

/// Every metrics.json key, in file order: completed, stop_reason, stop_code, rows_total,
/// rows_visited, visited_pct, mean_dist_cm, std_dist_cm, missed_crops_per_row,
/// maneuver_space_m, rows_driven_again, omega_rms_radps, omega_jerk_rms_radps2, path_length_m,
/// sim_time_s, wall_time_s, real_time_factor, commands_sanitized, ticks_without_control,
/// stale_frames, missing_frames, ticks_without_frame.
const std::vector<MetricSpec>& run_metric_schema();

/// The schema entry of `key`, or nullptr.
const MetricSpec* find_metric(const std::string& key);

/// "label (unit)", or the label alone for a plain number.
std::string metric_title(const MetricSpec& spec);

/// A value in value_text() form for people: numbers with the spec's decimals, anything else
/// (flags, strings, text that is no number) as it is. Never throws.
std::string format_metric_value(const MetricSpec& spec, const std::string& value_text);

/// metrics.json: one flat object with every key of run_metric_schema(), in its order.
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
