// Pieces of the CLI that stand on their own: the flat JSON reader (sweeps, reports) and the
// crop coverage used by the trajectory plot.
#include <catch2/catch.hpp>

#include "cropnav/tools/flat_json.hpp"
#include "run_plots.hpp"

using namespace cropnav;

TEST_CASE("flat JSON objects are read; nesting and junk are refused", "[cli][json]") {
  std::map<std::string, std::string> values;
  std::string error;
  REQUIRE(tools::parse_flat_json(
      R"({"completed": true, "stop_reason": "time limit \"x\"", "visited_pct": 87.5, "n": -3})",
      values, error));
  CHECK(values.at("completed") == "true");
  CHECK(values.at("stop_reason") == "time limit \"x\"");
  CHECK(values.at("visited_pct") == "87.5");
  CHECK(values.at("n") == "-3");
  values.clear();
  CHECK(tools::parse_flat_json("{}", values, error));
  CHECK(values.empty());
  CHECK_FALSE(tools::parse_flat_json(R"({"a": {"b": 1}})", values, error));
  CHECK_THAT(error, Catch::Contains("nested"));
  CHECK_FALSE(tools::parse_flat_json(R"({"a": 1)", values, error));
  CHECK_FALSE(tools::parse_flat_json("[1, 2]", values, error));
  CHECK_FALSE(tools::read_flat_json_file("/no/such/metrics.json", values, error));
  CHECK_THAT(error, Catch::Contains("/no/such/metrics.json"));
}

TEST_CASE("a crop is covered when the path passes within the cover radius", "[cli][plots]") {
  GroundTruth truth;
  truth.plants = {
      {0.0, 0.0, 0.05, 0}, {1.0, 0.095, 0.05, 0}, {2.0, 0.2, 0.05, 0}, {3.0, -0.101, 0.05, 1}};
  RunRecord record;
  record.has_truth = true;
  for (int i = 0; i <= 400; ++i) {
    TrajectorySample s;
    s.t_s = i * 0.05;
    s.x_m = i * 0.01;  // along y = 0 from x = 0 to 4 m
    s.y_m = 0.0;
    record.samples.push_back(s);
  }
  const auto covered = cli::covered_plants(truth, record, 0.10);
  REQUIRE(covered.size() == 4);
  CHECK(covered[0]);
  CHECK(covered[1]);        // 9.5 cm off the path
  CHECK_FALSE(covered[2]);  // 20 cm off
  CHECK_FALSE(covered[3]);  // 10.1 cm off
}
