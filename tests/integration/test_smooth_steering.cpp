// End to end on the tiny field: the ibvs row-feature filter (`feature_time_constant_s`, on by
// default since it is eased in after each row entry, `feature_settle_m`) makes the steering
// smoother than the raw law — `omega_jerk_rms_radps2` in metrics.json drops — and every row is
// still visited, as accurately. The defaults are what is compared: this fails when the default
// goes back to the raw law.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "files.hpp"

namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

/// Runs the tiny field with `args` and returns its metrics.json.
std::string run_tiny(const std::string& args, const fs::path& out) {
  fs::remove_all(out);
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " +
                              CROPNAV_BIN + " run " + CROPNAV_SOURCE_DIR +
                              "/worlds/tiny.yaml --no-pictures --quiet" + args + " --out " +
                              out.string() + " > " + out.string() + ".log 2>&1";
  const int status = std::system(command.c_str());
  INFO(slurp(out.string() + ".log"));
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  return slurp(out / "metrics.json");
}

double metric(const std::string& metrics, const std::string& key) {
  const std::regex pattern("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(metrics, m, pattern)) FAIL("no " << key << " in metrics.json");
  return std::stod(m[1].str());
}

}  // namespace

TEST_CASE("cropnav run: the default row-feature filter smooths the steering on the tiny field",
          "[integration][controller]") {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests";
  // The controller entry (the former default): with the geometric entry, the default since
  // issue 12, the S after a row is found goes on in follow_row steered by headland_omega, not
  // by the filtered controller, and its yaw-rate changes count in both runs' jerk (1.16 raw,
  // 1.04 filtered): the filter's effect is what this test is about.
  const std::string entry =
      " --set navigation.entry_steering=controller --set navigation.exit_overshoot_m=1.2"
      " --set navigation.max_curvature_per_m=1.5";
  const std::string raw = run_tiny(entry + " --set controller.params.feature_time_constant_s=0",
                                   dir / "out-smooth-raw");
  const std::string filtered =
      run_tiny(entry, dir / "out-smooth-filtered");  // the filter's defaults
  INFO("raw: " << raw);
  INFO("filtered: " << filtered);
  for (const std::string* m : {&raw, &filtered}) {
    CHECK(metric(*m, "rows_visited") == 3);
    // The bound (both miss none today; the filter once missed one at a row entry,
    // before it was eased in after each reset).
    CHECK(metric(*m, "missed_crops_per_row") <= 1.0);
  }
  CHECK(metric(raw, "missed_crops_per_row") == 0);
  const double jerk_raw = metric(raw, "omega_jerk_rms_radps2");
  const double jerk_filtered = metric(filtered, "omega_jerk_rms_radps2");
  // Measured 1.48 raw, 0.80 at τ = 0.2 s before the area-weighted row fit; today 1.06 raw,
  // 0.70 with the defaults (τ = 0.07 s): the bound leaves a margin for other
  // changes of the path, and fails when the default goes back to the raw law.
  CHECK(jerk_raw > 0.8);
  CHECK(jerk_filtered < 0.8 * jerk_raw);
  CHECK(metric(filtered, "mean_dist_cm") < 1.0);
}
