// The HTML report of a run or sweep folder (cropnav/tools/report.hpp).
#include "cropnav/tools/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/core/text_format.hpp"
#include "cropnav/tools/csv.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/flat_json.hpp"
#include "cropnav/tools/sweep.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

std::string file_text(const fs::path& path) { return read_text_file(path).value_or(""); }

std::string base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kTable[(n >> 18) & 63];
    out += kTable[(n >> 12) & 63];
    out += kTable[(n >> 6) & 63];
    out += kTable[n & 63];
  }
  if (i < bytes.size()) {
    unsigned n = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kTable[(n >> 18) & 63];
    out += kTable[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string image_tag(const fs::path& png, const std::string& caption) {
  return "<figure><img alt=\"" + html_escape(caption) + "\" src=\"data:image/png;base64," +
         base64(file_text(png)) + "\"><figcaption>" + html_escape(caption) +
         "</figcaption></figure>\n";
}

std::string csv_table(const fs::path& csv, size_t max_rows = 2000) {
  const std::vector<std::vector<std::string>> records = parse_csv(file_text(csv));
  std::string html = "<div class=\"scroll\"><table>\n";
  for (size_t row = 0; row < records.size() && row <= max_rows; ++row) {
    const char* cell = row == 0 ? "th" : "td";
    html += "<tr>";
    for (const auto& f : records[row])
      html.append("<")
          .append(cell)
          .append(">")
          .append(html_escape(f))
          .append("</")
          .append(cell)
          .append(">");
    html += "</tr>\n";
  }
  html += "</table></div>\n";
  if (records.size() > max_rows + 1) {
    html += "<p>… " + std::to_string(records.size() - max_rows - 1) + " more rows: see " +
            html_escape(csv.filename().string()) + ".</p>\n";
  }
  return html;
}

// Ahmadi et al., ICRA 2020, Table II (flat Gazebo fields): the paper's value of each metric it
// reports, beside a run's.
const std::map<std::string, std::string> kTableII = {
    {"completed", "yes"},
    {"visited_pct", "100"},
    {"mean_dist_cm", "0.65 – 0.87"},
    {"std_dist_cm", "0.83 – 1.53"},
    {"missed_crops_per_row", "2.2 – 4.4"},
    {"maneuver_space_m", "≈ 1.3"},
};

const char* kStyle =
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
    "text-align:right}th{background:#eef}pre{background:#f6f6f6;padding:1em;overflow:auto;"
    "max-height:30em}img{max-width:100%}figure{margin:1em 0}.scroll{overflow:auto;"
    "max-height:40em}.bad{color:#b00}";

std::string run_section(const fs::path& dir) {
  std::map<std::string, std::string> metrics;
  std::string error;
  if (!read_flat_json_file((dir / "metrics.json").string(), metrics, error)) {
    return "<p class=\"bad\">" + html_escape(error) + "</p>";
  }
  std::string html =
      "<h2>Metrics</h2><table><tr><th>metric</th><th>this run</th><th>paper (Table II, "
      "flat fields)</th></tr>\n";
  for (const MetricSpec& spec : run_metric_schema()) {
    const auto it = metrics.find(spec.key);
    const auto paper = kTableII.find(spec.key);
    html += "<tr><td style=\"text-align:left\">" + html_escape(metric_title(spec)) + "</td><td>" +
            html_escape(it == metrics.end() ? "–" : format_metric_value(spec, it->second)) +
            "</td><td>" + (paper == kTableII.end() ? "" : paper->second) + "</td></tr>\n";
  }
  html += "</table>\n";
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".png") images.push_back(entry.path());
  std::sort(images.begin(), images.end());
  if (!images.empty()) html += "<h2>Plots</h2>\n";
  for (const auto& png : images) html += image_tag(png, png.filename().string());
  if (fs::exists(dir / "events.log")) {
    html += "<h2>Event log</h2><pre>" + html_escape(file_text(dir / "events.log")) + "</pre>\n";
  }
  if (fs::exists(dir / "config.yaml")) {
    html += "<h2>Effective configuration</h2><pre>" + html_escape(file_text(dir / "config.yaml")) +
            "</pre>\n";
  }
  return html;
}

bool to_number(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(value);
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ','))
    if (!part.empty()) parts.push_back(part);
  return parts;
}

/// Inside the claim's range of the x axis: per series, how many settings and the metric's
/// smallest and largest mean over seeds, from aggregate.csv.
std::string paper_range_table(const fs::path& dir, const std::map<std::string, std::string>& info,
                              double low, double high) {
  const std::optional<CsvTable> table = read_csv_file(dir / "aggregate.csv");
  const std::string metric_key = info.count("paper_metric") ? info.at("paper_metric") : "";
  const MetricSpec* metric = find_metric(metric_key);
  if (!table || metric == nullptr) return "";
  const int x_col = table->column(info.count("x_axis") ? info.at("x_axis") : "");
  const int m_col = table->column(metric_key);
  if (x_col < 0 || m_col < 0) return "";
  std::vector<std::string> series_keys;
  std::vector<int> series_cols;
  for (const auto& key : split_commas(info.count("series_axes") ? info.at("series_axes") : "")) {
    series_keys.push_back(key);
    series_cols.push_back(table->column(key));
  }
  struct Span {
    int settings = 0, measured = 0;
    double min = std::numeric_limits<double>::infinity(), max = -min;
  };
  std::vector<std::string> order;
  std::map<std::string, Span> spans;
  for (const auto& row : table->rows) {
    double x = 0, value = 0;
    if (x_col >= static_cast<int>(row.size()) || !to_number(row[x_col], x)) continue;
    if (x < low || x > high) continue;
    std::vector<std::string> values;
    for (int c : series_cols)
      values.push_back(c >= 0 && c < static_cast<int>(row.size()) ? row[c] : "");
    std::string name = series_name(series_keys, values);
    if (name.empty()) name = "all";
    if (!spans.count(name)) order.push_back(name);
    Span& span = spans[name];
    ++span.settings;
    if (m_col < static_cast<int>(row.size()) && to_number(row[m_col], value)) {
      ++span.measured;
      span.min = std::min(span.min, value);
      span.max = std::max(span.max, value);
    }
  }
  const std::string paper_value =
      info.count("paper_value") ? format_metric_value(*metric, info.at("paper_value")) : "";
  std::string html = "<table><tr><th>series</th><th>settings in the range</th><th>" +
                     html_escape(metric_title(*metric)) +
                     ", here (min – max of the means)</th><th>paper</th></tr>\n";
  for (const auto& name : order) {
    const Span& span = spans[name];
    std::string here = "–";
    if (span.measured > 0) {
      here = format_metric_value(*metric, format_number(span.min));
      if (span.max > span.min)
        here += " – " + format_metric_value(*metric, format_number(span.max));
    }
    html += "<tr><td style=\"text-align:left\">" + html_escape(name) + "</td><td>" +
            std::to_string(span.settings) + "</td><td>" + html_escape(here) + "</td><td>" +
            html_escape(paper_value) + "</td></tr>\n";
  }
  if (order.empty()) {
    html += "<tr><td colspan=\"4\">no setting of this sweep lies in the range</td></tr>\n";
  }
  return html + "</table>\n";
}

/// The claim the sweep file declared (sweep.json), and what the sweep measured in its range.
std::string paper_section(const fs::path& dir) {
  std::map<std::string, std::string> info;
  std::string error;
  if (!fs::exists(dir / "sweep.json")) return "";
  if (!read_flat_json_file((dir / "sweep.json").string(), info, error)) {
    return "<p class=\"bad\">" + html_escape(error) + "</p>\n";
  }
  if (!info.count("paper_claim")) return "";
  std::string html = "<h2>Paper</h2><p>" + html_escape(info["paper_source"]) + ": " +
                     html_escape(info["paper_claim"]) + "</p>\n";
  double low = 0, high = 0;
  if (to_number(info["paper_range_low"], low) && to_number(info["paper_range_high"], high)) {
    const std::string x_label = info["x_label"].empty() ? info["x_axis"] : info["x_label"];
    html += "<p>This sweep inside the paper's range " + html_escape(format_number(low)) + " – " +
            html_escape(format_number(high)) + " of " + html_escape(x_label) + ":</p>\n" +
            paper_range_table(dir, info, low, high);
  }
  return html;
}

std::string sweep_section(const fs::path& dir) {
  std::string html;
  for (const MetricSpec& spec : run_metric_schema()) {
    const std::string png = std::string(spec.key) + ".png";
    if (spec.sweep_plot && fs::exists(dir / png)) html += image_tag(dir / png, png);
  }
  html += paper_section(dir);
  if (fs::exists(dir / "aggregate.csv")) {
    html += "<h2>Per setting (mean over seeds)</h2>" + csv_table(dir / "aggregate.csv");
  }
  html += "<h2>Every run</h2>" + csv_table(dir / "summary.csv");
  html +=
      "<p>Each run's folder under <code>runs/</code> holds its metrics, plots, log and "
      "effective configuration.</p>\n";
  return html;
}

}  // namespace

std::string report_html(const fs::path& dir) {
  const bool is_sweep = fs::exists(dir / "summary.csv");
  const bool is_run = fs::exists(dir / "metrics.json");
  if (!is_sweep && !is_run) {
    throw ConfigError(dir.string() +
                      ": neither a run folder (metrics.json) nor a sweep folder (summary.csv)");
  }
  std::string html = std::string(
                         "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>"
                         "cropnav report: ") +
                     html_escape(dir.filename().string()) + "</title><style>" + kStyle +
                     "</style></head><body>\n<h1>cropnav report: " +
                     html_escape(fs::absolute(dir).lexically_normal().string()) + "</h1>\n";
  html += is_sweep ? sweep_section(dir) : run_section(dir);
  return html + "</body></html>\n";
}

fs::path write_report(const fs::path& dir) {
  const fs::path out = dir / "report.html";
  write_text_file(out, report_html(dir));
  return out;
}

}  // namespace cropnav::tools
