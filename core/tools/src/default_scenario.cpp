// See default_scenario.hpp.
#include "cropnav/tools/default_scenario.hpp"

#include <cstdlib>
#include <string>
#include <vector>

#include "cropnav/core/config.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {

fs::path find_default_scenario() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("CROPNAV_WORLDS_DIR")) candidates.push_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path().parent_path().parent_path() / "worlds");
    candidates.push_back(exe.parent_path().parent_path() / "share" / "cropnav" / "worlds");
  }
  candidates.push_back("worlds");
  for (const fs::path& dir : candidates)
    if (fs::exists(dir / kDefaultScenarioFile, ec)) return dir / kDefaultScenarioFile;
  std::string tried;
  for (const fs::path& dir : candidates) {
    tried += ' ';  // two appends: `" " + string` trips a GCC 12 -Wrestrict false positive
    tried += dir.string();
  }
  throw ConfigError(std::string("no SCENARIO given and the default scenario ") +
                    kDefaultScenarioFile + " was not found (looked in:" + tried +
                    "; set CROPNAV_WORLDS_DIR)");
}

}  // namespace cropnav::tools
