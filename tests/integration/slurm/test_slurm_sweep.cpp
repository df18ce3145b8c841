// `cropnav sweep --slurm` through a real one-node Slurm cluster (scripts/local-slurm, started
// by the CTest fixture; SLURM_CONF points at it): the same tables as a local sweep, a
// cancelled task recorded as failed and completed by a resubmission, and clear errors.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "files.hpp"
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

// The tiny field at low resolution, two speeds times the given seeds.
fs::path write_sweep(const std::string& name, const std::string& seeds, const std::string& grid) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("slurm-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.yaml") << "scenario: " << CROPNAV_SOURCE_DIR << "/worlds/tiny.yaml\n"
                                    << "seeds: " << seeds << "\nset:\n"
                                    << "  robot.params.front_camera.width_px: 320\n"
                                    << "  robot.params.front_camera.height_px: 240\n"
                                    << "  robot.params.back_camera.width_px: 320\n"
                                    << "  robot.params.back_camera.height_px: 240\n"
                                    << grid;
  return dir;
}

// The cluster the fixture started, for cropnav and for the Slurm commands the test runs.
const bool kSlurmConfSet = ::setenv("SLURM_CONF", CROPNAV_TEST_SLURM_CONF, 1) == 0;

cropnav::test::ProcessResult cropnav_cmd(const std::string& args) {
  return cropnav::test::run_process(std::string("CROPNAV_PLUGIN_PATH= LP_NUM_THREADS=1 ") +
                                    CROPNAV_BIN + " " + args);
}

// Polls `--status` until its output matches `pattern` (or the time is up); returns the last.
cropnav::test::ProcessResult wait_for_status(const std::string& sweep_args,
                                             const std::string& pattern, double timeout_s) {
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(int(timeout_s * 1000));
  const std::regex re(pattern);
  cropnav::test::ProcessResult status;
  while (true) {
    status = cropnav_cmd(sweep_args + " --status");
    if (status.exit_code != 0 || std::regex_search(status.output, re) ||
        std::chrono::steady_clock::now() > until) {
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
}

// summary.csv as run -> (column -> value), without the columns that measure wall-clock time.
std::map<std::string, std::map<std::string, std::string>> summary_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, std::map<std::string, std::string>> rows;
  auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream s(text);
    std::string field;
    while (std::getline(s, field, ',')) fields.push_back(field);
    return fields;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const auto fields = split(line);
    for (size_t i = 0; i < header.size() && i < fields.size(); ++i) {
      if (header[i] == "wall_time_s" || header[i] == "real_time_factor") continue;
      rows[fields[0]][header[i]] = fields[i];
    }
  }
  return rows;
}

std::string first_match(const std::string& text, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(pattern)) ? m[1].str() : std::string();
}

}  // namespace

TEST_CASE("slurm: a sweep through the cluster gives the local sweep's summary.csv",
          "[integration][slurm]") {
  REQUIRE(kSlurmConfSet);
  const fs::path dir =
      write_sweep("same", "[0, 1]", "grid:\n  navigation.forward_speed_mps: [0.4, 0.5]\n");
  const std::string sweep = "sweep " + (dir / "sweep.yaml").string();
  const auto local = cropnav_cmd(sweep + " --jobs 2 --out " + (dir / "local").string());
  INFO(local.output);
  REQUIRE(local.exit_code == 0);

  const fs::path out = dir / "slurm";
  const std::string on_slurm = sweep + " --out " + out.string();
  const auto submit = cropnav_cmd(on_slurm + " --slurm --max-parallel 2 --sbatch-arg=--nice=0");
  INFO(submit.output);
  REQUIRE(submit.exit_code == 0);
  CHECK(submit.output.find("submitted 4 of 4 runs as Slurm job array") != std::string::npos);
  const std::string script = slurp(out / "slurm" / "submit_1.sbatch");
  CHECK(script.find("#SBATCH --array=0-3%2\n") != std::string::npos);
  CHECK(script.find("#SBATCH --requeue\n") != std::string::npos);
  CHECK(script.find("#SBATCH --nice=0\n") != std::string::npos);
  CHECK(script.find("#SBATCH --time=31\n") != std::string::npos);  // 1800 s + margin, minutes
  CHECK(fs::exists(out / "scenarios" / "run_0003.yaml"));

  const auto status = wait_for_status(on_slurm, "sweep done", 240);
  INFO(status.output);
  REQUIRE(status.output.find("4 runs: 4 done, 0 failed") != std::string::npos);
  REQUIRE(status.output.find("sweep done: 4 runs, 0 failed") != std::string::npos);

  const auto local_rows = summary_rows(dir / "local" / "summary.csv");
  const auto slurm_rows = summary_rows(out / "summary.csv");
  REQUIRE(local_rows.size() == 4);
  CHECK(slurm_rows == local_rows);
  CHECK(local_rows.at("run_0003").at("completed") == "true");
  CHECK(fs::exists(out / "aggregate.csv"));
  // One Slurm log per task, the task's record in its run, no partial folder left.
  const std::string job = first_match(submit.output, "job array ([0-9]+)");
  REQUIRE(!job.empty());
  for (int task = 0; task < 4; ++task) {
    const fs::path log =
        out / "slurm" / "logs" / ("task_" + job + "_" + std::to_string(task) + ".log");
    CHECK(slurp(log).find("run ended with exit code 0") != std::string::npos);
  }
  CHECK(slurp(out / "runs" / "run_0002" / "slurm_task.txt").find("job " + job + "_2") == 0);
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    CHECK(entry.path().filename().string().find(".partial-") == std::string::npos);
  }
  // Submitting again submits nothing.
  const auto again = cropnav_cmd(on_slurm + " --slurm");
  CHECK(again.exit_code == 0);
  CHECK(again.output.find("nothing to submit; 4 runs: 4 done") != std::string::npos);
}

TEST_CASE("slurm: a task cancelled with scancel is failed, a resubmission completes the sweep",
          "[integration][slurm]") {
  // Longer rows than `tiny`: the cancelled run is still running when scancel comes.
  const fs::path dir = write_sweep("cancel", "[0, 1]", "  world.field.row_length_m: 12\n");
  const fs::path out = dir / "out";
  const std::string on_slurm = "sweep " + (dir / "sweep.yaml").string() + " --out " + out.string();
  const auto submit = cropnav_cmd(on_slurm + " --slurm --max-parallel 1");
  INFO(submit.output);
  REQUIRE(submit.exit_code == 0);
  const std::string job = first_match(submit.output, "job array ([0-9]+)");
  REQUIRE(!job.empty());

  // While it runs, the result is aside: no runs/run_0000 yet.
  const auto running = wait_for_status(on_slurm, "run_0000 running", 60);
  INFO(running.output);
  REQUIRE(running.output.find("run_0000 running [" + job + "_0]") != std::string::npos);
  CHECK(running.output.find("run_0001 pending") != std::string::npos);
  auto partial = [&]() {
    for (const auto& entry : fs::directory_iterator(out / "runs")) {
      if (entry.path().filename().string().rfind("run_0000.partial-", 0) == 0) return true;
    }
    return false;
  };
  for (int i = 0; i < 100 && !partial(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  CHECK(partial());
  CHECK_FALSE(fs::exists(out / "runs" / "run_0000"));
  const auto cancel = cropnav::test::run_process("scancel " + job + "_0");
  INFO(cancel.output);
  REQUIRE(cancel.exit_code == 0);

  const auto ended = wait_for_status(on_slurm, "sweep done", 120);
  INFO(ended.output);
  REQUIRE(ended.output.find("2 runs: 1 done, 1 failed") != std::string::npos);
  CHECK(ended.output.find("run_0000 failed [" + job + "_0]") != std::string::npos);
  CHECK(ended.output.find("cancelled") != std::string::npos);
  CHECK(ended.output.find("resubmit the failed runs") != std::string::npos);
  // Recorded as a local sweep records a failure: exit code in the folder, reason in the log.
  CHECK(slurp(out / "runs" / "run_0000" / "exit_code") == "143\n");
  CHECK(slurp(out / "runs" / "run_0000" / "log.txt").find("cancelled") != std::string::npos);
  CHECK(slurp(out / "summary.csv").find("\nrun_0000,0,") != std::string::npos);
  CHECK(slurp(out / "summary.csv").find(",143\n") != std::string::npos);

  const auto resubmit = cropnav_cmd(on_slurm + " --slurm");
  INFO(resubmit.output);
  REQUIRE(resubmit.exit_code == 0);
  CHECK(resubmit.output.find("submitted 1 of 2 runs") != std::string::npos);
  const auto done = wait_for_status(on_slurm, "sweep done", 120);
  INFO(done.output);
  CHECK(done.output.find("2 runs: 2 done, 0 failed") != std::string::npos);
  const auto rows = summary_rows(out / "summary.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows.at("run_0000").at("exit_code") == "0");
  CHECK(rows.at("run_0000").at("completed") == "true");
  CHECK(rows.at("run_0001").at("exit_code") == "0");
}

TEST_CASE("slurm: a run over its time limit is failed with 124, as in a local sweep",
          "[integration][slurm]") {
  const fs::path dir = write_sweep("timeout", "[0]", "run_time_limit_s: 0.3\n");
  const fs::path out = dir / "out";
  const std::string on_slurm = "sweep " + (dir / "sweep.yaml").string() + " --out " + out.string();
  REQUIRE(cropnav_cmd(on_slurm + " --slurm").exit_code == 0);
  const auto done = wait_for_status(on_slurm, "sweep done", 60);
  INFO(done.output);
  CHECK(done.output.find("1 runs: 0 done, 1 failed") != std::string::npos);
  CHECK(done.output.find("exit code 124") != std::string::npos);
  CHECK(slurp(out / "runs" / "run_0000" / "log.txt").find("run time limit of 0.3 s") !=
        std::string::npos);
  CHECK(slurp(out / "summary.csv").find(",124\n") != std::string::npos);
}

TEST_CASE("slurm: no sbatch, a refused job and misplaced options give clear errors",
          "[integration][slurm]") {
  const fs::path dir = write_sweep("errors", "[0]", "");
  const std::string on_slurm =
      "sweep " + (dir / "sweep.yaml").string() + " --out " + (dir / "out").string();
  const auto no_sbatch = cropnav::test::run_process(
      "PATH=/nonexistent CROPNAV_PLUGIN_PATH= " + std::string(CROPNAV_BIN) + " " + on_slurm +
      " --slurm");
  INFO(no_sbatch.output);
  CHECK(no_sbatch.exit_code == 1);
  CHECK(no_sbatch.output.find("sbatch not found on the PATH") != std::string::npos);

  const auto refused = cropnav_cmd(on_slurm + " --slurm --partition no_such_partition");
  INFO(refused.output);
  CHECK(refused.exit_code == 1);
  CHECK(refused.output.find("sbatch refused the job array") != std::string::npos);
  CHECK(refused.output.find("nvalid partition") != std::string::npos);  // sbatch's own words

  const auto bad_arg = cropnav_cmd(on_slurm + " --slurm --sbatch-arg=mem=4G");
  CHECK(bad_arg.exit_code == 1);
  CHECK(bad_arg.output.find("expected an sbatch option") != std::string::npos);
  const auto partition_only = cropnav_cmd(on_slurm + " --partition p");
  CHECK(partition_only.exit_code == 2);
  CHECK(partition_only.output.find("--partition: only with --slurm") != std::string::npos);
  const auto both = cropnav_cmd(on_slurm + " --slurm --status");
  CHECK(both.exit_code == 2);
  const auto jobs = cropnav_cmd(on_slurm + " --slurm --jobs 2");
  CHECK(jobs.exit_code == 2);
}
