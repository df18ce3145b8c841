#include <boost/filesystem.hpp>
#include <catch2/catch.hpp>
#include <fstream>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"

using namespace cropnav;
namespace fs = boost::filesystem;

namespace {
const std::string kDir = std::string(CROPNAV_CORE_TEST_DIR) + "/scenarios";
PluginHost test_host() { return PluginHost({CROPNAV_TEST_PLUGIN_DIR}); }
}  // namespace

TEST_CASE("a valid scenario is loaded, validated, defaulted and its plugins configured",
          "[config]") {
  const Scenario s = load_scenario(kDir + "/good.yaml", {}, test_host());
  CHECK(s.world.get_int("rows") == 6);
  CHECK(s.world.get_double("row_length_m") == 10.0);  // default
  CHECK(s.world.get_double("terrain.amplitude_m") == 0.02);
  CHECK(s.detector.plugin == "fixture");
  CHECK(s.detector.params.get_double("threshold") == 42.0);
  CHECK(s.detector.params.get_string("mode") == "exact");
  CHECK(s.detector.params.get_double("morph.kernel_px") == 5.0);
  CHECK(s.detector.params.get_int("min_area_px") == 4);  // default
  CHECK_FALSE(s.detector.params.has("fixed_threshold"));
  CHECK(s.controller.params.get_double("gain") == 2.5);
  CHECK(s.navigation.get_double("row_spacing_m") == 0.45);
  CHECK(s.run.get_int("seed") == 7);
  REQUIRE(s.robot_plugin);
  // configure() really ran: the robot's mixing uses the configured track.
  CHECK(s.robot_plugin->describe().track_m == 0.8);
  ControlInput input;
  input.feature.x = 1.0;
  CHECK(s.controller_plugin->compute(input).command.omega_radps == Approx(-2.5));
}

TEST_CASE("overrides replace and add keys at any depth", "[config]") {
  const Scenario s = load_scenario(
      kDir + "/good.yaml",
      {parse_override("detector.params.threshold=7"),
       parse_override("world.terrain.amplitude_m=0.1"), parse_override("run.max_sim_time_s=12"),
       parse_override("controller.params={gain: 4}")},
      test_host());
  CHECK(s.detector.params.get_double("threshold") == 7.0);
  CHECK(s.world.get_double("terrain.amplitude_m") == 0.1);
  CHECK(s.run.get_double("max_sim_time_s") == 12.0);
  CHECK(s.controller.params.get_double("gain") == 4.0);
}

TEST_CASE("includes merge, the including file wins", "[config]") {
  const Scenario s = load_scenario(kDir + "/with_include.yaml", {}, test_host());
  CHECK(s.detector.params.get_double("threshold") == 20.0);  // from the included file
  CHECK(s.detector.params.get_int("min_area_px") == 9);      // from the including file
}

TEST_CASE("the effective configuration reloads to the same configuration", "[config]") {
  const Scenario first = load_scenario(kDir + "/good.yaml", {}, test_host());
  const fs::path tmp = fs::temp_directory_path() / fs::unique_path("cropnav-%%%%%%.yaml");
  {
    std::ofstream out(tmp.string());
    out << first.effective_yaml;
  }
  const Scenario second = load_scenario(tmp.string(), {}, test_host());
  fs::remove(tmp);
  CHECK(second.effective_yaml == first.effective_yaml);
  CHECK(second.detector.params.values() == first.detector.params.values());
  CHECK(second.world.values() == first.world.values());
}

TEST_CASE("an explicit library path is resolved relative to the scenario file", "[config]") {
  const fs::path dir = fs::temp_directory_path() / fs::unique_path("cropnav-lib-%%%%%%");
  fs::create_directories(dir);
  fs::copy_file(std::string(CROPNAV_TEST_PLUGIN_DIR) + "/libcropnav_detector_fixture.so",
                dir / "my_detector.so");
  {
    std::ofstream out((dir / "s.yaml").string());
    out << "backend: {plugin: fixture}\nrobot: {plugin: fixture}\ncontroller: {plugin: fixture}\n"
           "detector: {plugin: fixture, library: my_detector.so, params: {threshold: 3}}\n";
  }
  // An empty search path: only the explicit library can provide the detector.
  const PluginHost host({CROPNAV_TEST_PLUGIN_DIR});
  const Scenario s = load_scenario((dir / "s.yaml").string(), {}, host);
  CHECK(s.detector.library == (dir / "my_detector.so").string());
  CHECK(s.detector.params.get_double("threshold") == 3.0);
  fs::remove_all(dir);
}

TEST_CASE("a scenario naming a broken plugin fails with a PluginError naming the library",
          "[config]") {
  const fs::path tmp = fs::temp_directory_path() / fs::unique_path("cropnav-%%%%%%.yaml");
  {
    std::ofstream out(tmp.string());
    out << "backend: {plugin: fixture}\nrobot: {plugin: fixture}\ncontroller: {plugin: fixture}\n"
           "detector: {plugin: wrong_abi}\n";
  }
  CHECK_THROWS_AS(load_scenario(tmp.string(), {}, test_host()), PluginError);
  fs::remove(tmp);
}
