// on_backend() and split_backend_overrides() (cropnav/core/backend_swap.hpp) on the fixture
// plugins: the backend a scenario runs on is replaced at the configuration level.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "cropnav/core/backend_swap.hpp"
#include "cropnav/core/host.hpp"

using namespace cropnav;

namespace {
const std::string kGood = std::string(CROPNAV_CORE_TEST_DIR) + "/scenarios/good.yaml";
}  // namespace

TEST_CASE("backend swap: --set overrides split into the backend's and the scenario's",
          "[backend_swap]") {
  const SplitOverrides split = split_backend_overrides({{"backend.params.a", "1"},
                                                        {"world.rows", "3"},
                                                        {"navigation.row_spacing_m", "0.5"},
                                                        {"backend", "{}"},
                                                        {"backendx.y", "2"}});
  REQUIRE(split.backend.size() == 3);
  CHECK(split.backend[0].key_path == "backend.params.a");
  CHECK(split.backend[1].key_path == "world.rows");
  CHECK(split.backend[2].key_path == "backend");
  REQUIRE(split.scenario.size() == 2);
  CHECK(split.scenario[0].key_path == "navigation.row_spacing_m");
  CHECK(split.scenario[1].key_path == "backendx.y");
}

TEST_CASE("on_backend applies backend.params overrides and rewrites the configuration",
          "[backend_swap]") {
  const PluginHost host({CROPNAV_TEST_PLUGIN_DIR});
  const Scenario original = load_scenario(kGood, {}, host);
  CHECK(original.backend.params.get_int("frame_width_px") == 8);

  const Scenario same = on_backend(original, "fixture", {}, host);
  CHECK(same.backend_plugin == original.backend_plugin);  // nothing to change: shared as is

  const Scenario wider =
      on_backend(original, "fixture", {{"backend.params.frame_width_px", "16"}}, host);
  CHECK(wider.backend_plugin != original.backend_plugin);
  CHECK(wider.backend.params.get_int("frame_width_px") == 16);
  CHECK(wider.world.get_int("rows") == 6);  // same backend: the world is kept
  CHECK(wider.controller_plugin == original.controller_plugin);
  // The rewritten effective configuration loads back as the same scenario.
  const std::string path =
      (std::filesystem::temp_directory_path() / "cropnav_test_backend_swap.yaml").string();
  {
    std::ofstream out(path);
    out << wider.effective_yaml;
  }
  const Scenario reloaded = load_scenario(path, {}, host);
  CHECK(reloaded.backend.params.get_int("frame_width_px") == 16);
  CHECK(reloaded.world.get_int("rows") == 6);
  CHECK(reloaded.detector.params.get_double("threshold") == 42.0);
  std::filesystem::remove(path);
}

TEST_CASE("on_backend refuses keys the target backend does not take, naming them",
          "[backend_swap]") {
  const PluginHost host({CROPNAV_TEST_PLUGIN_DIR});
  const Scenario original = load_scenario(kGood, {}, host);
  CHECK_THROWS_WITH(
      on_backend(original, "fixture", {{"world.rows", "3"}}, host),
      Catch::Contains("--set world.rows=3") && Catch::Contains("only backend.params.KEY=VALUE"));
  CHECK_THROWS_WITH(on_backend(original, "fixture", {{"backend.params.frame_width_px", "0"}}, host),
                    Catch::Contains("--set backend.params.frame_width_px=0") &&
                        Catch::Contains("frame_width_px"));
  CHECK_THROWS_AS(on_backend(original, "fixture", {{"backend.params.nope", "1"}}, host),
                  ConfigError);
}
