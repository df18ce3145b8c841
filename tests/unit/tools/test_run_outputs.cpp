// The run's output files (run_outputs.hpp), the default-scenario finder (default_scenario.hpp)
// and the host's signal policy (stop_on_signals.hpp).
#include <algorithm>
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "cropnav/core/config.hpp"
#include "cropnav/core/evaluator.hpp"
#include "cropnav/tools/default_scenario.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/run_outputs.hpp"
#include "cropnav/tools/stop_on_signals.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}
}  // namespace

TEST_CASE("a run's metrics, trajectory and event log are written into its folder",
          "[run_outputs]") {
  const fs::path dir = fresh_dir("cropnav_test_run_outputs") / "nested";
  tools::create_output_folder(dir);
  RunResult result;
  result.stop = StopReason{StopCode::kInterrupted, "interrupted"};
  TrajectorySample sample;
  sample.t_s = 1.234;
  sample.v_mps = 0.5;
  result.record.samples.push_back(sample);
  result.metrics.completed = false;
  tools::write_run_outputs(dir, "worlds/x.yaml", 42, result);

  const auto log = tools::read_text_file(dir / "events.log");
  REQUIRE(log);
  CHECK(log->rfind("# worlds/x.yaml seed 42\n", 0) == 0);
  const std::string last_line = "\nt=1.23s stop: interrupted\n";
  REQUIRE(log->size() >= last_line.size());
  CHECK(log->substr(log->size() - last_line.size()) == last_line);
  const auto csv = tools::read_text_file(dir / "trajectory.csv");
  REQUIRE(csv);
  CHECK(csv->rfind("t_s,x_m,y_m,yaw_rad,v_mps,omega_radps,", 0) == 0);
  CHECK(std::count(csv->begin(), csv->end(), '\n') == 2);  // header and the one sample
  const auto json = tools::read_text_file(dir / "metrics.json");
  REQUIRE(json);
  CHECK(*json == metrics_to_json(result.metrics));
  fs::remove_all(dir.parent_path());
}

TEST_CASE("an output folder that can not be created is an error naming it", "[run_outputs]") {
  const fs::path dir = fresh_dir("cropnav_test_run_outputs_file");
  tools::write_text_file(dir, "a file, not a folder");
  CHECK_THROWS_WITH(
      tools::create_output_folder(dir / "sub"),
      Catch::Contains("cannot create --out folder") && Catch::Contains((dir / "sub").string()));
  fs::remove(dir);
}

TEST_CASE("the default scenario is found through CROPNAV_WORLDS_DIR first", "[default_scenario]") {
  const fs::path dir = fresh_dir("cropnav_test_worlds");
  fs::create_directories(dir);
  tools::write_text_file(dir / tools::kDefaultScenarioFile, "world: {}\n");
  ::setenv("CROPNAV_WORLDS_DIR", dir.c_str(), 1);
  CHECK(tools::find_default_scenario() == dir / tools::kDefaultScenarioFile);
  fs::remove_all(dir);
  // Not there any more: found elsewhere (the source tree) or an error naming the folder tried.
  try {
    CHECK(tools::find_default_scenario() != dir / tools::kDefaultScenarioFile);
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains(dir.string()) && Catch::Contains("CROPNAV_WORLDS_DIR"));
  }
  ::unsetenv("CROPNAV_WORLDS_DIR");
}

TEST_CASE("SIGINT and SIGTERM request a stop while StopOnSignals lives", "[stop_on_signals]") {
  struct sigaction before {};
  sigaction(SIGTERM, nullptr, &before);
  {
    StopToken token;
    const tools::StopOnSignals signals(token);
    CHECK_FALSE(token.requested());
    std::raise(SIGTERM);
    CHECK(token.requested());
    CHECK(token.signal_number() == SIGTERM);
  }
  {
    StopToken token;
    const tools::StopOnSignals signals(token);
    std::raise(SIGINT);
    CHECK(token.requested());
    CHECK(token.signal_number() == SIGINT);
  }
  struct sigaction after {};
  sigaction(SIGTERM, nullptr, &after);
  CHECK(after.sa_handler == before.sa_handler);  // the previous handler is back
}
