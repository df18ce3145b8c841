// Scenario files: strict YAML parsing and validation against the parameters the plugins and
// the core declare. Every error names file:line:column and the key path.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cropnav/core/params.hpp"
#include "cropnav/core/plugin.hpp"

namespace cropnav {

class PluginHost;

/// A scenario or command-line value is wrong. what() is the full, user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `--set a.b.c=value`.
struct Override {
  std::string key_path;
  std::string value;  // parsed as a YAML scalar/flow value
};
/// Parses "a.b.c=value"; throws ConfigError naming the text when it has no '=' or no key.
Override parse_override(const std::string& text);

struct PluginSection {
  std::string plugin;   // the plugin's name, e.g. "exg"
  std::string library;  // explicit library path, or empty
  ParamSet params;      // validated, defaults filled in
};

/// A validated scenario: every value present, every plugin found and configured.
struct Scenario {
  std::string source_file;
  ParamSet world;
  PluginSection backend, robot, detector, controller;
  ParamSet navigation;
  ParamSet run;
  std::string effective_yaml;  // the whole effective configuration, reloadable as a scenario

  std::shared_ptr<Backend> backend_plugin;
  std::shared_ptr<Robot> robot_plugin;
  std::shared_ptr<Detector> detector_plugin;
  std::shared_ptr<Controller> controller_plugin;
};

/// Parameters of the scenario's `navigation` and `run` sections (declared by the core).
const ParamSpecs& navigation_parameters();
const ParamSpecs& run_parameters();

/// Loads FILE (following `include:` lists), applies the overrides, creates the plugins through
/// `host`, validates every section against the declared parameters and configures each plugin
/// (configure() exceptions become ConfigErrors naming the plugin). Throws ConfigError or
/// PluginError.
Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides,
                       const PluginHost& host);

/// Validates `--set`-style values for a single plugin (as `cropnav detect` takes them):
/// unknown names, wrong types and out-of-range values are ConfigErrors naming `context`.
ParamSet params_from_overrides(const ParamSpecs& specs, const std::vector<Override>& overrides,
                               const std::string& context);

}  // namespace cropnav
