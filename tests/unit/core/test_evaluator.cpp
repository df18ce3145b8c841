// The ground-truth metrics of DESIGN.md section 7 on hand-made trajectories with known answers.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/core/evaluator.hpp"

using namespace cropnav;

namespace {

/// Two straight 10 m rows along +x at y = 0 and y = 0.5, a crop every 0.2 m.
GroundTruth two_rows() {
  GroundTruth t;
  for (int r = 0; r < 2; ++r) {
    GroundTruthRow row;
    row.x_m = {0.0, 5.0, 10.0};
    row.y_m = {0.5 * r, 0.5 * r, 0.5 * r};
    t.rows.push_back(row);
    for (int k = 0; k <= 50; ++k) t.plants.push_back({0.2 * k, 0.5 * r, 0.03, r});
  }
  t.plants.push_back({3.0, 0.25, 0.02, -1});  // a weed: never counts
  return t;
}

/// Appends samples every 1 cm along the straight leg from the last sample to (x, y).
void leg(RunRecord& rec, double x, double y, NavState state) {
  const TrajectorySample from = rec.samples.back();
  const double len = std::hypot(x - from.x_m, y - from.y_m);
  const int n = std::max(1, static_cast<int>(std::round(len / 0.01)));
  for (int i = 1; i <= n; ++i) {
    TrajectorySample s = from;
    s.t_s = from.t_s + 0.02 * i;
    s.x_m = from.x_m + (x - from.x_m) * i / n;
    s.y_m = from.y_m + (y - from.y_m) * i / n;
    s.state = state;
    rec.samples.push_back(s);
  }
}

RunRecord start_at(double x, double y) {
  RunRecord rec;
  rec.has_truth = true;
  TrajectorySample s;
  s.x_m = x;
  s.y_m = y;
  s.state = NavState::kFollowRow;
  rec.samples.push_back(s);
  return rec;
}

}  // namespace

TEST_CASE("evaluator: a clean two-row run", "[evaluator]") {
  RunRecord rec = start_at(0.0, 0.01);
  leg(rec, 10.0, 0.01, NavState::kFollowRow);  // row 0, 1 cm to its left
  leg(rec, 11.2, 0.01, NavState::kExitRow);    // 1.2 m past the row end
  leg(rec, 11.2, 0.49, NavState::kEnterRow);
  leg(rec, 10.0, 0.49, NavState::kEnterRow);
  leg(rec, 0.0, 0.49, NavState::kFollowRow);  // row 1, 1 cm to its right
  const RunMetrics m = evaluate_run(two_rows(), rec);
  CHECK(m.rows_total == 2);
  CHECK(m.rows_visited == 2);
  CHECK(m.visited_pct == Approx(100.0));
  CHECK(m.missed_crops_per_row == Approx(0.0));
  CHECK(m.mean_dist_cm == Approx(1.0).epsilon(1e-6));
  CHECK(m.std_dist_cm == Approx(0.0).margin(1e-4));
  REQUIRE(m.maneuvers_m.size() == 1);
  CHECK(m.maneuver_space_m == Approx(1.2).epsilon(1e-6));
  CHECK(m.path_length_m == Approx(10.0 + 1.2 + 0.48 + 1.2 + 10.0).epsilon(1e-6));
  CHECK(m.sim_time_s == Approx(0.02 * (rec.samples.size() - 1)).epsilon(1e-9));
}

TEST_CASE("evaluator: a row driven again after a row change is counted, a gap resumed is not",
          "[evaluator]") {
  // Issue 12's stress runs: after row 0 the robot drove row 0 back as "row 2", then row 1; every
  // row visited, so only this count tells. Path: row 0 out, the headland, row 0 back.
  RunRecord again = start_at(0.0, 0.01);
  leg(again, 10.0, 0.01, NavState::kFollowRow);
  leg(again, 11.0, 0.01, NavState::kExitRow);
  leg(again, 10.0, 0.05, NavState::kEnterRow);
  leg(again, 0.0, 0.02, NavState::kFollowRow);  // row 0 again
  leg(again, -1.0, 0.02, NavState::kExitRow);
  leg(again, 0.0, 0.49, NavState::kEnterRow);
  leg(again, 10.0, 0.49, NavState::kFollowRow);  // row 1
  const RunMetrics m = evaluate_run(two_rows(), again);
  CHECK(m.rows_visited == 2);
  CHECK(m.rows_driven_again == 1);
  CHECK(metrics_to_json(m).find("\"rows_driven_again\": 1,") != std::string::npos);

  // The same row with a gap resumed (exit_row back into follow_row) and a row entered anew
  // after an empty window (follow_row, enter_row, follow_row): one traversal, nothing counted.
  RunRecord once = start_at(0.0, 0.01);
  leg(once, 4.0, 0.01, NavState::kFollowRow);
  leg(once, 4.5, 0.01, NavState::kExitRow);
  leg(once, 7.0, 0.01, NavState::kFollowRow);
  leg(once, 7.2, 0.02, NavState::kEnterRow);
  leg(once, 10.0, 0.01, NavState::kFollowRow);
  leg(once, 11.0, 0.01, NavState::kExitRow);
  leg(once, 10.0, 0.49, NavState::kEnterRow);
  leg(once, 0.0, 0.49, NavState::kFollowRow);
  CHECK(evaluate_run(two_rows(), once).rows_driven_again == 0);

  // A touch of the row just left (under 1 m of follow_row before the window empties) is the
  // entry's, not a second traversal.
  RunRecord touch = start_at(0.0, 0.01);
  leg(touch, 10.0, 0.01, NavState::kFollowRow);
  leg(touch, 11.0, 0.01, NavState::kExitRow);
  leg(touch, 10.0, 0.03, NavState::kEnterRow);
  leg(touch, 9.5, 0.03, NavState::kFollowRow);  // 0.5 m on row 0
  leg(touch, 9.2, 0.49, NavState::kEnterRow);
  leg(touch, 0.0, 0.49, NavState::kFollowRow);
  const RunMetrics t = evaluate_run(two_rows(), touch);
  CHECK(t.rows_driven_again == 0);
  CHECK(t.rows_visited == 2);

  // A touch of the next row, then row 0 driven again: the row change before the touch counts.
  RunRecord touch_then_again = start_at(0.0, 0.01);
  leg(touch_then_again, 10.0, 0.01, NavState::kFollowRow);
  leg(touch_then_again, 11.0, 0.01, NavState::kExitRow);
  leg(touch_then_again, 10.0, 0.45, NavState::kEnterRow);
  leg(touch_then_again, 9.5, 0.47, NavState::kFollowRow);  // 0.5 m on row 1
  leg(touch_then_again, 9.2, 0.03, NavState::kEnterRow);
  leg(touch_then_again, 0.0, 0.02, NavState::kFollowRow);  // row 0 again
  CHECK(evaluate_run(two_rows(), touch_then_again).rows_driven_again == 1);
}

TEST_CASE("evaluator: half a row missed, and distances of a weaving path", "[evaluator]") {
  RunRecord rec = start_at(0.0, 0.02);
  leg(rec, 10.0, -0.02, NavState::kFollowRow);  // crosses the row: |d| from 2 cm to 0 to 2 cm
  leg(rec, 11.0, 0.0, NavState::kExitRow);
  leg(rec, 11.0, 0.5, NavState::kEnterRow);
  leg(rec, 10.0, 0.5, NavState::kEnterRow);
  leg(rec, 5.0, 0.5, NavState::kFollowRow);  // stops half way: crops at x < 4.9 missed
  const RunMetrics m = evaluate_run(two_rows(), rec);
  CHECK(m.rows[0].missed == 0);
  CHECK(m.rows[1].missed == 25);  // x = 0, 0.2, ..., 4.8
  CHECK(m.rows_visited == 1);
  CHECK(m.visited_pct == Approx(50.0));
  CHECK(m.missed_crops_per_row == Approx(12.5));
  // Row 0: |d| uniform on [0, 2] cm (mean 1, std 2/sqrt(12)); row 1: 0 cm, half as many samples.
  const double n0 = 1000, n1 = 500;
  const double mean = (n0 * 1.0) / (n0 + n1);
  CHECK(m.mean_dist_cm == Approx(mean).epsilon(0.01));
  CHECK(m.maneuver_space_m == Approx(1.0).epsilon(1e-6));
}

TEST_CASE("evaluator: no ground-truth poses gives zeros, never NaN", "[evaluator]") {
  RunRecord rec = start_at(NAN, NAN);
  leg(rec, NAN, NAN, NavState::kFollowRow);
  const RunMetrics m = evaluate_run(two_rows(), rec);
  CHECK(m.path_length_m == 0.0);
  CHECK(m.mean_dist_cm == 0.0);
  CHECK(m.rows_visited == 0);
  CHECK(m.missed_crops_per_row == Approx(51.0));
}

TEST_CASE("evaluator: yaw-rate RMS and its rate of change over follow_row ticks only",
          "[evaluator]") {
  // 10 Hz; following with ω alternating ±0.1 rad/s, then an exit with a large ω that must not
  // count, then following again at a constant ω (no change, but the jump into it is across a
  // non-following tick and does not count either).
  RunRecord rec;
  auto add = [&](double omega, NavState state) {
    TrajectorySample s;
    s.t_s = 0.1 * static_cast<double>(rec.samples.size());
    s.omega_radps = omega;
    s.state = state;
    rec.samples.push_back(s);
  };
  for (int i = 0; i < 10; ++i) add(i % 2 ? 0.1 : -0.1, NavState::kFollowRow);
  add(2.0, NavState::kExitRow);
  add(-2.0, NavState::kEnterRow);
  for (int i = 0; i < 10; ++i) add(0.1, NavState::kFollowRow);
  RunMetrics m;
  evaluate_commands(rec, m);
  CHECK(m.omega_rms_radps == Approx(0.1));
  // 9 jumps of 0.2 rad/s in 0.1 s and 9 of none: sqrt(9 · 2² / 18).
  CHECK(m.omega_jerk_rms_radps2 == Approx(std::sqrt(9.0 * 4.0 / 18.0)));
  // evaluate_run fills them too, ground truth or not.
  const RunMetrics full = evaluate_run(two_rows(), rec);
  CHECK(full.omega_jerk_rms_radps2 == Approx(m.omega_jerk_rms_radps2));
  // A smooth ramp has a constant rate.
  RunRecord ramp;
  for (int i = 0; i < 20; ++i) {
    TrajectorySample s;
    s.t_s = 0.05 * i;
    s.omega_radps = 0.01 * i;
    s.state = NavState::kFollowRow;
    ramp.samples.push_back(s);
  }
  RunMetrics r;
  evaluate_commands(ramp, r);
  CHECK(r.omega_jerk_rms_radps2 == Approx(0.2));
  RunMetrics none;
  evaluate_commands(RunRecord{}, none);
  CHECK(none.omega_rms_radps == 0.0);
  CHECK(none.omega_jerk_rms_radps2 == 0.0);
}

TEST_CASE("evaluator: metrics.json has exactly the schema's keys, in its order", "[evaluator]") {
  RunMetrics m;
  m.completed = true;
  m.stop_reason = "field \"done\"";
  m.stop_code = "field_done";
  m.ticks_without_control = 7;
  const std::string json = metrics_to_json(m);
  std::vector<std::string> keys;
  const std::regex key_re("\"([a-z0-9_]+)\": ");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), key_re);
       it != std::sregex_iterator(); ++it)
    keys.push_back((*it)[1]);
  const std::vector<std::string> expected = {"completed",
                                             "stop_reason",
                                             "stop_code",
                                             "rows_total",
                                             "rows_visited",
                                             "visited_pct",
                                             "mean_dist_cm",
                                             "std_dist_cm",
                                             "missed_crops_per_row",
                                             "maneuver_space_m",
                                             "rows_driven_again",
                                             "omega_rms_radps",
                                             "omega_jerk_rms_radps2",
                                             "path_length_m",
                                             "sim_time_s",
                                             "wall_time_s",
                                             "real_time_factor",
                                             "commands_sanitized",
                                             "ticks_without_control",
                                             "stale_frames",
                                             "missing_frames",
                                             "ticks_without_frame"};
  CHECK(keys == expected);
  std::vector<std::string> schema_keys;
  for (const MetricSpec& spec : run_metric_schema()) schema_keys.push_back(spec.key);
  CHECK(schema_keys == expected);
  CHECK(json.find("\"completed\": true") != std::string::npos);
  CHECK(json.find("field \\\"done\\\"") != std::string::npos);
  CHECK(json.find("\"stop_code\": \"field_done\"") != std::string::npos);
  CHECK(json.find("\"ticks_without_control\": 7,\n") != std::string::npos);
  CHECK(json.find("\"ticks_without_frame\": 0\n}") != std::string::npos);
}

TEST_CASE("evaluator: the metric schema formats values for people", "[evaluator]") {
  const MetricSpec* mean = find_metric("mean_dist_cm");
  REQUIRE(mean != nullptr);
  CHECK(metric_title(*mean) == "mean distance to the row (cm)");
  CHECK(format_metric_value(*mean, "0.34567") == "0.35");
  CHECK(format_metric_value(*mean, "null") == "null");  // not a number: as it is
  const MetricSpec* rows = find_metric("rows_visited");
  REQUIRE(rows != nullptr);
  CHECK(metric_title(*rows) == "rows visited");
  CHECK(format_metric_value(*rows, "3") == "3");
  CHECK(format_metric_value(*find_metric("stop_reason"), "time limit") == "time limit");
  CHECK(find_metric("no_such_metric") == nullptr);
}

TEST_CASE("evaluator: trajectory.csv has one line per sample and the issue's columns",
          "[evaluator]") {
  RunRecord rec = start_at(0.0, 0.0);
  leg(rec, 0.05, 0.0, NavState::kFollowRow);
  std::ostringstream csv;
  write_trajectory_csv(rec, csv);
  const std::string text = csv.str();
  CHECK(text.rfind("t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,state,camera,e_x,e_theta_rad", 0) == 0);
  CHECK(std::count(text.begin(), text.end(), '\n') == 1 + static_cast<long>(rec.samples.size()));
}

TEST_CASE("evaluator: the followed row on a many-row field with overlapping wavy rows",
          "[evaluator]") {
  // 40 s-shaped rows 0.5 m apart with a 0.6 m sine: every row's bounding box overlaps its
  // neighbours', so skipping rows by their boxes must still find the nearest. The path weaves
  // across rows 14-22.
  GroundTruth t;
  for (int r = 0; r < 40; ++r) {
    GroundTruthRow row;
    const double y0 = 0.5 * r;
    for (int k = 0; k <= 400; ++k) {
      row.x_m.push_back(0.05 * k);
      row.y_m.push_back(y0 + 0.6 * std::sin(2.0 * M_PI * 0.05 * k / 5.0));
    }
    t.rows.push_back(row);
  }
  RunRecord rec = start_at(0.5, 9.0);
  for (int k = 1; k <= 20; ++k)
    leg(rec, 0.5 + 0.9 * k, 9.0 + 1.6 * std::sin(0.7 * k), NavState::kFollowRow);
  const RunMetrics m = evaluate_run(t, rec);

  // The reference: every row's polyline for every sample.
  std::vector<int> votes(t.rows.size(), 0);
  for (const TrajectorySample& s : rec.samples) {
    int best_row = -1;
    double best = INFINITY;
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const PolylineDistance d = distance_to_polyline(t.rows[r].x_m, t.rows[r].y_m, s.x_m, s.y_m);
      if (d.interior && d.distance_m < best) {
        best = d.distance_m;
        best_row = static_cast<int>(r);
      }
    }
    if (best_row >= 0) ++votes[best_row];
  }
  const int row = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  double sum = 0.0;
  int n = 0;
  for (const TrajectorySample& s : rec.samples) {
    const PolylineDistance d = distance_to_polyline(t.rows[row].x_m, t.rows[row].y_m, s.x_m, s.y_m);
    if (!d.interior) continue;
    sum += d.distance_m;
    ++n;
  }
  REQUIRE(n > 0);
  CHECK(m.distance_samples == n);
  CHECK(m.mean_dist_cm == 100.0 * (sum / n));  // the same row and the same sums, exactly
}
