// trajectory.png draws the crops the evaluator counts: covered and missed come from the same
// crop_coverage() that fills metrics.json's missed_crops_per_row.
#include <catch2/catch.hpp>
#include <sstream>

#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/run_plots.hpp"

using namespace cropnav;

namespace {

/// The "x y" lines of a gnuplot data block `$NAME << EOD ... EOD`.
std::vector<std::string> data_block(const std::string& script, const std::string& name) {
  std::vector<std::string> lines;
  const size_t start = script.find("$" + name + " << EOD\n");
  if (start == std::string::npos) return lines;
  std::istringstream in(script.substr(script.find('\n', start) + 1));
  std::string line;
  while (std::getline(in, line) && line != "EOD") lines.push_back(line);
  return lines;
}

/// One 4 m row along y = 0; the path samples are 0.5 m apart, so a crop between two samples
/// can be near the path but far from every sample.
struct SparseRun {
  GroundTruth truth;
  RunRecord record;
  SparseRun() {
    GroundTruthRow row;
    row.x_m = {0.0, 4.0};
    row.y_m = {0.0, 0.0};
    truth.rows.push_back(row);
    truth.plants = {
        {0.25, 0.05, 0.03, 0},   // 5 cm off a segment, 25 cm from the nearest sample
        {1.0, 0.095, 0.03, 0},   // 9.5 cm off
        {2.25, 0.2, 0.03, 0},    // 20 cm off: missed
        {3.0, -0.101, 0.03, 0},  // 10.1 cm off: missed
        {1.5, 0.02, 0.01, -1},   // a weed on the path: never a crop
    };
    record.has_truth = true;
    for (int i = 0; i <= 8; ++i) {
      TrajectorySample s;
      s.t_s = i * 1.0;
      s.x_m = i * 0.5;
      s.y_m = 0.0;
      s.state = NavState::kFollowRow;
      record.samples.push_back(s);
    }
  }
};

}  // namespace

TEST_CASE("tools: crop coverage: distance to the path's segments, not to its samples",
          "[tools][plots]") {
  const SparseRun run;
  const auto covered = crop_coverage(run.truth, run.record, 0.10);
  REQUIRE(covered.size() == 5);
  CHECK(covered[0]);  // between two samples, 5 cm off the segment
  CHECK(covered[1]);
  CHECK_FALSE(covered[2]);
  CHECK_FALSE(covered[3]);
  CHECK_FALSE(covered[4]);  // weeds are never covered crops
  // A pose gap (NaN) breaks the path: no segment bridges it.
  SparseRun gap;
  gap.record.samples[1].x_m = NAN;
  CHECK_FALSE(crop_coverage(gap.truth, gap.record, 0.10)[0]);
}

TEST_CASE("tools: trajectory plot: covered and missed crops are exactly the evaluator's",
          "[tools][plots]") {
  const SparseRun run;
  const RunMetrics m = evaluate_run(run.truth, run.record, EvaluatorOptions{0.10, 5});
  REQUIRE(m.rows.size() == 1);
  const std::string script = tools::trajectory_plot_script("t.png", run.record, run.truth, 0.10);
  const auto covered = data_block(script, "COVERED");
  const auto missed = data_block(script, "MISSED");
  CHECK(static_cast<int>(missed.size()) == m.rows[0].missed);
  CHECK(static_cast<int>(covered.size()) == m.rows[0].crops - m.rows[0].missed);
  CHECK(missed == std::vector<std::string>{"2.25 0.2", "3 -0.101"});
  CHECK(covered == std::vector<std::string>{"0.25 0.05", "1 0.095"});
  CHECK(data_block(script, "WEEDS") == std::vector<std::string>{"1.5 0.02"});
  CHECK_THAT(script, Catch::Contains("crops (missed: 2)"));
}
