// Ground-truth metrics of a run (DESIGN.md section 7) and the run record writers.
#include "cropnav/core/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <unordered_map>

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

RunMetrics evaluate_run(const GroundTruth& truth, const RunRecord& record,
                        const EvaluatorOptions& options) {
  RunMetrics m;
  const auto& samples = record.samples;
  m.rows_total = static_cast<int>(truth.rows.size());
  if (!samples.empty()) m.sim_time_s = samples.back().t_s - samples.front().t_s;

  for (size_t i = 0; i + 1 < samples.size(); ++i)
    if (has_pose(samples[i]) && has_pose(samples[i + 1]))
      m.path_length_m +=
          std::hypot(samples[i + 1].x_m - samples[i].x_m, samples[i + 1].y_m - samples[i].y_m);

  // Missed crops: a crop is covered when the path passes within cover_radius_m.
  m.rows.assign(truth.rows.size(), RowReport{});
  const SegmentGrid grid(samples, std::max(0.05, options.cover_radius_m));
  for (const GroundTruthPlant& p : truth.plants) {
    if (p.row < 0 || p.row >= m.rows_total) continue;  // weeds
    RowReport& r = m.rows[p.row];
    ++r.crops;
    if (!(grid.nearest(p.x_m, p.y_m) <= options.cover_radius_m)) ++r.missed;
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
  double sum = 0.0, sum2 = 0.0;
  for (Segment& seg : segments) {
    std::map<int, int> votes;
    for (size_t i = seg.begin; i < seg.end; ++i) {
      if (!has_pose(samples[i])) continue;
      int best_row = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int r = 0; r < m.rows_total; ++r) {
        const PolylineDistance d = distance_to_polyline(truth.rows[r].x_m, truth.rows[r].y_m,
                                                        samples[i].x_m, samples[i].y_m);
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
std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}
}  // namespace

std::string metrics_to_json(const RunMetrics& m) {
  std::ostringstream j;
  j << "{\n"
    << "  \"completed\": " << (m.completed ? "true" : "false") << ",\n"
    << "  \"stop_reason\": " << json_string(m.stop_reason) << ",\n"
    << "  \"stop_code\": " << json_string(m.stop_code) << ",\n"
    << "  \"rows_total\": " << m.rows_total << ",\n"
    << "  \"rows_visited\": " << m.rows_visited << ",\n"
    << "  \"visited_pct\": " << json_number(m.visited_pct) << ",\n"
    << "  \"mean_dist_cm\": " << json_number(m.mean_dist_cm) << ",\n"
    << "  \"std_dist_cm\": " << json_number(m.std_dist_cm) << ",\n"
    << "  \"missed_crops_per_row\": " << json_number(m.missed_crops_per_row) << ",\n"
    << "  \"maneuver_space_m\": " << json_number(m.maneuver_space_m) << ",\n"
    << "  \"path_length_m\": " << json_number(m.path_length_m) << ",\n"
    << "  \"sim_time_s\": " << json_number(m.sim_time_s) << ",\n"
    << "  \"wall_time_s\": " << json_number(m.wall_time_s) << ",\n"
    << "  \"real_time_factor\": " << json_number(m.real_time_factor) << ",\n"
    << "  \"commands_sanitized\": " << m.commands_sanitized << ",\n"
    << "  \"ticks_without_control\": " << m.ticks_without_control << "\n"
    << "}\n";
  return j.str();
}

}  // namespace cropnav
