// The table after `cropnav run`: rows from the metric schema, ground-truth metrics only with
// ground truth, trouble counters only when something happened.
#include <catch2/catch.hpp>
#include <set>
#include <sstream>

#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/run_summary.hpp"

using namespace cropnav;

namespace {

RunMetrics sample_metrics() {
  RunMetrics m;
  m.completed = true;
  m.stop_reason = "field done";
  m.rows_total = 8;
  m.rows_visited = 8;
  m.visited_pct = 100.0;
  m.mean_dist_cm = 0.3412;
  m.maneuver_space_m = 1.254;
  m.sim_time_s = 312.44;
  m.real_time_factor = 1.5;
  return m;
}

}  // namespace

TEST_CASE("tools: run summary: headline and one row per shown metric, with units",
          "[tools][summary]") {
  std::ostringstream out;
  tools::format_run_summary(sample_metrics(), true, out);
  const std::string text = out.str();
  INFO(text);
  CHECK(text.rfind("cropnav run: COMPLETED (field done)\n", 0) == 0);
  CHECK_THAT(text, Catch::Contains("mean distance to the row") && Catch::Contains("0.34 cm\n"));
  CHECK_THAT(text, Catch::Contains("1.25 m\n"));
  CHECK_THAT(text, Catch::Contains("100.0 %\n"));
  CHECK_THAT(text, Catch::Contains("312.4 s\n"));
  CHECK_THAT(text, !Catch::Contains("ticks without valid control"));
  CHECK_THAT(text, !Catch::Contains("stop code"));
  // Every value ends in the same column.
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::set<size_t> value_ends;
  int rows = 0;
  while (std::getline(lines, line)) {
    value_ends.insert(line.find_last_of("0123456789"));
    ++rows;
  }
  CHECK(rows == 13);  // 8 ground-truth rows, 2 command smoothness rows, 3 times
  CHECK(value_ends.size() == 1);
}

TEST_CASE("tools: run summary: without ground truth only times; counters appear when non-zero",
          "[tools][summary]") {
  RunMetrics m = sample_metrics();
  m.completed = false;
  m.stop_reason = "backend stopped: end of the bag";
  m.ticks_without_control = 12;
  std::ostringstream out;
  tools::format_run_summary(m, false, out);
  const std::string text = out.str();
  INFO(text);
  CHECK(text.rfind("cropnav run: NOT COMPLETED (backend stopped: end of the bag)\n", 0) == 0);
  CHECK_THAT(text, !Catch::Contains("rows visited") && !Catch::Contains("mean distance"));
  CHECK_THAT(text, Catch::Contains("simulated time") && Catch::Contains("real-time factor"));
  CHECK_THAT(text, Catch::Contains("ticks without valid control") && Catch::Contains(" 12\n"));
  CHECK_THAT(text, !Catch::Contains("commands sanitised"));
}
