// The report of a sweep shows the claim of that sweep's own file and what the sweep measured in
// the claim's range; a sweep without a claim shows none. A run's report lists every metric.
#include <catch2/catch.hpp>
#include <filesystem>

#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/report.hpp"
#include "cropnav/tools/sweep.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

namespace {

/// A finished sweep folder of hand-made runs: tilt 55..80 in steps of 5 for two modes; mode a
/// visits every row from 65 on, mode b everywhere.
fs::path finished_sweep(const std::string& name, const std::string& paper) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("tools-report-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  tools::write_text_file(dir / "sweep.yaml",
                         "scenario: a.yaml\ngrid:\n  nav.mode: [a, b]\n"
                         "  cam.tilt_deg: {from: 55, to: 80, step: 5}\nx_label: tilt (deg)\n" +
                             paper);
  const tools::SweepSpec spec = tools::load_sweep(dir / "sweep.yaml");
  const auto runs = tools::expand_sweep(spec, dir / "out");
  for (const auto& run : runs) {
    tools::start_run_folder(spec, run);
    const double tilt = std::stod(run.axis_values[1].second);
    RunMetrics m;
    m.visited_pct = (run.axis_values[0].second == "b" || tilt >= 65) ? 100.0 : 50.0;
    m.mean_dist_cm = tilt / 100.0;
    m.completed = m.visited_pct == 100.0;
    tools::write_text_file(run.dir / "metrics.json", metrics_to_json(m));
    tools::finish_run_folder(run, m.completed ? 0 : 1);
  }
  std::vector<std::string> warnings;
  tools::write_sweep_outputs(spec, runs, dir / "out", warnings);
  return dir / "out";
}

}  // namespace

TEST_CASE("tools: report: a sweep's paper comparison comes from its own file's range",
          "[tools][report]") {
  const fs::path out = finished_sweep(
      "claim",
      "paper:\n  source: Someone et al. 2020, Fig. 9\n  claim: all rows for a tilt of 60-70 deg\n"
      "  range: [60, 70]\n  metric: visited_pct\n  value: 100\n");
  const std::string html = tools::report_html(out);
  CHECK_THAT(html, Catch::Contains("Someone et al. 2020, Fig. 9: all rows for a tilt of 60-70"));
  CHECK_THAT(html, Catch::Contains("range 60 – 70 of tilt (deg)"));
  // Settings 60, 65, 70 lie in the range; mode a visits 50 % at 60 and 100 % from 65 on.
  CHECK_THAT(html, Catch::Contains("<td style=\"text-align:left\">mode=a</td><td>3</td><td>50.0 "
                                   "– 100.0</td><td>100.0</td>"));
  CHECK_THAT(html, Catch::Contains("<td style=\"text-align:left\">mode=b</td><td>3</td><td>100.0"
                                   "</td><td>100.0</td>"));
  CHECK_THAT(html, !Catch::Contains("Fig. 7"));  // no claim of another sweep
  CHECK(tools::write_report(out) == out / "report.html");
  CHECK(fs::file_size(out / "report.html") == html.size());
}

TEST_CASE("tools: report: a sweep without a declared claim shows no paper comparison",
          "[tools][report]") {
  const std::string html = tools::report_html(finished_sweep("no-claim", ""));
  CHECK_THAT(html, !Catch::Contains("<h2>Paper</h2>"));
  CHECK_THAT(html, !Catch::Contains("Ahmadi"));
  CHECK_THAT(html, Catch::Contains("<h2>Every run</h2>"));
}

TEST_CASE("tools: report: a run's page has every schema metric beside the paper's Table II",
          "[tools][report]") {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / "tools-report-run";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunMetrics m;
  m.completed = true;
  m.stop_reason = "field <done>";
  m.mean_dist_cm = 0.34567;
  m.ticks_without_control = 3;
  tools::write_text_file(dir / "metrics.json", metrics_to_json(m));
  const std::string html = tools::report_html(dir);
  for (const MetricSpec& spec : run_metric_schema()) {
    INFO(spec.key);
    CHECK_THAT(html, Catch::Contains(metric_title(spec)));
  }
  CHECK_THAT(html, Catch::Contains("mean distance to the row (cm)</td><td>0.35</td><td>0.65 – "
                                   "0.87</td>"));
  CHECK_THAT(html, Catch::Contains("field &lt;done&gt;"));
  CHECK_THROWS_AS(tools::report_html(dir / "nowhere"), ConfigError);
}
