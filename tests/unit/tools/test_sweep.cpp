// Sweeps without running anything: the file's errors and their places, the grid expansion,
// the resume bookkeeping and the tables over hand-written run folders.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "cropnav/core/config.hpp"
#include "cropnav/tools/csv.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/sweep.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("tools-sweep-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path sweep_file(const fs::path& dir, const std::string& body) {
  tools::write_text_file(dir / "sweep.yaml", body);
  return dir / "sweep.yaml";
}

std::string load_error(const std::string& body) {
  const fs::path file = sweep_file(scratch("error"), body);
  try {
    tools::load_sweep(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A run folder as `cropnav run` and the sweep leave it.
void finish(const tools::SweepSpec& spec, const tools::SweepRun& run, int exit_code,
            const std::string& metrics_json) {
  tools::start_run_folder(spec, run);
  if (!metrics_json.empty()) tools::write_text_file(run.dir / "metrics.json", metrics_json);
  tools::finish_run_folder(run, exit_code);
}

std::string metrics(bool completed, double visited_pct, double mean_dist_cm) {
  return std::string("{\"completed\": ") + (completed ? "true" : "false") +
         ", \"stop_reason\": \"field done, then \\\"more\\\"\", \"visited_pct\": " +
         std::to_string(visited_pct) + ", \"mean_dist_cm\": " + std::to_string(mean_dist_cm) + "}";
}

}  // namespace

TEST_CASE("tools: sweep files: every mistake names file:line:column and the key path",
          "[tools][sweep]") {
  CHECK_THAT(
      load_error("scenario: a.yaml\nseeds: [0, 1.5]\n"),
      Catch::Contains("sweep.yaml:2:12: seeds: expected integers") && Catch::Contains("'1.5'"));
  CHECK_THAT(load_error("scenario: a.yaml\ngird: {}\n"),
             Catch::Contains("sweep.yaml:2:1: gird: unknown key; allowed keys: scenario"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  a.b: {from: 1}\n"),
             Catch::Contains("sweep.yaml:3:8: grid.a.b: a range needs from and to"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  a.b: {from: 1, to: 2, stride: 1}\n"),
             Catch::Contains("grid.a.b.stride: unknown key; allowed keys: from, to, step"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  a.b: {from: x, to: 2}\n"),
             Catch::Contains("sweep.yaml:3:15: grid.a.b.from: expected a number"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  a.b: [1]\n  c, a.b: [2]\n"),
             Catch::Contains("sweep.yaml:4:3: grid.a.b: key swept twice"));
  CHECK_THAT(load_error("scenario: a.yaml\nset:\n  x.y: 1\n  x.y: 2\n"),
             Catch::Contains("sweep.yaml:4:3: set.x.y: duplicate key"));
  CHECK_THAT(load_error("scenario: a.yaml\nrun_time_limit_s: -1\n"),
             Catch::Contains("sweep.yaml:2:19: run_time_limit_s: must be > 0"));
  CHECK_THAT(load_error("seeds: [0]\n"),
             Catch::Contains("sweep.yaml: scenario: missing") && !Catch::Contains("sweep.yaml:1"));
  CHECK_THAT(load_error("scenario: [a\n"), Catch::Contains("YAML syntax error"));
  CHECK_THAT(load_error("scenario: a.yaml\npaper_range: [1, 2]\n"),
             Catch::Contains("sweep.yaml:2:14: paper_range: replaced by `paper:"));
  // The paper's claim: a range needs a metric averaged over seeds and a numeric axis.
  const std::string grid = "scenario: a.yaml\ngrid:\n  x.tilt: [1, 2, 3]\n";
  CHECK_THAT(load_error(grid + "paper: {source: s}\n"),
             Catch::Contains("sweep.yaml:4:8: paper: missing `claim`"));
  CHECK_THAT(load_error(grid + "paper: {source: s, claim: c, range: [1, 2], metric: stop_reason, "
                               "value: 1}\n"),
             Catch::Contains("paper.metric: 'stop_reason' is not a metric averaged over seeds") &&
                 Catch::Contains("visited_pct"));
  CHECK_THAT(load_error(grid + "paper: {source: s, claim: c, range: [2, 1], metric: visited_pct, "
                               "value: 100}\n"),
             Catch::Contains("paper.range: expected low <= high"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  x.mode: [a, b]\npaper: {source: s, claim: c, "
                        "range: [1, 2], metric: visited_pct, value: 100}\n"),
             Catch::Contains("paper.range: needs a numeric grid axis"));
  CHECK_THAT(load_error(grid + "paper: {source: s, claim: c, metric: visited_pct}\n"),
             Catch::Contains("paper: metric and value compare the sweep inside a range"));
}

TEST_CASE("tools: sweep expansion: the last axis changes fastest, every setting has every seed",
          "[tools][sweep]") {
  const fs::path dir = scratch("expand");
  const fs::path file = sweep_file(dir,
                                   "scenario: worlds/a.yaml\n"
                                   "seeds: {from: 3, to: 4}\n"
                                   "set: {controller.params.gain: 2}\n"
                                   "grid:\n"
                                   "  scenario: [b.yaml, /abs/c.yaml]\n"
                                   "  front.tilt_deg, back.tilt_deg: {from: 60, to: 70, step: 5}\n"
                                   "paper: {source: Someone 2020, claim: it works from 60 to 65, "
                                   "range: [60, 65], metric: visited_pct, value: 100}\n");
  const tools::SweepSpec spec = tools::load_sweep(file);
  CHECK(spec.scenario == (dir / "worlds" / "a.yaml").string());
  CHECK(spec.seeds == std::vector<std::int64_t>{3, 4});
  REQUIRE(spec.axes.size() == 2);
  CHECK(spec.axes[0].values == std::vector<std::string>{(dir / "b.yaml").string(), "/abs/c.yaml"});
  CHECK(spec.axes[1].keys == std::vector<std::string>{"front.tilt_deg", "back.tilt_deg"});
  CHECK(spec.axes[1].values == std::vector<std::string>{"60", "65", "70"});
  CHECK(spec.x_axis() == 1);
  REQUIRE(spec.paper);
  CHECK(spec.paper->range_high == 65.0);

  const auto runs = tools::expand_sweep(spec, dir / "out");
  REQUIRE(runs.size() == 2 * 3 * 2);
  CHECK(runs[0].scenario == (dir / "b.yaml").string());
  CHECK(runs[0].seed == 3);
  CHECK(runs[1].seed == 4);
  CHECK(runs[2].axis_values[1].second == "65");  // the tilt moves before the scenario
  CHECK(runs[6].scenario == "/abs/c.yaml");
  CHECK(runs[11].dir == dir / "out" / "runs" / "run_0011");
  const std::string command = tools::describe_command(tools::run_arguments(spec, runs[2]));
  CHECK(command == "run " + (dir / "b.yaml").string() + " --out " + runs[2].dir.string() +
                       " --quiet --seed 3 --set controller.params.gain=2 --set "
                       "front.tilt_deg=65 --set back.tilt_deg=65");
}

TEST_CASE("tools: sweep resume: finished runs with the same command are kept, the rest run again",
          "[tools][sweep]") {
  const fs::path dir = scratch("resume");
  const fs::path file = sweep_file(dir, "scenario: a.yaml\nseeds: [0, 1, 2, 3]\n");
  const tools::SweepSpec spec = tools::load_sweep(file);
  const auto runs = tools::expand_sweep(spec, dir / "out");
  REQUIRE(runs.size() == 4);
  CHECK(tools::plan_resume(spec, runs).pending.size() == 4);  // nothing there yet
  finish(spec, runs[0], 0, metrics(true, 100, 1));
  finish(spec, runs[1], 1, "");            // failed: done, counted as failed
  tools::start_run_folder(spec, runs[2]);  // started, never finished (interrupted)
  finish(spec, runs[3], 0, "");
  tools::write_text_file(runs[3].dir / "command.txt", "run other.yaml");  // another command
  const tools::ResumePlan plan = tools::plan_resume(spec, runs);
  CHECK(plan.done == 2);
  CHECK(plan.failed == 1);
  REQUIRE(plan.pending.size() == 2);
  CHECK(plan.pending[0].index == 2);
  CHECK(plan.pending[1].index == 3);
  CHECK(tools::read_exit_code(runs[1].dir) == 1);
  CHECK_FALSE(tools::read_exit_code(runs[2].dir).has_value());
}

TEST_CASE("tools: sweep aggregation: means over seeds per setting, every schema metric a column",
          "[tools][sweep]") {
  const fs::path dir = scratch("aggregate");
  const fs::path file =
      sweep_file(dir, "scenario: a.yaml\nseeds: [0, 1]\ngrid:\n  nav.mode: [a, b]\n");
  const tools::SweepSpec spec = tools::load_sweep(file);
  const auto runs = tools::expand_sweep(spec, dir / "out");
  REQUIRE(runs.size() == 4);
  finish(spec, runs[0], 0, metrics(true, 100, 1.0));
  finish(spec, runs[1], 1, metrics(false, 50, 3.0));
  finish(spec, runs[2], 0, metrics(true, 100, 2.0));
  finish(spec, runs[3], 124, "");  // killed: no metrics, counts as 0 % rows

  std::vector<std::string> warnings;
  const auto results = tools::collect_results(runs, warnings);
  CHECK(warnings.empty());
  const auto groups = tools::group_results(results);
  REQUIRE(groups.size() == 2);
  CHECK(groups[0].label == "a");
  CHECK(groups[0].failed == 1);
  CHECK(groups[0].completed == 1);
  CHECK(groups[0].mean.at("visited_pct") == Approx(75.0));
  CHECK(groups[0].mean.at("mean_dist_cm") == Approx(2.0));
  CHECK(groups[1].mean.at("visited_pct") == Approx(50.0));
  CHECK(groups[1].mean.at("mean_dist_cm") == Approx(2.0));  // only the run that has it

  const auto summary = tools::parse_csv(tools::summary_csv(spec, results));
  REQUIRE(summary.size() == 5);
  const std::vector<std::string> head(summary[0].begin(), summary[0].begin() + 6);
  CHECK(head == std::vector<std::string>{"run", "nav.mode", "seed", "completed", "stop_reason",
                                         "stop_code"});
  CHECK(summary[0].size() == 3 + run_metric_schema().size() + 1);
  CHECK(summary[0].back() == "exit_code");
  CHECK(summary[1][4] == "field done, then \"more\"");  // comma and quotes survive the CSV
  CHECK(summary[4].back() == "124");

  const auto aggregate = tools::parse_csv(tools::aggregate_csv(spec, groups));
  REQUIRE(aggregate.size() == 3);
  CHECK(aggregate[0] ==
        std::vector<std::string>{"group", "nav.mode", "runs", "failed", "completed_pct",
                                 "visited_pct", "mean_dist_cm", "std_dist_cm",
                                 "missed_crops_per_row", "maneuver_space_m", "rows_driven_again",
                                 "omega_rms_radps", "omega_jerk_rms_radps2", "real_time_factor"});
  CHECK(aggregate[1][4] == "50");  // completed_pct
  CHECK(aggregate[1][5] == "75");
  CHECK(aggregate[2][5] == "50");
  CHECK(aggregate[2][7] == "");  // no run of setting b has std_dist_cm

  // A damaged metrics.json is a warning naming it, and the run counts as without metrics.
  tools::write_text_file(runs[0].dir / "metrics.json", "{\"completed\": tr");
  warnings.clear();
  const auto damaged = tools::collect_results(runs, warnings);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Contains("run_0000/metrics.json"));
  CHECK(damaged[0].metrics.empty());
}

TEST_CASE("tools: sweep plots: series per other axis, the paper's range shaded with its claim",
          "[tools][sweep]") {
  const fs::path dir = scratch("plot");
  const fs::path file = sweep_file(dir,
                                   "scenario: a.yaml\ngrid:\n  nav.mode: [a, b]\n"
                                   "  x.tilt: [60, 70]\npaper: {source: s, claim: c, range: [62, "
                                   "80], metric: visited_pct, value: 100}\n");
  const tools::SweepSpec spec = tools::load_sweep(file);
  const auto runs = tools::expand_sweep(spec, dir / "out");
  for (const auto& run : runs) finish(spec, run, 0, metrics(true, 100, 1.0));
  std::vector<std::string> warnings;
  const auto results = tools::collect_results(runs, warnings);
  const auto groups = tools::group_results(results);
  const std::string gp =
      tools::sweep_plot_script(spec, groups, *find_metric("visited_pct"), dir / "v.png");
  CHECK_THAT(gp, Catch::Contains("set object 1 rect from 62, graph 0 to 80"));
  CHECK_THAT(gp, Catch::Contains("'paper: share of rows visited 100 %'"));
  CHECK_THAT(gp, Catch::Contains("title 'mode=a'") && Catch::Contains("title 'mode=b'"));
  CHECK_THAT(gp, Catch::Contains("$S1 << EOD\n60 100\n70 100\nEOD"));
  const std::string info = tools::sweep_info_json(spec);
  CHECK_THAT(info, Catch::Contains("\"x_axis\": \"x.tilt\"") &&
                       Catch::Contains("\"series_axes\": \"nav.mode\"") &&
                       Catch::Contains("\"paper_range_low\": 62"));
}

TEST_CASE("tools: the shipped sweep files load, and each claim lies on its own sweep's axis",
          "[tools][sweep]") {
  int files = 0;
  for (const auto& entry :
       fs::directory_iterator(fs::path(CROPNAV_SOURCE_DIR) / "worlds" / "sweeps")) {
    if (entry.path().extension() != ".yaml") continue;
    INFO(entry.path().string());
    ++files;
    const tools::SweepSpec spec = tools::load_sweep(entry.path());
    if (spec.paper && spec.paper->has_range) {
      const auto& values = spec.axes[spec.x_axis()].values;
      const bool inside = std::any_of(values.begin(), values.end(), [&](const std::string& v) {
        return std::stod(v) >= spec.paper->range_low && std::stod(v) <= spec.paper->range_high;
      });
      CHECK(inside);
    }
  }
  CHECK(files >= 3);
}
