// See backend_swap.hpp.
#include "backend_swap.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "cropnav/core/host.hpp"

namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {
bool targets_backend_or_world(const std::string& set) {
  return set.rfind("backend.", 0) == 0 || set.rfind("world.", 0) == 0;
}
}  // namespace

std::string scenario_for_backend(const std::string& scenario_path,
                                 const std::vector<std::string>& sets, const std::string& backend,
                                 const std::string& out_dir, const std::string& file_name,
                                 const std::string& command, std::vector<std::string>& run_sets) {
  const PluginHost host;
  std::vector<std::string> plugin_sets, backend_sets;
  for (const std::string& set : sets) {
    (targets_backend_or_world(set) ? backend_sets : plugin_sets).push_back(set);
  }
  // Validates everything but the backend parts, which belong to the other backend.
  const Scenario original = load_scenario(scenario_path, parse_overrides(plugin_sets), host);
  if (original.backend.plugin == backend) {
    run_sets = sets;
    return scenario_path;
  }
  YAML::Node root = YAML::Load(original.effective_yaml);
  root.remove("world");
  YAML::Node section;
  section["plugin"] = backend;
  root["backend"] = section;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error("cannot create --out folder '" + out_dir + "': " + ec.message());
  const fs::path derived = fs::path(out_dir) / file_name;
  std::ofstream out(derived);
  out << "# " << scenario_path << " with backend " << original.backend.plugin << " replaced by "
      << backend << " (written by cropnav " << command << ")\n"
      << YAML::Dump(root) << "\n";
  if (!out) throw std::runtime_error("cannot write '" + derived.string() + "'");
  std::cerr << "cropnav " << command << ": " << scenario_path << " uses backend '"
            << original.backend.plugin << "': running the same robot, detector, controller and "
            << "navigation on backend " << backend << " (" << derived.string() << ")\n";
  run_sets = backend_sets;
  return derived.string();
}

int call_run_command(const std::vector<std::string>& args, const std::string& command) {
  for (const CommandInfo& info : command_registry()) {
    if (info.name == "run") return info.run(args);
  }
  std::cerr << "cropnav " << command << ": error: this cropnav has no `run` command\n";
  return kExitRuntime;
}

}  // namespace cropnav::cli
