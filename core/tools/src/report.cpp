// The HTML report of a run or sweep folder (cropnav/tools/report.hpp).
#include "cropnav/tools/report.hpp"

#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "cropnav/core/config.hpp"
#include "cropnav/core/text_format.hpp"
#include "cropnav/tools/csv.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/flat_json.hpp"
#include "cropnav/tools/gnuplot.hpp"
#include "cropnav/tools/sweep.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

const char* kPlotFolder = "report_plots";

// Plain, printable, no external fonts: tables scroll inside their own box on a narrow screen
// and print whole.
const char* kStyle =
    "body{font-family:system-ui,'DejaVu Sans',sans-serif;max-width:1200px;margin:1.5em auto;"
    "padding:0 1em;color:#222;line-height:1.4}"
    "h1{margin-bottom:.2em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}"
    ".lead{font-size:1.1em;max-width:60em}.meta{color:#555;font-size:.92em}"
    ".scroll{overflow-x:auto;max-width:100%;margin:1em 0;border:1px solid #e3e3e3}"
    "table{border-collapse:collapse;font-size:.84em}"
    "td,th{border:1px solid #d4d4d4;padding:3px 7px;text-align:right;white-space:nowrap}"
    "th{background:#eef1f7;white-space:normal;vertical-align:bottom;min-width:4em}"
    "td.l,th.l{text-align:left}tr:nth-child(even) td{background:#fafafa}"
    "pre{background:#f6f6f6;padding:.8em;overflow:auto;max-height:28em;font-size:.85em}"
    "img{max-width:100%;height:auto;border:1px solid #eee}figure{margin:1em 0}"
    "figcaption{color:#555;font-size:.9em}.frames{display:grid;grid-template-columns:repeat(auto-"
    "fill,minmax(300px,1fr));gap:8px}"
    ".frames figure{margin:0}.bad{color:#b00}a{color:#1a4fa0}"
    "@media print{body{max-width:none}.scroll{overflow:visible;border:none}"
    "pre{max-height:none}a{color:inherit;text-decoration:none}figure{break-inside:avoid}}";

std::string file_text(const fs::path& path) { return read_text_file(path).value_or(""); }

bool to_number(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(value);
}

// A relative URL of a file name or path: anything but unreserved characters and '/' escaped.
std::string url_path(const std::string& path) {
  static const char* kHex = "0123456789ABCDEF";
  std::string url;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      url += static_cast<char>(c);
    } else {
      url.append("%").append(1, kHex[c >> 4]).append(1, kHex[c & 15]);
    }
  }
  return url;
}

std::string page_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>" +
         html_escape(title) + "</title><style>" + kStyle + "</style></head><body>\n";
}

std::string figure(const std::string& src, const std::string& caption) {
  return "<figure><img src=\"" + html_escape(url_path(src)) + "\" alt=\"" + html_escape(caption) +
         "\"><figcaption>" + html_escape(caption) + "</figcaption></figure>\n";
}

// Scenario values are file paths: a reader knows them by their stem.
std::string shown_axis_value(const std::string& key, const std::string& value) {
  return key == "scenario" ? fs::path(value).stem().string() : value;
}

// Long dotted keys may break after each dot in a narrow header.
std::string key_header(const std::string& key) {
  std::string html;
  for (char c : key) {
    html += html_escape(std::string(1, c));
    if (c == '.') html += "<wbr>";
  }
  return html;
}

// ------------------------------------------------------------------ a run's page

std::string metrics_table(const std::map<std::string, std::string>& metrics) {
  std::string html = "<table><tr><th class=\"l\">metric</th><th>value</th></tr>\n";
  for (const MetricSpec& spec : run_metric_schema()) {
    const auto it = metrics.find(spec.key);
    if (it == metrics.end()) continue;
    html += "<tr><td class=\"l\">" + html_escape(spec.label) + "</td><td>" +
            html_escape(format_with_unit(spec, it->second)) + "</td></tr>\n";
  }
  return html + "</table>\n";
}

struct RunContext {
  std::string sweep_page;  // relative link back to the sweep's page; "" for a lone run
  std::string sweep_name;
  std::string setting;  // the run's values of the swept keys, for people
};

std::string run_page(const fs::path& dir, const RunContext& context) {
  const std::string name = dir.filename().string();
  std::string html = page_head((context.sweep_name.empty() ? "" : context.sweep_name + " / ") +
                               name + " — cropnav run");
  if (!context.sweep_page.empty()) {
    html += "<p class=\"meta\"><a href=\"" + html_escape(context.sweep_page) + "\">← sweep " +
            html_escape(context.sweep_name) + "</a></p>\n";
  }
  html += "<h1>" + html_escape(name) + "</h1>\n";
  if (!context.setting.empty())
    html += "<p class=\"lead\">" + html_escape(context.setting) + "</p>\n";
  if (const auto code = read_exit_code(dir)) {
    html += "<p class=\"meta\">exit code " + std::to_string(*code) +
            (*code == 0 ? "" : " (the run failed; see its log)") + "</p>\n";
  }
  std::map<std::string, std::string> metrics;
  std::string error;
  html += "<h2>Metrics</h2>\n";
  if (!fs::exists(dir / "metrics.json")) {
    html += "<p class=\"bad\">no metrics.json: the run ended before its evaluation</p>\n";
  } else if (!read_flat_json_file((dir / "metrics.json").string(), metrics, error)) {
    html += "<p class=\"bad\">" + html_escape(error) + "</p>\n";
  } else {
    html += metrics_table(metrics);
  }
  // The images the run wrote: its plots first, then its camera's key frames.
  std::vector<std::string> plots, frames;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".png") continue;
    const std::string file = entry.path().filename().string();
    (file.rfind("camera", 0) == 0 ? frames : plots).push_back(file);
  }
  std::sort(plots.begin(), plots.end(), [](const std::string& a, const std::string& b) {
    // trajectory, then signals, then the rest by name
    auto rank = [](const std::string& f) {
      return f == "trajectory.png" ? 0 : f == "signals.png" ? 1 : 2;
    };
    return std::make_pair(rank(a), a) < std::make_pair(rank(b), b);
  });
  std::sort(frames.begin(), frames.end());
  if (!plots.empty()) html += "<h2>Trajectory and signals</h2>\n";
  for (const auto& file : plots) html += figure(file, fs::path(file).stem().string());
  if (!frames.empty()) {
    html += "<h2>Key frames</h2>\n<div class=\"frames\">\n";
    for (const auto& file : frames) html += figure(file, fs::path(file).stem().string());
    html += "</div>\n";
  }
  if (fs::exists(dir / "events.log")) {
    html += "<h2>Events</h2><pre>" + html_escape(file_text(dir / "events.log")) + "</pre>\n";
  }
  if (fs::exists(dir / "config.yaml")) {
    html +=
        "<h2>Configuration</h2><p>The effective configuration of the run "
        "(<a href=\"config.yaml\">config.yaml</a>):</p><pre>" +
        html_escape(file_text(dir / "config.yaml")) + "</pre>\n";
  }
  std::string files;
  for (const char* file : {"metrics.json", "trajectory.csv", "log.txt", "command.txt",
                           "scenario.yaml", "slurm_task.txt"}) {
    if (!fs::exists(dir / file)) continue;
    files +=
        (files.empty() ? "" : " · ") + std::string("<a href=\"") + file + "\">" + file + "</a>";
  }
  if (!files.empty()) html += "<h2>Files</h2><p>" + files + "</p>\n";
  return html + "</body></html>\n";
}

// ------------------------------------------------------------------ a sweep's page

struct SweepInfo {
  std::map<std::string, std::string> fields;  // sweep.json
  std::string get(const std::string& key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? "" : it->second;
  }
};

struct SweepRow {
  std::string run;
  std::vector<std::string> axis_values;
  std::string seed;
  std::map<std::string, std::string> values;  // every column by name
  bool has_metrics = false;
  int exit_code = -1;
};

struct Setting {
  std::vector<std::string> axis_values;
  std::vector<const SweepRow*> runs;
  int failed = 0, completed = 0;
  std::map<std::string, MeanSpread> metric;  // aggregated metrics
};

struct Sweep {
  fs::path dir;
  SweepInfo info;
  std::vector<std::string> axis_keys;  // summary.csv columns between run and seed
  std::vector<SweepRow> rows;
  std::vector<Setting> settings;  // in the grid's order
  std::vector<std::string> seeds;
};

Sweep read_sweep(const fs::path& dir) {
  Sweep sweep;
  sweep.dir = dir;
  std::string error;
  if (fs::exists(dir / "sweep.json") &&
      !read_flat_json_file((dir / "sweep.json").string(), sweep.info.fields, error)) {
    throw ConfigError(error);
  }
  const std::optional<CsvTable> table = read_csv_file(dir / "summary.csv");
  const int seed_col = table ? table->column("seed") : -1;
  if (!table || table->column("run") != 0 || seed_col < 1) {
    throw ConfigError((dir / "summary.csv").string() +
                      ": not a sweep table (expected the columns run, the swept keys, seed, ...)");
  }
  sweep.axis_keys.assign(table->header.begin() + 1, table->header.begin() + seed_col);
  std::map<std::vector<std::string>, size_t> index;
  for (const auto& record : table->rows) {
    if (record.size() != table->header.size()) continue;
    SweepRow row;
    row.run = record[0];
    row.axis_values.assign(record.begin() + 1, record.begin() + seed_col);
    row.seed = record[seed_col];
    for (size_t c = 0; c < record.size(); ++c) row.values[table->header[c]] = record[c];
    double code = 0;
    if (to_number(row.values["exit_code"], code)) row.exit_code = static_cast<int>(code);
    row.has_metrics = !row.values["completed"].empty();
    if (std::find(sweep.seeds.begin(), sweep.seeds.end(), row.seed) == sweep.seeds.end())
      sweep.seeds.push_back(row.seed);
    sweep.rows.push_back(std::move(row));
  }
  for (const SweepRow& row : sweep.rows) {
    const auto [it, fresh] = index.emplace(row.axis_values, sweep.settings.size());
    if (fresh) sweep.settings.push_back(Setting{row.axis_values, {}, 0, 0, {}});
    sweep.settings[it->second].runs.push_back(&row);
  }
  for (Setting& s : sweep.settings) {
    std::map<std::string, std::vector<double>> values;
    for (const SweepRow* r : s.runs) {
      if (r->exit_code != 0) ++s.failed;
      if (r->values.at("completed") == "true") ++s.completed;
      for (const MetricSpec& spec : run_metric_schema()) {
        if (!spec.aggregated) continue;
        double v = 0;
        const auto it = r->values.find(spec.key);
        if (it != r->values.end() && to_number(it->second, v)) {
          values[spec.key].push_back(v);
        } else if (std::string(spec.key) == "visited_pct" && !r->has_metrics) {
          values[spec.key].push_back(0.0);  // as aggregate.csv: a run without metrics visited none
        }
      }
    }
    for (const MetricSpec& spec : run_metric_schema())
      if (spec.aggregated) s.metric[spec.key] = mean_spread(values[spec.key]);
  }
  return sweep;
}

std::string setting_text(const Sweep& sweep, const std::vector<std::string>& values) {
  std::string text;
  for (size_t i = 0; i < sweep.axis_keys.size() && i < values.size(); ++i) {
    if (!text.empty()) text += ", ";
    if (sweep.axis_keys[i] == "scenario") {
      text += shown_axis_value("scenario", values[i]);
    } else {
      text += sweep.axis_keys[i] + " = " + values[i];
    }
  }
  return text;
}

// A plot's series name: values only where the key says what they are (field1 husky ibvs),
// key=value otherwise.
std::string series_label(const std::vector<std::string>& keys,
                         const std::vector<std::string>& values) {
  std::string label;
  for (size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (!label.empty()) label += ' ';
    const std::string& key = keys[i];
    const bool self_explaining =
        key == "scenario" || (key.size() > 7 && key.compare(key.size() - 7, 7, ".plugin") == 0);
    if (self_explaining) {
      label += shown_axis_value(key, values[i]);
    } else {
      label.append(key.substr(key.rfind('.') + 1)).append("=").append(values[i]);
    }
  }
  return label;
}

bool run_page_exists(const Sweep& sweep, const SweepRow& row) {
  return fs::is_directory(sweep.dir / "runs" / row.run);
}

// The plots of the report: every metric the schema plots over a sweep, mean ± std per setting.
struct PlotFile {
  std::string file;  // relative to the sweep folder
  std::string caption;
  std::string script;
};

std::vector<PlotFile> sweep_plots(const Sweep& sweep) {
  std::vector<PlotFile> plots;
  const std::string x_key = sweep.info.get("x_axis");
  const auto x_it = std::find(sweep.axis_keys.begin(), sweep.axis_keys.end(), x_key);
  const int x_col = x_key.empty() || x_it == sweep.axis_keys.end()
                        ? -1
                        : static_cast<int>(x_it - sweep.axis_keys.begin());
  std::vector<int> series_cols;
  std::vector<std::string> series_keys;
  std::stringstream in(sweep.info.get("series_axes"));
  for (std::string key; std::getline(in, key, ',');) {
    const auto it = std::find(sweep.axis_keys.begin(), sweep.axis_keys.end(), key);
    if (it == sweep.axis_keys.end()) continue;
    series_keys.push_back(key);
    series_cols.push_back(static_cast<int>(it - sweep.axis_keys.begin()));
  }
  const std::string name =
      sweep.info.get("name").empty() ? sweep.dir.filename().string() : sweep.info.get("name");
  const std::string seeds =
      std::to_string(sweep.seeds.size()) + (sweep.seeds.size() == 1 ? " seed" : " seeds");
  for (const MetricSpec& spec : run_metric_schema()) {
    if (!spec.sweep_plot) continue;
    PlotFile plot;
    plot.file = std::string(kPlotFolder) + "/" + spec.key + ".png";
    const fs::path png = sweep.dir / plot.file;
    const bool percent = std::string(spec.unit) == "%";
    const std::string title = name + ": " + spec.label;
    if (x_col < 0) {
      std::vector<ErrorBar> bars;
      for (const Setting& s : sweep.settings) {
        std::string label;
        for (size_t i = 0; i < s.axis_values.size(); ++i) {
          if (i > 0) label += ' ';
          label += shown_axis_value(sweep.axis_keys[i], s.axis_values[i]);
        }
        bars.push_back({label.empty() ? "all" : label, s.metric.at(spec.key).mean,
                        s.metric.at(spec.key).spread});
      }
      plot.script = error_bar_bars_script(title, metric_title(spec), percent, bars, png);
    } else {
      ErrorBarPlot p;
      p.title = title;
      p.x_label = sweep.info.get("x_label").empty() ? x_key : sweep.info.get("x_label");
      p.y_label = metric_title(spec);
      p.percent = percent;
      double low = 0, high = 0;
      if (to_number(sweep.info.get("paper_range_low"), low) &&
          to_number(sweep.info.get("paper_range_high"), high)) {
        p.shade_x = std::make_pair(low, high);
        const MetricSpec* claimed = find_metric(sweep.info.get("paper_metric"));
        p.shade_label = "paper: " + (claimed ? std::string(claimed->label) + " " : "") +
                        (claimed ? format_with_unit(*claimed, sweep.info.get("paper_value"))
                                 : sweep.info.get("paper_value"));
      }
      std::map<std::string, size_t> series_index;
      for (const Setting& s : sweep.settings) {
        std::vector<std::string> values;
        for (int c : series_cols) values.push_back(s.axis_values[c]);
        std::string series = series_label(series_keys, values);
        if (series.empty()) series = spec.label;
        const auto [it, fresh] = series_index.emplace(series, p.series.size());
        if (fresh) p.series.push_back({series, {}});
        double x = 0;
        if (!to_number(s.axis_values[x_col], x)) continue;
        const MeanSpread& m = s.metric.at(spec.key);
        p.series[it->second].points.push_back({x, m.mean, m.spread});
      }
      for (auto& series : p.series)
        std::stable_sort(series.points.begin(), series.points.end(),
                         [](const ErrorBarPoint& a, const ErrorBarPoint& b) { return a.x < b.x; });
      plot.script = error_bar_lines_script(p, png);
    }
    plot.caption = std::string(spec.label) + ": mean ± standard deviation over the " + seeds +
                   " of each setting" +
                   (x_col >= 0 && series_cols.size() > 0
                        ? " (series drawn slightly apart along x so that their bars stay visible)"
                        : "");
    plots.push_back(std::move(plot));
  }
  return plots;
}

/// Inside the claim's range of the x axis: per series, how many settings and the metric's
/// smallest and largest mean over seeds.
std::string paper_range_table(const Sweep& sweep, double low, double high) {
  const MetricSpec* metric = find_metric(sweep.info.get("paper_metric"));
  const std::string x_key = sweep.info.get("x_axis");
  const auto x_it = std::find(sweep.axis_keys.begin(), sweep.axis_keys.end(), x_key);
  if (metric == nullptr || x_it == sweep.axis_keys.end()) return "";
  const size_t x_col = static_cast<size_t>(x_it - sweep.axis_keys.begin());
  std::vector<std::string> series_keys;
  std::vector<size_t> series_cols;
  std::stringstream in(sweep.info.get("series_axes"));
  for (std::string key; std::getline(in, key, ',');) {
    const auto it = std::find(sweep.axis_keys.begin(), sweep.axis_keys.end(), key);
    if (it == sweep.axis_keys.end()) continue;
    series_keys.push_back(key);
    series_cols.push_back(static_cast<size_t>(it - sweep.axis_keys.begin()));
  }
  struct Span {
    int settings = 0, measured = 0;
    double min = std::numeric_limits<double>::infinity(), max = -min;
  };
  std::vector<std::string> order;
  std::map<std::string, Span> spans;
  for (const Setting& s : sweep.settings) {
    double x = 0;
    if (!to_number(s.axis_values[x_col], x) || x < low || x > high) continue;
    std::vector<std::string> values;
    for (size_t c : series_cols) values.push_back(s.axis_values[c]);
    std::string name = series_label(series_keys, values);
    if (name.empty()) name = "all";
    if (!spans.count(name)) order.push_back(name);
    Span& span = spans[name];
    ++span.settings;
    const MeanSpread& m = s.metric.at(metric->key);
    if (m.count > 0) {
      ++span.measured;
      span.min = std::min(span.min, m.mean);
      span.max = std::max(span.max, m.mean);
    }
  }
  std::string html =
      "<div class=\"scroll\"><table><tr><th class=\"l\">series</th><th>settings "
      "in the range</th><th>" +
      html_escape(metric->label) + " here (min – max of the means)</th><th>paper</th></tr>\n";
  const std::string paper_value = format_with_unit(*metric, sweep.info.get("paper_value"));
  for (const auto& name : order) {
    const Span& span = spans[name];
    std::string here = "–";
    if (span.measured > 0) {
      here = format_with_unit(*metric, format_number(span.min));
      if (span.max > span.min)
        here = format_metric_value(*metric, format_number(span.min)) + " – " +
               format_with_unit(*metric, format_number(span.max));
    }
    html += "<tr><td class=\"l\">" + html_escape(name) + "</td><td>" +
            std::to_string(span.settings) + "</td><td>" + html_escape(here) + "</td><td>" +
            html_escape(paper_value) + "</td></tr>\n";
  }
  if (order.empty()) {
    html +=
        "<tr><td colspan=\"4\" class=\"l\">no setting of this sweep lies in the range</td></tr>\n";
  }
  return html + "</table></div>\n";
}

std::string paper_section(const Sweep& sweep) {
  if (sweep.info.get("paper_claim").empty()) return "";
  std::string html = "<h2>The paper's claim</h2><p>" + html_escape(sweep.info.get("paper_source")) +
                     ": " + html_escape(sweep.info.get("paper_claim")) + "</p>\n";
  double low = 0, high = 0;
  if (to_number(sweep.info.get("paper_range_low"), low) &&
      to_number(sweep.info.get("paper_range_high"), high)) {
    const std::string x_label =
        sweep.info.get("x_label").empty() ? sweep.info.get("x_axis") : sweep.info.get("x_label");
    html += "<p>This sweep inside the paper's range " + html_escape(format_number(low)) + " – " +
            html_escape(format_number(high)) + " of " + html_escape(x_label) + ":</p>\n" +
            paper_range_table(sweep, low, high);
  }
  return html;
}

std::string axis_header_cells(const Sweep& sweep) {
  std::string html;
  for (const auto& key : sweep.axis_keys) html += "<th class=\"l\">" + key_header(key) + "</th>";
  return html;
}

std::string axis_cells(const Sweep& sweep, const std::vector<std::string>& values) {
  std::string html;
  for (size_t i = 0; i < values.size(); ++i)
    html +=
        "<td class=\"l\">" + html_escape(shown_axis_value(sweep.axis_keys[i], values[i])) + "</td>";
  return html;
}

std::string settings_table(const Sweep& sweep) {
  std::string html = "<div class=\"scroll\"><table><tr>" + axis_header_cells(sweep) +
                     "<th>runs</th><th>failed</th><th>completed</th>";
  for (const MetricSpec& spec : run_metric_schema())
    if (spec.aggregated) html += "<th>" + html_escape(metric_title(spec)) + "</th>";
  html += "</tr>\n";
  for (const Setting& s : sweep.settings) {
    html += "<tr>" + axis_cells(sweep, s.axis_values) + "<td>" + std::to_string(s.runs.size()) +
            "</td><td" + (s.failed ? " class=\"bad\"" : "") + ">" + std::to_string(s.failed) +
            "</td><td>" + std::to_string(s.completed) + " / " + std::to_string(s.runs.size()) +
            "</td>";
    for (const MetricSpec& spec : run_metric_schema())
      if (spec.aggregated)
        html += "<td>" + html_escape(format_mean_spread(spec, s.metric.at(spec.key))) + "</td>";
    html += "</tr>\n";
  }
  return html + "</table></div>\n";
}

// The columns of the run table: enough to spot an odd run; the rest is on its page.
const char* kRunColumns[] = {"completed",   "visited_pct",      "mean_dist_cm",
                             "std_dist_cm", "maneuver_space_m", "wall_time_s"};

std::string runs_table(const Sweep& sweep) {
  std::string html = "<div class=\"scroll\"><table><tr><th class=\"l\">run</th>" +
                     axis_header_cells(sweep) + "<th>seed</th>";
  for (const char* key : kRunColumns)
    html += "<th>" + html_escape(metric_title(*find_metric(key))) + "</th>";
  html += "<th>exit code</th></tr>\n";
  for (const SweepRow& row : sweep.rows) {
    const std::string page = "runs/" + row.run + "/report.html";
    html += "<tr><td class=\"l\">" +
            (run_page_exists(sweep, row) ? "<a href=\"" + html_escape(url_path(page)) + "\">" +
                                               html_escape(row.run) + "</a>"
                                         : html_escape(row.run)) +
            "</td>" + axis_cells(sweep, row.axis_values) + "<td>" + html_escape(row.seed) + "</td>";
    for (const char* key : kRunColumns) {
      const std::string value = row.values.count(key) ? row.values.at(key) : "";
      const MetricSpec& spec = *find_metric(key);
      // Flags as yes/no; numbers without their unit, which the header carries.
      const std::string shown = spec.type == MetricType::kFlag ? format_with_unit(spec, value)
                                                               : format_metric_value(spec, value);
      html += "<td>" + (value.empty() ? "–" : html_escape(shown)) + "</td>";
    }
    html += "<td" + std::string(row.exit_code != 0 ? " class=\"bad\"" : "") + ">" +
            std::to_string(row.exit_code) + "</td></tr>\n";
  }
  return html + "</table></div>\n";
}

std::string sweep_page(const Sweep& sweep) {
  const std::string name =
      sweep.info.get("name").empty() ? sweep.dir.filename().string() : sweep.info.get("name");
  std::string html = page_head(name + " — cropnav sweep");
  html += "<h1>" + html_escape(name) + "</h1>\n";
  if (!sweep.info.get("description").empty())
    html += "<p class=\"lead\">" + html_escape(sweep.info.get("description")) + "</p>\n";
  int failed = 0;
  for (const SweepRow& row : sweep.rows) failed += row.exit_code != 0;
  std::string seeds;
  for (const auto& seed : sweep.seeds) seeds += (seeds.empty() ? "" : ", ") + seed;
  html += "<p class=\"meta\">" + std::to_string(sweep.rows.size()) +
          " runs: " + std::to_string(sweep.settings.size()) + " settings × " +
          std::to_string(sweep.seeds.size()) + " seeds (" + html_escape(seeds) + "); " +
          std::to_string(failed) + " failed." +
          (sweep.info.get("file").empty()
               ? ""
               : " Sweep file <code>" + html_escape(sweep.info.get("file")) + "</code>.") +
          "</p>\n";
  html += paper_section(sweep);
  html += "<h2>Results</h2>\n";
  for (const PlotFile& plot : sweep_plots(sweep)) {
    if (fs::exists(sweep.dir / plot.file)) html += figure(plot.file, plot.caption);
  }
  html += "<h2>Per setting</h2><p>Mean ± standard deviation over the seeds of each setting.</p>\n" +
          settings_table(sweep);
  html +=
      "<h2>Every run</h2><p>Each run's name opens its page: metrics, plots, key frames, "
      "events and configuration.</p>\n" +
      runs_table(sweep);
  std::string tables;
  for (const char* file : {"summary.csv", "aggregate.csv", "sweep.json"})
    if (fs::exists(sweep.dir / file))
      tables +=
          (tables.empty() ? "" : " · ") + std::string("<a href=\"") + file + "\">" + file + "</a>";
  if (!tables.empty()) html += "<p class=\"meta\">The tables as files: " + tables + "</p>\n";
  return html + "</body></html>\n";
}

void write_sweep_report(const Sweep& sweep, std::vector<std::string>& warnings) {
  const std::string name =
      sweep.info.get("name").empty() ? sweep.dir.filename().string() : sweep.info.get("name");
  fs::create_directories(sweep.dir / kPlotFolder);
  for (const PlotFile& plot : sweep_plots(sweep)) {
    std::string error;
    if (!run_gnuplot(plot.script, error)) {
      warnings.push_back(error);
      if (!gnuplot_available()) break;  // one warning is enough
    }
  }
  for (const SweepRow& row : sweep.rows) {
    if (!run_page_exists(sweep, row)) continue;
    const fs::path run_dir = sweep.dir / "runs" / row.run;
    const RunContext context{"../../report.html", name,
                             setting_text(sweep, row.axis_values) + ", seed " + row.seed};
    write_text_file(run_dir / "report.html", run_page(run_dir, context));
  }
}

}  // namespace

MeanSpread mean_spread(const std::vector<double>& values) {
  MeanSpread m;
  m.count = static_cast<int>(values.size());
  if (values.empty()) return m;
  double sum = 0;
  for (double v : values) sum += v;
  m.mean = sum / static_cast<double>(values.size());
  if (values.size() >= 2) {
    double squares = 0;
    for (double v : values) squares += (v - m.mean) * (v - m.mean);
    m.spread = std::sqrt(squares / static_cast<double>(values.size() - 1));
  }
  return m;
}

std::string format_with_unit(const MetricSpec& spec, const std::string& value_text) {
  if (spec.type == MetricType::kFlag) {
    return value_text == "true" ? "yes" : value_text == "false" ? "no" : value_text;
  }
  const std::string shown = format_metric_value(spec, value_text);
  double number = 0;
  const std::string unit = spec.unit;
  if (unit.empty() || !to_number(value_text, number)) return shown;
  if (unit == "x") return shown + "×";
  return shown + " " + unit;  // a thin gap before every unit, % included (SI style)
}

std::string format_mean_spread(const MetricSpec& spec, const MeanSpread& value) {
  if (value.count == 0 || !std::isfinite(value.mean)) return "–";
  std::ostringstream out;
  out << std::fixed << std::setprecision(spec.decimals) << value.mean;
  if (std::isfinite(value.spread)) out << " ± " << value.spread;
  return out.str();
}

std::string report_html(const fs::path& dir) {
  const bool is_sweep = fs::exists(dir / "summary.csv");
  const bool is_run = fs::exists(dir / "metrics.json");
  if (!is_sweep && !is_run) {
    throw ConfigError(dir.string() +
                      ": neither a run folder (metrics.json) nor a sweep folder (summary.csv)");
  }
  return is_sweep ? sweep_page(read_sweep(dir)) : run_page(dir, RunContext{});
}

fs::path write_report(const fs::path& dir, std::vector<std::string>& warnings) {
  const std::string page = report_html(dir);  // checks the folder before anything is written
  if (fs::exists(dir / "summary.csv")) {
    const Sweep sweep = read_sweep(dir);
    write_sweep_report(sweep, warnings);
    // Written after the plots: the page shows only the plots that were drawn.
    const fs::path out = dir / "report.html";
    write_text_file(out, sweep_page(sweep));
    return out;
  }
  const fs::path out = dir / "report.html";
  write_text_file(out, page);
  return out;
}

}  // namespace cropnav::tools
