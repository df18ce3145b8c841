// Sweep files: strict reading (unknown and duplicate keys are errors with file:line:column),
// expansion into runs, and the resume bookkeeping in each run's folder.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

#include "cropnav/core/source_location.hpp"
#include "cropnav/core/text_format.hpp"
#include "cropnav/core/yaml_documents.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/sweep.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

constexpr std::uintmax_t kMaxSweepFileBytes = 1u << 20;
constexpr int kMaxSweepRuns = 100000;

/// A sweep file being read: every error names the file and the node's place in it.
struct Reader {
  std::string file;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key_path,
                         const std::string& what) const {
    throw_config_error(mark_location(file, node.Mark()), key_path, what);
  }

  static std::string key_path(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  /// Rejects keys given twice (yaml-cpp keeps both).
  void check_unique(const YAML::Node& map, const std::string& path) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "map keys must be plain names");
      if (!seen.insert(kv.first.Scalar()).second) {
        fail(kv.first, key_path(path, kv.first.Scalar()), "duplicate key");
      }
    }
  }

  /// Rejects keys outside `allowed` and keys given twice.
  void check_keys(const YAML::Node& map, const std::string& path,
                  const std::vector<std::string>& allowed) const {
    check_unique(map, path);
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list.append(list.empty() ? "" : ", ").append(a);
        fail(kv.first, key_path(path, key), "unknown key; allowed keys: " + list);
      }
    }
  }

  double number(const YAML::Node& node, const std::string& key_path) const {
    try {
      if (node.IsScalar()) {
        const double value = node.as<double>();
        if (std::isfinite(value)) return value;
      }
    } catch (const YAML::Exception&) {
    }
    fail(node, key_path, "expected a number");
  }

  std::string text(const YAML::Node& node, const std::string& key_path) const {
    if (!node.IsScalar()) fail(node, key_path, "expected a text value");
    return node.Scalar();
  }

  /// A value list: [a, b, ...], {from, to, step} (numbers) or a single value. Each value
  /// keeps the place it came from, for errors about it later.
  std::vector<std::pair<std::string, YAML::Node>> values(const YAML::Node& node,
                                                         const std::string& key_path) const {
    std::vector<std::pair<std::string, YAML::Node>> out;
    if (node.IsSequence()) {
      for (const auto& item : node) {
        if (!item.IsScalar()) fail(item, key_path, "expected scalar values");
        out.emplace_back(item.Scalar(), item);
      }
    } else if (node.IsMap()) {
      check_keys(node, key_path, {"from", "to", "step"});
      if (!node["from"] || !node["to"]) fail(node, key_path, "a range needs from and to");
      const double from = number(node["from"], key_path + ".from");
      const double to = number(node["to"], key_path + ".to");
      const double step = node["step"] ? number(node["step"], key_path + ".step") : 1.0;
      if (!(step > 0) || to < from) fail(node, key_path, "expected from <= to and step > 0");
      const double count = std::floor((to - from) / step + 1e-9) + 1;
      if (count > 100000) fail(node, key_path, "range has too many values");
      for (int i = 0; i < static_cast<int>(count); ++i)
        out.emplace_back(format_number(from + i * step), node);
    } else if (node.IsScalar()) {
      out.emplace_back(node.Scalar(), node);
    } else {
      fail(node, key_path, "expected a list, a {from, to, step} range or a value");
    }
    if (out.empty()) fail(node, key_path, "no values");
    return out;
  }

  std::string resolve(const std::string& path) const {
    fs::path p(path);
    if (p.is_relative()) p = fs::path(file).parent_path() / p;
    return p.lexically_normal().string();
  }
};

const std::vector<std::string> kTopKeys = {"scenario", "seeds", "run_time_limit_s", "set",
                                           "grid",     "paper", "x_label"};

PaperClaim read_paper(const Reader& r, const YAML::Node& node) {
  if (!node.IsMap()) r.fail(node, "paper", "expected a map with source and claim");
  r.check_keys(node, "paper", {"source", "claim", "range", "metric", "value"});
  PaperClaim paper;
  for (const char* key : {"source", "claim"}) {
    if (!node[key]) r.fail(node, "paper", std::string("missing `") + key + "`");
  }
  paper.source = r.text(node["source"], "paper.source");
  paper.claim = r.text(node["claim"], "paper.claim");
  const YAML::Node range = node["range"];
  if (!range) {
    if (node["metric"] || node["value"]) {
      r.fail(node, "paper", "metric and value compare the sweep inside a range: add `range`");
    }
    return paper;
  }
  if (!range.IsSequence() || range.size() != 2)
    r.fail(range, "paper.range", "expected [low, high]");
  paper.has_range = true;
  paper.range_low = r.number(range[0], "paper.range");
  paper.range_high = r.number(range[1], "paper.range");
  if (paper.range_high < paper.range_low) r.fail(range, "paper.range", "expected low <= high");
  if (!node["metric"] || !node["value"]) {
    r.fail(node, "paper", "a range needs `metric` (the claim's metric) and `value` (the paper's)");
  }
  paper.metric = r.text(node["metric"], "paper.metric");
  const MetricSpec* metric = find_metric(paper.metric);
  if (metric == nullptr || !metric->aggregated) {
    std::string list;
    for (const MetricSpec& spec : run_metric_schema())
      if (spec.aggregated) list.append(list.empty() ? "" : ", ").append(spec.key);
    r.fail(node["metric"], "paper.metric",
           "'" + paper.metric + "' is not a metric averaged over seeds; expected one of: " + list);
  }
  paper.value = r.number(node["value"], "paper.value");
  return paper;
}

void read_grid(const Reader& r, const YAML::Node& grid, SweepSpec& spec) {
  if (!grid.IsMap()) r.fail(grid, "grid", "expected a map KEY.PATH: VALUES");
  r.check_unique(grid, "grid");
  std::set<std::string> seen;
  for (const auto& kv : grid) {
    const std::string name = kv.first.Scalar();
    SweepAxis axis;
    std::stringstream keys(name);
    std::string key;
    while (std::getline(keys, key, ',')) {
      key.erase(0, key.find_first_not_of(' '));
      key.erase(key.find_last_not_of(' ') + 1);
      if (key.empty()) continue;
      if (!seen.insert(key).second) r.fail(kv.first, "grid." + key, "key swept twice");
      axis.keys.push_back(key);
    }
    if (axis.keys.empty()) r.fail(kv.first, "grid", "empty key");
    const bool scenario = axis.keys[0] == "scenario";
    if (std::count(axis.keys.begin(), axis.keys.end(), "scenario") > (scenario ? 1 : 0) ||
        (scenario && axis.keys.size() > 1)) {
      r.fail(kv.first, "grid." + name, "`scenario` is an axis of its own");
    }
    for (auto& [value, node] : r.values(kv.second, "grid." + name))
      axis.values.push_back(scenario ? r.resolve(value) : value);
    spec.axes.push_back(std::move(axis));
  }
}

}  // namespace

int SweepSpec::x_axis() const {
  for (size_t a = 0; a < axes.size(); ++a) {
    const auto& values = axes[a].values;
    const bool numeric = std::all_of(values.begin(), values.end(), [](const std::string& text) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      return !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
    });
    if (values.size() > 1 && numeric && axes[a].keys[0] != "scenario") return static_cast<int>(a);
  }
  return -1;
}

SweepSpec load_sweep(const fs::path& path) {
  const Reader r{path.string()};
  const SourceLocation whole{r.file};
  std::error_code ec;
  if (!fs::exists(path, ec)) throw_config_error(whole, "", "sweep file not found");
  if (fs::is_directory(path, ec)) throw_config_error(whole, "", "is a directory, expected YAML");
  // A FIFO or device would block or stream forever.
  if (!fs::is_regular_file(path, ec)) {
    throw_config_error(whole, "", "not a regular file (a FIFO, socket or device); expected YAML");
  }
  if (fs::file_size(path, ec) > kMaxSweepFileBytes) {
    throw_config_error(whole, "",
                       "larger than " + std::to_string(kMaxSweepFileBytes) + " bytes allowed");
  }
  YAML::Node root;
  try {
    std::ifstream in(r.file, std::ios::binary);
    if (!in) throw YAML::BadFile(r.file);
    std::stringstream text;
    text << in.rdbuf();
    std::optional<YAML::Mark> second_document;
    root = load_first_yaml_document(text.str(), second_document);
    if (second_document) {
      throw_config_error(mark_location(r.file, *second_document), "",
                         "more than one YAML document (a second '---'); a sweep is one document");
    }
  } catch (const YAML::BadFile&) {
    throw_config_error(whole, "", "can not be read");
  } catch (const YAML::Exception& e) {
    throw_config_error(mark_location(r.file, e.mark), "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw_config_error(whole, "", "expected a map at the top level");
  if (root["paper_range"]) {
    r.fail(root["paper_range"], "paper_range",
           "replaced by `paper: {source, claim, range, metric, value}` (worlds/sweeps/README.md)");
  }
  r.check_keys(root, "", kTopKeys);

  SweepSpec spec;
  spec.file = path;
  if (root["scenario"]) spec.scenario = r.resolve(r.text(root["scenario"], "scenario"));
  if (const YAML::Node seeds = root["seeds"]) {
    spec.seeds.clear();
    for (const auto& [text, node] : r.values(seeds, "seeds")) {
      std::int64_t seed = 0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seed);
      if (error != std::errc() || end != text.data() + text.size() || seed < 0 ||
          seed > 4294967295LL) {
        r.fail(node, "seeds", "expected integers 0..4294967295, found '" + excerpt(text) + "'");
      }
      spec.seeds.push_back(seed);
    }
  }
  if (const YAML::Node limit = root["run_time_limit_s"]) {
    spec.run_time_limit_s = r.number(limit, "run_time_limit_s");
    if (!(spec.run_time_limit_s > 0)) r.fail(limit, "run_time_limit_s", "must be > 0");
  }
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) r.fail(set, "set", "expected a map KEY.PATH: VALUE");
    r.check_unique(set, "set");
    for (const auto& kv : set) {
      spec.fixed.emplace_back(kv.first.Scalar(), r.text(kv.second, "set." + kv.first.Scalar()));
    }
  }
  if (root["grid"]) read_grid(r, root["grid"], spec);
  if (root["x_label"]) spec.x_label = r.text(root["x_label"], "x_label");
  spec.description = leading_comment(read_text_file(path).value_or(""));
  if (root["paper"]) {
    spec.paper = read_paper(r, root["paper"]);
    if (spec.paper->has_range && spec.x_axis() < 0) {
      r.fail(root["paper"]["range"], "paper.range",
             "needs a numeric grid axis with several values to lie on");
    }
  }
  const bool scenario_axis =
      std::any_of(spec.axes.begin(), spec.axes.end(),
                  [](const SweepAxis& a) { return a.keys[0] == "scenario"; });
  double run_count = static_cast<double>(spec.seeds.size());
  for (const SweepAxis& axis : spec.axes) run_count *= static_cast<double>(axis.values.size());
  if (run_count > kMaxSweepRuns) {
    std::ostringstream count;
    count << std::setprecision(3) << run_count;
    throw_config_error(whole, "grid",
                       count.str() + " runs (seeds times every axis's values), more than " +
                           std::to_string(kMaxSweepRuns) + " allowed in one sweep");
  }
  if (spec.scenario.empty() && !scenario_axis) {
    throw_config_error(whole, "scenario", "missing (give `scenario:` or a `scenario` grid axis)");
  }
  return spec;
}

std::vector<SweepRun> expand_sweep(const SweepSpec& spec, const fs::path& out_dir) {
  std::vector<SweepRun> runs;
  std::vector<size_t> index(spec.axes.size(), 0);
  while (true) {
    for (const std::int64_t seed : spec.seeds) {
      SweepRun run;
      run.index = static_cast<int>(runs.size());
      run.scenario = spec.scenario;
      run.seed = seed;
      for (size_t a = 0; a < spec.axes.size(); ++a) {
        const std::string& value = spec.axes[a].values[index[a]];
        for (const auto& key : spec.axes[a].keys) {
          if (key == "scenario") run.scenario = value;
          run.axis_values.emplace_back(key, value);
        }
      }
      std::ostringstream name;
      name << "run_" << std::setw(4) << std::setfill('0') << run.index;
      run.dir = out_dir / "runs" / name.str();
      runs.push_back(std::move(run));
    }
    // Odometer over the axes: the last axis changes fastest.
    int a = static_cast<int>(spec.axes.size()) - 1;
    while (a >= 0 && ++index[a] == spec.axes[a].values.size()) index[a--] = 0;
    if (a < 0) break;
  }
  return runs;
}

std::vector<std::string> run_arguments(const SweepSpec& spec, const SweepRun& run) {
  std::vector<std::string> args = {"run",
                                   run.scenario,
                                   "--out",
                                   run.dir.string(),
                                   "--quiet",
                                   "--seed",
                                   std::to_string(run.seed)};
  for (const auto& [key, value] : spec.fixed) args.insert(args.end(), {"--set", key + "=" + value});
  for (const auto& [key, value] : run.axis_values) {
    if (key != "scenario") args.insert(args.end(), {"--set", key + "=" + value});
  }
  return args;
}

std::string describe_command(const std::vector<std::string>& args) {
  std::string text;
  for (const auto& a : args) {
    if (!text.empty()) text += ' ';
    text += a;
  }
  return text;
}

std::optional<int> read_exit_code(const fs::path& run_dir) {
  const std::optional<std::string> text = read_text_file(run_dir / "exit_code");
  if (!text) return std::nullopt;
  std::istringstream in(*text);
  int code = 0;
  if (!(in >> code)) return std::nullopt;
  return code;
}

ResumePlan plan_resume(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  ResumePlan plan;
  for (const SweepRun& run : runs) {
    const std::optional<int> code = read_exit_code(run.dir);
    const std::optional<std::string> command = read_text_file(run.dir / "command.txt");
    const bool same_command = command == describe_command(run_arguments(spec, run));
    if (code && *code != kRunOutputsLost && same_command) {
      ++plan.done;
      if (*code != 0) ++plan.failed;
    } else {
      if (same_command) ++plan.unrecorded;
      plan.pending.push_back(run);
    }
  }
  return plan;
}

void start_run_folder(const SweepSpec& spec, const SweepRun& run) {
  fs::create_directories(run.dir);
  // The lock file stays: the sweep holds it while it clears the folder.
  for (const auto& entry : fs::directory_iterator(run.dir)) {
    if (entry.path().filename() != ".lock") fs::remove_all(entry.path());
  }
  write_text_file(run.dir / "command.txt", describe_command(run_arguments(spec, run)),
                  Durability::kDurable);
}

void finish_run_folder(const SweepRun& run, int exit_code) {
  write_text_file(run.dir / "exit_code", std::to_string(exit_code) + "\n", Durability::kDurable);
}

}  // namespace cropnav::tools
