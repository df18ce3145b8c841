// Fuzzes the scenario loader the way `cropnav check` uses it: one input is a main scenario, an
// include file and `--set` lines, separated by lines "#%%". They are written to a folder that
// also holds the repository's worlds (worlds/*.yaml, worlds/include/*.yaml), so the main file
// may include `inc.yaml`, `include/husky.yaml`, `tiny.yaml`... The real plugins of the build
// tree are created and configured. A ConfigError or PluginError is the expected refusal; any
// other exception or a crash is a finding.
#include <dlfcn.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path& scenario_dir() {
  static const fs::path dir = [] {
    const fs::path root = cropnav::fuzz::temp_dir() / "scenario";
    const fs::path worlds = fs::path(CROPNAV_SOURCE_DIR) / "worlds";
    fs::create_directories(root / "include");
    for (const char* sub : {"", "include"}) {
      for (const auto& entry : fs::directory_iterator(worlds / sub)) {
        if (entry.path().extension() == ".yaml") {
          fs::copy_file(entry.path(), root / sub / entry.path().filename(),
                        fs::copy_options::overwrite_existing);
        }
      }
    }
    return root;
  }();
  return dir;
}

}  // namespace

// libFuzzer keeps pointers to every loaded library's coverage counters: a plugin unloaded when
// its scenario is destroyed would leave them dangling. Loading each plugin once with
// RTLD_NODELETE first keeps them mapped (the host's own dlopen then gets the same library).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const fs::path plugins =
      fs::canonical("/proc/self/exe").parent_path().parent_path() / "lib" / "cropnav";
  for (const auto& entry : fs::directory_iterator(plugins)) {
    if (entry.path().extension() == ".so" &&
        !dlopen(entry.path().c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE)) {
      std::fprintf(stderr, "fuzz_scenario: %s\n", dlerror());
      std::abort();
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cropnav::PluginHost host;
  const std::vector<std::string> parts = cropnav::fuzz::split_parts(data, size, "#%%", 3);
  const fs::path main_file = scenario_dir() / "main.yaml";
  cropnav::fuzz::write_file(main_file, parts[0]);
  cropnav::fuzz::write_file(scenario_dir() / "inc.yaml", parts[1]);
  try {
    std::vector<cropnav::Override> overrides;
    std::istringstream sets(parts[2]);
    std::string line;
    while (std::getline(sets, line)) {
      if (!line.empty()) overrides.push_back(cropnav::parse_override(line));
    }
    const cropnav::Scenario scenario = cropnav::load_scenario(main_file.string(), overrides, host);
    // What `check` prints must load again as a scenario (it is the reloadable configuration).
    const fs::path effective = scenario_dir() / "effective.yaml";
    cropnav::fuzz::write_file(effective, scenario.effective_yaml);
    cropnav::load_scenario(effective.string(), {}, host);
  } catch (const cropnav::ConfigError&) {
  } catch (const cropnav::PluginError&) {
  }
  return 0;
}
