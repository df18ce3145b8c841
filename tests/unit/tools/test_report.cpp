// The report of a sweep: the sweep's name and description as title, numbers with units and the
// schema's digits, mean ± std over seeds, the claim of that sweep's own file only, a page per
// run, and every link and image relative and inside the folder.
#include <catch2/catch.hpp>
#include <filesystem>
#include <regex>
#include <set>

#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/gnuplot.hpp"
#include "cropnav/tools/report.hpp"
#include "cropnav/tools/sweep.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

namespace {

// Stands for a run's image: the pages link it; only the browser test decodes images.
const std::string kImageBytes = "image bytes";

/// A finished sweep folder of hand-made runs: tilt 55..80 in steps of 5 for two modes, two
/// seeds; mode a visits every row from 65 on, mode b everywhere; the mean distance is tilt/100
/// plus 0.02 cm for seed 1.
fs::path finished_sweep(const std::string& name, const std::string& paper) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("tools-report-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  tools::write_text_file(dir / "tilt_modes.yaml",
                         "# Two modes against the camera tilt,\n#   hand-made runs.\n\n"
                         "scenario: a.yaml\nseeds: [0, 1]\ngrid:\n  nav.mode: [a, b]\n"
                         "  cam.tilt_deg: {from: 55, to: 80, step: 5}\nx_label: tilt (deg)\n" +
                             paper);
  const tools::SweepSpec spec = tools::load_sweep(dir / "tilt_modes.yaml");
  const auto runs = tools::expand_sweep(spec, dir / "out");
  for (const auto& run : runs) {
    tools::start_run_folder(spec, run);
    const double tilt = std::stod(run.axis_values[1].second);
    RunMetrics m;
    m.visited_pct = (run.axis_values[0].second == "b" || tilt >= 65) ? 100.0 : 50.0;
    m.mean_dist_cm = tilt / 100.0 + 0.02 * static_cast<double>(run.seed);
    m.completed = m.visited_pct == 100.0;
    tools::write_text_file(run.dir / "metrics.json", metrics_to_json(m));
    tools::write_text_file(run.dir / "trajectory.png", kImageBytes);
    tools::write_text_file(run.dir / "camera_1_follow_row.png", kImageBytes);
    tools::write_text_file(run.dir / "config.yaml", "robot:\n  plugin: husky\n");
    tools::finish_run_folder(run, m.completed ? 0 : 1);
  }
  std::vector<std::string> warnings;
  tools::write_sweep_outputs(spec, runs, dir / "out", warnings);
  return dir / "out";
}

/// Every src="..." and href="..." of a page.
std::vector<std::string> links(const std::string& html) {
  std::vector<std::string> found;
  const std::regex attribute("(?:src|href)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attribute);
       it != std::sregex_iterator(); ++it)
    found.push_back((*it)[1]);
  return found;
}

}  // namespace

TEST_CASE("tools: report: numbers carry the schema's digits and units, spread over seeds",
          "[tools][report]") {
  const MetricSpec& dist = *find_metric("mean_dist_cm");
  CHECK(tools::format_with_unit(dist, "0.7189449549") == "0.72 cm");
  CHECK(tools::format_with_unit(*find_metric("visited_pct"), "98") == "98.0 %");
  CHECK(tools::format_with_unit(*find_metric("maneuver_space_m"), "1.25") == "1.25 m");
  CHECK(tools::format_with_unit(*find_metric("real_time_factor"), "3.14159") == "3.14×");
  CHECK(tools::format_with_unit(*find_metric("completed"), "true") == "yes");
  CHECK(tools::format_with_unit(*find_metric("stop_reason"), "field done") == "field done");
  const tools::MeanSpread two = tools::mean_spread({0.70, 0.74});
  CHECK(two.count == 2);
  CHECK(two.mean == Approx(0.72));
  CHECK(two.spread == Approx(0.0282842712));  // sample standard deviation
  CHECK(tools::format_mean_spread(dist, two) == "0.72 ± 0.03");
  CHECK(tools::format_mean_spread(dist, tools::mean_spread({0.7189449549})) == "0.72");
  CHECK(tools::format_mean_spread(dist, tools::mean_spread({})) == "–");
}

TEST_CASE("tools: report: a sweep's title is its name and description, not its folder",
          "[tools][report]") {
  CHECK(tools::leading_comment("\n# One line,\n#   and two.\n#\nseeds: [0]\n# later\n") ==
        "One line, and two.");
  CHECK(tools::leading_comment("seeds: [0]\n# not at the top\n").empty());
  const fs::path out = finished_sweep("title", "");
  const std::string html = tools::report_html(out);
  CHECK_THAT(html, Catch::Contains("<title>tilt_modes — cropnav sweep</title>"));
  CHECK_THAT(html, Catch::Contains("<h1>tilt_modes</h1>"));
  CHECK_THAT(html, Catch::Contains("<p class=\"lead\">Two modes against the camera tilt, hand-made "
                                   "runs.</p>"));
  CHECK_THAT(html, !Catch::Contains("<h1>" + out.string()));
  CHECK_THAT(html, Catch::Contains("24 runs: 12 settings × 2 seeds (0, 1); 4 failed."));
}

TEST_CASE("tools: report: settings show mean ± std over seeds, tables scroll in their box",
          "[tools][report]") {
  const std::string html = tools::report_html(finished_sweep("spread", ""));
  // Mode a at 55 deg: 0.55 and 0.57 cm, 50 % both; two runs, both failed, none completed.
  CHECK_THAT(html, Catch::Contains("<td class=\"l\">a</td><td class=\"l\">55</td><td>2</td>"
                                   "<td class=\"bad\">2</td><td>0 / 2</td><td>50.0 ± 0.0</td>"
                                   "<td>0.56 ± 0.01</td>"));
  CHECK_THAT(html, Catch::Contains("<th>mean distance to the row (cm)</th>"));
  CHECK_THAT(html, !Catch::Contains("0.5600000"));
  CHECK_THAT(html, Catch::Contains("<div class=\"scroll\"><table>"));
  CHECK_THAT(html, Catch::Contains(".scroll{overflow-x:auto"));
}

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
  CHECK_THAT(html, Catch::Contains("<td class=\"l\">mode=a</td><td>3</td><td>50.0 – 100.0 %"
                                   "</td><td>100.0 %</td>"));
  CHECK_THAT(html, Catch::Contains("<td class=\"l\">mode=b</td><td>3</td><td>100.0 %</td>"
                                   "<td>100.0 %</td>"));
  CHECK_THAT(html, !Catch::Contains("Fig. 7"));  // no claim of another sweep
  CHECK_THAT(html, !Catch::Contains("Ahmadi"));
}

TEST_CASE("tools: report: a sweep without a declared claim shows no paper comparison",
          "[tools][report]") {
  const std::string html = tools::report_html(finished_sweep("no-claim", ""));
  CHECK_THAT(html, !Catch::Contains("paper"));
  CHECK_THAT(html, !Catch::Contains("Ahmadi"));
  CHECK_THAT(html, Catch::Contains("<h2>Every run</h2>"));
}

TEST_CASE("tools: report: every run has its own page, every link stays inside the folder",
          "[tools][report]") {
  const fs::path out = finished_sweep("pages", "");
  std::vector<std::string> warnings;
  CHECK(tools::write_report(out, warnings) == out / "report.html");
  const std::string sweep_page = tools::read_text_file(out / "report.html").value();
  CHECK_THAT(sweep_page, Catch::Contains("<a href=\"runs/run_0000/report.html\">run_0000</a>"));
  const std::string run_page = tools::read_text_file(out / "runs/run_0003/report.html").value();
  CHECK_THAT(run_page, Catch::Contains("<a href=\"../../report.html\">← sweep tilt_modes</a>"));
  CHECK_THAT(run_page, Catch::Contains("nav.mode = a, cam.tilt_deg = 60, seed 1"));
  CHECK_THAT(run_page,
             Catch::Contains("<td class=\"l\">mean distance to the row</td><td>0.62 cm</td>"));
  CHECK_THAT(run_page, Catch::Contains("<h2>Key frames</h2>"));
  CHECK_THAT(run_page, Catch::Contains("<img src=\"trajectory.png\""));
  CHECK_THAT(run_page, Catch::Contains("<img src=\"camera_1_follow_row.png\""));
  CHECK_THAT(run_page, Catch::Contains("robot:\n  plugin: husky"));
  if (tools::gnuplot_available()) {
    CHECK(warnings.empty());
    CHECK(fs::file_size(out / "report_plots/mean_dist_cm.png") > 1000);
    CHECK_THAT(sweep_page, Catch::Contains("<img src=\"report_plots/mean_dist_cm.png\""));
  }
  // Relative links only, and each one names a file of the folder.
  std::set<std::string> checked;
  for (const auto& page : {out / "report.html", out / "runs/run_0003/report.html"}) {
    const std::string html = tools::read_text_file(page).value();
    CHECK_THAT(html, !Catch::Contains("<script"));
    for (const std::string& link : links(html)) {
      INFO(page.string() << ": " << link);
      CHECK(link.find(':') == std::string::npos);  // no scheme: nothing from outside
      CHECK(link.front() != '/');
      CHECK(fs::is_regular_file(page.parent_path() / link));
      checked.insert(link);
    }
  }
  CHECK(checked.size() > 30);
}

TEST_CASE("tools: report: error-bar plots draw each series with its spread", "[tools][report]") {
  tools::ErrorBarPlot plot;
  plot.title = "t";
  plot.x_label = "tilt (deg)";
  plot.y_label = "mean distance to the row (cm)";
  plot.series = {{"mode=a", {{55, 0.56, 0.01}, {60, 0.61, NAN}}}, {"mode=b", {{55, NAN, NAN}}}};
  const std::string gp = tools::error_bar_lines_script(plot, "/tmp/x.png");
  CHECK_THAT(gp, Catch::Contains("with yerrorlines"));
  CHECK_THAT(gp, Catch::Contains("title 'mode=a'"));
  // Two series over 5 deg: drawn 0.025 deg either side of their x; no spread is a bar of 0.
  CHECK_THAT(gp, Catch::Contains("$S0 << EOD\n54.975 0.56 0.01\n59.975 0.61 0\nEOD\n"));
  CHECK_THAT(gp, Catch::Contains("$S1 << EOD\n55.025 NaN 0\nEOD\n"));
  const std::string bars = tools::error_bar_bars_script(
      "t", "share of rows visited (%)", true, {{"field1 \"pd\"", 97.5, 2.5}}, "/tmp/x.png");
  CHECK_THAT(bars, Catch::Contains("\"field1 'pd'\" 97.5 2.5\n"));
  CHECK_THAT(bars, Catch::Contains("set style histogram errorbars"));
  CHECK_THAT(bars, Catch::Contains("set yrange [0:105]"));
}

TEST_CASE("tools: report: a run's page lists its metrics with units and no foreign claim",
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
    CHECK_THAT(html, Catch::Contains(std::string("<td class=\"l\">") + spec.label + "</td>"));
  }
  CHECK_THAT(html, Catch::Contains("mean distance to the row</td><td>0.35 cm</td>"));
  CHECK_THAT(html, Catch::Contains("completed</td><td>yes</td>"));
  CHECK_THAT(html, Catch::Contains("field &lt;done&gt;"));
  CHECK_THAT(html, !Catch::Contains("Table II"));
  CHECK_THAT(html, !Catch::Contains("sweep"));
  CHECK_THROWS_AS(tools::report_html(dir / "nowhere"), ConfigError);
  tools::write_text_file(dir / "summary.csv", "a,b\n1,2\n");
  CHECK_THROWS_WITH(tools::report_html(dir), Catch::Contains("summary.csv: not a sweep table"));
}
