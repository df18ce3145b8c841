// Mesa's on-disk shader cache: a run leaves it off unless the user configured it (the rare
// SIGSEGV in Mesa's cache-writer thread, simulator/README.md "Mesa's shader cache"). Each case
// starts `cropnav run` with a clean environment for the cache and a private XDG_CACHE_HOME, so
// the user's own cache is never touched and the result does not depend on what ran before.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "process.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kTinyShort =
    std::string(CROPNAV_SOURCE_DIR) +
    "/worlds/tiny.yaml --set robot.params.front_camera.width_px=160"
    " --set robot.params.front_camera.height_px=120 --set run.max_sim_time_s=1 --no-pictures"
    " --quiet";

// `cropnav run` on the tiny field for one simulated second, with every Mesa cache variable
// removed and then `env` (assignments) added, XDG_CACHE_HOME in `dir`; on Mesa's software
// renderer even where a GPU is present (the cache is Mesa's).
cropnav::test::ProcessResult short_run(const fs::path& dir, const std::string& env) {
  return cropnav::test::run_process(
      "env -u MESA_SHADER_CACHE_DISABLE -u MESA_SHADER_CACHE_DIR -u MESA_GLSL_CACHE_DISABLE"
      " -u MESA_GLSL_CACHE_DIR CROPNAV_EGL_PLATFORM=surfaceless XDG_CACHE_HOME=" +
      (dir / "xdg").string() + " CROPNAV_PLUGIN_PATH= " + env + " " + CROPNAV_BIN + " run " +
      kTinyShort + " --out " + (dir / "out").string());
}

bool has_files(const fs::path& dir) {
  if (!fs::exists(dir)) return false;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) return true;
  return false;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("shader cache: a run writes no Mesa shader cache unless asked to", "[integration][sim]") {
  const fs::path dir = fresh_dir("shader-cache-default");
  const auto r = short_run(dir, "");
  INFO(r.output);
  // Stopped by the time limit, not completed: exit 1, with its outputs written.
  REQUIRE(r.exit_code == 1);
  REQUIRE(fs::exists(dir / "out" / "metrics.json"));
  // Mesa would have made XDG_CACHE_HOME/mesa_shader_cache (and its writer thread) here.
  CHECK_FALSE(fs::exists(dir / "xdg" / "mesa_shader_cache"));
}

TEST_CASE("shader cache: a cache the user asks for is used", "[integration][sim]") {
  const fs::path dir = fresh_dir("shader-cache-user");
  SECTION("MESA_SHADER_CACHE_DIR") {
    const auto r = short_run(dir, "MESA_SHADER_CACHE_DIR=" + (dir / "mine").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 1);
    CHECK(has_files(dir / "mine"));
    CHECK_FALSE(fs::exists(dir / "xdg" / "mesa_shader_cache"));
  }
  SECTION("MESA_SHADER_CACHE_DISABLE=false") {
    const auto r = short_run(dir, "MESA_SHADER_CACHE_DISABLE=false");
    INFO(r.output);
    REQUIRE(r.exit_code == 1);
    CHECK(has_files(dir / "xdg" / "mesa_shader_cache"));
  }
}
