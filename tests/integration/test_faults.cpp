// Each sensor and actuator fault of worlds/stress/faults_*.yaml on the tiny field in the real
// simulator (`cropnav run`, low resolution): the run completes, or it stops safely with a typed
// reason and the robot halted — never "left the field", never the time limit.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "files.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

struct FaultRun {
  int exit_code = -1;
  std::string metrics, log;
  std::vector<std::string> last_row;  // of trajectory.csv
  std::string field(const std::string& key) const {
    const std::regex re("\"" + key + "\": \"?([^\",\n]*)");
    std::smatch m;
    return std::regex_search(metrics, m, re) ? m[1].str() : "";
  }
};

/// The tiny field with worlds/stress/<fault>.yaml included, at 320x240.
FaultRun run_fault(const std::string& fault) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("out-faults-" + fault);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "scenario.yaml";
  std::ofstream(scenario) << "include: [" << CROPNAV_SOURCE_DIR << "/worlds/tiny.yaml, "
                          << CROPNAV_SOURCE_DIR << "/worlds/stress/" << fault << ".yaml]\n";
  const fs::path out = dir / "run";
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " +
                              CROPNAV_BIN + " run " + scenario.string() + " --out " + out.string() +
                              " --no-pictures --quiet --set robot.params.front_camera.width_px=320"
                              " --set robot.params.front_camera.height_px=240 > " +
                              (dir / "log").string() + " 2>&1";
  FaultRun r;
  const int status = std::system(command.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.metrics = slurp(out / "metrics.json");
  r.log = slurp(dir / "log");
  std::istringstream trajectory(slurp(out / "trajectory.csv"));
  std::string line, last;
  while (std::getline(trajectory, line))
    if (!line.empty()) last = line;
  std::stringstream cells(last);
  for (std::string cell; std::getline(cells, cell, ',');) r.last_row.push_back(cell);
  return r;
}

void check_completed(const FaultRun& r) {
  INFO(r.log << r.metrics);
  CHECK(r.exit_code == 0);
  CHECK(r.field("completed") == "true");
  CHECK(r.field("rows_visited") == "3");
}

/// A typed safe stop: the expected code, exit 1, and the robot not driving on.
void check_safe_stop(const FaultRun& r, const std::string& code) {
  INFO(r.log << r.metrics);
  CHECK(r.exit_code == 1);
  CHECK(r.field("completed") == "false");
  CHECK(r.field("stop_code") == code);
  REQUIRE(r.last_row.size() >= 6);
  // camera_lost brakes to a halt before it stops; the navigation's stops log a zero command.
  if (code == "camera_lost" || code == "row_lost") {
    CHECK(std::stod(r.last_row[4]) == 0.0);  // v_mps
    CHECK(std::stod(r.last_row[5]) == 0.0);  // omega_radps
  }
}

}  // namespace

TEST_CASE("faults: 150 ms frame latency, the tiny field is completed", "[integration][faults]") {
  const FaultRun r = run_fault("faults_frame_latency");
  check_completed(r);
  CHECK(r.field("missing_frames") != "0");  // the first 0.15 s have no frame yet
}

TEST_CASE("faults: 20 % dropped frames, completed; no frame used twice", "[integration][faults]") {
  const FaultRun r = run_fault("faults_frame_drops");
  check_completed(r);
  CHECK(std::stoi(r.field("stale_frames")) > 100);
}

TEST_CASE("faults: 150 ms latency with 20 % drops, completed", "[integration][faults]") {
  const FaultRun r = run_fault("faults_latency_drops");
  check_completed(r);
  INFO(r.metrics);
  CHECK(std::stod(r.field("mean_dist_cm")) < 1.5);
}

TEST_CASE("faults: a camera driver stuck for 1 s is ridden out", "[integration][faults]") {
  check_completed(run_fault("faults_frozen_short"));
}

TEST_CASE("faults: a camera driver stuck for good stops camera_lost", "[integration][faults]") {
  check_safe_stop(run_fault("faults_frozen"), "camera_lost");
}

TEST_CASE("faults: a 1 s blackout is ridden out", "[integration][faults]") {
  check_completed(run_fault("faults_blackout"));
}

TEST_CASE("faults: a 5 s blackout stops camera_lost", "[integration][faults]") {
  check_safe_stop(run_fault("faults_blackout_long"), "camera_lost");
}

TEST_CASE("faults: black frames look like an empty field: the row is lost, a safe stop",
          "[integration][faults]") {
  check_safe_stop(run_fault("faults_blackout_black"), "row_lost");
}

TEST_CASE("faults: a front camera dead at start never moves the robot", "[integration][faults]") {
  const FaultRun r = run_fault("faults_camera_dead");
  check_safe_stop(r, "camera_lost");
  CHECK(std::stod(r.field("path_length_m")) < 0.01);  // settling on its wheels only
}

TEST_CASE("faults: a dead back camera stops camera_lost at the first row end",
          "[integration][faults]") {
  check_safe_stop(run_fault("faults_back_camera_dead"), "camera_lost");
}

TEST_CASE("faults: 100 ms command latency, completed", "[integration][faults]") {
  check_completed(run_fault("faults_command_latency"));
}

TEST_CASE("faults: low-friction patches on the rows, completed", "[integration][faults]") {
  check_completed(run_fault("faults_low_friction"));
}

TEST_CASE("faults: ground without friction stops as stalled", "[integration][faults]") {
  check_safe_stop(run_fault("faults_ice"), "stalled");
}

TEST_CASE("faults: a Husky wheel stuck from 4 s loses the row, a safe stop",
          "[integration][faults]") {
  // The Husky still finishes row 1 on three wheels, then veers across the field on the way
  // into row 2. Which typed stop it ends with depends on where the veering takes the window:
  // "lost the row" in row 2, or a crossing taken for row 2, then no row where it should be
  // ("field done but 2 of 3 rows not visited", no_further_row). The navigation only knows
  // its commands; telling a stuck wheel itself needs odometry (future work). Either way: a
  // typed stop, exit 1, zero command, the robot still in the field.
  const FaultRun r = run_fault("faults_stuck_wheel");
  const std::string code = r.field("stop_code");
  INFO(r.log << r.metrics);
  REQUIRE((code == "row_lost" || code == "no_further_row"));
  check_safe_stop(r, code);
  CHECK(std::stod(r.last_row[4]) == 0.0);  // v_mps
  CHECK(std::stod(r.last_row[5]) == 0.0);  // omega_radps
}

TEST_CASE("faults: the self-built robot's wheel stuck from 4 s stops as stalled",
          "[integration][faults]") {
  check_safe_stop(run_fault("faults_stuck_wheel_bonnbot"), "stalled");
}
