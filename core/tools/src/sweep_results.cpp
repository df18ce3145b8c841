// A sweep's results: the runs' metrics gathered, averaged per setting, written as tables,
// plots and sweep.json. Every metric column comes from the metric schema.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "cropnav/core/text_format.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/flat_json.hpp"
#include "cropnav/tools/gnuplot.hpp"
#include "cropnav/tools/report.hpp"
#include "cropnav/tools/sweep.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

std::string shown_value(const std::string& key, const std::string& value) {
  return key == "scenario" ? fs::path(value).stem().string() : value;
}

std::vector<std::string> axis_keys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  for (const auto& axis : spec.axes) keys.insert(keys.end(), axis.keys.begin(), axis.keys.end());
  return keys;
}

// gnuplot reads the data blocks with whitespace separators: keep labels one word.
std::string plot_word(const std::string& text) {
  std::string word;
  for (char c : text) word += (std::isspace(static_cast<unsigned char>(c)) || c == '"') ? '_' : c;
  return word.empty() ? "-" : word;
}

std::string mean_text(const SweepGroup& g, const std::string& key, const char* missing) {
  auto it = g.mean.find(key);
  return it == g.mean.end() ? missing : format_number(it->second);
}

}  // namespace

std::vector<SweepResult> collect_results(const std::vector<SweepRun>& runs,
                                         std::vector<std::string>& warnings) {
  std::vector<SweepResult> results;
  for (const SweepRun& run : runs) {
    SweepResult r;
    r.run = &run;
    r.exit_code = read_exit_code(run.dir).value_or(-1);
    const fs::path metrics = run.dir / "metrics.json";
    std::string error;
    std::error_code ec;
    if (fs::exists(metrics, ec) && !read_flat_json_file(metrics.string(), r.metrics, error)) {
      warnings.push_back(error);
      r.metrics.clear();
    }
    results.push_back(std::move(r));
  }
  return results;
}

std::vector<SweepGroup> group_results(const std::vector<SweepResult>& results) {
  std::vector<SweepGroup> groups;
  std::map<std::vector<std::string>, size_t> index;
  for (const SweepResult& r : results) {
    std::vector<std::string> values;
    for (const auto& kv : r.run->axis_values) values.push_back(kv.second);
    const auto [it, fresh] = index.emplace(values, groups.size());
    if (fresh) {
      SweepGroup g;
      g.values = values;
      for (const auto& [key, value] : r.run->axis_values) {
        if (!g.label.empty()) g.label += ' ';
        g.label += shown_value(key, value);
      }
      if (g.label.empty()) g.label = "all";
      groups.push_back(std::move(g));
    }
    groups[it->second].runs.push_back(&r);
  }
  for (SweepGroup& g : groups) {
    std::map<std::string, std::pair<double, int>> sums;  // key -> (sum, count)
    for (const SweepResult* r : g.runs) {
      if (r->exit_code != 0) ++g.failed;
      const auto c = r->metrics.find("completed");
      if (c != r->metrics.end() && c->second == "true") ++g.completed;
      for (const MetricSpec& spec : run_metric_schema()) {
        if (!spec.aggregated) continue;
        double value = 0;
        const auto it = r->metrics.find(spec.key);
        if (it != r->metrics.end() && parse_number(it->second, value)) {
          sums[spec.key].first += value;
          sums[spec.key].second += 1;
        } else if (std::string(spec.key) == "visited_pct") {
          sums[spec.key].second += 1;  // a run that produced no metrics visited no rows
        }
      }
    }
    for (const auto& [key, sum] : sums)
      if (sum.second > 0) g.mean[key] = sum.first / sum.second;
  }
  return groups;
}

std::string summary_csv(const SweepSpec& spec, const std::vector<SweepResult>& results) {
  std::ostringstream csv;
  csv << "run";
  for (const auto& key : axis_keys(spec)) csv << "," << csv_field(key);
  csv << ",seed";
  for (const MetricSpec& metric : run_metric_schema()) csv << "," << metric.key;
  csv << ",exit_code\n";
  for (const SweepResult& r : results) {
    csv << r.run->dir.filename().string();
    for (const auto& kv : r.run->axis_values) csv << "," << csv_field(kv.second);
    csv << "," << r.run->seed;
    for (const MetricSpec& metric : run_metric_schema()) {
      const auto it = r.metrics.find(metric.key);
      csv << "," << (it == r.metrics.end() ? "" : csv_field(it->second));
    }
    csv << "," << r.exit_code << "\n";
  }
  return csv.str();
}

std::string aggregate_csv(const SweepSpec& spec, const std::vector<SweepGroup>& groups) {
  std::ostringstream csv;
  csv << "group";
  for (const auto& key : axis_keys(spec)) csv << "," << csv_field(key);
  csv << ",runs,failed,completed_pct";
  for (const MetricSpec& metric : run_metric_schema())
    if (metric.aggregated) csv << "," << metric.key;
  csv << "\n";
  for (const SweepGroup& g : groups) {
    csv << csv_field(g.label);
    for (const auto& value : g.values) csv << "," << csv_field(value);
    csv << "," << g.runs.size() << "," << g.failed << ","
        << format_number(g.runs.empty() ? 0.0 : 100.0 * g.completed / g.runs.size());
    for (const MetricSpec& metric : run_metric_schema())
      if (metric.aggregated) csv << "," << mean_text(g, metric.key, "");
    csv << "\n";
  }
  return csv.str();
}

std::string series_name(const std::vector<std::string>& keys,
                        const std::vector<std::string>& values) {
  std::string name;
  for (size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (!name.empty()) name += ' ';
    if (keys[i] == "scenario") {
      name += shown_value(keys[i], values[i]);
    } else {
      name.append(keys[i].substr(keys[i].rfind('.') + 1)).append("=").append(values[i]);
    }
  }
  return name;
}

std::string sweep_plot_script(const SweepSpec& spec, const std::vector<SweepGroup>& groups,
                              const MetricSpec& metric, const fs::path& png) {
  const std::string title = metric_title(metric);
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,540 font 'DejaVu Sans,11'\n"
     << "set output " << gnuplot_quote(png.string()) << "\n"
     << "set key outside right top noenhanced\nset grid\n"
     << "set title " << gnuplot_quote(spec.name() + ": " + title) << " noenhanced\nset ylabel "
     << gnuplot_quote(title) << "\n";
  if (std::string(metric.unit) == "%") gp << "set yrange [0:105]\n";
  const int x_axis = spec.x_axis();
  if (x_axis < 0) {
    gp << "$BARS << EOD\n";
    for (const SweepGroup& g : groups)
      gp << plot_word(g.label) << " " << mean_text(g, metric.key, "NaN") << "\n";
    gp << "EOD\nset style data histograms\nset style fill solid 0.8 border -1\n"
       << "set xtics rotate by -35 left noenhanced\nset boxwidth 0.8\n"
       << "plot $BARS using 2:xtic(1) notitle\n";
    return gp.str();
  }
  const std::string x_label = spec.x_label.empty() ? spec.axes[x_axis].keys[0] : spec.x_label;
  gp << "set xlabel " << gnuplot_quote(x_label) << " noenhanced\n";
  if (spec.paper && spec.paper->has_range) {
    const PaperClaim& paper = *spec.paper;
    const MetricSpec* claimed = find_metric(paper.metric);
    std::string label = "paper: ";
    if (claimed != nullptr) label.append(claimed->label).append(" ");
    label += format_number(paper.value);
    if (claimed != nullptr && *claimed->unit != '\0') label.append(" ").append(claimed->unit);
    gp << "set object 1 rect from " << format_number(paper.range_low) << ", graph 0 to "
       << format_number(paper.range_high)
       << ", graph 1 behind fillcolor rgb '#dde8f5' fillstyle solid 1.0 noborder\n"
       << "set label 1 " << gnuplot_quote(label) << " at " << format_number(paper.range_low)
       << ", graph 0.06 offset 0.5,0 noenhanced\n";
  }
  // Index into a group's values of each axis's first key.
  std::vector<size_t> first_value;
  for (size_t a = 0, k = 0; a < spec.axes.size(); k += spec.axes[a].keys.size(), ++a)
    first_value.push_back(k);
  // One series per combination of the other axes: lines of "x mean".
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::string>> series;
  for (const SweepGroup& g : groups) {
    std::vector<std::string> keys, values;
    for (size_t a = 0; a < spec.axes.size(); ++a) {
      if (static_cast<int>(a) == x_axis) continue;
      keys.push_back(spec.axes[a].keys[0]);
      values.push_back(g.values[first_value[a]]);
    }
    std::string name = series_name(keys, values);
    if (name.empty()) name = metric.key;
    if (!series.count(name)) order.push_back(name);
    series[name].push_back(g.values[first_value[x_axis]] + " " + mean_text(g, metric.key, "NaN"));
  }
  for (size_t i = 0; i < order.size(); ++i) {
    gp << "$S" << i << " << EOD\n";
    for (const auto& line : series[order[i]]) gp << line << "\n";
    gp << "EOD\n";
  }
  gp << "plot ";
  for (size_t i = 0; i < order.size(); ++i) {
    gp << (i ? ", " : "") << "$S" << i << " using 1:2 with linespoints lw 2 pt 7 title "
       << gnuplot_quote(order[i]);
  }
  gp << "\n";
  return gp.str();
}

std::string leading_comment(const std::string& file_text) {
  std::istringstream in(file_text);
  std::string line, text;
  while (std::getline(in, line)) {
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos) {
      if (text.empty()) continue;  // blank lines before the comment
      break;
    }
    if (line[start] != '#') break;
    size_t body = line.find_first_not_of("# \t", start);
    if (body == std::string::npos) continue;
    size_t end = line.find_last_not_of(" \t\r");
    if (!text.empty()) text += ' ';
    text += line.substr(body, end + 1 - body);
  }
  return text;
}

std::string sweep_info_json(const SweepSpec& spec) {
  const int x_axis = spec.x_axis();
  std::string series;
  for (size_t a = 0; a < spec.axes.size(); ++a) {
    if (static_cast<int>(a) == x_axis) continue;
    if (!series.empty()) series += ',';
    series += spec.axes[a].keys[0];
  }
  std::vector<std::pair<std::string, std::string>> fields = {
      {"name", json_quote(spec.name())},
      {"description", json_quote(spec.description)},
      {"file", json_quote(spec.file.string())},
      {"x_axis", json_quote(x_axis < 0 ? "" : spec.axes[x_axis].keys[0])},
      {"x_label", json_quote(spec.x_label)},
      {"series_axes", json_quote(series)}};
  if (spec.paper) {
    fields.emplace_back("paper_source", json_quote(spec.paper->source));
    fields.emplace_back("paper_claim", json_quote(spec.paper->claim));
    if (spec.paper->has_range) {
      fields.emplace_back("paper_range_low", json_number(spec.paper->range_low));
      fields.emplace_back("paper_range_high", json_number(spec.paper->range_high));
      fields.emplace_back("paper_metric", json_quote(spec.paper->metric));
      fields.emplace_back("paper_value", json_number(spec.paper->value));
    }
  }
  std::string json = "{\n";
  for (size_t i = 0; i < fields.size(); ++i) {
    json += "  " + json_quote(fields[i].first) + ": " + fields[i].second;
    json += i + 1 < fields.size() ? ",\n" : "\n";
  }
  return json + "}\n";
}

void write_sweep_outputs(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                         const fs::path& out_dir, std::vector<std::string>& warnings) {
  const std::vector<SweepResult> results = collect_results(runs, warnings);
  const std::vector<SweepGroup> groups = group_results(results);
  write_text_file(out_dir / "summary.csv", summary_csv(spec, results));
  write_text_file(out_dir / "aggregate.csv", aggregate_csv(spec, groups));
  write_text_file(out_dir / "sweep.json", sweep_info_json(spec));
  std::string lost;
  for (const MetricSpec& metric : run_metric_schema()) {
    if (!metric.sweep_plot) continue;
    const fs::path png = out_dir / (std::string(metric.key) + ".png");
    std::string error;
    const PlotResult result = plot_to_file(
        png, [&](const fs::path& path) { return sweep_plot_script(spec, groups, metric, path); },
        error);
    if (result == PlotResult::kNoGnuplot) {
      warnings.push_back(error);
      break;  // one warning is enough
    }
    if (result == PlotResult::kNotDrawn) warnings.push_back(error);
    if (result == PlotResult::kFailed) lost += (lost.empty() ? "" : "\n") + error;
  }
  if (!lost.empty()) throw OutputError(lost);
  // The report is for people: when it cannot be made the tables above still stand, but a file
  // lost to the disk is lost output like any other.
  try {
    write_report(out_dir, warnings);
  } catch (const OutputError&) {
    throw;
  } catch (const std::exception& e) {
    warnings.push_back(std::string("report not written: ") + e.what());
  }
}

}  // namespace cropnav::tools
