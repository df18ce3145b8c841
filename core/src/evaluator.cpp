// Ground-truth metrics of a run (DESIGN.md section 7) and the run record writers.
#include "cropnav/core/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <unordered_map>

#include "cropnav/core/text_format.hpp"

namespace cropnav {

// ---------------------------------------------------------------- record writers

void write_trajectory_csv(const RunRecord& record, std::ostream& out) {
  out << "t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,state,camera,e_x,e_theta_rad,crops_in_window\n";
  std::ostringstream line;
  for (const TrajectorySample& s : record.samples) {
    line.str("");
    line << std::setprecision(9) << s.t_s << ',' << s.x_m << ',' << s.y_m << ',' << s.yaw_rad << ','
         << s.v_mps << ',' << s.omega_radps << ',' << to_string(s.state) << ','
         << to_string(s.camera) << ',';
    if (s.has_feature)
      line << s.e_x << ',' << s.e_theta_rad;
    else
      line << ',';
    line << ',' << s.crops_in_window << '\n';
    out << line.str();
  }
}

std::string format_event(const NavigationEvent& e) {
  std::ostringstream line;
  line << std::fixed << std::setprecision(2) << "t=" << e.stamp_s << "s " << to_string(e.from)
       << " -> " << to_string(e.to) << " camera=" << to_string(e.camera) << " : " << e.detail;
  return line.str();
}

void write_event_log(const RunRecord& record, std::ostream& out) {
  for (const NavigationEvent& e : record.events) out << format_event(e) << '\n';
}

// ---------------------------------------------------------------- geometry

PolylineDistance distance_to_polyline(const std::vector<double>& xs, const std::vector<double>& ys,
                                      double x_m, double y_m) {
  PolylineDistance best;
  best.distance_m = std::numeric_limits<double>::infinity();
  const size_t n = std::min(xs.size(), ys.size());
  if (n == 0) return best;
  if (n == 1) {
    best.distance_m = std::hypot(x_m - xs[0], y_m - ys[0]);
    return best;
  }
  double arc = 0.0, total = 0.0;
  for (size_t i = 0; i + 1 < n; ++i) total += std::hypot(xs[i + 1] - xs[i], ys[i + 1] - ys[i]);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double dx = xs[i + 1] - xs[i], dy = ys[i + 1] - ys[i];
    const double len2 = dx * dx + dy * dy;
    const double len = std::sqrt(len2);
    double t = len2 > 0.0 ? ((x_m - xs[i]) * dx + (y_m - ys[i]) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double d = std::hypot(x_m - (xs[i] + t * dx), y_m - (ys[i] + t * dy));
    if (d < best.distance_m) {
      best.distance_m = d;
      best.arc_m = arc + t * len;
    }
    arc += len;
  }
  best.interior = best.arc_m > 1e-9 && best.arc_m < total - 1e-9;
  return best;
}

namespace {

// A follow_row segment shorter than this is an entry's touch (the window empty again, the
// row entered anew), not a traversal: it neither counts nor marks its row as followed.
constexpr double kDrivenAgainMinM = 1.0;

double polyline_length(const GroundTruthRow& row) {
  double total = 0.0;
  for (size_t i = 0; i + 1 < row.x_m.size(); ++i)
    total += std::hypot(row.x_m[i + 1] - row.x_m[i], row.y_m[i + 1] - row.y_m[i]);
  return total;
}

double point_segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

bool has_pose(const TrajectorySample& s) { return std::isfinite(s.x_m) && std::isfinite(s.y_m); }

/// Spatial hash of the path's segments, so each crop checks only nearby ones.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<TrajectorySample>& samples, double cell_m)
      : samples_(samples), cell_m_(cell_m) {
    for (size_t i = 0; i + 1 < samples.size(); ++i) {
      const TrajectorySample &a = samples[i], &b = samples[i + 1];
      if (!has_pose(a) || !has_pose(b)) continue;
      const long x0 = cell(std::min(a.x_m, b.x_m)), x1 = cell(std::max(a.x_m, b.x_m));
      const long y0 = cell(std::min(a.y_m, b.y_m)), y1 = cell(std::max(a.y_m, b.y_m));
      for (long cx = x0; cx <= x1; ++cx)
        for (long cy = y0; cy <= y1; ++cy) cells_[key(cx, cy)].push_back(i);
    }
  }
  /// Smallest distance from (x, y) to the path, looking at most `radius_m` (<= cell) away.
  double nearest(double x, double y) const {
    double best = std::numeric_limits<double>::infinity();
    const long cx = cell(x), cy = cell(y);
    for (long ix = cx - 1; ix <= cx + 1; ++ix)
      for (long iy = cy - 1; iy <= cy + 1; ++iy) {
        auto it = cells_.find(key(ix, iy));
        if (it == cells_.end()) continue;
        for (size_t i : it->second) {
          const TrajectorySample &a = samples_[i], &b = samples_[i + 1];
          best = std::min(best, point_segment_distance(x, y, a.x_m, a.y_m, b.x_m, b.y_m));
        }
      }
    return best;
  }

 private:
  long cell(double v) const { return static_cast<long>(std::floor(v / cell_m_)); }
  static long long key(long x, long y) {
    return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffLL);
  }
  const std::vector<TrajectorySample>& samples_;
  double cell_m_;
  std::unordered_map<long long, std::vector<size_t>> cells_;
};

}  // namespace

// ---------------------------------------------------------------- metrics

std::vector<bool> crop_coverage(const GroundTruth& truth, const RunRecord& record,
                                double cover_radius_m) {
  std::vector<bool> covered(truth.plants.size(), false);
  const SegmentGrid grid(record.samples, std::max(0.05, cover_radius_m));
  for (size_t i = 0; i < truth.plants.size(); ++i) {
    const GroundTruthPlant& p = truth.plants[i];
    if (p.row < 0) continue;  // weeds
    covered[i] = grid.nearest(p.x_m, p.y_m) <= cover_radius_m;
  }
  return covered;
}

void evaluate_commands(const RunRecord& record, RunMetrics& m) {
  const auto& samples = record.samples;
  double sum2 = 0.0, jerk2 = 0.0;
  int n = 0, n_jerk = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    if (s.state != NavState::kFollowRow || !std::isfinite(s.omega_radps)) continue;
    sum2 += s.omega_radps * s.omega_radps;
    ++n;
    if (i == 0) continue;
    const TrajectorySample& p = samples[i - 1];
    const double dt_s = s.t_s - p.t_s;
    if (p.state != NavState::kFollowRow || !(dt_s > 0.0) || !std::isfinite(p.omega_radps)) continue;
    const double rate = (s.omega_radps - p.omega_radps) / dt_s;
    jerk2 += rate * rate;
    ++n_jerk;
  }
  m.omega_rms_radps = n > 0 ? std::sqrt(sum2 / n) : 0.0;
  m.omega_jerk_rms_radps2 = n_jerk > 0 ? std::sqrt(jerk2 / n_jerk) : 0.0;
}

RunMetrics evaluate_run(const GroundTruth& truth, const RunRecord& record,
                        const EvaluatorOptions& options) {
  RunMetrics m;
  const auto& samples = record.samples;
  evaluate_commands(record, m);
  m.rows_total = static_cast<int>(truth.rows.size());
  if (!samples.empty()) m.sim_time_s = samples.back().t_s - samples.front().t_s;

  for (size_t i = 0; i + 1 < samples.size(); ++i)
    if (has_pose(samples[i]) && has_pose(samples[i + 1]))
      m.path_length_m +=
          std::hypot(samples[i + 1].x_m - samples[i].x_m, samples[i + 1].y_m - samples[i].y_m);

  // Missed crops: a crop is covered when the path passes within cover_radius_m.
  m.rows.assign(truth.rows.size(), RowReport{});
  const std::vector<bool> covered = crop_coverage(truth, record, options.cover_radius_m);
  for (size_t i = 0; i < truth.plants.size(); ++i) {
    const GroundTruthPlant& p = truth.plants[i];
    if (p.row < 0 || p.row >= m.rows_total) continue;  // weeds
    RowReport& r = m.rows[p.row];
    ++r.crops;
    if (!covered[i]) ++r.missed;
  }
  int missed_total = 0;
  for (RowReport& r : m.rows) {
    r.visited = r.crops > 0 && r.missed < options.missed_for_unvisited;
    m.rows_visited += r.visited ? 1 : 0;
    missed_total += r.missed;
  }
  if (m.rows_total > 0) {
    m.visited_pct = 100.0 * m.rows_visited / m.rows_total;
    m.missed_crops_per_row = static_cast<double>(missed_total) / m.rows_total;
  }

  // Distance to the followed row: each follow_row segment follows the row nearest to most of
  // its samples; in-row samples (closest point strictly inside the row) count.
  struct Segment {
    size_t begin, end;  // [begin, end)
    int row = -1;
  };
  std::vector<Segment> segments;
  for (size_t i = 0; i < samples.size();) {
    if (samples[i].state != NavState::kFollowRow) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < samples.size() && samples[j].state == NavState::kFollowRow) ++j;
    segments.push_back({i, j, -1});
    i = j;
  }
  // Each row's bounding box: the distance to it bounds the distance to the row from below, so
  // the vote skips rows that cannot be nearer than the best so far (the same rows win; the
  // vote no longer costs every row's polyline per sample, which grew with the field).
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes(truth.rows.size());
  for (size_t r = 0; r < truth.rows.size(); ++r) {
    const GroundTruthRow& row = truth.rows[r];
    Box b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (size_t k = 0; k < row.x_m.size() && k < row.y_m.size(); ++k) {
      b.x0 = std::min(b.x0, row.x_m[k]);
      b.x1 = std::max(b.x1, row.x_m[k]);
      b.y0 = std::min(b.y0, row.y_m[k]);
      b.y1 = std::max(b.y1, row.y_m[k]);
    }
    boxes[r] = b;
  }
  std::vector<double> below(truth.rows.size());  // per sample: distance to each row's box
  double sum = 0.0, sum2 = 0.0;
  for (Segment& seg : segments) {
    std::map<int, int> votes;
    for (size_t i = seg.begin; i < seg.end; ++i) {
      if (!has_pose(samples[i])) continue;
      const double x = samples[i].x_m, y = samples[i].y_m;
      // The row whose box is nearest gives a first bound; the rows are then visited in order
      // as before, so among rows at the same distance the first still wins.
      int nearest_box = 0;
      for (int r = 0; r < m.rows_total; ++r) {
        const Box& b = boxes[r];
        below[r] =
            std::hypot(std::max({b.x0 - x, 0.0, x - b.x1}), std::max({b.y0 - y, 0.0, y - b.y1}));
        if (below[r] < below[nearest_box]) nearest_box = r;
      }
      PolylineDistance seed;
      if (m.rows_total > 0)
        seed = distance_to_polyline(truth.rows[nearest_box].x_m, truth.rows[nearest_box].y_m, x, y);
      const double bound = m.rows_total > 0 && seed.interior
                               ? seed.distance_m
                               : std::numeric_limits<double>::infinity();
      int best_row = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int r = 0; r < m.rows_total; ++r) {
        // A margin for rounding: a row skipped here is certainly farther than the nearest.
        if (below[r] > std::min(best, bound) + 1e-9) continue;
        const PolylineDistance d =
            r == nearest_box ? seed
                             : distance_to_polyline(truth.rows[r].x_m, truth.rows[r].y_m, x, y);
        if (d.interior && d.distance_m < best) {
          best = d.distance_m;
          best_row = r;
        }
      }
      if (best_row >= 0) ++votes[best_row];
    }
    int most = 0;
    for (const auto& [row, count] : votes)
      if (count > most) {
        most = count;
        seg.row = row;
      }
    if (seg.row < 0) continue;
    const GroundTruthRow& row = truth.rows[seg.row];
    for (size_t i = seg.begin; i < seg.end; ++i) {
      if (!has_pose(samples[i])) continue;
      const PolylineDistance d =
          distance_to_polyline(row.x_m, row.y_m, samples[i].x_m, samples[i].y_m);
      if (!d.interior) continue;
      sum += d.distance_m;
      sum2 += d.distance_m * d.distance_m;
      ++m.distance_samples;
    }
  }
  if (m.distance_samples > 0) {
    const double mean = sum / m.distance_samples;
    m.mean_dist_cm = 100.0 * mean;
    m.std_dist_cm = 100.0 * std::sqrt(std::max(0.0, sum2 / m.distance_samples - mean * mean));
  }

  // Rows driven again: a segment reached through a row change (exit_row, then enter_row, since
  // the segment before) on a row an earlier segment followed, each at least kDrivenAgainMinM
  // of path. A gap resumed (exit_row back to follow_row) or a row entered again after an empty
  // window (no exit_row) is the same traversal, not a second one.
  // The states since the last traversal count (an entry's touch in between does not end it).
  std::vector<bool> followed(truth.rows.size(), false);
  size_t since = 0;
  for (const Segment& seg : segments) {
    if (seg.row < 0) continue;
    bool exited = false, row_change = false;
    for (size_t i = since; i < seg.begin; ++i) {
      if (samples[i].state == NavState::kExitRow) exited = true;
      if (exited && samples[i].state == NavState::kEnterRow) row_change = true;
    }
    double length_m = 0.0;
    for (size_t i = seg.begin; i + 1 < seg.end; ++i)
      if (has_pose(samples[i]) && has_pose(samples[i + 1]))
        length_m +=
            std::hypot(samples[i + 1].x_m - samples[i].x_m, samples[i + 1].y_m - samples[i].y_m);
    if (length_m < kDrivenAgainMinM) continue;
    if (row_change && followed[seg.row]) ++m.rows_driven_again;
    followed[seg.row] = true;
    since = seg.end;
  }

  // Maneuvering space: between a follow segment and the next, how far the robot went past the
  // end line of the row it left (along the row's outward tangent at that end).
  for (size_t k = 0; k + 1 < segments.size(); ++k) {
    const Segment& seg = segments[k];
    if (seg.row < 0) continue;
    const GroundTruthRow& row = truth.rows[seg.row];
    const size_t n = std::min(row.x_m.size(), row.y_m.size());
    if (n < 2) continue;
    // The end the robot left by: the one nearer its last in-segment pose.
    const TrajectorySample& last = samples[seg.end - 1];
    if (!has_pose(last)) continue;
    const PolylineDistance d = distance_to_polyline(row.x_m, row.y_m, last.x_m, last.y_m);
    const bool at_end = d.arc_m > 0.5 * polyline_length(row);
    const size_t e = at_end ? n - 1 : 0, e2 = at_end ? n - 2 : 1;
    double tx = row.x_m[e] - row.x_m[e2], ty = row.y_m[e] - row.y_m[e2];
    const double tn = std::hypot(tx, ty);
    if (tn <= 0.0) continue;
    tx /= tn;
    ty /= tn;
    double past = 0.0;
    for (size_t i = seg.end; i < segments[k + 1].begin; ++i) {
      if (!has_pose(samples[i])) continue;
      past =
          std::max(past, (samples[i].x_m - row.x_m[e]) * tx + (samples[i].y_m - row.y_m[e]) * ty);
    }
    m.maneuvers_m.push_back(past);
  }
  if (!m.maneuvers_m.empty()) {
    double total = 0.0;
    for (double v : m.maneuvers_m) total += v;
    m.maneuver_space_m = total / m.maneuvers_m.size();
  }
  return m;
}

namespace {

std::string flag_text(bool value) { return value ? "true" : "false"; }

// One row per metric: key, label, unit, type, decimals, aggregated, plotted, summary row, value.
#define CROPNAV_REAL(field) [](const RunMetrics& m) { return json_number(m.field); }
#define CROPNAV_COUNT(field) [](const RunMetrics& m) { return std::to_string(m.field); }
const std::vector<MetricSpec> kSchema = {
    {"completed", "completed", "", MetricType::kFlag, 0, false, false, SummaryRow::kNever,
     [](const RunMetrics& m) { return flag_text(m.completed); }},
    {"stop_reason", "stop reason", "", MetricType::kText, 0, false, false, SummaryRow::kNever,
     [](const RunMetrics& m) { return m.stop_reason; }},
    {"stop_code", "stop code", "", MetricType::kText, 0, false, false, SummaryRow::kNever,
     [](const RunMetrics& m) { return m.stop_code; }},
    {"rows_total", "rows in the field", "", MetricType::kCount, 0, false, false,
     SummaryRow::kWithTruth, CROPNAV_COUNT(rows_total)},
    {"rows_visited", "rows visited", "", MetricType::kCount, 0, false, false,
     SummaryRow::kWithTruth, CROPNAV_COUNT(rows_visited)},
    {"visited_pct", "share of rows visited", "%", MetricType::kReal, 1, true, true,
     SummaryRow::kWithTruth, CROPNAV_REAL(visited_pct)},
    {"mean_dist_cm", "mean distance to the row", "cm", MetricType::kReal, 2, true, true,
     SummaryRow::kWithTruth, CROPNAV_REAL(mean_dist_cm)},
    {"std_dist_cm", "std of the distance", "cm", MetricType::kReal, 2, true, false,
     SummaryRow::kWithTruth, CROPNAV_REAL(std_dist_cm)},
    {"missed_crops_per_row", "missed crops per row", "", MetricType::kReal, 2, true, false,
     SummaryRow::kWithTruth, CROPNAV_REAL(missed_crops_per_row)},
    {"maneuver_space_m", "maneuvering space", "m", MetricType::kReal, 2, true, false,
     SummaryRow::kWithTruth, CROPNAV_REAL(maneuver_space_m)},
    {"rows_driven_again", "rows driven again", "", MetricType::kCount, 0, true, false,
     SummaryRow::kWhenNonZero, CROPNAV_COUNT(rows_driven_again)},
    {"omega_rms_radps", "RMS yaw rate while following", "rad/s", MetricType::kReal, 3, true, false,
     SummaryRow::kAlways, CROPNAV_REAL(omega_rms_radps)},
    {"omega_jerk_rms_radps2", "RMS yaw-rate change while following", "rad/s²", MetricType::kReal, 3,
     true, false, SummaryRow::kAlways, CROPNAV_REAL(omega_jerk_rms_radps2)},
    {"path_length_m", "path length", "m", MetricType::kReal, 1, false, false,
     SummaryRow::kWithTruth, CROPNAV_REAL(path_length_m)},
    {"sim_time_s", "simulated time", "s", MetricType::kReal, 1, false, false, SummaryRow::kAlways,
     CROPNAV_REAL(sim_time_s)},
    {"wall_time_s", "wall time", "s", MetricType::kReal, 1, false, false, SummaryRow::kAlways,
     CROPNAV_REAL(wall_time_s)},
    {"real_time_factor", "real-time factor", "x", MetricType::kReal, 2, true, false,
     SummaryRow::kAlways, CROPNAV_REAL(real_time_factor)},
    {"commands_sanitized", "commands sanitised (non-finite)", "", MetricType::kCount, 0, false,
     false, SummaryRow::kWhenNonZero, CROPNAV_COUNT(commands_sanitized)},
    {"ticks_without_control", "ticks without valid control", "", MetricType::kCount, 0, false,
     false, SummaryRow::kWhenNonZero, CROPNAV_COUNT(ticks_without_control)},
    {"stale_frames", "stale frames refused", "", MetricType::kCount, 0, false, false,
     SummaryRow::kWhenNonZero, CROPNAV_COUNT(stale_frames)},
    {"missing_frames", "grabs without a frame", "", MetricType::kCount, 0, false, false,
     SummaryRow::kWhenNonZero, CROPNAV_COUNT(missing_frames)},
    {"ticks_without_frame", "ticks without a fresh frame", "", MetricType::kCount, 0, false, false,
     SummaryRow::kWhenNonZero, CROPNAV_COUNT(ticks_without_frame)},
};
#undef CROPNAV_REAL
#undef CROPNAV_COUNT

}  // namespace

const std::vector<MetricSpec>& run_metric_schema() { return kSchema; }

const MetricSpec* find_metric(const std::string& key) {
  for (const MetricSpec& spec : kSchema)
    if (key == spec.key) return &spec;
  return nullptr;
}

std::string metric_title(const MetricSpec& spec) {
  std::string title = spec.label;
  if (*spec.unit != '\0') title.append(" (").append(spec.unit).append(")");
  return title;
}

std::string format_metric_value(const MetricSpec& spec, const std::string& value_text) {
  if (spec.type != MetricType::kReal && spec.type != MetricType::kCount) return value_text;
  char* end = nullptr;
  const double number = std::strtod(value_text.c_str(), &end);
  if (value_text.empty() || end != value_text.c_str() + value_text.size() || !std::isfinite(number))
    return value_text;
  std::ostringstream out;
  out << std::fixed << std::setprecision(spec.decimals) << number;
  return out.str();
}

std::string metrics_to_json(const RunMetrics& m) {
  std::string json = "{\n";
  for (size_t i = 0; i < kSchema.size(); ++i) {
    const MetricSpec& spec = kSchema[i];
    const std::string value = spec.value_text(m);
    json.append("  ").append(json_quote(spec.key)).append(": ");
    json.append(spec.type == MetricType::kText ? json_quote(value) : value);
    json.append(i + 1 < kSchema.size() ? ",\n" : "\n");
  }
  return json + "}\n";
}

}  // namespace cropnav
