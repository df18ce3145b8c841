// The stress suite's files (worlds/stress/, worlds/sweeps/stress*.yaml) pass `cropnav check`:
// every scenario, every fault fragment on the stress field, and every run of every stress
// sweep with its overrides (what `cropnav sweep` would start, checked instead of run). Each
// condition must change the clean field's configuration, and each sweep run must differ from
// the other runs of its sweep, so a mistyped key or a level that does nothing is caught
// without a single long run.
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/tools/sweep.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kStressDir = fs::path(CROPNAV_SOURCE_DIR) / "worlds" / "stress";
const fs::path kSweepsDir = fs::path(CROPNAV_SOURCE_DIR) / "worlds" / "sweeps";
const fs::path kWorkDir = fs::path(CROPNAV_BINARY_DIR) / "tests" / "out-stress-files";

std::string shell_quote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted.push_back(c);
    }
  }
  return quoted + "'";
}

struct CheckResult {
  int exit_code = -1;
  std::string config;  // the effective configuration, without its header comment
  std::string errors;
};

/// `cropnav check SCENARIO ARGS...`; `tag` names the file that keeps its error output.
CheckResult check(const std::string& scenario, const std::vector<std::string>& args,
                  const std::string& tag) {
  fs::create_directories(kWorkDir);
  const fs::path err = kWorkDir / (tag + ".err");
  std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " +
                        CROPNAV_BIN + " check " + shell_quote(scenario);
  // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on `" " + string` here.
  for (const auto& a : args) {
    command += ' ';
    command += shell_quote(a);
  }
  command += " 2>";
  command += shell_quote(err.string());
  CheckResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buffer[4096];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // The first line names the checked file; the rest is the configuration to compare.
  r.config = out.substr(std::min(out.size(), out.find('\n') + 1));
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  r.errors = s.str();
  return r;
}

std::vector<fs::path> yaml_files(const fs::path& dir, const std::string& prefix) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && entry.path().extension() == ".yaml" &&
        name.rfind(prefix, 0) == 0) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool is_fault_fragment(const fs::path& file) {
  return file.filename().string().rfind("faults_", 0) == 0;
}

/// `cropnav sweep`'s run arguments as a check: `run SCENARIO --out DIR --quiet --seed N
/// --set ...` becomes `--set run.seed=N --set ...`.
std::vector<std::string> check_arguments(const std::vector<std::string>& run_args) {
  std::vector<std::string> args;
  for (size_t i = 2; i < run_args.size(); ++i) {
    if (run_args[i] == "--out") {
      ++i;
    } else if (run_args[i] == "--quiet") {
    } else if (run_args[i] == "--seed" && i + 1 < run_args.size()) {
      args.insert(args.end(), {"--set", "run.seed=" + run_args[++i]});
    } else {
      args.push_back(run_args[i]);
    }
  }
  return args;
}

}  // namespace

TEST_CASE("stress: every scenario checks and every condition changes the clean field",
          "[integration][stress]") {
  const CheckResult clean = check((kStressDir / "small_field.yaml").string(), {}, "clean");
  INFO(clean.errors);
  REQUIRE(clean.exit_code == 0);
  int scenarios = 0;
  for (const auto& file : yaml_files(kStressDir, "")) {
    if (is_fault_fragment(file)) continue;
    const CheckResult r = check(file.string(), {}, file.stem().string());
    INFO(file.filename().string() << ": " << r.errors);
    CHECK(r.exit_code == 0);
    if (file.stem() != "small_field") CHECK(r.config != clean.config);
    ++scenarios;
  }
  CHECK(scenarios >= 14);
}

TEST_CASE("stress: every fault fragment checks on the stress field", "[integration][stress]") {
  fs::create_directories(kWorkDir);
  int fragments = 0;
  for (const auto& file : yaml_files(kStressDir, "faults_")) {
    const fs::path scenario = kWorkDir / file.filename();
    std::ofstream(scenario) << "include: ["
                            << (kStressDir / "include" / "small_field.yaml").string() << ", "
                            << file.string() << "]\n";
    const CheckResult r = check(scenario.string(), {}, file.stem().string());
    INFO(file.filename().string() << ": " << r.errors);
    CHECK(r.exit_code == 0);
    ++fragments;
  }
  CHECK(fragments >= 15);
}

TEST_CASE("stress: every run of every stress sweep checks and differs from its neighbours",
          "[integration][stress]") {
  const std::vector<fs::path> sweeps = yaml_files(kSweepsDir, "stress");
  REQUIRE(sweeps.size() >= 14);
  std::set<std::string> scenarios_swept;
  for (const auto& file : sweeps) {
    const cropnav::tools::SweepSpec spec = cropnav::tools::load_sweep(file);
    const auto runs = cropnav::tools::expand_sweep(spec, kWorkDir / "sweeps" / spec.name());
    INFO(file.filename().string());
    CHECK(runs.size() >= 2);
    std::set<std::string> configs;
    for (const auto& run : runs) {
      scenarios_swept.insert(fs::path(run.scenario).filename().string());
      const std::vector<std::string> args =
          check_arguments(cropnav::tools::run_arguments(spec, run));
      const CheckResult r =
          check(run.scenario, args, spec.name() + "_" + std::to_string(run.index));
      INFO("run " << run.index << ": " << cropnav::tools::describe_command(args) << "\n"
                  << r.errors);
      CHECK(r.exit_code == 0);
      CHECK(configs.insert(r.config).second);
    }
  }
  // Every condition scenario of worlds/stress/ is swept by at least one stress sweep.
  for (const auto& file : yaml_files(kStressDir, "")) {
    const std::string name = file.filename().string();
    if (is_fault_fragment(file)) continue;
    INFO(name);
    CHECK(scenarios_swept.count(name) == 1);
  }
}

TEST_CASE("stress: a mistyped key in a stress scenario is refused", "[integration][stress]") {
  // The checks above rely on `cropnav check` refusing what a run would; make sure a stress
  // scenario with a misspelt condition key does not pass as the clean field.
  fs::create_directories(kWorkDir);
  const fs::path scenario = kWorkDir / "misspelt.yaml";
  std::ofstream(scenario) << "include: [" << (kStressDir / "include" / "small_field.yaml").string()
                          << "]\nworld:\n  weeds:\n    density_per_m3: 40\n";
  const CheckResult r = check(scenario.string(), {}, "misspelt");
  CHECK(r.exit_code == 2);
  CHECK(r.errors.find("density_per_m3") != std::string::npos);
}
