// Running a scenario on another backend than the one it names, a configuration-level operation:
// `cropnav drive` (ros1) and `cropnav replay` (bag) take simulated scenarios and recorded runs'
// configurations as they are. Throws ConfigError for overrides the target backend refuses.
#pragma once

#include <string>
#include <vector>

#include "cropnav/core/config.hpp"
#include "cropnav/core/host.hpp"

namespace cropnav {

/// `--set` overrides split by whom they address: backend.* and world.* belong to the backend a
/// scenario runs on, the rest to the scenario itself.
struct SplitOverrides {
  std::vector<Override> scenario, backend;
};
SplitOverrides split_backend_overrides(const std::vector<Override>& overrides);

/// `scenario` on backend `backend`: the same robot, detector, controller, navigation and run
/// settings (the plugin objects are shared), a fresh `backend` plugin from `host` and no world.
/// Its parameters are the scenario's own when it already uses `backend`, else the plugin's
/// defaults; `backend_overrides` (backend.params.KEY=VALUE only) apply on top and are checked
/// against the plugin's declaration. effective_yaml is rewritten to match (reloadable as a
/// scenario, saved as config.yaml next to the results). Throws ConfigError naming the key.
Scenario on_backend(const Scenario& scenario, const std::string& backend,
                    const std::vector<Override>& backend_overrides, const PluginHost& host);

}  // namespace cropnav
