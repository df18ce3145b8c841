// See backend_swap.hpp.
#include "cropnav/core/backend_swap.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "param_yaml.hpp"

namespace cropnav {
namespace {

constexpr const char* kParamsPrefix = "backend.params.";

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

// The effective configuration with `backend` replaced and, unless keep_world, `world` emptied.
std::string rewrite_effective_yaml(const std::string& effective_yaml, const PluginSection& backend,
                                   const ParamSpecs& specs, bool keep_world) {
  const YAML::Node root = YAML::Load(effective_yaml);
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    out << YAML::Key << key << YAML::Value;
    if (key == "world" && !keep_world) {
      out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
    } else if (key == "backend") {
      out << YAML::BeginMap << YAML::Key << "plugin" << YAML::Value << backend.plugin;
      if (!backend.library.empty()) out << YAML::Key << "library" << YAML::Value << backend.library;
      out << YAML::Key << "params" << YAML::Value;
      emit_params(out, specs, backend.params, "");
      out << YAML::EndMap;
    } else {
      out << entry.second;
    }
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

SplitOverrides split_backend_overrides(const std::vector<Override>& overrides) {
  SplitOverrides split;
  for (const Override& o : overrides) {
    const bool backend = starts_with(o.key_path, "backend.") || starts_with(o.key_path, "world.") ||
                         o.key_path == "backend" || o.key_path == "world";
    (backend ? split.backend : split.scenario).push_back(o);
  }
  return split;
}

Scenario on_backend(const Scenario& scenario, const std::string& backend,
                    const std::vector<Override>& backend_overrides, const PluginHost& host) {
  const bool same = scenario.backend.plugin == backend;
  if (same && backend_overrides.empty()) return scenario;
  Scenario out = scenario;
  out.backend.plugin = backend;
  out.backend.library = same ? scenario.backend.library : std::string();
  // A fresh object: a plugin is configured once, and the scenario's one may be another kind.
  out.backend_plugin = host.create_backend(backend, out.backend.library);
  const ParamSpecs specs = out.backend_plugin->parameters();

  std::vector<Override> params;
  for (const Override& o : backend_overrides) {
    const std::string key = starts_with(o.key_path, kParamsPrefix)
                                ? o.key_path.substr(std::string(kParamsPrefix).size())
                                : std::string();
    if (key.empty()) {
      throw ConfigError("--set " + o.key_path + "=" + o.value + ": running on backend " + backend +
                        ", only " + kParamsPrefix + "KEY=VALUE can be set here" +
                        (same ? "" : " (the scenario's world and backend are not used)"));
    }
    params.push_back(Override{key, o.value});
    // Checked one by one, so the error names the key as the user wrote it.
    try {
      params_from_overrides(specs, {params.back()}, o.key_path);
    } catch (const ConfigError& e) {
      const std::string as_checked = "--set " + key + "=" + o.value + ": ";
      std::string what = e.what();
      if (starts_with(what, as_checked)) what = what.substr(as_checked.size());
      if (starts_with(what, key + ":")) what = o.key_path + what.substr(key.size());
      throw ConfigError("--set " + o.key_path + "=" + o.value + ": " + what);
    }
  }
  const ParamSet given = params_from_overrides(specs, params, "--set backend.params");
  out.backend.params = same ? scenario.backend.params : defaults_of(specs);
  for (const Override& o : params) {
    // A scalar key, or a map given for a group of dotted keys.
    for (const auto& [name, value] : given.values()) {
      if (name == o.key_path || starts_with(name, o.key_path + "."))
        out.backend.params.set(name, value);
    }
  }
  try {
    out.backend_plugin->configure(out.backend.params);
  } catch (const std::exception& e) {
    throw ConfigError("backend.params: plugin '" + backend +
                      "' refused its configuration: " + e.what());
  }
  if (!same) out.world = params_from_overrides(out.backend_plugin->world_parameters(), {}, "world");
  out.effective_yaml = rewrite_effective_yaml(scenario.effective_yaml, out.backend, specs, same);
  return out;
}

}  // namespace cropnav
