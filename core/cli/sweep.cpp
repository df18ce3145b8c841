// `cropnav sweep SWEEP.yaml [--jobs N] [--out DIR]`: a grid of scenario overrides times seeds,
// each run its own `cropnav run` process, N at a time, resumable, with summary tables and plots.
// With --slurm the runs go to a Slurm cluster as one job array instead; --status follows it.
//
// Sweep file:
//   scenario: ../paper_test_field.yaml        # relative to the sweep file
//   seeds: [0, 1, 2]                          # or {from: 0, to: 4}
//   run_time_limit_s: 1800                    # wall-clock limit of one run (then: failed)
//   set: {controller.params.x: 1}             # fixed overrides for every run
//   grid:                                     # every combination, in this order
//     robot.params.front_camera.tilt_deg,robot.params.back_camera.tilt_deg: {from: 50, to: 90,
//     step: 2.5} navigation.row_spacing: [assumed, estimate] scenario: [field1.yaml, field2.yaml]
//     # the scenario itself can be an axis
//   paper_range: [62, 80]                     # optional: shaded on the plots (paper: 100 %)
//   x_label: "actual camera tilt (deg)"       # optional
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/filesystem.hpp>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "command.hpp"
#include "cropnav/core/host.hpp"
#include "cropnav/tools/flat_json.hpp"
#include "cropnav/tools/gnuplot.hpp"
#include "cropnav/tools/slurm.hpp"

namespace po = boost::program_options;
namespace fs = boost::filesystem;

namespace cropnav::cli {
using tools::gnuplot_quote;
using tools::read_flat_json_file;
using tools::run_gnuplot;

namespace {

volatile sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

struct Axis {
  std::vector<std::string> keys;  // several keys take the same value (e.g. both camera tilts)
  std::vector<std::string> values;
};

struct SweepSpec {
  std::string file;
  std::string scenario;  // absolute or relative to cwd, already resolved
  std::vector<std::int64_t> seeds{0};
  double run_time_limit_s = 1800.0;
  std::vector<std::pair<std::string, std::string>> fixed;
  std::vector<Axis> axes;
  std::vector<double> paper_range;
  std::string x_label;
};

struct RunSpec {
  int index = 0;
  std::string scenario;
  std::vector<std::pair<std::string, std::string>> axis_values;  // key path -> value
  std::int64_t seed = 0;
  std::string dir;
};

[[noreturn]] void sweep_fail(const std::string& file, const YAML::Node& node,
                             const std::string& key, const std::string& what) {
  const YAML::Mark mark = node.Mark();
  std::string where = file;
  if (!mark.is_null()) {
    where += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }
  throw ConfigError(where + ": " + key + ": " + what);
}

std::string format_number(double value) {
  std::ostringstream out;
  out << std::setprecision(10) << value;
  return out.str();
}

std::vector<std::string> read_values(const std::string& file, const YAML::Node& node,
                                     const std::string& key) {
  std::vector<std::string> values;
  if (node.IsSequence()) {
    for (const auto& item : node) {
      if (!item.IsScalar()) sweep_fail(file, item, key, "expected scalar values");
      values.push_back(item.Scalar());
    }
  } else if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.Scalar();
      if (k != "from" && k != "to" && k != "step") {
        sweep_fail(file, kv.first, key + "." + k, "unknown key; allowed keys: from, to, step");
      }
    }
    double from = 0, to = 0, step = 1;
    try {
      if (!node["from"] || !node["to"]) sweep_fail(file, node, key, "a range needs from and to");
      from = node["from"].as<double>();
      to = node["to"].as<double>();
      if (node["step"]) step = node["step"].as<double>();
    } catch (const YAML::Exception&) {
      sweep_fail(file, node, key, "from, to and step must be numbers");
    }
    if (!(step > 0) || to < from) sweep_fail(file, node, key, "expected from <= to and step > 0");
    const int n = static_cast<int>(std::floor((to - from) / step + 1e-9)) + 1;
    if (n > 100000) sweep_fail(file, node, key, "range has too many values");
    for (int i = 0; i < n; ++i) values.push_back(format_number(from + i * step));
  } else if (node.IsScalar()) {
    values.push_back(node.Scalar());
  } else {
    sweep_fail(file, node, key, "expected a list, a {from, to, step} range or a value");
  }
  if (values.empty()) sweep_fail(file, node, key, "no values");
  return values;
}

std::string resolve_relative(const std::string& sweep_file, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(sweep_file).parent_path() / p;
  return p.lexically_normal().string();
}

SweepSpec load_sweep(const std::string& file) {
  if (!fs::exists(file)) throw ConfigError(file + ": sweep file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(file + ": expected a map at the top level");
  static const std::set<std::string> allowed = {
      "scenario", "seeds", "run_time_limit_s", "set", "grid", "paper_range", "x_label"};
  for (const auto& kv : root) {
    if (!allowed.count(kv.first.Scalar())) {
      sweep_fail(file, kv.first, kv.first.Scalar(),
                 "unknown key; allowed keys: scenario, seeds, run_time_limit_s, set, grid, "
                 "paper_range, x_label");
    }
  }
  SweepSpec spec;
  spec.file = file;
  if (root["scenario"]) spec.scenario = resolve_relative(file, root["scenario"].Scalar());
  if (root["seeds"]) {
    spec.seeds.clear();
    for (const auto& v : read_values(file, root["seeds"], "seeds")) {
      std::int64_t seed = 0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), seed);
      if (ec != std::errc() || end != v.data() + v.size() || seed < 0) {
        sweep_fail(file, root["seeds"], "seeds", "expected integers >= 0, found '" + v + "'");
      }
      spec.seeds.push_back(seed);
    }
  }
  if (root["run_time_limit_s"]) {
    try {
      spec.run_time_limit_s = root["run_time_limit_s"].as<double>();
    } catch (const YAML::Exception&) {
      sweep_fail(file, root["run_time_limit_s"], "run_time_limit_s", "expected seconds");
    }
    if (!(spec.run_time_limit_s > 0)) {
      sweep_fail(file, root["run_time_limit_s"], "run_time_limit_s", "must be > 0");
    }
  }
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) sweep_fail(file, set, "set", "expected a map KEY.PATH: VALUE");
    for (const auto& kv : set) {
      if (!kv.second.IsScalar())
        sweep_fail(file, kv.second, "set." + kv.first.Scalar(), "expected a value");
      spec.fixed.emplace_back(kv.first.Scalar(), kv.second.Scalar());
    }
  }
  if (const YAML::Node grid = root["grid"]) {
    if (!grid.IsMap()) sweep_fail(file, grid, "grid", "expected a map KEY.PATH: VALUES");
    for (const auto& kv : grid) {
      Axis axis;
      std::stringstream keys(kv.first.Scalar());
      std::string key;
      while (std::getline(keys, key, ',')) {
        if (!key.empty()) axis.keys.push_back(key);
      }
      if (axis.keys.empty()) sweep_fail(file, kv.first, "grid", "empty key");
      axis.values = read_values(file, kv.second, "grid." + kv.first.Scalar());
      if (axis.keys[0] == "scenario") {
        for (auto& v : axis.values) v = resolve_relative(file, v);
      }
      spec.axes.push_back(axis);
    }
  }
  if (const YAML::Node range = root["paper_range"]) {
    if (!range.IsSequence() || range.size() != 2) {
      sweep_fail(file, range, "paper_range", "expected [low, high]");
    }
    try {
      spec.paper_range = {range[0].as<double>(), range[1].as<double>()};
    } catch (const YAML::Exception&) {
      sweep_fail(file, range, "paper_range", "expected two numbers [low, high]");
    }
  }
  if (root["x_label"]) spec.x_label = root["x_label"].Scalar();
  const bool scenario_axis = std::any_of(spec.axes.begin(), spec.axes.end(),
                                         [](const Axis& a) { return a.keys[0] == "scenario"; });
  if (spec.scenario.empty() && !scenario_axis) {
    throw ConfigError(file + ": scenario: missing (give `scenario:` or a `scenario` grid axis)");
  }
  return spec;
}

std::vector<RunSpec> expand(const SweepSpec& spec, const std::string& out_dir) {
  std::vector<RunSpec> runs;
  std::vector<size_t> index(spec.axes.size(), 0);
  while (true) {
    for (std::int64_t seed : spec.seeds) {
      RunSpec run;
      run.index = static_cast<int>(runs.size());
      run.scenario = spec.scenario;
      run.seed = seed;
      for (size_t a = 0; a < spec.axes.size(); ++a) {
        for (const auto& key : spec.axes[a].keys) {
          const std::string& value = spec.axes[a].values[index[a]];
          if (key == "scenario") {
            run.scenario = value;
          }
          run.axis_values.emplace_back(key, value);
        }
      }
      std::ostringstream name;
      name << "run_" << std::setw(4) << std::setfill('0') << run.index;
      run.dir = (fs::path(out_dir) / "runs" / name.str()).string();
      runs.push_back(run);
    }
    // Odometer over the axes: the last axis changes fastest.
    int a = static_cast<int>(spec.axes.size()) - 1;
    while (a >= 0 && ++index[a] == spec.axes[a].values.size()) index[a--] = 0;
    if (a < 0) break;
  }
  return runs;
}

std::vector<std::string> run_arguments(const SweepSpec& spec, const RunSpec& run) {
  std::vector<std::string> args = {
      "run", run.scenario, "--out", run.dir, "--quiet", "--seed", std::to_string(run.seed)};
  for (const auto& [key, value] : spec.fixed) args.insert(args.end(), {"--set", key + "=" + value});
  for (const auto& [key, value] : run.axis_values) {
    if (key != "scenario") args.insert(args.end(), {"--set", key + "=" + value});
  }
  return args;
}

std::string describe_run(const std::vector<std::string>& args) {
  std::string text;
  for (const auto& a : args) text += (text.empty() ? "" : " ") + a;
  return text;
}

struct Running {
  RunSpec run;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
};

pid_t launch(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid != 0) {
    // Both sides set the group (the shell idiom), so a kill(-pid) right after fork() can not
    // miss a child that has not run setpgid yet.
    if (pid > 0) ::setpgid(pid, pid);
    return pid;
  }
  // Child: own process group (so a time-out kills the whole run), output to the run's log.
  ::setpgid(0, 0);
  FILE* out = std::freopen(log.c_str(), "w", stdout);
  if (out) ::dup2(::fileno(stdout), ::fileno(stderr));
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  std::perror("execv");
  ::_exit(127);
}

// Kills a run and everything it started; falls back to the pid if its group is not there.
void kill_run(pid_t pid) {
  if (::kill(-pid, SIGKILL) != 0) ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

// The exit code a finished run left, or nullopt when the file is missing or unreadable (an
// interrupted sweep): such a run counts as not done and runs again.
std::optional<int> read_exit_code(const fs::path& file) {
  std::ifstream in(file.string());
  int code = 0;
  if (!(in >> code)) return std::nullopt;
  return code;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void print_progress(int done, int failed, int total, double elapsed_s, bool tty) {
  const int width = 30;
  const int filled = total ? done * width / total : width;
  std::ostringstream line;
  line << "[" << std::string(filled, '=') << std::string(width - filled, ' ') << "] " << done << "/"
       << total << " runs, " << failed << " failed";
  if (done > 0 && done < total) {
    const double left_s = elapsed_s / done * (total - done);
    line << ", about " << static_cast<int>(left_s / 60) << " min " << static_cast<int>(left_s) % 60
         << " s left";
  }
  if (tty) {
    std::cerr << "\r" << line.str() << "   " << std::flush;
  } else {
    std::cerr << line.str() << "\n";
  }
}

// metrics.json keys, in the order of the issue; they become summary.csv columns.
const std::vector<std::string> kMetricKeys = {
    "completed",    "stop_reason", "rows_total",           "rows_visited",     "visited_pct",
    "mean_dist_cm", "std_dist_cm", "missed_crops_per_row", "maneuver_space_m", "path_length_m",
    "sim_time_s",   "wall_time_s", "real_time_factor"};
// Averaged over seeds in aggregate.csv.
const std::vector<std::string> kAggregated = {"visited_pct",      "mean_dist_cm",
                                              "std_dist_cm",      "missed_crops_per_row",
                                              "maneuver_space_m", "real_time_factor"};

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

bool is_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

struct RunResult {
  const RunSpec* run = nullptr;
  int exit_code = -1;
  std::map<std::string, std::string> metrics;
};

// A group is one combination of the swept values (everything but the seed).
struct Group {
  std::vector<std::string> values;  // in axis_values order
  std::string label;                // for tables and plots
  std::vector<const RunResult*> runs;
  int failed = 0, completed = 0;
  std::map<std::string, double> mean;  // kAggregated key -> mean over the runs that have it
};

std::string shown_value(const std::string& key, const std::string& value) {
  return key == "scenario" ? fs::path(value).stem().string() : value;
}

std::vector<Group> group_runs(const std::vector<RunResult>& results) {
  std::vector<Group> groups;
  std::map<std::vector<std::string>, size_t> index;
  for (const auto& r : results) {
    std::vector<std::string> values;
    for (const auto& kv : r.run->axis_values) values.push_back(kv.second);
    auto [it, fresh] = index.emplace(values, groups.size());
    if (fresh) {
      Group g;
      g.values = values;
      for (const auto& [key, value] : r.run->axis_values) {
        g.label += (g.label.empty() ? "" : " ") + shown_value(key, value);
      }
      if (g.label.empty()) g.label = "all";
      groups.push_back(g);
    }
    groups[it->second].runs.push_back(&r);
  }
  for (auto& g : groups) {
    std::map<std::string, std::pair<double, int>> sums;
    for (const RunResult* r : g.runs) {
      if (r->exit_code != 0) ++g.failed;
      auto c = r->metrics.find("completed");
      if (c != r->metrics.end() && c->second == "true") ++g.completed;
      for (const auto& key : kAggregated) {
        double value = 0;
        auto it = r->metrics.find(key);
        if (it != r->metrics.end() && is_number(it->second, value)) {
          sums[key].first += value;
          sums[key].second += 1;
        } else if (key == "visited_pct") {
          sums[key].second += 1;  // a run that produced no metrics visited no rows
        }
      }
    }
    for (const auto& [key, sum] : sums) {
      if (sum.second > 0) g.mean[key] = sum.first / sum.second;
    }
  }
  return groups;
}

// gnuplot reads the data blocks below with whitespace separators: keep labels one word.
std::string plot_word(const std::string& text) {
  std::string word;
  for (char c : text) word += (std::isspace(static_cast<unsigned char>(c)) || c == '"') ? '_' : c;
  return word.empty() ? "-" : word;
}

void write_sweep_outputs(const SweepSpec& spec, const std::vector<RunSpec>& runs,
                         const std::string& out_dir) {
  std::vector<RunResult> results;
  for (const auto& run : runs) {
    RunResult r;
    r.run = &run;
    const fs::path dir(run.dir);
    r.exit_code = read_exit_code(dir / "exit_code").value_or(-1);
    std::string error;
    if (fs::exists(dir / "metrics.json") &&
        !read_flat_json_file((dir / "metrics.json").string(), r.metrics, error)) {
      std::cerr << "cropnav sweep: warning: " << error << "\n";
    }
    results.push_back(r);
  }
  std::vector<std::string> axis_keys;
  for (const auto& axis : spec.axes)
    axis_keys.insert(axis_keys.end(), axis.keys.begin(), axis.keys.end());

  // summary.csv: one row per run.
  std::ofstream summary((fs::path(out_dir) / "summary.csv").string());
  summary << "run";
  for (const auto& key : axis_keys) summary << "," << csv_field(key);
  summary << ",seed";
  for (const auto& key : kMetricKeys) summary << "," << key;
  summary << ",exit_code\n";
  for (const auto& r : results) {
    summary << fs::path(r.run->dir).filename().string();
    for (const auto& [key, value] : r.run->axis_values) summary << "," << csv_field(value);
    summary << "," << r.run->seed;
    for (const auto& key : kMetricKeys) {
      auto it = r.metrics.find(key);
      summary << "," << (it == r.metrics.end() ? "" : csv_field(it->second));
    }
    summary << "," << r.exit_code << "\n";
  }
  summary.close();

  // aggregate.csv: mean over seeds per group, in grid order.
  const std::vector<Group> groups = group_runs(results);
  std::ofstream aggregate((fs::path(out_dir) / "aggregate.csv").string());
  aggregate << "group";
  for (const auto& key : axis_keys) aggregate << "," << csv_field(key);
  aggregate << ",runs,failed,completed_pct";
  for (const auto& key : kAggregated) aggregate << "," << key;
  aggregate << "\n";
  for (const auto& g : groups) {
    aggregate << csv_field(g.label);
    for (const auto& value : g.values) aggregate << "," << csv_field(value);
    aggregate << "," << g.runs.size() << "," << g.failed << ","
              << format_number(100.0 * g.completed / g.runs.size());
    for (const auto& key : kAggregated) {
      auto it = g.mean.find(key);
      aggregate << "," << (it == g.mean.end() ? "" : format_number(it->second));
    }
    aggregate << "\n";
  }
  aggregate.close();

  // Plots of visited rows and mean distance: against the first numeric axis when there is one
  // (one line per combination of the other axes), else as bars per group.
  int x_axis = -1;
  for (size_t a = 0; a < spec.axes.size() && x_axis < 0; ++a) {
    double v = 0;
    const auto& values = spec.axes[a].values;
    if (values.size() > 1 && std::all_of(values.begin(), values.end(),
                                         [&](const std::string& t) { return is_number(t, v); })) {
      x_axis = static_cast<int>(a);
    }
  }
  // Index into a group's values of each axis's first key.
  std::vector<size_t> axis_first_value;
  for (size_t a = 0, k = 0; a < spec.axes.size(); k += spec.axes[a].keys.size(), ++a) {
    axis_first_value.push_back(k);
  }
  const std::vector<std::pair<std::string, std::string>> plots = {
      {"visited_pct", "rows visited (%)"}, {"mean_dist_cm", "mean distance to the row (cm)"}};
  for (const auto& [key, label] : plots) {
    std::ostringstream gp;
    const std::string png = (fs::path(out_dir) / (key + ".png")).string();
    gp << "set terminal pngcairo size 900,540 font 'DejaVu Sans,11'\n"
       << "set output " << gnuplot_quote(png) << "\n"
       << "set key outside right top noenhanced\nset grid\n"
       << "set title " << gnuplot_quote(fs::path(spec.file).stem().string() + ": " + label)
       << " noenhanced\nset ylabel " << gnuplot_quote(label) << "\n";
    if (key == "visited_pct") gp << "set yrange [0:105]\n";
    if (x_axis >= 0) {
      const std::string x_label = spec.x_label.empty() ? spec.axes[x_axis].keys[0] : spec.x_label;
      gp << "set xlabel " << gnuplot_quote(x_label) << " noenhanced\n";
      if (spec.paper_range.size() == 2) {
        gp << "set object 1 rect from " << spec.paper_range[0] << ", graph 0 to "
           << spec.paper_range[1]
           << ", graph 1 behind fillcolor rgb '#dde8f5' fillstyle solid 1.0 noborder\n"
           << "set label 1 'paper: 100 % rows' at " << spec.paper_range[0]
           << ", graph 0.06 offset 0.5,0\n";
      }
      // One series per combination of the other axes: lines of "x mean".
      std::vector<std::string> series_order;
      std::map<std::string, std::vector<std::string>> series;
      for (const auto& g : groups) {
        std::string name;
        for (size_t a = 0; a < spec.axes.size(); ++a) {
          if (static_cast<int>(a) == x_axis) continue;
          const std::string& k = spec.axes[a].keys[0];
          const std::string& v = g.values[axis_first_value[a]];
          // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "x" + std::string.
          if (!name.empty()) name += ' ';
          if (k == "scenario") {
            name += shown_value(k, v);
          } else {
            name.append(k.substr(k.rfind('.') + 1)).append("=").append(v);
          }
        }
        if (name.empty()) name = key;
        if (!series.count(name)) series_order.push_back(name);
        auto it = g.mean.find(key);
        series[name].push_back(g.values[axis_first_value[x_axis]] + " " +
                               (it == g.mean.end() ? "NaN" : format_number(it->second)));
      }
      for (size_t i = 0; i < series_order.size(); ++i) {
        gp << "$S" << i << " << EOD\n";
        for (const auto& line : series[series_order[i]]) gp << line << "\n";
        gp << "EOD\n";
      }
      gp << "plot ";
      for (size_t i = 0; i < series_order.size(); ++i) {
        gp << (i ? ", " : "") << "$S" << i << " using 1:2 with linespoints lw 2 pt 7 title "
           << gnuplot_quote(series_order[i]);
      }
      gp << "\n";
    } else {
      gp << "$BARS << EOD\n";
      for (const auto& g : groups) {
        auto it = g.mean.find(key);
        gp << plot_word(g.label) << " " << (it == g.mean.end() ? "NaN" : format_number(it->second))
           << "\n";
      }
      gp << "EOD\nset style data histograms\nset style fill solid 0.8 border -1\n"
         << "set xtics rotate by -35 left noenhanced\nset boxwidth 0.8\n"
         << "plot $BARS using 2:xtic(1) notitle\n";
    }
    std::string error;
    if (!run_gnuplot(gp.str(), error)) std::cerr << "cropnav sweep: warning: " << error << "\n";
  }
}

struct SlurmCli {
  bool submit = false, status = false;
  std::string partition;
  int max_parallel = 0, cpus_per_run = 1;
  std::vector<std::string> sbatch_args;
};

// `--slurm` and `--status`: the same runs as a local sweep, each an array task that runs the
// run's effective scenario (written to DIR/scenarios/), states read back from the folders
// and the scheduler; the tables and plots once every run has ended.
int slurm_sweep(const SweepSpec& spec, const std::string& sweep_file, const std::string& out_dir,
                const SlurmCli& cli) {
  const std::vector<RunSpec> runs = expand(spec, out_dir);
  const fs::path scenario_dir = fs::path(out_dir) / "scenarios";
  fs::create_directories(scenario_dir);
  std::vector<tools::SlurmRun> slurm_runs;
  std::unique_ptr<PluginHost> host;
  for (const auto& run : runs) {
    tools::SlurmRun slurm_run;
    slurm_run.dir = run.dir;
    slurm_run.scenario_file =
        (scenario_dir / (fs::path(run.dir).filename().string() + ".yaml")).string();
    if (cli.submit) {
      if (!host) host = std::make_unique<PluginHost>();
      std::vector<Override> overrides;
      for (const auto& [key, value] : spec.fixed) overrides.push_back(Override{key, value});
      for (const auto& [key, value] : run.axis_values) {
        if (key != "scenario") overrides.push_back(Override{key, value});
      }
      overrides.push_back(Override{"run.seed", std::to_string(run.seed)});
      const std::string yaml = load_scenario(run.scenario, overrides, *host).effective_yaml;
      if (read_text(slurm_run.scenario_file) != yaml) write_text(slurm_run.scenario_file, yaml);
    }
    slurm_runs.push_back(slurm_run);
  }
  const std::vector<tools::SlurmRunStatus> states = tools::slurm_run_status(out_dir, slurm_runs);
  std::map<tools::SlurmRunState, int> count;
  for (const auto& s : states) ++count[s.state];
  auto counts = [&]() {
    std::ostringstream text;
    text << runs.size() << " runs: " << count[tools::SlurmRunState::kDone] << " done, "
         << count[tools::SlurmRunState::kFailed] << " failed, "
         << count[tools::SlurmRunState::kRunning] << " running, "
         << count[tools::SlurmRunState::kPending] << " pending, "
         << count[tools::SlurmRunState::kMissing] << " missing";
    return text.str();
  };
  const std::string again = "cropnav sweep " + sweep_file + " --out " + out_dir;
  if (cli.submit) {
    std::vector<tools::SlurmRun> to_submit;
    for (size_t i = 0; i < runs.size(); ++i) {
      if (states[i].state == tools::SlurmRunState::kMissing ||
          states[i].state == tools::SlurmRunState::kFailed) {
        to_submit.push_back(slurm_runs[i]);
      }
    }
    if (to_submit.empty()) {
      std::cerr << "sweep " << sweep_file << ": nothing to submit; " << counts() << "\n";
    } else {
      tools::SlurmOptions options;
      options.cropnav_exe = boost::dll::program_location().string();
      options.job_name = "cropnav-" + fs::path(sweep_file).stem().string();
      options.partition = cli.partition;
      options.max_parallel = cli.max_parallel;
      options.cpus_per_run = cli.cpus_per_run;
      options.run_time_limit_s = spec.run_time_limit_s;
      options.sbatch_args = cli.sbatch_args;
      tools::SlurmSubmission submission;
      try {
        submission = tools::submit_slurm_runs(out_dir, to_submit, options);
      } catch (const tools::SlurmError& e) {
        throw ConfigError(e.what());
      }
      for (const auto& w : submission.warnings)
        std::cerr << "cropnav sweep: warning: " << w << "\n";
      std::string jobs;
      for (const auto& id : submission.job_ids) jobs += (jobs.empty() ? "" : ", ") + id;
      std::cerr << "sweep " << sweep_file << ": submitted " << to_submit.size() << " of "
                << runs.size() << " runs as Slurm job array " << jobs << " ("
                << submission.script_file << "); follow with: " << again << " --status\n";
    }
    return kExitOk;
  }
  std::cout << "sweep " << sweep_file << " (Slurm): " << counts() << "\n";
  for (size_t i = 0; i < runs.size(); ++i) {
    if (states[i].state == tools::SlurmRunState::kDone) continue;
    std::cout << "  " << fs::path(runs[i].dir).filename().string() << " "
              << tools::slurm_state_name(states[i].state);
    if (!states[i].job.empty()) std::cout << " [" << states[i].job << "]";
    if (!states[i].reason.empty()) std::cout << ": " << states[i].reason;
    std::cout << "\n";
  }
  const int ended = count[tools::SlurmRunState::kDone] + count[tools::SlurmRunState::kFailed];
  if (ended == static_cast<int>(runs.size())) {
    write_sweep_outputs(spec, runs, out_dir);
    std::cout << "sweep done: " << runs.size() << " runs, " << count[tools::SlurmRunState::kFailed]
              << " failed; " << (fs::path(out_dir) / "summary.csv").string() << "\n";
    if (count[tools::SlurmRunState::kFailed] > 0) {
      std::cout << "resubmit the failed runs with: " << again << " --slurm\n";
    }
  }
  return kExitOk;
}

int sweep_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string sweep_file, out_dir;
  int jobs = 1;
  SlurmCli slurm;
  options.add_options()("sweep", po::value(&sweep_file)->required(), "sweep YAML file")(
      "jobs,j", po::value(&jobs)->default_value(1), "runs at a time")(
      "out", po::value(&out_dir), "output folder (default out/sweeps/<sweep name>)")(
      "slurm", po::bool_switch(&slurm.submit),
      "submit the missing and failed runs to Slurm as one job array")(
      "status", po::bool_switch(&slurm.status),
      "show the Slurm sweep's state; write the tables once every run has ended")(
      "partition", po::value(&slurm.partition), "Slurm partition (default: the cluster's)")(
      "max-parallel", po::value(&slurm.max_parallel)->default_value(0),
      "array tasks running at once (0: no limit)")(
      "cpus-per-run", po::value(&slurm.cpus_per_run)->default_value(1), "CPUs of each task")(
      "sbatch-arg", po::value(&slurm.sbatch_args)->composing(),
      "one more sbatch option, e.g. --sbatch-arg=--mem=4G (repeatable)");
  po::positional_options_description positional;
  positional.add("sweep", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional,
                          "cropnav sweep SWEEP.yaml [--jobs N] [--out DIR] | --slurm "
                          "[--partition P] [--max-parallel N] [--cpus-per-run C] "
                          "[--sbatch-arg ARG]... | --status",
                          vm, exit_code)) {
    return exit_code;
  }
  return run_guarded("sweep", [&]() {
    if (jobs < 1 || jobs > 64)
      throw ConfigError("--jobs " + std::to_string(jobs) + ": expected 1..64");
    const SweepSpec spec = load_sweep(sweep_file);
    if (out_dir.empty()) out_dir = "out/sweeps/" + fs::path(sweep_file).stem().string();
    fs::create_directories(fs::path(out_dir) / "runs");
    // One sweep per folder: a second one would start the same runs into the same folders.
    const std::string lock_path = (fs::path(out_dir) / ".sweep.lock").string();
    const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
      throw ConfigError(out_dir + ": another cropnav sweep is writing to this folder (lock " +
                        lock_path + "); wait for it or choose another --out");
    }
    if (slurm.submit && slurm.status) throw ConfigError("--slurm and --status: give one of them");
    if (slurm.submit || slurm.status) {
      if (vm.count("jobs") && !vm["jobs"].defaulted())
        throw ConfigError("--jobs: not with --slurm/--status (use --max-parallel)");
      return slurm_sweep(spec, sweep_file, fs::absolute(out_dir).lexically_normal().string(),
                         slurm);
    }
    for (const char* option : {"partition", "max-parallel", "cpus-per-run", "sbatch-arg"}) {
      if (vm.count(option) && !vm[option].defaulted())
        throw ConfigError(std::string("--") + option + ": only with --slurm");
    }
    const std::vector<RunSpec> runs = expand(spec, out_dir);
    const std::string exe = boost::dll::program_location().string();

    // Resume: a run folder with an exit_code file and the same command is finished.
    std::vector<RunSpec> pending;
    int done = 0, failed = 0;
    for (const auto& run : runs) {
      const std::string command = describe_run(run_arguments(spec, run));
      const fs::path dir(run.dir);
      const std::optional<int> code = read_exit_code(dir / "exit_code");
      if (code && read_text((dir / "command.txt").string()) == command) {
        ++done;
        if (*code != 0) ++failed;
        continue;
      }
      pending.push_back(run);
    }
    std::cerr << "sweep " << sweep_file << ": " << runs.size() << " runs (" << done
              << " already done), " << jobs << " at a time, results in " << out_dir << "\n";

    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    const bool tty = ::isatty(::fileno(stderr));
    const auto t0 = std::chrono::steady_clock::now();
    const int done_before = done, failed_before = failed;
    std::vector<Running> running;
    size_t next = 0;
    while ((next < pending.size() || !running.empty()) && !g_interrupted) {
      while (next < pending.size() && static_cast<int>(running.size()) < jobs) {
        const RunSpec& run = pending[next++];
        fs::remove_all(run.dir);
        fs::create_directories(run.dir);
        const auto run_args = run_arguments(spec, run);
        write_text((fs::path(run.dir) / "command.txt").string(), describe_run(run_args));
        const pid_t pid = launch(exe, run_args, (fs::path(run.dir) / "log.txt").string());
        if (pid < 0) {
          write_text((fs::path(run.dir) / "log.txt").string(),
                     std::string("cropnav sweep: could not start the run: ") +
                         std::strerror(errno) + "\n");
          write_text((fs::path(run.dir) / "exit_code").string(), "126\n");
          ++done;
          ++failed;
          continue;
        }
        running.push_back(Running{run, pid, std::chrono::steady_clock::now()});
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      for (auto it = running.begin(); it != running.end();) {
        int status = 0;
        const pid_t result = ::waitpid(it->pid, &status, WNOHANG);
        int code = -1;
        if (result == it->pid) {
          code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        } else if (result < 0) {
          code = 125;  // lost track of the child: count the run as failed
        } else {
          const double age_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
          if (age_s > spec.run_time_limit_s) {
            kill_run(it->pid);
            code = 124;  // like timeout(1)
            std::ofstream(fs::path(it->run.dir) / "log.txt", std::ios::app)
                << "\ncropnav sweep: killed after the run time limit of " << spec.run_time_limit_s
                << " s\n";
          }
        }
        if (code < 0) {
          ++it;
          continue;
        }
        write_text((fs::path(it->run.dir) / "exit_code").string(), std::to_string(code) + "\n");
        ++done;
        if (code != 0) ++failed;
        const double elapsed_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        print_progress(done - done_before, failed - failed_before, static_cast<int>(pending.size()),
                       elapsed_s, tty);
        it = running.erase(it);
      }
    }
    if (g_interrupted) {
      for (auto& r : running) {
        kill_run(r.pid);
        fs::remove_all(r.run.dir);  // unfinished: run again on resume
      }
      std::cerr << "\ncropnav sweep: interrupted; finished runs are kept, run the same command "
                   "to resume\n";
      return 130;
    }
    if (tty) std::cerr << "\n";

    write_sweep_outputs(spec, runs, out_dir);
    std::cerr << "sweep done: " << runs.size() << " runs, " << failed << " failed; "
              << (fs::path(out_dir) / "summary.csv").string() << "\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("sweep", "run a grid of scenario variations x seeds, resumable, with plots",
                sweep_command);

}  // namespace cropnav::cli
