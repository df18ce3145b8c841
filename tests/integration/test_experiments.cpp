// Experiments end to end: `cropnav sweep` runs real `cropnav run` processes on the
// tiny field, resumes, records failures, and `cropnav report` turns the results into HTML.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "files.hpp"
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

int count_lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

fs::path write_sweep(const std::string& name, const std::string& body) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("sweep-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.yaml") << "scenario: " << CROPNAV_SOURCE_DIR << "/worlds/tiny.yaml\n"
                                    << body;
  return dir;
}

const char* kLowRes =
    "  robot.params.front_camera.width_px: 320\n  robot.params.front_camera.height_px: 240\n";

cropnav::test::ProcessResult cropnav_cmd(const std::string& args) {
  return cropnav::test::run_process(std::string("CROPNAV_PLUGIN_PATH= ") + CROPNAV_BIN + " " +
                                    args);
}

}  // namespace

TEST_CASE("sweep: a grid of real runs, two at a time, resumable, with tables and a report",
          "[integration][sweep]") {
  const fs::path dir = write_sweep("grid", std::string("seeds: [0]\nset:\n") + kLowRes +
                                               "grid:\n  navigation.forward_speed_mps: [0.4, 0.5]\n"
                                               "paper:\n  source: a test\n  claim: every row "
                                               "at 0.45-0.5 m/s\n  range: [0.45, 0.5]\n"
                                               "  metric: visited_pct\n  value: 100\n");
  const fs::path out = dir / "out";
  const auto first =
      cropnav_cmd("sweep " + (dir / "sweep.yaml").string() + " --jobs 2 --out " + out.string());
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  const std::string summary = slurp(out / "summary.csv");
  INFO(summary);
  CHECK(count_lines(summary) == 3);  // header + 2 runs
  CHECK(summary.rfind("run,navigation.forward_speed_mps,seed,completed,stop_reason", 0) == 0);
  CHECK(summary.find("run_0000,0.4,0,true,field done") != std::string::npos);
  CHECK(summary.find("run_0001,0.5,0,true,field done") != std::string::npos);
  CHECK(count_lines(slurp(out / "aggregate.csv")) == 3);
  CHECK(fs::exists(out / "visited_pct.png"));
  CHECK(fs::exists(out / "mean_dist_cm.png"));
  CHECK(fs::exists(out / "runs" / "run_0001" / "metrics.json"));

  // Resume: nothing runs again, the tables are the same.
  const auto again =
      cropnav_cmd("sweep " + (dir / "sweep.yaml").string() + " --jobs 2 --out " + out.string());
  INFO(again.output);
  CHECK(again.exit_code == 0);
  CHECK(again.output.find("(2 already done)") != std::string::npos);
  CHECK(slurp(out / "summary.csv") == summary);

  // The report is one folder: images linked relative to it, nothing from outside.
  const auto report = cropnav_cmd("report " + out.string());
  INFO(report.output);
  REQUIRE(report.exit_code == 0);
  const std::string html = slurp(out / "report.html");
  CHECK(html.find("<img src=\"report_plots/visited_pct.png\"") != std::string::npos);
  CHECK(fs::is_regular_file(out / "report_plots" / "visited_pct.png"));
  CHECK(html.find("<a href=\"runs/run_0001/report.html\">run_0001</a>") != std::string::npos);
  CHECK(fs::is_regular_file(out / "runs" / "run_0001" / "report.html"));
  CHECK(html.find("http") == std::string::npos);
  // The paper comparison is this sweep file's own claim: the one setting in its range visited
  // every row.
  CHECK(html.find("a test: every row at 0.45-0.5 m/s") != std::string::npos);
  CHECK(html.find("<td>1</td><td>100.0 %</td><td>100.0 %</td>") != std::string::npos);
  CHECK(html.find("Fig. 7") == std::string::npos);
  const auto run_report = cropnav_cmd("report " + (out / "runs" / "run_0000").string());
  CHECK(run_report.exit_code == 0);
  const std::string run_html = slurp(out / "runs" / "run_0000" / "report.html");
  CHECK(run_html.find("Table II") == std::string::npos);  // no claim the run did not declare
  CHECK(run_html.find(" cm</td>") != std::string::npos);
  CHECK(run_html.find("<img src=\"trajectory.png\"") != std::string::npos);
  CHECK(run_html.find("<a href=\"config.yaml\">config.yaml</a>") != std::string::npos);
}

TEST_CASE("sweep: a run over its time limit is killed, recorded as failed, the sweep goes on",
          "[integration][sweep]") {
  const fs::path dir =
      write_sweep("timeout", std::string("seeds: [0, 1]\nrun_time_limit_s: 0.3\nset:\n") + kLowRes);
  const fs::path out = dir / "out";
  const auto result =
      cropnav_cmd("sweep " + (dir / "sweep.yaml").string() + " --jobs 2 --out " + out.string());
  INFO(result.output);
  CHECK(result.exit_code == 0);
  CHECK(result.output.find("2 failed") != std::string::npos);
  const std::string summary = slurp(out / "summary.csv");
  INFO(summary);
  CHECK(summary.find(",124\n") != std::string::npos);
  CHECK(slurp(out / "runs" / "run_0000" / "log.txt").find("run time limit") != std::string::npos);
  // No claim declared: the report compares with no paper.
  REQUIRE(cropnav_cmd("report " + out.string()).exit_code == 0);
  CHECK(slurp(out / "report.html").find("The paper's claim") == std::string::npos);
}

TEST_CASE("sweep and report refuse bad input with exit 2 and say where", "[integration][sweep]") {
  const fs::path dir = write_sweep("bad", "seeds: [0, 1.5]\n");
  const auto bad_seed = cropnav_cmd("sweep " + (dir / "sweep.yaml").string());
  CHECK(bad_seed.exit_code == 2);
  CHECK(bad_seed.output.find("sweep.yaml:2:") != std::string::npos);
  CHECK(bad_seed.output.find("1.5") != std::string::npos);
  std::ofstream(dir / "sweep.yaml") << "scenario: x.yaml\ngrid:\n  a.b: {from: 1}\n";
  const auto bad_range = cropnav_cmd("sweep " + (dir / "sweep.yaml").string());
  CHECK(bad_range.exit_code == 2);
  CHECK(bad_range.output.find("from and to") != std::string::npos);
  std::ofstream(dir / "sweep.yaml") << "scenario: x.yaml\ngird: {}\n";
  const auto typo = cropnav_cmd("sweep " + (dir / "sweep.yaml").string());
  CHECK(typo.exit_code == 2);
  CHECK(typo.output.find("gird: unknown key") != std::string::npos);
  const auto missing = cropnav_cmd("report " + dir.string());
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("neither a run folder") != std::string::npos);
}
