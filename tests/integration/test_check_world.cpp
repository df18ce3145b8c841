// `cropnav check` refuses what `cropnav run` would: the sim backend's rules across world keys,
// robots whose wheels do not fit between the rows, and worlds estimated to need more memory
// than allowed, each with exit 2, the place the value was set and the numbers, quickly and
// without building anything.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kWorlds = std::string(CROPNAV_SOURCE_DIR) + "/worlds/";

struct Result {
  int exit_code = -1;
  std::string output;
  double cpu_seconds = 0.0;
  double max_rss_mb = 0.0;
};

// `cropnav COMMAND ARGS` with the build tree's plugins, reaped with wait4() for its peak memory
// and CPU time.
Result cropnav(const std::string& args) {
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR +
                              " timeout 60 " + CROPNAV_BIN + " " + args + " 2>&1";
  Result result;
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof(buffer))) > 0) {
    result.output.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  rusage usage{};
  REQUIRE(::wait4(pid, &status, 0, &usage) == pid);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec * 1e-6; };
  result.cpu_seconds = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  return result;
}

// The error lines only (check prints the effective configuration on stdout when it passes).
std::string errors(const Result& result) {
  const auto at = result.output.find("cropnav ");
  return at == std::string::npos ? result.output : result.output.substr(at);
}

void require_refused(const Result& result, const std::string& text) {
  INFO("output: " << errors(result).substr(0, 3000));
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Catch::Contains(text));
}

struct TempDir {
  fs::path path = fs::temp_directory_path() /
                  ("cropnav-check-world-" + std::to_string(::getpid()) + "-" +
                   std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

}  // namespace

TEST_CASE("check: contradicting world keys are refused where they were set",
          "[integration][check]") {
  TempDir dir;
  // Line 4, column 16: the value of gap_min_m.
  const fs::path scenario = write(dir.path / "gaps.yaml", "include: [" + kWorlds +
                                                              "tiny.yaml]\nworld:\n  plants:\n"
                                                              "    gap_min_m: 0.2\n");
  require_refused(
      cropnav("check " + scenario.string()),
      "gaps.yaml:4:16: world.plants.gap_min_m: 0.2 m exceeds plants.gap_max_m (0.15 m)");

  const std::string tiny = "check " + kWorlds + "tiny.yaml ";
  // "Fast" means about what checking the tiny world costs (the process start is most of it),
  // not a number of seconds: CI machines differ. Best of three for the reference.
  double tiny_cpu_s = 1e9;
  for (int i = 0; i < 3; ++i) tiny_cpu_s = std::min(tiny_cpu_s, cropnav(tiny).cpu_seconds);
  require_refused(cropnav(tiny + "--set world.plants.radius_min_m=0.1"),
                  "--set world.plants.radius_min_m=0.1: world.plants.radius_min_m: 0.1 m exceeds "
                  "plants.radius_max_m (0.07 m)");
  require_refused(cropnav(tiny + "--set world.plants.leaves_min=9"),
                  "world.plants.leaves_min: 9 exceeds plants.leaves_max (7)");
  require_refused(cropnav(tiny + "--set world.weeds.radius_max_m=0.005"),
                  "--set world.weeds.radius_max_m=0.005: world.weeds.radius_min_m: 0.01 m exceeds "
                  "weeds.radius_max_m (0.005 m)");
  require_refused(cropnav(tiny + "--set world.start.row=3"),
                  "world.start.row: 3 is not a row of a field with 3 rows");
  require_refused(cropnav(tiny + "--set world.field.shape=arc --set world.field.arc_radius_m=1.5"),
                  "world.field.arc_radius_m: 1.5 m must exceed half of field.row_length_m (2 m)");
  require_refused(
      cropnav(tiny + "--set world.start.distance_m=4"),
      "--set world.start.distance_m=4: world.start.distance_m: the start pose (-4, 0) m "
      "lies outside the terrain");
  require_refused(cropnav(tiny + "--set world.terrain.resolution_m=0.01 "
                                 "--set world.field.row_length_m=1000 --set world.field.rows=40 "
                                 "--set backend.params.memory_limit_mb=1e9"),
                  "world.terrain.resolution_m: a terrain grid of");

  // Several issues: one line each.
  const Result both = cropnav(tiny + "--set world.plants.gap_min_m=0.2 --set world.start.row=7");
  require_refused(both, "world.plants.gap_min_m: 0.2 m exceeds");
  CHECK_THAT(both.output, Catch::Contains("\n--set world.start.row=7: world.start.row: 7 is not"));
}

TEST_CASE("check: what check refuses, run refuses the same way before it starts",
          "[integration][check]") {
  TempDir dir;
  const Result run = cropnav("run " + kWorlds + "tiny.yaml --quiet --out " +
                             (dir.path / "out").string() + " --set world.plants.gap_min_m=0.2");
  require_refused(run, "world.plants.gap_min_m: 0.2 m exceeds plants.gap_max_m (0.15 m)");
  CHECK_FALSE(fs::exists(dir.path / "out" / "trajectory.csv"));
}

TEST_CASE("check: a row spacing the robot's wheels do not fit is refused with the numbers",
          "[integration][check]") {
  require_refused(cropnav("check " + kWorlds + "tiny.yaml --set world.field.row_spacing_m=0.25"),
                  "world.field.row_spacing_m: husky's wheels (track 0.571 m, 0.114 m wide) run "
                  "0.228 m to 0.342 m either side of the row the robot follows, over row 1 at "
                  "0.250 m");
  require_refused(cropnav("check " + kWorlds + "tiny.yaml --set world.field.row_spacing_m=0.25"),
                  "this robot needs a row spacing of at least 0.363 m");
  // Eight rows 10 cm apart: row 3 lies under the wheels.
  require_refused(
      cropnav("check " + kWorlds + "paper_test_field.yaml --set world.field.row_spacing_m=0.1"),
      "over row 3 at 0.300 m");
  // Between rows 1 and 2 the wheels are clear again (a robot may straddle several rows).
  CHECK(cropnav("check " + kWorlds + "paper_test_field.yaml --set world.field.row_spacing_m=0.2")
            .exit_code == 0);
  // The wider robot on a spacing the Husky fits.
  require_refused(cropnav("check " + kWorlds +
                          "paper_test_field_bonnbot.yaml --set world.field.row_spacing_m=0.45"),
                  "bonnbot's wheels");
  // A single row has no neighbours to run over.
  CHECK(cropnav("check " + kWorlds +
                "tiny.yaml --set world.field.rows=1 --set world.field.row_spacing_m=0.25")
            .exit_code == 0);
}

TEST_CASE("check: every shipped world passes", "[integration][check]") {
  for (const auto& entry : fs::directory_iterator(kWorlds)) {
    if (entry.path().extension() != ".yaml") continue;
    const Result result = cropnav("check " + entry.path().string());
    INFO(entry.path() << ": " << errors(result).substr(0, 2000));
    CHECK(result.exit_code == 0);
  }
}

TEST_CASE("check: a world estimated to need too much memory is refused fast and small",
          "[integration][check][limits]") {
  const std::string tiny = "check " + kWorlds + "tiny.yaml ";
  // "Fast" means about what checking the tiny world costs (the process start is most of it),
  // not a number of seconds: CI machines differ. Best of three for the reference.
  double tiny_cpu_s = 1e9;
  for (int i = 0; i < 3; ++i) tiny_cpu_s = std::min(tiny_cpu_s, cropnav(tiny).cpu_seconds);
  // Plants 1 cm apart on 20 rows of 1 km: 2e6 plants, about 1 GB.
  const std::string dense_rows =
      "--set world.field.rows=20 --set world.field.row_length_m=1000 "
      "--set world.plants.gap_min_m=0.01 --set world.plants.gap_max_m=0.01 ";
  const Result rows = cropnav(tiny + dense_rows + "--set backend.params.memory_limit_mb=500");
  require_refused(rows,
                  "--set world.plants.gap_min_m=0.01: world.plants.gap_min_m: this world "
                  "needs about ");
  CHECK_THAT(rows.output,
             Catch::Contains("2e+06 plants") && Catch::Contains("more than the limit of 500 MB"));
  CHECK(rows.cpu_seconds < 2.0 * tiny_cpu_s);
  CHECK(rows.max_rss_mb < 200.0);
  CHECK(cropnav(tiny + dense_rows + "--set backend.params.memory_limit_mb=4000").exit_code == 0);

  // Dense weeds on a big field: 500 weeds per m^2 on 500 rows of 1 km, over 1e8 weeds.
  const Result weeds = cropnav(tiny +
                               "--set world.field.rows=500 --set world.field.row_length_m=1000 "
                               "--set world.weeds.density_per_m2=500 "
                               "--set world.terrain.resolution_m=0.5 "
                               "--set backend.params.memory_limit_mb=16000");
  require_refused(weeds, "world.weeds.density_per_m2: this world needs about ");
  CHECK_THAT(weeds.output, Catch::Contains("1.25e+08 weeds"));
  CHECK(weeds.cpu_seconds < 2.0 * tiny_cpu_s);
  CHECK(weeds.max_rss_mb < 200.0);
}

TEST_CASE("check: the field-condition keys' min/max pairs are refused at the key",
          "[check][world]") {
  struct Case {
    std::string sets, key;
  };
  for (const Case& c :
       {Case{"--set world.plants.gap_run_min_m=0.9 --set world.plants.gap_run_max_m=0.2",
             "plants.gap_run_min_m"},
        Case{"--set world.soil.stone_size_min_m=0.2 --set world.soil.stone_size_max_m=0.1",
             "soil.stone_size_min_m"},
        Case{"--set world.weeds.density_per_m2=5 --set world.weeds.share_rosette=0",
             "weeds.share_rosette"}}) {
    INFO(c.sets);
    const Result r = cropnav("check " + kWorlds + "tiny.yaml " + c.sets);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--set world." + c.key) != std::string::npos);
  }
}
