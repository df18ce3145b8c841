// End to end: `cropnav run` on the tiny field in the real simulator (Bullet + EGL rendering,
// `exg` detector, `ibvs` controller), also interrupted by SIGINT/SIGTERM. Low resolution keeps
// it fast on two cores.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "files.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

int run(const std::string& args, const fs::path& out) {
  fs::remove_all(out);
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " +
                              CROPNAV_BIN + " run " + args + " --out " + out.string() +
                              " --quiet > " + (out.string() + ".log") + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string kTiny = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";
const std::string kLowRes =
    " --set robot.params.front_camera.width_px=320 --set robot.params.front_camera.height_px=240";

}  // namespace

TEST_CASE("cropnav run: the tiny field is completed, every row visited", "[integration]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-tiny";
  const int code = run(kTiny + kLowRes, out);
  INFO(slurp(out.string() + ".log"));
  INFO(slurp(out / "events.log"));
  const std::string metrics = slurp(out / "metrics.json");
  INFO(metrics);
  CHECK(code == 0);
  CHECK(metrics.find("\"completed\": true") != std::string::npos);
  CHECK(metrics.find("\"rows_total\": 3") != std::string::npos);
  CHECK(metrics.find("\"rows_visited\": 3") != std::string::npos);
  CHECK(metrics.find("\"visited_pct\": 100") != std::string::npos);
  // The other outputs are there and reloadable.
  CHECK(fs::file_size(out / "trajectory.csv") > 1000);
  CHECK(slurp(out / "events.log").find("follow_row -> exit_row") != std::string::npos);
  const std::string config = slurp(out / "config.yaml");
  CHECK(config.find("navigation:") != std::string::npos);
  CHECK(config.find("controller:") != std::string::npos);
  // The pictures of a run (issue 6): plots and the camera key frames, as PNG files.
  for (const char* png :
       {"trajectory.png", "signals.png", "camera_1_follow_row.png", "camera_2_row_end.png",
        "camera_3_exit_row.png", "camera_4_window_shift.png"}) {
    INFO(png);
    REQUIRE(fs::exists(out / png));
    CHECK(slurp(out / png).substr(1, 3) == "PNG");
  }
}

TEST_CASE("cropnav run: a time limit stops the run with a non-zero exit", "[integration]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-tiny-limit";
  const int code = run(kTiny + kLowRes + " --set run.max_sim_time_s=2 --video", out);
  const std::string metrics = slurp(out / "metrics.json");
  INFO(metrics);
  CHECK(code == 1);
  CHECK(metrics.find("\"completed\": false") != std::string::npos);
  CHECK(metrics.find("\"stop_reason\": \"time limit\"") != std::string::npos);
  // --video: the overlay stream of the 40 ticks as an MJPEG AVI in the run folder.
  REQUIRE(fs::exists(out / "camera.avi"));
  const std::string video = slurp(out / "camera.avi");
  CHECK(video.substr(0, 4) == "RIFF");
  CHECK(video.find("MJPG") != std::string::npos);
  CHECK(video.size() > 40 * 2000);
}

TEST_CASE("cropnav run: a bad override is a usage error naming the key", "[integration]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-bad";
  CHECK(run(kTiny + " --set navigation.no_such_key=1", out) == 2);
  CHECK(slurp(out.string() + ".log").find("no_such_key") != std::string::npos);
}

namespace {

/// Starts `cropnav run` on a long tiny field, waits until the run is under way (its first key
/// frame is written a few seconds of simulated time into the first row), sends `signal_number`
/// and returns the exit code (-1 when the run did not start or did not end in time).
int run_and_signal(const fs::path& out, int signal_number) {
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("CROPNAV_PLUGIN_PATH", CROPNAV_PLUGIN_DIR, 1);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::execl(CROPNAV_BIN, CROPNAV_BIN, "run", kTiny.c_str(), "--out", out.c_str(), "--quiet",
            "--set", "world.field.row_length_m=40", "--set",
            "robot.params.front_camera.width_px=320", "--set",
            "robot.params.front_camera.height_px=240", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid < 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "camera_1_follow_row.png") &&
         std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return -1;  // ended before the signal
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, signal_number);
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void check_interrupted_outputs(const fs::path& out) {
  INFO(slurp(out.string() + ".log"));
  const std::string metrics = slurp(out / "metrics.json");
  INFO(metrics);
  CHECK(metrics.find("\"completed\": false") != std::string::npos);
  CHECK(metrics.find("\"stop_reason\": \"interrupted\"") != std::string::npos);
  CHECK(metrics.find("\"stop_code\": \"interrupted\"") != std::string::npos);
  CHECK(metrics.find("\"rows_total\": 3") != std::string::npos);
  // The trajectory up to the signal: the header and more than the 3 s of the first key frame.
  std::istringstream csv(slurp(out / "trajectory.csv"));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  CHECK(lines > 60);
  const std::string events = slurp(out / "events.log");
  INFO(events);
  CHECK(events.find("enter_row -> follow_row") != std::string::npos);
  CHECK(events.find("s stop: interrupted\n") != std::string::npos);
}

}  // namespace

TEST_CASE("cropnav run: SIGINT stops the run, writes every output and exits 130", "[integration]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-sigint";
  CHECK(run_and_signal(out, SIGINT) == 130);
  check_interrupted_outputs(out);
}

TEST_CASE("cropnav run: SIGTERM stops the run, writes every output and exits 143",
          "[integration]") {
  const fs::path out = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-run-sigterm";
  CHECK(run_and_signal(out, SIGTERM) == 143);
  check_interrupted_outputs(out);
}
