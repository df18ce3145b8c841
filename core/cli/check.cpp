// `cropnav check SCENARIO [--set KEY=VALUE]...`: validate, print the effective configuration.
#include <iostream>

#include "command.hpp"
#include "cropnav/core/host.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {
namespace {

int check_command(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string scenario_path;
  std::vector<std::string> sets;
  options.add_options()("scenario", po::value(&scenario_path)->required(), "scenario YAML file")(
      "set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map vm;
  int exit_code = 0;
  if (!parse_command_line(args, options, positional, "cropnav check SCENARIO [--set KEY=VALUE]...",
                          vm, exit_code)) {
    return exit_code;
  }
  return run_guarded("check", [&]() {
    PluginHost host;
    const Scenario scenario = load_scenario(scenario_path, parse_overrides(sets), host);
    std::cout << "# effective configuration of " << scenario_path << " (all defaults filled in)\n"
              << scenario.effective_yaml;
    std::cerr << scenario_path << ": OK\n";
    return kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("check", "validate a scenario and print its effective configuration",
                check_command);

}  // namespace cropnav::cli
