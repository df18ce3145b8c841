// Pictures of one run, drawn with gnuplot: trajectory.png (the field from above, rows, covered
// and missed crops, the path coloured by navigation state, row changes numbered; the paper's
// Fig. 4) and signals.png (omega, e_X and e_Theta over time with the phases shaded; Fig. 5).
#include "cropnav/tools/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/gnuplot.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

// One colour per navigation state, in NavState order: enter, follow, exit, done.
const char* kStateColour[] = {"#e69f00", "#0072b2", "#d55e00", "#666666"};
const char* kStateShade[] = {"#fbe9c4", "#d6e6f2", "#f6d8c6", "#e6e6e6"};
const char* kStateName[] = {"enter row", "follow row", "exit row", "done"};
static_assert(static_cast<int>(NavState::kDone) == 3, "one colour per navigation state");
int state_index(NavState state) { return std::clamp(static_cast<int>(state), 0, 3); }

bool has_pose(const TrajectorySample& s) { return std::isfinite(s.x_m) && std::isfinite(s.y_m); }

struct Segment {
  double t0_s, t1_s;
  int state;
};

std::vector<Segment> state_segments(const RunRecord& record) {
  std::vector<Segment> segments;
  for (const auto& s : record.samples) {
    const int state = state_index(s.state);
    if (segments.empty() || segments.back().state != state) {
      if (!segments.empty()) segments.back().t1_s = s.t_s;
      segments.push_back({s.t_s, s.t_s, state});
    }
    segments.back().t1_s = s.t_s;
  }
  return segments;
}

}  // namespace

std::string trajectory_plot_script(const fs::path& png, const RunRecord& record,
                                   const GroundTruth& truth, double cover_radius_m) {
  const std::vector<bool> covered = crop_coverage(truth, record, cover_radius_m);
  double min_x = std::numeric_limits<double>::max(), max_x = -min_x;
  double min_y = min_x, max_y = -min_x;
  auto extend = [&](double x, double y) {
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  };
  for (const auto& row : truth.rows) {
    for (size_t i = 0; i < row.x_m.size(); ++i) extend(row.x_m[i], row.y_m[i]);
  }
  for (const auto& s : record.samples) {
    if (has_pose(s)) extend(s.x_m, s.y_m);
  }
  const double span_x = std::max(1.0, max_x - min_x + 2.0);
  const double span_y = std::max(1.0, max_y - min_y + 2.0);
  // Keep metres square; bound the picture to a sensible size.
  const int width_px = 1600;
  const int height_px = std::clamp(static_cast<int>(width_px * span_y / span_x) + 120, 420, 1600);

  std::ostringstream gp;
  gp << std::setprecision(7);
  gp << "set terminal pngcairo size " << width_px << "," << height_px
     << " font 'DejaVu Sans,11'\nset output " << gnuplot_quote(png.string()) << "\n"
     << "set size ratio -1\nset xlabel 'x (m, east)'\nset ylabel 'y (m, north)'\n"
     << "set key outside right top\nset grid\n"
     << "set title 'trajectory, coloured by navigation state (numbers: row changes)'\n"
     << "set xrange [" << min_x - 1.0 << ":" << max_x + 1.0 << "]\n"
     << "set yrange [" << min_y - 1.0 << ":" << max_y + 1.0 << "]\n";
  for (int s = 0; s < 4; ++s) {
    gp << "set linetype " << 11 + s << " lc rgb '" << kStateColour[s] << "' lw 2\n";
  }
  gp << "$ROWS << EOD\n";
  for (const auto& row : truth.rows) {
    for (size_t i = 0; i < row.x_m.size(); ++i) gp << row.x_m[i] << " " << row.y_m[i] << "\n";
    gp << "\n";
  }
  gp << "EOD\n$COVERED << EOD\n";
  for (size_t i = 0; i < truth.plants.size(); ++i) {
    if (truth.plants[i].row >= 0 && covered[i])
      gp << truth.plants[i].x_m << " " << truth.plants[i].y_m << "\n";
  }
  gp << "EOD\n$MISSED << EOD\n";
  int missed = 0;
  for (size_t i = 0; i < truth.plants.size(); ++i) {
    if (truth.plants[i].row >= 0 && !covered[i]) {
      gp << truth.plants[i].x_m << " " << truth.plants[i].y_m << "\n";
      ++missed;
    }
  }
  gp << "EOD\n$WEEDS << EOD\n";
  int weeds = 0;
  for (const auto& p : truth.plants) {
    if (p.row < 0) gp << p.x_m << " " << p.y_m << "\n", ++weeds;
  }
  gp << "EOD\n$PATH << EOD\n";
  // Thin the path to at most ~20000 points: the picture can not show more.
  const size_t stride = std::max<size_t>(1, record.samples.size() / 20000);
  for (size_t i = 0; i < record.samples.size(); i += stride) {
    const auto& s = record.samples[i];
    if (has_pose(s)) gp << s.x_m << " " << s.y_m << " " << 11 + state_index(s.state) << "\n";
  }
  gp << "EOD\n";
  // Row changes: every entry into enter_row after the first is a shift to the next row.
  int change = 0;
  for (const auto& e : record.events) {
    if (e.to != NavState::kEnterRow || e.from == NavState::kEnterRow) continue;
    // The pose at the time of the event.
    auto it = std::lower_bound(record.samples.begin(), record.samples.end(), e.stamp_s,
                               [](const TrajectorySample& s, double t) { return s.t_s < t; });
    if (it == record.samples.end() || !has_pose(*it)) continue;
    ++change;
    gp << "set label " << 100 + change << " '" << change << "' at " << it->x_m << "," << it->y_m
       << " offset 0.6,0.6 font ',12' textcolor rgb '#000000' front\n";
  }
  gp << "plot $ROWS with lines lc rgb '#bbbbbb' lw 1 title 'row centre lines', "
     << "$COVERED with points pt 7 ps 0.35 lc rgb '#2ca02c' title 'crops (covered)', "
     << (missed > 0 ? "$MISSED" : "NaN")
     << " with points pt 2 ps 0.8 lc rgb '#d62728' title 'crops (missed: " << missed << ")'";
  if (weeds > 0) {
    gp << ", $WEEDS with points pt 7 ps 0.25 lc rgb '#9a9a3a' title 'weeds'";
  }
  gp << ", $PATH using 1:2:3 with lines lc variable notitle";
  for (int s = 0; s < 4; ++s) {
    gp << ", NaN with lines lt " << 11 + s << " title '" << kStateName[s] << "'";
  }
  gp << "\n";
  return gp.str();
}

namespace {

std::string signals_script(const fs::path& png, const RunRecord& record) {
  std::ostringstream gp;
  gp << std::setprecision(7);
  gp << "set terminal pngcairo size 1400,900 font 'DejaVu Sans,11'\nset output "
     << gnuplot_quote(png.string()) << "\nset grid\nset key outside right top\n";
  gp << "$SIG << EOD\n";
  const size_t stride = std::max<size_t>(1, record.samples.size() / 20000);
  for (size_t i = 0; i < record.samples.size(); i += stride) {
    const auto& s = record.samples[i];
    gp << s.t_s << " " << s.omega_radps << " ";
    if (s.has_feature)
      gp << s.e_x << " " << s.e_theta_rad * 180.0 / M_PI << "\n";
    else
      gp << "NaN NaN\n";
  }
  gp << "EOD\n";
  const auto segments = state_segments(record);
  int object = 1;
  for (const auto& seg : segments) {
    gp << "set object " << object++ << " rect from " << seg.t0_s << ", graph 0 to " << seg.t1_s
       << ", graph 1 behind fillcolor rgb '" << kStateShade[seg.state]
       << "' fillstyle solid 1.0 noborder\n";
  }
  const double t0_s = record.samples.front().t_s, t1_s = record.samples.back().t_s;
  // Fixed margins and range so the three panels share one time axis.
  gp << "set lmargin 12\nset rmargin 20\nset xrange [" << t0_s << ":" << std::max(t1_s, t0_s + 1e-3)
     << "]\n";
  gp << "set multiplot layout 3,1 title 'control signals; shading: navigation state'\n"
     << "set ylabel 'omega (rad/s)'\nplot $SIG using 1:2 with lines lc rgb '#000000' title 'omega'";
  for (int s = 0; s < 4; ++s) {
    gp << ", NaN with boxes fs solid 1.0 lc rgb '" << kStateShade[s] << "' title '" << kStateName[s]
       << "'";
  }
  gp << "\nset ylabel 'e_X (normalised)'\nplot $SIG using 1:3 with lines lc rgb '#0072b2' "
        "title 'e_X'\n"
     << "set xlabel 'time (s)'\nset ylabel 'e_{/Symbol Q} (deg)'\n"
     << "plot $SIG using 1:4 with lines lc rgb '#d55e00' title 'e_{/Symbol Q}'\n"
     << "unset multiplot\n";
  return gp.str();
}

}  // namespace

bool write_run_plots(const fs::path& dir, const RunRecord& record, const GroundTruth* truth,
                     double cover_radius_m, std::string& warning) {
  if (!gnuplot_available()) {
    warning = "gnuplot not found (install gnuplot-nox): trajectory.png and signals.png skipped";
    return false;
  }
  if (record.samples.empty()) {
    warning = "no samples recorded: plots skipped";
    return false;
  }
  bool ok = true;
  std::string error;
  if (truth != nullptr && record.has_truth) {
    const auto script = [&](const fs::path& png) {
      return trajectory_plot_script(png, record, *truth, cover_radius_m);
    };
    if (plot_to_file(dir / "trajectory.png", script, error) != PlotResult::kWritten) {
      warning += error + "; ";
      ok = false;
    }
  }
  const auto script = [&](const fs::path& png) { return signals_script(png, record); };
  if (plot_to_file(dir / "signals.png", script, error) != PlotResult::kWritten) {
    warning += error;
    ok = false;
  }
  return ok;
}

}  // namespace cropnav::tools
