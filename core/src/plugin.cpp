#include "cropnav/core/plugin.hpp"

namespace cropnav {

// Out-of-line destructors give each interface one home for its vtable and type info (in the
// core library), so dynamic_cast and exceptions work across plugin boundaries.
Plugin::~Plugin() = default;
Detector::~Detector() = default;
Controller::~Controller() = default;
Robot::~Robot() = default;
Backend::~Backend() = default;

const char* to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::kDetector:
      return "detector";
    case PluginKind::kController:
      return "controller";
    case PluginKind::kRobot:
      return "robot";
    case PluginKind::kBackend:
      return "backend";
  }
  return "unknown";
}

bool parse_plugin_kind(const std::string& text, PluginKind& kind) {
  for (PluginKind k :
       {PluginKind::kDetector, PluginKind::kController, PluginKind::kRobot, PluginKind::kBackend}) {
    if (text == to_string(k)) {
      kind = k;
      return true;
    }
  }
  return false;
}

}  // namespace cropnav
