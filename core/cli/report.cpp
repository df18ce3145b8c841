// `cropnav report DIR`: one self-contained report.html (images inlined as data URIs, no
// scripts, no external files) for a run folder or a sweep folder.
#include <boost/filesystem.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "cropnav/tools/flat_json.hpp"

namespace po = boost::program_options;
namespace fs = boost::filesystem;

namespace cropnav::cli {
using tools::read_flat_json_file;

namespace {

std::string read_file(const fs::path& path) {
  std::ifstream in(path.string(), std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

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
         base64(read_file(png)) + "\"><figcaption>" + html_escape(caption) +
         "</figcaption></figure>\n";
}

// CSV -> HTML table (the first line is the header; "" inside quotes is a literal quote).
std::string csv_table(const fs::path& csv, size_t max_rows = 2000) {
  std::ifstream in(csv.string());
  std::string line, html = "<div class=\"scroll\"><table>\n";
  size_t row = 0, skipped = 0;
  while (std::getline(in, line)) {
    if (row > max_rows) {
      ++skipped;
      continue;
    }
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (c == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    fields.push_back(field);
    html += "<tr>";
    for (const auto& f : fields) {
      html += (row == 0 ? "<th>" : "<td>") + html_escape(f) + (row == 0 ? "</th>" : "</td>");
    }
    html += "</tr>\n";
    ++row;
  }
  html += "</table></div>\n";
  if (skipped > 0) {
    html += "<p>… " + std::to_string(skipped) + " more rows: see " +
            html_escape(csv.filename().string()) + ".</p>\n";
  }
  return html;
}

// Numbers with four significant digits; anything else as it is.
std::string readable(const std::string& value) {
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size()) return value;
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", number);
  return buffer;
}

struct PaperRow {
  const char* key;
  const char* label;
  const char* paper;  // Ahmadi et al., ICRA 2020, Table II (flat Gazebo fields)
};
const PaperRow kPaper[] = {
    {"completed", "completed", "yes"},
    {"stop_reason", "stop reason", ""},
    {"rows_total", "rows in the field", ""},
    {"rows_visited", "rows visited", ""},
    {"visited_pct", "rows visited (%)", "100"},
    {"mean_dist_cm", "mean distance to the row (cm)", "0.65 – 0.87"},
    {"std_dist_cm", "std of the distance (cm)", "0.83 – 1.53"},
    {"missed_crops_per_row", "missed crops per row", "2.2 – 4.4"},
    {"maneuver_space_m", "maneuvering space (m)", "≈ 1.3"},
    {"path_length_m", "path length (m)", ""},
    {"sim_time_s", "simulated time (s)", ""},
    {"wall_time_s", "wall time (s)", ""},
    {"real_time_factor", "real-time factor", ""},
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
  std::string html;
  if (!read_flat_json_file((dir / "metrics.json").string(), metrics, error)) {
    return "<p class=\"bad\">" + html_escape(error) + "</p>";
  }
  html +=
      "<h2>Metrics</h2><table><tr><th>metric</th><th>this run</th><th>paper (Table II, "
      "flat fields)</th></tr>\n";
  for (const auto& row : kPaper) {
    auto it = metrics.find(row.key);
    html += std::string("<tr><td style=\"text-align:left\">") + row.label + "</td><td>" +
            html_escape(it == metrics.end() ? "–" : readable(it->second)) + "</td><td>" +
            row.paper + "</td></tr>\n";
  }
  html += "</table>\n";
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".png") images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  if (!images.empty()) html += "<h2>Plots</h2>\n";
  for (const auto& png : images) html += image_tag(png, png.filename().string());
  if (fs::exists(dir / "events.log")) {
    html += "<h2>Event log</h2><pre>" + html_escape(read_file(dir / "events.log")) + "</pre>\n";
  }
  if (fs::exists(dir / "config.yaml")) {
    html += "<h2>Effective configuration</h2><pre>" + html_escape(read_file(dir / "config.yaml")) +
            "</pre>\n";
  }
  return html;
}

std::string sweep_section(const fs::path& dir) {
  std::string html;
  for (const char* png : {"visited_pct.png", "mean_dist_cm.png"}) {
    if (fs::exists(dir / png)) html += image_tag(dir / png, png);
  }
  if (fs::exists(dir / "aggregate.csv")) {
    html += "<h2>Per setting (mean over seeds)</h2>" + csv_table(dir / "aggregate.csv");
  }
  html += "<h2>Every run</h2>" + csv_table(dir / "summary.csv");
  html +=
      "<p>Paper (Ahmadi et al., ICRA 2020, Fig. 7): 100 % rows visited for an actual camera "
      "tilt of 62°–80° with 75° assumed, and for row distances of 40–60 cm with 50 cm "
      "assumed. Each run's folder under <code>runs/</code> holds its metrics, plots, log and "
      "effective configuration.</p>\n";
  return html;
}

int report_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string dir_text;
  options.add_options()("dir", po::value(&dir_text)->required(),
                        "a run folder (metrics.json) or a sweep folder (summary.csv)");
  po::positional_options_description positional;
  positional.add("dir", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional, "cropnav report DIR", vm, exit_code)) {
    return exit_code;
  }
  return run_guarded("report", [&]() {
    const fs::path dir(dir_text);
    const bool is_sweep = fs::exists(dir / "summary.csv");
    const bool is_run = fs::exists(dir / "metrics.json");
    if (!is_sweep && !is_run) {
      throw ConfigError(dir_text +
                        ": neither a run folder (metrics.json) nor a sweep folder "
                        "(summary.csv)");
    }
    std::string html = std::string(
                           "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>"
                           "cropnav report: ") +
                       html_escape(dir.filename().string()) + "</title><style>" + kStyle +
                       "</style></head><body>\n<h1>cropnav report: " +
                       html_escape(fs::absolute(dir).lexically_normal().string()) + "</h1>\n";
    html += is_sweep ? sweep_section(dir) : run_section(dir);
    html += "</body></html>\n";
    const fs::path out = dir / "report.html";
    std::ofstream file(out.string());
    if (!file) throw std::runtime_error("can not write " + out.string());
    file << html;
    std::cout << out.string() << "\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("report", "write a self-contained report.html for a run or a sweep folder",
                report_command);

}  // namespace cropnav::cli
