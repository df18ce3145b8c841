#include "command.hpp"

#include <iostream>

#include "cropnav/core/host.hpp"
#include "cropnav/tools/files.hpp"

namespace po = boost::program_options;

namespace cropnav::cli {

std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

bool parse_command_line(const std::vector<std::string>& args,
                        const po::options_description& options,
                        const po::positional_options_description& positional,
                        const std::string& usage, po::variables_map& vm, int& exit_code) {
  po::options_description all(options);
  all.add_options()("help,h", "show this help");
  try {
    po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: " << usage << "\n\n" << all << "\n";
      exit_code = kExitOk;
      return false;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "cropnav: " << e.what() << "\nusage: " << usage << "\n(see --help)\n";
    exit_code = kExitUsage;
    return false;
  }
  return true;
}

std::vector<Override> parse_overrides(const std::vector<std::string>& sets) {
  std::vector<Override> overrides;
  for (const auto& text : sets) overrides.push_back(parse_override(text));
  return overrides;
}

void ScenarioOptions::declare(po::options_description& options,
                              po::positional_options_description& positional,
                              const std::string& scenario_help, const std::string& out_help,
                              bool scenario_required) {
  po::typed_value<std::string>* scenario = po::value(&scenario_path);
  if (scenario_required) scenario->required();
  options.add_options()                                                                         //
      ("scenario", scenario, scenario_help.c_str())                                             //
      ("out", po::value(&out_dir), out_help.c_str())                                            //
      ("set", po::value(&sets)->composing(), "override a key: --set a.b.c=value (repeatable)")  //
      ("quiet", po::bool_switch(&quiet), "no progress line and no summary table");
  positional.add("scenario", 1);
}

int exit_code_for_interrupt(const StopToken& token) {
  return token.signal_number() > 0 ? 128 + token.signal_number() : kExitRuntime;
}

int run_guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const tools::OutputError& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitOutputLost;
  } catch (const PluginError& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << "cropnav " << command << ": error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace cropnav::cli
